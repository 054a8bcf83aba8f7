#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>

#include "gtr/render/png.h"

namespace gtr::render {
namespace {

std::uint32_t be32(const std::string& s, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 2])) << 8) |
         static_cast<unsigned char>(s[at + 3]);
}

// Decodes our own output with zlib: signature, IHDR fields, chunk CRCs, and the pixels round trip.
TEST(Png, EncodesPixelsThatInflateBack) {
  RgbImage img;
  img.width = 7;
  img.height = 3;
  for (int i = 0; i < img.width * img.height * 3; ++i) img.rgb.push_back(static_cast<std::uint8_t>(i * 37 + 11));
  const std::string png = encode_png(img, 6);
  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::size_t at = 8;
  std::string idat;
  std::vector<std::string> types;
  while (at < png.size()) {
    const std::uint32_t len = be32(png, at);
    const std::string type = png.substr(at + 4, 4);
    const std::string data = png.substr(at + 8, len);
    const std::uint32_t crc = be32(png, at + 8 + len);
    EXPECT_EQ(crc, static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(png.data() + at + 4), len + 4)))
        << type;
    if (type == "IHDR") {
      EXPECT_EQ(be32(data, 0), 7u);
      EXPECT_EQ(be32(data, 4), 3u);
      EXPECT_EQ(data[8], 8);  // bit depth
      EXPECT_EQ(data[9], 2);  // RGB
    }
    if (type == "IDAT") idat += data;
    types.push_back(type);
    at += 12 + len;
  }
  EXPECT_EQ(types, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  std::vector<std::uint8_t> raw(static_cast<std::size_t>((7 * 3 + 1) * 3));
  uLongf raw_len = static_cast<uLongf>(raw.size());
  ASSERT_EQ(
      uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())),
      Z_OK);
  ASSERT_EQ(raw_len, raw.size());
  for (int y = 0; y < 3; ++y) {
    EXPECT_EQ(raw[static_cast<std::size_t>(y * 22)], 0);  // filter: none
    EXPECT_EQ(0, std::memcmp(&raw[static_cast<std::size_t>(y * 22 + 1)], img.pixel(0, y), 21));
  }
}

TEST(Png, RejectsMismatchedSize) {
  RgbImage img;
  img.width = 4;
  img.height = 4;
  img.rgb.resize(10);
  EXPECT_THROW(encode_png(img), std::invalid_argument);
}

}  // namespace
}  // namespace gtr::render

// The HUD's font draws one glyph per UTF-8 character (titles are UTF-8 since issue 21).
#include "font.h"
TEST(Font, Utf8TitlesDrawOneGlyphPerCharacter) {
  using gtr::render::detail::to_glyphs;
  EXPECT_EQ(to_glyphs("Nuevo M\xC3\xA9todo"), "Nuevo Metodo");
  EXPECT_EQ(to_glyphs("Oraci\xC3\xB3n \xC3\x97 2"), "Oracion ? 2");
  EXPECT_EQ(to_glyphs("\xE3\x82\xAE\xE3\x82\xBF\xE3\x83\xBC."), std::string(3, '?') + ".");  // ギター: three characters
  EXPECT_EQ(to_glyphs("cut \xC3"), "cut ?");
}
