// Generated meshes and textures of the object library (objects_build.hpp).
#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <charconv>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "smoothbeta/seeds.hpp"
#include "sim/objects_build.hpp"

namespace smoothbeta::sim::internal {
namespace {

constexpr double kPi = boost::math::double_constants::pi;

Vec3 rotate(const Mat3& r, const Vec3& v) {
  return {r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
          r[6] * v[0] + r[7] * v[1] + r[8] * v[2]};
}

cv::Scalar bgr(const Rgb& c) { return cv::Scalar(255 * c[2], 255 * c[1], 255 * c[0]); }

std::string encode_png(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", image, bytes)) throw std::runtime_error("PNG encoding failed");
  return std::string(bytes.begin(), bytes.end());
}

double signed_area(const std::vector<std::pair<double, double>>& p) {
  double twice = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % p.size()];
    twice += a.first * b.second - b.first * a.second;
  }
  return twice / 2;
}

// Ear clipping of a simple counter-clockwise polygon (a few points: quadratic time is fine).
std::vector<std::array<std::size_t, 3>> triangulate(
    const std::vector<std::pair<double, double>>& p) {
  auto cross = [&](std::size_t a, std::size_t b, std::size_t c) {
    return (p[b].first - p[a].first) * (p[c].second - p[a].second) -
           (p[b].second - p[a].second) * (p[c].first - p[a].first);
  };
  std::vector<std::size_t> left(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) left[i] = i;
  std::vector<std::array<std::size_t, 3>> out;
  while (left.size() > 3) {
    bool clipped = false;
    for (std::size_t i = 0; i < left.size() && !clipped; ++i) {
      const std::size_t a = left[(i + left.size() - 1) % left.size()], b = left[i],
                        c = left[(i + 1) % left.size()];
      if (cross(a, b, c) <= 0) continue;  // reflex corner: not an ear
      bool empty = true;
      for (std::size_t q : left)
        if (q != a && q != b && q != c && cross(a, b, q) >= 0 && cross(b, c, q) >= 0 &&
            cross(c, a, q) >= 0)
          empty = false;
      if (!empty) continue;
      out.push_back({a, b, c});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) throw std::logic_error("triangulate: profile is not a simple polygon");
  }
  out.push_back({left[0], left[1], left[2]});
  return out;
}

}  // namespace

std::string num(double x) {
  if (std::abs(x) < 1e-12) x = 0.0;  // no "-0" or 1e-17 noise in the XML
  char buffer[32];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string vec(const Vec3& v) { return num(v[0]) + ' ' + num(v[1]) + ' ' + num(v[2]); }

Mat3 rotation_y(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}

Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) out[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return out;
}

TriMesh revolve(std::vector<std::pair<double, double>> profile, int segments, double phase,
                double sweep) {
  if (profile.size() < 3 || segments < 3) throw std::logic_error("revolve: degenerate profile");
  const bool closed = sweep >= 2 * kPi - 1e-9;
  // Counter-clockwise in the (r, z) plane: then the faces built below face outwards.
  if (signed_area(profile) < 0) std::reverse(profile.begin(), profile.end());
  TriMesh mesh;
  double r_max = 0.0;
  for (const auto& p : profile) r_max = std::max(r_max, p.first);
  const int columns = closed ? segments : segments + 1;  // an open sector has both end columns
  // first[i]: index of profile point i's first vertex; a pole (r = 0) has a single vertex.
  std::vector<int> first(profile.size());
  std::vector<bool> pole(profile.size());
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const auto [r, z] = profile[i];
    first[i] = static_cast<int>(mesh.vertices.size());
    pole[i] = r < 1e-12;
    for (int j = 0; j < (pole[i] ? 1 : columns); ++j) {
      const double angle = phase + sweep * j / segments;
      const Vec3 v{r * std::cos(angle), r * std::sin(angle), z};
      mesh.vertices.push_back(v);
      mesh.uv.push_back({0.5 + v[0] / (2 * r_max), 0.5 + v[1] / (2 * r_max)});
    }
  }
  auto at = [&](std::size_t i, int j) { return pole[i] ? first[i] : first[i] + j % columns; };
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const std::size_t k = (i + 1) % profile.size();
    if (pole[i] && pole[k]) continue;  // an edge along the axis sweeps no surface
    for (int j = 0; j < segments; ++j) {
      const int a = at(i, j), b = at(i, j + 1), c = at(k, j + 1), d = at(k, j);
      if (!pole[i] && !pole[k]) {
        mesh.faces.push_back({a, b, c});
        mesh.faces.push_back({a, c, d});
      } else if (pole[k]) {
        mesh.faces.push_back({a, b, c});  // c == d: the pole
      } else {
        mesh.faces.push_back({a, c, d});  // a == b: the pole
      }
    }
  }
  if (!closed) {
    // End caps: the profile polygon at both ends. A counter-clockwise (r, z) triangle faces
    // -theta, outwards at the start; the end cap is wound the other way.
    for (const auto& t : triangulate(profile)) {
      mesh.faces.push_back({at(t[0], 0), at(t[1], 0), at(t[2], 0)});
      mesh.faces.push_back({at(t[0], segments), at(t[2], segments), at(t[1], segments)});
    }
  }
  if (mesh_volume(mesh) <= 0) throw std::logic_error("revolve: mesh turned inside out");
  return mesh;
}

