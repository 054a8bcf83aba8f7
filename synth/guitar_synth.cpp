#include "gtr/synth/guitar_synth.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#define GTR_SYNTH_HAVE_MXCSR 1
#endif

namespace gtr::synth {

namespace {

constexpr double kPi = std::numbers::pi;

// xorshift32: cheap, deterministic, allocation-free. Returns [-1, 1).
float next_noise(std::uint32_t& state) {
  state ^= state << 13;
  state ^= state >> 17;
  state ^= state << 5;
  return static_cast<float>(static_cast<double>(state) * (2.0 / 4294967296.0) - 1.0);
}

double midi_to_hz(int pitch) { return 440.0 * std::pow(2.0, (pitch - 69) / 12.0); }

// Flush denormals to zero while rendering (restored afterwards so the caller's thread is unchanged).
class DenormalGuard {
 public:
#ifdef GTR_SYNTH_HAVE_MXCSR
  DenormalGuard() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }  // FTZ | DAZ
  ~DenormalGuard() { _mm_setcsr(saved_); }

 private:
  unsigned saved_;
#else
  DenormalGuard() = default;
#endif
};

// Soft limiter: identity below the knee, then a rational curve that approaches but never reaches 1.
inline float soft_limit(float v) {
  constexpr float kKnee = 0.9f;
  const float a = std::fabs(v);
  if (a <= kKnee) return v;
  const float u = (a - kKnee) / (1.0f - kKnee);
  return std::copysign(std::min(kKnee + (1.0f - kKnee) * (u / (1.0f + u)), 0.99999f), v);
}

struct BodyMode {
  double hz, q, gain;
};
// Main low modes of a classical guitar body (Helmholtz air mode, the top's first modes) and of a
// steel-string flat-top, which sits a little lower and rings a little less.
constexpr std::array<BodyMode, 4> kNylonBody{
    {{100.0, 8.0, 0.6}, {204.0, 14.0, 0.5}, {400.0, 12.0, 0.35}, {560.0, 14.0, 0.25}}};
constexpr std::array<BodyMode, 4> kSteelBody{
    {{98.0, 8.0, 0.5}, {190.0, 13.0, 0.45}, {380.0, 12.0, 0.3}, {520.0, 14.0, 0.25}}};

// Decay times: nylon strings ring a few seconds and lose their highs fast; steel rings longer and
// brighter. Index 0 = string 1 (high E).
constexpr StringSetDecay kNylonDecay{{3.0, 3.6, 4.2, 5.0, 6.0, 7.0}, {0.40, 0.38, 0.35, 0.30, 0.28, 0.25}};
constexpr StringSetDecay kSteelDecay{{5.0, 6.0, 7.0, 8.0, 10.0, 12.0}, {1.2, 1.1, 1.0, 0.9, 0.8, 0.7}};

constexpr double kFadeSeconds = 0.006;  // crossfade of a note ended by a new pluck
constexpr double kDampEnvT60 = 0.08;    // output decay after kDamp
constexpr double kMuteT60 = 0.06, kMuteHighT60 = 0.015;
constexpr float kSilence = 3e-6f;  // -110 dBFS after the master gain

}  // namespace

std::optional<StringSet> parse_string_set(std::string_view text) {
  if (text == "nylon") return StringSet::kNylon;
  if (text == "steel") return StringSet::kSteel;
  return std::nullopt;
}

std::optional<Attack> parse_attack(std::string_view text) {
  if (text == "finger") return Attack::kFinger;
  if (text == "nail") return Attack::kNail;
  return std::nullopt;
}

const StringSetDecay& decay_times(StringSet set) { return set == StringSet::kSteel ? kSteelDecay : kNylonDecay; }

