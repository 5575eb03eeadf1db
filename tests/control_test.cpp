// Tests of control.hpp: Eq. 14 on the paper's synthetic controller problem (Sec. 6.2), the
// candidate sets, and the control-error-aware point (Fig. 12) against a plain 2-D blur.
#include "smoothbeta/control.hpp"

#include <boost/math/constants/constants.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "smoothbeta/active.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

constexpr double kPi = boost::math::double_constants::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Sec. 6.2's problem: object x = (x1, x2, x3), x3 pure noise; success peaks at
// rho = atan(x1 / x2) and falls off as a Gaussian in rho. The model's features are
// (x1, x2, rho, x3): the action sits between object features, so the column placement matters.
double success_probability(double x1, double x2, double rho) {
  const double d = (rho - std::atan(x1 / x2)) / 0.15;
  return std::exp(-0.5 * d * d);
}

// Trials on a regular grid of (x1, x2, rho), x3 uniform noise, with the exact probability as a
// fractional success and its complement as the failure (noiseless counts).
SmoothedBeta controller_model() {
  const int nx = 33, nr = 64;
  RowMatrix trials(nx * nx * nr, 4);
  VectorXd s(trials.rows()), f(trials.rows());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> noise(0.0, 1.0);
  Index row = 0;
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < nx; ++b)
      for (int c = 0; c < nr; ++c, ++row) {
        const double x1 = 0.2 + 0.8 * a / (nx - 1), x2 = 0.2 + 0.8 * b / (nx - 1);
        const double rho = kPi / 2 * c / (nr - 1);
        trials.row(row) << x1, x2, rho, noise(rng);
        s(row) = success_probability(x1, x2, rho);
        f(row) = 1.0 - s(row);
      }
  VectorXd precision(4);
  precision << 400.0, 400.0, 400.0, 0.0;  // bandwidth 0.05; the noise feature switched off
  return SmoothedBeta(trials, s, f, precision);
}

const SmoothedBeta& model() {
  static const SmoothedBeta m = controller_model();
  return m;
}

ActionSpaceOptions rho_grid(Index steps) {
  ActionSpaceOptions space;
  space.columns = {2};
  space.lower = VectorXd::Constant(1, 0.0);
  space.upper = VectorXd::Constant(1, kPi / 2);
  space.steps = steps;
  return space;
}

// Fresh objects inside the training range: x1, x2 in [0.4, 0.8], x3 anything.
RowMatrix fresh_objects(Index n, std::uint64_t seed) {
  RowMatrix objects = testing::random_matrix(n, 3, seed, 0.4, 0.8);
  objects.col(2) = testing::random_matrix(n, 1, seed + 1, -5.0, 5.0);
  return objects;
}

TEST(ChooseAction, Eq14RecoversTheBestAngleWithinOneGridStep) {
  const ActionSpaceOptions space = rho_grid(33);
  const double step = kPi / 2 / 32;
  const RowMatrix objects = fresh_objects(10, 11);
  for (Index i = 0; i < objects.rows(); ++i) {
    const ActionChoice c = choose_action(model(), objects.row(i).transpose(), space);
    const double truth = std::atan(objects(i, 0) / objects(i, 1));
    EXPECT_LE(std::abs(c.action(0) - truth), step) << "object " << i;
    EXPECT_GT(c.mean(), 0.8);
    EXPECT_EQ(c.score, c.mean());  // the default criterion is the posterior mean
  }
}

TEST(ChooseAction, Eq14WithSampledCandidates) {
  ActionSpaceOptions space = rho_grid(0);
  space.samples = 200;
  space.seed = 5;
  const RowMatrix objects = fresh_objects(10, 12);
  const ActionChoices all = choose_actions(model(), objects, space);
  for (Index i = 0; i < objects.rows(); ++i)
    EXPECT_LE(std::abs(all.actions(i, 0) - std::atan(objects(i, 0) / objects(i, 1))), 0.05);
}

