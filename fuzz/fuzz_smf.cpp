// The MIDI reader on arbitrary bytes: it may refuse them with an InputError, nothing else.
#include <cstddef>
#include <cstdint>

#include "gtr/core/error.h"
#include "gtr/core/text.h"
#include "gtr/midi/smf_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    gtr::midi::ReadOptions options;
    options.include_drums = size % 2 == 0;  // both paths
    options.guitar_parts = size % 3 == 0;   // the app's default part selection
    if (size % 5 == 0) options.parts = {"1", "guitar"};
    gtr::Score s = gtr::midi::read_smf({data, size}, "fuzz.mid", options);
    for (const gtr::Note& n : s.notes)
      if (!(n.duration_s >= 0.0) || n.pitch < 0 || n.pitch > 127) __builtin_trap();
    // Meta text is decoded: whatever the bytes, the Score's text is valid UTF-8.
    if (!gtr::text::is_valid_utf8(s.title)) __builtin_trap();
    for (const gtr::Part& p : s.parts)
      if (!gtr::text::is_valid_utf8(p.name)) __builtin_trap();
  } catch (const gtr::InputError&) {
  }
  return 0;
}
