// The standard learners the grasp benchmarks show beside the model, and that their ceiling
// studies train on all the ground truth: boosted trees, logistic regression and k nearest
// neighbours, OpenCV's (deterministic, and already a dependency).
#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <string>
#include <vector>

#include "smoothbeta/kernel.hpp"

namespace smoothbeta::experiments {

class ReferenceLearners {
 public:
  // `x`: one CV_32F row per example; `labels`: 1 success, 0 failure. Gentle AdaBoost of 200
  // depth-2 trees, L2-regularised logistic regression (batch gradient descent) and 15-NN (fewer
  // when there are fewer examples).
  ReferenceLearners(const cv::Mat& x, const std::vector<int>& labels);

  // Each learner's score per row of `x` (larger: more likely a success), by name:
  // "boosted_trees" (the ensemble's raw sum), "logistic_regression" (the decision value, which
  // orders candidates as the probability does) and "knn" (the share of successes among the
  // neighbours).
  std::map<std::string, VectorXd> scores(const cv::Mat& x) const;

 private:
  cv::Ptr<cv::ml::Boost> boost_;
  cv::Ptr<cv::ml::LogisticRegression> logistic_;
  cv::Ptr<cv::ml::KNearest> knn_;
  int k_ = 15;
};

// The rows of `x` as a CV_32F matrix, the learners' input.
cv::Mat as_float(const RowMatrix& x);

}  // namespace smoothbeta::experiments