TEST(ChooseAction, PosteriorAndScoresAtEveryCandidateFollowTheColumns) {
  const ActionSpaceOptions space = rho_grid(9);
  VectorXd object(3);
  object << 0.5, 0.7, 2.0;
  const ActionChoice c = choose_action(model(), object, space, Criterion::variance(), 3);
  ASSERT_EQ(c.candidates.rows(), 9);
  ASSERT_EQ(c.scores.size(), 9);
  VectorXd expected_scores(9);
  for (Index j = 0; j < 9; ++j) {
    VectorXd x(4);
    x << object(0), object(1), c.candidates(j, 0), object(2);  // the object fills 0, 1, 3
    const BetaDist p = model().posterior_at(x);
    EXPECT_NEAR(c.posterior.alpha(j), p.alpha(), 1e-12 * p.alpha());
    EXPECT_NEAR(c.posterior.beta(j), p.beta(), 1e-12 * p.beta());
    const double a = p.alpha(), b = p.beta();
    expected_scores(j) = a * b / ((a + b) * (a + b) * (a + b + 1));
    EXPECT_NEAR(c.scores(j), expected_scores(j), 1e-12 * expected_scores(j));
  }
  Index best = 0;
  expected_scores.maxCoeff(&best);
  EXPECT_EQ(c.index, best);
  EXPECT_EQ(c.action(0), c.candidates(best, 0));
  EXPECT_EQ(c.alpha, c.posterior.alpha(best));
  EXPECT_EQ(c.beta, c.posterior.beta(best));
  EXPECT_EQ(c.distribution().alpha(), c.alpha);
}

TEST(ChooseAction, ManyObjectsEqualOneAtATime) {
  ActionSpaceOptions space = rho_grid(0);
  space.samples = 37;
  space.seed = 9;
  const RowMatrix objects = fresh_objects(6, 21);
  for (const Criterion& criterion :
       {Criterion::mean(), Criterion::thompson(), Criterion::expected_improvement()}) {
    const ActionChoices all = choose_actions(model(), objects, space, criterion, 100);
    ASSERT_EQ(all.size(), 6);
    for (Index i = 0; i < objects.rows(); ++i) {
      const ActionChoice one =
          choose_action(model(), objects.row(i).transpose(), space, criterion, object_seed(100, i));
      const ActionChoice row = all.at(i);
      EXPECT_EQ(row.index, one.index) << criterion.name() << " object " << i;
      EXPECT_EQ(row.action, one.action);
      EXPECT_EQ(row.score, one.score);
      EXPECT_EQ(row.alpha, one.alpha);
      EXPECT_EQ(row.beta, one.beta);
      EXPECT_EQ(row.candidates, one.candidates);
      EXPECT_EQ(row.scores, one.scores);
      EXPECT_EQ(row.posterior.alpha, one.posterior.alpha);
      EXPECT_EQ(row.posterior.beta, one.posterior.beta);
    }
  }
  EXPECT_EQ(choose_actions(model(), RowMatrix(0, 3), space).size(), 0);
  // Object 0 keeps the seed; the others draw from streams that the next seed does not repeat:
  // two copies of one object get different Thompson draws, in this batch and the next.
  EXPECT_EQ(object_seed(100, 0), 100u);
  EXPECT_NE(object_seed(100, 1), 101u);
  const RowMatrix twins = objects.topRows(1).replicate(2, 1);
  const ActionChoices t0 = choose_actions(model(), twins, space, Criterion::thompson(), 100);
  const ActionChoices t1 = choose_actions(model(), twins, space, Criterion::thompson(), 101);
  EXPECT_EQ(t0.alphas.row(0), t0.alphas.row(1));
  EXPECT_NE(t0.scores.row(0), t0.scores.row(1));
  EXPECT_NE(t0.scores.row(1), t1.scores.row(0));
}

