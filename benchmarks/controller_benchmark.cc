// Cost per simulated step of each controller in closed loop with the drilling plant, as a ratio to
// the open-loop plant step, measured in the same run (DESIGN.md §7).
//
// The plant is the one model_benchmark times: DrillingPlant<double, 1> (field rig, 100 pipes,
// 2 sections, physical convention), RK4 at dt = 1e-5 s, with the actuators' ωn at 1e4 rad/s (see
// Rig() below). Each controller type closes both loops, one instance on the drawworks (hook speed,
// negative plant gain) and one on the top drive (top-drive speed), built by lib/loop's controller
// factory from the field presets, as a simulate job builds them (the thesis's CPID and FEL1 work in
// hook-force units on the drawworks, through loop::HookForceLoop), and sampled through
// loop::SpeedLoop like every closed loop of derrick. The controllers are sampled
//   - every step, sample_time = dt = 1e-5 s: the most expensive case, two controller calls per step;
//   - at 1 kHz, sample_time = 1e-3 s: the controllers run every 100th step, the command is held.
// One benchmark iteration is one plant step, with the controller calls when due. The baseline is
// the same plant step with constant inputs (the holding torque and the top-drive friction torque).
//
// The state is kept realistic: the run starts at model_benchmark's operating point (hook held 1 m
// above x = 0 moving down at 3 ft/min, string at 6 rpm), the references are that speed and 6 rpm,
// and the drawworks command is the controller's output plus the static holding torque (a constant
// feed-forward, as the open loop applies). A watchdog checks the state every 2^14 steps and puts
// the plant and both controllers back at the start point if it ran away (hook > 20 m from the
// start, |v| > 2 m/s, |ω| > 30 rad/s, or not finite); the resets are counted ("resets"), and the
// baseline runs the same check. Before timing, each configuration is also simulated untimed for
// --health_steps steps to report how it behaves (runaways, speed errors, time at the torque limit):
// a controller that does not hold the operating point at a sample time is timed in a limit cycle,
// which the table says.
//
// By default each benchmark runs 5 repetitions, randomly interleaved with the others (so a busy
// spell of the machine does not land on one controller), and the table gives the median CPU time
// per step (other jobs on a shared machine inflate real time more than CPU time); the JSON has the
// median and mean of real and CPU time. Any --benchmark_repetitions on the command line replaces
// these defaults. Ratios are to the mean of two open-loop baselines (registered first and last,
// and interleaved with the rest), whose difference shows the spread of the baseline itself.
//
// Run: build/release/benchmarks/controller_benchmark [--benchmark_min_time=0.5s] [--json out.json]
//      [--health_steps 2000000] [--actuator_wn 1e4]
// It prints a table and writes JSON (default controller_benchmark.json); it asserts nothing.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include "derrick/control/adrc.h"
#include "derrick/control/controller_presets.h"
#include "derrick/control/cpid.h"
#include "derrick/control/feedback_error_learning.h"
#include "derrick/control/loop_input.h"
#include "derrick/control/loop_shaping.h"
#include "derrick/control/mlp.h"
#include "derrick/control/pi_controller.h"
#include "derrick/control/smc.h"
#include "derrick/loop/closed_loop.h"
#include "derrick/loop/controller_factory.h"
#include "derrick/loop/speed_loop.h"
#include "derrick/model/drilling_plant.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/rk4.h"
#include "drilling_operating_point.h"
#include "recording_reporter.h"

