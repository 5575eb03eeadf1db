#include "smoothbeta/model_file.hpp"

#include <gtest/gtest.h>

#include <boost/crc.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/csv.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/loo_loss.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

// Offsets of the version 1 and 2 layout (the same up to the end of version 1's payload), written out here from model_file.hpp and the payload table
// in model_file.cpp, so that tests can patch single fields.
constexpr std::size_t kVersionAt = 8;
constexpr std::size_t kPayloadAt = 20;
constexpr std::size_t kTrialCountAt = kPayloadAt + 4 + 8 + 8;  // the uint64 n

std::uint64_t bits_of(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

void put_le(std::string& bytes, std::size_t at, std::uint64_t value, int size) {
  for (int b = 0; b < size; ++b)
    bytes[at + static_cast<std::size_t>(b)] = static_cast<char>((value >> (8 * b)) & 0xFF);
}

// Recomputes the trailing CRC-32 (of everything after the magic) after a deliberate edit.
void reseal(std::string& bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data() + kVersionAt, bytes.size() - kVersionAt - 4);
  put_le(bytes, bytes.size() - 4, crc.checksum(), 4);
}

std::string error_of(const std::string& bytes) {
  try {
    deserialize_model(bytes, "model.sbm");
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), "model.sbm");
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not a FileError: ") + e.what();
  }
  return "no error";
}

