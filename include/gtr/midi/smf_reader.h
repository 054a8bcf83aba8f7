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
};

// Parses `bytes`; `source` names the file in errors and warnings. Throws gtr::InputError with the
// byte offset on input that cannot be read as MIDI at all.
Score read_smf(std::span<const std::uint8_t> bytes, const std::string& source, const ReadOptions& options = {});

// Reads the whole file and parses it. Throws gtr::InputError naming the file when it cannot be read.
Score read_smf_file(const std::string& path, const ReadOptions& options = {});

}  // namespace gtr::midi