namespace derrick::bench {
namespace {

using Plant = model::DrillingPlant<double, 1>;
using State = Plant::State;
using Input = Plant::Input;

constexpr double kRock = 150.0;  // Pa, as model_benchmark
constexpr double kEverySample = kDt;
constexpr double kKiloHertz = 1e-3;
constexpr std::int64_t kWatchdogMask = (1 << 14) - 1;

// The actuators' ωn (3.1). The thesis gives none, and its gains need one far faster than the
// loops: with ωn = 200 rad/s the vertical CPID limit-cycles at the torque limits, from about
// 1e4 rad/s on it tracks as with an ideal actuator (rig_params.h). So the benchmark sets 1e4
// (--actuator_wn), whatever RigParams' default is, for the open loop and the closed loops alike
// (ωn is only a coefficient of the plant; it does not change the work of a step).
double g_actuator_wn = 1e4;
const model::RigParams& Rig() {
  static const model::RigParams rig = [] {
    model::RigParams p = model::FieldRig();
    p.actuator_wn = g_actuator_wn;
    return p;
  }();
  return rig;
}
Plant MakePlant() { return model::MakeDrillingPlant<double, 1>(Rig(), TwoSections(), {}); }
Input OpenLoopInput() {
  return Input{HoldingTorque(), kTopTorque, kRock, 0.0, 0.0, model::BitContact::kOnBottom};
}

// The rig as lib/loop's controller factory sees it: this rig, 100 pipes, the string of TwoSections().
const model::RigConfig& RigSetup() {
  static const model::RigConfig rig{Rig(), TwoSections().pipes, TwoSections().convention, TwoSections().split};
  return rig;
}
double DrawMax() { return Rig().drawworks_torque_max; }
double TopMax() { return Rig().top_drive_torque_max; }
loop::LoopContext Context(loop::LoopKind kind, double h) {
  return loop::LoopContext{kind, h, kind == loop::LoopKind::kVertical ? DrawMax() : TopMax(), &RigSetup(),
                           TwoSections().elements + 1};
}
// The field preset of a controller type, as a simulate job with `preset = "field"` builds it.
loop::ControllerConfig Field(const std::string& type) {
  loop::ControllerConfig c;
  c.type = type;
  c.preset = "field";
  return c;
}
const loop::LoopContext kVertical1 = Context(loop::LoopKind::kVertical, 1.0);  // for design quantities only

template <class C>
struct IsHookForceLoop : std::false_type {};
template <class C>
struct IsHookForceLoop<loop::HookForceLoop<C, double>> : std::true_type {};
template <class C>
struct IsFel : std::false_type {};
template <class B>
struct IsFel<control::FeedbackErrorLearning<B, double>> : std::true_type {};

// Whether a FEL controller skipped its training step at its last sample (its conditional learning
// while the clamped sum is saturated, which makes the sample cheaper); nullopt for other types.
template <class C>
std::optional<bool> TrainingSkipped(const C& c) {
  if constexpr (IsHookForceLoop<C>::value) {
    return TrainingSkipped(c.inner());
  } else if constexpr (IsFel<C>::value) {
    const double fb = c.feedback(), sum = c.feedback() + c.learned(), u_max = c.options().u_max;
    return (sum > u_max && fb > 0.0) || (sum < -u_max && fb < 0.0);
  } else {
    return std::nullopt;
  }
}

// ---- The controllers, one pair (drawworks, top drive) per type, from lib/loop's factory --------
// The concrete types (not the type-erased loop::AnyLoopController) so that the benchmark times the
// controller's own work and can look inside FEL. The thesis's CPID and FEL1 work in hook-force
// units on the drawworks, through loop::HookForceLoop, as loop::MakeController wraps them.

auto MakePi(double h) {
  // Drawworks: a 30 rad/s speed loop on −(n·RG/r)/(M·s + Kf), the integral zero at 3 rad/s. Top
  // drive: the examples' kp = 2e4, ki = 2e5 (examples/stick_slip_open_loop.toml).
  const model::HookLoad<double> l = loop::DesignHoist(kVertical1).motion().LoadAt(0.0);
  const double per_torque = Rig().lines * Rig().rg / l.drum.radius;  // N at the hook per N.m
  const double kp = -30.0 * l.equivalent_mass / per_torque;
  return std::make_pair(control::PiController<double>({kp, 3.0 * kp, DrawMax()}, h),
                        control::PiController<double>({2e4, 2e5, TopMax()}, h));
}

// The drawworks' controller in hook-force units, wrapped into the motor-torque loop.
template <class Controller>
loop::HookForceLoop<Controller, double> InHookForce(Controller c) {
  return loop::HookForceLoop<Controller, double>(std::move(c), loop::TorquePerHookForce(kVertical1));
}

// One type on both loops: make(values, context) for the drawworks and for the top drive.
template <class Make>
auto BothLoops(const std::string& type, double h, Make make) {
  const loop::ControllerConfig config = Field(type);
  const loop::GainValues<double> v(config);
  return std::make_pair(make(v, Context(loop::LoopKind::kVertical, h)), make(v, Context(loop::LoopKind::kRotational, h)));
}

auto MakeCpid(double h) {
  const auto [draw, top] = BothLoops("cpid", h, [](const auto& v, const auto& c) { return loop::MakeCpid(v, c); });
  return std::make_pair(InHookForce(draw), top);
}
auto MakeAdrc(double h) {
  return BothLoops("adrc", h, [](const auto& v, const auto& c) { return loop::MakeAdrc(v, c); });
}
auto MakeLsc(double h) {
  return BothLoops("lsc", h, [](const auto& v, const auto& c) { return loop::MakeLoopShaping(v, c); });
}
auto MakeFel1(double h) {
  const auto [draw, top] = BothLoops("fel1", h, [](const auto& v, const auto& c) { return loop::MakeFel1(v, c); });
  return std::make_pair(InHookForce(draw), top);
}
auto MakeFel2(double h) {
  return BothLoops("fel2", h, [](const auto& v, const auto& c) { return loop::MakeFel2(v, c); });
}
auto MakeSmc(double h) {
  // (5.53) and (5.65), f̂ and F from the parameter ranges over 0 (1) … 300 pipes, no boundary layer.
  return BothLoops("smc", h, [](const auto& v, const auto& c) { return loop::MakeSmc(v, c); });
}

// ---- The loop --------------------------------------------------------------------------------

bool Healthy(const State& x) {
  if (!x.allFinite()) return false;
  return std::abs(x[2] + 1.0) < 20.0 && std::abs(x[3]) < 2.0 && std::abs(x[7]) < 30.0 && std::abs(x[9]) < 30.0;
}

// The operating point's references: constant, so ṙ = 0.
struct ConstantReferences {
  void Exogenous(double, Input&) {}
  void BeforeSample(double, const State&, Input&) {}
  double Reference(loop::LoopKind kind) const { return kind == loop::LoopKind::kVertical ? kHookSpeed : kStringSpeed; }
  std::optional<double> ReferenceRate(loop::LoopKind) const { return 0.0; }
};

// The plant with both loops closed (the library's loop::ClosedLoop, sampled as sim::Simulate
// samples it): Step() is one benchmark iteration.
template <class Draw, class Top>
class BenchmarkRig final {
 public:
  BenchmarkRig(std::pair<Draw, Top> controllers, double sample_time)
      : plant_(MakePlant()),
        rk4_(plant_.num_states()),
        initial_(std::move(controllers)),
        sample_time_(sample_time),
        every_(static_cast<int>(std::lround(sample_time / kDt))),
        loop_(plant_, references_, std::nullopt, std::nullopt, loop::DrawworksBias<double>{nullptr, HoldingTorque()}) {
    Restart();
  }

