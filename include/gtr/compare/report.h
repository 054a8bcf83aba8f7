// What a comparison says, for people and programs: JSON and a self-contained HTML page (inline
// SVG piano roll, spectrograms as PNG data URIs). Plain functions, any thread, no I/O.
#pragma once

#include <string>

#include "gtr/compare/compare.h"

namespace gtr::compare {

// {"precision", "recall", "f1", "errors": [{"time_s", "kind", "expected_pitch", "found_pitch"}], ...}
// Pitches absent from an error are null.
std::string to_json(const Comparison& c);

// The page: scores, a piano roll of the reference with the audio's notes over it (missing notes
// red, wrong ones purple with what was heard, extra ones orange), both spectrograms on the same
// time axis, and the list of errors. `audio_name` and `reference_name` label it.
std::string html_report(const Comparison& c, const std::string& audio_name, const std::string& reference_name);

// The piano roll alone, as an SVG document.
std::string piano_roll_svg(const Comparison& c);

// A spectrogram as an 8-bit RGB PNG file's bytes (time left to right, pitch upwards),
// `px_per_s` columns per second, 2 rows per semitone band from MIDI `low` to `high`.
std::string spectrogram_png(const Spectrogram& s, double px_per_s, int low, int high);

}  // namespace gtr::compare
