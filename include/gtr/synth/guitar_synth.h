// The guitar's strings: an extended Karplus-Strong model after Jaffe & Smith (1983) and the
// plucked-string waveguides of Karjalainen, Välimäki & Tolonen (1998). One voice per string, as on
// a real guitar, driven by SoundEvents.
//
// Each string is a delay loop of L whole samples, a one-pole loss filter
//     H_loss(z) = g (1 + a) / (1 + a z^-1)       (g: loss per period, a <= 0: high notes fade faster)
// and a first-order Thiran allpass A(z) = (eta + z^-1) / (1 + eta z^-1) for the fraction of a
// sample. The loop's phase delay at the fundamental, L + tau_loss(w0) + tau_allpass(w0), equals
// fs / f0 exactly (eta is solved at w0, not from the low-frequency approximation), so the note is
// in tune to far better than a cent; plain KS and STK's Plucked ignore tau_loss and play flat.
//
// g and a come from two decay times per note: T60 at the fundamental and T60 at a few kHz, taken
// from a nylon (default) or steel string set, shorter for fretted (shorter, higher) notes.
// The pluck loads the loop with seeded noise shaped by
//   - a one-pole "dynamics" lowpass whose cutoff rises with velocity (louder = brighter),
//     higher for a nail than for the flesh of a finger;
//   - a comb x[n] - x[n - beta L] for the pluck position beta along the vibrating length.
// The sum of the strings goes through a body (parallel two-pole resonators at the main modes of a
// classical guitar body: air ~100 Hz, top ~200 Hz, ~400 Hz, ~560 Hz), the master gain and a soft
// limiter that keeps every sample inside (-1, 1).
//
// A new pluck on a sounding string ends its note: the old note's next few milliseconds are computed
// into a fade buffer and crossfaded out, so nothing clicks. kDamp makes the loop and the output
// decay fast (a finger landing on the string); kMute is a pluck with a finger touching the string:
// a short, dark thud at the fretted pitch.
//
// Determinism: the noise is a seeded xorshift and every state change happens at an exact frame
// (events at their frames, silence checks every kCheckFrames frames of the synth's own clock), so
// the same events give bit-identical samples whatever the block sizes. Denormals are flushed (FTZ/
// DAZ on x86 while rendering) and silent voices are switched off.
//
// Threads: construct and configure on any thread (the only allocations). After that `render`,
// `handle` and `process` are called from one thread only (the audio thread when streaming); none of
// them allocates, locks, prints or throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/sound_event.h"

namespace gtr::synth {

enum class StringSet : std::uint8_t { kNylon, kSteel };
enum class Attack : std::uint8_t { kFinger, kNail };

// "nylon" / "steel"; nullopt otherwise.
std::optional<StringSet> parse_string_set(std::string_view text);
// "finger" / "nail"; nullopt otherwise.
std::optional<Attack> parse_attack(std::string_view text);

struct SynthConfig {
  double sample_rate = 48000.0;      // Hz, 8 kHz .. 192 kHz
  std::uint32_t seed = 0x9e3779b9u;  // noise seed of the plucks: same events, same samples
  float gain = 0.11f;                // master gain: a six-string full-velocity chord peaks near -6 dBFS
  StringSet strings = StringSet::kNylon;
  Attack attack = Attack::kFinger;
  // Open-string pitches including any capo: the synth tells the fret from (string, pitch) to know
  // the vibrating length (pluck position, decay time).
  Tuning tuning;
  double scale_length_mm = 650.0;       // nut to saddle
  double pluck_from_bridge_mm = 110.0;  // where the right hand plucks, measured from the saddle
  bool body = true;                     // the body resonances (off: the bare strings)
};

// Decay times of one string set, index 0 = string 1. Exposed for the tests and the docs.
struct StringSetDecay {
  std::array<double, kStrings> t60_open_s;  // T60 of the open string's fundamental
  std::array<double, kStrings> t60_high_s;  // T60 of partials near kHighHz
  static constexpr double kHighHz = 2500.0;
};
const StringSetDecay& decay_times(StringSet set);

class GuitarSynth {
 public:
  // Silence checks (a voice below -110 dBFS is switched off) fall on multiples of this many frames
  // of the synth clock.
  static constexpr std::size_t kCheckFrames = 4096;

  explicit GuitarSynth(SynthConfig config = {});

  // The shared block function of the offline render and the real-time stream. Renders `frames`
  // mono samples into `out` (overwrites), starting at frame `frame()`. Applies the leading events
  // of `events` (sorted by time_s) that are due before the block ends, each at its own frame
  // llround(time_s * rate) (events already late are applied at the block's first frame), and
  // returns how many it consumed; the rest are for later blocks.
  std::size_t render(float* out, std::size_t frames, std::span<const SoundEvent> events);

  // Applies one event now, at frame(), whatever its time_s.
  void handle(const SoundEvent& event);
  // Renders `frames` samples with no new events (overwrites out).
  void process(float* out, std::size_t frames) { render(out, frames, {}); }

  // Frames rendered since construction: the synth's clock.
  std::uint64_t frame() const { return frame_; }
  // The frame an event is due at: llround(time_s * rate), 0 for negative times.
  std::uint64_t frame_of(const SoundEvent& event) const;
  // Voices sounding (for tests and meters).
  int active_voices() const;
  const SynthConfig& config() const { return config_; }

