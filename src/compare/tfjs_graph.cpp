#include "tfjs_graph.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "gtr/core/error.h"

// The 8-float vectors of the convolutions never cross a non-inlined call, so the ABI of passing
// them, which -Wpsabi warns of when AVX is off, never matters.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace gtr::compare::detail {

std::size_t Tensor::size() const {
  std::size_t n = 1;
  for (long d : shape) n *= static_cast<std::size_t>(d);
  return n;
}

namespace {

using Shape = std::vector<long>;

[[noreturn]] void fail(const std::string& file, const std::string& what) { throw InputError(file + ": " + what); }

std::vector<long> strides_of(const Shape& s) {
  std::vector<long> st(s.size(), 1);
  for (std::size_t k = s.size(); k-- > 1;) st[k - 1] = st[k] * s[k];
  return st;
}

// The most elements a tensor may hold while the graph runs (256 MB of floats): Basic Pitch's
// largest holds 499,488 (its harmonic stack, for one 2 s window); a damaged graph asking for more
// (a huge padding, reshape or broadcast) is refused rather than allocated.
constexpr std::size_t kMaxElements = std::size_t{1} << 26;

std::size_t checked_size(const Shape& shape) {
  std::size_t n = 1;
  for (long d : shape) {
    if (d < 0) throw std::runtime_error("a negative dimension");
    if (d != 0 && n > kMaxElements / static_cast<std::size_t>(d))
      throw std::runtime_error("a tensor of more than 2^26 elements");
    n *= static_cast<std::size_t>(d);
  }
  return n;
}

Tensor make_float(Shape shape) {
  Tensor t;
  t.shape = std::move(shape);
  t.f.assign(checked_size(t.shape), 0.0f);
  return t;
}

Tensor make_int(Shape shape) {
  Tensor t;
  t.shape = std::move(shape);
  t.is_int = true;
  t.i.assign(checked_size(t.shape), 0);
  return t;
}

void require(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(what);
}

// An axis in [0, rank), negative ones counted from the end.
std::size_t axis_in(long axis, std::size_t rank) {
  const long a = axis < 0 ? axis + static_cast<long>(rank) : axis;
  require(a >= 0 && a < static_cast<long>(rank), "an axis out of range");
  return static_cast<std::size_t>(a);
}

const Tensor& floats(const Tensor& t) {
  require(!t.is_int, "an int32 tensor where floats are needed");
  return t;
}

// Copies a strided view of x (per output axis: the input offset of index 0 and the step) into
// a new tensor, a row (the last axis) at a time: the copy behind slicing and transposing.
template <typename T>
void gather_rows(const std::vector<T>& src, std::vector<T>& dst, const Shape& full_shape,
                 const std::vector<long>& start, const std::vector<long>& full_step) {
  if (dst.empty()) return;
  // Axes of size 1 dropped and neighbours that walk the input as one merged, so rows are long.
  Shape out_shape;
  std::vector<long> step;
  for (std::size_t a = 0; a < full_shape.size(); ++a) {
    if (full_shape[a] == 1) continue;
    if (!out_shape.empty() && step.back() == full_step[a] * full_shape[a]) {
      out_shape.back() *= full_shape[a];
      step.back() = full_step[a];
      continue;
    }
    out_shape.push_back(full_shape[a]);
    step.push_back(full_step[a]);
  }
  const std::size_t rank = out_shape.size();
  if (rank == 0) {
    long at = 0;
    for (long v : start) at += v;
    dst[0] = src[static_cast<std::size_t>(at)];
    return;
  }
  const long row = out_shape.back(), inner = step.back();
  long base = 0;
  for (long v : start) base += v;
  std::vector<long> idx(rank - 1, 0);
  long in = base;
  for (std::size_t o = 0; o < dst.size(); o += static_cast<std::size_t>(row)) {
    if (inner == 1) {
      std::copy_n(src.begin() + in, row, dst.begin() + static_cast<long>(o));
    } else {
      for (long k = 0; k < row; ++k)
        dst[o + static_cast<std::size_t>(k)] = src[static_cast<std::size_t>(in + k * inner)];
    }
    for (std::size_t a = rank - 1; a-- > 0;) {
      if (++idx[a] < out_shape[a]) {
        in += step[a];
        break;
      }
      in -= step[a] * (out_shape[a] - 1);
      idx[a] = 0;
    }
  }
}

Tensor copy_layout(const Tensor& x, const Shape& out_shape, const std::vector<long>& start,
                   const std::vector<long>& step) {
  Tensor out = x.is_int ? make_int(out_shape) : make_float(out_shape);
  if (x.is_int)
    gather_rows(x.i, out.i, out_shape, start, step);
  else
    gather_rows(x.f, out.f, out_shape, start, step);
  return out;
}

std::vector<long> ints_of(const Tensor& t) {
  if (t.is_int) return t.i;
  std::vector<long> v;
  for (float x : t.f) v.push_back(static_cast<long>(x));
  return v;
}

Tensor transpose(const Tensor& x, const std::vector<long>& perm) {
  require(perm.size() == x.shape.size(), "Transpose: the permutation's length is not the rank");
  std::vector<bool> seen(perm.size(), false);
  for (long p : perm) {
    require(p >= 0 && p < static_cast<long>(perm.size()) && !seen[static_cast<std::size_t>(p)],
            "Transpose: not a permutation");
    seen[static_cast<std::size_t>(p)] = true;
  }
  const auto st = strides_of(x.shape);
  Shape out_shape;
  std::vector<long> start(perm.size(), 0), step;
  for (long p : perm) {
    out_shape.push_back(x.shape[static_cast<std::size_t>(p)]);
    step.push_back(st[static_cast<std::size_t>(p)]);
  }
  return copy_layout(x, out_shape, start, step);
}

Tensor strided_slice(const Tensor& x, std::vector<long> begin, std::vector<long> end, std::vector<long> stride,
                     long begin_mask, long end_mask, long shrink_mask, long new_axis_mask) {
  require(begin.size() == end.size() && begin.size() == stride.size(),
          "StridedSlice: begin, end and strides differ in length");
  require(std::none_of(stride.begin(), stride.end(), [](long v) { return v == 0; }), "StridedSlice: a stride of 0");
  require(begin.size() <= 62, "StridedSlice: more than 62 axes");
  // new_axis_mask inserts axes of size 1: expand the input at those spec positions first.
  Tensor in = x;
  Shape in_shape;
  std::vector<bool> spec_is_new(begin.size(), false);
  {
    std::size_t src = 0;
    for (std::size_t k = 0; k < begin.size(); ++k) {
      if (new_axis_mask & (1L << k)) {
        in_shape.push_back(1);
        spec_is_new[k] = true;
      } else if (src < x.shape.size()) {
        in_shape.push_back(x.shape[src++]);
      }
    }
    while (src < x.shape.size()) in_shape.push_back(x.shape[src++]);
  }
  in.shape = in_shape;
  const auto st = strides_of(in_shape);
  Shape out_shape, final_shape;
  std::vector<long> start(in_shape.size(), 0), step(in_shape.size(), 0);
  for (std::size_t a = 0; a < in_shape.size(); ++a) {
    const long dim = in_shape[a];
    long b = 0, e = dim, s = 1;
    bool shrink = false;
    if (a < begin.size() && !spec_is_new[a]) {
      s = stride[a];
      const bool bm = begin_mask & (1L << a), em = end_mask & (1L << a);
      shrink = shrink_mask & (1L << a);
      b = begin[a];
      e = end[a];
      if (b < 0) b += dim;
      if (e < 0) e += dim;
      if (s > 0) {
        b = bm ? 0 : std::clamp(b, 0L, dim);
        e = em ? dim : std::clamp(e, 0L, dim);
      } else {
        b = bm ? dim - 1 : std::clamp(b, -1L, dim - 1);
        e = em ? -1 : std::clamp(e, -1L, dim - 1);
      }
      if (shrink) {
        require(b >= 0 && b < dim, "StridedSlice: a shrunk axis' index out of range");
        e = b + 1, s = 1;
      }
    }
    long n = s > 0 ? (e - b + s - 1) / s : (b - e + (-s) - 1) / (-s);
    n = std::max(n, 0L);
    out_shape.push_back(n);
    start[a] = b * st[a];
    step[a] = s * st[a];
    if (!shrink) final_shape.push_back(n);
  }
  Tensor out = copy_layout(in, out_shape, start, step);
  out.shape = final_shape;
  return out;
}

// Constant (zero) or reflecting padding. The axes after the last padded one are copied as
// blocks.
Tensor pad(const Tensor& x, const std::vector<long>& pads, bool reflect) {
  const std::size_t rank = x.shape.size();
  floats(x);
  require(pads.size() == 2 * rank, "Pad: not two amounts per axis");
  for (std::size_t a = 0; a < 2 * rank; ++a) {
    require(pads[a] >= 0 && pads[a] <= static_cast<long>(kMaxElements), "Pad: a negative or huge amount");
    require(!reflect || pads[a] < x.shape[a / 2], "MirrorPad: an amount not under the axis' length");
  }
  Shape out_shape(rank);
  for (std::size_t a = 0; a < rank; ++a) out_shape[a] = x.shape[a] + pads[2 * a] + pads[2 * a + 1];
  Tensor out = make_float(out_shape);
  if (out.f.empty() || rank == 0) return out;
  std::size_t last = 0;  // the last padded axis (0 when none is)
  for (std::size_t a = 0; a < rank; ++a)
    if (pads[2 * a] || pads[2 * a + 1]) last = a;
  long block = 1;
  for (std::size_t a = last + 1; a < rank; ++a) block *= x.shape[a];
  const auto ist = strides_of(x.shape);
  auto source = [&](long p, long dim) {  // input index of output index p - pad, or -1 for a zero
    if (p >= 0 && p < dim) return p;
    if (!reflect) return -1L;
    if (p < 0) p = -p;
    if (p >= dim) p = 2 * (dim - 1) - p;
    return p;
  };
  const long row = out_shape[last], in_row = x.shape[last], lpad = pads[2 * last];
  std::vector<long> idx(last, 0);
  for (std::size_t o = 0; o < out.f.size(); o += static_cast<std::size_t>(row * block)) {
    long in = 0;
    bool inside = true;
    for (std::size_t a = 0; a < last && inside; ++a) {
      const long p = source(idx[a] - pads[2 * a], x.shape[a]);
      inside = p >= 0;
      in += p * ist[a];
    }
    if (inside)
      for (long k = 0; k < row; ++k) {
        const long p = source(k - lpad, in_row);
        if (p >= 0) std::copy_n(x.f.begin() + in + p * block, block, out.f.begin() + static_cast<long>(o) + k * block);
      }
    for (std::size_t a = last; a-- > 0;) {
      if (++idx[a] < out_shape[a]) break;
      idx[a] = 0;
    }
  }
  return out;
}

// Numpy broadcasting of two float tensors.
Tensor binary(const Tensor& a, const Tensor& b, const std::function<float(float, float)>& f) {
  floats(a);
  floats(b);
  if (a.shape == b.shape) {
    Tensor out = make_float(a.shape);
    for (std::size_t k = 0; k < out.f.size(); ++k) out.f[k] = f(a.f[k], b.f[k]);
    return out;
  }
  const std::size_t rank = std::max(a.shape.size(), b.shape.size());
  Shape as(rank, 1), bs(rank, 1), os(rank, 1);
  std::copy(a.shape.begin(), a.shape.end(), as.begin() + static_cast<long>(rank - a.shape.size()));
  std::copy(b.shape.begin(), b.shape.end(), bs.begin() + static_cast<long>(rank - b.shape.size()));
  for (std::size_t k = 0; k < rank; ++k) {
    if (as[k] != bs[k] && as[k] != 1 && bs[k] != 1) throw std::runtime_error("shapes do not broadcast");
    os[k] = as[k] == 1 ? bs[k] : as[k];  // an empty axis against 1 stays empty
  }
  auto ast = strides_of(as), bst = strides_of(bs);
  for (std::size_t k = 0; k < rank; ++k) {
    if (as[k] == 1) ast[k] = 0;
    if (bs[k] == 1) bst[k] = 0;
  }
  Tensor out = make_float(os);
  std::vector<long> idx(rank, 0);
  long ia = 0, ib = 0;
  for (std::size_t o = 0; o < out.f.size(); ++o) {
    out.f[o] = f(a.f[static_cast<std::size_t>(ia)], b.f[static_cast<std::size_t>(ib)]);
    for (std::size_t k = rank; k-- > 0;) {
      if (++idx[k] < os[k]) {
        ia += ast[k];
        ib += bst[k];
        break;
      }
      ia -= ast[k] * (os[k] - 1);
      ib -= bst[k] * (os[k] - 1);
      idx[k] = 0;
    }
  }
  return out;
}

Tensor reduce(const Tensor& x, std::vector<long> axes, bool keep, int kind) {
  const std::size_t rank = x.shape.size();
  floats(x);
  std::vector<bool> red(rank, false);
  for (long a : axes) red[axis_in(a, rank)] = true;
  Shape kept(rank);
  for (std::size_t k = 0; k < rank; ++k) kept[k] = red[k] ? 1 : x.shape[k];
  Tensor out = make_float(kept);
  const float init = kind == 0 ? 0.0f : kind == 1 ? INFINITY : -INFINITY;
  std::fill(out.f.begin(), out.f.end(), init);
  const auto ost = strides_of(kept);
  std::vector<long> idx(rank, 0);
  for (std::size_t i = 0; i < x.f.size(); ++i) {
    long o = 0;
    for (std::size_t k = 0; k < rank; ++k)
      if (!red[k]) o += idx[k] * ost[k];
    float& r = out.f[static_cast<std::size_t>(o)];
    const float v = x.f[i];
    r = kind == 0 ? r + v : kind == 1 ? std::min(r, v) : std::max(r, v);
    for (std::size_t k = rank; k-- > 0;) {
      if (++idx[k] < x.shape[k]) break;
      idx[k] = 0;
    }
  }
  if (!keep) {
    Shape s;
    for (std::size_t k = 0; k < rank; ++k)
      if (!red[k]) s.push_back(x.shape[k]);
    out.shape = s;
  }
  return out;
}

Tensor concat(const std::vector<const Tensor*>& xs, long axis) {
  require(!xs.empty(), "Concat: no inputs");
  const std::size_t rank = xs[0]->shape.size();
  const auto a = axis_in(axis, rank);
  for (const Tensor* t : xs) {
    require(t->is_int == xs[0]->is_int && t->shape.size() == rank, "Concat: inputs of another type or rank");
    for (std::size_t k = 0; k < rank; ++k)
      require(k == a || t->shape[k] == xs[0]->shape[k], "Concat: inputs' shapes differ");
  }
  Shape os = xs[0]->shape;
  os[a] = 0;
  for (const Tensor* t : xs) os[a] += t->shape[a];
  long outer = 1;
  for (std::size_t k = 0; k < a; ++k) outer *= os[k];
  long inner = 1;
  for (std::size_t k = a + 1; k < rank; ++k) inner *= os[k];
  Tensor out = xs[0]->is_int ? make_int(os) : make_float(os);
  long off = 0;
  for (const Tensor* t : xs) {
    const long chunk = t->shape[a] * inner;
    if (chunk == 1 && !t->is_int) {  // one value per row (stacking channels)
      for (long o = 0; o < outer; ++o)
        out.f[static_cast<std::size_t>(o * os[a] * inner + off)] = t->f[static_cast<std::size_t>(o)];
      off += chunk;
      continue;
    }
    for (long o = 0; o < outer; ++o) {
      const auto src = static_cast<std::size_t>(o * chunk);
      const auto dst = static_cast<std::size_t>(o * os[a] * inner + off);
      if (t->is_int)
        std::copy_n(t->i.begin() + static_cast<long>(src), chunk, out.i.begin() + static_cast<long>(dst));
      else
        std::copy_n(t->f.begin() + static_cast<long>(src), chunk, out.f.begin() + static_cast<long>(dst));
    }
    off += chunk;
  }
  return out;
}

// The convolutions' inner loops, also built for AVX2/FMA and chosen at run time when the CPU has
// them (the build targets plain x86-64, and these loops are nearly all of the model's time).
// (GCC and clang on x86-64; elsewhere only the plain loops.)
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define GTR_HAVE_AVX2_CLONE 1
#define GTR_INLINE __attribute__((always_inline)) inline
#else
#define GTR_HAVE_AVX2_CLONE 0
#define GTR_INLINE inline
#endif

struct ConvGeometry {
  long in_h, in_w, ci_n, kh_n, kw_n, co_n, sh, sw, dh, dw, out_h, out_w;
};

// Eight floats (GCC/clang vector extension: one AVX register, or two SSE ones in the default build).
using V8 = float __attribute__((vector_size(32)));
GTR_INLINE V8 load8(const float* p) {
  V8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Output channels in blocks of 8, output pixels in blocks of NB: the accumulators stay in
// registers, each weight load serves NB pixels, and 8 independent sums hide the FMA latency.
template <int NB>
GTR_INLINE void conv_block(const ConvGeometry& g, const float* in, const float* w, float* out, long oh, long ow) {
  for (long cob = 0; cob < g.co_n; cob += 8) {
    V8 acc[NB];
    for (int j = 0; j < NB; ++j) acc[j] = V8{};
    for (long kh = 0; kh < g.kh_n; ++kh) {
      const float* row = in + ((oh * g.sh + kh * g.dh) * g.in_w) * g.ci_n;
      if (g.dw == 1) {
        // A kernel row's (kw, ci) taps are one contiguous run, in the input and in the filter.
        const long len = g.kw_n * g.ci_n, step = g.sw * g.ci_n;
        const float* x0 = row + ow * step;
        const float* wp = w + kh * len * g.co_n + cob;
        for (long t = 0; t < len; ++t) {
          const V8 wv = load8(wp + t * g.co_n);
          for (int j = 0; j < NB; ++j) acc[j] += x0[j * step + t] * wv;
        }
        continue;
      }
      for (long kw = 0; kw < g.kw_n; ++kw) {
        const float* wp = w + ((kh * g.kw_n + kw) * g.ci_n) * g.co_n + cob;
        const float* xp[NB];
        for (int j = 0; j < NB; ++j) xp[j] = row + ((ow + j) * g.sw + kw * g.dw) * g.ci_n;
        for (long ci = 0; ci < g.ci_n; ++ci) {
          const V8 wv = load8(wp + ci * g.co_n);
          for (int j = 0; j < NB; ++j) acc[j] += xp[j][ci] * wv;
        }
      }
    }
    for (int j = 0; j < NB; ++j) std::memcpy(out + ((oh * g.out_w) + ow + j) * g.co_n + cob, &acc[j], sizeof(V8));
  }
}

GTR_INLINE void conv_blocked(const ConvGeometry& g, const float* in, const float* w, float* out) {
  for (long oh = 0; oh < g.out_h; ++oh) {
    long ow = 0;
    for (; ow + 8 <= g.out_w; ow += 8) conv_block<8>(g, in, w, out, oh, ow);
    for (; ow < g.out_w; ++ow) conv_block<1>(g, in, w, out, oh, ow);
  }
}

// Any channel count with unit width dilation: each output is, per kernel row, a dot product of
// a contiguous run of the input row (kw_n * ci_n values) with the filter transposed to
// [co][kh][kw][ci]; summed in 16 lanes.
GTR_INLINE void conv_dots(const ConvGeometry& g, const float* in, const float* wt, float* out) {
  const long len = g.kw_n * g.ci_n;
  for (long oh = 0; oh < g.out_h; ++oh)
    for (long ow = 0; ow < g.out_w; ++ow)
      for (long co = 0; co < g.co_n; ++co) {
        V8 a = V8{}, b = V8{};
        float tail = 0.0f;
        for (long kh = 0; kh < g.kh_n; ++kh) {
          const float* x = in + ((oh * g.sh + kh * g.dh) * g.in_w + ow * g.sw) * g.ci_n;
          const float* wp = wt + (co * g.kh_n + kh) * len;
          long k = 0;
          for (; k + 16 <= len; k += 16) {
            a += load8(x + k) * load8(wp + k);
            b += load8(x + k + 8) * load8(wp + k + 8);
          }
          for (; k < len; ++k) tail += x[k] * wp[k];
        }
        a += b;
        float sum = tail;
        for (int l = 0; l < 8; ++l) sum += a[l];
        out[(oh * g.out_w + ow) * g.co_n + co] = sum;
      }
}

void conv_blocked_plain(const ConvGeometry& g, const float* in, const float* w, float* out) {
  conv_blocked(g, in, w, out);
}
void conv_dots_plain(const ConvGeometry& g, const float* in, const float* w, float* out) { conv_dots(g, in, w, out); }
#if GTR_HAVE_AVX2_CLONE
__attribute__((target("avx2,fma"))) void conv_blocked_avx2(const ConvGeometry& g, const float* in, const float* w,
                                                           float* out) {
  conv_blocked(g, in, w, out);
}
__attribute__((target("avx2,fma"))) void conv_dots_avx2(const ConvGeometry& g, const float* in, const float* w,
                                                        float* out) {
  conv_dots(g, in, w, out);
}
bool cpu_has_avx2_fma() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}
#endif

void run_conv(bool blocked, const ConvGeometry& g, const float* in, const float* w, float* out) {
#if GTR_HAVE_AVX2_CLONE
  if (cpu_has_avx2_fma()) return blocked ? conv_blocked_avx2(g, in, w, out) : conv_dots_avx2(g, in, w, out);
#endif
  blocked ? conv_blocked_plain(g, in, w, out) : conv_dots_plain(g, in, w, out);
}

// Conv2D, NHWC input and HWIO filter, TF's VALID or SAME padding (SAME pads a copy of the input
// with zeros, so the loops above never test bounds).
Tensor conv2d(const Tensor& x, const Tensor& w, const std::vector<long>& strides, const std::vector<long>& dil,
              bool same) {
  floats(x);
  floats(w);
  require(x.shape.size() == 4 && w.shape.size() == 4, "Conv2D: input or filter not of rank 4");
  require(strides.size() == 4 && dil.size() == 4, "Conv2D: strides or dilations not of length 4");
  for (std::size_t k = 1; k < 3; ++k)
    require(strides[k] >= 1 && dil[k] >= 1 && strides[k] <= 1 << 16 && dil[k] <= 1 << 16,
            "Conv2D: a stride or dilation out of range");
  require(w.shape[0] >= 1 && w.shape[1] >= 1 && w.shape[3] >= 1, "Conv2D: an empty filter");
  const long n_b = x.shape[0];
  ConvGeometry g{x.shape[1], x.shape[2], x.shape[3], w.shape[0], w.shape[1], w.shape[3],
                 strides[1], strides[2], dil[1],     dil[2],     0,          0};
  if (w.shape[2] != g.ci_n) throw std::runtime_error("Conv2D: filter channels differ from the input's");
  const long eff_h = (g.kh_n - 1) * g.dh + 1, eff_w = (g.kw_n - 1) * g.dw + 1;
  const Tensor* src = &x;
  Tensor padded;
  if (same) {
    g.out_h = (g.in_h + g.sh - 1) / g.sh;
    g.out_w = (g.in_w + g.sw - 1) / g.sw;
    const long pad_h = std::max((g.out_h - 1) * g.sh + eff_h - g.in_h, 0L);
    const long pad_w = std::max((g.out_w - 1) * g.sw + eff_w - g.in_w, 0L);
    padded = pad(x, {0, 0, pad_h / 2, pad_h - pad_h / 2, pad_w / 2, pad_w - pad_w / 2, 0, 0}, false);
    src = &padded;
    g.in_h += pad_h;
    g.in_w += pad_w;
  } else {
    g.out_h = g.in_h >= eff_h ? (g.in_h - eff_h) / g.sh + 1 : 0;
    g.out_w = g.in_w >= eff_w ? (g.in_w - eff_w) / g.sw + 1 : 0;
  }
  Tensor out = make_float({n_b, g.out_h, g.out_w, g.co_n});
  std::vector<float> wt;
  const bool blocked = g.co_n % 8 == 0;
  if (!blocked) {
    wt.resize(w.f.size());
    const long taps = g.kh_n * g.kw_n * g.ci_n;
    for (long t = 0; t < taps; ++t)
      for (long co = 0; co < g.co_n; ++co)
        wt[static_cast<std::size_t>(co * taps + t)] = w.f[static_cast<std::size_t>(t * g.co_n + co)];
  }
  for (long n = 0; n < n_b; ++n) {
    const float* in = src->f.data() + n * g.in_h * g.in_w * g.ci_n;
    float* o = out.f.data() + n * g.out_h * g.out_w * g.co_n;
    if (!blocked && g.dw != 1)
      throw std::runtime_error("Conv2D: width dilation with an output channel count not a multiple of 8");
    run_conv(blocked, g, in, blocked ? w.f.data() : wt.data(), o);
  }
  return out;
}

std::string attr_string(const nlohmann::json& v) {
  // Strings are base64 in the JSON form of a GraphDef.
  static const std::string chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  int val = 0, bits = -8;
  for (char c : v.get<std::string>()) {
    const auto p = chars.find(c);
    if (p == std::string::npos) break;
    val = (val << 6) + static_cast<int>(p);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

// An integer attribute: GraphDef's JSON writes int64 as a decimal string.
long attr_int(const nlohmann::json& v, const std::string& file, const std::string& node) {
  const std::string text = v.is_string() ? v.get<std::string>() : v.dump();
  long x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || end != text.data() + text.size())
    fail(file, "node " + node + ": attribute " + text + " is not an integer");
  return x;
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = (h & 0x8000u) << 16, exp = (h >> 10) & 0x1F, mant = h & 0x3FF;
  std::uint32_t bits = 0;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;
    } else {  // subnormal
      float f = std::ldexp(static_cast<float>(mant), -24);
      return sign ? -f : f;
    }
  } else if (exp == 31) {
    bits = sign | 0x7F800000u | (mant << 13);
  } else {
    bits = sign | ((exp + 112) << 23) | (mant << 13);
  }
  float f = 0.0f;
  std::memcpy(&f, &bits, 4);
  return f;
}

