// Standard MIDI File reader. Two passes: (1) walk the chunks and every track's events, collecting
// notes in ticks and the tempo events; (2) turn ticks into seconds through the tempo map.
//
// Every read goes through Cursor, which never looks past the end of the buffer; nothing is sized
// by a count or length read from the file (containers grow only with what the bytes really hold).
#include "gtr/midi/smf_reader.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <system_error>
#include <utility>

#include "gtr/core/error.h"
#include "gtr/core/text.h"

namespace gtr::midi {
namespace {

constexpr std::int64_t kDefaultUsPerQuarter = 500000;  // 120 bpm, the SMF default
constexpr int kDrumChannel = 9;                        // channel 10 as users count

// Bounds-checked reader over [pos, end) of the whole file buffer; offsets stay file offsets so
// that errors and warnings can name them.
struct Cursor {
  std::span<const std::uint8_t> bytes;
  std::size_t pos = 0;
  std::size_t end = 0;  // one past the last byte this cursor may read (<= bytes.size())

  bool done() const { return pos >= end; }
  std::size_t left() const { return pos < end ? end - pos : 0; }
  std::uint8_t peek() const { return bytes[pos]; }  // caller checks !done()
  std::uint8_t take() { return bytes[pos++]; }      // caller checks !done()

  // Variable-length quantity: at most 4 bytes (28 bits) by the spec. nullopt when the data ends
  // inside it. A fifth continuation byte is refused rather than read on (it would overflow).
  std::optional<std::uint32_t> vlq(bool& too_long) {
    too_long = false;
    std::uint32_t value = 0;
    for (int i = 0; i < 4; ++i) {
      if (done()) return std::nullopt;
      const std::uint8_t b = take();
      value = (value << 7) | (b & 0x7Fu);
      if ((b & 0x80u) == 0) return value;
    }
    too_long = true;
    return value;
  }
};

std::uint32_t be32(std::span<const std::uint8_t> b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) | (std::uint32_t{b[at + 2]} << 8) |
         std::uint32_t{b[at + 3]};
}
std::uint16_t be16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>((b[at] << 8) | b[at + 1]);
}
std::uint32_t le32(std::span<const std::uint8_t> b, std::size_t at) {
  return (std::uint32_t{b[at + 3]} << 24) | (std::uint32_t{b[at + 2]} << 16) | (std::uint32_t{b[at + 1]} << 8) |
         std::uint32_t{b[at]};
}
bool id_is(std::span<const std::uint8_t> b, std::size_t at, const char* id) {
  return b.size() >= at + 4 && std::equal(id, id + 4, b.begin() + static_cast<std::ptrdiff_t>(at));
}

std::string hex_byte(unsigned v) {
  static constexpr char digits[] = "0123456789ABCDEF";
  return std::string("0x") + digits[(v >> 4) & 0xF] + digits[v & 0xF];
}

// Collects warnings, folding repeats of one kind (e.g. thousands of stray F8 bytes) into a
// single line so that a hostile file cannot grow the list without bound.
class Warnings {
 public:
  void add(const std::string& kind, const std::string& message) {
    auto [it, fresh] = index_.try_emplace(kind, lines_.size());
    if (fresh) {
      lines_.push_back({message, 1});
    } else {
      ++lines_[it->second].count;
    }
  }
  std::vector<std::string> lines() const {
    std::vector<std::string> out;
    for (const auto& l : lines_)
      out.push_back(l.count > 1 ? l.text + " (" + std::to_string(l.count) + " times)" : l.text);
    return out;
  }

 private:
  struct Line {
    std::string text;
    std::size_t count;
  };
  std::vector<Line> lines_;
  std::map<std::string, std::size_t> index_;
};

struct RawNote {
  std::int64_t on_tick = 0;
  std::int64_t off_tick = 0;
  int pitch = 0;
  int velocity = 0;
  int channel = 0;
};

struct TempoEvent {
  std::int64_t tick = 0;
  std::int64_t us_per_quarter = kDefaultUsPerQuarter;
};

struct ProgramEvent {
  std::int64_t tick = 0;
  int channel = 0;
  int program = 0;
};

struct Track {
  int index = 0;     // 0-based among the MTrk chunks
  std::string name;  // first non-empty Track Name, decoded to UTF-8
  std::vector<RawNote> notes;
  std::vector<TempoEvent> tempo;
  std::vector<ProgramEvent> programs;
  std::int64_t end_tick = 0;  // End of Track, or the last event when it is missing
};

// Parses one MTrk body in [cur.pos, cur.end). Tolerant: a defect ends the track (keeping what was
// read) or is skipped, always with a warning; it never throws.
class TrackParser {
 public:
  TrackParser(std::span<const std::uint8_t> bytes, const std::string& source, Warnings& warnings,
              std::optional<std::string>& title)
      : bytes_(bytes), source_(source), warnings_(warnings), title_(title) {}

