#include "job/greybox_model_json.h"

#include <cmath>

#include "derrick/identification/rig_plant_greybox_model.h"
#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "derrick/text_excerpt.h"
#include "derrick/units/units.h"
#include "derrick/model/rig_params.h"
#include "job/json_field_reader.h"

namespace derrick::app {
namespace {

namespace id = identification;

nlohmann::json QuantitiesJson(const std::vector<id::GreyBoxQuantity>& list) {
  nlohmann::json a = nlohmann::json::array();
  for (const id::GreyBoxQuantity& q : list) a.push_back({{"name", q.name}, {"unit", q.unit}, {"meaning", q.meaning}});
  return a;
}

std::vector<id::GreyBoxQuantity> QuantitiesOf(const JsonFieldReader& r, const nlohmann::json& source,
                                              const std::string& key) {
  const nlohmann::json& a = r.Field(source, key, "source");
  if (!a.is_array()) r.Fail("source." + key + " must be an array");
  std::vector<id::GreyBoxQuantity> out;
  for (const nlohmann::json& q : a) {
    out.push_back({r.Get<std::string>(q, "name", "source." + key), r.Get<std::string>(q, "unit", "source." + key),
                   q.is_object() ? q.value("meaning", "") : ""});
    if (!units::IsSiUnitString(out.back().unit)) {
      r.Fail("source." + key + ": '" + out.back().name + "' has the unit '" + Excerpt(out.back().unit) +
             "', not an SI unit derrick knows");
    }
  }
  return out;
}

}  // namespace

nlohmann::json TorsionalRigSource(id::BitLaw law, id::BitLawScaling scaling, id::StickModel stick, int elements) {
  return {{"model", "torsional_rig"},
          {"law", id::ToString(law)},
          {"scaling", scaling == id::BitLawScaling::kWob ? "wob" : "constant"},
          {"stick", stick == id::StickModel::kSmooth ? "smooth" : "switch"},
          {"elements", elements}};
}

nlohmann::json RigPlantSource(id::RigPlantKind kind, const std::string& rig_preset, const id::RigPlantOptions& options,
                              const std::vector<std::string>& keys) {
  return {{"model", id::ToString(kind)}, {"rig", rig_preset}, {"pipes", options.pipes}, {"elements", options.elements},
          {"ideal_actuator", options.ideal_actuators}, {"keys", keys}};
}

nlohmann::json ExpressionSource(const id::ExpressionModelSpec& spec) {
  nlohmann::json defs = nlohmann::json::array();
  for (const auto& [name, text] : spec.definitions) defs.push_back({name, text});
  return {{"model", "expression"},
          {"states", QuantitiesJson(spec.states)},
          {"inputs", QuantitiesJson(spec.inputs)},
          {"parameters", QuantitiesJson(spec.parameters)},
          {"outputs", QuantitiesJson(spec.outputs)},
          {"definitions", defs},
          {"derivatives", spec.derivatives},
          {"output_expressions", spec.output_expressions}};
}

std::unique_ptr<id::GreyBoxModel> MakeGreyBoxModel(const nlohmann::json& source) {
  return MakeGreyBoxModel(source, JsonFieldReader("grey-box model source"));
}

std::unique_ptr<id::GreyBoxModel> MakeGreyBoxModel(const nlohmann::json& source, const JsonFieldReader& r) {
  const std::string kind = r.Get<std::string>(source, "model", "source");
  try {
    if (kind == "torsional_rig") {
      const std::string scaling = r.Get<std::string>(source, "scaling", "source");
      const std::string stick = r.Get<std::string>(source, "stick", "source");
      if (scaling != "constant" && scaling != "wob") r.Fail("source.scaling must be \"constant\" or \"wob\"");
      if (stick != "switch" && stick != "smooth") r.Fail("source.stick must be \"switch\" or \"smooth\"");
      return id::MakeTorsionalRigModel(id::ParseBitLaw(r.Get<std::string>(source, "law", "source")),
                                       scaling == "wob" ? id::BitLawScaling::kWob : id::BitLawScaling::kConstant,
                                       stick == "smooth" ? id::StickModel::kSmooth : id::StickModel::kSwitch,
                                       r.Get<int>(source, "elements", "source"));
    }
    if (kind == "hoist" || kind == "torsional" || kind == "drilling") {
      id::RigPlantOptions o;
      o.pipes = r.Get<double>(source, "pipes", "source");
      if (!(o.pipes >= 0.0) || !std::isfinite(o.pipes) || o.pipes != std::floor(o.pipes)) {
        r.Fail("source.pipes must be a whole count >= 0");
      }
      o.elements = source.contains("elements") ? r.Get<int>(source, "elements", "source") : 1;
      o.ideal_actuators = r.Get<bool>(source, "ideal_actuator", "source");
      return id::MakeRigPlantGreyBoxModel(id::ParseRigPlantKind(kind), model::RigPreset(r.Get<std::string>(source, "rig", "source")),
                                          o, r.Get<std::vector<std::string>>(source, "keys", "source"));
    }
    if (kind == "expression") {
      id::ExpressionModelSpec spec;
      spec.states = QuantitiesOf(r, source, "states");
      spec.inputs = QuantitiesOf(r, source, "inputs");
      spec.parameters = QuantitiesOf(r, source, "parameters");
      spec.outputs = QuantitiesOf(r, source, "outputs");
      spec.derivatives = r.Get<std::vector<std::string>>(source, "derivatives", "source");
      spec.output_expressions = r.Get<std::vector<std::string>>(source, "output_expressions", "source");
      for (const auto& d : r.Get<std::vector<std::vector<std::string>>>(source, "definitions", "source")) {
        if (d.size() != 2) r.Fail("source.definitions holds [name, expression] pairs");
        spec.definitions.emplace_back(d[0], d[1]);
      }
      if (spec.derivatives.size() != spec.states.size() || spec.output_expressions.size() != spec.outputs.size()) {
        r.Fail("source: one derivative per state and one expression per output");
      }
      return id::MakeExpressionModel(spec);
    }
  } catch (const id::ExpressionModelError&) {
    throw;
  } catch (const id::ExpressionError& e) {
    r.Fail(std::string("source: ") + e.what());
  } catch (const InputError& e) {
    if (std::string(e.what()).rfind(r.where(), 0) == 0) throw;
    r.Fail(std::string("source: ") + e.what());
  }
  r.Fail("source.model must be \"torsional_rig\", \"hoist\", \"torsional\", \"drilling\" or \"expression\", got \"" +
         kind + "\"");
}

nlohmann::json GreyBoxEntryCopies(const nlohmann::json& source, const id::GreyBoxSignature& signature,
                                  const std::vector<double>& parameters) {
  const std::string kind = source.at("model").get<std::string>();
  nlohmann::json copies = {{"model", kind}};
  if (kind == "torsional_rig") {
    copies["law"] = source.at("law");
    copies["scaling"] = source.at("scaling");
  } else if (kind == "expression") {
    // Keyed by name, as the identify job's tables were written.
    nlohmann::json equations = nlohmann::json::object(), outputs = nlohmann::json::object();
    for (size_t i = 0; i < signature.states.size(); ++i) equations[signature.states[i].name] = source.at("derivatives").at(i);
    for (size_t i = 0; i < signature.outputs.size(); ++i) {
      outputs[signature.outputs[i].name] = source.at("output_expressions").at(i);
    }
    copies["equations"] = equations;
    copies["output_equations"] = outputs;
    if (!source.at("definitions").empty()) {
      nlohmann::json definitions = nlohmann::json::object();
      for (const nlohmann::json& d : source.at("definitions")) definitions[d.at(0).get<std::string>()] = d.at(1);
      copies["definitions"] = definitions;
    }
  } else {
    nlohmann::json override_values = nlohmann::json::object();
    for (size_t i = 0; i < signature.parameters.size() && i < parameters.size(); ++i) {
      override_values[signature.parameters[i].name] = parameters[i];
    }
    copies["rig"] = {{"preset", source.at("rig")}, {"pipes", source.at("pipes")}, {"override", override_values}};
  }
  return copies;
}

bool IsGreyBoxEntry(const nlohmann::json& entry) {
  return entry.is_object() && entry.contains("type") && entry["type"] == "greybox";
}

GreyBoxEntry ReadGreyBoxEntry(const nlohmann::json& j, const std::filesystem::path& file) {
  GreyBoxEntry e;
  e.name = j.value("name", "");
  const JsonFieldReader r(file.string() + ", model '" + e.name + "'");
  e.source = r.Field(j, "source", "the entry");
  try {
    e.model = MakeGreyBoxModel(e.source, r);
  } catch (const id::ExpressionModelError& x) {
    r.Fail(std::string("source: ") + x.what());
  }
  const id::GreyBoxSignature& sig = e.model->signature();
  e.sample_time = r.Get<double>(j, "sample_time_s", "the entry");
  if (!(e.sample_time > 0.0) || !std::isfinite(e.sample_time)) r.Fail("sample_time_s must be a positive time");
  e.substeps = j.contains("substeps") ? r.Get<int>(j, "substeps", "the entry") : 1;
  if (e.substeps < 1 || e.substeps > 1000) r.Fail("substeps must be in 1 ... 1000");
  const nlohmann::json& params = r.Field(j, "parameters", "the entry");
  if (!params.is_array() || params.size() != sig.parameters.size()) {
    r.Fail("parameters must list the model's " + std::to_string(sig.parameters.size()) + " parameters");
  }
  for (size_t i = 0; i < sig.parameters.size(); ++i) {
    const std::string at = "parameters[" + std::to_string(i) + "]";
    if (r.Get<std::string>(params[i], "name", at) != sig.parameters[i].name) {
      r.Fail(at + " must be the parameter '" + sig.parameters[i].name + "'");
    }
    const double v = r.Get<double>(params[i], "value", at);
    if (!std::isfinite(v)) r.Fail(at + ".value must be finite");
    // A hand-edited value outside the parameter's physics (a negative mass) ran with exit 0.
    if (!id::InPhysicalRange(sig.parameters[i].range, v)) {
      r.Fail(at + ".value = " + FormatNumber(v, 6) + " " + sig.parameters[i].unit + " is not physical: expected " +
             id::PhysicalRangeText(sig.parameters[i].range) + " (" + sig.parameters[i].meaning + ")");
    }
    e.parameters.push_back(v);
  }
  const nlohmann::json copies = GreyBoxEntryCopies(e.source, sig, e.parameters);
  for (const auto& [key, copy] : copies.items()) {
    // rig.override repeats the parameters' values, which are what is read (and what a user edits):
    // of "rig" only the rig it names is checked.
    const auto checked = [&key](const nlohmann::json& v) {
      if (key != "rig" || !v.is_object()) return v;
      return nlohmann::json{{"preset", v.value("preset", nlohmann::json())}, {"pipes", v.value("pipes", nlohmann::json())}};
    };
    if (j.contains(key) && checked(j[key]) != checked(copy)) {
      r.Fail("'" + key + "' differs from what its source says (" + Excerpt(checked(copy).dump()) +
             "): derrick builds the model from source and the parameters' values, so edit those, or delete '" + key + "'");
    }
  }
  // The channel lists name the model's inputs and outputs; a list out of step with the source
  // would map a record's columns to the wrong quantities.
  for (const auto& [key, list] : {std::pair<std::string, const std::vector<id::GreyBoxQuantity>*>{"inputs", &sig.inputs},
                                  {"outputs", &sig.outputs}, {"initial_state", &sig.states}}) {
    if (!j.contains(key)) continue;
    const nlohmann::json& a = j[key];
    if (!a.is_array() || a.size() != list->size()) {
      r.Fail(key + " must list the model's " + std::to_string(list->size()) + " " + (key == "initial_state" ? "states" : key));
    }
    for (size_t i = 0; i < list->size(); ++i) {
      const std::string at = key + "[" + std::to_string(i) + "]";
      if (r.Get<std::string>(a[i], "name", at) != (*list)[i].name) r.Fail(at + " must be '" + (*list)[i].name + "', as in source");
      if (a[i].contains("unit") && r.Get<std::string>(a[i], "unit", at) != (*list)[i].unit) {
        r.Fail(at + ".unit must be '" + (*list)[i].unit + "', as in source");
      }
    }
  }
  e.initial_state.assign(sig.states.size(), 0.0);
  if (j.contains("initial_state")) {
    const nlohmann::json& x0 = j["initial_state"];
    for (size_t i = 0; i < sig.states.size(); ++i) {
      e.initial_state[i] = r.Get<double>(x0[i], "value", "initial_state[" + std::to_string(i) + "]");
      if (!std::isfinite(e.initial_state[i])) r.Fail("initial_state[" + std::to_string(i) + "].value must be finite");
    }
  }
  return e;
}

}  // namespace derrick::app