  // Back to the operating point, with the controllers as built.
  void Restart() {
    DrillingState(x_);
    loop_.draw().emplace(initial_.first, sample_time_);
    loop_.top().emplace(initial_.second, sample_time_);
    u_ = OpenLoopInput();
    countdown_ = 0;
  }

  void Step() {
    if (countdown_ == 0) {
      loop_.Sample(0, 0.0, x_, u_);
      countdown_ = every_;
    }
    --countdown_;
    rk4_.Step(plant_, u_, kDt, x_);
  }

  const State& x() const { return x_; }
  const Input& u() const { return u_; }
  const Draw& draw() const { return loop_.draw()->controller(); }
  const Top& top() const { return loop_.top()->controller(); }
  bool sampled_last_step() const { return countdown_ == every_ - 1; }
  double draw_command() const { return loop_.draw()->output(); }

 private:
  Plant plant_;
  sim::Rk4<Plant> rk4_;
  std::pair<Draw, Top> initial_;
  double sample_time_;
  int every_;
  int countdown_ = 0;
  ConstantReferences references_;
  loop::ClosedLoop<double, Plant, Top, Draw, ConstantReferences> loop_;
  State x_;
  Input u_{};
};

// ---- Behaviour of each configuration, untimed -------------------------------------------------

struct Health {
  int resets = 0;
  double first_reset_s = NAN;
  double rms_hook_speed_error = 0;    // m/s, over the second half of the run
  double rms_top_speed_error = 0;     // rad/s, over the second half
  double max_hook_speed_error = 0;    // m/s, second half
  double max_top_speed_error = 0;     // rad/s, second half
  double draw_at_limit = 0;           // fraction of samples with the drawworks command at ±limit
  double top_at_limit = 0;            // fraction of samples with the top-drive command at ±limit
  double hook_position_change = 0;    // m, start to end (3 ft/min would move it 1.524 cm/s · t)
  double draw_training_skipped = NAN;  // FEL: fraction of samples whose training step was skipped
  double top_training_skipped = NAN;
  bool holds() const { return resets == 0 && draw_at_limit < 0.01 && top_at_limit < 0.01; }
};

template <class Draw, class Top>
Health Check(std::pair<Draw, Top> controllers, double sample_time, std::int64_t steps) {
  BenchmarkRig<Draw, Top> loop(std::move(controllers), sample_time);
  Health h;
  double sv = 0, sr = 0;
  std::int64_t n = 0, samples = 0, draw_limit = 0, top_limit = 0, draw_skip = 0, top_skip = 0;
  double x_start = loop.x()[2];
  for (std::int64_t k = 1; k <= steps; ++k) {
    loop.Step();
    if (loop.sampled_last_step()) {
      ++samples;
      const double total = loop.u().drawworks_command;
      if (std::abs(total) >= 0.999 * DrawMax() || std::abs(loop.draw_command()) >= 0.999 * DrawMax()) ++draw_limit;
      if (std::abs(loop.u().top_drive_command) >= 0.999 * TopMax()) ++top_limit;
      draw_skip += TrainingSkipped(loop.draw()).value_or(false);
      top_skip += TrainingSkipped(loop.top()).value_or(false);
    }
    if ((k & kWatchdogMask) == 0 && !Healthy(loop.x())) {
      if (h.resets++ == 0) h.first_reset_s = k * kDt;
      loop.Restart();
      x_start = loop.x()[2];
    }
    if (2 * k > steps) {
      const double ev = loop.x()[3] - kHookSpeed, er = loop.x()[7] - kStringSpeed;
      sv += ev * ev;
      sr += er * er;
      h.max_hook_speed_error = std::max(h.max_hook_speed_error, std::abs(ev));
      h.max_top_speed_error = std::max(h.max_top_speed_error, std::abs(er));
      ++n;
    }
  }
  h.rms_hook_speed_error = std::sqrt(sv / std::max<std::int64_t>(n, 1));
  h.rms_top_speed_error = std::sqrt(sr / std::max<std::int64_t>(n, 1));
  h.draw_at_limit = static_cast<double>(draw_limit) / std::max<std::int64_t>(samples, 1);
  h.top_at_limit = static_cast<double>(top_limit) / std::max<std::int64_t>(samples, 1);
  h.hook_position_change = loop.x()[2] - x_start;
  if (TrainingSkipped(loop.draw())) {
    h.draw_training_skipped = static_cast<double>(draw_skip) / std::max<std::int64_t>(samples, 1);
    h.top_training_skipped = static_cast<double>(top_skip) / std::max<std::int64_t>(samples, 1);
  }
  return h;
}

// ---- Benchmarks -----------------------------------------------------------------------------

void BM_OpenLoop(benchmark::State& state) {
  const Plant plant = MakePlant();
  State x;
  DrillingState(x);
  const Input u = OpenLoopInput();
  sim::Rk4<Plant> rk4(plant.num_states());
  std::int64_t k = 0, resets = 0;
  for (auto _ : state) {
    rk4.Step(plant, u, kDt, x);
    benchmark::DoNotOptimize(x.data());
    if ((++k & kWatchdogMask) == 0 && !Healthy(x)) {
      DrillingState(x);
      ++resets;
    }
  }
  state.counters["resets"] = static_cast<double>(resets);
}

template <class Draw, class Top>
void BM_ClosedLoop(benchmark::State& state, const std::function<std::pair<Draw, Top>(double)>& make,
                   double sample_time) {
  BenchmarkRig<Draw, Top> loop(make(sample_time), sample_time);
  std::int64_t k = 0, resets = 0;
  for (auto _ : state) {
    loop.Step();
    benchmark::DoNotOptimize(loop.x().data());
    if ((++k & kWatchdogMask) == 0 && !Healthy(loop.x())) {
      loop.Restart();
      ++resets;
    }
  }
  state.counters["resets"] = static_cast<double>(resets);
}

// The FEL network alone, one sample: the forward pass, with or without its training step (5.38)–
// (5.40). A FEL whose sum saturates skips the training (conditional learning), so in a loop that
// sits at the torque limits the closed-loop time is mostly that of the forward pass; these two
// give the cost of the step it skips.
void BM_Mlp(benchmark::State& state, bool train) {
  control::MlpOptions m;
  m.output_scale = TopMax();
  control::Mlp<double> net(m);
  std::array<double, 2> x = {1e-3, kStringSpeed};
  double e = 1.0;
  for (auto _ : state) {
    const double y = net.Evaluate(std::span<const double>(x.data(), x.size()));
    benchmark::DoNotOptimize(y);
    if (train) net.Train(e);
    e = -e;  // a learning signal that keeps the weights bounded
    x[0] = -x[0];
  }
}

struct Entry {
  std::string name;
  std::function<void(benchmark::State&, double)> run;
  std::function<Health(double, std::int64_t)> check;
};

template <class Make>
Entry MakeEntry(std::string name, Make make) {
  using Pair = decltype(make(kDt));
  using Draw = typename Pair::first_type;
  using Top = typename Pair::second_type;
  std::function<Pair(double)> f = make;
  return Entry{std::move(name),
               [f](benchmark::State& s, double h) { BM_ClosedLoop<Draw, Top>(s, f, h); },
               [f](double h, std::int64_t steps) { return Check<Draw, Top>(f(h), h, steps); }};
}

std::vector<Entry> Entries() {
  return {MakeEntry("PI", MakePi),     MakeEntry("CPID", MakeCpid), MakeEntry("ADRC", MakeAdrc),
          MakeEntry("LSC", MakeLsc),   MakeEntry("FEL1", MakeFel1), MakeEntry("FEL2", MakeFel2),
          MakeEntry("SMC", MakeSmc)};
}

std::string RunName(const std::string& controller, double h) {
  return "closed_loop/" + controller + (h == kEverySample ? "/sample_1e-5s" : "/sample_1e-3s");
}

nlohmann::json HealthJson(const Health& h) {
  return {{"watchdog_resets", h.resets},
          {"first_reset_s", std::isnan(h.first_reset_s) ? nlohmann::json(nullptr) : nlohmann::json(h.first_reset_s)},
          {"rms_hook_speed_error_m_per_s", h.rms_hook_speed_error},
          {"rms_top_drive_speed_error_rad_per_s", h.rms_top_speed_error},
          {"max_hook_speed_error_m_per_s", h.max_hook_speed_error},
          {"max_top_drive_speed_error_rad_per_s", h.max_top_speed_error},
          {"drawworks_samples_at_torque_limit", h.draw_at_limit},
          {"top_drive_samples_at_torque_limit", h.top_at_limit},
          {"hook_position_change_m", h.hook_position_change},
          {"fel_drawworks_training_skipped", std::isnan(h.draw_training_skipped)
                                                 ? nlohmann::json(nullptr)
                                                 : nlohmann::json(h.draw_training_skipped)},
          {"fel_top_drive_training_skipped", std::isnan(h.top_training_skipped)
                                                 ? nlohmann::json(nullptr)
                                                 : nlohmann::json(h.top_training_skipped)},
          {"holds_operating_point", h.holds()}};
}

std::string Verdict(const Health& h) {
  if (h.holds() && !(h.draw_training_skipped > 0.01) && !(h.top_training_skipped > 0.01)) return "holds";
  std::string s;
  if (h.resets > 0) {
    char b[64];
    std::snprintf(b, sizeof b, "runs away (%d resets, first at %.2g s)", h.resets, h.first_reset_s);
    s = b;
  }
  auto add = [&s](const std::string& t) { s += (s.empty() ? "" : "; ") + t; };
  char b[64];
  if (h.draw_at_limit >= 0.01) {
    std::snprintf(b, sizeof b, "drawworks at limit %.0f%%", 100 * h.draw_at_limit);
    add(b);
  }
  if (h.top_at_limit >= 0.01) {
    std::snprintf(b, sizeof b, "top drive at limit %.0f%%", 100 * h.top_at_limit);
    add(b);
  }
  if (h.draw_training_skipped > 0.01 || h.top_training_skipped > 0.01) {
    std::snprintf(b, sizeof b, "FEL training skipped %.0f%%/%.0f%%", 100 * h.draw_training_skipped,
                  100 * h.top_training_skipped);
    add(b);
  }
  return s;
}

}  // namespace
}  // namespace derrick::bench

