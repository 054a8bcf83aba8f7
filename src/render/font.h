// The HUD's bitmap font: 5x7 glyphs of printable ASCII (32..126), drawn for this project.
// Private to src/render.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace gtr::render::detail {

inline constexpr int kGlyphW = 5, kGlyphH = 7;
inline constexpr int kFirstGlyph = 32, kGlyphCount = 95;
// Row r (0 = top) of character c: bit 4 is the leftmost pixel. Unknown characters give '?'.
std::uint8_t glyph_row(char c, int r);
// UTF-8 text as the font can draw it, one glyph per character: Latin letters with accents as
// their base letter ("Método" -> "Metodo"), other characters outside ASCII as '?'.
std::string to_glyphs(std::string_view utf8);

}  // namespace gtr::render::detail