const std::vector<std::string> kKnownOps{
    "Const",     "Placeholder", "Identity",   "Shape",   "StridedSlice", "Pack",         "Reshape", "Pad",
    "MirrorPad", "Transpose",   "ExpandDims", "Squeeze", "Conv2D",       "_FusedConv2D", "Neg",     "Square",
    "Sqrt",      "Log",         "Sigmoid",    "Relu",    "Mul",          "Add",          "AddV2",   "Sub",
    "RealDiv",   "DivNoNan",    "Pow",        "Sum",     "Min",          "Max",          "ConcatV2"};

// One entry of a weights manifest, read from its group's concatenated shards at `offset`
// (advanced past it).
Tensor read_weight(const nlohmann::json& w, const std::string& bytes, std::size_t& offset, const std::string& json_path,
                   const std::string& shard_name) {
  Tensor t;
  // Every element takes at least a byte of the shards: a shape that holds more is refused
  // before anything is allocated (and before its size can overflow).
  std::size_t n = 1;
  for (const auto& d : w.at("shape")) {
    if (!d.is_number_integer() || d.get<long long>() < 0)
      fail(json_path, "weight " + w.at("name").get<std::string>() + ": a dimension is not a non-negative integer");
    const auto dim = static_cast<std::size_t>(d.get<long long>());
    if (dim != 0 && n > bytes.size() / dim) {
      std::ostringstream m;
      m << "weight " << w.at("name").get<std::string>() << ": its shape " << w.at("shape").dump()
        << " holds more elements than its shards hold bytes (" << bytes.size() << ")";
      fail(json_path, m.str());
    }
    n *= dim;
    t.shape.push_back(static_cast<long>(dim));
  }
  const std::string dtype = w.at("dtype").get<std::string>();
  std::string stored = dtype;
  double qmin = 0.0, qscale = 1.0;
  if (w.contains("quantization")) {
    const auto& q = w.at("quantization");
    stored = q.at("dtype").get<std::string>();
    qmin = q.value("min", 0.0);
    qscale = q.value("scale", 1.0);
  }
  const std::size_t width = stored == "uint8" ? 1 : (stored == "uint16" || stored == "float16") ? 2 : 4;
  if (stored != "float32" && stored != "int32" && stored != "uint8" && stored != "uint16" && stored != "float16")
    fail(json_path, "weight " + w.at("name").get<std::string>() + ": unsupported dtype " + stored);
  if (offset + n * width > bytes.size()) {
    std::ostringstream m;
    m << "truncated: weight " << w.at("name").get<std::string>() << " needs bytes " << offset << ".."
      << offset + n * width << " but the shards of " << json_path << " hold " << bytes.size();
    fail(shard_name, m.str());
  }
  const char* p = bytes.data() + offset;
  if (dtype == "int32") {
    t.is_int = true;
    t.i.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      std::int32_t v = 0;
      std::memcpy(&v, p + 4 * k, 4);
      t.i[k] = v;
    }
  } else {
    t.f.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      if (stored == "float32") {
        std::memcpy(&t.f[k], p + 4 * k, 4);
      } else if (stored == "float16") {
        std::uint16_t h = 0;
        std::memcpy(&h, p + 2 * k, 2);
        t.f[k] = half_to_float(h);
      } else {
        unsigned v = 0;
        if (width == 1)
          v = static_cast<unsigned char>(p[k]);
        else {
          std::uint16_t h = 0;
          std::memcpy(&h, p + 2 * k, 2);
          v = h;
        }
        t.f[k] = static_cast<float>(qmin + qscale * v);
      }
    }
  }
  offset += n * width;
  return t;
}