GuitarSynth::GuitarSynth(SynthConfig config)
    : config_(config), rate_(std::clamp(config.sample_rate, 8000.0, 192000.0)), noise_(config.seed ? config.seed : 1u) {
  // Longest loop: 20 Hz, below the lowest string of any sane tuning.
  line_size_ = 64;
  while (static_cast<double>(line_size_) < rate_ / 20.0 + 8.0) line_size_ <<= 1;
  line_mask_ = line_size_ - 1;
  lines_.assign(kStrings * line_size_, 0.0f);
  scratch_.assign(line_size_, 0.0f);
  fade_frames_ = static_cast<std::size_t>(std::lround(kFadeSeconds * rate_));
  fades_.assign(kStrings * fade_frames_, 0.0f);
  fade_ramp_.resize(fade_frames_);
  for (std::size_t i = 0; i < fade_frames_; ++i)  // raised cosine, 1 -> 0
    fade_ramp_[i] =
        static_cast<float>(0.5 * (1.0 + std::cos(kPi * static_cast<double>(i) / static_cast<double>(fade_frames_))));
  env_mul_.fill(1.0f);

  const auto& modes = config_.strings == StringSet::kSteel ? kSteelBody : kNylonBody;
  for (std::size_t m = 0; m < kModes; ++m) {
    const double r = std::exp(-kPi * modes[m].hz / (modes[m].q * rate_));
    const double theta = 2.0 * kPi * modes[m].hz / rate_;
    mode_p1_[m] = static_cast<float>(2.0 * r * std::cos(theta));
    mode_p2_[m] = static_cast<float>(r * r);
    mode_c_[m] = static_cast<float>(modes[m].gain * (1.0 - r * r) / 2.0);  // ~unit gain at the peak
  }
  dry_ = 0.8f;
}

int GuitarSynth::active_voices() const { return static_cast<int>(std::count(active_.begin(), active_.end(), true)); }

GuitarSynth::LoopDesign GuitarSynth::design_loop(double f0, double t60_f0, double t60_high) const {
  const double fs = rate_;
  const double w0 = 2.0 * kPi * f0 / fs;
  // Loss per period at the fundamental and at a high partial: after T60 seconds (T60 * f0 trips
  // round the loop) the partial is 60 dB down.
  double fh = std::max(StringSetDecay::kHighHz, 2.0 * f0);
  fh = std::min(fh, 0.45 * fs);
  t60_high = std::min(t60_high * StringSetDecay::kHighHz / std::max(fh, StringSetDecay::kHighHz), 0.9 * t60_f0);
  const double wh = 2.0 * kPi * fh / fs;
  const double g0 = std::pow(10.0, -3.0 / (t60_f0 * f0));
  const double gh = std::pow(10.0, -3.0 / (t60_high * f0));
  // |H(w)|^2 ∝ 1 / (1 + 2a cos w + a^2); the ratio R = |H(wh)| / |H(w0)| gives a quadratic in a
  // whose roots are reciprocal: take the one inside the unit circle.
  const double r2 = (gh / g0) * (gh / g0);
  const double qa = r2 - 1.0, qb = 2.0 * (r2 * std::cos(wh) - std::cos(w0));
  double a = 0.0;
  if (std::fabs(qa) > 1e-12) {
    const double disc = qb * qb - 4.0 * qa * qa;
    if (disc <= 0.0) {
      a = -qb / (2.0 * qa);
    } else {
      const double s = std::sqrt(disc);
      const double r1 = (-qb + s) / (2.0 * qa), rr = (-qb - s) / (2.0 * qa);
      a = std::fabs(r1) < std::fabs(rr) ? r1 : rr;
    }
  }
  a = std::clamp(a, -0.97, 0.0);
  // The lowpass peaks at DC with gain g: keep it under 1 or the loop grows (an unreachable pair of
  // decay times at high f0 / low rates would ask for more).
  const double g = std::min(g0 * std::sqrt(1.0 + 2.0 * a * std::cos(w0) + a * a) / (1.0 + a), 0.99995);

  // Phase delay of the loss filter at the fundamental: the samples plain KS forgets.
  const double tau_loss = -std::atan2(a * std::sin(w0), 1.0 + a * std::cos(w0)) / w0;
  const double period = fs / f0;
  double whole = std::floor(period - tau_loss - 0.5);
  whole = std::clamp(whole, 2.0, static_cast<double>(line_size_ - 8));
  const double d = period - tau_loss - whole;  // in [0.5, 1.5): the allpass's share
  // First-order allpass with phase delay exactly d at w0: eta = sin(w0 (1 - d) / 2) / sin(w0 (1 + d) / 2)
  // (tends to Thiran's (1 - d) / (1 + d) as w0 -> 0).
  const double eta = std::sin(w0 * (1.0 - d) / 2.0) / std::sin(w0 * (1.0 + d) / 2.0);

  LoopDesign out;
  out.length = static_cast<std::size_t>(whole);
  out.b0 = static_cast<float>(g * (1.0 + a));
  out.a1 = static_cast<float>(a);
  out.eta = static_cast<float>(eta);
  return out;
}

