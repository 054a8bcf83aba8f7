// The HUD's bitmap font: 5x7 glyphs of printable ASCII (32..126), drawn for this project.
// Private to src/render.
#pragma once

#include <array>
#include <cstdint>

namespace gtr::render::detail {

inline constexpr int kGlyphW = 5, kGlyphH = 7;
inline constexpr int kFirstGlyph = 32, kGlyphCount = 95;
// Row r (0 = top) of character c: bit 4 is the leftmost pixel. Unknown characters give '?'.
std::uint8_t glyph_row(char c, int r);

}  // namespace gtr::render::detail