  Track parse(Cursor cur, int index) {
    index_ = index;
    Track track;
    track.index = index;
    const std::string where = source_ + ": track " + std::to_string(index) + ": byte ";
    std::int64_t tick = 0;
    std::uint8_t running = 0;          // last channel status; kept across meta and sysex (real files rely on it)
    bool after_meta_or_sysex = false;  // only to say so when a file relies on that
    // Open notes per (channel, pitch), oldest first: a note-off ends the oldest (FIFO).
    OpenNotes open;
    bool ended = false;

    while (!cur.done()) {
      const std::size_t event_at = cur.pos;
      bool too_long = false;
      const auto delta = cur.vlq(too_long);
      if (!delta) {
        warn("truncated", where + std::to_string(event_at) + ": data ends inside a delta time");
        break;
      }
      if (too_long) {
        warn("vlq", where + std::to_string(event_at) + ": delta time longer than 4 bytes; rest of track skipped");
        break;
      }
      tick += *delta;  // int64: at most 2^28 per event, so no overflow for any buffer that fits in memory
      if (cur.done()) {
        warn("truncated", where + std::to_string(event_at) + ": data ends after a delta time");
        break;
      }

      const std::size_t status_at = cur.pos;
      std::uint8_t status = cur.peek();
      if (status >= 0x80) {
        cur.take();
      } else if (running != 0) {
        status = running;  // running status: this byte is the first data byte
        if (after_meta_or_sysex)
          warn("running-after-meta",
               where + std::to_string(status_at) +
                   ": running status after a meta or sysex event (the spec cancels it there); kept");
      } else {
        warn("no-status", where + std::to_string(status_at) + ": data byte " + hex_byte(status) +
                              " without a status; rest of track skipped");
        break;
      }

      after_meta_or_sysex = status >= 0xF0;
      if (status < 0xF0) {
        running = status;
        if (!channel_message(cur, status, status_at, tick, where, open, track)) break;
        continue;
      }
      if (status == 0xFF) {
        if (!meta_event(cur, status_at, tick, where, track, ended)) break;
        continue;
      }
      if (status == 0xF0 || status == 0xF7) {
        if (!sysex(cur, status_at, where)) break;
        continue;
      }

      // F1..FE (not F7, FF): system common / real-time messages, which an SMF may not hold. Skip
      // them by their MIDI 1.0 data length; running status is kept, as a player would.
      const int data_length = status == 0xF2 ? 2 : (status == 0xF1 || status == 0xF3) ? 1 : 0;
      for (int i = 0; i < data_length && !cur.done() && cur.peek() < 0x80; ++i) cur.take();
      warn("illegal-" + std::to_string(status), where + std::to_string(status_at) + ": system message " +
                                                    hex_byte(status) + " is not allowed in a file, skipped");
    }

    if (!ended) warn("no-eot", source_ + ": track " + std::to_string(index) + ": no End of Track event");
    track.end_tick = tick;
    // Notes still sounding end with the track.
    for (auto& [key, queue] : open) {
      for (RawNote& n : queue) {
        n.off_tick = tick;
        track.notes.push_back(n);
      }
    }
    if (std::any_of(open.begin(), open.end(), [](const auto& kv) { return !kv.second.empty(); }))
      warn("open-at-end",
           source_ + ": track " + std::to_string(index) + ": notes still on at the end of the track end there");
    return track;
  }

  // A channel message after its status byte: a note opens or ends (note-off or velocity 0: the
  // oldest open note of its pitch and channel, FIFO), a program change is kept. False: the track
  // ends here (the message was cut short).
  using OpenNotes = std::map<int, std::deque<RawNote>>;
  bool channel_message(Cursor& cur, std::uint8_t status, std::size_t status_at, std::int64_t tick,
                       const std::string& where, OpenNotes& open, Track& track) {
    const int kind = status & 0xF0;
    const int channel = status & 0x0F;
    const int length = (kind == 0xC0 || kind == 0xD0) ? 1 : 2;
    std::array<int, 2> data{0, 0};
    for (int i = 0; i < length; ++i) {
      if (cur.done() || cur.peek() >= 0x80) {
        warn("short-message", where + std::to_string(status_at) + ": channel message " + hex_byte(status) +
                                  " cut short; rest of track skipped");
        return false;
      }
      data[static_cast<std::size_t>(i)] = cur.take();
    }
    if (kind == 0xC0) track.programs.push_back({tick, channel, data[0]});
    if (kind == 0x90 && data[1] > 0) {
      RawNote n;
      n.on_tick = tick;
      n.pitch = data[0];
      n.velocity = data[1];
      n.channel = channel;
      open[(channel << 7) | data[0]].push_back(n);
    } else if (kind == 0x80 || kind == 0x90) {  // note-off, or note-on with velocity 0
      auto it = open.find((channel << 7) | data[0]);
      if (it == open.end() || it->second.empty()) {
        warn("stray-off", where + std::to_string(status_at) + ": note-off without a sounding note, ignored");
      } else {
        RawNote n = it->second.front();
        it->second.pop_front();
        n.off_tick = tick;
        track.notes.push_back(n);
      }
    }
    return true;
  }