TEST(ChooseAction, TiesAreBrokenBySeedNotByPosition) {
  // No trials: the prior everywhere, every candidate ties.
  const SmoothedBeta empty(VectorXd::Ones(4));
  const ActionSpaceOptions space = rho_grid(16);
  const VectorXd object = VectorXd::Constant(3, 0.5);
  std::set<Index> picks;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const Index pick = choose_action(empty, object, space, Criterion::mean(), seed).index;
    EXPECT_EQ(pick, choose_action(empty, object, space, Criterion::mean(), seed).index);
    picks.insert(pick);
  }
  EXPECT_GT(picks.size(), 5u);
}

TEST(ActionCandidates, GridIsTheProductWithEndpointsFirstParameterSlowest) {
  ActionSpaceOptions space;
  space.columns = {0, 3};
  space.lower = (VectorXd(2) << 0.0, -1.0).finished();
  space.upper = (VectorXd(2) << 0.3, 1.0).finished();
  space.steps = 4;
  const RowMatrix grid = action_candidates(space);
  ASSERT_EQ(grid.rows(), 16);
  ASSERT_EQ(grid.cols(), 2);
  for (Index a = 0; a < 4; ++a)
    for (Index b = 0; b < 4; ++b) {
      EXPECT_NEAR(grid(a * 4 + b, 0), 0.1 * a, 1e-15);
      EXPECT_NEAR(grid(a * 4 + b, 1), -1.0 + 2.0 * b / 3.0, 1e-15);
    }
  EXPECT_EQ(grid(15, 0), 0.3);  // the bounds themselves, exactly
  EXPECT_EQ(grid(15, 1), 1.0);
  EXPECT_EQ(grid(0, 0), 0.0);
}

TEST(ActionCandidates, SamplesAreSeededAndWithinBounds) {
  ActionSpaceOptions space;
  space.columns = {1, 0, 2};
  space.lower = (VectorXd(3) << -2.0, 10.0, 5.0).finished();
  space.upper = (VectorXd(3) << 3.0, 10.5, 5.0).finished();  // the last parameter fixed
  space.samples = 2000;
  space.seed = 42;
  const RowMatrix a = action_candidates(space), b = action_candidates(space);
  ASSERT_EQ(a.rows(), 2000);
  ASSERT_EQ(a.cols(), 3);
  EXPECT_EQ(a, b);
  for (Index k = 0; k < a.rows(); ++k)
    for (Index j = 0; j < 3; ++j) {
      EXPECT_GE(a(k, j), space.lower(j));
      EXPECT_LE(a(k, j), space.upper(j));
    }
  EXPECT_EQ(a.col(2), VectorXd::Constant(2000, 5.0));
  // Uniform: the mean within 5 standard errors of the middle.
  for (Index j = 0; j < 2; ++j) {
    const double width = space.upper(j) - space.lower(j);
    EXPECT_NEAR(a.col(j).mean(), space.lower(j) + width / 2, 5 * width / std::sqrt(12 * 2000.0));
  }
  space.seed = 43;
  const RowMatrix c = action_candidates(space);
  EXPECT_NE(a, c);
}

