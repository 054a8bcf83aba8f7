// Compressed MusicXML (.mxl): zip archives built here (stored and deflated entries), the
// container's rootfile, bad archives named by byte offset, mutated bytes, and an .mxl that
// MuseScore 3 writes (when installed).
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "gtr/core/error.h"
#include "gtr/tabs/musicxml.h"

namespace fs = std::filesystem;

namespace {

const char* kScore = R"(<?xml version="1.0" encoding="UTF-8"?>
<score-partwise version="3.1"><part-list><score-part id="P1"><part-name>G</part-name></score-part></part-list>
<part id="P1"><measure number="1"><attributes><divisions>2</divisions></attributes><sound tempo="60"/>
<note><pitch><step>C</step><octave>4</octave></pitch><duration>2</duration>
  <notations><technical><fingering>1</fingering><string>2</string><fret>1</fret></technical></notations></note>
<note><pitch><step>A</step><octave>3</octave></pitch><duration>4</duration>
  <notations><technical><fingering>3</fingering><string>4</string><fret>7</fret></technical></notations></note>
</measure></part></score-partwise>
)";

const char* kContainer = R"(<?xml version="1.0" encoding="UTF-8"?>
<container><rootfiles>
<rootfile full-path="pages/score.pdf" media-type="application/pdf"/>
<rootfile full-path="music/score.xml" media-type="application/vnd.recordare.musicxml+xml"/>
</rootfiles></container>
)";

// A minimal zip writer (the reader's counterpart, for tests only).
class ZipBuilder {
 public:
  void add(const std::string& name, const std::string& data, bool compress = true) {
    std::string packed = data;
    if (compress) {
      z_stream z{};
      deflateInit2(&z, 9, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
      packed.assign(deflateBound(&z, static_cast<uLong>(data.size())) + 16, '\0');
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
      z.avail_in = static_cast<uInt>(data.size());
      z.next_out = reinterpret_cast<Bytef*>(packed.data());
      z.avail_out = static_cast<uInt>(packed.size());
      ::deflate(&z, Z_FINISH);
      packed.resize(z.total_out);
      deflateEnd(&z);
    }
    const auto crc = static_cast<std::uint32_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
    const auto at = static_cast<std::uint32_t>(body_.size());
    const std::uint16_t method = compress ? 8 : 0;
    put32(body_, 0x04034b50), put16(body_, 20), put16(body_, 0), put16(body_, method), put32(body_, 0);
    put32(body_, crc), put32(body_, static_cast<std::uint32_t>(packed.size())),
        put32(body_, static_cast<std::uint32_t>(data.size()));
    put16(body_, static_cast<std::uint16_t>(name.size())), put16(body_, 0);
    body_ += name + packed;
    put32(dir_, 0x02014b50), put16(dir_, 20), put16(dir_, 20), put16(dir_, 0), put16(dir_, method), put32(dir_, 0);
    put32(dir_, crc), put32(dir_, static_cast<std::uint32_t>(packed.size())),
        put32(dir_, static_cast<std::uint32_t>(data.size()));
    put16(dir_, static_cast<std::uint16_t>(name.size())), put16(dir_, 0), put16(dir_, 0), put16(dir_, 0),
        put16(dir_, 0);
    put32(dir_, 0), put32(dir_, at);
    dir_ += name;
    ++count_;
  }
  std::string bytes() const {
    std::string out = body_ + dir_;
    put32(out, 0x06054b50), put16(out, 0), put16(out, 0), put16(out, count_), put16(out, count_);
    put32(out, static_cast<std::uint32_t>(dir_.size())), put32(out, static_cast<std::uint32_t>(body_.size())),
        put16(out, 0);
    return out;
  }

 private:
  static void put16(std::string& s, std::uint16_t v) {
    s += static_cast<char>(v & 0xFF), s += static_cast<char>(v >> 8);
  }
  static void put32(std::string& s, std::uint32_t v) {
    put16(s, static_cast<std::uint16_t>(v & 0xFFFF)), put16(s, static_cast<std::uint16_t>(v >> 16));
  }
  std::string body_, dir_;
  std::uint16_t count_ = 0;
};

std::string mxl(bool deflate = true) {
  ZipBuilder z;
  z.add("mimetype", "application/vnd.recordare.musicxml", false);
  z.add("META-INF/container.xml", kContainer, deflate);
  z.add("pages/score.pdf", "%PDF-1.4 not really", deflate);
  z.add("music/score.xml", kScore, deflate);
  return z.bytes();
}

std::string message(const std::string& bytes) {
  try {
    gtr::tabs::read_mxl(bytes, "t.mxl");
  } catch (const gtr::InputError& e) {
    return e.what();
  }
  return "no error";
}

void expect_same(const gtr::Score& a, const gtr::Score& b) {
  ASSERT_EQ(a.notes.size(), b.notes.size());
  for (std::size_t i = 0; i < a.notes.size(); ++i) {
    EXPECT_EQ(a.notes[i].pitch, b.notes[i].pitch) << i;
    EXPECT_NEAR(a.notes[i].onset_s, b.notes[i].onset_s, 1e-9) << i;
    EXPECT_NEAR(a.notes[i].duration_s, b.notes[i].duration_s, 1e-9) << i;
    EXPECT_EQ(a.notes[i].string, b.notes[i].string) << i;
    EXPECT_EQ(a.notes[i].fret, b.notes[i].fret) << i;
    EXPECT_EQ(a.notes[i].finger, b.notes[i].finger) << i;
  }
}

}  // namespace

