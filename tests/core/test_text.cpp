// Byte-level tests of the text decoding every reader uses (gtr/core/text.h).
#include <gtest/gtest.h>

#include <string>

#include "gtr/core/text.h"

using namespace gtr::text;

TEST(Text, ValidUtf8IsKeptAsItIs) {
  const std::string s = "Romance \xC3\xA9 \xE3\x82\xAE \xF0\x9F\x8E\xB8";  // é, ギ, 🎸
  const Decoded d = decode(s);
  EXPECT_EQ(d.encoding, Encoding::kUtf8);
  EXPECT_EQ(d.utf8, s);
}

TEST(Text, StrictUtf8RefusesOverlongsSurrogatesAndCutSequences) {
  EXPECT_TRUE(is_valid_utf8("plain ASCII"));
  EXPECT_FALSE(is_valid_utf8("\xC0\xAF"));          // overlong '/'
  EXPECT_FALSE(is_valid_utf8("\xE0\x80\xAF"));      // overlong, 3 bytes
  EXPECT_FALSE(is_valid_utf8("\xED\xA0\x80"));      // a surrogate, U+D800
  EXPECT_FALSE(is_valid_utf8("\xF4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(is_valid_utf8("caf\xC3"));           // cut in the middle
  EXPECT_EQ(valid_utf8_prefix("ab\xE9z"), 2u);
}

TEST(Text, Latin1TitleBecomesUtf8) {
  // ClassTab's Aguado: "Nuevo M\xe9todo"; E9 74 ("\xe9t") is a valid Shift-JIS kanji, but the
  // bytes are plausible Latin-1, and Latin-1 wins.
  const Decoded d = decode("Nuevo M\xe9todo para Guitarra");
  EXPECT_EQ(d.encoding, Encoding::kWindows1252);
  EXPECT_EQ(d.utf8, "Nuevo M\xC3\xA9todo para Guitarra");
  EXPECT_EQ(decode("Copyright \xa9 1998 by Ren\xe9").utf8, "Copyright \xC2\xA9 1998 by Ren\xC3\xA9");
  EXPECT_EQ(decode("Gr\xfc\xdf"
                   "e")
                .utf8,
            "Gr\xC3\xBC\xC3\x9F"
            "e");  // two accented letters in a row
}

TEST(Text, Windows1252PunctuationAndUnusedBytes) {
  EXPECT_EQ(decode("\x93quoted\x94 \x96 \x80").utf8, "\xE2\x80\x9Cquoted\xE2\x80\x9D \xE2\x80\x93 \xE2\x82\xAC");
  // 0x81 is unused in Windows-1252 (and alone it is no Shift-JIS either): U+FFFD, never a C1 control.
  EXPECT_EQ(decode("a\x81").utf8, "a\xEF\xBF\xBD");
}

TEST(Text, ShiftJisTitleBecomesUtf8) {
  // "ギター" (guitar): 83 4D 83 5E 81 5B. Kana lead bytes 0x81..0x83 are no Latin-1 text.
  const Decoded katakana = decode("\x83\x4D\x83\x5E\x81\x5B");
  EXPECT_EQ(katakana.encoding, Encoding::kShiftJis);
  EXPECT_EQ(katakana.utf8, "\xE3\x82\xAE\xE3\x82\xBF\xE3\x83\xBC");
  // "禁じられた遊び" (Jeux interdits), kanji and hiragana, after ASCII.
  const Decoded title = decode("Romance: \x8B\xD6\x82\xB6\x82\xE7\x82\xEA\x82\xBD\x97\x56\x82\xD1");
  EXPECT_EQ(title.encoding, Encoding::kShiftJis);
  EXPECT_EQ(title.utf8,
            "Romance: \xE7\xA6\x81\xE3\x81\x98\xE3\x82\x89\xE3\x82\x8C\xE3\x81\x9F\xE9\x81\x8A\xE3\x81\xB3");
}

TEST(Text, CyrillicAndBig5TitlesFoundInClassTab) {
  // amik_ace.mid's track name, Windows-1251: "Акустическая"
  const Decoded cyrillic = decode("\xC0\xEA\xF3\xF1\xF2\xE8\xF7\xE5\xF1\xEA\xE0\xFF");
  EXPECT_EQ(cyrillic.encoding, Encoding::kWindows1251);
  EXPECT_EQ(cyrillic.utf8,
            "\xD0\x90\xD0\xBA\xD1\x83\xD1\x81\xD1\x82\xD0\xB8\xD1\x87\xD0\xB5\xD1\x81\xD0\xBA\xD0\xB0\xD1\x8F");
  // cheung_bat_orchid.mid's, Big5: "蘭花草"
  const Decoded big5 = decode("Orchid \xC4\xF5\xAA\xE1\xAF\xF3");
  EXPECT_EQ(big5.encoding, Encoding::kBig5);
  EXPECT_EQ(big5.utf8, "Orchid \xE8\x98\xAD\xE8\x8A\xB1\xE8\x8D\x89");
}

TEST(Text, ControlsBecomeSpacesAndSingleLineFoldsThem) {
  EXPECT_EQ(decode(std::string("a\0b\x1b"
                               "c\td\n",
                               8))
                .utf8,
            "a b c\td\n");
  EXPECT_EQ(decode("\xEF\xBB\xBFtitle").utf8, "title");        // byte-order mark dropped
  EXPECT_EQ(decode("x\xEF\xBF\xBEy").utf8, "x\xEF\xBF\xBDy");  // U+FFFE, not a character
  EXPECT_EQ(single_line(std::string("  Oraci\xf3n por Todos\r(Prayer)\0\0", 30)), "Oraci\xC3\xB3n por Todos (Prayer)");
}

TEST(Text, TruncateKeepsWholeCharacters) {
  const std::string s = "ab\xC3\xA9\xE3\x82\xAE";  // a b é ギ
  EXPECT_EQ(truncate_utf8(s, 3), "ab");
  EXPECT_EQ(truncate_utf8(s, 4), "ab\xC3\xA9");
  EXPECT_EQ(truncate_utf8(s, 6), "ab\xC3\xA9");
  EXPECT_EQ(truncate_utf8(s, 100), s);
}

TEST(Text, ValidUtf8ReplacesOnlyTheBadBytes) {
  EXPECT_EQ(valid_utf8("ok \xC3\xA9"), "ok \xC3\xA9");
  EXPECT_EQ(valid_utf8("bad \xE9!"), "bad \xEF\xBF\xBD!");
}

TEST(Text, DeclaredEncodings) {
  EXPECT_EQ(convert_from("M\xe9todo", "ISO-8859-1"), "M\xC3\xA9todo");
  EXPECT_EQ(convert_from("\x83\x4D", "Shift_JIS"), "\xE3\x82\xAE");
  EXPECT_EQ(convert_from(std::string("\xFF\xFEz\0\xE9\0", 6), "UTF-16"), "z\xC3\xA9");  // little-endian by its mark
  EXPECT_EQ(convert_from("\xE9", "UTF-8"), std::nullopt);
  EXPECT_EQ(convert_from("x", "no-such-encoding"), std::nullopt);
}
