#include "gtr/compare/analysis.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>

#include "fft.h"
#include "gtr/core/error.h"
#include "gtr/synth/wav_file.h"

namespace gtr::compare {

namespace {

double pitch_hz(double pitch) { return 440.0 * std::pow(2.0, (pitch - 69.0) / 12.0); }

std::size_t power_of_two_near(double samples) {
  std::size_t n = 64;
  while (static_cast<double>(n) * std::sqrt(2.0) < samples) n <<= 1;
  return n;
}

// Where each semitone band takes its value from in an n-point spectrum: the FFT bins inside
// the band (max), or, when the band is narrower than a bin (low pitches), the magnitude
// interpolated at its centre.
struct BandMap {
  std::vector<int> lo, hi;  // inclusive bin range; lo > hi when empty
  std::vector<double> centre_bin;
  BandMap(std::size_t n, double rate) : lo(kBands), hi(kBands), centre_bin(kBands) {
    const double bin_hz = rate / static_cast<double>(n);
    const int last = static_cast<int>(n / 2);
    for (int b = 0; b < kBands; ++b) {
      const double p = kLowestBand + b;
      lo[b] = static_cast<int>(std::ceil(pitch_hz(p - 0.5) / bin_hz));
      hi[b] = std::min(last, static_cast<int>(std::floor(pitch_hz(p + 0.5) / bin_hz)));
      centre_bin[b] = std::min(static_cast<double>(last), pitch_hz(p) / bin_hz);
    }
  }
  template <class F>
  void pool(const std::vector<float>& mag, F&& out) const {
    for (int b = 0; b < kBands; ++b) {
      float v = 0.0f;
      if (lo[b] <= hi[b]) {
        for (int k = lo[b]; k <= hi[b]; ++k) v = std::max(v, mag[static_cast<std::size_t>(k)]);
      } else {
        const double c = centre_bin[b];
        const auto k0 = static_cast<std::size_t>(c);
        const double f = c - static_cast<double>(k0);
        const std::size_t k1 = std::min(k0 + 1, mag.size() - 1);
        v = static_cast<float>((1.0 - f) * mag[k0] + f * mag[k1]);
      }
      out(b, v);
    }
  }
};

}  // namespace

MonoAudio mix_to_mono(const std::vector<float>& interleaved, int channels, double sample_rate) {
  MonoAudio out;
  out.sample_rate = sample_rate;
  if (channels <= 1) {
    out.samples = interleaved;
    return out;
  }
  const std::size_t frames = interleaved.size() / static_cast<std::size_t>(channels);
  out.samples.resize(frames);
  for (std::size_t i = 0; i < frames; ++i) {
    float s = 0.0f;
    for (int c = 0; c < channels; ++c)
      s += interleaved[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)];
    out.samples[i] = s / static_cast<float>(channels);
  }
  return out;
}

void trim_silent_tail(MonoAudio& audio, double threshold_db, double keep_s) {
  float peak = 0.0f;
  for (float s : audio.samples) peak = std::max(peak, std::abs(s));
  if (peak <= 0.0f) {
    audio.samples.clear();
    return;
  }
  const float limit = peak * static_cast<float>(std::pow(10.0, threshold_db / 20.0));
  std::size_t last = audio.samples.size();
  while (last > 0 && std::abs(audio.samples[last - 1]) < limit) --last;
  const auto keep = static_cast<std::size_t>(keep_s * audio.sample_rate);
  audio.samples.resize(std::min(audio.samples.size(), last + keep));
}

MonoAudio load_audio(const std::string& path) {
  const synth::AudioData data = synth::read_audio(path);
  if (data.channels < 1 || data.sample_rate < 4000.0)
    throw InputError(path + ": unusable audio (" + std::to_string(data.channels) + " channels at " +
                     std::to_string(data.sample_rate) + " Hz)");
  MonoAudio mono = mix_to_mono(data.samples, data.channels, data.sample_rate);
  trim_silent_tail(mono);
  return mono;
}