  // A meta event after its FF: type, length, data. False: the track ends here (End of Track, or a
  // length cut off; `ended` says whether it was the End of Track).
  bool meta_event(Cursor& cur, std::size_t status_at, std::int64_t tick, const std::string& where, Track& track,
                  bool& ended) {
    if (cur.done()) {
      warn("truncated", where + std::to_string(status_at) + ": data ends inside a meta event");
      return false;
    }
    const std::uint8_t type = cur.take();
    bool too_long = false;
    const auto length = cur.vlq(too_long);
    if (!length || too_long) {
      // Typically a file cut in its final End of Track (FF 2F without the 00).
      warn("truncated", where + std::to_string(status_at) + ": meta event " + hex_byte(type) +
                            " has no complete length; track ends here");
      if (type == 0x2F) ended = true;
      return false;
    }
    const std::size_t data_at = cur.pos;
    std::size_t n = *length;
    if (n > cur.left()) {
      warn("truncated", where + std::to_string(status_at) + ": meta event runs past the end of the track");
      n = cur.left();
    }
    cur.pos += n;
    if (type == 0x2F) {
      ended = true;
      return false;
    }
    meta(type, data_at, n, tick, track, where + std::to_string(status_at));
    return true;
  }

  // A sysex (F0) or an escape (F7) after its status: length, then raw bytes, skipped. False: the
  // track ends here.
  bool sysex(Cursor& cur, std::size_t status_at, const std::string& where) {
    bool too_long = false;
    const auto length = cur.vlq(too_long);
    if (!length || too_long) {
      warn("truncated", where + std::to_string(status_at) + ": sysex length incomplete; track ends here");
      return false;
    }
    if (*length > cur.left()) {
      warn("truncated", where + std::to_string(status_at) + ": sysex runs past the end of the track");
      cur.pos = cur.end;
      return false;
    }
    cur.pos += *length;
    return true;
  }

 private:
  void warn(const std::string& kind, const std::string& message) {
    // One line per kind and track: keeps the first offset without flooding.
    warnings_.add(kind + "@" + std::to_string(index_), message);
  }

  void meta(std::uint8_t type, std::size_t data_at, std::size_t n, std::int64_t tick, Track& track,
            const std::string& where) {
    const auto bytes = bytes_;
    if (type == 0x51) {  // Set Tempo: microseconds per quarter note, 24 bits
      if (n < 3) {
        warn("tempo", where + ": Set Tempo shorter than 3 bytes, ignored");
        return;
      }
      const std::int64_t us = (std::int64_t{bytes[data_at]} << 16) | (std::int64_t{bytes[data_at + 1]} << 8) |
                              std::int64_t{bytes[data_at + 2]};
      if (us == 0) {
        warn("tempo", where + ": Set Tempo of 0 microseconds per quarter, ignored");
        return;
      }
      track.tempo.push_back({tick, us});
    } else if (type == 0x03) {  // Sequence/Track Name: the first one names the piece
      // Decoded here, once: the SMF leaves the encoding open; Latin-1 and Shift-JIS are common.
      const std::string name = text::single_line({reinterpret_cast<const char*>(bytes.data()) + data_at, n});
      if (!name.empty() && track.name.empty()) track.name = name;
      if (!name.empty() && !title_) title_ = name;
    } else if (type == 0x54) {
      warn("smpte-offset", where + ": SMPTE Offset meta event not applied to onsets");
    }
  }

 private:
  std::span<const std::uint8_t> bytes_;
  const std::string& source_;
  Warnings& warnings_;
  std::optional<std::string>& title_;
  int index_ = 0;
};

// Tick -> seconds for metrical time (ticks per quarter) through a tempo map; segments are sorted
// by tick, the first starting at tick 0.
class TempoMap {
 public:
  TempoMap(std::vector<TempoEvent> events, int ticks_per_quarter, double start_s = 0.0,
           std::int64_t initial_us = kDefaultUsPerQuarter)
      : tpq_(ticks_per_quarter) {
    // Stable: several tempo events at one tick -> the last in file order wins.
    std::stable_sort(events.begin(), events.end(),
                     [](const TempoEvent& a, const TempoEvent& b) { return a.tick < b.tick; });
    segments_.push_back({0, start_s, initial_us});
    for (const TempoEvent& e : events) {
      Segment& last = segments_.back();
      if (e.tick == last.tick) {
        last.us_per_quarter = e.us_per_quarter;
        continue;
      }
      segments_.push_back({e.tick, seconds(e.tick), e.us_per_quarter});
    }
  }

