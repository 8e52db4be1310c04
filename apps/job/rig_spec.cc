#include "job/rig_spec.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "derrick/model/hoist_plant.h"
#include "derrick/number_format.h"
#include "derrick/sim/rk4_stability.h"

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

double ReadHookPosition(const JobTable& t, std::string_view key) {
  const double x = t.Quantity(key, "m", 0.0);
  if (!(std::abs(x) <= 300.0)) {
    t.Fail(key, "is " + FormatNumber(x, 6) + " m; expected a hook position within 300 m (1000 ft) of the reference: "
                "the hook travels inside the derrick");
  }
  return x;
}

double ReadPipeCount(const JobTable& t, std::string_view key, double value, const model::RigParams& params) {
  if (value != std::floor(value)) {
    std::ostringstream os;
    os << "expected a whole number of drill pipes, got " << value;
    t.Fail(key, os.str());
  }
  const double most = MaxHoldablePipes(params);
  if (most < 0.0) {
    std::ostringstream os;
    os << "the " << params.name << " rig's drawworks cannot hold even the empty hook at rest (drawworks_torque_max = "
       << params.drawworks_torque_max << " N.m)";
    t.Fail(key, os.str());
  }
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
  // A rule between parameters (r_pipe_in < r_pipe_out, mu_coulomb_bit < mu_static_bit, ...) is
  // blamed on the override whose preset value would satisfy it, else on [rig].
  const auto broken_rule = [](const model::RigParams& p) -> std::optional<std::string> {
    try {
      model::ValidateRigParams(p, "");
      return std::nullopt;
    } catch (const InputError& e) {
      return e.what();
    }
  };
  if (const auto rule = broken_rule(spec.params)) {
    const auto blame = OverrideToBlame(root, spec.params, [&](const model::RigParams& p) { return !broken_rule(p); });
    if (blame) blame->first.Fail(blame->second, *rule);
    rig->Fail({}, *rule);
  }
  // After the overrides: the drawworks' torque and the pipe mass set how many the rig can hold. An
  // override that makes the rig unable to hold them (m_top = 1e30) is blamed, not [rig.pipes].
  if (spec.pipes == std::floor(spec.pipes) && !(spec.pipes <= MaxHoldablePipes(spec.params))) {
    const auto blame = OverrideToBlame(root, spec.params, [&](const model::RigParams& p) { return spec.pipes <= MaxHoldablePipes(p); });
    if (blame) {
      const double most = MaxHoldablePipes(spec.params);
      blame->first.Fail(blame->second, "leaves the " + spec.params.name + " rig's drawworks unable to hold " +
                                           (most < 0.0 ? std::string("even the empty hook")
                                                       : FormatNumber(spec.pipes, 6) + " pipes (at most " + FormatNumber(most, 6) + ")") +
                                           " at rest with drawworks_torque_max = " +
                                           FormatNumber(spec.params.drawworks_torque_max, 6) +
                                           " N.m; the preset's value holds them");
    }
  }
  ReadPipeCount(*rig, "pipes", spec.pipes, spec.params);
  return spec;
}

namespace {

// The poles of (3.1), s² + 2ζωn·s + ωn²: the faster one, and the largest stable RK4 step of both.
struct ActuatorPoles {
  std::complex<double> fast;
  double largest_step;
};

ActuatorPoles PolesOf(double wn, double zeta, double dt) {
  // ζ ≥ 1: real poles −ωn·ζ·(1 ± √(1 − 1/ζ²)), written so that ζ = 1e300 does not overflow ζ²;
  // the slower one as ωn²/fast (the product of the roots), free of the cancellation.
  const std::complex<double> fast =
      zeta >= 1.0 ? std::complex<double>(-wn * zeta * (1.0 + std::sqrt(1.0 - 1.0 / (zeta * zeta))), 0.0)
                  : wn * std::complex<double>(-zeta, -std::sqrt(1.0 - zeta * zeta));
  return {fast, std::min(sim::Rk4LargestStableStep(fast, dt), sim::Rk4LargestStableStep(wn * wn / fast, dt))};
}

}  // namespace

std::optional<std::pair<JobTable, std::string>> OverrideToBlame(const JobTable& root, const model::RigParams& params,
                                                                const std::function<bool(const model::RigParams&)>& holds) {
  const auto rig = root.OptionalTable("rig");
  const auto over = rig ? rig->OptionalTable("override") : std::nullopt;
  if (!over) return std::nullopt;
  const model::RigParams preset = model::RigPreset(params.name);
  for (const std::string& key : over->Keys()) {
    for (const model::RigParamEntry& entry : model::RigParamTable()) {
      if (entry.key != key) continue;
      model::RigParams reverted = params;
      reverted.*entry.member = preset.*entry.member;
      if (holds(reverted)) return std::pair{*over, key};
    }
  }
  return std::nullopt;
}

void CheckActuatorStep(const JobTable& root, const model::RigParams& p, double dt, const JobTable& step_table,
                       std::string_view step_key) {
  const ActuatorPoles poles = PolesOf(p.actuator_wn, p.actuator_zeta, dt);
  if (poles.largest_step >= dt) return;
  const std::string message =
      "the actuator (3.1) with actuator_wn = " + FormatNumber(p.actuator_wn, 6) + " rad/s and actuator_zeta = " +
      FormatNumber(p.actuator_zeta, 6) + " has a pole at " + FormatNumber(poles.fast.real(), 6) +
      (poles.fast.imag() != 0.0 ? " ± " + FormatNumber(std::abs(poles.fast.imag()), 6) + "i" : std::string()) +
      " 1/s, which RK4 cannot integrate at dt = " + FormatNumber(dt, 6) + " s (the run would diverge): dt at most " +
      FormatNumber(sim::ShownStepBelow(poles.largest_step), 3) + " s, a slower actuator, or an ideal actuator";
  // Blame what the user wrote: the override of the preset, the damping when the same ωn critically
  // damped would integrate (ζ > 1 moves a pole out by ζ + √(ζ² − 1)), else the step.
  if (const auto rig = root.OptionalTable("rig")) {
    if (const auto over = rig->OptionalTable("override")) {
      const bool damping_to_blame = p.actuator_zeta > 1.0 && PolesOf(p.actuator_wn, 1.0, dt).largest_step >= dt;
      const char* first = damping_to_blame ? "actuator_zeta" : "actuator_wn";
      const char* second = damping_to_blame ? "actuator_wn" : "actuator_zeta";
      if (over->Has(first)) over->Fail(first, message);
      if (over->Has(second)) over->Fail(second, message);
    }
  }
  step_table.Fail(step_key, message);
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