void GuitarSynth::capture_fade(std::size_t k) {
  float* fade = fades_.data() + k * fade_frames_;
  // Keep what is left of an earlier fade on this string.
  const std::size_t left = fade_len_[k] - std::min(fade_pos_[k], fade_len_[k]);
  std::copy(fade + fade_pos_[k], fade + fade_pos_[k] + left, fade);
  std::fill(fade + left, fade + fade_frames_, 0.0f);
  // Run the old note on for fade_frames_ samples under a raised-cosine ramp. It writes delay-line
  // slots at and after write_, which the new note overwrites before it reads them.
  float* line = lines_.data() + k * line_size_;
  float lp = loss_state_[k], yp = ap_state_[k], env = env_[k];
  const float b0 = b0_[k], a1 = a1_[k], eta = eta_[k], em = env_mul_[k];
  const std::size_t len = length_[k];
  std::size_t w = write_;
  const float* ramp = fade_ramp_.data();
  for (std::size_t i = 0; i < fade_frames_; ++i, ++w) {
    const float x = line[(w - len) & line_mask_];
    const float l = b0 * x - a1 * lp;
    const float y = (eta * l + lp) - eta * yp;
    lp = l;
    yp = y;
    line[w & line_mask_] = y;
    fade[i] += env * x * ramp[i];
    env *= em;
  }
  fade_pos_[k] = 0;
  fade_len_[k] = fade_frames_;
}

void GuitarSynth::start_note(int string, int pitch, float velocity, bool muted) {
  const auto k = static_cast<std::size_t>(string - 1);
  const double fs = rate_;
  const double f0 = std::clamp(midi_to_hz(pitch), 20.0, fs / 4.0);
  const int open = config_.tuning.open(string);
  const int fret = std::clamp(pitch - open, 0, 36);
  const double f_open = midi_to_hz(open);
  const StringSetDecay& decay = decay_times(config_.strings);
  // Shorter, higher (fretted) notes lose more per second: T60 falls as the square root of f0.
  double t60 = decay.t60_open_s[k] * std::sqrt(std::min(1.0, f_open / f0));
  double t60_high = decay.t60_high_s[k];
  if (muted) {
    t60 = kMuteT60;
    t60_high = kMuteHighT60;
  }
  if (active_[k]) capture_fade(k);
  const LoopDesign loop = design_loop(f0, t60, t60_high);
  const std::size_t len = loop.length;

  // Excitation: seeded noise, the dynamics lowpass (brighter when louder, brighter with a nail),
  // the pluck-position comb, no DC, scaled to the velocity.
  const float v = std::clamp(velocity, 0.0f, 1.0f);
  double cutoff_hz = config_.attack == Attack::kNail ? 1500.0 + 9000.0 * v * v : 700.0 + 4000.0 * v * v;
  if (muted) cutoff_hz = 400.0 + 600.0 * v;
  const auto pole = static_cast<float>(std::exp(-2.0 * kPi * std::min(cutoff_hz, 0.45 * fs) / fs));
  float* s = scratch_.data();
  for (std::size_t j = 0; j < len; ++j) s[j] = next_noise(noise_);
  float state = 0.0f;
  for (int pass = 0; pass < 2; ++pass)  // twice round the period so the filter has no start-up edge
    for (std::size_t j = 0; j < len; ++j) s[j] = state = (1.0f - pole) * s[j] + pole * state;

  const double vibrating_mm = config_.scale_length_mm * std::pow(2.0, -fret / 12.0);
  const double beta = std::clamp(config_.pluck_from_bridge_mm / vibrating_mm, 0.02, 0.5);
  const auto comb = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(beta * static_cast<double>(len))));
  float* line = lines_.data() + k * line_size_;
  const std::size_t start = write_ - len;  // the next `len` reads come from here on
  double mean = 0.0;
  const std::size_t lag = comb % len;
  for (std::size_t j = 0; j < len; ++j) {
    const float e = s[j] - s[j >= lag ? j - lag : j + len - lag];
    line[(start + j) & line_mask_] = e;
    mean += e;
  }
  mean /= static_cast<double>(len);
  double energy = 0.0;
  for (std::size_t j = 0; j < len; ++j) {
    float& e = line[(start + j) & line_mask_];
    e = static_cast<float>(e - mean);
    energy += static_cast<double>(e) * e;
  }
  const double rms = std::sqrt(energy / static_cast<double>(len));
  const double amplitude = (muted ? 0.6 : 1.0) * v;
  const auto scale = static_cast<float>(rms > 0.0 ? amplitude / rms : 0.0);
  for (std::size_t j = 0; j < len; ++j) line[(start + j) & line_mask_] *= scale;

  length_[k] = len;
  b0_[k] = loop.b0;
  a1_[k] = loop.a1;
  eta_[k] = loop.eta;
  loss_state_[k] = 0.0f;
  ap_state_[k] = 0.0f;
  env_[k] = 1.0f;
  env_mul_[k] = 1.0f;
  f0_[k] = f0;
  active_[k] = true;
}