TEST(Mxl, ReadsTheContainersMusicXmlRootfile) {
  const gtr::Score plain = gtr::tabs::read_musicxml(kScore, "score.xml");
  ASSERT_EQ(plain.notes.size(), 2u);
  EXPECT_EQ(plain.notes[1].fret, 7);
  for (bool deflate : {true, false}) {
    const gtr::Score s = gtr::tabs::read_mxl(mxl(deflate), "t.mxl");
    expect_same(plain, s);
  }
}

TEST(Mxl, FileReaderDetectsTheZipSignature) {
  const fs::path p = fs::temp_directory_path() / ("gtr_mxl_" + std::to_string(::getpid()) + ".xml");
  {
    std::ofstream f(p, std::ios::binary);
    f << mxl();
  }
  const gtr::Score s = gtr::tabs::read_musicxml_file(p.string());
  fs::remove(p);
  expect_same(gtr::tabs::read_musicxml(kScore, "score.xml"), s);
}

TEST(Mxl, WithoutAContainerTheOneXmlFile) {
  ZipBuilder one;
  one.add("score.musicxml", kScore);
  EXPECT_EQ(gtr::tabs::read_mxl(one.bytes(), "t.mxl").notes.size(), 2u);
  ZipBuilder two;
  two.add("a.xml", kScore);
  two.add("b.xml", kScore);
  EXPECT_NE(message(two.bytes()).find("no META-INF/container.xml and more than one .xml file"), std::string::npos);
}

TEST(Mxl, BadArchivesNameTheFileEntryAndOffset) {
  EXPECT_EQ(message("PK"), "t.mxl: byte 0: not a zip archive (too short)");
  EXPECT_EQ(message(std::string(40, 'x')), "t.mxl: byte 0: not a zip archive (no end of central directory record)");
  // The score's bytes changed after packing: the CRC catches it.
  {
    ZipBuilder z;
    z.add("META-INF/container.xml", kContainer, false);
    z.add("music/score.xml", kScore, false);
    std::string b = z.bytes();
    const std::size_t at = b.find("<score-partwise");
    b[at + 1] = 'S';
    EXPECT_NE(message(b).find("t.mxl: music/score.xml: byte "), std::string::npos) << message(b);
    EXPECT_NE(message(b).find("CRC-32 mismatch"), std::string::npos);
  }
  // Cut inside the deflated score: the end record is gone.
  {
    const std::string b = mxl();
    EXPECT_NE(message(b.substr(0, b.size() / 2)).find("no end of central directory record"), std::string::npos);
  }
  // Deflate data garbled.
  {
    ZipBuilder z;
    z.add("META-INF/container.xml", kContainer);
    z.add("music/score.xml", kScore);
    std::string b = z.bytes();
    const std::size_t at = b.find("music/score.xml") + 15;  // first byte of the deflate stream
    for (std::size_t k = 0; k < 8; ++k) b[at + k] = '\xFF';
    const std::string m = message(b);
    EXPECT_NE(m.find("t.mxl: music/score.xml: byte "), std::string::npos) << m;
  }
  // The container names a missing file.
  {
    ZipBuilder z;
    z.add("META-INF/container.xml", kContainer);
    EXPECT_EQ(message(z.bytes()), "t.mxl: META-INF/container.xml names 'music/score.xml', which is not in the archive");
  }
  // Bad XML in the score: the entry and the line.
  {
    ZipBuilder z;
    z.add("META-INF/container.xml", kContainer);
    z.add("music/score.xml", "<score-partwise>\n<part>\n</measure>");
    EXPECT_EQ(message(z.bytes()), "t.mxl: music/score.xml: line 3: </measure> closes <part>");
  }
  // An unsupported method (12 = bzip2) in the central directory.
  {
    ZipBuilder z;
    z.add("META-INF/container.xml", kContainer, false);
    std::string b = z.bytes();
    const std::size_t dir = b.find("PK\x01\x02");
    b[dir + 10] = 12;
    EXPECT_NE(message(b).find("compression method 12 is not supported"), std::string::npos) << message(b);
  }
}

