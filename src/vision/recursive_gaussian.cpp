// The recursive Gaussian of recursive_gaussian.hpp: coefficients for each sigma, and the
// recursions (a double reference, float down plane columns, float across interleaved lines).
#include "recursive_gaussian.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <stdexcept>

#include "../fast_exp.hpp"  // the target's vector width

namespace smoothbeta::vision::detail {
namespace {

using Complex = std::complex<double>;

// Poles z_k = exp(-(b_k + i w_k) / sigma) as (b_k, w_k): fitted once, jointly with the
// residues, to the sampled kernels at sigma = 16 (variable projection: Nelder-Mead over the
// poles, linear least squares for the residues; tests/vision/recursive_gaussian_fit.cpp).
// Relative L2 error of the fit, sigma 1 to 32: Gaussian (K = 3) 2.8e-6 to 3.8e-6; second
// derivative (K = 4) 1.2e-6 to 1.7e-6. Deriche's K = 2 Gaussian refitted the same way: 3e-4.
constexpr double kGaussianPoles[3][2] = {{2.1764066814209642, 0.5262754381582242},
                                         {2.1452111052780847, 1.6151200113277928},
                                         {2.0725929996286325, 2.8549622400337005}};
constexpr double kSecondPoles[4][2] = {{2.1275030553210845, 0.49435582569576864},
                                       {2.1408145073448859, 1.4835634722808533},
                                       {2.1380751754133094, 2.5106204408637423},
                                       {2.0976378883275757, 3.6846507660573717}};

// Gaussian elimination with partial pivoting of a small dense system (row-major a).
std::vector<double> solve(std::vector<double> a, std::vector<double> b) {
  const int n = static_cast<int>(b.size());
  auto at = [&](int r, int c) -> double& { return a[static_cast<std::size_t>(r * n + c)]; };
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(at(r, c)) > std::abs(at(p, c))) p = r;
    for (int j = 0; j < n; ++j) std::swap(at(c, j), at(p, j));
    std::swap(b[static_cast<std::size_t>(c)], b[static_cast<std::size_t>(p)]);
    for (int r = c + 1; r < n; ++r) {
      const double f = at(r, c) / at(c, c);
      for (int j = c; j < n; ++j) at(r, j) -= f * at(c, j);
      b[static_cast<std::size_t>(r)] -= f * b[static_cast<std::size_t>(c)];
    }
  }
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int r = n - 1; r >= 0; --r) {
    double s = b[static_cast<std::size_t>(r)];
    for (int j = r + 1; j < n; ++j) s -= at(r, j) * x[static_cast<std::size_t>(j)];
    x[static_cast<std::size_t>(r)] = s / at(r, r);
  }
  return x;
}

bool symmetric(GaussianShape shape) {
  return shape == GaussianShape::kGaussian || shape == GaussianShape::kSecond;
}

Section section(Complex r, Complex z) { return {z.real(), z.imag(), r.real(), r.imag()}; }

// Reflect-101 index into [0, n): ... c b | a b c ... | b a ..., repeated for long reaches.
int reflect(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * n - 2;
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

}  // namespace

std::vector<double> sampled_kernel(GaussianShape shape, double sigma, int radius) {
  // Normalised over all integers (the terms beyond 20 sigma are below 1e-80 of the centre).
  const int far = std::max(radius, static_cast<int>(std::ceil(20.0 * sigma)));
  auto g = [&](int i) { return std::exp(-0.5 * i * i / (sigma * sigma)); };
  const bool half = !symmetric(shape);
  double sum = 0.0, second_sum = 0.0;
  for (int i = half ? 0 : -far; i <= far; ++i) {
    sum += g(i);
    second_sum += (i * i / (sigma * sigma) - 1.0) / (sigma * sigma) * g(i);
  }
  std::vector<double> k;
  for (int i = -radius; i <= radius; ++i) {
    double t = g(i) / sum;
    if (shape == GaussianShape::kSecond)
      t = ((i * i / (sigma * sigma) - 1.0) / (sigma * sigma) - second_sum / sum) * g(i) / sum;
    if ((shape == GaussianShape::kHalfBefore && i > 0) ||
        (shape == GaussianShape::kHalfAfter && i < 0))
      t = 0.0;
    k.push_back(t);
  }
  return k;
}

