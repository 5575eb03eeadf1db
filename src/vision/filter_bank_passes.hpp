// Private to the vision library: the FIR passes' inner loops, shared by the exact path
// (filter_bank_compute.cpp) and the recursive one (filter_bank_recursive.cpp): up to kBatch
// 1-D kernels accumulating in registers over one chunk of columns, and the planar-to-
// interleaved transpose of an output row. Every output is a sum over taps in a fixed order.
#pragma once

#include <cstring>
#include <type_traits>

#include "filter_bank_plan.hpp"

namespace smoothbeta::vision::detail {

// Transposes 8 x 8 floats held in 8 vectors (r[a][b] -> r[b][a]) with three rounds of
// shuffles: pairs of elements, pairs of pairs, halves. GCC and clang name the two-vector
// shuffle differently (clang for the fuzz build, fuzz/); both only move elements.
typedef float V8 __attribute__((vector_size(32)));
#if defined(__clang__)
#define SMOOTHBETA_SHUFFLE8(a, b, i0, i1, i2, i3, i4, i5, i6, i7) \
  __builtin_shufflevector(a, b, i0, i1, i2, i3, i4, i5, i6, i7)
#else
typedef int I8 __attribute__((vector_size(32)));
#define SMOOTHBETA_SHUFFLE8(a, b, i0, i1, i2, i3, i4, i5, i6, i7) \
  __builtin_shuffle(a, b, I8{i0, i1, i2, i3, i4, i5, i6, i7})
#endif
SMOOTHBETA_INLINE void transpose8(V8 (&r)[8]) {
  V8 t[8], u[8];
  for (int k = 0; k < 4; ++k) {
    t[2 * k] = SMOOTHBETA_SHUFFLE8(r[2 * k], r[2 * k + 1], 0, 8, 1, 9, 4, 12, 5, 13);
    t[2 * k + 1] = SMOOTHBETA_SHUFFLE8(r[2 * k], r[2 * k + 1], 2, 10, 3, 11, 6, 14, 7, 15);
  }
  for (int k = 0; k < 2; ++k) {
    u[4 * k] = SMOOTHBETA_SHUFFLE8(t[4 * k], t[4 * k + 2], 0, 1, 8, 9, 4, 5, 12, 13);
    u[4 * k + 1] = SMOOTHBETA_SHUFFLE8(t[4 * k], t[4 * k + 2], 2, 3, 10, 11, 6, 7, 14, 15);
    u[4 * k + 2] = SMOOTHBETA_SHUFFLE8(t[4 * k + 1], t[4 * k + 3], 0, 1, 8, 9, 4, 5, 12, 13);
    u[4 * k + 3] = SMOOTHBETA_SHUFFLE8(t[4 * k + 1], t[4 * k + 3], 2, 3, 10, 11, 6, 7, 14, 15);
  }
  for (int k = 0; k < 4; ++k) {
    r[k] = SMOOTHBETA_SHUFFLE8(u[k], u[k + 4], 0, 1, 2, 3, 8, 9, 10, 11);
    r[k + 4] = SMOOTHBETA_SHUFFLE8(u[k], u[k + 4], 4, 5, 6, 7, 12, 13, 14, 15);
  }
}
#undef SMOOTHBETA_SHUFFLE8

// out[x * nf + f] = planes[f * width + x]: one output row from planar to interleaved, in 8 x 8
// blocks transposed in registers (element by element this was a fifth of the bank's time).
inline void interleave(const float* planes, std::size_t width, int nf, int cols, float* out) {
  int x0 = 0;
  for (; x0 + 8 <= cols; x0 += 8) {
    int f = 0;
    for (; f + 8 <= nf; f += 8) {
      V8 r[8];
      for (int a = 0; a < 8; ++a)
        std::memcpy(&r[a], planes + static_cast<std::size_t>(f + a) * width + x0, sizeof r[a]);
      transpose8(r);
      for (int b = 0; b < 8; ++b)
        std::memcpy(out + static_cast<std::size_t>(x0 + b) * nf + f, &r[b], sizeof r[b]);
    }
    for (; f < nf; ++f)
      for (int b = 0; b < 8; ++b)
        out[static_cast<std::size_t>(x0 + b) * nf + f] =
            planes[static_cast<std::size_t>(f) * width + static_cast<std::size_t>(x0 + b)];
  }
  for (; x0 < cols; ++x0)
    for (int f = 0; f < nf; ++f)
      out[static_cast<std::size_t>(x0) * nf + f] =
          planes[static_cast<std::size_t>(f) * width + static_cast<std::size_t>(x0)];
}

// acc[i] += c[v * kBatch + i] * row v, for the first N slots and rows v < n, columns [x0, x0 +
// kChunkVecs vectors): one load of each row chunk serves N multiply-adds.
template <int N>
SMOOTHBETA_INLINE void accumulate_rows(VecF (&acc)[kBatch][kChunkVecs], const float* const* rows,
                                       const float* c, int n, int x0) {
  for (int v = 0; v < n; ++v, c += kBatch) {
    VecF r[kChunkVecs];
    for (int j = 0; j < kChunkVecs; ++j)
      std::memcpy(&r[j], rows[v] + x0 + j * kFloatLanes, sizeof r[j]);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < kChunkVecs; ++j) acc[i][j] += c[i] * r[j];
  }
}