// Every weight of the manifest by name: entries in order across the concatenated shards of each
// manifest group.
std::map<std::string, Tensor> read_weights(const nlohmann::json& model, const std::string& json_path,
                                           const std::string& dir,
                                           const std::function<std::string(const std::string&)>& read_shard) {
  std::map<std::string, Tensor> weights;
  for (const auto& group : model.at("weightsManifest")) {
    std::string bytes;
    for (const auto& p : group.at("paths")) bytes += read_shard(p.get<std::string>());
    std::size_t offset = 0;
    const std::string shard_name = (dir.empty() ? "" : dir + "/") + group.at("paths").at(0).get<std::string>();
    for (const auto& w : group.at("weights")) {
      Tensor t = read_weight(w, bytes, offset, json_path, shard_name);
      weights[w.at("name").get<std::string>()] = std::move(t);
    }
    if (offset != bytes.size()) {
      std::ostringstream m;
      m << "holds " << bytes.size() << " bytes but the manifest in " << json_path << " describes " << offset;
      fail(shard_name, m.str());
    }
  }
  return weights;
}

// A node's inputs by name (control dependencies dropped; only first outputs are supported).
std::vector<std::string> read_inputs(const nlohmann::json& jn, const std::string& json_path, const std::string& node) {
  std::vector<std::string> ins;
  if (!jn.contains("input")) return ins;
  for (const auto& s : jn.at("input")) {
    std::string name = s.get<std::string>();
    if (!name.empty() && name[0] == '^') continue;  // control dependency
    const auto colon = name.find(':');
    if (colon != std::string::npos) {
      if (name.substr(colon + 1) != "0") fail(json_path, "node " + node + ": multi-output input " + name);
      name = name.substr(0, colon);
    }
    ins.push_back(name);
  }
  return ins;
}

