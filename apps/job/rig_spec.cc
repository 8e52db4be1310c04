#include "job/rig_spec.h"

#include <cmath>
#include <sstream>

#include "derrick/model/hoist_plant.h"

namespace derrick::app {

double MaxHoldablePipes(const model::RigParams& params) {
  auto holds = [&](double pipes) {
    const double torque = model::MakeHoistPlant<double>(params, pipes).StaticMotorTorque(0.0, 0.0);
    return std::isfinite(torque) && std::abs(torque) <= params.drawworks_torque_max;
  };
  if (!holds(0.0)) return -1.0;
  double lo = 0.0, hi = 1.0;
  while (holds(hi) && hi < 1e7) lo = hi, hi *= 2.0;
  if (hi >= 1e7) return hi;
  while (hi - lo > 1.0) {
    const double mid = std::floor(0.5 * (lo + hi));
    (holds(mid) ? lo : hi) = mid;
  }
  return lo;
}

double ReadPipeCount(const JobTable& t, std::string_view key, double value, const model::RigParams& params) {
  if (value != std::floor(value)) {
    std::ostringstream os;
    os << "expected a whole number of drill pipes, got " << value;
    t.Fail(key, os.str());
  }
  const double most = MaxHoldablePipes(params);
  if (value > most) {
    std::ostringstream os;
    os << value << " pipes are more than the " << params.name << " rig's drawworks can hold at rest (at most " << most
       << " with drawworks_torque_max = " << params.drawworks_torque_max << " N.m)";
    t.Fail(key, os.str());
  }
  return value;
}

RigSpec ReadRigSpec(const JobTable& root) {
  RigSpec spec;
  const auto rig = root.OptionalTable("rig");
  if (!rig) return spec;
  spec.params = model::RigPreset(rig->Choice("preset", {"field", "prototype"}, "field"));
  // The laboratory prototype carries no drill pipes; the field rig's default is 100 (1000 m).
  spec.pipes = rig->Positive("pipes", spec.params.name == "prototype" ? 0.0 : 100.0, true);
  spec.convention = rig->Choice("convention", {"thesis", "physical"}, "thesis") == "thesis"
                        ? model::StringConvention::kThesis
                        : model::StringConvention::kPhysical;
  spec.split = rig->Choice("inertia_split", {"equal", "thirds"}, "equal") == "equal" ? model::InertiaSplit::kEqual
                                                                                    : model::InertiaSplit::kThirds;
  if (const auto over = rig->OptionalTable("override")) {
    for (const std::string& key : over->Keys()) {
      const model::RigParamEntry* entry = nullptr;
      for (const auto& e : model::RigParamTable()) {
        if (e.key == key) entry = &e;
      }
      if (!entry) {
        // SetRigParam lists the known keys.
        model::SetRigParam(spec.params, key, 0.0, over->Where(key));
      }
      model::SetRigParam(spec.params, key, over->Quantity(key, entry->unit), over->Where(key));
    }
  }
  model::ValidateRigParams(spec.params, rig->Where());
  // After the overrides: the drawworks' torque and the pipe mass set how many the rig can hold.
  ReadPipeCount(*rig, "pipes", spec.pipes, spec.params);
  return spec;
}

std::string ConventionName(model::StringConvention c) {
  return c == model::StringConvention::kThesis ? "thesis" : "physical";
}

std::string RigHelp() {
  std::ostringstream os;
  os << "[rig]\n"
        "  preset = \"field\" | \"prototype\"   Appendix A parameter set (default field)\n"
        "  pipes = 100 (field), 0 (prototype)  drill pipes on the string / hook\n"
        "  convention = \"thesis\" | \"physical\"  C = G.JP/L as damping and k = 0.473 as stiffness (thesis),\n"
        "                                    or K = G.JP/L and C = 0.473 (physical); see docs/models.md\n"
        "  inertia_split = \"equal\" | \"thirds\"  (3.40)-(3.42) or (3.53)-(3.54)\n"
        "[rig.override]  any of these keys, in SI or as \"value unit\":\n";
  for (const auto& e : model::RigParamTable()) {
    os << "  " << e.key << " [" << e.unit << "]  " << e.meaning << "\n";
  }
  return os.str();
}

}  // namespace derrick::app