 private:
  // The loop parameters of a note (computed at the event, double precision, then stored as float).
  struct LoopDesign {
    std::size_t length = 2;  // whole samples of delay line
    float b0 = 0.0f;         // g (1 + a)
    float a1 = 0.0f;         // a
    float eta = 0.0f;        // allpass coefficient
  };
  LoopDesign design_loop(double f0_hz, double t60_f0_s, double t60_high_s) const;
  void start_note(int string, int pitch, float velocity, bool muted);
  void damp(int string);
  void capture_fade(std::size_t lane);
  void run_strings(float* out, std::size_t frames);
  void run_fades(float* out, std::size_t frames);
  void run_output(float* out, std::size_t frames);
  void check_silence();

  SynthConfig config_;
  double rate_;
  std::uint64_t frame_ = 0;
  std::uint32_t noise_ = 1;

  // The six string loops, structure-of-arrays so the inner loop runs all strings per sample
  // (independent recursions the CPU can overlap) with no branches or virtual calls.
  std::size_t line_size_ = 0, line_mask_ = 0;  // power of two per string
  std::vector<float> lines_;                   // kStrings * line_size_
  std::size_t write_ = 0;                      // shared write counter of all delay lines
  std::array<std::size_t, kStrings> length_{};
  std::array<float, kStrings> b0_{}, a1_{}, eta_{};
  std::array<float, kStrings> loss_state_{}, ap_state_{};  // loss output, allpass output (last sample)
  std::array<float, kStrings> env_{}, env_mul_{};          // output gain and its per-sample factor
  std::array<double, kStrings> f0_{};
  std::array<bool, kStrings> active_{};

  // Crossfade of a note ended by a new pluck on the same string.
  std::size_t fade_frames_ = 0;
  std::vector<float> fades_;      // kStrings * fade_frames_
  std::vector<float> fade_ramp_;  // fade_frames_ gains, 1 -> 0
  std::array<std::size_t, kStrings> fade_pos_{}, fade_len_{};

  std::vector<float> scratch_;  // excitation

  // Body: parallel two-pole resonators y = c (x - x[n-2]) + p1 y[n-1] - p2 y[n-2].
  static constexpr std::size_t kModes = 4;
  std::array<float, kModes> mode_c_{}, mode_p1_{}, mode_p2_{};
  std::array<float, kModes> mode_y1_{}, mode_y2_{};
  float x1_ = 0.0f, x2_ = 0.0f;
  float dry_ = 1.0f;
};

// Renders the events (sorted by time) to mono samples, `tail_s` seconds past the last event,
// through GuitarSynth::render in blocks of `block_frames`.
std::vector<float> render_offline(const std::vector<SoundEvent>& events, const SynthConfig& config, double tail_s = 2.0,
                                  std::size_t block_frames = 256);

// The same samples as render_offline (bit for bit, for the same tail and block size), handed to
// `sink` a chunk at a time (in order; kOfflineChunkFrames rounded to whole blocks, the last one shorter)
// instead of returned whole,
// so the memory used does not grow with the length of the piece: `guitarist render` streams them
// to the WAV file. There is no look-ahead to give up: the output stage (body, gain, soft limiter)
// works sample by sample, nothing normalises over the whole piece. Returns the number of frames
// handed over (offline_frames). An exception thrown by `sink` ends the render and propagates.
inline constexpr std::size_t kOfflineChunkFrames = 1 << 14;
std::size_t render_offline_stream(const std::vector<SoundEvent>& events, const SynthConfig& config,
                                  const std::function<void(std::span<const float>)>& sink, double tail_s = 2.0,
                                  std::size_t block_frames = 256);
// How many frames render_offline gives for these events and tail (the length of the piece).
std::size_t offline_frames(const std::vector<SoundEvent>& events, const SynthConfig& config, double tail_s = 2.0);

// render_offline_stream with the events handed over a stretch at a time, as the performance stream
// (perform::PerformanceStream) produces them: the same samples bit for bit, the same chunks to the
// sink, and no list of the whole piece's events. Each add() renders every block no later event can
// reach; finish() renders the rest to offline_frames' length of all the events added.
class OfflineRenderer {
 public:
  OfflineRenderer(const SynthConfig& config, std::function<void(std::span<const float>)> sink, double tail_s = 2.0,
                  std::size_t block_frames = 256);
  // Events sorted by time, none earlier than the last add's `until_s`; every later event will be
  // at `until_s` or after (+inf: none will). Throws std::invalid_argument otherwise.
  void add(std::span<const SoundEvent> events, double until_s);
  // Renders the rest; returns the frames handed over in all. Call once.
  std::size_t finish();

 private:
  // Whole blocks while they end by `frame` (and the last, shorter one with `last`), to the sink by
  // chunks, the events taken from `events`; returns how many were taken.
  std::size_t render_to(std::size_t frame, std::span<const SoundEvent> events, bool last = false);
  std::size_t frames_for(double end_s) const;

  GuitarSynth synth_;
  std::function<void(std::span<const float>)> sink_;
  double tail_s_, rate_;
  std::size_t block_, chunk_;
  std::vector<float> buf_;
  std::size_t buffered_ = 0, rendered_ = 0;
  std::vector<SoundEvent> pending_;  // not yet reached by the rendering
  double until_s_ = -std::numeric_limits<double>::infinity(), last_s_ = -std::numeric_limits<double>::infinity();
  double end_s_ = 0.0;  // the latest event (offline_frames')
  bool finished_ = false;
};

}  // namespace gtr::synth