void transform(TriMesh& mesh, const Mat3& rotation, const Vec3& offset) {
  for (auto& v : mesh.vertices) {
    v = rotate(rotation, v);
    for (int k = 0; k < 3; ++k) v[k] += offset[k];
  }
}

double mesh_volume(const TriMesh& mesh) {
  double six_volume = 0.0;  // divergence theorem: tetrahedra from the origin
  for (const auto& f : mesh.faces) {
    const Vec3& a = mesh.vertices[f[0]];
    const Vec3& b = mesh.vertices[f[1]];
    const Vec3& c = mesh.vertices[f[2]];
    six_volume += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                  a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return six_volume / 6.0;
}

MassProperties mass_properties(const TriMesh& mesh) {
  // Signed tetrahedra (origin, a, b, c): volume det/6, centroid (a+b+c)/4, and second moment
  // integral of x x^T = det/120 (a a^T + b b^T + c c^T + s s^T), s = a + b + c.
  MassProperties out{0.0, {0, 0, 0}, {}};
  Mat3 second{};
  for (const auto& f : mesh.faces) {
    const Vec3& a = mesh.vertices[f[0]];
    const Vec3& b = mesh.vertices[f[1]];
    const Vec3& c = mesh.vertices[f[2]];
    const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                       a[2] * (b[0] * c[1] - b[1] * c[0]);
    const Vec3 s{a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]};
    out.volume += det / 6;
    for (int i = 0; i < 3; ++i) {
      out.centroid[i] += det / 24 * s[i];
      for (int k = 0; k < 3; ++k)
        second[3 * i + k] += det / 120 * (a[i] * a[k] + b[i] * b[k] + c[i] * c[k] + s[i] * s[k]);
    }
  }
  for (auto& x : out.centroid) x /= out.volume;
  // Inertia about the origin is tr(S) I - S; then to the centroid (parallel axes).
  const double trace = second[0] + second[4] + second[8];
  const Vec3& g = out.centroid;
  const double g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      out.inertia[3 * i + k] = (i == k ? trace : 0.0) - second[3 * i + k] -
                               out.volume * ((i == k ? g2 : 0.0) - g[i] * g[k]);
  return out;
}

std::string to_obj(const TriMesh& mesh) {
  std::string out = "# generated by smoothbeta (objects_mesh.cpp)\n";
  for (const auto& v : mesh.vertices) out += "v " + vec(v) + '\n';
  for (const auto& t : mesh.uv) out += "vt " + num(t[0]) + ' ' + num(t[1]) + '\n';
  for (const auto& f : mesh.faces) {
    out += 'f';
    // One texture coordinate per vertex, same index: MuJoCo 2.2 pairs them one to one.
    for (int k = 0; k < 3; ++k)
      out += ' ' + std::to_string(f[k] + 1) + '/' + std::to_string(f[k] + 1);
    out += '\n';
  }
  return out;
}

std::string spiral_png(const Rgb& a, const Rgb& b, int turns, double phase, int size) {
  cv::Mat image(size, size, CV_8UC3);
  const cv::Vec3b ca(cv::saturate_cast<uchar>(255 * a[2]), cv::saturate_cast<uchar>(255 * a[1]),
                     cv::saturate_cast<uchar>(255 * a[0]));
  const cv::Vec3b cb(cv::saturate_cast<uchar>(255 * b[2]), cv::saturate_cast<uchar>(255 * b[1]),
                     cv::saturate_cast<uchar>(255 * b[0]));
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double dx = 2.0 * (x + 0.5) / size - 1.0, dy = 2.0 * (y + 0.5) / size - 1.0;
      // Archimedean spiral: radius grows by 1/turns per revolution; the band alternates.
      const double t = std::hypot(dx, dy) * turns - std::atan2(dy, dx) / (2 * kPi) + phase;
      image.at<cv::Vec3b>(y, x) = (t - std::floor(t)) < 0.5 ? ca : cb;
    }
  }
  return encode_png(image);
}

std::string label_png(const Rgb& background, const Rgb& accent, std::uint64_t seed, int size) {
  cv::Mat image(size, size, CV_8UC3, bgr(background));
  // Positions from the seed, so that seeded instances of a carton are printed differently.
  auto fraction = [&](std::uint64_t i) {
    return static_cast<double>(stream_seed(seed, i) >> 11) /
           9007199254740992.0;
  };
  const int band = size / 8;
  const int y0 = static_cast<int>((0.15 + 0.2 * fraction(1)) * size);
  cv::rectangle(image, cv::Rect(0, y0, size, band), bgr(accent), cv::FILLED);
  cv::rectangle(image, cv::Rect(0, y0 + 2 * band, size, band / 3), bgr(accent), cv::FILLED);
  const int bx = static_cast<int>((0.1 + 0.4 * fraction(2)) * size);
  const Rgb light{0.5 + 0.5 * accent[0], 0.5 + 0.5 * accent[1], 0.5 + 0.5 * accent[2]};
  cv::circle(image, cv::Point(bx + size / 5, y0 + 4 * band + size / 8), size / 7, bgr(light),
             cv::FILLED);
  return encode_png(image);
}

}  // namespace smoothbeta::sim::internal
