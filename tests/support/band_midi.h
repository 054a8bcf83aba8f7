// A band's MIDI file by hand, for the part-selection tests: format 1, 96 ticks per quarter at
// 120 bpm; track 0 names the piece, then one track per part, each note a quarter (0.5 s) long:
//   track 1 "Piano", channel 1, program 0 (Acoustic Grand Piano): C4 E4 G4 (60 64 67), together
//   track 2 "Bass", channel 2, program 33 (Electric Bass (finger)): A1 then E2 (33, 40)
//   track 3 "Lead", channel 3, program 27 (Electric Guitar (clean)): E4 G4 B4 (64 67 71), one by one
//   track 4 "Kit", channel 10 (drums): two hits of 36
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace gtr::test {

inline std::vector<std::uint8_t> band_midi() {
  using Bytes = std::vector<std::uint8_t>;
  auto chunk = [](const char* id, const Bytes& body) {
    Bytes b(id, id + 4);
    const auto n = static_cast<std::uint32_t>(body.size());
    for (int s : {24, 16, 8, 0}) b.push_back(static_cast<std::uint8_t>(n >> s));
    b.insert(b.end(), body.begin(), body.end());
    return b;
  };
  auto name = [](const std::string& s) {
    Bytes b{0x00, 0xFF, 0x03, static_cast<std::uint8_t>(s.size())};
    b.insert(b.end(), s.begin(), s.end());
    return b;
  };
  auto part = [&](const std::string& track_name, int channel, int program, std::initializer_list<int> pitches,
                  bool together) {
    Bytes b = name(track_name);
    const auto ch = static_cast<std::uint8_t>(channel);
    if (program >= 0)
      b.insert(b.end(), {0x00, static_cast<std::uint8_t>(0xC0 | ch), static_cast<std::uint8_t>(program)});
    if (together) {
      for (int p : pitches)
        b.insert(b.end(), {0x00, static_cast<std::uint8_t>(0x90 | ch), static_cast<std::uint8_t>(p), 90});
      bool first = true;
      for (int p : pitches) {
        b.insert(b.end(), {static_cast<std::uint8_t>(first ? 0x60 : 0x00), static_cast<std::uint8_t>(0x80 | ch),
                           static_cast<std::uint8_t>(p), 0});
        first = false;
      }
    } else {
      for (int p : pitches)
        b.insert(b.end(), {0x00, static_cast<std::uint8_t>(0x90 | ch), static_cast<std::uint8_t>(p), 90, 0x60,
                           static_cast<std::uint8_t>(0x80 | ch), static_cast<std::uint8_t>(p), 0});
    }
    b.insert(b.end(), {0x00, 0xFF, 0x2F, 0x00});
    return chunk("MTrk", b);
  };
  Bytes f = chunk("MThd", {0, 1, 0, 5, 0, 96});
  Bytes conductor = name("Band");
  conductor.insert(conductor.end(), {0x00, 0xFF, 0x2F, 0x00});
  for (const Bytes& c :
       {chunk("MTrk", conductor), part("Piano", 0, 0, {60, 64, 67}, true), part("Bass", 1, 33, {33, 40}, false),
        part("Lead", 2, 27, {64, 67, 71}, false), part("Kit", 9, -1, {36, 36}, false)})
    f.insert(f.end(), c.begin(), c.end());
  return f;
}

}  // namespace gtr::test
