// The .sbm format (see model_file.hpp for the frame: magic, version, length, payload, crc32).
//
// Payload of format version 1, in order, little-endian:
//   kind        uint32  ModelKind (1 = beta, 2 = Dirichlet; a beta model has M = 2)
//   d, M, n     uint64  features, classes, trials
//   names       d x (uint32 byte length, UTF-8 bytes)
//   precision   d doubles
//   prior       M doubles
//   trials      n*d doubles, row-major
//   counts      n*M doubles, row-major
//   loss        double  (NaN if unknown)
//   loss_name   uint32 byte length, bytes
//   learned     uint8   0 or 1
// Format version 2 appends:
//   scaled      uint8   0: no standardisation; 1: followed by
//   mean, sd    d doubles each (ModelMetadata::standardization)
// Format version 3 appends:
//   weight      double  the count weight (1 in the paper's model)
//   prior       uint32 byte length, bytes (ModelMetadata::prior)
//   adaptive    uint8   0: none; 1: followed by (AdaptivePrior, model.hpp)
//     strength  double
//     q         uint64  the regression's features
//     features  q uint64, increasing
//     center, scale      q doubles each
//     coefficients       (M - 1) x (q + 1) doubles, row-major
//     lambda    double
// Format version 4 appends, to an adaptive prior (where the regression is trusted, prior_mean.hpp):
//     r         uint64  reference rows (0: trusted everywhere); if r > 0:
//     reach     double
//     base      M doubles
//     reference r x q doubles, row-major
// Every value is written byte by byte, never as a memory dump, so files move between machines.
#include "smoothbeta/model_file.hpp"

#include <algorithm>
#include <boost/crc.hpp>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta {
namespace {

constexpr std::string_view kMagic{"SMBETA\r\n", 8};
constexpr std::size_t kVersionOffset = kMagic.size();
constexpr std::size_t kLengthOffset = kVersionOffset + 4;
constexpr std::size_t kPayloadOffset = kLengthOffset + 8;
constexpr std::size_t kCrcSize = 4;
constexpr std::size_t kFrameSize = kPayloadOffset + kCrcSize;  // a file with an empty payload

class Writer {
 public:
  void u8(std::uint8_t value) { bytes_ += static_cast<char>(value); }
  void u32(std::uint32_t value) { unsigned_le(value, 4); }
  void u64(std::uint64_t value) { unsigned_le(value, 8); }
  void f64(double value) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    u64(bits);
  }
  void text(const std::string& value) {
    u32(static_cast<std::uint32_t>(value.size()));
    bytes_ += value;
  }
  template <typename Matrix>
  void doubles(const Matrix& values) {  // row-major order, whatever the storage order
    for (Index i = 0; i < values.rows(); ++i)
      for (Index j = 0; j < values.cols(); ++j) f64(values(i, j));
  }
  std::string& bytes() { return bytes_; }

 private:
  void unsigned_le(std::uint64_t value, int size) {
    for (int b = 0; b < size; ++b) bytes_ += static_cast<char>((value >> (8 * b)) & 0xFFu);
  }
  std::string bytes_;
};

// Reads the payload, checking every size against the bytes that are left before it is used,
// so that a damaged count cannot make it allocate or read beyond the end.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& source) : rest_(bytes), source_(source) {}

  std::uint8_t u8() { return static_cast<std::uint8_t>(take(1)[0]); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(unsigned_le(4)); }
  std::uint64_t u64() { return unsigned_le(8); }
  double f64() {
    const std::uint64_t bits = u64();
    double value = 0.0;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }
  std::string text(const char* what) {
    const std::uint32_t size = u32();
    if (size > rest_.size()) fail(std::string(what) + " is longer than the file");
    return std::string(take(size));
  }
  // rows x cols doubles, after checking that the file holds that many.
  RowMatrix doubles(std::uint64_t rows, std::uint64_t cols, const char* what) {
    if (cols != 0 && rows > rest_.size() / 8 / cols)
      fail(std::string(what) + " would be larger than the file");
    RowMatrix values(static_cast<Index>(rows), static_cast<Index>(cols));
    for (Index i = 0; i < values.rows(); ++i)
      for (Index j = 0; j < values.cols(); ++j) values(i, j) = f64();
    return values;
  }
  // A count of items each at least `min_item_bytes` (> 0) long must fit in what is left.
  std::uint64_t count(const char* what, std::uint64_t min_item_bytes) {
    const std::uint64_t value = u64();
    if (value > rest_.size() / min_item_bytes)
      fail(std::string(what) + " (" + std::to_string(value) + ") does not fit in the file");
    return value;
  }
  std::size_t left() const noexcept { return rest_.size(); }

  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(source_, "malformed model file: " + what);
  }

 private:
  std::string_view take(std::size_t size) {
    if (size > rest_.size()) fail("payload ends early");
    const std::string_view out = rest_.substr(0, size);
    rest_.remove_prefix(size);
    return out;
  }
  std::uint64_t unsigned_le(int size) {
    const std::string_view raw = take(static_cast<std::size_t>(size));
    std::uint64_t value = 0;
    for (int b = size - 1; b >= 0; --b)
      value = (value << 8) | static_cast<unsigned char>(raw[static_cast<std::size_t>(b)]);
    return value;
  }

  std::string_view rest_;
  const std::string& source_;
};