void GuitarSynth::damp(int string) {
  const auto k = static_cast<std::size_t>(string - 1);
  if (!active_[k]) return;
  // A finger on the string: the output fades on a fast exponential, continuous from the current
  // level so nothing clicks. (Cutting the loop gain instead would step the output one period later.)
  // The loop itself rings on unheard until the silence check switches it off.
  env_mul_[k] = std::min(env_mul_[k], static_cast<float>(std::pow(10.0, -3.0 / (kDampEnvT60 * rate_))));
}

void GuitarSynth::handle(const SoundEvent& e) {
  if (e.string < 1 || e.string > kStrings) return;
  switch (e.kind) {
    case SoundKind::kPluck:
      start_note(e.string, e.pitch, e.velocity, false);
      break;
    case SoundKind::kMute:
      start_note(e.string, e.pitch, e.velocity, true);
      break;
    case SoundKind::kDamp:
      damp(e.string);
      break;
  }
}

void GuitarSynth::check_silence() {
  for (std::size_t k = 0; k < kStrings; ++k) {
    if (!active_[k]) continue;
    // The loop's contents (the last `length` samples written) as at most two contiguous runs.
    const float* line = lines_.data() + k * line_size_;
    const std::size_t begin = (write_ - length_[k]) & line_mask_;
    const std::size_t first = std::min(length_[k], line_size_ - begin);
    float peak = 0.0f;
    for (std::size_t j = 0; j < first; ++j) peak = std::max(peak, std::fabs(line[begin + j]));
    for (std::size_t j = 0; j < length_[k] - first; ++j) peak = std::max(peak, std::fabs(line[j]));
    if (peak * env_[k] * config_.gain < kSilence) {
      // Zero gains and states: the loop now computes exact zeros (no denormal tail).
      b0_[k] = a1_[k] = eta_[k] = 0.0f;
      loss_state_[k] = ap_state_[k] = env_[k] = 0.0f;
      env_mul_[k] = 1.0f;
      active_[k] = false;
    }
  }
}