void expect_rejected(const std::string& bytes, const std::string& fragment) {
  const std::string what = error_of(bytes);
  EXPECT_EQ(what.rfind("model.sbm: ", 0), 0u) << what;
  EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

SmoothedBeta beta_model(Index n) {
  RowMatrix x = testing::random_matrix(n, 3, 11, -2.0, 2.0);
  const RowMatrix sf = testing::random_matrix(n, 2, 12, 0.5, 4.0);
  VectorXd w(3);
  w << 0.7, 0.0, 1.0 / 3.0;  // an inactive feature must survive too
  SmoothedBeta model(x, sf.col(0), sf.col(1), w, 1.5, 0.25);
  model.set_feature_names({"width", "h\xC3\xB6he", "noise, really"});
  return model;
}

SmoothedDirichlet dirichlet_model() {
  RowMatrix x = testing::random_matrix(25, 2, 21);
  const RowMatrix counts = testing::random_matrix(25, 4, 22, 0.1, 3.0);
  VectorXd w(2);
  w << 2.0, 1e-7;
  VectorXd prior(4);
  prior << 1.0, 0.5, 2.0, 0.125;
  return SmoothedDirichlet(x, counts, w, prior);
}

ModelMetadata metadata() {
  ModelMetadata m;
  m.loss = 0.123456789012345;
  m.loss_name = "least-squares";
  m.learned = true;
  return m;
}

void expect_bitwise_equal(const Eigen::Ref<const RowMatrix>& a,
                          const Eigen::Ref<const RowMatrix>& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (Index i = 0; i < a.rows(); ++i)
    for (Index j = 0; j < a.cols(); ++j) ASSERT_EQ(bits_of(a(i, j)), bits_of(b(i, j)));
}

void expect_same(const SmoothedDirichlet& a, const SmoothedDirichlet& b) {
  expect_bitwise_equal(a.trials(), b.trials());
  expect_bitwise_equal(a.counts(), b.counts());
  expect_bitwise_equal(a.precision().transpose(), b.precision().transpose());
  expect_bitwise_equal(a.prior().transpose(), b.prior().transpose());
  EXPECT_EQ(bits_of(a.count_weight()), bits_of(b.count_weight()));
  EXPECT_EQ(a.feature_names(), b.feature_names());
}

TEST(ModelFile, BetaRoundTripIsExact) {
  const SmoothedBeta model = beta_model(40);
  const std::string path = testing::temp_dir("model") + "/beta.sbm";
  save_model(path, model, metadata());
  ModelMetadata loaded_meta;
  const SmoothedBeta loaded = load_beta_model(path, &loaded_meta);
  expect_same(model.engine(), loaded.engine());
  EXPECT_EQ(bits_of(loaded_meta.loss), bits_of(metadata().loss));
  EXPECT_EQ(loaded_meta.loss_name, "least-squares");
  EXPECT_TRUE(loaded_meta.learned);
  EXPECT_EQ(load_model(path).kind, ModelKind::kBeta);
}

TEST(ModelFile, DirichletRoundTripIsExact) {
  const SmoothedDirichlet model = dirichlet_model();
  const std::string path = testing::temp_dir("model") + "/dir.sbm";
  save_model(path, model);
  const LoadedModel loaded = load_model(path);
  EXPECT_EQ(loaded.kind, ModelKind::kDirichlet);
  expect_same(model, loaded.engine);
  EXPECT_TRUE(std::isnan(loaded.metadata.loss));
  EXPECT_EQ(loaded.metadata.loss_name, "");
  EXPECT_FALSE(loaded.metadata.learned);
}

TEST(ModelFile, EmptyModelRoundTrip) {
  VectorXd w(2);
  w << 1.0, 4.0;
  const SmoothedBeta model(w, 2.0, 3.0);
  const LoadedModel loaded =
      deserialize_model(serialize_model(model.engine(), ModelKind::kBeta, {}), "empty.sbm");
  EXPECT_EQ(loaded.engine.size(), 0);
  expect_same(model.engine(), loaded.engine);
  EXPECT_EQ(loaded.engine.feature_names(), (std::vector<std::string>{"x0", "x1"}));
}

// Many trials of one feature: the trials and counts are nearly the whole file, so a size check
// that is too strict would show here.
TEST(ModelFile, LargeModelRoundTrip) {
  const Index n = 5000;
  const RowMatrix x = testing::random_matrix(n, 1, 31);
  const RowMatrix sf = testing::random_matrix(n, 2, 32, 0.0, 5.0);
  const SmoothedBeta model(x, sf.col(0), sf.col(1), VectorXd::Constant(1, 3.0));
  const std::string bytes = serialize_model(model.engine(), ModelKind::kBeta, {});
  // ... the loss, its empty name, the learned and standardisation flags, the count weight, the
  // prior's empty text and the adaptive prior's flag.
  EXPECT_EQ(bytes.size(), 24 + 4 + 24 + (4 + 2) + 8 + 16 + 8 * 3 * n + 8 + 4 + 1 + 1 + 8 + 4 + 1);
  expect_same(model.engine(), deserialize_model(bytes, "large.sbm").engine);
}

TEST(ModelFile, FrameMatchesTheDocumentedLayout) {
  const std::string bytes = serialize_model(beta_model(3).engine(), ModelKind::kBeta, {});
  EXPECT_EQ(bytes.substr(0, 8), std::string("SMBETA\r\n"));
  EXPECT_EQ(bytes[kVersionAt], static_cast<char>(kModelFormatVersion));
  EXPECT_EQ(bytes[kVersionAt + 1], 0);
  std::uint64_t length = 0;
  for (int b = 7; b >= 0; --b)
    length = (length << 8) | static_cast<unsigned char>(bytes[12 + static_cast<std::size_t>(b)]);
  EXPECT_EQ(length + 24, bytes.size());
  std::string copy = bytes;
  reseal(copy);
  EXPECT_EQ(copy, bytes) << "the CRC is not CRC-32 of version, length and payload";
}

TEST(ModelFile, EveryTruncationIsRejected) {
  const std::string bytes = serialize_model(beta_model(5).engine(), ModelKind::kBeta, metadata());
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    const std::string what = error_of(bytes.substr(0, size));
    ASSERT_EQ(what.rfind("model.sbm: ", 0), 0u) << "size " << size << ": " << what;
    if (size >= 24) {
      EXPECT_NE(what.find("truncated (expected " + std::to_string(bytes.size()) + " bytes, found " +
                          std::to_string(size) + ")"),
                std::string::npos)
          << what;
    }
  }
}

