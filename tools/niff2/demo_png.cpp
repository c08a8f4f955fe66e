#include "demo_png.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

namespace niff2::demo {

bool write_png(const std::string& path, const Canvas& canvas, std::string& error) {
  int size = 0;
  const std::unique_ptr<unsigned char, void (*)(void*)> png(
      stbi_write_png_to_mem(canvas.pixels().data(), canvas.width() * 3, canvas.width(),
                            canvas.height(), 3, &size),
      [](void* p) { STBIW_FREE(p); });
  if (!png || size <= 0) {
    error = "cannot encode the picture";
    return false;
  }
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (!out) {
    error = std::string("cannot open the file: ") + std::strerror(errno);
    return false;
  }
  const bool written = std::fwrite(png.get(), 1, static_cast<std::size_t>(size), out) ==
                           static_cast<std::size_t>(size) &&
                       std::fflush(out) == 0;
  const int write_errno = errno;
  const bool closed = std::fclose(out) == 0;
  if (!written || !closed) {
    error = std::string("cannot write the file: ") + std::strerror(written ? errno : write_errno);
    return false;
  }
  return true;
}

}  // namespace niff2::demo