// The inner loop: all six strings per sample, as two 4-wide vectors (GCC/Clang vector extensions,
// SSE on x86-64): the six recursions advance together, with no branches or virtual calls. Only the
// delay-line reads and writes are scalar (each string has its own length). Inactive strings run
// with zero gains, cheaper than a branch per sample; lanes 6 and 7 are padding.
namespace {
typedef float v4sf __attribute__((vector_size(16)));
inline v4sf load4(const std::array<float, kStrings>& a, std::size_t base) {
  v4sf v = {0.0f, 0.0f, 0.0f, 0.0f};
  for (std::size_t j = 0; j < 4 && base + j < kStrings; ++j) v[j] = a[base + j];
  return v;
}
inline void store4(std::array<float, kStrings>& a, std::size_t base, v4sf v) {
  for (std::size_t j = 0; j < 4 && base + j < kStrings; ++j) a[base + j] = v[j];
}
}  // namespace

void GuitarSynth::run_strings(float* __restrict out, std::size_t frames) {
  static_assert(kStrings == 6, "the inner loop packs six strings into 4 + 2 lanes");
  float* __restrict const l0 = lines_.data();
  float* __restrict const l1 = l0 + line_size_;
  float* __restrict const l2 = l1 + line_size_;
  float* __restrict const l3 = l2 + line_size_;
  float* __restrict const l4 = l3 + line_size_;
  float* __restrict const l5 = l4 + line_size_;
  const std::size_t mask = line_mask_;
  const v4sf b0a = load4(b0_, 0), b0b = load4(b0_, 4), a1a = load4(a1_, 0), a1b = load4(a1_, 4);
  const v4sf etaa = load4(eta_, 0), etab = load4(eta_, 4), ema = load4(env_mul_, 0), emb = load4(env_mul_, 4);
  v4sf lpa = load4(loss_state_, 0), lpb = load4(loss_state_, 4), ypa = load4(ap_state_, 0), ypb = load4(ap_state_, 4);
  v4sf enva = load4(env_, 0), envb = load4(env_, 4);
  const std::size_t n0 = length_[0], n1 = length_[1], n2 = length_[2], n3 = length_[3], n4 = length_[4],
                    n5 = length_[5];
  std::size_t w = write_;
  for (std::size_t i = 0; i < frames; ++i, ++w) {
    const v4sf xa = {l0[(w - n0) & mask], l1[(w - n1) & mask], l2[(w - n2) & mask], l3[(w - n3) & mask]};
    const v4sf xb = {l4[(w - n4) & mask], l5[(w - n5) & mask], 0.0f, 0.0f};
    // Written so each recursion's critical path is one multiply and one add (no -ffast-math, so the
    // compiler keeps this order): the loss filter l = b0 x - a l', then the allpass
    // y = (eta l + l') - eta y'.
    const v4sf la = b0a * xa - a1a * lpa, lb = b0b * xb - a1b * lpb;
    const v4sf ya = (etaa * la + lpa) - etaa * ypa, yb = (etab * lb + lpb) - etab * ypb;
    lpa = la;
    lpb = lb;
    ypa = ya;
    ypb = yb;
    const std::size_t wi = w & mask;
    l0[wi] = ya[0];
    l1[wi] = ya[1];
    l2[wi] = ya[2];
    l3[wi] = ya[3];
    l4[wi] = yb[0];
    l5[wi] = yb[1];
    // Tap before the loss filter: a change of loop gain reaches the output a period later.
    const v4sf tap = enva * xa + envb * xb;
    enva *= ema;
    envb *= emb;
    out[i] += (tap[0] + tap[1]) + (tap[2] + tap[3]);
  }
  write_ = w;
  store4(loss_state_, 0, lpa);
  store4(loss_state_, 4, lpb);
  store4(ap_state_, 0, ypa);
  store4(ap_state_, 4, ypb);
  store4(env_, 0, enva);
  store4(env_, 4, envb);
}

void GuitarSynth::run_fades(float* out, std::size_t frames) {
  for (std::size_t k = 0; k < kStrings; ++k) {
    if (fade_pos_[k] >= fade_len_[k]) continue;
    const float* fade = fades_.data() + k * fade_frames_ + fade_pos_[k];
    const std::size_t n = std::min(frames, fade_len_[k] - fade_pos_[k]);
    for (std::size_t i = 0; i < n; ++i) out[i] += fade[i];
    fade_pos_[k] += n;
  }
}