// Runs f and expects a std::invalid_argument whose message names `part`.
template <class F>
void expect_invalid(F f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming '" << part << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

// Action parameters at the given columns, each in [0, 1] (a grid of 5 steps, as before).
template <class... Columns>
ActionSpaceOptions& unit_box(ActionSpaceOptions& s, Columns... columns) {
  s.columns = {static_cast<Index>(columns)...};
  s.lower = VectorXd::Zero(sizeof...(columns));
  s.upper = VectorXd::Ones(sizeof...(columns));
  return s;
}
void sampled(ActionSpaceOptions& s, Index samples) {
  s.steps = 0;
  s.samples = samples;
}

TEST(ChooseAction, BadInputThrows) {
  const VectorXd object = VectorXd::Constant(3, 0.5);
  EXPECT_NO_THROW(choose_action(model(), object, rho_grid(5)));
  struct Case {
    const char* part;  // what the message must name
    std::function<void(ActionSpaceOptions&)> edit;
  };
  const Case cases[] = {
      {"steps", [](auto& s) { s.steps = 1; }},  // a grid needs both endpoints
      {"steps", [](auto& s) { s.steps = -3; }},
      {"exactly one", [](auto& s) { s.samples = 10; }},  // both grid and samples
      {"exactly one", [](auto& s) { s.steps = 0; }},     // neither
      {"lower[0]", [](auto& s) { s.lower(0) = 2.0; }},   // lower > upper
      {"upper[0]", [](auto& s) { s.upper(0) = kNaN; }},
      {"lower[0]", [](auto& s) { s.lower(0) = -kInf; }},
      {"lower and upper", [](auto& s) { s.lower = VectorXd::Zero(2); }},
      {"columns", [](auto& s) { s.columns = {}; }},
      {"columns[0]", [](auto& s) { s.columns = {4}; }},  // d = 4
      {"columns[0]", [](auto& s) { s.columns = {-1}; }},
      {"twice", [](auto& s) { unit_box(s, 2, 2); }},
      {"only 4 features", [](auto& s) { unit_box(s, 0, 1, 2, 3, 4); }},
      {"samples", [](auto& s) { sampled(s, ActionSpaceOptions::kMaxCandidates + 1); }},
      {"a grid of steps", [](auto& s) { unit_box(s, 0, 1, 2, 3).steps = 100000; }},  // 1e20
      {"overflows", [](auto& s) { s.lower(0) = -(s.upper(0) = 1.7e308); }},  // upper - lower = inf
  };
  for (const Case& c : cases) {
    ActionSpaceOptions s = rho_grid(5);
    c.edit(s);
    expect_invalid([&] { choose_action(model(), object, s); }, c.part);
    expect_invalid([&] { choose_actions(model(), RowMatrix::Constant(2, 3, 0.5), s); }, c.part);
  }
  const ActionSpaceOptions good = rho_grid(5);
  for (const VectorXd& bad : {VectorXd::Constant(2, 0.5).eval(), VectorXd::Constant(4, 0.5).eval()})
    expect_invalid([&] { choose_action(model(), bad, good); }, "the object has");
  // Non-finite object features, even in a feature the model has switched off (x3).
  expect_invalid([&] { choose_action(model(), Eigen::Vector3d(0.5, kNaN, 0.1), good); }, "is nan");
  expect_invalid([&] { choose_action(model(), Eigen::Vector3d(0.5, 0.5, kInf), good); }, "is inf");
  RowMatrix objects = RowMatrix::Constant(3, 3, 0.5);
  expect_invalid([&] { choose_actions(model(), RowMatrix::Constant(3, 4, 0.5), good); },
                 "objects have 4 features");
  objects(2, 1) = kNaN;
  expect_invalid([&] { choose_actions(model(), objects, good); }, "object 2, feature 1");
  const Criterion nan_criterion = Criterion::custom("nan", [](double, double) { return kNaN; });
  EXPECT_THROW(choose_action(model(), object, good, nan_criterion), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Control-error-aware point

// The map averaged over the positioning error, written directly from the definition: a 2-D
// loop over the square window of half-width ceil(4 sigma), weights exp(-(dx^2 + dy^2) /
// (2 sigma^2)) normalised to sum 1 over the window; a landing outside counts as `outside` or,
// if renormalise, is dropped and the weights inside renormalised.
RowMatrix explicit_blur(const RowMatrix& map, double sigma, bool renormalise, double outside) {
  const Index h = map.rows(), w = map.cols();
  const int r = static_cast<int>(std::ceil(4.0 * sigma));
  double total = 0.0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) total += std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
  RowMatrix out(h, w);
  for (Index y = 0; y < h; ++y)
    for (Index x = 0; x < w; ++x) {
      double sum = 0.0, inside = 0.0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const double weight = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)) / total;
          const Index yy = y + dy, xx = x + dx;
          if (yy >= 0 && yy < h && xx >= 0 && xx < w) {
            sum += weight * map(yy, xx);
            inside += weight;
          } else if (!renormalise) {
            sum += weight * outside;
          }
        }
      out(y, x) = renormalise ? sum / inside : sum;
    }
  return out;
}