  double seconds(std::int64_t tick) const {
    auto it = std::upper_bound(segments_.begin(), segments_.end(), tick,
                               [](std::int64_t t, const Segment& s) { return t < s.tick; });
    const Segment& s = *std::prev(it);  // segments_[0].tick == 0 <= tick
    // double: a huge tick count times a slow tempo would overflow integer microseconds.
    return s.start_s + static_cast<double>(tick - s.tick) * static_cast<double>(s.us_per_quarter) /
                           (1e6 * static_cast<double>(tpq_));
  }

  std::int64_t us_at_end() const { return segments_.back().us_per_quarter; }

  void append_to(std::vector<TempoChange>& out) const {
    for (const Segment& s : segments_) {
      const double bpm = 60e6 / static_cast<double>(s.us_per_quarter);
      if (!out.empty() && out.back().time_s == s.start_s) {
        out.back().bpm = bpm;
      } else if (out.empty() || out.back().bpm != bpm) {
        out.push_back({s.start_s, bpm});
      }
    }
  }

 private:
  struct Segment {
    std::int64_t tick;
    double start_s;
    std::int64_t us_per_quarter;
  };
  int tpq_;
  std::vector<Segment> segments_;
};

struct Header {
  int format = 0;
  int declared_tracks = 0;
  std::uint16_t division = 0;
  std::size_t smf_begin = 0;  // offset of "MThd" (not 0 inside an RMID wrapper)
  std::size_t smf_end = 0;
  std::size_t chunks_at = 0;  // first chunk after the header
};

// RIFF-wrapped MIDI (.rmi): "RIFF" size "RMID", then a "data" chunk holding the SMF.
std::optional<std::pair<std::size_t, std::size_t>> find_rmid(std::span<const std::uint8_t> b) {
  if (!(id_is(b, 0, "RIFF") && id_is(b, 8, "RMID"))) return std::nullopt;
  std::size_t at = 12;
  while (b.size() >= at + 8) {
    const std::size_t length = le32(b, at + 4);
    if (id_is(b, at, "data")) return std::make_pair(at + 8, std::min(b.size(), at + 8 + length));
    if (length > b.size() - at - 8) break;
    at += 8 + length + (length & 1);  // RIFF chunks are padded to even sizes
  }
  return std::nullopt;
}

Header read_header(std::span<const std::uint8_t> b, const std::string& source, Warnings& warnings) {
  Header h;
  h.smf_end = b.size();
  if (b.empty()) throw InputError::at_byte(source, 0, "empty file, not a Standard MIDI File");
  if (auto rmid = find_rmid(b)) {
    h.smf_begin = rmid->first;
    h.smf_end = rmid->second;
  }
  const std::size_t at = h.smf_begin;
  if (!id_is(b, at, "MThd") || at + 4 > h.smf_end)
    throw InputError::at_byte(source, at, "not a Standard MIDI File (no MThd header)");
  if (h.smf_end - at < 8) throw InputError::at_byte(source, at + 4, "header too short: no chunk length");
  const std::uint32_t length = be32(b, at + 4);
  if (length < 6)
    throw InputError::at_byte(source, at + 4, "header too short: length " + std::to_string(length) + ", need 6");
  if (h.smf_end - at - 8 < 6) throw InputError::at_byte(source, h.smf_end, "header too short: file ends inside MThd");
  h.format = be16(b, at + 8);
  h.declared_tracks = be16(b, at + 10);
  h.division = be16(b, at + 12);
  const std::size_t header_left = h.smf_end - at - 8;
  if (length > header_left) {
    warnings.add("header-length", source + ": byte " + std::to_string(at + 4) + ": MThd length " +
                                      std::to_string(length) + " runs past the end of the file");
    h.chunks_at = h.smf_end;
  } else {
    h.chunks_at = at + 8 + length;  // a longer header is allowed: the extra bytes are skipped
  }
  if (h.format > 2) {
    warnings.add("format", source + ": byte " + std::to_string(at + 8) + ": unknown format " +
                               std::to_string(h.format) + ", read as format 1");
    h.format = 1;
  }
  if (h.division & 0x8000) {
    const int fps = -static_cast<int>(static_cast<std::int8_t>(h.division >> 8));
    const int ticks_per_frame = h.division & 0xFF;
    if (!(fps == 24 || fps == 25 || fps == 29 || fps == 30) || ticks_per_frame == 0)
      throw InputError::at_byte(source, at + 12,
                                "bad SMPTE time division " + std::to_string(fps) + " frames/s x " +
                                    std::to_string(ticks_per_frame) + " ticks/frame");
  } else if (h.division == 0) {
    throw InputError::at_byte(source, at + 12, "time division of 0 ticks per quarter note");
  }
  return h;
}

