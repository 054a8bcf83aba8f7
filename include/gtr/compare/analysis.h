// Audio analysis for comparing notes: onset detection, the rise of a note's partials at an onset,
// a harmonic-template decomposition of that rise into pitches, and note transcription.
//
// Why the rise: a plucked note shows itself by energy appearing at its fundamental and harmonics
// at its onset. Comparing the spectrum just after a candidate onset with the one just before it
// removes what was already ringing, so a chord's new notes stand out even over sustained ones.
// The rise (per semitone band) is then explained as a non-negative sum of generic harmonic
// templates, one per pitch (decaying partial weights, not any one instrument's timbre), so shared
// partials of a chord are split between its notes instead of counted twice.
//
// Plain functions and classes over plain data; any thread, no I/O except load_audio.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace gtr::compare {

// Mono samples in [-1, 1].
struct MonoAudio {
  std::vector<float> samples;
  double sample_rate = 48000.0;
  double duration_s() const { return sample_rate > 0 ? static_cast<double>(samples.size()) / sample_rate : 0.0; }
};

// Averages interleaved channels into one.
MonoAudio mix_to_mono(const std::vector<float>& interleaved, int channels, double sample_rate);
// Drops the trailing samples quieter than `threshold_db` below the peak (FluidSynth renders pad
// seconds of silence), keeping `keep_s` after the last loud sample.
void trim_silent_tail(MonoAudio& audio, double threshold_db = -60.0, double keep_s = 0.05);
// Reads any file libsndfile reads, mixes it to mono and trims its silent tail. Throws
// gtr::InputError naming the file.
MonoAudio load_audio(const std::string& path);

// Semitone bands of the analysis: MIDI pitches kLowestBand..kHighestBand.
inline constexpr int kLowestBand = 24;    // C1, 32.7 Hz
inline constexpr int kHighestBand = 120;  // C9, 8.4 kHz
inline constexpr int kBands = kHighestBand - kLowestBand + 1;
// Pitches a note may have (templates): E1 .. C7.
inline constexpr int kLowestPitch = 28;
inline constexpr int kHighestPitch = 96;
inline constexpr int kPitches = kHighestPitch - kLowestPitch + 1;

struct AnalysisOptions {
  double pitch_window_s = 0.085;  // long frame for pitch (a power of two near this many seconds)
  double onset_window_s = 0.021;  // short frame for onset detection
  double onset_hop_s = 0.005;     // onset function resolution
  double onset_min_gap_s = 0.03;  // two detected onsets are at least this far apart
  double onset_threshold = 0.08;  // peak height over the local mean, as a share of the 99th percentile
  double display_hop_s = 0.02;    // spectrogram frames for pictures and alignment
};

// A magnitude spectrogram on semitone bands (bands kLowestBand..), in dB re full scale.
struct Spectrogram {
  double hop_s = 0.02;  // frame i is centred on i * hop_s
  std::size_t frames = 0;
  std::vector<float> db;  // frames * kBands, frame-major
  float at(std::size_t frame, int band) const { return db[frame * kBands + static_cast<std::size_t>(band)]; }
};

// Per-pitch amplitudes (index pitch - kLowestPitch) of the template decomposition at one time.
using PitchActivations = std::vector<float>;

class Analyser {
 public:
  explicit Analyser(const MonoAudio& audio, AnalysisOptions options = {});
  ~Analyser();
  Analyser(const Analyser&) = delete;
  Analyser& operator=(const Analyser&) = delete;

  const MonoAudio& audio() const { return audio_; }

  // Onset times in seconds (spectral flux with a frequency max filter, peak picked), ascending.
  // Computed on the first call, then kept.
  std::vector<double> onsets() const;
  // The positive change of each semitone band's magnitude from the frame ending just before
  // `time_s` to the one starting there (size kBands).
  std::vector<float> rise_at(double time_s, std::vector<float>* level = nullptr,
                             std::vector<float>* level_before = nullptr) const;
  // (`level`, when given, receives each band's peak magnitude in the "after" frame: what sounds
  // there, risen or not; for a note re-plucked at the pitch that already rang. `level_before`:
  // the "before" frame's magnitude at those peaks.)
  // Non-negative template decomposition of a rise. `penalty` (size kPitches, may be empty =
  // none) is an L1 cost per pitch in the rise's units: lower for pitches expected here.
  PitchActivations decompose(const std::vector<float>& rise, const std::vector<float>& penalty = {}) const;
  Spectrogram spectrogram() const;
  // Frequency resolution (Hz per FFT bin) of the pitch frames behind rise_at.
  double bin_hz() const;
  // Length in seconds of those frames (and of the spectrogram's).
  double pitch_window_s() const;

 private:
  std::vector<double> detect_onsets() const;
  struct Impl;
  MonoAudio audio_;
  AnalysisOptions options_;
  std::unique_ptr<Impl> impl_;
};

// Pitches in a rise by iterative estimation and cancellation (after Klapuri): the pitch with the
// highest harmonic salience (weighted sum of its partial bands) whose fundamental band carries
// energy of its own is taken, all its partial bands (16 harmonics) are cleared, and the search
// repeats while the best salience is at least `min_salience`. The partials of `known` pitches are
// cleared first: they explain their bands whatever their timbre. Returns (pitch, salience).
struct PitchSalience {
  int pitch = 0;
  float salience = 0.0f;
};
// `bin_hz`: the frequency resolution of the frames the rise came from (Analyser::bin_hz()); a
// partial's band is cleared over the window's main lobe, as low partials leak into neighbours.
std::vector<PitchSalience> find_pitches(const std::vector<float>& rise, const std::vector<int>& known,
                                        float min_salience, double bin_hz, int max_pitches = 8);
// The highest harmonic salience of any pitch in the rise (for a piece's typical level).
float peak_salience(const std::vector<float>& rise);

// The weights of a pitch's partials in the generic template (harmonic h at index h - 1).
const std::vector<double>& template_weights();
// Band offsets (semitones) of harmonics 1.. of the template.
const std::vector<int>& template_offsets();

}  // namespace gtr::compare
