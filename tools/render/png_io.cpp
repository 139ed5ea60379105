#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstring>

#include "animat/tools/render.hpp"
#include "png_output.hpp"

namespace animat::tools {

namespace {
void png_error_handler(png_structp png, png_const_charp message) {
  auto* text = static_cast<std::string*>(png_get_error_ptr(png));
  if (text) *text = message;
  png_longjmp(png, 1);
}
void png_warning_handler(png_structp, png_const_charp) {}

// Kept out of the function that calls setjmp, so no local with a destructor lives across it.
bool write_png_stream(std::FILE* file, const Image& image, std::string& error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, png_error_handler, png_warning_handler);
  if (!png) {
    error = "out of memory";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Level 3 is within a few percent of the default's size at a fraction of its time for these
  // flat-coloured images.
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, image.rgb.data() + 3 * static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}
}  // namespace

void write_png(const std::filesystem::path& path, const Image& image) {
  scenes::PendingFile out(path);
  detail::write_png(out, image);
  out.commit();
}

namespace detail {
void write_png(scenes::PendingFile& out, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height))
    throw RenderError("cannot write '" + out.path().string() + "': empty or inconsistent image");
  std::string error;
  if (!write_png_stream(out.file(), image, error))
    throw RenderError("cannot write '" + out.path().string() + "': libpng: " + error);
}
}  // namespace detail

Image read_png(const std::filesystem::path& path) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    throw RenderError("cannot read PNG '" + path.string() + "': " + img.message);
  img.format = PNG_FORMAT_RGB;
  Image out;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.rgb.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgb.data(), 0, nullptr)) {
    std::string message = img.message;
    png_image_free(&img);
    throw RenderError("cannot read PNG '" + path.string() + "': " + message);
  }
  return out;
}

}  // namespace animat::tools
