// A minimal PNG encoder (stored, uncompressed deflate blocks): enough for a picture in a report
// without a compression library.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gtr::compare::detail {

// rgb: height rows of width * 3 bytes, top row first.
std::string encode_png_rgb(const std::vector<std::uint8_t>& rgb, int width, int height);
std::string base64(const std::string& bytes);

}  // namespace gtr::compare::detail
