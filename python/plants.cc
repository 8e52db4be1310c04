#include "plants.h"

#include <array>
#include <cmath>
#include <type_traits>
#include <map>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "derrick/loop/controller_config.h"
#include "job/controller_spec.h"
#include "job/rig_spec.h"
#include "derrick/model/drilling_plant.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/rig_config.h"
#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/rk4.h"
#include "derrick/sim/rk4_stability.h"

namespace derrick::python {
namespace {
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using model::RigConfig;

RigConfig MakeRig(const std::string& preset, double pipes, const std::map<std::string, double>& params) {
  RigConfig rig;
  rig.params = model::RigPreset(preset);
  rig.pipes = pipes;
  for (const auto& [key, value] : params) model::SetRigParam(rig.params, key, value, "Rig(" + key + "=...)");
  model::ValidateRigParams(rig.params, "Rig(preset=\"" + preset + "\")");
  if (!(pipes >= 0)) throw InputError("Rig(pipes=...): expected a number of pipes >= 0");
  // As a job's [rig] pipes: whole, and no more than the drawworks can hold at rest (1e9 was taken).
  if (pipes != std::floor(pipes)) throw InputError("Rig(pipes=...): expected a whole number of drill pipes");
  const double most = app::MaxHoldablePipes(rig.params);
  if (pipes > most) {
    throw InputError("Rig(pipes=...): " + FormatNumber(pipes, 6) + " pipes are more than the " + rig.params.name +
                     " rig's drawworks can hold at rest (at most " + FormatNumber(most, 6) + ")");
  }
  return rig;
}

py::dict ParamsOf(const RigConfig& rig) {
  py::dict d;
  for (const model::RigParamEntry& e : model::RigParamTable()) d[py::str(std::string(e.key))] = rig.params.*e.member;
  return d;
}

template <class State>
State StateFrom(const py::object& x, int n, const char* plant) {
  const Doubles a = py::cast<Doubles>(py::module_::import("numpy").attr("asarray")(x, "float64"));
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error(std::string(plant) + ": the state has " + std::to_string(n) + " entries (state_names), got shape " +
                          py::str(py::module_::import("numpy").attr("shape")(x)).cast<std::string>());
  }
  State s = sim::ZeroState<State>(n);
  for (int i = 0; i < n; ++i) s[i] = a.at(i);
  return s;
}

template <class State>
py::array_t<double> ToArray(const State& s) {
  return py::array_t<double>(static_cast<py::ssize_t>(s.size()), s.data());
}

// A state entry or an input that is NaN or infinite, refused by name: the plant's laws would turn
// it into a NaN state without saying where it came from.
template <class Plant, class... In>
void CheckFinite(const Plant& p, const typename Plant::State& x, const char* plant, const char* method,
                 const std::array<const char*, sizeof...(In)>& input_names, In... in) {
  for (int i = 0; i < p.num_states(); ++i) {
    if (!std::isfinite(x[i])) {
      throw py::value_error(std::string(plant) + "." + method + ": x[" + std::to_string(i) + "] (" + p.StateName(i) +
                            ") is " + FormatNumber(x[i], 6) + "; expected a finite state");
    }
  }
  size_t k = 0;
  auto check = [&](auto v) {
    if constexpr (std::is_floating_point_v<decltype(v)>) {
      if (!std::isfinite(v)) {
        throw py::value_error(std::string(plant) + "." + method + ": " + input_names[k] + " is " + FormatNumber(v, 6) +
                              "; expected a finite input");
      }
    }
    ++k;
  };
  (check(in), ...);
}

// The methods every plant shares, on its own Input type: derivative, step (RK4, input held), signals.
template <class Plant, class... In, class... InputArgs>
void DefinePlantMethods(py::class_<Plant>& c, const char* name, typename Plant::Input (*make)(In...),
                        InputArgs... input_args) {
  const std::array<const char*, sizeof...(In)> input_names{input_args.name...};
  c.def_property_readonly("num_states", &Plant::num_states)
      .def_property_readonly("state_names",
                             [](const Plant& p) {
                               std::vector<std::string> names;
                               for (int i = 0; i < p.num_states(); ++i) names.emplace_back(p.StateName(i));
                               return names;
                             })
      .def_property_readonly("state_units",
                             [](const Plant& p) {
                               std::vector<std::string> units;
                               for (int i = 0; i < p.num_states(); ++i) units.emplace_back(p.StateUnit(i));
                               return units;
                             })
      .def(
          "derivative",
          [make, name, input_names](const Plant& p, const py::object& x, In... in) {
            const auto s = StateFrom<typename Plant::State>(x, p.num_states(), name);
            CheckFinite(p, s, name, "derivative", input_names, in...);
            typename Plant::State xdot = s;
            p.CalcDerivatives(s, make(in...), xdot);
            return ToArray(xdot);
          },
          py::arg("x"), input_args..., "ẋ at state x with the inputs held")
      .def(
          "step",
          [make, name, input_names](const Plant& p, const py::object& x, double dt, int steps, In... in) {
            if (!(dt > 0) || !std::isfinite(dt) || steps < 1) {
              throw py::value_error(std::string(name) + ".step: expected a finite dt > 0 and steps >= 1");
            }
            auto s = StateFrom<typename Plant::State>(x, p.num_states(), name);
            CheckFinite(p, s, name, "step", input_names, in...);
            const typename Plant::State start = s;
            const typename Plant::Input u = make(in...);
            sim::Rk4<Plant> rk4(p.num_states());
            int diverged = -1;
            {
              py::gil_scoped_release release;
              for (int k = 0; k < steps && diverged < 0; ++k) {
                rk4.Step(p, u, dt, s);
                if (!s.allFinite()) diverged = k;
              }
            }
            if (diverged >= 0) {
              // A state RK4 threw to NaN or infinity: name the step, and what the plant's fastest
              // decaying mode at the start allows, where that is the cause.
              const sim::Rk4ModeLimit limit = sim::Rk4LimitOfJacobian(sim::NumericJacobian(p, start, u), dt);
              std::string why = "the inputs drive the plant out of its range";
              if (limit.largest_step < dt) {
                why = "dt is longer than RK4 integrates this plant at x (its fastest mode, " +
                      FormatNumber(limit.mode.real(), 6) + " 1/s, allows at most " +
                      FormatNumber(sim::ShownStepBelow(limit.largest_step), 3) + " s)";
              }
              throw py::value_error(std::string(name) + ".step: the state is not finite after step " +
                                    std::to_string(diverged + 1) + " of " + std::to_string(steps) + " (dt = " +
                                    FormatNumber(dt, 6) + " s): " + why);
            }
            return ToArray(s);
          },
          py::arg("x"), py::arg("dt"), py::arg("steps") = 1, input_args...,
          "the state after `steps` RK4 steps of dt seconds with the inputs held (as derrick's simulations step)")
      .def(
          "signals",
          [make, name, input_names](const Plant& p, const py::object& x, In... in) {
            const auto s = StateFrom<typename Plant::State>(x, p.num_states(), name);
            CheckFinite(p, s, name, "signals", input_names, in...);
            std::vector<double> values(Plant::kSignalNames.size());
            p.EvaluateSignals(s, make(in...), values.data());
            py::dict d;
            for (size_t i = 0; i < values.size(); ++i) {
              d[py::str(std::string(Plant::kSignalNames[i]) + " [" + Plant::kSignalUnits[i] + "]")] = values[i];
            }
            return d;
          },
          py::arg("x"), input_args..., "the plant's logged signals at x, keyed \"name [unit]\"");
}

using Hoist = model::HoistPlant<double>;
using Torsional = model::TorsionalPlant<double>;
using Drilling = model::DrillingPlant<double>;

}  // namespace

