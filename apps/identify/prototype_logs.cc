#include "identify/prototype_logs.h"

#include <cmath>
#include <string>

#include "derrick/control/controller_presets.h"
#include "derrick/control/cpid.h"
#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/rig_params.h"
#include "derrick/sim/excitation.h"
#include "derrick/sim/simulator.h"
#include "derrick/loop/controller_factory.h"
#include "derrick/loop/speed_loop.h"
#include "job/controller_spec.h"
#include "job/rig_spec.h"

namespace derrick::app {
using loop::BasicLoopController;
using loop::GainValues;
using loop::MakeController;

namespace {

// The plant step: the prototype's actuator (300 rad/s) and the sampled CPID need ≤ 1e-4 s.
constexpr double kDt = 1e-4;
// The multisine's period: five periods in the default 100 s, components on multiples of 0.05 Hz.
constexpr double kPeriod = 20.0;

struct LogLoop {
  const model::HoistPlant<double>* plant;
  loop::SpeedLoop<double, BasicLoopController<double>>* controller;  // null: open loop
  sim::Multisine excitation;
  double holding_torque;
  int64_t log_every;
  std::vector<double> t, torque, speed;
  int64_t samples = 0;
  void Exogenous(int64_t, double, model::HoistInput<double>&) {}
  void Sample(int64_t k, double time, const model::HoistPlant<double>::State& x, model::HoistInput<double>& u) {
    if (controller) {
      const double r = excitation(time);
      const double measured = plant->actuator().Output(x[0], u.motor_command);
      // The rig's reference had no rate signal: the CPID saw ṙ = 0 (10.4.2).
      u.motor_command = controller->Sample(r, x[3], measured, holding_torque, 0.0);
    } else {
      u.motor_command = holding_torque + excitation(time);
    }
    (void)k;
    if (samples++ % log_every != 0) return;
    t.push_back(time);
    torque.push_back(u.motor_command);
    speed.push_back(x[3]);
  }
  void Log(int64_t, double, const model::HoistPlant<double>::State&, const model::HoistInput<double>&) {}
};

}  // namespace

io::Dataset GeneratePrototypeLog(const PrototypeLogSpec& s) {
  if (s.experiment_case != 1 && s.experiment_case != 2) throw InputError("prototype logs: case must be 1 or 2");
  if (!(s.duration > 0) || !(s.log_interval > 0) || !(s.load_mass > 0)) {
    throw InputError("prototype logs: duration, log_interval and load_mass must be > 0");
  }
  RigSpec rig;
  rig.params = model::PrototypeRig();
  rig.params.m_top = s.load_mass;
  rig.pipes = 0;
  const auto plant = model::MakeHoistPlant<double>(rig.params, 0.0);
  const double x0 = -3.0 * 0.3048;  // the hook starts 3 ft up, as the prototype jobs
  const double holding = plant.StaticMotorTorque(x0, 0.0);
  const double control_period = 1e-3;  // the Table 10.3 gains ran at 1 kHz on the rig
  const sim::SimulationClock clock = sim::MakeClock(kDt, s.duration, control_period, control_period, "prototype logs");

  ControllerSpec cpid;
  cpid.type = "cpid";
  cpid.label = "CPID";
  cpid.preset = "prototype";
  const LoopContext context{LoopKind::kVertical, control_period, rig.params.drawworks_torque_max, &rig, 2};
  loop::SpeedLoop<double, BasicLoopController<double>> controller(MakeController(GainValues<double>(cpid), context),
                                                                  control_period);

  LogLoop loop{&plant,
               s.experiment_case == 1 ? &controller : nullptr,
               sim::SchroederMultisine(0.05, 0.5, 10, s.experiment_case == 1 ? s.speed_peak : s.torque_peak, kPeriod),
               holding,
               std::max<int64_t>(1, std::llround(s.log_interval / control_period)),
               {}, {}, {}};
  auto x = plant.RestingState(x0, 0.0);
  model::HoistInput<double> u{holding, 0.0, 0.0};
  sim::Simulate(plant, clock, loop, x, u, 1e6);

  io::Dataset d;
  d.name = "prototype_case" + std::to_string(s.experiment_case);
  d.source = "simulated: derrick's prototype model (10.2-10.3), " + std::to_string(static_cast<int>(s.load_mass)) +
             " kg load, thesis 10.4.2 case " + std::to_string(s.experiment_case) +
             (s.experiment_case == 1 ? " (closed loop, Table 10.3 CPID, multisine speed reference 0.05-0.5 Hz)"
                                     : " (open loop, multisine motor torque 0.05-0.5 Hz)") +
             ", seed " + std::to_string(s.seed);
  d.index_kind = io::IndexKind::kTime;
  d.index_name = "time";
  d.index_unit = "s";
  d.index = loop.t;
  d.sample_time = control_period * static_cast<double>(loop.log_every);
  d.channels.push_back({"motor_torque_reference", "N.m", "N.m",
                        sim::Measure(loop.torque, {0.0, s.torque_resolution, s.seed})});
  d.channels.push_back({"hook_speed", "m/s", "m/s", sim::Measure(loop.speed, {s.speed_noise, s.speed_resolution, s.seed + 1})});
  d.Validate();
  return d;
}

}  // namespace derrick::app
