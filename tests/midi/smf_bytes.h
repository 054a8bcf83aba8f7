// Builds Standard MIDI File bytes by hand for byte-level tests.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace gtr::test {

using Bytes = std::vector<std::uint8_t>;

inline void append(Bytes& out, const Bytes& more) { out.insert(out.end(), more.begin(), more.end()); }

inline Bytes be32(std::uint32_t v) {
  return {static_cast<std::uint8_t>(v >> 24), static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 8),
          static_cast<std::uint8_t>(v)};
}

// "MThd", length 6, format, track count, division (ticks per quarter, or SMPTE with the high bit).
inline Bytes mthd(int format, int tracks, int division) {
  Bytes b{'M', 'T', 'h', 'd', 0, 0, 0, 6};
  for (int v : {format, tracks, division}) {
    b.push_back(static_cast<std::uint8_t>(v >> 8));
    b.push_back(static_cast<std::uint8_t>(v));
  }
  return b;
}

// A chunk with the given 4-letter id; `declared` overrides the length field (for lying lengths).
inline Bytes chunk(const std::string& id, const Bytes& body, long long declared = -1) {
  Bytes b(id.begin(), id.end());
  append(b, be32(static_cast<std::uint32_t>(declared < 0 ? static_cast<long long>(body.size()) : declared)));
  append(b, body);
  return b;
}

inline Bytes mtrk(const Bytes& body, long long declared = -1) { return chunk("MTrk", body, declared); }

inline const Bytes kEndOfTrack{0x00, 0xFF, 0x2F, 0x00};

// Track body ending with End of Track.
inline Bytes with_eot(Bytes body) {
  append(body, kEndOfTrack);
  return body;
}

inline Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) append(out, p);
  return out;
}

}  // namespace gtr::test
