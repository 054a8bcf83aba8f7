// Rendered audio against a reference: a MIDI score or another recording, note by note.
//
// Against a score, every expected note is checked where it should start: the onset-aware check
// takes the candidate onsets of the audio within the onset tolerance of the note (detected
// onsets, or the expected time itself), measures the rise of the spectrum there and splits it
// into pitches with harmonic templates (see analysis.h); the note counts as found when its pitch
// carries enough of that rise. A transcription of the same decompositions at every detected
// onset finds what was played but not expected (extra notes). Against audio, the reference
// recording is transcribed the same way, the two are aligned by dynamic time warping on chroma
// (sharpened with the onsets heard in both), and the reference's notes, carried into the audio's
// time, are checked in the audio exactly as a score's would be.
//
// Scores follow mir_eval (metrics.h). Errors name what went wrong where: a missing note and an
// extra note starting together are reported as one wrong note.
// Plain functions; any thread.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gtr/compare/analysis.h"
#include "gtr/compare/metrics.h"
#include "gtr/core/run_tasks.h"
#include "gtr/core/score.h"

namespace gtr::compare {

enum class ErrorKind { kWrong, kMissing, kExtra };
enum class NoteStatus { kMatched, kWrong, kMissing, kExtra };
const char* to_string(ErrorKind kind);

struct NoteError {
  double time_s = 0.0;  // reference time: the expected onset (wrong, missing) or the found one (extra)
  ErrorKind kind = ErrorKind::kMissing;
  int expected_pitch = -1;  // MIDI; -1 for extra notes
  int found_pitch = -1;     // MIDI; -1 for missing notes
};

// A note heard in the audio, in reference time.
struct FoundNote {
  double onset_s = 0.0;
  double offset_s = 0.0;  // where its band falls 14 dB below its peak (or the next onset of that pitch)
  int pitch = 60;
  float strength = 0.0f;  // template amplitude relative to the piece's typical note
};

struct CompareOptions {
  MatchOptions match;  // mir_eval tolerances
  AnalysisOptions analysis;
  bool estimate_lag = true;  // against a score: find the audio's delay (up to max_lag_s), slowly varying
                             // (FluidSynth drifts on pieces with many tempo changes)
  // Against a score: notes of one pitch starting within `unison_window_s` of each other (a part
  // doubled in unison, e.g. cello and violone, or two tracks of one line) sound as one note, and
  // no analysis of the audio can tell how many were meant; they are scored as one reference note
  // (the longest is kept). 0 keeps every note, as mir_eval would.
  double unison_window_s = 0.03;
  double max_lag_s = 0.3;
  // Thresholds, as shares of the piece's typical note strength (median of the strongest pitch
  // at each detected onset).
  float expected_threshold = 0.06f;   // an expected note is heard above this
  float extra_threshold = 0.40f;      // an unexpected note: harmonic salience, share of the typical onset's
  float transcribe_threshold = 0.2f;  // a transcribed note (audio reference): salience share, as above
  // Audio reference, learned transcriber: one of our notes is in the reference when Basic Pitch's
  // onset posterior of its pitch peaks above this within the onset tolerance (0: blind notes only).
  float learned_evidence = 0.3f;
  // Against audio: how the two recordings' analyses run (side by side when the caller has threads;
  // empty: one after the other).
  RunTasks run_both_sides;
};

struct Comparison {
  std::string reference_kind;                        // "midi" or "audio"
  std::string transcriber;                           // audio references: "templates" or "basic-pitch"
  Scores scores;                                     // onset + pitch
  std::optional<Scores> with_offsets;                // when options.match.use_offsets
  std::vector<NoteError> errors;                     // by time
  std::vector<TimedPitch> reference;                 // reference notes (from the score, or transcribed), reference time
  std::vector<FoundNote> found;                      // notes heard in the audio, reference time
  std::vector<long> reference_match;                 // per reference note: index into found, or -1
  std::vector<long> found_match;                     // per found note: index into reference, or -1
  std::vector<NoteStatus> reference_status;          // kMatched, kWrong or kMissing
  std::vector<NoteStatus> found_status;              // kMatched, kWrong or kExtra
  Spectrogram audio_spectrogram;                     // of the audio, audio time
  Spectrogram reference_spectrogram;                 // of the reference audio, or a picture of the score's harmonics
  double lag_s = 0.0;                                // against a score: audio time = reference time + lag_s (the median
                                                     // of the delay curve, which moves by at most 30 ms per 4 s)
  std::vector<std::pair<double, double>> alignment;  // against audio: (audio s, reference s) along the path
  double audio_duration_s = 0.0, reference_duration_s = 0.0;
};

Comparison compare_to_score(const MonoAudio& audio, const Score& reference, const CompareOptions& options = {});
// The score as compare_to_score scores it: notes of one pitch starting within `window_s` of the
// group's first merged into one (the longest duration, the loudest velocity); 0 keeps every note.
Score merge_unisons(const Score& score, double window_s);
Comparison compare_to_audio(const MonoAudio& audio, const MonoAudio& reference, const CompareOptions& options = {});

class BasicPitch;
struct Posteriorgrams;
// Against audio with the learned transcriber (basic_pitch.h): the reference is transcribed blind
// by Basic Pitch; the audio's notes are `audio_notes` when given (what the program played, audio
// time) or Basic Pitch's transcription of it too. The two are aligned by the chroma path sharpened
// with both sides' onsets (refine_alignment), the audio's notes carried into reference time, and
// scored with mir_eval's conventions (options.match). Our notes are then checked in the
// reference's onset posteriorgram where the alignment puts them (options.learned_evidence), as a
// score's notes are checked in audio, and the blind notes none of ours explains are the
// reference's other notes.
Comparison compare_to_audio_learned(const MonoAudio& audio, const MonoAudio& reference, const BasicPitch& model,
                                    const std::vector<TimedPitch>* audio_notes = nullptr,
                                    const CompareOptions& options = {});
// The same with the reference's posteriorgrams already computed (BasicPitch::posteriorgrams of
// it at 22,050 Hz) and the audio's notes given.
Comparison compare_to_audio_learned(const MonoAudio& audio, const MonoAudio& reference,
                                    const Posteriorgrams& reference_posteriorgrams,
                                    const std::vector<TimedPitch>& audio_notes, const CompareOptions& options = {});
// The scoring behind it, with both note lists given (audio time and reference time): the
// alignment, the audio's notes carried into reference time, mir_eval matching, the errors.
Comparison compare_note_lists(const MonoAudio& audio, const MonoAudio& reference,
                              const std::vector<TimedPitch>& audio_notes,
                              const std::vector<TimedPitch>& reference_notes, const CompareOptions& options = {});

// The notes of a recording (onset detection + template decomposition), audio time.
std::vector<FoundNote> transcribe(const MonoAudio& audio, const CompareOptions& options = {});

// Dynamic time warping of chroma: pairs (audio s, reference s) along the optimal path, both ascending.
// It runs from each recording's first to its last frame of music (a band within 50 dB of the
// loudest): silence or a faint hum before or after one of them is left out, not forced onto the
// other's first or last notes.
std::vector<std::pair<double, double>> align_by_chroma(const Spectrogram& audio, const Spectrogram& reference);
// Sharpens a chroma path with onsets: each reference onset is paired with the audio onset nearest
// to where the path puts it (within `search_s`), pairs whose offset from the path disagrees with
// their neighbours' (median of 9) by more than 25 ms are dropped, and the path is moved onto the
// pairs, so an onset heard in both maps exactly; between pairs the path is shifted by the
// interpolated offset. Returns (audio s, reference s), both non-decreasing.
std::vector<std::pair<double, double>> refine_alignment(const std::vector<std::pair<double, double>>& path,
                                                        const std::vector<double>& audio_onsets,
                                                        std::vector<double> reference_onsets, double search_s = 0.08);
// The same with pitched notes on both sides (the learned compare has them): each reference note
// is paired with an audio note of its pitch within `search_s` of where the path puts it, at the
// offset most notes within 1.5 s agree on (25 ms), so a path that sits further off than the notes'
// spacing for a while (a sustained passage) is pulled back onto the notes, not onto neighbours.
// Then as refine_alignment: outliers dropped, the path moved onto the pairs.
std::vector<std::pair<double, double>> refine_alignment_by_notes(const std::vector<std::pair<double, double>>& path,
                                                                 const std::vector<TimedPitch>& audio_notes,
                                                                 std::vector<TimedPitch> reference_notes,
                                                                 double search_s = 0.5);
// Maps a time through a path from align_by_chroma (piecewise linear; clamped at the ends).
double map_time(const std::vector<std::pair<double, double>>& path, double audio_s);

}  // namespace gtr::compare
