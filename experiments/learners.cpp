#include "learners.hpp"

#include <algorithm>

namespace smoothbeta::experiments {

namespace {

VectorXd column(const cv::Mat& m) {
  VectorXd v(m.rows);
  for (int i = 0; i < m.rows; ++i) v(i) = m.at<float>(i, 0);
  return v;
}

}  // namespace

ReferenceLearners::ReferenceLearners(const cv::Mat& x, const std::vector<int>& labels) {
  cv::Mat y(static_cast<int>(labels.size()), 1, CV_32S);
  cv::Mat yf(static_cast<int>(labels.size()), 1, CV_32F);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    y.at<int>(static_cast<int>(i)) = labels[i];
    yf.at<float>(static_cast<int>(i)) = static_cast<float>(labels[i]);
  }
  boost_ = cv::ml::Boost::create();
  boost_->setBoostType(cv::ml::Boost::GENTLE);
  boost_->setWeakCount(200);
  boost_->setMaxDepth(2);
  boost_->setUseSurrogates(false);
  boost_->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y));
  logistic_ = cv::ml::LogisticRegression::create();
  logistic_->setLearningRate(0.01);
  logistic_->setIterations(2000);
  logistic_->setRegularization(cv::ml::LogisticRegression::REG_L2);
  logistic_->setTrainMethod(cv::ml::LogisticRegression::BATCH);
  logistic_->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, yf));
  knn_ = cv::ml::KNearest::create();
  k_ = std::min(k_, x.rows);
  knn_->setDefaultK(k_);
  knn_->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, yf));
}

std::map<std::string, VectorXd> ReferenceLearners::scores(const cv::Mat& x) const {
  std::map<std::string, VectorXd> out;
  cv::Mat raw;
  boost_->predict(x, raw, cv::ml::StatModel::RAW_OUTPUT);
  out["boosted_trees"] = column(raw);
  const cv::Mat theta = logistic_->get_learnt_thetas();  // 1 x (d + 1): bias first
  VectorXd lr(x.rows);
  for (int i = 0; i < x.rows; ++i) {
    double s = theta.at<float>(0, 0);
    for (int c = 0; c < x.cols; ++c) s += theta.at<float>(0, c + 1) * x.at<float>(i, c);
    lr(i) = s;
  }
  out["logistic_regression"] = lr;
  cv::Mat results, neighbours;
  knn_->findNearest(x, k_, results, neighbours);
  VectorXd share(x.rows);
  for (int i = 0; i < x.rows; ++i) share(i) = cv::mean(neighbours.row(i))[0];
  out["knn"] = share;
  return out;
}

cv::Mat as_float(const RowMatrix& x) {
  cv::Mat out(static_cast<int>(x.rows()), static_cast<int>(x.cols()), CV_32F);
  for (Index i = 0; i < x.rows(); ++i)
    for (Index c = 0; c < x.cols(); ++c)
      out.at<float>(static_cast<int>(i), static_cast<int>(c)) = static_cast<float>(x(i, c));
  return out;
}

}  // namespace smoothbeta::experiments
