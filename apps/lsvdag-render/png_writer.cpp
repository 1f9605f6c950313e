#include "png_writer.h"

#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "core/file_io.h"

namespace lsvdag::render {
namespace {

struct PngError {
  char message[200] = "";
  std::jmp_buf jump;
};

void onPngError(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", message);
  std::longjmp(e->jump, 1);
}

void onPngWarning(png_structp, png_const_charp) {}

// Encodes 8-bit RGB rows to `file`; no time or text chunks, so the bytes
// depend on the pixels only. Returns "" or the reason of the failure.
std::string encodePng(std::FILE* file, const std::vector<uint8_t>& rgb, int width, int height) {
  std::vector<png_const_bytep> rows(static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) rows[y] = rgb.data() + static_cast<size_t>(y) * width * 3;
  PngError error;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, onPngError, onPngWarning);
  if (png == nullptr) return "cannot start the PNG encoder";
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return "cannot start the PNG encoder";
  }
  if (setjmp(error.jump)) {
    png_destroy_write_struct(&png, &info);
    return std::string("PNG encoding failed: ") + error.message;
  }
  png_init_io(png, file);
  png_set_compression_level(png, 9);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_rows(png, const_cast<png_bytepp>(rows.data()), static_cast<png_uint_32>(height));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return "";
}

}  // namespace

// Writes the PNG through the library's atomic replacement (a temporary file
// next to `path`, renamed into place): on failure nothing is left behind and
// an existing `path` is kept.
Status writePng(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height) {
  return detail::replaceFileAtomically(path, [&](int fd, const std::string&) -> Status {
    // stdio for libpng on a descriptor of its own: the caller closes `fd`.
    const int own = ::dup(fd);
    std::FILE* file = own < 0 ? nullptr : ::fdopen(own, "wb");
    if (file == nullptr) {
      const int err = errno;
      if (own >= 0) ::close(own);
      return ioError(path + ": cannot open for writing: " + std::strerror(err));
    }
    std::string problem = encodePng(file, rgb, width, height);
    if (std::fflush(file) != 0 && problem.empty()) problem = std::strerror(errno);
    if (std::fclose(file) != 0 && problem.empty()) problem = std::strerror(errno);
    if (!problem.empty()) return ioError(path + ": write failed: " + problem);
    return Status::ok();
  });
}

}  // namespace lsvdag::render