std::string stem_of(const std::string& source) {
  return text::single_line(std::filesystem::path(source).stem().string());
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Every (track, channel) with notes, with its program (see the header) and note range.
std::vector<Part> find_parts(const std::vector<Track>& tracks, int format) {
  // Program changes per channel, by tick (file order among equal ticks: the last one wins). Channels
  // are shared by the tracks of formats 0 and 1 (a conductor track often sets them); in format 2
  // each sequence has its own.
  std::map<std::pair<int, int>, std::vector<std::pair<std::int64_t, int>>> programs;  // (track or -1, channel)
  for (const Track& tr : tracks)
    for (const ProgramEvent& e : tr.programs)
      programs[{format == 2 ? tr.index : -1, e.channel}].push_back({e.tick, e.program});
  for (auto& [key, list] : programs)
    std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Part> parts;
  for (const Track& tr : tracks) {
    std::map<int, Part> by_channel;
    std::map<int, std::int64_t> first_tick;
    for (const RawNote& n : tr.notes) {
      auto [it, fresh] = by_channel.try_emplace(n.channel);
      Part& p = it->second;
      if (fresh) {
        p.track = tr.index;
        p.channel = n.channel;
        p.name = tr.name;
        p.lowest = p.highest = n.pitch;
        first_tick[n.channel] = n.on_tick;
      }
      ++p.notes;
      p.lowest = std::min(p.lowest, n.pitch);
      p.highest = std::max(p.highest, n.pitch);
      first_tick[n.channel] = std::min(first_tick[n.channel], n.on_tick);
    }
    for (auto& [channel, p] : by_channel) {
      if (auto it = programs.find({format == 2 ? tr.index : -1, channel}); it != programs.end()) {
        const auto& list = it->second;
        const auto after = std::upper_bound(list.begin(), list.end(), first_tick[channel],
                                            [](std::int64_t t, const auto& e) { return t < e.first; });
        if (after != list.begin()) p.program = std::prev(after)->second;
      }
      if (p.program < 0)
        for (const ProgramEvent& e : tr.programs)
          if (e.channel == channel) {
            p.program = e.program;
            break;
          }
      parts.push_back(p);
    }
  }
  return parts;
}

std::string describe_parts(const std::vector<Part>& parts) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) out += ", ";
    out += std::to_string(i + 1) + " " +
           (parts[i].name.empty() ? gm_program_name(parts[i].program) : "'" + parts[i].name + "'");
  }
  return out;
}

// Parts named by `--part`: a 1-based number or a name (track or program, case-insensitive).
std::vector<bool> chosen_parts(const std::vector<Part>& parts, const std::vector<std::string>& selectors,
                               const std::string& source) {
  std::vector<bool> chosen(parts.size(), false);
  for (const std::string& sel : selectors) {
    bool any = false;
    const bool number = !sel.empty() && sel.size() < 6 &&
                        std::all_of(sel.begin(), sel.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (number) {
      const std::size_t k = std::stoul(sel);
      if (k >= 1 && k <= parts.size()) chosen[k - 1] = any = true;
    } else {
      const std::string want = lower(text::single_line(sel));
      for (std::size_t i = 0; i < parts.size(); ++i)
        if (!want.empty() && (lower(parts[i].name).find(want) != std::string::npos ||
                              lower(gm_program_name(parts[i].program)).find(want) != std::string::npos))
          chosen[i] = any = true;
    }
    if (!any)
      throw InputError(source + ": no part " + (number ? "number " : "named ") + "'" + text::single_line(sel) +
                       "' (the file has " + std::to_string(parts.size()) + ": " + describe_parts(parts) + ")");
  }
  return chosen;
}

}  // namespace

bool is_guitar_part(const Part& part) {
  if (part.channel == kDrumChannel) return false;
  if (is_guitar_program(part.program)) return true;
  const std::string name = lower(part.name);
  const bool says_guitar = name.find("guit") != std::string::npos || name.find("gitar") != std::string::npos ||
                           name.find("chitarr") != std::string::npos || name.find("gtr") != std::string::npos;
  return says_guitar && name.find("bass") == std::string::npos && name.find("bajo") == std::string::npos;
}

