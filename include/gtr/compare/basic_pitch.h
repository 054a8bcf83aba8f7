// A learned polyphonic note transcriber for audio references: Spotify's Basic Pitch (Bittner et
// al., ICASSP 2022; Apache-2.0), its trained TF.js graph run by our own interpreter
// (src/compare/tfjs_graph.h), and its note creation (basic_pitch/note_creation.py,
// output_to_notes_polyphonic) with the defaults of basic_pitch.inference.predict.
//
// Why: the template analysis (analysis.h) is strong against a score, where it knows which notes
// to look for, and weak transcribing a recording blind; Basic Pitch transcribes blind at about
// 0.79 note F1 on GuitarSet. The model (model.json + group1-shard1of1.bin) is fetched at build
// time from the npm package @spotify/basic-pitch into <build>/models/basic-pitch (never
// committed); default_model_dir() names that folder.
//
// Plain classes over plain data; a loaded BasicPitch may be used from any thread.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "gtr/compare/analysis.h"

namespace gtr::compare {

// Basic Pitch's constants (basic_pitch/constants.py).
inline constexpr double kBasicPitchRate = 22050.0;
inline constexpr int kBasicPitchHop = 256;
inline constexpr int kBasicPitchWindow = 22050 * 2 - 256;  // samples per model window
inline constexpr int kBasicPitchWindowFrames = 172;        // output frames per window
inline constexpr int kBasicPitchOverlapFrames = 30;        // frames shared by consecutive windows
inline constexpr int kBasicPitchNotes = 88;                // MIDI 21..108
inline constexpr int kBasicPitchContourBins = 264;         // 3 per semitone
inline constexpr int kBasicPitchLowestMidi = 21;

// The model's outputs over a whole recording, frame-major (frame * width + bin).
struct Posteriorgrams {
  std::size_t frames = 0;
  std::vector<float> note, onset;  // frames * kBasicPitchNotes
  std::vector<float> contour;      // frames * kBasicPitchContourBins
};

// Note creation (output_to_notes_polyphonic). Frame counts are model frames (~11.6 ms).
struct NoteCreationOptions {
  float onset_threshold = 0.5f;
  float frame_threshold = 0.3f;
  int min_note_frames = 11;  // predict()'s minimum_note_length 127.70 ms, in frames
  bool infer_onsets = true;
  bool melodia_trick = true;
  int energy_tolerance = 11;
};

struct ModelNote {
  int start_frame = 0, end_frame = 0;  // end exclusive
  int pitch = 60;                      // MIDI
  float amplitude = 0.0f;              // mean note posterior over the note
};

class BasicPitch {
 public:
  // Loads `model_dir`/model.json and its shard. Throws gtr::InputError naming the file when it is
  // missing, truncated or not the graph this code expects.
  explicit BasicPitch(const std::string& model_dir = default_model_dir());
  ~BasicPitch();
  BasicPitch(BasicPitch&&) noexcept;
  BasicPitch& operator=(BasicPitch&&) noexcept;

  // The posteriorgrams of mono audio at 22,050 Hz, windowed as Basic Pitch's inference does
  // (3,840 zeros in front, 2 s windows overlapping by 30 frames, 15 dropped at each side).
  Posteriorgrams posteriorgrams(const std::vector<float>& samples_22050) const;

  // Where the build put the model (GTR_BASIC_PITCH_DIR at configure time), or the environment's
  // GTR_BASIC_PITCH_MODEL when set.
  static std::string default_model_dir();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::vector<ModelNote> notes_from_posteriorgrams(const Posteriorgrams& p, const NoteCreationOptions& options = {});
// Seconds of a model frame (basic_pitch.note_creation.model_frames_to_time, with its per-window
// correction).
double model_frame_time(int frame);

// Band-limited resampling (windowed sinc, Kaiser, ~-90 dB stop band) to `rate`.
std::vector<float> resample(const MonoAudio& audio, double rate);

struct TranscribedNote {
  double onset_s = 0.0, offset_s = 0.0;
  int pitch = 60;
  float amplitude = 0.0f;
};
// The notes of a recording, blind: resampled to 22,050 Hz, run through the model, note creation.
std::vector<TranscribedNote> transcribe_basic_pitch(const MonoAudio& audio, const BasicPitch& model,
                                                    const NoteCreationOptions& options = {});

}  // namespace gtr::compare