std::uint64_t read_le(std::string_view bytes, std::size_t offset, int size) {
  std::uint64_t value = 0;
  for (int b = size - 1; b >= 0; --b)
    value = (value << 8) | static_cast<unsigned char>(bytes[offset + static_cast<std::size_t>(b)]);
  return value;
}

std::uint32_t crc_of(std::string_view bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

// Checks the frame around the payload and returns the payload. The order matters for the
// message: a foreign file should read "not a model", a cut-off one "truncated", and only a
// file of the right size with wrong bytes "corrupt".
std::string_view check_frame(const std::string& bytes, const std::string& source,
                             std::uint32_t& version_out) {
  const std::string_view all(bytes);
  if (all.empty()) throw FileError(source, "empty file, not a smoothbeta model file");
  const std::size_t head = std::min(all.size(), kMagic.size());
  if (all.substr(0, head) != kMagic.substr(0, head))
    throw FileError(source, "not a smoothbeta model file");
  if (all.size() < kFrameSize)
    throw FileError(source, "truncated (expected at least " + std::to_string(kFrameSize) +
                                " bytes, found " + std::to_string(all.size()) + ")");

  const auto version = static_cast<std::uint32_t>(read_le(all, kVersionOffset, 4));
  const std::uint64_t length = read_le(all, kLengthOffset, 8);
  const std::uint64_t available = all.size() - kFrameSize;
  const bool size_ok = length == available;
  const bool crc_ok =
      size_ok && crc_of(all.substr(kVersionOffset, kPayloadOffset - kVersionOffset + length)) ==
                     read_le(all, kPayloadOffset + length, 4);
  const std::string newer = "written by a newer smoothbeta (format version " +
                            std::to_string(version) + ", this build reads up to " +
                            std::to_string(kModelFormatVersion) + ")";
  // A newer version may frame its payload differently; if the frame does not check out, the
  // file is either from the future or damaged, and the message cannot tell which.
  if (version > kModelFormatVersion)
    throw FileError(source, crc_ok ? newer : newer + ", or corrupt");

  if (length > available)
    throw FileError(source, "truncated (expected " + std::to_string(length + kFrameSize) +
                                " bytes, found " + std::to_string(all.size()) + ")");
  if (length < available)
    throw FileError(source, "trailing garbage: " + std::to_string(available - length) +
                                " bytes after the end of the model");
  if (!crc_ok) throw FileError(source, "checksum mismatch: the file is corrupt");
  if (version == 0) throw FileError(source, "corrupt: format version 0 does not exist");
  version_out = version;
  return all.substr(kPayloadOffset, length);
}

}  // namespace