// A node's attributes: integers and booleans into `ints`, strings into `strings` (lists too).
void read_attributes(const nlohmann::json& jn, const std::string& json_path, const std::string& node,
                     std::map<std::string, std::vector<long>>& ints,
                     std::map<std::string, std::vector<std::string>>& strings) {
  if (!jn.contains("attr")) return;
  for (const auto& [key, v] : jn.at("attr").items()) {
    if (v.contains("i"))
      ints[key] = {attr_int(v.at("i"), json_path, node)};
    else if (v.contains("b"))
      ints[key] = {v.at("b").get<bool>() ? 1L : 0L};
    else if (v.contains("s"))
      strings[key] = {attr_string(v.at("s"))};
    else if (v.contains("list")) {
      const auto& l = v.at("list");
      if (l.contains("i")) {
        std::vector<long> xs;
        for (const auto& x : l.at("i")) xs.push_back(attr_int(x, json_path, node));
        ints[key] = xs;
      }
      if (l.contains("s")) {
        std::vector<std::string> xs;
        for (const auto& x : l.at("s")) xs.push_back(attr_string(x));
        strings[key] = xs;
      }
    }
  }
}

// The nodes (by name, with their inputs by name) in an order where every input comes before its
// reader: depth first from every node. `index` gets each name's position in `names`.
std::vector<int> topological_order(const std::vector<std::string>& names,
                                   const std::vector<std::vector<std::string>>& inputs, const std::string& json_path,
                                   std::map<std::string, int>& index) {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (!index.emplace(names[k], static_cast<int>(k)).second) fail(json_path, "two nodes are named " + names[k]);
  std::vector<int> state(names.size(), 0), order;
  // Iterative, so that a long chain of nodes cannot overflow the stack: (node, next input).
  std::vector<std::pair<int, std::size_t>> stack;
  for (std::size_t root = 0; root < names.size(); ++root) {
    if (state[root] != 0) continue;
    stack.push_back({static_cast<int>(root), 0});
    state[root] = 1;
    while (!stack.empty()) {
      auto& [k, next] = stack.back();
      const auto kk = static_cast<std::size_t>(k);
      if (next == inputs[kk].size()) {
        state[kk] = 2;
        order.push_back(k);
        stack.pop_back();
        continue;
      }
      const std::string& in_name = inputs[kk][next++];
      auto it = index.find(in_name);
      if (it == index.end()) fail(json_path, "node " + names[kk] + ": unknown input " + in_name);
      const auto j = static_cast<std::size_t>(it->second);
      if (state[j] == 1) fail(json_path, "the graph has a cycle at " + names[j]);
      if (state[j] == 0) {
        state[j] = 1;
        stack.push_back({it->second, 0});
      }
    }
  }
  return order;
}