ControlErrorOptions blur_options(double sigma, BorderRule border = BorderRule::kConstant,
                                 double outside = 0.0) {
  ControlErrorOptions o;
  o.sigma = sigma;
  o.border = border;
  o.outside_value = outside;
  return o;
}

TEST(ControlErrorPoint, EqualsTheArgmaxOfTheExplicitlyBlurredMap) {
  const RowMatrix map = testing::random_matrix(23, 31, 5);
  struct Case {
    double sigma;
    BorderRule border;
    double outside;
  };
  for (const Case& c :
       {Case{1.7, BorderRule::kConstant, 0.0}, Case{0.6, BorderRule::kConstant, 0.0},
        Case{3.2, BorderRule::kConstant, 0.3}, Case{2.5, BorderRule::kRenormalise, 0.0},
        Case{12.0, BorderRule::kConstant, 0.0},  // window wider than the map
        Case{12.0, BorderRule::kRenormalise, 0.0}}) {
    const ControlErrorPoint p =
        control_error_aware_point(map, blur_options(c.sigma, c.border, c.outside));
    const RowMatrix expected =
        explicit_blur(map, c.sigma, c.border == BorderRule::kRenormalise, c.outside);
    EXPECT_LT((p.blurred - expected).cwiseAbs().maxCoeff(), 1e-12) << "sigma " << c.sigma;
    Index y = 0, x = 0;
    expected.maxCoeff(&y, &x);
    EXPECT_EQ(p.robust.row, y) << "sigma " << c.sigma;
    EXPECT_EQ(p.robust.col, x) << "sigma " << c.sigma;
    EXPECT_EQ(p.robust.expected, p.blurred(y, x));
    EXPECT_EQ(p.robust.mean, map(y, x));
    map.maxCoeff(&y, &x);
    EXPECT_EQ(p.plain.row, y);
    EXPECT_EQ(p.plain.col, x);
    EXPECT_EQ(p.plain.mean, map(y, x));
    EXPECT_EQ(p.radius, static_cast<Index>(std::ceil(4.0 * c.sigma)));
  }
}

TEST(ControlErrorPoint, AcceptsAStridedView) {
  const RowMatrix big = testing::random_matrix(30, 40, 8);
  const RowMatrix part = big.block(3, 5, 12, 17);
  const ControlErrorOptions o = blur_options(1.3);
  EXPECT_EQ(blur_control_error(big.block(3, 5, 12, 17), o), blur_control_error(part, o));
}

TEST(ControlErrorPoint, ZeroSigmaIsThePlainArgmax) {
  RowMatrix map = testing::random_matrix(9, 13, 6);
  map(2, 3) = map(7, 11) = map(4, 0) = 2.0;  // a three-way tie for the maximum
  std::set<Index> picks;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    for (const BorderRule border : {BorderRule::kConstant, BorderRule::kRenormalise}) {
      ControlErrorOptions o = blur_options(0.0, border, 0.5);
      o.seed = seed;
      const ControlErrorPoint p = control_error_aware_point(map, o);
      EXPECT_EQ(p.blurred, map);
      EXPECT_EQ(p.radius, 0);
      EXPECT_EQ(p.robust.row, p.plain.row);
      EXPECT_EQ(p.robust.col, p.plain.col);
      EXPECT_EQ(p.plain.mean, 2.0);
      const Index flat = p.plain.row * map.cols() + p.plain.col;
      EXPECT_EQ(flat, seeded_argmax(Eigen::Map<const VectorXd>(map.data(), map.size()), seed));
      picks.insert(flat);
    }
  }
  EXPECT_EQ(picks.size(), 3u);  // each tied pixel wins for some seed
}