void GuitarSynth::run_output(float* out, std::size_t frames) {
  const float gain = config_.gain;
  if (!config_.body) {
    for (std::size_t i = 0; i < frames; ++i) out[i] = soft_limit(gain * out[i]);
    return;
  }
  static_assert(kModes == 4, "the body runs its four modes as one vector");
  const v4sf c = {mode_c_[0], mode_c_[1], mode_c_[2], mode_c_[3]};
  const v4sf p1 = {mode_p1_[0], mode_p1_[1], mode_p1_[2], mode_p1_[3]};
  const v4sf p2 = {mode_p2_[0], mode_p2_[1], mode_p2_[2], mode_p2_[3]};
  v4sf y1 = {mode_y1_[0], mode_y1_[1], mode_y1_[2], mode_y1_[3]};
  v4sf y2 = {mode_y2_[0], mode_y2_[1], mode_y2_[2], mode_y2_[3]};
  float x1 = x1_, x2 = x2_;
  for (std::size_t i = 0; i < frames; ++i) {
    const float x = out[i];
    const v4sf y = (c * (x - x2) - p2 * y2) + p1 * y1;  // only p1 * y1 + ... on the critical path
    y2 = y1;
    y1 = y;
    x2 = x1;
    x1 = x;
    out[i] = soft_limit(gain * (dry_ * x + ((y[0] + y[1]) + (y[2] + y[3]))));
  }
  for (std::size_t m = 0; m < kModes; ++m) {
    mode_y1_[m] = y1[m];
    mode_y2_[m] = y2[m];
  }
  x1_ = x1;
  x2_ = x2;
}

std::uint64_t GuitarSynth::frame_of(const SoundEvent& e) const {
  const double f = std::nearbyint(e.time_s * rate_);
  return f > 0.0 ? static_cast<std::uint64_t>(f) : 0u;
}

std::size_t GuitarSynth::render(float* out, std::size_t frames, std::span<const SoundEvent> events) {
  DenormalGuard guard;
  std::size_t consumed = 0, i = 0;
  while (i < frames) {
    while (consumed < events.size() && frame_of(events[consumed]) <= frame_) handle(events[consumed++]);
    if (frame_ % kCheckFrames == 0) check_silence();
    std::uint64_t n = frames - i;
    n = std::min<std::uint64_t>(n, kCheckFrames - frame_ % kCheckFrames);
    if (consumed < events.size()) n = std::min(n, frame_of(events[consumed]) - frame_);
    float* seg = out + i;
    std::fill(seg, seg + n, 0.0f);
    run_strings(seg, n);
    run_fades(seg, n);
    run_output(seg, n);
    frame_ += n;
    i += n;
  }
  return consumed;
}

namespace {

std::vector<SoundEvent> sorted_by_time(const std::vector<SoundEvent>& events) {
  std::vector<SoundEvent> sorted = events;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
  return sorted;
}

}  // namespace

std::size_t offline_frames(const std::vector<SoundEvent>& events, const SynthConfig& config, double tail_s) {
  double end_s = 0.0;
  for (const SoundEvent& e : events) end_s = std::max(end_s, e.time_s);
  const double rate = std::clamp(config.sample_rate, 8000.0, 192000.0);
  return static_cast<std::size_t>(std::ceil((end_s + std::max(0.0, tail_s)) * rate));
}

std::vector<float> render_offline(const std::vector<SoundEvent>& events, const SynthConfig& config, double tail_s,
                                  std::size_t block_frames) {
  const std::vector<SoundEvent> sorted = sorted_by_time(events);
  GuitarSynth synth(config);
  const std::size_t total = offline_frames(sorted, config, tail_s);
  std::vector<float> out(total, 0.0f);
  block_frames = std::max<std::size_t>(1, block_frames);
  std::span<const SoundEvent> pending(sorted);
  for (std::size_t pos = 0; pos < total; pos += block_frames) {
    const std::size_t n = std::min(block_frames, total - pos);
    pending = pending.subspan(synth.render(out.data() + pos, n, pending));
  }
  return out;
}

