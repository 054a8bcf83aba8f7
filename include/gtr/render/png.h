// PNG writing (8-bit RGB, zlib-compressed IDAT, no interlace): the `--frames DIR` output and the
// pictures the tests save. Written through write_file_atomically, so a file is whole or absent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gtr::render {

// An RGB image, rows top to bottom, 3 bytes per pixel.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3

  const std::uint8_t* pixel(int x, int y) const {
    return &rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3];
  }
};

// The PNG file's bytes. `level` is zlib's 0 (stored, fastest) .. 9.
std::string encode_png(const RgbImage& image, int level = 1);
// Throws gtr::InputError naming the path when it cannot be written.
void write_png(const std::string& path, const RgbImage& image, int level = 1);

}  // namespace gtr::render
