#pragma once

// A grey-box model in models.json: what `derrick identify` writes for a fitted grey-box model and
// `derrick simulate` reads back to run it as a plant. Beside the fitted parameters the entry holds
// the model's source, everything needed to rebuild the same model without the identify job:
//
//   { "name": "stribeck", "type": "greybox",
//     "source": { "model": "torsional_rig", "law": "stribeck", "scaling": "constant", "stick": "switch", "elements": 1 }
//            or { "model": "hoist" | "torsional" | "drilling", "rig": "prototype", "pipes": 0, "elements": 1,
//                 "ideal_actuator": false, "keys": ["m_top"] }
//            or { "model": "expression", "states": [{"name", "unit"}], "inputs": [...], "parameters": [...],
//                 "outputs": [...], "definitions": [["name", "text"]], "derivatives": ["text"], "output_expressions": [...] },
//     "parameters": [ {"name", "unit", "value", "free", "standard_deviation", "interval95", ...} ],
//     "sample_time_s": 0.001, "substeps": 1,
//     "initial_state": [ {"name", "unit", "value"} ],      (the first estimation record's)
//     "inputs": [ {"name", "unit", "channel"} ], "outputs": [ {"name", "unit", "channel"} ] }
//
// Arrays, not objects, keep the declared order (JSON objects here are sorted by key).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/identification/expression_model.h"
#include "derrick/identification/greybox_model.h"
#include "derrick/identification/rig_plant_greybox_model.h"
#include "derrick/identification/torsional_rig_model.h"
#include "job/json_field_reader.h"

namespace derrick::app {

nlohmann::json TorsionalRigSource(identification::BitLaw law, identification::BitLawScaling scaling,
                                  identification::StickModel stick, int elements);
nlohmann::json RigPlantSource(identification::RigPlantKind kind, const std::string& rig_preset,
                              const identification::RigPlantOptions& options, const std::vector<std::string>& keys);
nlohmann::json ExpressionSource(const identification::ExpressionModelSpec& spec);

/// The model a source describes. InputError for a malformed source; an expression that does not
/// parse throws ExpressionModelError (the identify job locates it in its own file).
std::unique_ptr<identification::GreyBoxModel> MakeGreyBoxModel(const nlohmann::json& source);
/// The same, with failures located by `reader` (a file and an entry).
std::unique_ptr<identification::GreyBoxModel> MakeGreyBoxModel(const nlohmann::json& source,
                                                               const JsonFieldReader& reader);

/// The entry's readable copies of its source, which derrick writes beside it for a person and never
/// builds from: "model", and per kind "law" and "scaling" (torsional_rig), "rig" {"preset", "pipes",
/// "override": {name: the parameter's value}} (hoist, torsional, drilling), or "equations",
/// "output_equations" and "definitions" {name: text} (expression). `parameters` are the entry's
/// values in the source's parameter order. identify writes these; ReadGreyBoxEntry refuses an entry
/// whose copy was edited, since the edit would not change the model.
nlohmann::json GreyBoxEntryCopies(const nlohmann::json& source, const identification::GreyBoxSignature& signature,
                                  const std::vector<double>& parameters);

/// A grey-box entry of models.json, rebuilt.
struct GreyBoxEntry {
  std::string name;
  nlohmann::json source;
  std::unique_ptr<identification::GreyBoxModel> model;
  std::vector<double> parameters;     ///< per model parameter, SI
  std::vector<double> initial_state;  ///< per state, SI (zeros where the file has none)
  double sample_time = 0;             ///< s, of the data it was fitted on
  int substeps = 1;                   ///< RK4 steps per sample the fit used
};

bool IsGreyBoxEntry(const nlohmann::json& entry);

/// Rebuilds an entry FindModelJson returned; InputError naming `file` for a malformed one.
GreyBoxEntry ReadGreyBoxEntry(const nlohmann::json& entry, const std::filesystem::path& file);

}  // namespace derrick::app
