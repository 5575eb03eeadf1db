// The offline fit of the recursive Gaussian's poles (src/vision/recursive_gaussian.cpp,
// kGaussianPoles and kSecondPoles). Not part of the build or of the tests; run by hand:
//
//   g++ -O2 -std=c++17 scripts/recursive_gaussian_fit.cpp -o /tmp/fit
//   /tmp/fit 0 3 2.0 0.4 1.9 1.3 1.7 2.4              # Gaussian, K = 3 pole pairs
//   /tmp/fit 1 4 1.7 0.5 1.75 1.5 1.75 2.6 1.8 3.6    # second derivative, K = 4
//   /tmp/fit 0 2 1.783 0.6318 1.723 1.997             # Deriche's K = 2, refitted
//
// Arguments: kind (0 Gaussian, 1 second derivative), K, then a start (b_k, w_k) per pair.
// Variable projection: the model of the taps j >= 0 is sum_k 2 Re(r_k z_k^j) with
// z_k = exp(-(b_k + i w_k) / sigma); for given poles the residues r_k are a linear least-squares
// fit (the centre weighted once, the other taps twice, as they occur in the whole kernel), and
// Nelder-Mead moves the poles to minimise the relative L2 error at sigma = 16. It prints the
// poles and, for other sigmas, the error of the fit with the residues refitted there (what
// make_recursive_kernel does for each sigma). Several starts gave the same optimum.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>
using C = std::complex<double>;
int K = 2;
int kind = 0;  // 0 gauss, 1 second
double sigma = 16;

std::vector<double> target(double s, int M) {
  std::vector<double> t(M + 1);
  double sum = 0;
  for (int m = -M; m <= M; ++m) sum += std::exp(-0.5 * m * m / (s * s));
  for (int m = 0; m <= M; ++m) {
    double g = std::exp(-0.5 * m * m / (s * s)) / sum;
    t[m] = kind == 0 ? g : (m * m / (s * s) - 1) / (s * s) * g;
  }
  return t;
}
// Solve dense n x n
bool solve(std::vector<double> A, std::vector<double> b, int n, std::vector<double>& x) {
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(A[r * n + c]) > std::abs(A[p * n + c])) p = r;
    if (std::abs(A[p * n + c]) < 1e-300) return false;
    for (int j = 0; j < n; ++j) std::swap(A[c * n + j], A[p * n + j]);
    std::swap(b[c], b[p]);
    for (int r = c + 1; r < n; ++r) {
      double f = A[r * n + c] / A[c * n + c];
      for (int j = c; j < n; ++j) A[r * n + j] -= f * A[c * n + j];
      b[r] -= f * b[c];
    }
  }
  x.assign(n, 0);
  for (int r = n - 1; r >= 0; --r) {
    double s = b[r];
    for (int j = r + 1; j < n; ++j) s -= A[r * n + j] * x[j];
    x[r] = s / A[r * n + r];
  }
  return true;
}
// residual (relative L2 over two-sided kernel) for poles p = (b1,w1,b2,w2..)
double err(const std::vector<double>& p, double s, bool print = false) {
  int M = (int)std::ceil(14 * s);
  auto t = target(s, M);
  int n = 2 * K;
  std::vector<std::vector<double>> phi(n, std::vector<double>(M + 1));
  for (int k = 0; k < K; ++k) {
    C z = std::exp(C(-p[2 * k], -p[2 * k + 1]) / s);
    C zm = 1;
    for (int m = 0; m <= M; ++m, zm *= z) {
      phi[2 * k][m] = 2 * zm.real();
      phi[2 * k + 1][m] = -2 * zm.imag();
    }
  }
  std::vector<double> A(n * n, 0), b(n, 0), x;
  for (int m = 0; m <= M; ++m) {
    double w = m == 0 ? 1 : 2;
    for (int i = 0; i < n; ++i) {
      b[i] += w * phi[i][m] * t[m];
      for (int j = 0; j < n; ++j) A[i * n + j] += w * phi[i][m] * phi[j][m];
    }
  }
  if (!solve(A, b, n, x)) return 1e9;
  double e2 = 0, t2 = 0, emax = 0, tmax = 0;
  for (int m = 0; m <= M; ++m) {
    double w = m == 0 ? 1 : 2, h = 0;
    for (int i = 0; i < n; ++i) h += x[i] * phi[i][m];
    e2 += w * (h - t[m]) * (h - t[m]);
    t2 += w * t[m] * t[m];
    emax = std::max(emax, std::abs(h - t[m]));
    tmax = std::max(tmax, std::abs(t[m]));
  }
  for (int k = 0; k < K; ++k)
    if (p[2 * k] <= 0.05) return 1e9;
  if (print) {
    printf("sigma %g: rel L2 %.3e, max/peak %.3e; residues", s, std::sqrt(e2 / t2), emax / tmax);
    for (double v : x) printf(" %.6g", v);
    printf("\n");
  }
  return std::sqrt(e2 / t2);
}
int main(int argc, char** argv) {
  kind = atoi(argv[1]);
  K = atoi(argv[2]);
  std::vector<double> p;
  for (int i = 3; i < argc; ++i) p.push_back(atof(argv[i]));
  int n = p.size();
  // Nelder-Mead
  std::vector<std::vector<double>> S(n + 1, p);
  for (int i = 0; i < n; ++i) S[i + 1][i] *= 1.1;
  std::vector<double> f(n + 1);
  auto F = [&](const std::vector<double>& q) { return err(q, sigma); };
  for (int i = 0; i <= n; ++i) f[i] = F(S[i]);
  for (int it = 0; it < 20000; ++it) {
    std::vector<int> idx(n + 1);
    for (int i = 0; i <= n; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return f[a] < f[b]; });
    auto S2 = S;
    auto f2 = f;
    for (int i = 0; i <= n; ++i) {
      S[i] = S2[idx[i]];
      f[i] = f2[idx[i]];
    }
    std::vector<double> c(n, 0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) c[j] += S[i][j] / n;
    auto lin = [&](double a) {
      std::vector<double> q(n);
      for (int j = 0; j < n; ++j) q[j] = c[j] + a * (S[n][j] - c[j]);
      return q;
    };
    auto xr = lin(-1);
    double fr = F(xr);
    if (fr < f[0]) {
      auto xe = lin(-2);
      double fe = F(xe);
      if (fe < fr) {
        S[n] = xe;
        f[n] = fe;
      } else {
        S[n] = xr;
        f[n] = fr;
      }
    } else if (fr < f[n - 1]) {
      S[n] = xr;
      f[n] = fr;
    } else {
      auto xc = lin(fr < f[n] ? -0.5 : 0.5);
      double fc = F(xc);
      if (fc < std::min(fr, f[n])) {
        S[n] = xc;
        f[n] = fc;
      } else
        for (int i = 1; i <= n; ++i) {
          for (int j = 0; j < n; ++j) S[i][j] = S[0][j] + 0.5 * (S[i][j] - S[0][j]);
          f[i] = F(S[i]);
        }
    }
  }
  int best = std::min_element(f.begin(), f.end()) - f.begin();
  printf("poles:");
  for (double v : S[best]) printf(" %.17g", v);
  printf("\n");
  for (double s : {1.0, 1.41, 2.0, 2.83, 4.0, 5.66, 8.0, 16.0, 32.0}) err(S[best], s, true);
}