// The attributes of a node, and what each op reads of them.
struct OpAttributes {
  const std::map<std::string, std::vector<long>>& ints;
  const std::map<std::string, std::vector<std::string>>& strings;
  std::vector<long> list(const char* key, std::vector<long> fallback = {}) const {
    auto it = ints.find(key);
    return it == ints.end() ? fallback : it->second;
  }
  long one(const char* key, long fallback = 0) const {
    auto v = list(key);
    return v.empty() ? fallback : v[0];
  }
};
using OpInputs = std::vector<const Tensor*>;

// The ops that move or reshape values (or read shapes); false if `op` is not one of them.
bool layout_op(const std::string& op, const OpInputs& ins, const OpAttributes& attr, Tensor& out) {
  auto in = [&](std::size_t j) -> const Tensor& { return *ins.at(j); };
  auto int_attr = [&](const char* key) { return attr.one(key); };
  auto ints_attr = [&](const char* key) { return attr.list(key); };
  const auto& strings = attr.strings;
  if (op == "Identity") {
    out = in(0);
  } else if (op == "Shape") {
    out = make_int({static_cast<long>(in(0).shape.size())});
    out.i = in(0).shape;
  } else if (op == "StridedSlice") {
    out = strided_slice(in(0), ints_of(in(1)), ints_of(in(2)), ints_of(in(3)), int_attr("begin_mask"),
                        int_attr("end_mask"), int_attr("shrink_axis_mask"), int_attr("new_axis_mask"));
    if (int_attr("ellipsis_mask") != 0) throw std::runtime_error("ellipsis_mask is not supported");
  } else if (op == "Pack") {
    const long axis = int_attr("axis");
    std::vector<const Tensor*> xs;
    std::vector<Tensor> expanded;
    for (std::size_t j = 0; j < ins.size(); ++j) {
      Tensor t = in(j);
      const auto a = axis_in(axis, t.shape.size() + 1);
      t.shape.insert(t.shape.begin() + static_cast<long>(a), 1);
      expanded.push_back(std::move(t));
    }
    for (const auto& t : expanded) xs.push_back(&t);
    out = concat(xs, axis);
  } else if (op == "Reshape") {
    out = in(0);
    auto s = ints_of(in(1));
    long known = 1, unknown = -1;
    for (std::size_t j = 0; j < s.size(); ++j) {
      require(s[j] >= -1 && (s[j] != -1 || unknown < 0), "Reshape: a dimension under -1, or two -1");
      if (s[j] == -1)
        unknown = static_cast<long>(j);
      else
        known = static_cast<long>(checked_size({known, s[j]}));
    }
    if (unknown >= 0) s[static_cast<std::size_t>(unknown)] = known ? static_cast<long>(out.size()) / known : 0;
    Shape old = out.shape;
    out.shape = s;
    if (out.size() != (out.is_int ? out.i.size() : out.f.size())) throw std::runtime_error("Reshape: sizes differ");
  } else if (op == "Pad" || op == "MirrorPad") {
    bool reflect = false;
    if (op == "MirrorPad") {
      auto it = strings.find("mode");
      reflect = it != strings.end() && it->second.at(0) == "REFLECT";
      if (!reflect) throw std::runtime_error("MirrorPad: only REFLECT is supported");
    }
    out = pad(in(0), ints_of(in(1)), reflect);
  } else if (op == "Transpose") {
    out = transpose(in(0), ints_of(in(1)));
  } else if (op == "ExpandDims") {
    out = in(0);
    const auto a = axis_in(ints_of(in(1)).at(0), out.shape.size() + 1);
    out.shape.insert(out.shape.begin() + static_cast<long>(a), 1);
  } else if (op == "Squeeze") {
    out = in(0);
    auto dims = ints_attr("squeeze_dims");
    std::vector<bool> drop(out.shape.size(), false);
    for (long d : dims) drop[axis_in(d, out.shape.size())] = true;
    Shape s;
    for (std::size_t j = 0; j < out.shape.size(); ++j)
      if (!(dims.empty() ? out.shape[j] == 1 : drop[j])) s.push_back(out.shape[j]);
    out.shape = s;
  } else {
    return false;
  }
  return true;
}