std::string serialize_model(const SmoothedDirichlet& engine, ModelKind kind,
                            const ModelMetadata& metadata) {
  if (kind != ModelKind::kBeta && kind != ModelKind::kDirichlet)
    throw std::invalid_argument("serialize_model: unknown model kind");
  if (kind == ModelKind::kBeta && engine.classes() != 2)
    throw std::invalid_argument("serialize_model: a beta model has 2 classes, this one has " +
                                std::to_string(engine.classes()));
  Writer payload;
  payload.u32(static_cast<std::uint32_t>(kind));
  payload.u64(static_cast<std::uint64_t>(engine.dims()));
  payload.u64(static_cast<std::uint64_t>(engine.classes()));
  payload.u64(static_cast<std::uint64_t>(engine.size()));
  for (const std::string& name : engine.feature_names()) payload.text(name);
  payload.doubles(engine.precision());
  payload.doubles(engine.prior());
  payload.doubles(engine.trials());
  payload.doubles(engine.counts());
  payload.f64(metadata.loss);
  payload.text(metadata.loss_name);
  payload.u8(metadata.learned ? 1 : 0);
  const Standardization& scaling = metadata.standardization;
  if (!scaling.empty()) scaling.validate(engine.dims());
  payload.u8(scaling.empty() ? 0 : 1);
  if (!scaling.empty()) {
    payload.doubles(scaling.mean);
    payload.doubles(scaling.sd);
  }
  payload.f64(engine.count_weight());
  payload.text(metadata.prior);
  const AdaptivePrior* adaptive = engine.adaptive_prior();
  payload.u8(adaptive != nullptr ? 1 : 0);
  if (adaptive != nullptr) {
    payload.f64(adaptive->strength);
    payload.u64(adaptive->mean.features.size());
    for (const Index k : adaptive->mean.features) payload.u64(static_cast<std::uint64_t>(k));
    payload.doubles(adaptive->mean.center);
    payload.doubles(adaptive->mean.scale);
    payload.doubles(adaptive->mean.coefficients);
    payload.f64(adaptive->mean.lambda);
    const PriorMean& m = adaptive->mean;
    payload.u64(static_cast<std::uint64_t>(m.reference.rows()));
    if (m.reference.rows() > 0) {
      payload.f64(m.reach);
      payload.doubles(m.base);
      payload.doubles(m.reference);
    }
  }

  Writer file;
  file.bytes() = std::string(kMagic);
  file.u32(kModelFormatVersion);
  file.u64(payload.bytes().size());
  file.bytes() += payload.bytes();
  file.u32(crc_of(std::string_view(file.bytes()).substr(kVersionOffset)));
  return std::move(file.bytes());
}

void Standardization::validate(Index dims) const {
  if (mean.size() != dims || sd.size() != dims)
    throw std::invalid_argument("Standardization: " + std::to_string(mean.size()) + " means and " +
                                std::to_string(sd.size()) + " standard deviations for " +
                                std::to_string(dims) + " features");
  for (Index k = 0; k < dims; ++k)
    if (!std::isfinite(mean(k)) || !std::isfinite(sd(k)) || sd(k) < 0.0)
      throw std::invalid_argument("Standardization: feature " + std::to_string(k) +
                                  " has a non-finite mean or a bad standard deviation");
}

