#include "gtr/midi/smf_writer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <tuple>

namespace gtr::midi {
namespace {

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}
void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}
void put_vlq(std::vector<std::uint8_t>& out, std::uint32_t v) {
  v &= 0x0FFFFFFFu;  // 28 bits: the longest delta an SMF can hold
  std::uint8_t buf[4];
  int n = 0;
  do {
    buf[n++] = static_cast<std::uint8_t>(v & 0x7F);
    v >>= 7;
  } while (v != 0);
  while (n-- > 0) out.push_back(static_cast<std::uint8_t>(buf[n] | (n > 0 ? 0x80 : 0)));
}

struct Event {
  std::int64_t tick;
  int order;  // at one tick: note-offs (0) before note-ons (1), so a repeated pitch re-attacks
  std::uint8_t status, data1, data2;
};

}  // namespace

std::vector<std::uint8_t> write_smf(const Score& score, int ticks_per_quarter) {
  if (ticks_per_quarter < 1 || ticks_per_quarter > 0x7FFF)
    throw std::invalid_argument("write_smf: ticks_per_quarter must be in 1..32767");
  const double bpm = (!score.tempo.empty() && score.tempo.front().bpm > 0.0) ? score.tempo.front().bpm : 120.0;
  const auto us_per_quarter = static_cast<std::uint32_t>(std::clamp(std::lround(60e6 / bpm), 1L, 0xFFFFFFL));
  const double ticks_per_s = ticks_per_quarter * 1e6 / us_per_quarter;
  auto to_tick = [&](double s) { return static_cast<std::int64_t>(std::llround(std::max(0.0, s) * ticks_per_s)); };

  int track_count = 1;
  for (const Note& n : score.notes) track_count = std::max(track_count, std::clamp(n.track, 0, 0xFFFF) + 1);
  std::vector<std::vector<Event>> events(static_cast<std::size_t>(track_count));
  for (const Note& n : score.notes) {
    const auto pitch = static_cast<std::uint8_t>(std::clamp(n.pitch, 0, 127));
    const auto velocity = static_cast<std::uint8_t>(std::clamp(n.velocity, 1, 127));
    const auto channel = static_cast<std::uint8_t>(std::clamp(n.channel, 0, 15));
    const std::int64_t on = to_tick(n.onset_s);
    const std::int64_t off = std::max(on + 1, to_tick(n.onset_s + n.duration_s));
    auto& list = events[static_cast<std::size_t>(std::clamp(n.track, 0, 0xFFFF))];
    list.push_back({on, 1, static_cast<std::uint8_t>(0x90 | channel), pitch, velocity});
    list.push_back({off, 0, static_cast<std::uint8_t>(0x90 | channel), pitch, 0});  // velocity 0 = note-off
  }

  std::vector<std::uint8_t> out;
  out.insert(out.end(), {'M', 'T', 'h', 'd'});
  put32(out, 6);
  put16(out, track_count == 1 ? 0 : 1);
  put16(out, static_cast<std::uint16_t>(track_count));
  put16(out, static_cast<std::uint16_t>(ticks_per_quarter));

  for (std::size_t t = 0; t < events.size(); ++t) {
    auto& list = events[t];
    std::stable_sort(list.begin(), list.end(), [](const Event& a, const Event& b) {
      return std::tie(a.tick, a.order) < std::tie(b.tick, b.order);
    });
    std::vector<std::uint8_t> body;
    if (t == 0) {
      if (!score.title.empty()) {
        body.insert(body.end(), {0x00, 0xFF, 0x03});
        put_vlq(body, static_cast<std::uint32_t>(score.title.size()));
        body.insert(body.end(), score.title.begin(), score.title.end());
      }
      body.insert(body.end(), {0x00, 0xFF, 0x51, 0x03});
      body.push_back(static_cast<std::uint8_t>(us_per_quarter >> 16));
      body.push_back(static_cast<std::uint8_t>(us_per_quarter >> 8));
      body.push_back(static_cast<std::uint8_t>(us_per_quarter));
    }
    std::int64_t tick = 0;
    std::uint8_t running = 0;  // running status: repeat statuses are left out
    for (const Event& e : list) {
      // Deltas beyond 28 bits are split by empty sysex escapes (F7, length 0), which carry no data.
      std::int64_t delta = e.tick - tick;
      while (delta > 0x0FFFFFFF) {
        put_vlq(body, 0x0FFFFFFF);
        body.insert(body.end(), {0xF7, 0x00});
        delta -= 0x0FFFFFFF;
        running = 0;  // some readers cancel running status after sysex
      }
      put_vlq(body, static_cast<std::uint32_t>(delta));
      if (e.status != running) body.push_back(e.status);
      running = e.status;
      body.push_back(e.data1);
      body.push_back(e.data2);
      tick = e.tick;
    }
    // End of Track at the score's length, so trailing silence survives a round trip.
    const std::int64_t end = std::max(tick, to_tick(score.length_s));
    put_vlq(body, static_cast<std::uint32_t>(std::min<std::int64_t>(end - tick, 0x0FFFFFFF)));
    body.insert(body.end(), {0xFF, 0x2F, 0x00});
    out.insert(out.end(), {'M', 'T', 'r', 'k'});
    put32(out, static_cast<std::uint32_t>(body.size()));
    out.insert(out.end(), body.begin(), body.end());
  }
  return out;
}

}  // namespace gtr::midi