TEST(ModelFile, BitFlipsAreRejected) {
  const std::string bytes = serialize_model(beta_model(30).engine(), ModelKind::kBeta, metadata());
  auto flipped = [&](std::size_t bit) {
    std::string copy = bytes;
    copy[bit / 8] = static_cast<char>(copy[bit / 8] ^ (1 << (bit % 8)));
    return copy;
  };
  std::vector<std::size_t> bits;
  for (std::size_t bit = 0; bit < 8 * kPayloadAt; ++bit) bits.push_back(bit);  // the header
  for (std::size_t bit = 8 * (bytes.size() - 4); bit < 8 * bytes.size(); ++bit)
    bits.push_back(bit);  // the CRC itself
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::size_t> payload_bit(8 * kPayloadAt,
                                                         8 * (bytes.size() - 4) - 1);
  for (int i = 0; i < 400; ++i) bits.push_back(payload_bit(rng));
  for (const std::size_t bit : bits) {
    const std::string what = error_of(flipped(bit));
    ASSERT_EQ(what.rfind("model.sbm: ", 0), 0u) << "bit " << bit << ": " << what;
  }
  EXPECT_NE(error_of(flipped(8 * kPayloadAt + 3)).find("checksum mismatch: the file is corrupt"),
            std::string::npos);
}

TEST(ModelFile, ForeignFilesAreNotModels) {
  expect_rejected(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10\0\0\0\x10", 24),
                  "not a smoothbeta model file");
  expect_rejected("successes,failures,x\n1,0,0.5\n", "not a smoothbeta model file");
  expect_rejected("SMB", "truncated");
  expect_rejected("", "empty file");
}

TEST(ModelFile, NewerVersionSaysSo) {
  std::string bytes = serialize_model(beta_model(4).engine(), ModelKind::kBeta, {});
  put_le(bytes, kVersionAt, 5, 4);
  reseal(bytes);
  expect_rejected(bytes,
                  "written by a newer smoothbeta (format version 5, this build reads up to 4)");
  put_le(bytes, kVersionAt, 0, 4);
  reseal(bytes);
  expect_rejected(bytes, "format version 0");
}

TEST(ModelFile, TrailingGarbageIsRejected) {
  const std::string bytes = serialize_model(beta_model(4).engine(), ModelKind::kBeta, {});
  expect_rejected(bytes + "x", "trailing garbage: 1 bytes after the end of the model");
}

// A correct checksum proves nothing about the values: a file edited and resealed by hand must
// still go through the model's validation.
TEST(ModelFile, ResealedBadValuesAreRejected) {
  const SmoothedBeta model = beta_model(2);
  const std::string bytes = serialize_model(model.engine(), ModelKind::kBeta, {});
  std::size_t names = 0;
  for (const std::string& name : model.feature_names()) names += 4 + name.size();
  const std::size_t precision_at = kTrialCountAt + 8 + names;
  const std::size_t trials_at = precision_at + 8 * 3 + 8 * 2;
  const std::size_t counts_at = trials_at + 8 * 2 * 3;

  auto patched = [&](std::size_t at, double value) {
    std::string copy = bytes;
    put_le(copy, at, bits_of(value), 8);
    reseal(copy);
    return copy;
  };
  ASSERT_EQ(error_of(patched(counts_at, model.successes()(0))), "no error");  // offsets right
  expect_rejected(patched(counts_at + 8, -1.0), "invalid model");
  expect_rejected(patched(trials_at + 8, std::nan("")), "invalid model");
  expect_rejected(patched(precision_at, -0.5), "invalid model");
  expect_rejected(patched(precision_at + 3 * 8, 0.0), "invalid model");  // alpha0 = 0
}

TEST(ModelFile, HugeCountsFailWithoutAllocating) {
  const std::string bytes = serialize_model(beta_model(3).engine(), ModelKind::kBeta, {});
  for (const std::uint64_t n : {std::uint64_t{1} << 60, std::uint64_t{1} << 33, std::uint64_t{4}}) {
    std::string copy = bytes;
    put_le(copy, kTrialCountAt, n, 8);
    reseal(copy);
    expect_rejected(copy, "malformed model file");
  }
  std::string copy = bytes;
  put_le(copy, kPayloadAt + 4, ~std::uint64_t{0}, 8);  // d
  reseal(copy);
  expect_rejected(copy, "malformed model file");
}