// The same sequence of synth.render calls as render_offline (blocks of block_frames from frame 0;
// a block never straddles two chunks, so a chunk is a whole number of blocks but the last), into
// one reused chunk buffer.
std::size_t render_offline_stream(const std::vector<SoundEvent>& events, const SynthConfig& config,
                                  const std::function<void(std::span<const float>)>& sink, double tail_s,
                                  std::size_t block_frames) {
  const std::vector<SoundEvent> sorted = sorted_by_time(events);
  OfflineRenderer r(config, sink, tail_s, block_frames);
  r.add(sorted, std::numeric_limits<double>::infinity());
  return r.finish();
}

OfflineRenderer::OfflineRenderer(const SynthConfig& config, std::function<void(std::span<const float>)> sink,
                                 double tail_s, std::size_t block_frames)
    : synth_(config),
      sink_(std::move(sink)),
      tail_s_(tail_s),
      rate_(std::clamp(config.sample_rate, 8000.0, 192000.0)),
      block_(std::max<std::size_t>(1, block_frames)),
      chunk_(std::max<std::size_t>(1, kOfflineChunkFrames / block_) * block_) {}

std::size_t OfflineRenderer::frames_for(double end_s) const {
  return static_cast<std::size_t>(std::ceil((end_s + std::max(0.0, tail_s_)) * rate_));  // offline_frames'
}

std::size_t OfflineRenderer::render_to(std::size_t frame, std::span<const SoundEvent> events, bool last) {
  std::size_t taken = 0;
  while (rendered_ + (last ? 1 : block_) <= frame) {
    if (buf_.empty()) buf_.assign(chunk_, 0.0f);
    const std::size_t n = std::min(block_, frame - rendered_);
    taken += synth_.render(buf_.data() + buffered_, n, events.subspan(taken));
    buffered_ += n;
    rendered_ += n;
    if (buffered_ == chunk_ || (last && rendered_ == frame)) {
      sink_(std::span<const float>(buf_.data(), buffered_));
      buffered_ = 0;
    }
  }
  return taken;
}

void OfflineRenderer::add(std::span<const SoundEvent> events, double until_s) {
  if (finished_) throw std::invalid_argument("OfflineRenderer::add: after finish");
  if (until_s < until_s_) throw std::invalid_argument("OfflineRenderer::add: the horizon went back");
  double last = last_s_;
  for (const SoundEvent& e : events) {
    if (e.time_s < until_s_ || e.time_s < last)
      throw std::invalid_argument("OfflineRenderer::add: an event at " + std::to_string(e.time_s) + " s, out of order");
    last = e.time_s;
  }
  if (!events.empty()) last_s_ = last, end_s_ = std::max(end_s_, last);
  until_s_ = until_s;
  // No later event sounds before frame floor(until * rate) (an event starts at its nearest frame),
  // and the piece lasts at least as long as the events so far say.
  std::size_t frame = frames_for(end_s_);
  if (until_s < std::numeric_limits<double>::infinity())
    frame = std::min(frame, static_cast<std::size_t>(std::max(0.0, std::floor(until_s * rate_))));
  if (pending_.empty()) {  // straight from the caller's events; keep what the rendering did not reach
    const std::size_t taken = render_to(frame, events);
    pending_.assign(events.begin() + static_cast<std::ptrdiff_t>(taken), events.end());
  } else {
    pending_.insert(pending_.end(), events.begin(), events.end());
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(render_to(frame, pending_)));
  }
}

std::size_t OfflineRenderer::finish() {
  if (finished_) throw std::invalid_argument("OfflineRenderer::finish: twice");
  finished_ = true;
  const std::size_t total = frames_for(end_s_);
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(render_to(total, pending_, true)));
  if (buffered_ > 0) sink_(std::span<const float>(buf_.data(), buffered_)), buffered_ = 0;
  return total;
}

}  // namespace gtr::synth