std::string gm_program_name(int program) {
  static constexpr const char* kNames[128] = {"Acoustic Grand Piano",
                                              "Bright Acoustic Piano",
                                              "Electric Grand Piano",
                                              "Honky-tonk Piano",
                                              "Electric Piano 1",
                                              "Electric Piano 2",
                                              "Harpsichord",
                                              "Clavinet",
                                              "Celesta",
                                              "Glockenspiel",
                                              "Music Box",
                                              "Vibraphone",
                                              "Marimba",
                                              "Xylophone",
                                              "Tubular Bells",
                                              "Dulcimer",
                                              "Drawbar Organ",
                                              "Percussive Organ",
                                              "Rock Organ",
                                              "Church Organ",
                                              "Reed Organ",
                                              "Accordion",
                                              "Harmonica",
                                              "Tango Accordion",
                                              "Acoustic Guitar (nylon)",
                                              "Acoustic Guitar (steel)",
                                              "Electric Guitar (jazz)",
                                              "Electric Guitar (clean)",
                                              "Electric Guitar (muted)",
                                              "Overdriven Guitar",
                                              "Distortion Guitar",
                                              "Guitar Harmonics",
                                              "Acoustic Bass",
                                              "Electric Bass (finger)",
                                              "Electric Bass (pick)",
                                              "Fretless Bass",
                                              "Slap Bass 1",
                                              "Slap Bass 2",
                                              "Synth Bass 1",
                                              "Synth Bass 2",
                                              "Violin",
                                              "Viola",
                                              "Cello",
                                              "Contrabass",
                                              "Tremolo Strings",
                                              "Pizzicato Strings",
                                              "Orchestral Harp",
                                              "Timpani",
                                              "String Ensemble 1",
                                              "String Ensemble 2",
                                              "Synth Strings 1",
                                              "Synth Strings 2",
                                              "Choir Aahs",
                                              "Voice Oohs",
                                              "Synth Voice",
                                              "Orchestra Hit",
                                              "Trumpet",
                                              "Trombone",
                                              "Tuba",
                                              "Muted Trumpet",
                                              "French Horn",
                                              "Brass Section",
                                              "Synth Brass 1",
                                              "Synth Brass 2",
                                              "Soprano Sax",
                                              "Alto Sax",
                                              "Tenor Sax",
                                              "Baritone Sax",
                                              "Oboe",
                                              "English Horn",
                                              "Bassoon",
                                              "Clarinet",
                                              "Piccolo",
                                              "Flute",
                                              "Recorder",
                                              "Pan Flute",
                                              "Blown Bottle",
                                              "Shakuhachi",
                                              "Whistle",
                                              "Ocarina",
                                              "Lead 1 (square)",
                                              "Lead 2 (sawtooth)",
                                              "Lead 3 (calliope)",
                                              "Lead 4 (chiff)",
                                              "Lead 5 (charang)",
                                              "Lead 6 (voice)",
                                              "Lead 7 (fifths)",
                                              "Lead 8 (bass + lead)",
                                              "Pad 1 (new age)",
                                              "Pad 2 (warm)",
                                              "Pad 3 (polysynth)",
                                              "Pad 4 (choir)",
                                              "Pad 5 (bowed)",
                                              "Pad 6 (metallic)",
                                              "Pad 7 (halo)",
                                              "Pad 8 (sweep)",
                                              "FX 1 (rain)",
                                              "FX 2 (soundtrack)",
                                              "FX 3 (crystal)",
                                              "FX 4 (atmosphere)",
                                              "FX 5 (brightness)",
                                              "FX 6 (goblins)",
                                              "FX 7 (echoes)",
                                              "FX 8 (sci-fi)",
                                              "Sitar",
                                              "Banjo",
                                              "Shamisen",
                                              "Koto",
                                              "Kalimba",
                                              "Bagpipe",
                                              "Fiddle",
                                              "Shanai",
                                              "Tinkle Bell",
                                              "Agogo",
                                              "Steel Drums",
                                              "Woodblock",
                                              "Taiko Drum",
                                              "Melodic Tom",
                                              "Synth Drum",
                                              "Reverse Cymbal",
                                              "Guitar Fret Noise",
                                              "Breath Noise",
                                              "Seashore",
                                              "Bird Tweet",
                                              "Telephone Ring",
                                              "Helicopter",
                                              "Applause",
                                              "Gunshot"};
  if (program < 0 || program > 127) return "(no program)";
  return kNames[program];
}