int main(int argc, char** argv) {
  using namespace derrick::bench;
  std::string json_path = "controller_benchmark.json";
  std::int64_t health_steps = 2000000;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
      continue;
    }
    if (a == "--actuator_wn" && i + 1 < argc) {
      g_actuator_wn = std::stod(argv[++i]);
      continue;
    }
    if (a == "--health_steps" && i + 1 < argc) {
      health_steps = std::stoll(argv[++i]);
      continue;
    }
    args.push_back(argv[i]);
  }
  // Defaults for a machine shared with other jobs: 5 interleaved repetitions, aggregates only.
  std::string repetitions = "--benchmark_repetitions=5", interleave = "--benchmark_enable_random_interleaving=true",
              aggregates = "--benchmark_report_aggregates_only=true";
  const bool has_repetitions = std::any_of(args.begin(), args.end(), [](const char* a) {
    return std::string(a).rfind("--benchmark_repetitions", 0) == 0;
  });
  if (!has_repetitions) {
    args.insert(args.begin() + 1, {repetitions.data(), interleave.data(), aggregates.data()});
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());

  const std::vector<Entry> entries = Entries();
  const double sample_times[] = {kEverySample, kKiloHertz};

  // Behaviour first (untimed), so the table can say at which state each configuration was timed.
  std::map<std::string, Health> health;
  std::printf("Closed-loop behaviour over %lld steps (%.3g s) from the operating point, untimed:\n",
              static_cast<long long>(health_steps), health_steps * kDt);
  for (const Entry& e : entries) {
    for (double h : sample_times) {
      const Health r = e.check(h, health_steps);
      health[RunName(e.name, h)] = r;
      std::printf("  %-34s %s; rms error hook %.2e m/s, top drive %.2e rad/s\n", RunName(e.name, h).c_str(),
                  Verdict(r).c_str(), r.rms_hook_speed_error, r.rms_top_speed_error);
    }
  }
  std::printf("\n");

  // The baseline twice, registered first and last (interleaved at random with the rest when there
  // are repetitions), so that the two show the spread of the baseline itself.
  benchmark::RegisterBenchmark("open_loop", BM_OpenLoop);
  for (const Entry& e : entries) {
    for (double h : sample_times) {
      benchmark::RegisterBenchmark(RunName(e.name, h).c_str(), [run = e.run, h](benchmark::State& s) { run(s, h); });
    }
  }
  benchmark::RegisterBenchmark("open_loop/again", BM_OpenLoop);
  benchmark::RegisterBenchmark("mlp/evaluate", [](benchmark::State& s) { BM_Mlp(s, false); });
  benchmark::RegisterBenchmark("mlp/evaluate_and_train", [](benchmark::State& s) { BM_Mlp(s, true); });

  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  // The table uses CPU time per step: other jobs on the machine inflate real time, not CPU time.
  // Both are in the JSON; on an idle machine they agree.
  // The medians of the repetitions, or the single runs without repetitions.
  std::map<std::string, double> real = reporter.ns_, cpu = reporter.cpu_ns_;
  for (const auto& [name, v] : reporter.median_ns_) real[name] = v;
  for (const auto& [name, v] : reporter.median_cpu_ns_) cpu[name] = v;
  auto& counters = reporter.counters_;
  if (!cpu.count("open_loop") || !cpu.count("open_loop/again")) {
    std::printf("the open-loop baseline did not run (filtered out?); no ratios\n");
    return 0;
  }
  const double open_cpu = 0.5 * (cpu["open_loop"] + cpu["open_loop/again"]);
  const double open_real = 0.5 * (real["open_loop"] + real["open_loop/again"]);

  nlohmann::json j;
  j["real_ns_per_step"] = real;
  j["cpu_ns_per_step"] = cpu;
  j["statistic"] = reporter.median_cpu_ns_.empty() ? "single run" : "median of repetitions";
  j["mean_real_ns_per_step"] = reporter.ns_;
  j["mean_cpu_ns_per_step"] = reporter.cpu_ns_;
  j["open_loop"] = {{"cpu_ns_per_step", open_cpu},
                    {"real_ns_per_step", open_real},
                    {"cpu_ns_per_step_of_the_two_baselines", {cpu["open_loop"], cpu["open_loop/again"]}},
                    {"real_ns_per_step_of_the_two_baselines", {real["open_loop"], real["open_loop/again"]}}};
  j["setup"] = {{"plant", "DrillingPlant<double,1>, field rig, 100 pipes, 2 sections, physical convention"},
                {"dt_s", kDt},
                {"actuator_wn_rad_per_s", Rig().actuator_wn},
                {"sample_times_s", {kEverySample, kKiloHertz}},
                {"loops", "drawworks (hook speed 3 ft/min, + constant holding torque) and top drive (6 rpm), "
                          "one controller instance each"},
                {"iteration", "one RK4 plant step, with both controller calls when due"},
                {"ratios", "to the mean of the two open-loop baselines"},
                {"health_steps", health_steps}};
  std::printf("\nCost per simulated step (dt = 1e-5 s, %s of CPU time, actuators' wn = %g rad/s), both loops\n"
              "closed by one controller type.\n",
              reporter.median_cpu_ns_.empty() ? "single run" : "median of repetitions", Rig().actuator_wn);
  std::printf("Sampling every step (sample_time = dt) is the most expensive case: two controller calls per "
              "step.\n");
  std::printf("Open loop (constant inputs): %.1f ns/step (the two baselines: %.1f and %.1f; real time %.1f)\n\n",
              open_cpu, cpu["open_loop"], cpu["open_loop/again"], open_real);
  std::printf("%-10s %14s %8s %14s %8s   %s\n", "controller", "ns/step @1e-5", "ratio", "ns/step @1kHz", "ratio",
              "notes (untimed check; watchdog resets in the timed runs)");
  for (const Entry& e : entries) {
    nlohmann::json c;
    std::string notes;
    double v[2] = {NAN, NAN};
    for (int i = 0; i < 2; ++i) {
      const std::string name = RunName(e.name, sample_times[i]);
      if (!cpu.count(name)) continue;
      v[i] = cpu[name];
      const double resets = counters[name].count("resets") ? counters[name]["resets"] : 0.0;
      const Health& hh = health[name];
      const std::string key = i == 0 ? "sample_1e-5s" : "sample_1e-3s";
      c[key] = {{"cpu_ns_per_step", v[i]},
                {"cpu_ratio_to_open_loop", v[i] / open_cpu},
                {"real_ns_per_step", real[name]},
                {"real_ratio_to_open_loop", real[name] / open_real},
                {"watchdog_resets_while_timed", resets},
                {"behaviour", HealthJson(hh)}};
      if (!hh.holds() || resets > 0 || hh.draw_training_skipped > 0.01 || hh.top_training_skipped > 0.01) {
        notes += (notes.empty() ? "" : " | ") + std::string(i == 0 ? "1e-5: " : "1kHz: ") + Verdict(hh);
        if (resets > 0) notes += ", " + std::to_string(static_cast<long>(std::lround(resets))) + " resets timed";
      }
    }
    j["controllers"][e.name] = c;
    std::printf("%-10s %14.1f %8.2f %14.1f %8.2f   %s\n", e.name.c_str(), v[0], v[0] / open_cpu, v[1],
                v[1] / open_cpu, notes.empty() ? "holds the operating point" : notes.c_str());
  }
  if (cpu.count("mlp/evaluate") && cpu.count("mlp/evaluate_and_train")) {
    const double eval = cpu["mlp/evaluate"], train = cpu["mlp/evaluate_and_train"] - cpu["mlp/evaluate"];
    j["mlp"] = {{"evaluate_cpu_ns", eval}, {"train_step_cpu_ns", train}};
    std::printf("\nFEL network (8 sigmoids, 2 inputs): forward pass %.1f ns, training step %.1f ns more.\n", eval,
                train);
    // What a FEL that trained at every sample would cost: add the skipped training steps back.
    for (const char* fel : {"FEL1", "FEL2"}) {
      for (int i = 0; i < 2; ++i) {
        const std::string name = RunName(fel, sample_times[i]);
        if (!cpu.count(name)) continue;
        const Health& hh = health[name];
        const double skipped = hh.draw_training_skipped + hh.top_training_skipped;  // per sample, both loops
        const double every = i == 0 ? 1.0 : 100.0;
        const double estimate = cpu[name] + skipped * train / every;
        const std::string key = i == 0 ? "sample_1e-5s" : "sample_1e-3s";
        j["controllers"][fel][key]["cpu_ns_per_step_if_always_training"] = estimate;
        std::printf("  %s @%s: %.1f ns/step measured, ~%.1f ns/step (ratio %.2f) if it trained at every sample\n",
                    fel, i == 0 ? "1e-5" : "1kHz", cpu[name], estimate, estimate / open_cpu);
      }
    }
  }
  std::ofstream(json_path) << j.dump(2) << "\n";
  std::printf("wrote %s\n", json_path.c_str());
  return 0;
}