const std::vector<double>& template_weights() {
  // Decaying partials, roughly a plucked string heard through any body; kept generic on purpose.
  static const std::vector<double> w{1.0, 0.8, 0.6, 0.5, 0.4, 0.33, 0.28, 0.25};
  return w;
}

const std::vector<int>& template_offsets() {
  static const std::vector<int> off = [] {
    std::vector<int> o;
    for (std::size_t h = 1; h <= template_weights().size(); ++h)
      o.push_back(static_cast<int>(std::lround(12.0 * std::log2(static_cast<double>(h)))));
    return o;
  }();
  return off;
}

namespace {

constexpr int kClearedHarmonics = 16;
constexpr int kSalienceHarmonics = 10;

int harmonic_offset(int h) { return static_cast<int>(std::lround(12.0 * std::log2(static_cast<double>(h)))); }

float salience_of(const std::vector<float>& rise, int pitch) {
  float s = 0.0f;
  for (int h = 1; h <= kSalienceHarmonics; ++h) {
    const int band = pitch + harmonic_offset(h) - kLowestBand;
    if (band >= kBands) break;
    s += rise[static_cast<std::size_t>(band)] / std::sqrt(static_cast<float>(h));
  }
  return s;
}

void clear_partials(std::vector<float>& rise, int pitch, double bin_hz) {
  for (int h = 1; h <= kClearedHarmonics; ++h) {
    const double f = pitch_hz(pitch) * h;
    const double centre = 69.0 + 12.0 * std::log2(f / 440.0);
    // Peaks are placed to a fraction of a bin, but two partials closer than a bin merge: clear
    // a bin either side.
    const double lo = 69.0 + 12.0 * std::log2(std::max(1.0, f - bin_hz) / 440.0);
    const double hi = 69.0 + 12.0 * std::log2((f + bin_hz) / 440.0);
    const int b0 = static_cast<int>(std::lround(std::min(lo, centre - 0.4))) - kLowestBand;
    const int b1 = static_cast<int>(std::lround(std::max(hi, centre + 0.4))) - kLowestBand;
    if (b0 >= kBands) break;
    for (int b = std::max(0, b0); b <= std::min(kBands - 1, b1); ++b) rise[static_cast<std::size_t>(b)] = 0.0f;
  }
}

// A pitch is a candidate only when its fundamental band rises by itself: not much weaker than
// its strongest partial, or its sub-octave (and every pitch whose partials it holds) would do.
bool fundamental_present(const std::vector<float>& rise, int pitch) {
  const float f = rise[static_cast<std::size_t>(pitch - kLowestBand)];
  if (f <= 0.0f) return false;
  float strongest = 0.0f;
  for (int h = 1; h <= 4; ++h) {
    const int band = pitch + harmonic_offset(h) - kLowestBand;
    if (band < kBands) strongest = std::max(strongest, rise[static_cast<std::size_t>(band)]);
  }
  if (f < 0.2f * strongest) return false;
  // A lone peak (a body thump, a noise burst) is not a note: ask for a second partial.
  int partials = 0;
  for (int h = 1; h <= 6; ++h) {
    const int band = pitch + harmonic_offset(h) - kLowestBand;
    if (band < kBands && rise[static_cast<std::size_t>(band)] >= 0.1f * strongest) ++partials;
  }
  return partials >= 2;
}

}  // namespace

std::vector<PitchSalience> find_pitches(const std::vector<float>& rise, const std::vector<int>& known,
                                        float min_salience, double bin_hz, int max_pitches) {
  std::vector<float> r = rise;
  for (int p : known) clear_partials(r, p, bin_hz);
  std::vector<PitchSalience> out;
  while (static_cast<int>(out.size()) < max_pitches) {
    PitchSalience best;
    for (int p = kLowestPitch; p <= kHighestPitch; ++p) {
      if (!fundamental_present(r, p)) continue;
      const float s = salience_of(r, p);
      if (s > best.salience) best = {p, s};
    }
    if (best.salience < min_salience || best.salience <= 0.0f) break;
    out.push_back(best);
    clear_partials(r, best.pitch, bin_hz);
  }
  return out;
}

