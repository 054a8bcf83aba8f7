#include "gtr/compare/basic_pitch.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <queue>
#include <tuple>

#include "gtr/core/error.h"
#include "tfjs_graph.h"

#ifndef GTR_BASIC_PITCH_DIR
#define GTR_BASIC_PITCH_DIR ""
#endif

namespace gtr::compare {

namespace {

// The graph's output nodes (basic-pitch's inference.ts: OUTPUT_TO_TENSOR_NAME).
const char* const kNoteNode = "Identity_1";
const char* const kOnsetNode = "Identity_2";
const char* const kContourNode = "Identity";

constexpr int kOverlapSamples = kBasicPitchOverlapFrames * kBasicPitchHop;  // 7,680
constexpr int kWindowHop = kBasicPitchWindow - kOverlapSamples;             // 36,164
constexpr int kAnnotationsFps = 86;  // floor(22050 / 256), as Basic Pitch counts output frames

}  // namespace

struct BasicPitch::Impl {
  detail::Graph graph;
  std::string dir;
};

BasicPitch::BasicPitch(const std::string& model_dir) : impl_(std::make_unique<Impl>()) {
  if (model_dir.empty())
    throw InputError(
        "the Basic Pitch model was not fetched at build time (configure with -DGTR_FETCH_BASIC_PITCH=ON, "
        "or set GTR_BASIC_PITCH_MODEL to a folder holding model.json)");
  impl_->graph = detail::Graph::load(model_dir);
  impl_->dir = model_dir;
  // The graph must be Basic Pitch's: one window in, the three posteriorgrams out.
  detail::Tensor probe;
  probe.shape = {1, kBasicPitchWindow, 1};
  probe.f.assign(static_cast<std::size_t>(kBasicPitchWindow), 0.0f);
  const auto out = impl_->graph.run(probe, {kNoteNode, kOnsetNode, kContourNode});
  const std::vector<long> notes{1, kBasicPitchWindowFrames, kBasicPitchNotes};
  const std::vector<long> contours{1, kBasicPitchWindowFrames, kBasicPitchContourBins};
  if (out[0].shape != notes || out[1].shape != notes || out[2].shape != contours)
    throw InputError(model_dir + "/model.json: not Basic Pitch's graph (its outputs have unexpected shapes)");
}

BasicPitch::~BasicPitch() = default;
BasicPitch::BasicPitch(BasicPitch&&) noexcept = default;
BasicPitch& BasicPitch::operator=(BasicPitch&&) noexcept = default;

std::string BasicPitch::default_model_dir() {
  if (const char* env = std::getenv("GTR_BASIC_PITCH_MODEL"); env && *env) return env;
  return GTR_BASIC_PITCH_DIR;
}

Posteriorgrams BasicPitch::posteriorgrams(const std::vector<float>& samples) const {
  Posteriorgrams p;
  const std::size_t padded = samples.size() + kOverlapSamples / 2;
  const std::size_t windows = (padded + kWindowHop - 1) / kWindowHop;
  const std::size_t wanted =
      static_cast<std::size_t>(std::floor(static_cast<double>(samples.size()) * (kAnnotationsFps / kBasicPitchRate)));
  constexpr int kKeep = kBasicPitchWindowFrames - kBasicPitchOverlapFrames;
  constexpr int kSkip = kBasicPitchOverlapFrames / 2;
  p.note.reserve(wanted * kBasicPitchNotes);
  p.onset.reserve(wanted * kBasicPitchNotes);
  p.contour.reserve(wanted * kBasicPitchContourBins);
  detail::Tensor window;
  window.shape = {1, kBasicPitchWindow, 1};
  for (std::size_t w = 0; w < windows && p.frames < wanted; ++w) {
    // Window w covers padded samples [w * hop, w * hop + window); the first 3,840 are zeros.
    window.f.assign(static_cast<std::size_t>(kBasicPitchWindow), 0.0f);
    const long start = static_cast<long>(w) * kWindowHop - kOverlapSamples / 2;
    for (long k = 0; k < kBasicPitchWindow; ++k) {
      const long s = start + k;
      if (s >= 0 && s < static_cast<long>(samples.size()))
        window.f[static_cast<std::size_t>(k)] = samples[static_cast<std::size_t>(s)];
    }
    const auto out = impl_->graph.run(window, {kNoteNode, kOnsetNode, kContourNode});
    const std::size_t take = std::min<std::size_t>(kKeep, wanted - p.frames);
    auto append = [&](const detail::Tensor& t, std::vector<float>& dst, int width) {
      const auto first = t.f.begin() + static_cast<long>(kSkip) * width;
      dst.insert(dst.end(), first, first + static_cast<long>(take) * width);
    };
    append(out[0], p.note, kBasicPitchNotes);
    append(out[1], p.onset, kBasicPitchNotes);
    append(out[2], p.contour, kBasicPitchContourBins);
    p.frames += take;
  }
  return p;
}

double model_frame_time(int frame) {
  const double window_offset = (static_cast<double>(kBasicPitchHop) / kBasicPitchRate) *
                                   (kBasicPitchWindowFrames - static_cast<double>(kBasicPitchWindow) / kBasicPitchHop) +
                               0.0018;
  return frame * kBasicPitchHop / kBasicPitchRate -
         window_offset * std::floor(frame / static_cast<double>(kBasicPitchWindowFrames));
}

std::vector<ModelNote> notes_from_posteriorgrams(const Posteriorgrams& p, const NoteCreationOptions& o) {
  constexpr int kW = kBasicPitchNotes;
  const int n_frames = static_cast<int>(p.frames);
  std::vector<ModelNote> notes;
  if (n_frames == 0) return notes;
  const auto at = [](int t, int f) { return static_cast<std::size_t>(t) * kW + static_cast<std::size_t>(f); };
  const std::vector<float>& frames = p.note;
  // Onsets, with onsets inferred from rises of the note posterior (get_infered_onsets, n_diff 2).
  std::vector<float> onsets = p.onset;
  if (o.infer_onsets) {
    std::vector<float> diff(frames.size(), 0.0f);
    float diff_max = 0.0f, onset_max = 0.0f;
    for (float v : onsets) onset_max = std::max(onset_max, v);
    for (int t = 2; t < n_frames; ++t)
      for (int f = 0; f < kW; ++f) {
        const float d1 = frames[at(t, f)] - frames[at(t - 1, f)];
        const float d2 = frames[at(t, f)] - frames[at(t - 2, f)];
        const float d = std::max(std::min(d1, d2), 0.0f);
        diff[at(t, f)] = d;
        diff_max = std::max(diff_max, d);
      }
    if (diff_max > 0.0f)
      for (std::size_t k = 0; k < onsets.size(); ++k) onsets[k] = std::max(onsets[k], onset_max * diff[k] / diff_max);
  }
  // Peaks over time (scipy.signal.argrelmax, axis 0, clipped edges: the ends are never peaks)
  // above the onset threshold, latest first.
  std::vector<std::pair<int, int>> starts;
  for (int t = 1; t + 1 < n_frames; ++t)
    for (int f = 0; f < kW; ++f) {
      const float v = onsets[at(t, f)];
      if (v > onsets[at(t - 1, f)] && v > onsets[at(t + 1, f)] && v >= o.onset_threshold) starts.emplace_back(t, f);
    }
  std::reverse(starts.begin(), starts.end());
  std::vector<float> remaining = frames;
  auto clear = [&](int t, int f) {
    remaining[at(t, f)] = 0.0f;
    if (f < kW - 1) remaining[at(t, f + 1)] = 0.0f;
    if (f > 0) remaining[at(t, f - 1)] = 0.0f;
  };
  auto mean = [&](int t0, int t1, int f) {
    double s = 0.0;
    for (int t = t0; t < t1; ++t) s += frames[at(t, f)];
    return t1 > t0 ? static_cast<float>(s / (t1 - t0)) : 0.0f;
  };
  for (const auto& [start, f] : starts) {
    if (start >= n_frames - 1) continue;
    int i = start + 1, k = 0;
    while (i < n_frames - 1 && k < o.energy_tolerance) {
      k = remaining[at(i, f)] < o.frame_threshold ? k + 1 : 0;
      ++i;
    }
    i -= k;
    if (i - start <= o.min_note_frames) continue;
    for (int t = start; t < i; ++t) clear(t, f);
    notes.push_back({start, i, f + kBasicPitchLowestMidi, mean(start, i, f)});
  }
  if (o.melodia_trick) {
    // The loudest remaining cell above the frame threshold, repeatedly (np.argmax over the whole
    // matrix each time in Python; here a heap with stale entries skipped, as cells only fall to 0).
    using Cell = std::pair<float, long>;  // value, -index (ties: the first in row-major order)
    std::priority_queue<Cell> heap;
    for (std::size_t c = 0; c < remaining.size(); ++c)
      if (remaining[c] > o.frame_threshold) heap.emplace(remaining[c], -static_cast<long>(c));
    while (!heap.empty()) {
      const auto [v, neg] = heap.top();
      heap.pop();
      const auto c = static_cast<std::size_t>(-neg);
      if (remaining[c] != v) continue;
      const int mid = static_cast<int>(c / kW), f = static_cast<int>(c % kW);
      remaining[c] = 0.0f;
      int i = mid + 1, k = 0;
      while (i < n_frames - 1 && k < o.energy_tolerance) {
        k = remaining[at(i, f)] < o.frame_threshold ? k + 1 : 0;
        clear(i, f);
        ++i;
      }
      const int end = i - 1 - k;
      i = mid - 1;
      k = 0;
      while (i > 0 && k < o.energy_tolerance) {
        k = remaining[at(i, f)] < o.frame_threshold ? k + 1 : 0;
        clear(i, f);
        --i;
      }
      const int begin = i + 1 + k;
      if (end - begin <= o.min_note_frames) continue;
      notes.push_back({begin, end, f + kBasicPitchLowestMidi, mean(begin, end, f)});
    }
  }
  std::sort(notes.begin(), notes.end(), [](const ModelNote& a, const ModelNote& b) {
    return std::tie(a.start_frame, a.pitch) < std::tie(b.start_frame, b.pitch);
  });
  return notes;
}

namespace {

double bessel_i0(double x) {
  double sum = 1.0, term = 1.0;
  for (int k = 1; k < 50; ++k) {
    term *= (x / (2.0 * k)) * (x / (2.0 * k));
    sum += term;
    if (term < 1e-12 * sum) break;
  }
  return sum;
}

}  // namespace

std::vector<float> resample(const MonoAudio& audio, double rate) {
  const double ratio = rate / audio.sample_rate;
  if (std::abs(ratio - 1.0) < 1e-12) return audio.samples;
  // The filter in input samples: cutoff below the lower Nyquist, 24 zero crossings each side,
  // tabulated at 512 phases per input sample and interpolated linearly.
  const double fc = 0.5 * std::min(1.0, ratio) * 0.96;
  const double half = 24.0 / (2.0 * fc);
  constexpr int kPhases = 512;
  constexpr double kBeta = 8.6;
  const int table_n = static_cast<int>(std::ceil(half * kPhases)) + 2;
  std::vector<float> table(static_cast<std::size_t>(table_n));
  const double i0b = bessel_i0(kBeta);
  for (int j = 0; j < table_n; ++j) {
    const double x = static_cast<double>(j) / kPhases;
    const double r = x / half;
    const double win = r >= 1.0 ? 0.0 : bessel_i0(kBeta * std::sqrt(1.0 - r * r)) / i0b;
    const double arg = 2.0 * fc * x;
    const double sinc = arg == 0.0 ? 1.0 : std::sin(M_PI * arg) / (M_PI * arg);
    table[static_cast<std::size_t>(j)] = static_cast<float>(2.0 * fc * sinc * win);
  }
  const auto& x = audio.samples;
  const auto n_out = static_cast<std::size_t>(std::floor(static_cast<double>(x.size()) * ratio));
  std::vector<float> out(n_out);
  const long reach = static_cast<long>(std::floor(half));
  for (std::size_t n = 0; n < n_out; ++n) {
    const double t = static_cast<double>(n) / ratio;
    const long centre = static_cast<long>(std::floor(t));
    const long lo = std::max(0L, centre - reach), hi = std::min(static_cast<long>(x.size()) - 1, centre + reach + 1);
    double acc = 0.0;
    for (long k = lo; k <= hi; ++k) {
      const double pos = std::abs(t - static_cast<double>(k)) * kPhases;
      const auto j = static_cast<std::size_t>(pos);
      if (j + 1 >= table.size()) continue;
      const float frac = static_cast<float>(pos - static_cast<double>(j));
      acc += x[static_cast<std::size_t>(k)] * (table[j] + frac * (table[j + 1] - table[j]));
    }
    out[n] = static_cast<float>(acc);
  }
  return out;
}

std::vector<TranscribedNote> transcribe_basic_pitch(const MonoAudio& audio, const BasicPitch& model,
                                                    const NoteCreationOptions& options) {
  const auto p = model.posteriorgrams(resample(audio, kBasicPitchRate));
  std::vector<TranscribedNote> out;
  for (const auto& n : notes_from_posteriorgrams(p, options))
    out.push_back({model_frame_time(n.start_frame), model_frame_time(n.end_frame), n.pitch, n.amplitude});
  return out;
}

}  // namespace gtr::compare