LoadedModel deserialize_model(const std::string& bytes, const std::string& source) {
  std::uint32_t version = 0;
  Reader in(check_frame(bytes, source, version), source);

  const std::uint32_t kind_code = in.u32();
  if (kind_code != static_cast<std::uint32_t>(ModelKind::kBeta) &&
      kind_code != static_cast<std::uint32_t>(ModelKind::kDirichlet))
    in.fail("unknown model kind " + std::to_string(kind_code));
  const auto kind = static_cast<ModelKind>(kind_code);
  // Each feature takes at least 4 bytes (its name's length) + 8 (its precision), each class 8.
  const std::uint64_t dims = in.count("the number of features", 12);
  const std::uint64_t classes = in.count("the number of classes", 8);
  const std::uint64_t trials =
      in.count("the number of trials", std::max<std::uint64_t>(1, 8 * (dims + classes)));
  if (kind == ModelKind::kBeta && classes != 2)
    in.fail("a beta model with " + std::to_string(classes) + " classes");

  std::vector<std::string> names;
  names.reserve(dims);
  for (std::uint64_t k = 0; k < dims; ++k) names.push_back(in.text("a feature name"));
  const RowMatrix precision = in.doubles(dims, 1, "the precisions");
  const RowMatrix prior = in.doubles(classes, 1, "the prior");
  RowMatrix x = in.doubles(trials, dims, "the trials");
  RowMatrix counts = in.doubles(trials, classes, "the counts");
  ModelMetadata metadata;
  metadata.loss = in.f64();
  metadata.loss_name = in.text("the loss name");
  const std::uint8_t learned = in.u8();
  if (learned > 1) in.fail("the learned flag is " + std::to_string(learned) + ", not 0 or 1");
  metadata.learned = learned == 1;
  if (version >= 2) {
    const std::uint8_t scaled = in.u8();
    if (scaled > 1) in.fail("the standardisation flag is " + std::to_string(scaled) + ", not 0 or 1");
    if (scaled == 1) {
      metadata.standardization.mean = in.doubles(dims, 1, "the standardisation's means").col(0);
      metadata.standardization.sd = in.doubles(dims, 1, "the standard deviations").col(0);
      try {
        metadata.standardization.validate(static_cast<Index>(dims));
      } catch (const std::invalid_argument& e) {
        in.fail(e.what());
      }
    }
  }
  const double weight = version >= 3 ? in.f64() : 1.0;
  std::optional<AdaptivePrior> adaptive;
  if (version >= 3) {
    metadata.prior = in.text("how the prior was chosen");
    const std::uint8_t flag = in.u8();
    if (flag > 1) in.fail("the adaptive prior's flag is " + std::to_string(flag) + ", not 0 or 1");
    if (flag == 1) {
      AdaptivePrior a;
      a.strength = in.f64();
      // Each feature takes 8 bytes (its index) + 16 (centre, scale) + 8 per free class.
      const std::uint64_t q = in.count("the adaptive prior's features", 24 + 8 * (classes - 1));
      for (std::uint64_t k = 0; k < q; ++k) {
        const std::uint64_t f = in.u64();
        if (f >= dims) in.fail("the adaptive prior reads feature " + std::to_string(f));
        a.mean.features.push_back(static_cast<Index>(f));
      }
      a.mean.center = in.doubles(q, 1, "the adaptive prior's centres").col(0);
      a.mean.scale = in.doubles(q, 1, "the adaptive prior's scales").col(0);
      a.mean.coefficients = in.doubles(classes - 1, q + 1, "the adaptive prior's coefficients");
      a.mean.lambda = in.f64();
      if (version >= 4) {
        const std::uint64_t r =
            in.count("the adaptive prior's reference rows", std::max<std::uint64_t>(1, 8 * q));
        if (r > 0) {
          a.mean.reach = in.f64();
          a.mean.base = in.doubles(classes, 1, "the adaptive prior's base rates").col(0);
          a.mean.reference = in.doubles(r, q, "the adaptive prior's reference");
        }
      }
      adaptive = std::move(a);
    }
  }
  if (in.left() != 0) in.fail(std::to_string(in.left()) + " unused bytes in the payload");

  // The checksum only proves the bytes are as written; the values still go through the
  // model's own validation, so a file made by hand cannot smuggle in NaNs or negative counts.
  try {
    VectorXd w = precision.col(0);
    VectorXd a = prior.col(0);
    SmoothedDirichlet engine = trials == 0 ? SmoothedDirichlet(std::move(w), std::move(a))
                                           : SmoothedDirichlet(std::move(x), std::move(counts),
                                                               std::move(w), std::move(a));
    engine.set_feature_names(std::move(names));
    engine.set_prior(engine.prior(), weight);
    if (adaptive) engine.set_adaptive_prior(std::move(*adaptive));
    return LoadedModel{kind, std::move(engine), std::move(metadata), version};
  } catch (const std::invalid_argument& e) {
    throw FileError(source, std::string("invalid model: ") + e.what());
  }
}

void save_model(const std::string& path, const SmoothedBeta& model, const ModelMetadata& metadata) {
  write_file_atomic(path, serialize_model(model.engine(), ModelKind::kBeta, metadata));
}

void save_model(const std::string& path, const SmoothedDirichlet& model,
                const ModelMetadata& metadata) {
  write_file_atomic(path, serialize_model(model, ModelKind::kDirichlet, metadata));
}

LoadedModel load_model(const std::string& path) { return deserialize_model(read_file(path), path); }

SmoothedBeta load_beta_model(const std::string& path, ModelMetadata* metadata) {
  LoadedModel loaded = load_model(path);
  if (loaded.kind != ModelKind::kBeta)
    throw FileError(path, "holds a Dirichlet model with " +
                              std::to_string(loaded.engine.classes()) +
                              " classes, not a beta (success/failure) model");
  if (metadata != nullptr) *metadata = loaded.metadata;
  return SmoothedBeta(std::move(loaded.engine));
}

}  // namespace smoothbeta