float peak_salience(const std::vector<float>& rise) {
  float best = 0.0f;
  for (int p = kLowestPitch; p <= kHighestPitch; ++p) best = std::max(best, salience_of(rise, p));
  return best;
}

struct Analyser::Impl {
  std::size_t pitch_n, onset_n, onset_hop, display_hop;
  BandMap pitch_bands;
  // Each thread of use needs its own scratch; the analyser is used from one thread at a time,
  // but const methods share this, so guard it.
  mutable std::mutex mutex;
  mutable detail::FrameAnalyser pitch_frame;
  mutable std::vector<float> a, b;
  // Templates as (band, weight) lists and their squared norms.
  std::vector<std::vector<std::pair<int, float>>> templates;
  std::vector<float> norm2;
  // The onsets, computed once on first use.
  mutable std::once_flag onsets_once;
  mutable std::vector<double> onsets;

  Impl(const MonoAudio& audio, const AnalysisOptions& o)
      : pitch_n(power_of_two_near(o.pitch_window_s * audio.sample_rate)),
        onset_n(power_of_two_near(o.onset_window_s * audio.sample_rate)),
        onset_hop(std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(o.onset_hop_s * audio.sample_rate)))),
        display_hop(
            std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(o.display_hop_s * audio.sample_rate)))),
        pitch_bands(pitch_n, audio.sample_rate),
        pitch_frame(pitch_n) {
    const auto& w = template_weights();
    const auto& off = template_offsets();
    templates.resize(kPitches);
    norm2.assign(kPitches, 0.0f);
    for (int p = 0; p < kPitches; ++p) {
      for (std::size_t h = 0; h < w.size(); ++h) {
        const int band = kLowestPitch + p + off[h] - kLowestBand;
        if (band >= kBands) break;
        templates[p].push_back({band, static_cast<float>(w[h])});
        norm2[p] += static_cast<float>(w[h] * w[h]);
      }
    }
  }
};

Analyser::Analyser(const MonoAudio& audio, AnalysisOptions options)
    : audio_(audio), options_(options), impl_(std::make_unique<Impl>(audio_, options_)) {}

Analyser::~Analyser() = default;

std::vector<double> Analyser::onsets() const {
  std::call_once(impl_->onsets_once, [this] { impl_->onsets = detect_onsets(); });
  return impl_->onsets;
}

