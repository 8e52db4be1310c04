#include "job/sampled_speed_model.h"

#include <variant>

#include "derrick/identification/model_stepper.h"
#include "derrick/input_error.h"
#include "job/model_json.h"

namespace derrick::app {

bool IsOeModel(const std::filesystem::path& path, const std::string& name) {
  return std::holds_alternative<identification::OeModel>(ReadIdentifiedModel(path, name).model);
}

SampledSpeedModel ReadSampledSpeedModel(const std::filesystem::path& path, const std::string& name) {
  const auto entry = std::make_shared<const IdentifiedModelEntry>(ReadIdentifiedModel(path, name));
  const std::string where = path.string() + ", model '" + name + "'";
  if (std::holds_alternative<identification::OeModel>(entry->model)) {
    throw InputError(where + ": an OE model is the loop's plant in its continuous form, not sampled");
  }
  if (entry->inputs.size() > 1 || entry->outputs.size() > 1) {
    throw InputError(where + ": the vertical loop needs one input and one output; this model has " +
                     std::to_string(entry->inputs.size()) + " and " + std::to_string(entry->outputs.size()));
  }
  if (entry->input.unit != "N.m" || entry->output.unit != "m/s") {
    throw InputError(where + ": the vertical loop needs a model from a drawworks torque (N.m) to the hook speed (m/s); this one maps " +
                     entry->input.name + " [" + entry->input.unit + "] to " + entry->output.name + " [" + entry->output.unit + "]");
  }
  const std::string why = std::visit(
      [](const auto& m) -> std::string {
        if constexpr (std::is_same_v<std::decay_t<decltype(m)>, identification::OeModel>) {
          return "";
        } else {
          return identification::WhyNotSampledPlant(m);
        }
      },
      entry->model);
  if (!why.empty()) throw InputError(where + ": cannot be the loop's plant: " + why);

  SampledSpeedModel s;
  s.sample_time = SampleTimeOf(entry->model);
  auto starter = [entry]<typename T>() {
    return std::visit(
        [](const auto& m) -> std::unique_ptr<model::SampledModel<T>> {
          if constexpr (std::is_same_v<std::decay_t<decltype(m)>, identification::OeModel>) {
            return nullptr;  // refused above
          } else {
            return identification::StartSampled<T>(m);
          }
        },
        entry->model);
  };
  s.start = [starter] { return starter.template operator()<double>(); };
  s.start_jet = [starter] { return starter.template operator()<solvers::TuningJet>(); };
  return s;
}

}  // namespace derrick::app