void RegisterPlants(py::module_& m) {
  py::class_<RigConfig>(m, "Rig", R"doc(A rig's constants: a preset of parameters.md with overrides (SI).

    rig = derrick.Rig("prototype", pipes=0)            # Appendix A, prototype column
    rig = derrick.Rig("field", pipes=100, rpo=0.065)   # any [rig.override] key, SI
    rig.params                                         # {key: value}, every overridable constant)doc")
      .def(py::init(&MakeRig), py::arg("preset") = "field", py::arg("pipes") = 100.0,
           py::arg("params") = std::map<std::string, double>{},
           "ValueError for an unknown preset or key, or a set of constants that is not physically usable.")
      .def_property_readonly("params", &ParamsOf)
      .def_property_readonly("pipes", [](const RigConfig& r) { return r.pipes; })
      .def_property_readonly("preset", [](const RigConfig& r) { return r.params.name; })
      .def_static("param_units", [] {
        std::map<std::string, std::string> units;
        for (const model::RigParamEntry& e : model::RigParamTable()) units[std::string(e.key)] = std::string(e.unit);
        return units;
      });

  py::class_<Hoist> hoist(m, "HoistPlant", R"doc(The drawworks and hook, (3.1)-(3.19): x = [τA, τ̇A, x, v].

    plant = derrick.HoistPlant(derrick.Rig("prototype", pipes=0))
    x = plant.resting_state(position=-1.0)                  # holding the load
    x = plant.step(x, dt=1e-4, steps=100, motor_command=plant.static_motor_torque(-1.0))

Inputs: motor_command (N.m, positive hoists), wob (N), disturbance (N, positive down), brake_capacity (N.m at the drum).)doc");
  hoist.def(py::init([](const RigConfig& rig, bool ideal_actuator) {
              return model::MakeHoistPlant<double>(rig.params, rig.pipes, ideal_actuator);
            }),
            py::arg("rig"), py::arg("ideal_actuator") = false)
      .def("static_motor_torque", &Hoist::StaticMotorTorque, py::arg("position"), py::arg("wob") = 0.0,
           "motor torque (N.m) that holds the hook still at `position` (m, positive down)")
      .def("resting_state", [](const Hoist& p, double x, double wob) { return ToArray(p.RestingState(x, wob)); },
           py::arg("position"), py::arg("wob") = 0.0, "a state at rest at `position`, the actuator holding the load");
  DefinePlantMethods(
      hoist, "HoistPlant",
      +[](double motor_command, double wob, double disturbance, double brake_capacity) {
        return model::HoistInput<double>{motor_command, wob, disturbance, brake_capacity};
      },
      py::arg("motor_command") = 0.0, py::arg("wob") = 0.0, py::arg("disturbance") = 0.0, py::arg("brake_capacity") = 0.0);

  py::class_<Torsional> torsional(m, "TorsionalPlant", R"doc(Top drive + n-element drill string + bit end, (3.43)-(3.50).

    plant = derrick.TorsionalPlant(derrick.Rig("field", pipes=100), elements=1)   # x = [τA, τ̇A, φr, ωr, ..., φb, ωb]
    x = plant.step(x, dt=1e-5, steps=1000, motor_command=5e3, hook_speed=0.0, rock_stiffness=0.0)

Inputs: motor_command (N.m), hook_speed (m/s, positive down), rock_stiffness (Pa), disturbance (N.m), on_bottom (bool).)doc");
  torsional
      .def(py::init([](const RigConfig& rig, int elements, bool cutting_torque, bool ideal_actuator) {
             // As a job's [plant] sections (2 ... 100001 lumps): 1e7 elements were taken.
             if (elements < 1 || elements > 100000) throw InputError("TorsionalPlant(elements=...): expected 1 ... 100000 elements");
             model::StringOptions o = model::StringOptionsFor(rig, elements + 1);
             model::BitEndOptions b;
             b.cutting_torque = cutting_torque;
             return model::MakeTorsionalPlant<double>(rig.params, o, b, ideal_actuator);
           }),
           py::arg("rig"), py::arg("elements") = 1, py::arg("cutting_torque") = false, py::arg("ideal_actuator") = false);
  DefinePlantMethods(
      torsional, "TorsionalPlant",
      +[](double motor_command, double hook_speed, double rock_stiffness, double disturbance, bool on_bottom) {
        return model::TorsionalInput<double>{motor_command, hook_speed, rock_stiffness, disturbance,
                                             on_bottom ? model::BitContact::kOnBottom : model::BitContact::kOffBottom};
      },
      py::arg("motor_command") = 0.0, py::arg("hook_speed") = 0.0, py::arg("rock_stiffness") = 0.0,
      py::arg("disturbance") = 0.0, py::arg("on_bottom") = true);

  py::class_<Drilling> drilling(m, "DrillingPlant", R"doc(The coupled drilling plant of 3.5: the hoist and the torsional string joined at the bit.

    plant = derrick.DrillingPlant(derrick.Rig("field", pipes=100), elements=1)
    # x = [τA, τ̇A, x, v, τT, τ̇T, φr, ωr, ..., φb, ωb] (plant.state_names)
    x = plant.step(x, dt=1e-5, steps=100, drawworks_command=..., top_drive_command=..., rock_stiffness=...)

Inputs: drawworks_command, top_drive_command (N.m), rock_stiffness (Pa), vertical_disturbance (N),
rotational_disturbance (N.m), on_bottom (bool), brake_capacity (N.m at the drum).)doc");
  drilling
      .def(py::init([](const RigConfig& rig, int elements, bool cutting_torque, bool ideal_actuators) {
             // As a job's [plant] sections (2 ... 100001 lumps): 1e7 elements were taken.
             if (elements < 1 || elements > 100000) throw InputError("DrillingPlant(elements=...): expected 1 ... 100000 elements");
             model::BitEndOptions b;
             b.cutting_torque = cutting_torque;
             return model::MakeDrillingPlant<double>(rig.params, model::StringOptionsFor(rig, elements + 1), b, ideal_actuators);
           }),
           py::arg("rig"), py::arg("elements") = 1, py::arg("cutting_torque") = false, py::arg("ideal_actuators") = false);
  DefinePlantMethods(
      drilling, "DrillingPlant",
      +[](double drawworks_command, double top_drive_command, double rock_stiffness, double vertical_disturbance,
          double rotational_disturbance, bool on_bottom, double brake_capacity) {
        return model::DrillingInput<double>{drawworks_command, top_drive_command, rock_stiffness, vertical_disturbance,
                                            rotational_disturbance,
                                            on_bottom ? model::BitContact::kOnBottom : model::BitContact::kOffBottom,
                                            brake_capacity};
      },
      py::arg("drawworks_command") = 0.0, py::arg("top_drive_command") = 0.0, py::arg("rock_stiffness") = 0.0,
      py::arg("vertical_disturbance") = 0.0, py::arg("rotational_disturbance") = 0.0, py::arg("on_bottom") = true,
      py::arg("brake_capacity") = 0.0);

  py::class_<loop::AnyLoopController>(m, "Controller", R"doc(A speed-loop controller of chapter 5, built as a job's [controller] is.

    c = derrick.Controller("cpid", preset="prototype", loop="vertical", sample_time=1e-3, rig=derrick.Rig("prototype", 0))
    u = c.update(reference=-0.04, measurement=v, actuator_torque=tau)   # N.m, held until the next sample

type: pi | cpid | adrc | lsc | fel1 | fel2 | smc | soft_torque; gains and options by their job-file names
(numbers={"po": -3730}, strings={"anti_windup": "clamp"}). The drawworks' static holding torque (the
job's feedforward) is not part of the controller: add plant.static_motor_torque(x) for the vertical loop.)doc")
      .def(py::init([](const std::string& type, const std::string& preset, const std::string& loop_kind, double sample_time,
                       const RigConfig& rig, double torque_max, const std::map<std::string, double>& numbers,
                       const std::map<std::string, std::string>& strings) {
             if (loop_kind != "vertical" && loop_kind != "rotational") {
               throw InputError("Controller(loop=\"" + loop_kind + "\"): expected \"vertical\" or \"rotational\"");
             }
             if (!(sample_time > 0)) throw InputError("Controller(sample_time=...): expected a sample time > 0 s");
             loop::ControllerConfig config;
             config.type = type;
             config.preset = preset;
             config.kind = loop_kind == "vertical" ? loop::LoopKind::kVertical : loop::LoopKind::kRotational;
             config.torque_max = torque_max;
             config.numbers = numbers;
             config.strings = strings;
             // 0: the rig's actuator limit, as a job's torque_max = 0 means.
             const double limit = torque_max > 0 ? torque_max
                                  : config.kind == loop::LoopKind::kVertical ? rig.params.drawworks_torque_max
                                                                             : rig.params.top_drive_torque_max;
             app::CheckControllerValues(config, [&](const std::string& key, const std::string& message) {
               throw InputError("Controller(" + key + "): " + message);
             });
             loop::AnyLoopController controller =
                 loop::MakeLoopController(config, loop::LoopContext{config.kind, sample_time, limit, &rig, 2});
             // type "none" builds no controller: nothing to update.
             if (!controller) throw InputError("Controller(type=\"none\"): no controller to run");
             return controller;
           }),
           py::arg("type"), py::arg("preset") = "", py::arg("loop") = "vertical", py::arg("sample_time") = 1e-3,
           py::arg("rig") = MakeRig("field", 100.0, {}), py::arg("torque_max") = 0.0, py::arg("numbers") = std::map<std::string, double>{},
           py::arg("strings") = std::map<std::string, std::string>{}, py::keep_alive<1, 6>())
      .def(
          "update",
          [](loop::AnyLoopController& c, double reference, double measurement, double reference_rate, double actuator_torque) {
            return c.Update(control::LoopInput<double>{reference, measurement, reference_rate, actuator_torque});
          },
          py::arg("reference"), py::arg("measurement"), py::arg("reference_rate") = 0.0, py::arg("actuator_torque") = 0.0,
          "one controller sample: the motor torque command (N.m)")
      .def("reset", &loop::AnyLoopController::Reset, "back to the initial internal state");
}

}  // namespace derrick::python