RecursiveKernel make_recursive_kernel(GaussianShape shape, double sigma) {
  if (!(sigma >= 0.5)) throw std::invalid_argument("make_recursive_kernel: sigma below 0.5");
  RecursiveKernel k;
  k.shape = shape;
  k.sigma = sigma;
  k.warmup = static_cast<int>(std::ceil(7.0 * sigma));
  std::vector<Complex> z;
  if (shape == GaussianShape::kSecond)
    for (const auto& p : kSecondPoles) z.push_back(std::exp(Complex(-p[0], -p[1]) / sigma));
  else
    for (const auto& p : kGaussianPoles) z.push_back(std::exp(Complex(-p[0], -p[1]) / sigma));
  // Residues: least squares over the taps j = 0..M of one side, each weighted by how often it
  // occurs in the whole kernel (the centre once, the others twice for a symmetric kernel), so
  // that the error minimised is the L2 error of the whole kernel; the kernel's sum is an exact
  // constraint (Lagrange multiplier), so a flat image is reproduced exactly.
  const int M = static_cast<int>(std::ceil(20.0 * sigma));
  const std::vector<double> target = sampled_kernel(shape, sigma, M);
  const int n = 2 * static_cast<int>(z.size());
  std::vector<double> a(static_cast<std::size_t>((n + 1) * (n + 1)), 0.0), b(n + 1, 0.0);
  std::vector<double> phi(static_cast<std::size_t>(n));
  std::vector<Complex> zj(z.size(), Complex(1.0, 0.0));
  for (int j = 0; j <= M; ++j) {
    for (std::size_t p = 0; p < z.size(); ++p) {  // 2 Re(r z^j) = 2 Re r Re z^j - 2 Im r Im z^j
      phi[2 * p] = 2.0 * zj[p].real();
      phi[2 * p + 1] = -2.0 * zj[p].imag();
      zj[p] *= z[p];
    }
    const double w = symmetric(shape) && j > 0 ? 2.0 : 1.0;
    const double t = shape == GaussianShape::kHalfAfter ? target[M + j] : target[M - j];
    for (int r = 0; r < n; ++r) {
      b[static_cast<std::size_t>(r)] += w * phi[r] * t;
      a[static_cast<std::size_t>(r * (n + 1) + n)] += w * phi[r];  // the sum's constraint row
      a[static_cast<std::size_t>(n * (n + 1) + r)] += w * phi[r];
      for (int c = 0; c < n; ++c)
        a[static_cast<std::size_t>(r * (n + 1) + c)] += w * phi[r] * phi[c];
    }
  }
  b[static_cast<std::size_t>(n)] = shape == GaussianShape::kSecond ? 0.0 : 1.0;
  const std::vector<double> x = solve(a, b);
  for (std::size_t p = 0; p < z.size(); ++p) {
    const Complex r(x[2 * p], x[2 * p + 1]);
    switch (shape) {
      case GaussianShape::kGaussian:
      case GaussianShape::kSecond:  // offsets 1 + j on the other side: residue r z
        k.before.push_back(section(r, z[p]));
        k.after.push_back(section(r * z[p], z[p]));
        break;
      case GaussianShape::kHalfBefore:
        k.before.push_back(section(r, z[p]));
        break;
      case GaussianShape::kHalfAfter:
        k.after.push_back(section(r, z[p]));
        k.after_start = 0;
        break;
    }
  }
  return k;
}

double RecursiveKernel::tap(int offset) const {
  const std::vector<Section>* part = nullptr;
  int j = 0;
  if (offset <= 0 && !before.empty()) {
    part = &before;
    j = -offset;
  } else if (offset >= after_start && !after.empty()) {
    part = &after;
    j = offset - after_start;
  }
  if (part == nullptr) return 0.0;
  double sum = 0.0;
  for (const Section& s : *part)
    sum += 2.0 * (Complex(s.rr, s.ri) * std::pow(Complex(s.zr, s.zi), j)).real();
  return sum;
}