std::vector<double> Analyser::detect_onsets() const {
  const std::size_t n = impl_->onset_n, hop = impl_->onset_hop;
  const double rate = audio_.sample_rate;
  detail::FrameAnalyser frame(n);
  const std::size_t frames = audio_.samples.size() / hop + 1;
  const double bin_hz = rate / static_cast<double>(n);
  const int k_lo = std::max(1, static_cast<int>(40.0 / bin_hz));
  const int k_hi = std::min(static_cast<int>(n / 2) - 1, static_cast<int>(10000.0 / bin_hz));
  // Superflux-style: log magnitude, compared with the max over neighbouring bins of the frame
  // `lag` hops earlier, so vibrato and slow swells do not count as onsets.
  const std::size_t lag =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.01 * rate / static_cast<double>(hop))));
  std::vector<std::vector<float>> history(lag + 1);
  std::vector<float> mag, logmag;
  std::vector<double> flux(frames, 0.0);
  for (std::size_t t = 0; t < frames; ++t) {
    frame.magnitudes(audio_.samples, static_cast<long long>(t * hop) - static_cast<long long>(n / 2), mag);
    logmag.resize(mag.size());
    for (int k = k_lo - 1; k <= k_hi + 1; ++k) {
      const auto u = static_cast<std::size_t>(k);
      logmag[u] = std::log1p(1000.0f * mag[u]);
    }
    std::vector<float>& prev = history[(t + 1) % (lag + 1)];  // the frame `lag` hops ago
    if (t >= lag) {
      double sum = 0.0;
      for (int k = k_lo; k <= k_hi; ++k) {
        const auto u = static_cast<std::size_t>(k);
        const float ref = std::max({prev[u - 1], prev[u], prev[u + 1]});
        sum += std::max(0.0f, logmag[u] - ref);
      }
      flux[t] = sum;
    }
    history[t % (lag + 1)].swap(logmag);  // logmag gets an old frame back; its bins are all rewritten before use
  }
  // Scale: the 99th percentile of the non-zero flux values.
  std::vector<double> sorted;
  for (double f : flux)
    if (f > 0) sorted.push_back(f);
  if (sorted.empty()) return {};
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() * 99 / 100), sorted.end());
  const double scale = sorted[sorted.size() * 99 / 100];
  const double delta = options_.onset_threshold * scale;
  const double hop_s = static_cast<double>(hop) / rate;
  const auto pre_max = static_cast<long>(std::lround(0.03 / hop_s)), post_max = pre_max;
  const auto pre_avg = static_cast<long>(std::lround(0.1 / hop_s)),
             post_avg = static_cast<long>(std::lround(0.03 / hop_s));
  std::vector<double> out;
  const auto nf = static_cast<long>(frames);
  for (long t = 0; t < nf; ++t) {
    const double v = flux[static_cast<std::size_t>(t)];
    if (v <= delta) continue;
    bool is_max = true;
    for (long u = std::max(0L, t - pre_max); u <= std::min(nf - 1, t + post_max) && is_max; ++u)
      if (flux[static_cast<std::size_t>(u)] > v || (u < t && flux[static_cast<std::size_t>(u)] == v)) is_max = false;
    if (!is_max) continue;
    double mean = 0.0;
    long count = 0;
    for (long u = std::max(0L, t - pre_avg); u <= std::min(nf - 1, t + post_avg); ++u, ++count)
      mean += flux[static_cast<std::size_t>(u)];
    mean /= static_cast<double>(std::max(1L, count));
    if (v < mean + delta) continue;
    // The flux peaks when the onset has just entered the frame's centre half; `lag` hops of
    // comparison place the peak about half a lag late.
    const double time = static_cast<double>(t) * hop_s - 0.5 * static_cast<double>(lag) * hop_s;
    if (!out.empty() && time - out.back() < options_.onset_min_gap_s) continue;
    out.push_back(std::max(0.0, time));
  }
  return out;
}

