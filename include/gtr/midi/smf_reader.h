// Standard MIDI File reader over a byte buffer (formats 0, 1, 2), tolerant of the defects real
// files have. Plain function, any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gtr/core/score.h"

namespace gtr::midi {

struct ReadOptions {
  std::optional<int> track;    // keep only this track chunk (0-based); nullopt = all
  std::optional<int> channel;  // keep only this channel (1..16, as users count); nullopt = all
  bool include_drums = false;  // channel 10 is left out unless asked for (or selected by `channel`)
  // Parts to keep (Score::parts): a part number as list_parts counts them (1-based), or a name
  // matched case-insensitively against the track name and the GM program name ("guitar" matches
  // every guitar program). Several: their union. Empty: every part, unless `guitar_parts`.
  std::vector<std::string> parts;
  // With no part, track or channel chosen: when some parts are guitar parts (is_guitar_part),
  // only those are kept (Score::part_selection says so). What `guitarist` does by default.
  bool guitar_parts = false;
};

// "Acoustic Guitar (nylon)" for 24; "(no program)" for -1. Programs are 0-based, as in the bytes.
std::string gm_program_name(int program);
inline bool is_guitar_program(int program) { return program >= 24 && program <= 31; }
// A guitar part: not drums, and on a guitar program or in a track whose name says guitar (not bass
// guitar). The name counts because sequencers that write one channel per string leave some of
// them on program 0 (ClassTab's Dowland: track "Acoustic Guitar", channel 1 on the piano).
bool is_guitar_part(const Part& part);

// Parses `bytes`; `source` names the file in errors and warnings. Throws gtr::InputError with the
// byte offset on input that cannot be read as MIDI at all: empty, no MThd, header too short, no
// MTrk chunk, a time division of 0 or a bad SMPTE one; also for a `track` not in the file or a
// `channel` outside 1..16.
//
// What it makes of the file:
// - Formats 0 and 1: tracks merged by time; Set Tempo events from any track form one tempo map.
//   A format-0 header declaring several tracks: all are read (as format 1), with a warning.
// - Format 2: sequences one after another, each starting where the previous one ended (its End of
//   Track). A sequence starts with the tempo in force at the end of the previous one; its own Set
//   Tempo events apply to it alone. A selected `track` plays alone, from 0 at 120 bpm.
// - SMPTE division (negative high byte): ticks are frames/s x ticks/frame per second (-29 means
//   29.97); Set Tempo does not change timing then. An SMPTE Offset meta is not applied (warning).
// - Running status is kept across meta and sysex events (with a warning, as the spec cancels it
//   there). Sysex F0 and escapes F7 are skipped by their length. F1..FE inside a track are
//   skipped by their MIDI 1.0 data length (F1 1, F2 2, F3 1, others 0), with a warning.
// - Note-on with velocity 0 is a note-off; each note-off ends the oldest sounding note of its
//   pitch and channel; notes still on at the end of a track end there.
// - Unknown chunks are skipped; a chunk length past the end of the file is read as far as the
//   data goes; a track that breaks off (missing End of Track, cut message) keeps what came before.
//   All of these add a line to Score::warnings; repeats of one kind in one track are folded.
// - Notes sorted with gtr::sort_notes; `tempo` starts at 0 s (120 bpm when the file sets none);
//   `length_s` is the later of the last note end and the last End of Track of the tracks read;
//   `title` is the first non-empty Track Name meta, else the stem of `source`.
// - Meta text (track names) is decoded by gtr::text::decode: UTF-8 when it is, else the legacy
//   encoding it fits (Windows-1252, Shift-JIS, ...), so Score text is always valid UTF-8.
// - Parts: every (track, channel) with notes, its program the last Program Change on that channel
//   at or before its first note (from any track in formats 0 and 1), else the first one after it
//   in its own track. `parts` and `guitar_parts` in ReadOptions choose among them; a `parts`
//   entry matching nothing throws InputError listing the parts.
// Time in seconds is computed in double from 64-bit ticks, so no tick count overflows it. Nothing
// is allocated by a size read from the file; memory grows only with the events really present.
Score read_smf(std::span<const std::uint8_t> bytes, const std::string& source, const ReadOptions& options = {});

// Reads the whole file and parses it. Throws gtr::InputError naming the file when it cannot be read.
Score read_smf_file(const std::string& path, const ReadOptions& options = {});

}  // namespace gtr::midi