TEST(ModelFile, KindsAreChecked) {
  const std::string dir = testing::temp_dir("model");
  save_model(dir + "/dir.sbm", dirichlet_model());
  try {
    load_beta_model(dir + "/dir.sbm");
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("not a beta"), std::string::npos) << e.what();
  }
  std::string bytes = serialize_model(beta_model(3).engine(), ModelKind::kBeta, {});
  put_le(bytes, kPayloadAt, 9, 4);
  reseal(bytes);
  expect_rejected(bytes, "unknown model kind 9");
  EXPECT_THROW(serialize_model(dirichlet_model(), ModelKind::kBeta, {}), std::invalid_argument);
}

// tests/data/model_v1.sbm was written by the version 1 code (commit "Model file: a version 1
// file kept for tests"), by
//   smoothbeta fit --data tests/data/cli_train.csv --precision 2.5,0 --alpha0 1.5
//     --model tests/data/model_v1.sbm  (one line)
// It must still load, with the contents rebuilt here from the CSV, and no standardisation.
TEST(ModelFile, VersionOneFilesStillLoad) {
  const std::string path = std::string(SMOOTHBETA_TEST_DATA) + "/model_v1.sbm";
  const std::string bytes = read_file(path);
  ASSERT_EQ(bytes[kVersionAt], 1);
  const LoadedModel loaded = load_model(path);
  EXPECT_EQ(loaded.format_version, 1u);
  EXPECT_EQ(loaded.kind, ModelKind::kBeta);
  EXPECT_TRUE(loaded.metadata.standardization.empty());
  const CsvTable table = read_csv(std::string(SMOOTHBETA_TEST_DATA) + "/cli_train.csv");
  VectorXd w(2);
  w << 2.5, 0.0;
  SmoothedBeta want(table.values.leftCols(2), table.values.col(2), table.values.col(3), w, 1.5,
                    1.0);
  want.set_feature_names({"u", "v"});
  expect_same(want.engine(), loaded.engine);
  EXPECT_FALSE(loaded.metadata.learned);
  EXPECT_EQ(loaded.metadata.loss_name, "least-squares");
  EXPECT_NEAR(loaded.metadata.loss, loo_loss(want, w, Loss::kLeastSquares, false).value, 1e-12);
  // Saved again, it is a file of the current version with the same contents.
  const LoadedModel again =
      deserialize_model(serialize_model(loaded.engine, loaded.kind, loaded.metadata), "again");
  EXPECT_EQ(again.format_version, kModelFormatVersion);
  expect_same(loaded.engine, again.engine);
}

// tests/data/model_v2.sbm was written by the version 2 code (tests/data/make_model_v2.py, which
// holds the numbers rebuilt here): a Dirichlet model with a standardisation. It loads with a
// count weight of 1 and no word on how its prior was chosen.
TEST(ModelFile, VersionTwoFilesStillLoad) {
  const std::string path = std::string(SMOOTHBETA_TEST_DATA) + "/model_v2.sbm";
  ASSERT_EQ(read_file(path)[kVersionAt], 2);
  const LoadedModel loaded = load_model(path);
  EXPECT_EQ(loaded.format_version, 2u);
  EXPECT_EQ(loaded.kind, ModelKind::kDirichlet);
  RowMatrix x(5, 2), counts(5, 3);
  x << 0.5, -1.0, 1.5, 0.25, -0.75, 2.0, 0.0, 0.0, 2.5, -0.5;
  counts << 1, 0, 0, 0, 2, 1, 0, 0, 1, 1.5, 0.5, 0, 0, 1, 0;
  VectorXd prior(3);
  prior << 0.5, 1.0, 2.0;
  SmoothedDirichlet want(x, counts, Eigen::Vector2d(0.8, 1.25), prior);
  want.set_feature_names({"u", "v"});
  expect_same(want, loaded.engine);
  EXPECT_EQ(loaded.metadata.loss, 0.375);
  EXPECT_EQ(loaded.metadata.loss_name, "pseudo-likelihood");
  EXPECT_TRUE(loaded.metadata.learned);
  EXPECT_EQ(loaded.metadata.prior, "");
  ASSERT_FALSE(loaded.metadata.standardization.empty());
  EXPECT_EQ(loaded.metadata.standardization.mean(1), -2.0);
  EXPECT_EQ(loaded.metadata.standardization.sd(1), 0.0);
}