// Conv2D and _FusedConv2D (with BiasAdd and Relu fused); false for any other op.
bool conv_op(const std::string& op, const OpInputs& ins, const OpAttributes& attr, Tensor& out) {
  auto in = [&](std::size_t j) -> const Tensor& { return *ins.at(j); };
  auto ints_attr = [&](const char* key, std::vector<long> fallback) { return attr.list(key, std::move(fallback)); };
  const auto& strings = attr.strings;
  if (op == "Conv2D" || op == "_FusedConv2D") {
    auto pad_it = strings.find("padding");
    const std::string padding = pad_it == strings.end() ? "VALID" : pad_it->second.at(0);
    if (padding != "VALID" && padding != "SAME") throw std::runtime_error("padding " + padding + " is not supported");
    out = conv2d(in(0), in(1), ints_attr("strides", {1, 1, 1, 1}), ints_attr("dilations", {1, 1, 1, 1}),
                 padding == "SAME");
    if (op == "_FusedConv2D") {
      auto fit = strings.find("fused_ops");
      const std::vector<std::string> fused = fit == strings.end() ? std::vector<std::string>{} : fit->second;
      for (const auto& f : fused) {
        if (f == "BiasAdd") {
          const Tensor& bias = floats(in(2));
          const auto co = static_cast<std::size_t>(out.shape.back());
          require(bias.f.size() == co, "BiasAdd: the bias' length is not the output channels'");
          for (std::size_t j = 0; j < out.f.size(); ++j) out.f[j] += bias.f[j % co];
        } else if (f == "Relu") {
          for (float& v : out.f) v = std::max(v, 0.0f);
        } else {
          throw std::runtime_error("fused op " + f + " is not supported");
        }
      }
    }
  } else {
    return false;
  }
  return true;
}

