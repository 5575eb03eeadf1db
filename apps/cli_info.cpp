// smoothbeta info: what a model file holds, as JSON for people and scripts alike.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "smoothbeta/model_file.hpp"

namespace smoothbeta::cli {
namespace {

using Json = nlohmann::ordered_json;  // keys in the order written, the most telling first

Json numbers(const VectorXd& values) {
  Json out = Json::array();
  for (Index i = 0; i < values.size(); ++i) out.push_back(values(i));
  return out;
}

Json describe(const LoadedModel& loaded) {
  const SmoothedDirichlet& engine = loaded.engine;
  const bool beta = loaded.kind == ModelKind::kBeta;
  Json active = Json::array();
  for (const Index k : active_features(engine.precision()))
    active.push_back(engine.feature_names()[static_cast<std::size_t>(k)]);

  Json out;
  out["format_version"] = loaded.format_version;
  out["kind"] = beta ? "beta" : "dirichlet";
  out["features"] = engine.feature_names();
  out["precision"] = numbers(engine.precision());
  out["active_features"] = std::move(active);
  if (beta) {
    out["alpha0"] = engine.prior()(0);
    out["beta0"] = engine.prior()(1);
  } else {
    out["classes"] = engine.classes();
    out["prior"] = numbers(engine.prior());
  }
  out["count_weight"] = engine.count_weight();
  out["trials"] = engine.size();
  const ModelMetadata& meta = loaded.metadata;
  out["prior_mode"] = meta.prior.empty() ? Json(nullptr) : Json(meta.prior);
  // The adaptive prior (format version 3): its strength and the regression of its mean, in the
  // units of the standardised features it reads.
  if (const AdaptivePrior* a = engine.adaptive_prior()) {
    Json features = Json::array();
    for (const Index k : a->mean.features)
      features.push_back(engine.feature_names()[static_cast<std::size_t>(k)]);
    Json rows = Json::array();
    for (Index c = 0; c < a->mean.coefficients.rows(); ++c)
      rows.push_back(numbers(a->mean.coefficients.row(c).transpose()));
    out["adaptive_prior"] = {{"strength", a->strength},           {"features", std::move(features)},
                             {"center", numbers(a->mean.center)}, {"scale", numbers(a->mean.scale)},
                             {"coefficients", std::move(rows)},   {"penalty", a->mean.lambda}};
    // Where the regression is trusted (format version 4); the reference rows only counted.
    const bool everywhere = a->mean.reference.rows() == 0;
    out["adaptive_prior"]["reach"] = everywhere ? Json(nullptr) : Json(a->mean.reach);
    out["adaptive_prior"]["base"] = everywhere ? Json(nullptr) : numbers(a->mean.base);
    out["adaptive_prior"]["reference_rows"] = a->mean.reference.rows();
  } else {
    out["adaptive_prior"] = nullptr;
  }
  out["loss"] = std::isnan(meta.loss) ? Json(nullptr) : Json(meta.loss);
  out["loss_name"] = meta.loss_name.empty() ? Json(nullptr) : Json(meta.loss_name);
  out["learned"] = meta.learned;
  // Whether new data must be scaled before it reaches the model (format version 2).
  if (meta.standardization.empty()) {
    out["standardization"] = nullptr;
  } else {
    out["standardization"] = {{"mean", numbers(meta.standardization.mean)},
                              {"sd", numbers(meta.standardization.sd)}};
  }
  return out;
}

}  // namespace

CLI::App* add_info_command(CLI::App& app, InfoArgs& args) {
  CLI::App* cmd = app.add_subcommand("info", "Print what a model file holds, as JSON");
  cmd->footer(
      "Keys: format_version, kind, features, precision, active_features, alpha0 and beta0 "
      "(prior for a Dirichlet model), trials (their number), loss (leave-one-out, null if "
      "unknown), loss_name, learned, standardization (null if the file carries none, else the "
      "mean and sd of every feature: new data x reach the model as (x - mean) / sd).");
  cmd->add_option("--model", args.model, "model file written by fit")->required()->type_name("SBM");
  return cmd;
}

void run_info(const InfoArgs& args) {
  const Json json = describe(load_model(args.model));
  // nlohmann writes doubles in their shortest round-trip form. Feature names come from a CSV
  // header and may not be valid UTF-8: replace bad bytes rather than fail on them.
  std::cout << json.dump(2, ' ', false, Json::error_handler_t::replace) << "\n";
}

}  // namespace smoothbeta::cli