TEST(ControlErrorPoint, PrefersABroadPlateauToANarrowSpike) {
  RowMatrix map = RowMatrix::Constant(40, 50, 0.05);
  map.block(10, 25, 16, 18).setConstant(0.8);  // the plateau: rows 10-25, columns 25-42
  map(20, 15) = 0.99;                          // the spike, a few pixels from the plateau
  const ControlErrorPoint p = control_error_aware_point(map, blur_options(2.0));
  EXPECT_EQ(p.plain.row, 20);
  EXPECT_EQ(p.plain.col, 15);
  EXPECT_GE(p.robust.row, 14);  // well inside the plateau
  EXPECT_LE(p.robust.row, 21);
  EXPECT_GE(p.robust.col, 29);
  EXPECT_LE(p.robust.col, 38);
  EXPECT_EQ(p.robust.mean, 0.8);
  EXPECT_LT(p.plain.expected, 0.2);  // aiming at the spike mostly misses it
  EXPECT_GT(p.robust.expected, 0.79);
}

TEST(ControlErrorPoint, BorderRuleDecidesWhetherLandingOffTheMapFails) {
  // A good strip along the left edge: columns 0-11 of 30 rows.
  RowMatrix map = RowMatrix::Zero(30, 40);
  map.leftCols(12).setConstant(0.9);
  const ControlErrorPoint off = control_error_aware_point(map, blur_options(2.0));
  // Outside counts as failure: the asterisk moves to the middle of the strip, away from the top,
  // bottom and left edges, where a quarter of the landings or more would fall off.
  EXPECT_GE(off.robust.col, 5);
  EXPECT_LE(off.robust.col, 6);
  EXPECT_GE(off.robust.row, 8);
  EXPECT_LE(off.robust.row, 21);
  // At the edge, the landings of dx < 0 (a share (1 - g(0)) / 2 of the window) fall off.
  double z = 0.0;
  for (int k = -8; k <= 8; ++k) z += std::exp(-k * k / 8.0);
  EXPECT_NEAR(off.blurred(15, 0), 0.9 * (z + 1) / (2 * z), 1e-12);
  // Renormalised, the edge is judged by the landings inside only, and looks as good as the
  // middle of the strip.
  const ControlErrorPoint in =
      control_error_aware_point(map, blur_options(2.0, BorderRule::kRenormalise));
  EXPECT_NEAR(in.blurred(15, 0), 0.9, 1e-12);
  EXPECT_NEAR(in.blurred(0, 0), 0.9, 1e-12);
  EXPECT_NEAR(in.robust.expected, 0.9, 1e-12);
}

TEST(ControlErrorPoint, BadInputThrows) {
  const RowMatrix map = testing::random_matrix(5, 6, 1);
  struct Case {
    const char* part;
    std::function<void(ControlErrorOptions&)> edit;
  };
  const Case cases[] = {
      {"sigma", [](auto& o) { o.sigma = -1.0; }},
      {"sigma", [](auto& o) { o.sigma = kNaN; }},
      {"sigma", [](auto& o) { o.sigma = kInf; }},
      {"radius", [](auto& o) { o.sigma = 1e8; }},  // a window of 4e8 pixels
      {"truncation", [](auto& o) { o.truncation = 0.0; }},
      {"truncation", [](auto& o) { o.truncation = kNaN; }},
      {"outside_value", [](auto& o) { o.outside_value = kNaN; }},
      {"outside_value", [](auto& o) { o.outside_value = -kInf; }},
      {"border", [](auto& o) { o.border = static_cast<BorderRule>(7); }},
  };
  for (const Case& c : cases) {
    ControlErrorOptions o = blur_options(1.0);
    c.edit(o);
    expect_invalid([&] { control_error_aware_point(map, o); }, c.part);
    expect_invalid([&] { blur_control_error(map, o); }, c.part);
  }
  expect_invalid([&] { control_error_aware_point(RowMatrix(0, 4), blur_options(1.0)); }, "0 x 4");
  expect_invalid([&] { control_error_aware_point(RowMatrix(3, 0), blur_options(1.0)); }, "3 x 0");
  RowMatrix holes = map;
  holes(3, 2) = kNaN;
  expect_invalid([&] { control_error_aware_point(holes, blur_options(1.0)); }, "row 3, column 2");
  holes(3, 2) = -kInf;
  expect_invalid([&] { control_error_aware_point(holes, blur_options(0.0)); }, "row 3, column 2");
}

}  // namespace
}  // namespace smoothbeta