// The element-wise, reducing and joining ops; false for any other op.
bool math_op(const std::string& op, const OpInputs& ins, const OpAttributes& attr, Tensor& out) {
  auto in = [&](std::size_t j) -> const Tensor& { return *ins.at(j); };
  auto unary = [&](const std::function<float(float)>& f) {
    Tensor t = floats(in(0));
    for (float& v : t.f) v = f(v);
    return t;
  };
  if (op == "Neg") {
    out = unary([](float v) { return -v; });
  } else if (op == "Square") {
    out = unary([](float v) { return v * v; });
  } else if (op == "Sqrt") {
    out = unary([](float v) { return std::sqrt(v); });
  } else if (op == "Log") {
    out = unary([](float v) { return std::log(v); });
  } else if (op == "Sigmoid") {
    out = unary([](float v) { return 1.0f / (1.0f + std::exp(-v)); });
  } else if (op == "Relu") {
    out = unary([](float v) { return std::max(v, 0.0f); });
  } else if (op == "Mul") {
    out = binary(in(0), in(1), [](float a, float b) { return a * b; });
  } else if (op == "Add" || op == "AddV2") {
    out = binary(in(0), in(1), [](float a, float b) { return a + b; });
  } else if (op == "Sub") {
    out = binary(in(0), in(1), [](float a, float b) { return a - b; });
  } else if (op == "RealDiv") {
    out = binary(in(0), in(1), [](float a, float b) { return a / b; });
  } else if (op == "DivNoNan") {
    out = binary(in(0), in(1), [](float a, float b) { return b == 0.0f ? 0.0f : a / b; });
  } else if (op == "Pow") {
    out = binary(in(0), in(1), [](float a, float b) { return b == 2.0f ? a * a : std::pow(a, b); });
  } else if (op == "Sum" || op == "Min" || op == "Max") {
    out = reduce(in(0), ints_of(in(1)), attr.one("keep_dims") != 0, op == "Sum" ? 0 : op == "Min" ? 1 : 2);
  } else if (op == "ConcatV2") {
    std::vector<const Tensor*> xs;
    for (std::size_t j = 0; j + 1 < ins.size(); ++j) xs.push_back(&in(j));
    out = concat(xs, ints_of(in(ins.size() - 1)).at(0));
  } else {
    return false;
  }
  return true;
}

}  // namespace