TEST(Mxl, MutatedBytesNeverCrash) {
  const std::string base = mxl();
  std::mt19937 rng(7);
  for (int round = 0; round < 3000; ++round) {
    std::string t = base;
    for (int k = 0, n = 1 + static_cast<int>(rng() % 4); k < n; ++k) {
      std::size_t at = rng() % t.size();
      switch (rng() % 3) {
        case 0:
          t[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          t.erase(at, 1 + rng() % 8);
          break;
        default:
          t.insert(at, 1, static_cast<char>(rng() % 256));
          break;
      }
      if (t.empty()) t = "P";
    }
    try {
      gtr::Score s = gtr::tabs::read_mxl(t, "fuzz.mxl");
      for (auto& n : s.notes) EXPECT_GE(n.duration_s, 0.0);
    } catch (const gtr::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("fuzz.mxl: ", 0), 0u) << e.what();
    }
  }
}

// MuseScore 3 writes .mxl; we read it and get what its uncompressed export gives.
TEST(Mxl, ReadsMuseScoresMxl) {
  if (std::system("command -v mscore3 > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "mscore3 not installed (Debian package musescore3); skipping the MuseScore .mxl test";
  const fs::path dir = fs::temp_directory_path() / ("gtr_mscore_mxl_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_all);
  {
    std::ofstream f(dir / "in.musicxml");
    f << kScore;
  }
  const std::string env =
      "QT_QPA_PLATFORM=offscreen XDG_RUNTIME_DIR='" + dir.string() + "' HOME='" + dir.string() + "' ";
  for (const char* out : {"out.mxl", "out.musicxml"})
    ASSERT_EQ(std::system((env + "mscore3 -o '" + (dir / out).string() + "' '" + (dir / "in.musicxml").string() +
                           "' > /dev/null 2>&1")
                              .c_str()),
              0);
  std::ifstream f(dir / "out.mxl", std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  ASSERT_EQ(bytes.compare(0, 4, "PK\x03\x04"), 0) << "MuseScore's .mxl is not a zip";
  const gtr::Score from_mxl = gtr::tabs::read_musicxml_file((dir / "out.mxl").string());
  const gtr::Score from_xml = gtr::tabs::read_musicxml_file((dir / "out.musicxml").string());
  expect_same(from_xml, from_mxl);
  const gtr::Score ours = gtr::tabs::read_musicxml(kScore, "in.musicxml");
  ASSERT_EQ(from_mxl.notes.size(), ours.notes.size());
  for (std::size_t i = 0; i < ours.notes.size(); ++i) {
    EXPECT_EQ(from_mxl.notes[i].pitch, ours.notes[i].pitch);
    EXPECT_NEAR(from_mxl.notes[i].onset_s, ours.notes[i].onset_s, 1e-6);
    EXPECT_EQ(from_mxl.notes[i].finger, ours.notes[i].finger);
  }
  fs::remove_all(dir);
}
