// Markdown and self-contained HTML from the report's blocks.
#include "document.hpp"

#include "animat/scenes/io/read_file.hpp"

namespace animat::report {

void Document::heading(int level, std::string text) {
  Block b;
  b.kind = Block::Kind::heading;
  b.level = level;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
}
void Document::paragraph(std::string text) {
  Block b;
  b.kind = Block::Kind::paragraph;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
}
void Document::code(std::string text) {
  Block b;
  b.kind = Block::Kind::code;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
}
void Document::table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows) {
  Block b;
  b.kind = Block::Kind::table;
  b.header = std::move(header);
  b.rows = std::move(rows);
  blocks.push_back(std::move(b));
}
void Document::image(std::string file, std::string caption) {
  Block b;
  b.kind = Block::Kind::image;
  b.file = std::move(file);
  b.text = std::move(caption);
  blocks.push_back(std::move(b));
}

namespace {

std::string table_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Escaped text with **bold** and `code` spans turned into tags.
std::string inline_html(const std::string& s) {
  std::string out;
  bool bold = false, code = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!code && s.compare(i, 2, "**") == 0) {
      out += bold ? "</b>" : "<b>";
      bold = !bold;
      ++i;
    } else if (s[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else {
      out += escape(std::string(1, s[i]));
    }
  }
  if (code) out += "</code>";
  if (bold) out += "</b>";
  return out;
}

}  // namespace

std::string markdown(const Document& doc) {
  std::string out = "# " + doc.title + "\n";
  for (const Block& b : doc.blocks) {
    out += "\n";
    switch (b.kind) {
      case Block::Kind::heading:
        out += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n";
        break;
      case Block::Kind::paragraph:
        out += b.text + "\n";
        break;
      case Block::Kind::code:
        out += "```\n" + b.text + "\n```\n";
        break;
      case Block::Kind::image:
        out += "![" + b.file + "](" + b.file + ")\n\n*" + b.text + "*\n";
        break;
      case Block::Kind::table: {
        out += "|";
        for (const auto& h : b.header) {
          out += ' ';
          out += table_cell(h);
          out += " |";
        }
        out += "\n|";
        for (std::size_t i = 0; i < b.header.size(); ++i) out += "---|";
        out += "\n";
        for (const auto& r : b.rows) {
          out += "|";
          for (const auto& c : r) {
            out += ' ';
            out += table_cell(c);
            out += " |";
          }
          out += "\n";
        }
        break;
      }
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += k[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string html(const Document& doc, const std::filesystem::path& dir) {
  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + escape(doc.title) +
      "</title>\n<style>\nbody{font-family:sans-serif;max-width:72em;margin:2em auto;padding:0 1em;line-height:1.4}\n"
      "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.25em .5em;vertical-align:top}\n"
      "th{background:#eee}img{max-width:100%}figure{margin:1em 0}figcaption{font-style:italic}\n"
      "pre{background:#f4f4f4;padding:.5em;overflow-x:auto}\n</style>\n</head>\n<body>\n<h1>" +
      escape(doc.title) + "</h1>\n";
  for (const Block& b : doc.blocks) {
    switch (b.kind) {
      case Block::Kind::heading: {
        const std::string h = std::to_string(b.level);
        out += "<h";
        out += h + ">";
        out += inline_html(b.text);
        out += "</h";
        out += h + ">\n";
        break;
      }
      case Block::Kind::paragraph:
        out += "<p>" + inline_html(b.text) + "</p>\n";
        break;
      case Block::Kind::code:
        out += "<pre>" + escape(b.text) + "</pre>\n";
        break;
      case Block::Kind::image: {
        // A figure is a few hundred kB at most.
        const std::string png = scenes::io::read_file(dir / b.file, 64u << 20, "figure");
        out += "<figure><img alt=\"" + escape(b.text) + "\" src=\"data:image/png;base64," + base64(png) +
               "\"><figcaption>" + inline_html(b.text) + "</figcaption></figure>\n";
        break;
      }
      case Block::Kind::table: {
        out += "<table>\n<tr>";
        for (const auto& h : b.header) out += "<th>" + inline_html(h) + "</th>";
        out += "</tr>\n";
        for (const auto& r : b.rows) {
          out += "<tr>";
          for (const auto& c : r) out += "<td>" + inline_html(c) + "</td>";
          out += "</tr>\n";
        }
        out += "</table>\n";
        break;
      }
    }
  }
  return out + "</body>\n</html>\n";
}

}  // namespace animat::report
