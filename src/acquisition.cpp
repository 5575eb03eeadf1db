#include "smoothbeta/acquisition.hpp"

#include <cctype>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#include "smoothbeta/seeds.hpp"
#include "smoothbeta/beta.hpp"

namespace smoothbeta {

namespace {

std::string show(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

void check_parameters(double alpha, double beta) {
  if (!(std::isfinite(alpha) && alpha > 0.0 && std::isfinite(beta) && beta > 0.0))
    throw std::invalid_argument("Be(" + show(alpha) + ", " + show(beta) +
                                "): alpha and beta must be finite and > 0");
}

double beta_variance(double alpha, double beta) {
  const double s = alpha + beta;
  return alpha * beta / (s * s * (s + 1.0));
}

}  // namespace

Criterion Criterion::random() { return {CriterionKind::kRandom, "random"}; }
Criterion Criterion::mean() { return {CriterionKind::kMean, "mean"}; }
Criterion Criterion::entropy() { return {CriterionKind::kEntropy, "entropy"}; }
Criterion Criterion::variance() { return {CriterionKind::kVariance, "variance"}; }
Criterion Criterion::expected_improvement() {
  return {CriterionKind::kExpectedImprovement, "ei"};
}
Criterion Criterion::extreme_improvement() {
  return {CriterionKind::kExtremeImprovement, "ei-extreme"};
}
Criterion Criterion::thompson() { return {CriterionKind::kThompson, "thompson"}; }

Criterion Criterion::upper_bound(double level) {
  if (!(level > 0.0 && level < 1.0))
    throw std::invalid_argument("ucb: the level must be in (0, 1), got " + show(level));
  std::ostringstream name;
  name << "ucb:" << level;
  Criterion c(CriterionKind::kUpperBound, name.str());
  c.level_ = level;
  return c;
}

Criterion Criterion::custom(std::string name, Function function) {
  if (name.empty()) throw std::invalid_argument("a custom criterion needs a name");
  if (!function) throw std::invalid_argument("custom criterion '" + name + "': no function");
  Criterion c(CriterionKind::kCustom, std::move(name));
  c.function_ = std::move(function);
  return c;
}

double Criterion::operator()(double alpha, double beta, std::uint64_t seed,
                             std::uint64_t index) const {
  check_parameters(alpha, beta);
  switch (kind_) {
    case CriterionKind::kRandom:
      return 0.0;  // Table 1's constant
    case CriterionKind::kMean:
      return alpha / (alpha + beta);
    case CriterionKind::kEntropy:
      return BetaDist(alpha, beta).entropy();
    case CriterionKind::kVariance:
      return beta_variance(alpha, beta);
    case CriterionKind::kExpectedImprovement:  // Eq. 12
      return alpha / (alpha + beta) * beta_variance(alpha, beta);
    case CriterionKind::kExtremeImprovement:  // Eq. 13
      return std::abs(alpha / (alpha + beta) - 0.5) * beta_variance(alpha, beta);
    case CriterionKind::kThompson:
      return BetaDist(alpha, beta).sample(1, stream_seed(seed, index))[0];
    case CriterionKind::kUpperBound:
      return BetaDist(alpha, beta).quantile(level_);
    case CriterionKind::kCustom: {
      const double value = function_(alpha, beta);
      if (std::isnan(value))
        throw std::invalid_argument("criterion '" + name_ + "' returned NaN at Be(" +
                                    show(alpha) + ", " + show(beta) + ")");
      return value;
    }
  }
  throw std::logic_error("Criterion: unknown kind");
}

Eigen::VectorXd Criterion::score(const Eigen::Ref<const Eigen::VectorXd>& alpha,
                                 const Eigen::Ref<const Eigen::VectorXd>& beta,
                                 std::uint64_t seed) const {
  Eigen::VectorXd out(alpha.size());
  score(alpha, beta, seed, out);
  return out;
}

void Criterion::score(const Eigen::Ref<const Eigen::VectorXd>& alpha,
                      const Eigen::Ref<const Eigen::VectorXd>& beta, std::uint64_t seed,
                      Eigen::Ref<Eigen::VectorXd> out) const {
  const Eigen::Index m = alpha.size();
  if (beta.size() != m || out.size() != m)
    throw std::invalid_argument("Criterion::score: alpha, beta and out have " +
                                std::to_string(m) + ", " + std::to_string(beta.size()) +
                                " and " + std::to_string(out.size()) + " values");
  // Exceptions must not leave an OpenMP region: the first failing point (in index order, so
  // the message does not depend on the threads) is remembered and reported after the loop.
  Eigen::Index first_bad = m;
  std::string message;
  const auto score_point = [&](Eigen::Index i) {
    try {
      out(i) = (*this)(alpha(i), beta(i), seed, static_cast<std::uint64_t>(i));
    } catch (const std::exception& e) {
#pragma omp critical(smoothbeta_criterion_error)
      if (i < first_bad) {
        first_bad = i;
        message = e.what();
      }
    }
  };
  if (kind_ == CriterionKind::kCustom) {
    for (Eigen::Index i = 0; i < m && first_bad == m; ++i) score_point(i);
  } else {
#pragma omp parallel for schedule(static) if (m > 4096)
    for (Eigen::Index i = 0; i < m; ++i) score_point(i);
  }
  if (first_bad < m)
    throw std::invalid_argument("criterion " + name_ + ", point " + std::to_string(first_bad) +
                                ": " + message);
}

Criterion parse_criterion(const std::string& text) {
  if (text == "random") return Criterion::random();
  if (text == "mean") return Criterion::mean();
  if (text == "entropy") return Criterion::entropy();
  if (text == "variance") return Criterion::variance();
  if (text == "ei") return Criterion::expected_improvement();
  if (text == "ei-extreme") return Criterion::extreme_improvement();
  if (text == "thompson") return Criterion::thompson();
  if (text == "ucb") return Criterion::upper_bound();
  const std::string ucb = "ucb:";
  if (text.compare(0, ucb.size(), ucb) == 0) {
    const std::string number = text.substr(ucb.size());
    std::size_t used = 0;
    double level = 0.0;
    try {
      level = std::stod(number, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (number.empty() || used != number.size() ||
        !std::isdigit(static_cast<unsigned char>(number[0])) || !(level > 0.0 && level < 1.0))
      throw std::invalid_argument("criterion '" + text +
                                  "': the level after 'ucb:' must be a number in (0, 1)");
    return Criterion::upper_bound(level);
  }
  std::string names;
  for (const std::string& name : criterion_names()) names += (names.empty() ? "" : ", ") + name;
  throw std::invalid_argument("unknown criterion '" + text + "': choose one of " + names);
}

std::vector<std::string> criterion_names() {
  return {"random", "mean", "entropy", "variance", "ei", "ei-extreme", "thompson", "ucb",
          "ucb:<level>"};
}

}  // namespace smoothbeta
