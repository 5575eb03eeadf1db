// Model files (.sbm): everything needed to predict (feature names, precisions, prior, trials),
// in a versioned binary format with a checksum, written atomically.
//
// Layout, all integers and doubles little-endian:
//   magic    8 bytes  "SMBETA\r\n" (the CR LF catches text-mode transfers)
//   version  uint32   kModelFormatVersion
//   length   uint64   payload length in bytes
//   payload  length bytes (see model_file.cpp)
//   crc32    uint32   CRC-32 of version, length and payload
// A file that is truncated, has a flipped bit, is not a model, or was written by a newer
// version of smoothbeta is rejected with a FileError that says which.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "smoothbeta/model.hpp"

namespace smoothbeta {

// 2: the payload may carry the features' standardisation. 3: the count weight
// (SmoothedDirichlet::count_weight) and the adaptive prior. 4: where the adaptive prior's
// regression is trusted (PriorMean::reference). Older files still load (with no
// standardisation, a weight of 1, an adaptive prior trusted everywhere).
inline constexpr std::uint32_t kModelFormatVersion = 4;

enum class ModelKind : std::uint32_t { kBeta = 1, kDirichlet = 2 };

// How a model's inputs were scaled from raw features (e.g. descriptor-bank responses): feature
// k reaches the model as (raw_k - mean(k)) / sd(k), or raw_k - mean(k) where sd(k) is 0 (the
// rule of vision::FeatureScaler, which converts to and from this form). Saved in the model file
// so that the model applies to new data, a new image, the same way as to its trials.
struct Standardization {
  VectorXd mean;  // one per model feature, finite
  VectorXd sd;    // one per model feature, finite and >= 0

  bool empty() const noexcept { return mean.size() == 0 && sd.size() == 0; }
  // std::invalid_argument unless both have `dims` values, all finite, sd >= 0.
  void validate(Index dims) const;
};

// What is known about how the precisions were chosen, and how the features were scaled.
struct ModelMetadata {
  // Leave-one-out loss at the saved precisions (Eq. 10 / n for least-squares); NaN if unknown.
  double loss = std::numeric_limits<double>::quiet_NaN();
  std::string loss_name;  // "least-squares", "pseudo-likelihood", or empty
  bool learned = false;   // true if the precisions came from the bandwidth search
  // Empty when the file carries none (every version 1 file, and models fitted on features
  // given as they are).
  Standardization standardization;
  // How the prior was chosen: "fixed" (given), "learned" (BandwidthOptions::prior), or empty
  // when unknown (files before version 3).
  std::string prior;
};

struct LoadedModel {
  ModelKind kind;
  SmoothedDirichlet engine;  // a beta model is its two-class engine: SmoothedBeta(engine)
  ModelMetadata metadata;
  std::uint32_t format_version = kModelFormatVersion;  // of the file it was read from
};

// Byte-level form, for files and for tests that corrupt bytes without touching the disk.
std::string serialize_model(const SmoothedDirichlet& engine, ModelKind kind,
                            const ModelMetadata& metadata);
// `source` names the origin in error messages (usually the path).
LoadedModel deserialize_model(const std::string& bytes, const std::string& source);

void save_model(const std::string& path, const SmoothedBeta& model,
                const ModelMetadata& metadata = {});
void save_model(const std::string& path, const SmoothedDirichlet& model,
                const ModelMetadata& metadata = {});
LoadedModel load_model(const std::string& path);
// Loads a file that must hold a beta model (FileError otherwise).
SmoothedBeta load_beta_model(const std::string& path, ModelMetadata* metadata = nullptr);

}  // namespace smoothbeta