TEST(ModelFile, CountWeightAndPriorModeRoundTrip) {
  SmoothedBeta model = beta_model(20);
  model.set_prior(0.25, 3.5, 0.4375);
  ModelMetadata meta = metadata();
  meta.prior = "learned";
  const LoadedModel back =
      deserialize_model(serialize_model(model.engine(), ModelKind::kBeta, meta), "weighted");
  expect_same(model.engine(), back.engine);
  EXPECT_EQ(back.metadata.prior, "learned");
  // A weight that is not a count weight is refused, naming the problem.
  std::string bytes = serialize_model(model.engine(), ModelKind::kBeta, meta);
  // Before the crc, the adaptive prior's flag and the prior's text.
  const std::size_t at = bytes.size() - 4 - 1 - (4 + 7) - 8;
  double stored = 0.0;  // the file is little-endian, as this machine
  std::memcpy(&stored, bytes.data() + at, 8);
  ASSERT_EQ(stored, 0.4375);
  std::string flag = bytes;
  put_le(bytes, at, bits_of(-1.0), 8);
  reseal(bytes);
  expect_rejected(bytes, "count weight");
  put_le(flag, flag.size() - 5, 2, 1);  // the adaptive prior's flag
  reseal(flag);
  expect_rejected(flag, "the adaptive prior's flag is 2");
}

Standardization standardization_of(Index d, unsigned seed) {
  Standardization s;
  s.mean = testing::random_matrix(d, 1, seed, -3.0, 3.0).col(0);
  s.sd = testing::random_matrix(d, 1, seed + 1, 0.0, 2.0).col(0);
  s.sd(d - 1) = 0.0;  // a constant feature: only centred
  return s;
}

TEST(ModelFile, StandardisationRoundTripsExactly) {
  const SmoothedBeta model = beta_model(12);
  ModelMetadata meta = metadata();
  meta.standardization = standardization_of(3, 41);
  const std::string path = testing::temp_dir("model") + "/scaled.sbm";
  save_model(path, model, meta);
  ModelMetadata loaded;
  const SmoothedBeta back = load_beta_model(path, &loaded);
  expect_same(model.engine(), back.engine());
  ASSERT_FALSE(loaded.standardization.empty());
  expect_bitwise_equal(loaded.standardization.mean.transpose(), meta.standardization.mean.transpose());
  expect_bitwise_equal(loaded.standardization.sd.transpose(), meta.standardization.sd.transpose());
  EXPECT_EQ(load_model(path).format_version, kModelFormatVersion);
  // Without one, the file says so.
  save_model(path, model, metadata());
  EXPECT_TRUE(load_model(path).metadata.standardization.empty());
  // The sizes must match the model's features.
  meta.standardization = standardization_of(2, 43);
  EXPECT_THROW(serialize_model(model.engine(), ModelKind::kBeta, meta), std::invalid_argument);
}

TEST(ModelFile, DamagedStandardisationIsRejected) {
  const SmoothedBeta model = beta_model(4);
  ModelMetadata meta = metadata();
  meta.standardization = standardization_of(3, 51);
  const std::string bytes = serialize_model(model.engine(), ModelKind::kBeta, meta);
  // Version 3's count weight, the prior's empty text and the adaptive flag come after it.
  const std::size_t tail = 8 + 4 + 1;
  // Every truncation, and a flipped bit anywhere in the new fields.
  for (std::size_t size = bytes.size() - 4 - tail - 8 * 6 - 1; size < bytes.size(); ++size)
    expect_rejected(bytes.substr(0, size), "truncated");
  const std::size_t flag_at = bytes.size() - 4 - tail - 8 * 6 - 1;
  for (std::size_t bit = 8 * flag_at; bit < 8 * (bytes.size() - 4); bit += 7) {
    std::string copy = bytes;
    copy[bit / 8] = static_cast<char>(copy[bit / 8] ^ (1 << (bit % 8)));
    expect_rejected(copy, "checksum mismatch");
  }
  // Resealed by hand: a flag that is neither 0 nor 1, a negative sd, a NaN mean; a flag of 1
  // with no values after it; a version 1 file with the new fields appended.
  auto patched = [&](std::size_t at, std::uint64_t value, int size) {
    std::string copy = bytes;
    put_le(copy, at, value, size);
    reseal(copy);
    return copy;
  };
  expect_rejected(patched(flag_at, 2, 1), "the standardisation flag is 2");
  expect_rejected(patched(flag_at + 1 + 8 * 3, bits_of(-1.0), 8), "bad standard deviation");
  expect_rejected(patched(flag_at + 1, bits_of(std::nan("")), 8), "non-finite mean");
  std::string cut = bytes.substr(0, flag_at + 1) + bytes.substr(bytes.size() - 4);
  put_le(cut, 12, cut.size() - 24, 8);
  reseal(cut);
  expect_rejected(cut, "the standardisation's means would be larger than the file");
  std::string old = patched(kVersionAt, 1, 4);
  expect_rejected(old, "unused bytes in the payload");
}