std::vector<float> Analyser::rise_at(double time_s, std::vector<float>* level, std::vector<float>* level_before) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const double rate = audio_.sample_rate;
  const auto n = static_cast<long long>(impl_->pitch_n);
  // The "after" frame starts a little before the onset (onset times carry a few ms of error);
  // the "before" frame ends a little earlier still, so it never contains the new note's attack.
  const auto after_start = static_cast<long long>(std::llround((time_s - 0.005) * rate));
  const auto before_start = static_cast<long long>(std::llround((time_s - 0.012) * rate)) - n;
  impl_->pitch_frame.magnitudes(audio_.samples, after_start, impl_->a);
  impl_->pitch_frame.magnitudes(audio_.samples, before_start, impl_->b);
  const std::vector<float>& a = impl_->a;
  const std::vector<float>& b = impl_->b;
  // Spectral peaks of the "after" frame, their frequency refined by a parabola through the log
  // magnitudes: each partial lands in exactly one semitone band, even at low pitches where a
  // window's main lobe spans several semitones.
  std::vector<float> rise(kBands, 0.0f);
  if (level) level->assign(kBands, 0.0f);
  if (level_before) level_before->assign(kBands, 0.0f);
  const double bin_hz = rate / static_cast<double>(n);
  float peak = 0.0f;
  for (float v : a) peak = std::max(peak, v);
  const float floor = peak * 1e-4f;
  for (std::size_t k = 2; k + 2 < a.size(); ++k) {
    if (!(a[k] > a[k - 1] && a[k] >= a[k + 1]) || a[k] < floor) continue;
    const double l = std::log(a[k - 1] + 1e-12), c = std::log(a[k] + 1e-12), r = std::log(a[k + 1] + 1e-12);
    const double denom = l - 2.0 * c + r;
    const double delta = denom < 0 ? std::clamp(0.5 * (l - r) / denom, -0.5, 0.5) : 0.0;
    const double hz = (static_cast<double>(k) + delta) * bin_hz;
    if (hz < 20.0) continue;
    const double pitch = 69.0 + 12.0 * std::log2(hz / 440.0);
    const int band = static_cast<int>(std::lround(pitch)) - kLowestBand;
    if (band < 0 || band >= kBands) continue;
    const float mag = static_cast<float>(std::exp(c - 0.25 * (l - r) * delta));
    const float before = std::max({b[k - 1], b[k], b[k + 1]});
    const float up = std::max(0.0f, mag - before);
    rise[static_cast<std::size_t>(band)] = std::max(rise[static_cast<std::size_t>(band)], up);
    if (level && mag > (*level)[static_cast<std::size_t>(band)]) {
      (*level)[static_cast<std::size_t>(band)] = mag;
      if (level_before) (*level_before)[static_cast<std::size_t>(band)] = before;
    }
  }
  return rise;
}

PitchActivations Analyser::decompose(const std::vector<float>& rise, const std::vector<float>& penalty) const {
  // Coordinate descent on 0.5 |rise - sum a_p T_p|^2 + sum penalty_p a_p with a_p >= 0.
  std::vector<float> residual = rise;
  PitchActivations a(kPitches, 0.0f);
  for (int sweep = 0; sweep < 40; ++sweep) {
    float change = 0.0f;
    for (int p = 0; p < kPitches; ++p) {
      const auto& tp = impl_->templates[static_cast<std::size_t>(p)];
      if (tp.empty()) continue;
      float g = 0.0f;
      for (const auto& [band, w] : tp) g += w * residual[static_cast<std::size_t>(band)];
      const float pen = penalty.empty() ? 0.0f : penalty[static_cast<std::size_t>(p)];
      const float old = a[static_cast<std::size_t>(p)];
      const float updated = std::max(0.0f, old + (g - pen) / impl_->norm2[static_cast<std::size_t>(p)]);
      const float d = updated - old;
      if (d != 0.0f) {
        for (const auto& [band, w] : tp) residual[static_cast<std::size_t>(band)] -= d * w;
        a[static_cast<std::size_t>(p)] = updated;
        change = std::max(change, std::abs(d));
      }
    }
    if (change < 1e-6f) break;
  }
  return a;
}

double Analyser::bin_hz() const { return audio_.sample_rate / static_cast<double>(impl_->pitch_n); }

double Analyser::pitch_window_s() const { return static_cast<double>(impl_->pitch_n) / audio_.sample_rate; }

Spectrogram Analyser::spectrogram() const {
  Spectrogram s;
  s.hop_s = static_cast<double>(impl_->display_hop) / audio_.sample_rate;
  s.frames = audio_.samples.size() / impl_->display_hop + 1;
  s.db.assign(s.frames * kBands, -120.0f);
  detail::FrameAnalyser frame(impl_->pitch_n);
  std::vector<float> mag;
  for (std::size_t t = 0; t < s.frames; ++t) {
    frame.magnitudes(audio_.samples,
                     static_cast<long long>(t * impl_->display_hop) - static_cast<long long>(impl_->pitch_n / 2), mag);
    impl_->pitch_bands.pool(mag, [&](int band, float v) {
      s.db[t * kBands + static_cast<std::size_t>(band)] = 20.0f * std::log10(std::max(v, 1e-6f));
    });
  }
  return s;
}

}  // namespace gtr::compare