namespace {

// Pass 1: the chunks. Unknown chunks are skipped; a length past the end is read as far as the data goes.
std::vector<Track> read_tracks(std::span<const std::uint8_t> bytes, const std::string& source, const Header& header,
                               Warnings& warnings, std::optional<std::string>& title) {
  TrackParser parser(bytes, source, warnings, title);
  std::vector<Track> tracks;
  std::size_t at = header.chunks_at;
  while (at < header.smf_end) {
    const std::size_t left = header.smf_end - at;
    if (left < 8) {
      warnings.add("trailing", source + ": byte " + std::to_string(at) + ": " + std::to_string(left) +
                                   " stray byte(s) after the last chunk, ignored");
      break;
    }
    const std::uint32_t length = be32(bytes, at + 4);
    const std::size_t body = at + 8;
    std::size_t body_end = body + std::min<std::size_t>(length, left - 8);
    if (length > left - 8)
      warnings.add("chunk-length-" + std::to_string(at), source + ": byte " + std::to_string(at + 4) +
                                                             ": chunk length " + std::to_string(length) +
                                                             " runs past the end of the file; read to the end");
    if (id_is(bytes, at, "MTrk")) {
      const int index = static_cast<int>(tracks.size());
      tracks.push_back(parser.parse(Cursor{bytes, body, body_end}, index));
    } else if (!std::all_of(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                            bytes.begin() + static_cast<std::ptrdiff_t>(at + 4),
                            [](std::uint8_t c) { return c >= 0x20 && c < 0x7F; })) {
      // The spec asks readers to skip unknown chunks quietly; an id that is not text is worth a word.
      std::string id;
      for (std::size_t k = 0; k < 4; ++k) id += (k ? " " : "") + hex_byte(bytes[at + k]);
      warnings.add("unknown-chunk",
                   source + ": byte " + std::to_string(at) + ": chunk id " + id + " (not a chunk name) skipped");
    }
    at = body_end;
  }
  if (tracks.empty()) throw InputError::at_byte(source, header.chunks_at, "no MTrk track chunk in the file");
  if (static_cast<int>(tracks.size()) != header.declared_tracks)
    warnings.add("track-count", source + ": header declares " + std::to_string(header.declared_tracks) +
                                    " track(s), the file holds " + std::to_string(tracks.size()) + "; all are read");
  if (header.format == 0 && tracks.size() > 1)
    warnings.add("format0", source + ": format 0 with " + std::to_string(tracks.size()) + " tracks; read as format 1");
  return tracks;
}

// Pass 2: every note's onset and offset in seconds, per track, and each track's span.
struct TrackTimes {
  std::vector<std::pair<double, double>> span;  // start_s, end_s
  std::vector<std::vector<double>> onset_s, offset_s;
};

// The tracks' times, and the tempo map into score.tempo.
TrackTimes track_times(const std::vector<Track>& tracks, const Header& header, const ReadOptions& options,
                       Score& score) {
  TrackTimes tt;
  tt.span.resize(tracks.size());
  tt.onset_s.resize(tracks.size());
  tt.offset_s.resize(tracks.size());
  auto convert = [&](std::size_t t, const auto& to_s) {
    for (const RawNote& n : tracks[t].notes) {
      tt.onset_s[t].push_back(to_s(n.on_tick));
      tt.offset_s[t].push_back(to_s(n.off_tick));
    }
    tt.span[t] = {to_s(0), to_s(tracks[t].end_tick)};
  };
  if ((header.division & 0x8000) != 0) {
    // SMPTE, absolute time: frames/s x ticks/frame ticks per second; Set Tempo does not change it.
    const int fps_code = -static_cast<int>(static_cast<std::int8_t>(header.division >> 8));
    const double fps = fps_code == 29 ? 29.97 : fps_code;  // 29 = 30 drop-frame (29.97 frames/s)
    const double ticks_per_s = fps * (header.division & 0xFF);
    double start = 0.0;
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      // Format 2 sequences follow one another, unless one is selected to play alone.
      const double base = (header.format == 2 && !options.track) ? start : 0.0;
      convert(t, [&](std::int64_t tick) { return base + static_cast<double>(tick) / ticks_per_s; });
      for (const TempoEvent& e : tracks[t].tempo)
        score.tempo.push_back(
            {base + static_cast<double>(e.tick) / ticks_per_s, 60e6 / static_cast<double>(e.us_per_quarter)});
      start = tt.span[t].second;
    }
    std::stable_sort(score.tempo.begin(), score.tempo.end(),
                     [](const TempoChange& a, const TempoChange& b) { return a.time_s < b.time_s; });
    // Set Tempo does not drive SMPTE time, but the map still says what the file meant (120 by default).
    if (score.tempo.empty() || score.tempo.front().time_s > 0.0) score.tempo.insert(score.tempo.begin(), {0.0, 120.0});
  } else if (header.format == 2) {
    // Independent sequences, one after another: each starts where the previous ended, with the
    // tempo that was in force there until its own Set Tempo events say otherwise. A selected
    // sequence plays alone, from 0 and at 120 bpm.
    double start = 0.0;
    std::int64_t us = kDefaultUsPerQuarter;
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      if (options.track && static_cast<int>(t) != *options.track) {
        TempoMap skipped(tracks[t].tempo, header.division, start, us);
        start = skipped.seconds(tracks[t].end_tick);
        us = skipped.us_at_end();
        continue;
      }
      if (options.track) {
        start = 0.0;
        us = kDefaultUsPerQuarter;
      }
      TempoMap map(tracks[t].tempo, header.division, start, us);
      convert(t, [&](std::int64_t tick) { return map.seconds(tick); });
      map.append_to(score.tempo);
      start = tt.span[t].second;
      us = map.us_at_end();
    }
  } else {
    // Formats 0 and 1: one tempo map from the Set Tempo events of every track.
    std::vector<TempoEvent> all;
    for (const Track& tr : tracks) all.insert(all.end(), tr.tempo.begin(), tr.tempo.end());
    TempoMap map(std::move(all), header.division);
    for (std::size_t t = 0; t < tracks.size(); ++t) convert(t, [&](std::int64_t tick) { return map.seconds(tick); });
    map.append_to(score.tempo);
  }
  return tt;
}

