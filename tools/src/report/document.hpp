#pragma once
// The report as a list of blocks, written twice: as Markdown (report.md, its figures PNG files
// beside it) and as one self-contained HTML page (report.html, the same figures inlined as
// base64 data URIs). Inline text may hold **bold** and `code`, as Markdown writes them.
#include <filesystem>
#include <string>
#include <vector>

namespace animat::report {

struct Block {
  enum class Kind { heading, paragraph, table, image, code };
  Kind kind = Kind::paragraph;
  int level = 2;                               // heading
  std::string text;                            // heading, paragraph, code; image: caption
  std::vector<std::string> header;             // table
  std::vector<std::vector<std::string>> rows;  // table
  std::string file;                            // image: PNG file name, beside the document
};

struct Document {
  std::string title;
  std::vector<Block> blocks;
  void heading(int level, std::string text);
  void paragraph(std::string text);
  void code(std::string text);
  void table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows);
  void image(std::string file, std::string caption);
};

std::string markdown(const Document& doc);
// The images are read from `dir` (they must exist) and inlined. Throws scenes::io::ReadError.
std::string html(const Document& doc, const std::filesystem::path& dir);

std::string base64(const std::string& bytes);

}  // namespace animat::report