Graph Graph::load(const std::string& dir) {
  const std::string json_path = dir + "/model.json";
  std::ifstream in(json_path, std::ios::binary);
  if (!in)
    fail(json_path,
         "cannot be read (the Basic Pitch model is fetched at build time: see the README, \"Comparing against a "
         "recording\")");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse(text, json_path, [&](const std::string& name) {
    const std::string shard = dir + "/" + name;
    std::ifstream s(shard, std::ios::binary);
    if (!s) fail(shard, "cannot be read (a weight shard of " + json_path + ")");
    return std::string((std::istreambuf_iterator<char>(s)), std::istreambuf_iterator<char>());
  });
}

Graph Graph::parse(const std::string& json_text, const std::string& json_path,
                   const std::function<std::string(const std::string&)>& read_shard) {
  Graph g;
  g.file_ = json_path;
  const std::string dir =
      json_path.substr(0, json_path.find_last_of('/') == std::string::npos ? 0 : json_path.find_last_of('/'));
  nlohmann::json model;
  try {
    model = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for a number like 1e999
    fail(json_path, std::string("not valid JSON: ") + e.what());
  }
  try {
    if (model.value("format", "") != "graph-model")
      fail(json_path, "not a TF.js graph model (format is not \"graph-model\")");
    const auto& nodes = model.at("modelTopology").at("node");
    std::map<std::string, Tensor> weights = read_weights(model, json_path, dir, read_shard);
    // Nodes, in file order.
    std::vector<Node> raw;
    std::vector<std::string> raw_names;
    std::vector<std::vector<std::string>> raw_inputs;
    for (const auto& jn : nodes) {
      Node n;
      n.name = jn.at("name").get<std::string>();
      n.op = jn.at("op").get<std::string>();
      if (std::find(kKnownOps.begin(), kKnownOps.end(), n.op) == kKnownOps.end())
        fail(json_path, "node " + n.name + ": op " + n.op + " is not supported");
      std::vector<std::string> ins = read_inputs(jn, json_path, n.name);
      read_attributes(jn, json_path, n.name, n.ints, n.strings);
      if (n.op == "Const") {
        auto it = weights.find(n.name);
        if (it == weights.end()) fail(json_path, "constant " + n.name + " has no weights in the manifest");
        n.constant = static_cast<int>(g.constants_.size());
        g.constants_.push_back(std::move(it->second));
      }
      raw_names.push_back(n.name);
      raw.push_back(std::move(n));
      raw_inputs.push_back(std::move(ins));
    }
    // ... then in the order they run, their inputs as indices into it.
    std::map<std::string, int> raw_index;
    const std::vector<int> order = topological_order(raw_names, raw_inputs, json_path, raw_index);
    std::vector<int> new_index(raw.size());
    for (std::size_t k = 0; k < order.size(); ++k) new_index[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
    for (int k : order) {
      Node n = raw[static_cast<std::size_t>(k)];
      for (const auto& in_name : raw_inputs[static_cast<std::size_t>(k)])
        n.inputs.push_back(new_index[static_cast<std::size_t>(raw_index[in_name])]);
      g.by_name_[n.name] = static_cast<int>(g.nodes_.size());
      if (n.op == "Placeholder") {
        if (g.placeholder_ >= 0) fail(json_path, "the graph has more than one input");
        g.placeholder_ = static_cast<int>(g.nodes_.size());
      }
      g.nodes_.push_back(std::move(n));
    }
    if (g.placeholder_ < 0) fail(json_path, "the graph has no input");
  } catch (const nlohmann::json::exception& e) {
    fail(json_path, std::string("unexpected structure: ") + e.what());
  }
  return g;
}

std::vector<Tensor> Graph::run(const Tensor& input, const std::vector<std::string>& outputs) const {
  std::vector<int> wanted;
  for (const auto& name : outputs) {
    auto it = by_name_.find(name);
    if (it == by_name_.end()) throw InputError(file_ + ": the graph has no node " + name);
    wanted.push_back(it->second);
  }
  // Which nodes are needed, and how many later nodes read each (to free values early).
  std::vector<int> readers(nodes_.size(), 0);
  std::vector<bool> needed(nodes_.size(), false);
  for (int w : wanted) needed[static_cast<std::size_t>(w)] = true;
  for (std::size_t k = nodes_.size(); k-- > 0;) {
    if (!needed[k]) continue;
    for (int in : nodes_[k].inputs) {
      needed[static_cast<std::size_t>(in)] = true;
      ++readers[static_cast<std::size_t>(in)];
    }
  }
  for (int w : wanted) ++readers[static_cast<std::size_t>(w)];
  std::vector<Tensor> values(nodes_.size());
  std::vector<const Tensor*> ref(nodes_.size(), nullptr);
  OpInputs ins;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    if (!needed[k]) continue;
    const Node& n = nodes_[k];
    const std::string& op = n.op;
    if (op == "Const") {
      ref[k] = &constants_[static_cast<std::size_t>(n.constant)];
      continue;
    }
    if (op == "Placeholder") {
      ref[k] = &input;
      continue;
    }
    ins.clear();
    for (int j : n.inputs) ins.push_back(ref[static_cast<std::size_t>(j)]);
    const OpAttributes attr{n.ints, n.strings};
    Tensor out;
    try {
      if (!layout_op(op, ins, attr, out) && !conv_op(op, ins, attr, out) && !math_op(op, ins, attr, out))
        throw std::runtime_error("op is not supported");
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(file_ + ": node " + n.name + " (" + op + "): " + e.what());
    }
    values[k] = std::move(out);
    ref[k] = &values[k];
    // Free inputs nobody else reads.
    for (int j : n.inputs) {
      const auto jj = static_cast<std::size_t>(j);
      if (--readers[jj] == 0 && ref[jj] == &values[jj]) {
        values[jj] = Tensor{};
        ref[jj] = nullptr;
      }
    }
  }
  std::vector<Tensor> result;
  for (int w : wanted) result.push_back(*ref[static_cast<std::size_t>(w)]);
  return result;
}

}  // namespace gtr::compare::detail