void filter_line(const RecursiveKernel& k, const double* in, int n, double* out) {
  auto x = [&](int i) { return in[reflect(i, n)]; };
  const int L = k.warmup;
  std::fill(out, out + n, 0.0);
  for (const Section& s : k.before) {  // forwards from zero state L samples before 0
    const Complex z(s.zr, s.zi), r(s.rr, s.ri);
    Complex t = 0.0;
    for (int i = -L; i < n; ++i) {
      t = x(i) + z * t;
      if (i >= 0) out[i] += 2.0 * (r * t).real();
    }
  }
  for (const Section& s : k.after) {  // backwards, input x(i + after_start)
    const Complex z(s.zr, s.zi), r(s.rr, s.ri);
    Complex t = 0.0;
    for (int i = n - 1 + L; i >= 0; --i) {
      t = x(i + k.after_start) + z * t;
      if (i < n) out[i] += 2.0 * (r * t).real();
    }
  }
}

namespace {

constexpr int kLanes = internal::kVecBytes / 4;
typedef float VecF __attribute__((vector_size(internal::kVecBytes)));

SMOOTHBETA_INLINE VecF load(const float* p) {
  VecF v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

SMOOTHBETA_INLINE void store(float* p, VecF v) { std::memcpy(p, &v, sizeof v); }

// Both recursions over one vector of independent lines: sample i of the lines is at
// in(i) (i in [0, n), reflected outside by the caller's `in`), output at out(i). The K
// sections of a direction run in the same loop (independent chains, so their latencies
// overlap); every lane does the same float arithmetic in the same order as its neighbours.
// What the lanes of one call share: the number of sections, where the backward part starts,
// the longest warm-up, and whether any lane has a forward or backward part.
struct LaneSet {
  int sections = 0, after_start = 1, warmup = 0;
  bool before = false, after = false;
};

LaneSet lane_set(const RecursiveKernel* const* k) {
  LaneSet set;
  bool first = true;
  for (int l = 0; l < kLanes; ++l) {
    if (k[l] == nullptr) continue;
    const int sections = static_cast<int>(std::max(k[l]->before.size(), k[l]->after.size()));
    if (!first && (sections != set.sections ||
                   (!k[l]->after.empty() && set.after && k[l]->after_start != set.after_start)))
      throw std::logic_error("filter_lanes: lanes of different kinds");
    set.sections = sections;
    if (!k[l]->after.empty()) set.after_start = k[l]->after_start;
    set.warmup = std::max(set.warmup, k[l]->warmup);
    set.before = set.before || !k[l]->before.empty();
    set.after = set.after || !k[l]->after.empty();
    first = false;
  }
  return set;
}

// Both recursions over one vector of independent lines, lane l with kernel k[l] (nullptr: a
// lane computing 0): sample i of the lines is at in(i) (i in [0, n), reflected outside by the
// caller's `in`), output at out(i). The K sections of a direction run in the same loop
// (independent chains, so their latencies overlap); every lane does the same float arithmetic
// in the same order whatever its neighbours, so results do not depend on the vector width.
template <int K, class In, class Out>
SMOOTHBETA_INLINE void recurse(const RecursiveKernel* const* k, const LaneSet& set, int n, In in,
                               Out out) {
  const int L = set.warmup;
  // Each lane starts at its own kernel's warm-up (input 0 before it), so that its result does
  // not depend on which kernels share the vector.
  VecF warmup;
  for (int l = 0; l < kLanes; ++l)
    warmup[l] = k[l] == nullptr ? 0.0f : static_cast<float>(k[l]->warmup);
  auto from = [&](VecF x, int distance) {  // x where the lane's warm-up reaches `distance`
    const VecF d = VecF{} + static_cast<float>(distance);
    return d <= warmup ? x : VecF{};
  };
  // c[direction][zr, zi, 2 rr, -2 ri][section], lane by lane; absent sections are zero.
  VecF c[2][4][K];
  for (int d = 0; d < 2; ++d)
    for (int s = 0; s < K; ++s)
      for (int l = 0; l < kLanes; ++l) {
        const std::vector<Section>* part = k[l] == nullptr ? nullptr
                                           : d == 0        ? &k[l]->before
                                                           : &k[l]->after;
        const bool on = part != nullptr && static_cast<std::size_t>(s) < part->size();
        c[d][0][s][l] = on ? static_cast<float>((*part)[s].zr) : 0.0f;
        c[d][1][s][l] = on ? static_cast<float>((*part)[s].zi) : 0.0f;
        c[d][2][s][l] = on ? static_cast<float>(2.0 * (*part)[s].rr) : 0.0f;
        c[d][3][s][l] = on ? static_cast<float>(-2.0 * (*part)[s].ri) : 0.0f;
      }
  VecF tr[K], ti[K];
  // One step of the K recursions t = x + z t on the vector xi, returning sum 2 Re(r t).
  auto step = [&](const VecF(&cd)[4][K], VecF xi) {
    VecF sum = VecF{};
    for (int s = 0; s < K; ++s) {
      const VecF r = (xi + cd[0][s] * tr[s]) - cd[1][s] * ti[s];
      const VecF i = cd[0][s] * ti[s] + cd[1][s] * tr[s];
      tr[s] = r;
      ti[s] = i;
      sum += cd[2][s] * r + cd[3][s] * i;
    }
    return sum;
  };
  if (!set.before) {
    for (int i = 0; i < n; ++i) store(out(i), VecF{});
  } else {
    for (int s = 0; s < K; ++s) tr[s] = ti[s] = VecF{};
    for (int i = -L; i < 0; ++i) step(c[0], from(load(in(i)), -i));  // the reflected start
    for (int i = 0; i < n; ++i) store(out(i), step(c[0], load(in(i))));
  }
  if (!set.after) return;
  const int st = set.after_start;
  for (int s = 0; s < K; ++s) tr[s] = ti[s] = VecF{};
  for (int i = n - 1 + L; i >= n; --i) step(c[1], from(load(in(i + st)), i - n + 1));  // the end
  for (int i = n - 1; i >= 0; --i) store(out(i), load(out(i)) + step(c[1], load(in(i + st))));
}

template <class In, class Out>
void recurse_any(const RecursiveKernel* const* k, int n, In in, Out out) {
  const LaneSet set = lane_set(k);
  if (set.sections <= 3)
    recurse<3>(k, set, n, in, out);
  else if (set.sections == 4)
    recurse<4>(k, set, n, in, out);
  else
    throw std::logic_error("recursive_gaussian: more than 4 sections");
}

}  // namespace

void filter_columns(const RecursiveKernel& k, const float* in, std::size_t in_step, int rows,
                    int cols, float* out, std::size_t out_step) {
  if (cols % kLanes != 0) throw std::logic_error("filter_columns: cols not a vector multiple");
  const RecursiveKernel* same[kLanes];
  std::fill(same, same + kLanes, &k);
  for (int x0 = 0; x0 < cols; x0 += kLanes) {
    auto src = [&](int i) {
      return in + static_cast<std::size_t>(i >= 0 && i < rows ? i : reflect(i, rows)) * in_step +
             x0;
    };
    auto dst = [&](int i) { return out + static_cast<std::size_t>(i) * out_step + x0; };
    recurse_any(same, rows, src, dst);
  }
}

int filter_lanes_width() { return kLanes; }

bool lanes_compatible(const RecursiveKernel& a, const RecursiveKernel& b) {
  const auto sections = [](const RecursiveKernel& k) {
    return std::max(k.before.size(), k.after.size());
  };
  return sections(a) == sections(b) &&
         (a.after.empty() || b.after.empty() || a.after_start == b.after_start);
}

void filter_lanes(const RecursiveKernel* const* k, const float* in, float* out, int n) {
  auto src = [&](int i) {
    return in + static_cast<std::size_t>(i >= 0 && i < n ? i : reflect(i, n)) * kLanes;
  };
  auto dst = [&](int i) { return out + static_cast<std::size_t>(i) * kLanes; };
  recurse_any(k, n, src, dst);
}

}  // namespace smoothbeta::vision::detail