// An adaptive prior whose regression is trusted near two reference rows (format version 4),
// written out by hand so that its bytes are known.
AdaptivePrior trusted_near_two_rows() {
  AdaptivePrior a;
  a.strength = 2.5;
  a.mean.features = {1};
  a.mean.center = VectorXd::Constant(1, 0.25);
  a.mean.scale = VectorXd::Constant(1, 2.0);
  a.mean.coefficients = RowMatrix::Constant(1, 2, 0.75);
  a.mean.lambda = 0.5;
  a.mean.base = (VectorXd(2) << 0.25, 0.75).finished();
  a.mean.reference = (RowMatrix(2, 1) << -1.0, 1.5).finished();
  a.mean.reach = 0.125;
  return a;
}

TEST(ModelFile, VersionThreeAdaptivePriorsAreTrustedEverywhere) {
  SmoothedBeta model = beta_model(6);
  model.set_adaptive_prior(trusted_near_two_rows());
  const std::string bytes = serialize_model(model.engine(), ModelKind::kBeta, {});
  const LoadedModel same = deserialize_model(bytes, "v4.sbm");
  EXPECT_TRUE(*same.engine.adaptive_prior() == *model.adaptive_prior());
  // Version 4 appended r (8 bytes), the reach (8), 2 base rates and 2 x 1 reference values
  // (32) to the prior; a version 3 file ends with its penalty.
  std::string old = bytes.substr(0, bytes.size() - 4 - 48) + bytes.substr(bytes.size() - 4);
  put_le(old, kVersionAt, 3, 4);
  put_le(old, kVersionAt + 4, old.size() - 24, 8);
  reseal(old);
  const LoadedModel back = deserialize_model(old, "v3.sbm");
  EXPECT_EQ(back.format_version, 3u);
  ASSERT_NE(back.engine.adaptive_prior(), nullptr);
  const PriorMean& m = back.engine.adaptive_prior()->mean;
  EXPECT_EQ(m.reference.rows(), 0);
  EXPECT_EQ(m.coefficients, model.adaptive_prior()->mean.coefficients);
  // Trusted everywhere: the plain logistic regression, far from both rows too.
  const RowMatrix far = (RowMatrix(1, 3) << 0.0, 40.0, 0.0).finished();
  const double eta = 0.75 + 0.75 * (40.0 - 0.25) / 2.0;
  EXPECT_NEAR(m.mean(far)(0, 0), 1.0 / (1.0 + std::exp(-eta)), 1e-15);
  // The version 4 prior says the base rate there.
  EXPECT_NEAR(model.adaptive_prior()->mean.mean(far)(0, 0), 0.25, 1e-15);
  // A damaged tail names what is wrong: a reach of 0, and reference rows past the file's end.
  std::string zero = bytes;
  put_le(zero, bytes.size() - 4 - 40, bits_of(0.0), 8);
  reseal(zero);
  expect_rejected(zero, "reach");
  std::string many = bytes;
  put_le(many, bytes.size() - 4 - 48, 1000, 8);
  reseal(many);
  expect_rejected(many, "reference rows (1000) does not fit in the file");
}

TEST(ModelFile, MissingFileAndFailedSave) {
  const std::string dir = testing::temp_dir("model");
  EXPECT_THROW(load_model(dir + "/missing.sbm"), FileError);
  EXPECT_THROW(save_model(dir + "/no/such/dir/m.sbm", beta_model(2)), FileError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/no"));
}

}  // namespace
}  // namespace smoothbeta
