#include "identify/prototype_logs.h"

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "derrick/control/controller_presets.h"
#include "derrick/control/cpid.h"
#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/rig_params.h"
#include "derrick/sim/excitation.h"
#include "derrick/sim/simulator.h"
#include "derrick/loop/closed_loop.h"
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

using Plant = model::HoistPlant<double>;

// The multisine: the CPID's speed reference (case 1), or the motor torque about the holding torque
// when the loop is open (case 2), set at each controller sample and held. In case 2 the drive holds
// the load at the hook's current position (the gravity compensation of (3.19), as the closed loop's
// DrawworksBias does) and the excitation rides on it, so that the open loop seen from the logged
// torque is the integrator the thesis's case-2 models describe: with the holding torque of the
// start only, the load of the cable paid out changed with the position and the hook ran away up the
// tower (the speed grew to 0.3 m/s within 40 s and the record was useless for a linear fit).
struct MultisineDriver {
  sim::Multisine excitation;
  bool closed_loop;
  const Plant& plant;
  double logged_holding;  ///< N·m, the holding torque at the start: the logged torque's level
  double reference = 0.0;
  double logged_torque = 0.0;  ///< N·m, the torque reference of the log
  void Exogenous(double, model::HoistInput<double>&) {}
  void BeforeSample(double t, const Plant::State& x, model::HoistInput<double>& u) {
    reference = excitation(t);
    if (!closed_loop) u.motor_command = plant.StaticMotorTorque(x[2], 0.0) + reference;
    logged_torque = logged_holding + reference;
  }
  double Reference(LoopKind) const { return reference; }
  // The rig's reference had no rate signal: the CPID saw ṙ = 0 (10.4.2).
  std::optional<double> ReferenceRate(LoopKind) const { return 0.0; }
};

// Every log_every-th sample: the torque reference (the CPID's command in case 1, the excitation on
// the start's holding torque in case 2) and the hook speed.
struct PrototypeLogSink : loop::NullSink {
  const MultisineDriver* driver;
  int64_t log_every;
  std::vector<double> t, torque, command, speed;
  int64_t samples = 0;
  void OnSample(double time, const Plant::State& x, const model::HoistInput<double>& u) {
    if (samples++ % log_every != 0) return;
    t.push_back(time);
    torque.push_back(driver->closed_loop ? u.motor_command : driver->logged_torque);
    command.push_back(u.motor_command);
    speed.push_back(x[3]);
  }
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
  using Loop = loop::SpeedLoop<double, BasicLoopController<double>>;
  std::optional<Loop> draw;
  if (s.experiment_case == 1) draw.emplace(MakeController(GainValues<double>(cpid), context), control_period);
  MultisineDriver driver{
      sim::SchroederMultisine(0.05, 0.5, 10, s.experiment_case == 1 ? s.speed_peak : s.torque_peak, kPeriod),
      s.experiment_case == 1, plant, holding};
  PrototypeLogSink log;
  log.driver = &driver;
  log.log_every = std::max<int64_t>(1, std::llround(s.log_interval / control_period));
  loop::ClosedLoop<double, Plant, BasicLoopController<double>, BasicLoopController<double>, MultisineDriver,
                   PrototypeLogSink>
      closed_loop(plant, driver, std::nullopt, std::move(draw), loop::DrawworksBias<double>{nullptr, holding}, log);
  auto x = plant.RestingState(x0, 0.0);
  model::HoistInput<double> u{holding, 0.0, 0.0};
  sim::Simulate(plant, clock, closed_loop, x, u, 1e6);

  io::Dataset d;
  d.name = "prototype_case" + std::to_string(s.experiment_case);
  d.generated = true;
  d.source = "simulated: derrick's prototype model (10.2-10.3), " + std::to_string(static_cast<int>(s.load_mass)) +
             " kg load, thesis 10.4.2 case " + std::to_string(s.experiment_case) +
             (s.experiment_case == 1 ? " (closed loop, Table 10.3 CPID, multisine speed reference 0.05-0.5 Hz)"
                                     : " (open loop, multisine motor torque 0.05-0.5 Hz)") +
             ", seed " + std::to_string(s.seed);
  d.index_kind = io::IndexKind::kTime;
  d.index_name = "time";
  d.index_unit = "s";
  d.index = log.t;
  d.sample_time = control_period * static_cast<double>(log.log_every);
  d.channels.push_back({kPrototypeLogInput, "N.m", "N.m",
                        sim::Measure(log.torque, {0.0, s.torque_resolution, s.seed})});
  // The command the drive was given (case 2: the holding torque at the hook's position plus the
  // excitation): the input of a physical model of the hoist, which sees the cable's changing load
  // itself. The reference above, on the start's holding torque, is the linear models' input; a
  // grey-box hoist fed it ran away from the log (validation fit -147 %).
  d.channels.push_back({kPrototypeLogCommand, "N.m", "N.m", sim::Measure(log.command, {0.0, s.torque_resolution, s.seed})});
  d.channels.push_back({kPrototypeLogOutput, "m/s", "m/s", sim::Measure(log.speed, {s.speed_noise, s.speed_resolution, s.seed + 1})});
  d.Validate();
  return d;
}

}  // namespace derrick::app
