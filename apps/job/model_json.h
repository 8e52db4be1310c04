#pragma once

// The models.json format of `derrick identify`, written by the identify job and read back by
// `derrick simulate` ([plant] type = "identified") and by the loop-shaping controller (plant =
// "file"): one entry per fitted model, with its structure, its parameters, its sample time and the
// names and SI units of the channels it maps.
//
//   { "derrick_models": [ { "name": "oe22", "type": "oe", "sample_time_s": 0.02,
//                           "input": {"name": "torque", "unit": "N.m"}, "output": {...},
//                           "discrete": {"nb", "nf", "nk", "b", "f", "offset"}, "continuous": {...} },
//                         { "type": "hw", "input_nonlinearity": {...}, "linear": {...},
//                           "output_nonlinearity": {...} },
//                         { "type": "wh", "first_linear", "nonlinearity", "second_linear" },
//                         { "type": "narx", "orders": {"ny", "nu", "nk"},
//                           "terms": [ {"term": "y(t-1)*u(t-1)", "regressors": [0, 2], "coefficient"} ] },
//                         { "type": "narx", "inputs": [...], "outputs": [...],
//                           "orders": {"ny", "nu", "nk", "outputs", "inputs", "output_lags", "input_lags", "input_delays"},
//                           "terms": [ {"term": "y2(t-1)*u1(t-1)", "regressors", "coefficient", "output": 0} ] },
//                         { "type": "nlss", "states", "inputs": [...], "outputs": [...], "A", "B", "C", "D",
//                           "E", "F", "state_terms", "output_terms", "normalisation" } ] }

#include <filesystem>
#include <string>
#include <variant>

#include <nlohmann/json.hpp>

#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/narx_model.h"
#include "derrick/identification/nonlinear_state_space.h"
#include "derrick/identification/oe_model.h"
#include "derrick/identification/wiener_hammerstein.h"
#include "derrick/input_error.h"

namespace derrick::app {

using IdentifiedModel = std::variant<identification::OeModel, identification::HammersteinWienerModel,
                                     identification::WienerHammersteinModel, identification::NarxModel,
                                     identification::NonlinearStateSpaceModel>;

/// A channel a model maps: its name in the data and its SI unit.
struct ModelChannel {
  std::string name, unit;
};

struct IdentifiedModelEntry {
  std::string name;
  IdentifiedModel model;
  ModelChannel input, output;  ///< the first of inputs and outputs
  /// Every channel of a multi-channel (nlss or narx) model; empty or one entry for the others.
  std::vector<ModelChannel> inputs, outputs;
};

/// The entry's JSON (without the continuous form, which the identify job adds for OE models).
nlohmann::json ModelEntryJson(const IdentifiedModelEntry& entry);

/// The JSON object of model `name` in the models.json at `path`. InputError naming the file when it
/// cannot be read, is not a derrick models file, or has no such model (the message lists them).
/// An InputError about the model rather than the file (no model of the name) has key() "model", so
/// a caller can blame its model key instead of its file key (ModelKeyOf); two models of the name
/// are the file's defect.
nlohmann::json FindModelJson(const std::filesystem::path& path, const std::string& name);
/// The [plant] key a model-reading error is about: "model" for a name the file does not hold
/// (FindModelJson's InputError carries that key), else "model_file".
inline const char* ModelKeyOf(const InputError& e) { return e.key() == "model" ? "model" : "model_file"; }

/// Model `name` of the file, rebuilt and validated; InputError for a malformed entry.
IdentifiedModelEntry ReadIdentifiedModel(const std::filesystem::path& path, const std::string& name);

/// ŷ of any identified model for the input u, from rest.
std::vector<double> SimulateIdentified(const IdentifiedModel& model, const std::vector<double>& u,
                                       const std::vector<double>& initial_state = {});

/// Every output of any identified model (y[j][t]) for one signal per input (u[i][t]), from rest: the
/// multi-channel form of SimulateIdentified (a MIMO NARX or nlss; the others one of each). NaN after
/// a nonlinear state-space model diverges. InputError when the input count is not the model's.
std::vector<std::vector<double>> SimulateIdentifiedChannels(const IdentifiedModel& model,
                                                            const std::vector<std::vector<double>>& u);

/// The model's sample time in s.
double SampleTimeOf(const IdentifiedModel& model);

/// The continuous transfer function of an OE entry (its "continuous" form, written by identify
/// unless continuous = "none"), highest power first.
struct ContinuousTransferFunction {
  std::vector<double> numerator, denominator;
  std::string method;  ///< "zoh" or "tustin": how identify converted the discrete model
  ModelChannel input, output;
};

/// Model `name` of the file as the plant of the vertical loop: an OE model from a torque (N.m) to a
/// speed (m/s), with a continuous form that model::LinearSpeedPlant takes (strictly proper) and no dead time. InputError naming the file and the model
/// otherwise (a HW or WH model, another unit, a conversion identify could not make). With
/// `rotational`, the top drive's: from a torque (N.m) to a rotary speed (rad/s). With
/// `design_only` (a loop-shaping controller's design plant, not a simulated one) a dead time and a
/// biproper model are allowed: the design shapes the rational part, as it did before.
ContinuousTransferFunction ReadSpeedModel(const std::filesystem::path& path, const std::string& name, bool rotational = false,
                                          bool design_only = false);

}  // namespace derrick::app