// acc[i] += c[v * kBatch + i] * (plus[v] + minus[-v]) for v < n: a tap and its mirror, one
// multiplication.
template <int N>
SMOOTHBETA_INLINE void accumulate_pairs(VecF (&acc)[kBatch][kChunkVecs], const float* const* plus,
                                        const float* const* minus, const float* c, int n, int x0) {
  for (int v = 0; v < n; ++v, c += kBatch) {
    VecF r[kChunkVecs];
    for (int j = 0; j < kChunkVecs; ++j) {
      VecF a, b;
      std::memcpy(&a, plus[v] + x0 + j * kFloatLanes, sizeof a);
      std::memcpy(&b, minus[-v] + x0 + j * kFloatLanes, sizeof b);
      r[j] = a + b;
    }
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < kChunkVecs; ++j) acc[i][j] += c[i] * r[j];
  }
}

// Calls f with the number of active slots as a compile-time constant, so that the loops over
// slots unroll and the accumulators stay in registers.
template <class F>
SMOOTHBETA_INLINE void with_active(int active, F&& f) {
  static_assert(kBatch == 7, "the cases below cover 1 to 7 active slots");
  switch (active) {
    case 7:
      f(std::integral_constant<int, 7>{});
      break;
    case 6:
      f(std::integral_constant<int, 6>{});
      break;
    case 5:
      f(std::integral_constant<int, 5>{});
      break;
    case 4:
      f(std::integral_constant<int, 4>{});
      break;
    case 3:
      f(std::integral_constant<int, 3>{});
      break;
    case 2:
      f(std::integral_constant<int, 2>{});
      break;
    default:
      f(std::integral_constant<int, 1>{});
      break;
  }
}

// acc = sum over the batch's offsets o of c(o) * source[o + radius][x0 ...]: the batch's
// segments, each with its number of active slots known at compile time.
SMOOTHBETA_INLINE void run_batch(const Batch& batch, const float* const* source, int x0,
                                 VecF (&acc)[kBatch][kChunkVecs]) {
  for (int i = 0; i < kBatch; ++i)
    for (int j = 0; j < kChunkVecs; ++j) acc[i][j] = VecF{};
  if (batch.symmetric) {  // the centre, then each offset with its mirror
    const int R = batch.radius;
    accumulate_rows<kBatch>(acc, source + R, batch.c.data() + static_cast<std::size_t>(R) * kBatch,
                            1, x0);
    for (const Batch::Segment& seg : batch.segments) {
      const float* const* plus = source + (R + seg.first);
      const float* const* minus = source + (R - seg.first);
      const float* c = batch.c.data() + static_cast<std::size_t>(R + seg.first) * kBatch;
      const int n = seg.last - seg.first + 1;
      with_active(seg.active, [&](auto active) {
        accumulate_pairs<decltype(active)::value>(acc, plus, minus, c, n, x0);
      });
    }
    return;
  }
  for (const Batch::Segment& seg : batch.segments) {
    const float* const* rows = source + (seg.first + batch.radius);
    const float* c = batch.c.data() + static_cast<std::size_t>(seg.first + batch.radius) * kBatch;
    const int n = seg.last - seg.first + 1;
    with_active(seg.active, [&](auto active) {
      accumulate_rows<decltype(active)::value>(acc, rows, c, n, x0);
    });
  }
}

SMOOTHBETA_INLINE void store(float* to, const VecF (&acc)[kChunkVecs], bool add) {
  for (int j = 0; j < kChunkVecs; ++j) {
    VecF v = acc[j];
    if (add) {
      VecF old;
      std::memcpy(&old, to + j * kFloatLanes, sizeof old);
      v += old;
    }
    std::memcpy(to + j * kFloatLanes, &v, sizeof v);
  }
}

inline int round_up(int n, int m) { return (n + m - 1) / m * m; }

}  // namespace smoothbeta::vision::detail