// Which of score.parts play: the parts asked for, else the guitar parts (when asked and the file
// has any), else what the track, channel and drum options let through.
void select_parts(Score& score, const ReadOptions& options, const std::string& source) {
  auto by_options = [&](const Part& p) {  // track, channel and the drum rule
    return (!options.track || p.track == *options.track) && (!options.channel || p.channel == *options.channel - 1) &&
           (p.channel != kDrumChannel || options.include_drums || options.channel);
  };
  const bool any_guitar =
      std::any_of(score.parts.begin(), score.parts.end(), [](const Part& p) { return is_guitar_part(p); });
  if (!options.parts.empty()) {
    const std::vector<bool> chosen = chosen_parts(score.parts, options.parts, source);
    for (std::size_t i = 0; i < score.parts.size(); ++i)
      score.parts[i].played = chosen[i] && (!options.track || score.parts[i].track == *options.track) &&
                              (!options.channel || score.parts[i].channel == *options.channel - 1);
    score.part_selection = PartSelection::kChosen;
  } else if (options.guitar_parts && !options.track && !options.channel && any_guitar) {
    for (Part& p : score.parts) p.played = is_guitar_part(p);
    const bool all =
        std::all_of(score.parts.begin(), score.parts.end(), [&](const Part& p) { return p.played || !by_options(p); });
    score.part_selection = all ? PartSelection::kAll : PartSelection::kGuitarParts;
  } else {
    for (Part& p : score.parts) p.played = by_options(p);
    score.part_selection = options.track || options.channel ? PartSelection::kChosen : PartSelection::kAll;
  }
}

}  // namespace

Score read_smf(std::span<const std::uint8_t> bytes, const std::string& source, const ReadOptions& options) {
  if (options.channel && (*options.channel < 1 || *options.channel > 16))
    throw InputError(source + ": channel " + std::to_string(*options.channel) + " is not in 1..16");
  if (options.track && *options.track < 0)
    throw InputError(source + ": track " + std::to_string(*options.track) + " is negative");

  Warnings warnings;
  const Header header = read_header(bytes, source, warnings);
  std::optional<std::string> title;
  const std::vector<Track> tracks = read_tracks(bytes, source, header, warnings, title);
  if (options.track && *options.track >= static_cast<int>(tracks.size()))
    throw InputError(source + ": track " + std::to_string(*options.track) + " not in the file (it has " +
                     std::to_string(tracks.size()) + " tracks, 0-based)");
  Score score;
  const TrackTimes times = track_times(tracks, header, options, score);
  score.parts = find_parts(tracks, header.format);
  select_parts(score, options, source);
  std::map<std::pair<int, int>, std::size_t> part_of;  // (track, channel) -> index in score.parts
  for (std::size_t i = 0; i < score.parts.size(); ++i) part_of[{score.parts[i].track, score.parts[i].channel}] = i;

  // The notes of the parts that play.
  std::size_t drums_left_out = 0;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (options.track && static_cast<int>(t) != *options.track) continue;
    for (std::size_t i = 0; i < tracks[t].notes.size(); ++i) {
      const RawNote& r = tracks[t].notes[i];
      if (!score.parts[part_of.at({static_cast<int>(t), r.channel})].played) {
        // Said only where the drum rule alone left them out.
        drums_left_out += r.channel == kDrumChannel && !options.include_drums && !options.channel &&
                          options.parts.empty() && score.part_selection != PartSelection::kGuitarParts;
        continue;
      }
      Note n;
      n.onset_s = times.onset_s[t][i];
      n.duration_s = std::max(0.0, times.offset_s[t][i] - times.onset_s[t][i]);
      n.pitch = r.pitch;
      n.velocity = r.velocity;
      n.channel = r.channel;
      n.track = static_cast<int>(t);
      score.notes.push_back(n);
    }
    score.length_s = std::max(score.length_s, times.span[t].second);
  }
  if (drums_left_out > 0)
    warnings.add("drums", source + ": " + std::to_string(drums_left_out) +
                              " note(s) on channel 10 (drums) left out; ask for drums or channel 10 to keep them");

  sort_notes(score);
  update_length(score);
  score.title = title ? *title : stem_of(source);
  score.warnings = warnings.lines();
  return score;
}

Score read_smf_file(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a MIDI file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError(path + ": read error");
  return read_smf(bytes, path, options);
}

}  // namespace gtr::midi
