#include "tune/tune_spec.h"

#include "derrick/solvers/start_points.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <tuple>
#include <utility>

#include "derrick/input_error.h"
#include "derrick/sim/simulation_clock.h"
#include "derrick/solvers/thesis_tuning_tables.h"
#include "job/model_json.h"
#include "job/sampled_speed_model.h"
#include "job/rig_spec.h"
#include "job/signal_spec.h"
#include "job/solver_spec.h"
#include "support/number_format.h"

namespace derrick::app {
namespace {

// Where a tuned gain's lower and upper bounds were written: its [[parameter]] keys, or [tune] table.
struct BoundPlaces {
  std::string lower, upper;
};

std::vector<solvers::BoundedParameter> ReadParameters(const JobTable& root, const TuneSpec& spec, const JobTable& tune,
                                                      std::vector<BoundPlaces>& places) {
  std::vector<solvers::BoundedParameter> rows;
  if (!spec.parameter_table.empty()) {
    try {
      rows = solvers::ThesisTuningTable(spec.parameter_table, spec.setup.controller.type);
    } catch (const InputError& e) {
      tune.Fail("table", e.what());
    }
    // A gain written in [controller] is where the user wants to start (a tuned.toml's gains, to
    // tune again): it replaces the table's initial value, the table keeping its bounds and scale.
    for (solvers::BoundedParameter& row : rows) {
      const auto given = spec.setup.controller.numbers.find(row.name);
      if (given != spec.setup.controller.numbers.end()) row.initial = given->second;
    }
  }
  places.assign(rows.size(), BoundPlaces{tune.Where("table"), tune.Where("table")});
  const std::vector<std::string> tunable = TunableKeys(spec.setup.controller.type);
  std::vector<std::string> named;
  for (const JobTable& p : root.TableArray("parameter")) {
    const std::string name = p.String("name");
    // A second entry for a gain replaced the first without a word.
    if (std::find(named.begin(), named.end(), name) != named.end()) p.Fail("name", "'" + name + "' has a [[parameter]] entry already");
    named.push_back(name);
    if (std::find(tunable.begin(), tunable.end(), name) == tunable.end()) {
      std::string list;
      for (const std::string& k : tunable) list += (list.empty() ? "" : ", ") + k;
      p.Fail("name", "'" + name + "' is not a tunable gain of a " + spec.setup.controller.type + " controller (" +
                         list + ")");
    }
    auto it = std::find_if(rows.begin(), rows.end(), [&](const auto& r) { return r.name == name; });
    if (it == rows.end()) {
      // The start: the value given here, else the one in [controller].
      const auto given = spec.setup.controller.numbers.find(name);
      if (!p.Has("initial") && given == spec.setup.controller.numbers.end()) {
        p.Fail({}, "parameter '" + name + "' needs an initial value (here or in [controller]; it is in no [tune] table)");
      }
      rows.push_back({name, given != spec.setup.controller.numbers.end() ? given->second : 0.0, -1e300, 1e300, 1.0});
      places.push_back({p.Where(), p.Where()});
      it = rows.end() - 1;
    }
    BoundPlaces& place = places[static_cast<size_t>(it - rows.begin())];
    if (p.Has("lower")) place.lower = p.Where("lower");
    if (p.Has("upper")) place.upper = p.Where("upper");
    if (p.Has("relative_range")) place.lower = place.upper = p.Where("relative_range");
    it->initial = p.Number("initial", it->initial);
    it->lower = p.Number("lower", it->lower);
    it->upper = p.Number("upper", it->upper);
    it->scale = p.Number("scale", it->scale);
    // A relative range "±50 % of the initial value", for widening the thesis's narrow bounds.
    if (p.Has("relative_range")) {
      const double f = p.Positive("relative_range");
      if (p.Has("lower") || p.Has("upper")) p.Fail("relative_range", "give either relative_range or lower/upper");
      const double a = it->initial * (1.0 - f), b = it->initial * (1.0 + f);
      it->lower = std::min(a, b);
      it->upper = std::max(a, b);
    }
    solvers::ValidateBoundedParameters({*it}, p.Where());
    // The solver steps and measures optimality in z = p/scale: a scale a millionth of the box
    // makes every gradient tiny, so the run "converges" where it started (1e-12 did on a box of
    // 50); one a thousand times the box is no step size at all (1e300 made the derivatives
    // overflow). The thesis's tables use 0.25 % to 50 % of the box.
    if (p.Has("scale")) {
      const double width = it->upper - it->lower;
      const double size = std::isfinite(width) && width > 0.0 ? width : it->initial != 0.0 ? std::abs(it->initial) : 1.0;
      const std::string what = std::isfinite(width) && width > 0.0 ? "the box [lower, upper]" : "the start's size";
      if (it->scale < 1e-6 * size || it->scale > 1e3 * size) {
        p.Fail("scale", FormatNumber(it->scale, 6) + " is out of proportion to " + what + " (" + FormatNumber(size, 6) +
                            "): give a step the gain may take, between 1e-6 and 1e3 times it (the thesis's tables use "
                            "0.25 % to 50 % of the box)");
      }
    }
  }
  if (rows.empty()) root.Fail({}, "nothing to tune: give [tune] table = \"appendix_b\" or [[parameter]] entries");
  for (const solvers::BoundedParameter& row : rows) {
    const auto given = spec.setup.controller.numbers.find(row.name);
    const bool from_controller = given != spec.setup.controller.numbers.end() && given->second == row.initial;
    if (from_controller && !(row.lower <= row.initial && row.initial <= row.upper)) {
      root.Table("controller").Fail(row.name, "the start " + FormatNumber(row.initial, 10) + " of the tuned gain '" +
                                                  row.name + "' lies outside its bounds [" + FormatNumber(row.lower, 10) +
                                                  ", " + FormatNumber(row.upper, 10) + "] ([tune] table or [[parameter]])");
    }
  }
  solvers::ValidateBoundedParameters(rows, tune.Where());
  return rows;
}

// A bound the controller refuses (an observer bandwidth <= 0, a derivative filter N <= 0 with D
// nonzero) lets the solver's steps and the spread starts of [solver] starts reach gains no loop can
// be built with: those starts were reported as "diverges", and the bound's place was never named.
// Each finite bound is tried with the other gains at their starts (the controllers' checks are on
// one gain each), and 0 where the box crosses it (the singular value of an ADRC's b0, of a filter's
// N); a gain left unbounded is not tried.
void CheckBoundsBuildTheController(const TuneSpec& s, const std::vector<BoundPlaces>& places) {
  std::vector<double> values = solvers::InitialValues(s.parameters);
  try {
    solvers::CheckTuningController(s.setup, s.scenarios.front(), values);
  } catch (const InputError&) {
    return;  // the start itself is refused: the start's own check names the gain (SimulateInitialGains)
  }
  for (size_t i = 0; i < s.parameters.size(); ++i) {
    const solvers::BoundedParameter& p = s.parameters[i];
    const bool crosses_zero = p.lower < 0.0 && p.upper > 0.0;
    for (const auto& [value, place, which] : {std::tuple{p.lower, places[i].lower, "the lower bound"},
                                              std::tuple{p.upper, places[i].upper, "the upper bound"},
                                              std::tuple{0.0, places[i].lower, "0, inside the bounds,"}}) {
      if (!(std::abs(value) < 1e300) || (value == 0.0 && !crosses_zero)) continue;
      values[i] = value;
      try {
        solvers::CheckTuningController(s.setup, s.scenarios.front(), values);
      } catch (const InputError& e) {
        throw InputError(place + ": " + std::string(which) + " " + (value == 0.0 ? "" : FormatNumber(value, 10) + " ") +
                         "of the tuned gain '" + p.name + "' is a value the " + s.setup.controller.type +
                         " controller refuses (" + e.what() + "): bound the gain inside what the controller accepts");
      }
    }
    values[i] = p.initial;
  }
}

// A scenario's signal that cannot act within it: a step at or after the end (the reference stayed
// flat, the cost 0 -> 0 "converged" and tuned.toml was written), or a sine above the Nyquist
// frequency of the samples that see it (1e9 Hz aliased to almost nothing and ran).
void CheckSignalActs(const JobTable& t, const char* key, double duration, double sampled_every, const char* sampled_by) {
  if (!t.Has(key) || t.TypeOf(key) != "table") return;
  const JobTable sig = t.Table(key);
  const std::string type = sig.Has("type") ? sig.String("type") : "constant";
  if (type == "step" && sig.Has("time") && sig.Number("time") >= duration) {
    sig.Fail("time", "the step at " + FormatNumber(sig.Number("time"), 6) + " s is not before the scenario ends (duration = " +
                         FormatNumber(duration, 6) + " s): the signal never steps");
  }
  if (type == "sine" && sig.Has("frequency") && sig.Number("frequency") > 0.5 / sampled_every) {
    sig.Fail("frequency", FormatNumber(sig.Number("frequency"), 6) + " Hz is above the Nyquist frequency " +
                              FormatNumber(0.5 / sampled_every, 6) + " Hz of " + sampled_by + " (every " +
                              FormatNumber(sampled_every, 6) + " s): it would alias to another frequency");
  }
}

TuningScenario ReadScenario(const JobTable& t, const TuneSpec& spec, double dt, double sample_time) {
  const bool vertical = spec.setup.kind == LoopKind::kVertical;
  TuningScenario s;
  s.name = ReadFileSafeName(t, "name");
  s.dt = dt;
  s.sample_time = sample_time;
  s.duration = t.Positive("duration");
  s.analysis_from = t.Positive("analysis_from", 0.0, true);
  if (s.analysis_from >= s.duration) t.Fail("analysis_from", "must be before the end of the scenario");
  // The cost integrates the controller's samples from analysis_from on: fewer than 10 is no
  // response to tune (a sample time of 100 s in a 2-s scenario "converged" on an ISE of 0, and
  // analysis_from 5e-5 s before the end was refused later with no place named).
  const double window = s.duration - s.analysis_from;
  if (window < 10.0 * sample_time) {
    t.Fail(t.Has("analysis_from") ? "analysis_from" : "duration",
           "leaves " + FormatNumber(window, 6) + " s from analysis_from to the end of the scenario, fewer than 10 of the "
           "controller's samples (sample_time = " + FormatNumber(sample_time, 6) + " s): nothing to tune on");
  }
  s.pipes = ReadPipeCount(t, "pipes", t.Positive("pipes", spec.setup.rig.pipes, true), spec.setup.rig.params);
  s.mass_factor = t.Positive("mass_factor", 1.0);
  s.friction_factor = t.Positive("friction_factor", 1.0, true);
  s.weight = t.Positive("weight", 1.0);
  // Each weight within 1e-12 ... 1e12 of the default 1: far beyond it a scenario's cost is at the
  // others' round-off, and 1e308 overflowed the cost to inf (the run ended in std::bad_alloc).
  if (s.weight > 1e12 || s.weight < 1e-12) t.Fail("weight", "expected a relative weight in 1e-12 ... 1e12, got " + FormatNumber(s.weight, 6));
  const char* speed = vertical ? "m/s" : "rad/s";
  // The job's keys become the channels a simulate job would carry (closed_loop_residual.h).
  auto set = [&](loop::Channel c, const std::string& key, const char* unit) {
    s.channels.Set(std::string(loop::kChannels[c].name), ReadSignal(t, key, unit));
  };
  CheckSignalActs(t, "reference", s.duration, sample_time, "the controller's samples");
  CheckSignalActs(t, "target", s.duration, sample_time, "the controller's samples");
  CheckSignalActs(t, "disturbance", s.duration, dt, "the plant's steps");
  set(solvers::ReferenceChannel(spec.setup.kind), "reference", speed);
  if (t.Has("target")) s.channels.Set(solvers::kTargetChannel, ReadSignal(t, "target", speed));
  if (t.Has("disturbance")) set(solvers::DisturbanceChannel(spec.setup.kind), "disturbance", vertical ? "N" : "N.m");
  if (vertical) {
    s.initial_position = ReadHookPosition(t, "initial_hook_position");
  } else {
    s.on_bottom = t.Bool("on_bottom", false);
    if (t.Has("hook_speed")) set(loop::kHookSpeed, "hook_speed", "m/s");
    if (t.Has("rock_stiffness")) {
      // Off bottom the bit cuts nothing: a rock there was ignored without a word.
      if (!s.on_bottom) t.Fail("rock_stiffness", "acts only on bottom: set on_bottom = true, or remove it");
      set(loop::kRockStiffness, "rock_stiffness", "Pa");
      CheckRockStiffness(t, "rock_stiffness", s.channels.signals()[static_cast<size_t>(s.channels.Index("rock_stiffness"))],
                         sample_time, s.duration);
    }
    if (s.on_bottom && !t.Has("rock_stiffness")) t.Fail("on_bottom", "a bit on bottom needs rock_stiffness");
    // The hook speed feeds the bit's depth of cut: off bottom it moved nothing (1e6 m/s tuned the
    // same gains bit for bit).
    if (t.Has("hook_speed") && !s.on_bottom) t.Fail("hook_speed", "acts only on bottom (the depth of cut): set on_bottom = true, or remove it");
  }
  if (s.mass_factor != 1.0 || s.friction_factor != 1.0) {
    if (!vertical) t.Fail(s.mass_factor != 1.0 ? "mass_factor" : "friction_factor", "uncertainty factors apply to the vertical loop only");
  }
  return s;
}

std::string Tag(const std::string& prefix, double v) {
  std::ostringstream os;
  os << prefix << v;
  return os.str();
}

// [robust]: every scenario at every pipe count × uncertainty factor × disturbance realisation.
// `where` is each base scenario's place on entry and each expanded one's on return.
std::vector<TuningScenario> ExpandRobust(const JobTable& root, const std::vector<TuningScenario>& base, bool vertical,
                                         const model::RigParams& rig, std::vector<std::string>& where) {
  const auto robust = root.OptionalTable("robust");
  if (!robust) return base;
  const std::vector<std::string> base_where = std::exchange(where, {});
  const std::vector<double> pipes = robust->Has("pipes") ? robust->Numbers("pipes") : std::vector<double>{};
  const std::vector<double> masses = robust->Has("mass_factors") ? robust->Numbers("mass_factors") : std::vector<double>{};
  const std::vector<double> frictions =
      robust->Has("friction_factors") ? robust->Numbers("friction_factors") : std::vector<double>{};
  std::vector<sim::Signal> disturbances;
  const int n_dist = robust->Has("disturbances") ? static_cast<int>(robust->TableArray("disturbances").size()) : 0;
  for (int i = 0; i < n_dist; ++i) {
    const JobTable d = robust->TableArray("disturbances")[i];
    disturbances.push_back(ReadSignal(d, "signal", vertical ? "N" : "N.m"));
  }
  // Each list, when given, non-empty and without repeats: [] read as "not varied" said nothing,
  // and a value twice made two scenarios of one name, blamed on [scenario].
  for (const auto& [key, values] : {std::pair{"pipes", &pipes}, std::pair{"mass_factors", &masses},
                                    std::pair{"friction_factors", &frictions}}) {
    if (robust->Has(key) && values->empty()) robust->Fail(key, "is empty: give the values to vary, or leave the key out");
    for (size_t i = 0; i < values->size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (Tag("", (*values)[i]) == Tag("", (*values)[j])) {
          robust->Fail(key, "gives " + Tag("", (*values)[i]) + " twice (entries " + std::to_string(j + 1) + " and " +
                                std::to_string(i + 1) + "): each value is one set of scenarios");
        }
      }
    }
  }
  if (robust->Has("disturbances") && n_dist == 0) robust->Fail("disturbances", "is empty: give the realisations, or leave the key out");
  // Two identical realisations are one scenario counted twice (mass factors given twice are refused).
  const std::vector<JobTable> realisations = robust->TableArray("disturbances");
  for (int i = 0; i < n_dist; ++i) {
    for (int j = 0; j < i; ++j) {
      if (realisations[i].ValueAsToml("signal") == realisations[j].ValueAsToml("signal")) {
        realisations[i].Fail("signal", "is the signal of disturbance " + std::to_string(j + 1) +
                                           " again: each realisation is one set of scenarios");
      }
    }
  }
  if (robust->Keys().empty()) robust->Fail({}, "is empty: give pipes, mass_factors, friction_factors or disturbances to vary");
  for (double p : pipes) {
    if (p < 0) robust->Fail("pipes", "pipe counts must be >= 0");
    ReadPipeCount(*robust, "pipes", p, rig);
  }
  for (double m : masses) {
    if (!(m > 0)) robust->Fail("mass_factors", "factors must be > 0");
  }
  for (double f : frictions) {
    if (!(f >= 0)) robust->Fail("friction_factors", "factors must be >= 0");
  }
  // At the key given (a friction_factors alone was blamed on mass_factors, at the table's header).
  if (!vertical && (!masses.empty() || !frictions.empty())) {
    robust->Fail(!masses.empty() ? "mass_factors" : "friction_factors", "uncertainty factors apply to the vertical loop only");
  }
  auto or_one = [](const std::vector<double>& v, double fallback) { return v.empty() ? std::vector<double>{fallback} : v; };
  std::vector<TuningScenario> out;
  for (size_t bi = 0; bi < base.size(); ++bi) {
    const TuningScenario& b = base[bi];
    for (double p : or_one(pipes, b.pipes)) {
      for (double m : or_one(masses, b.mass_factor)) {
        for (double f : or_one(frictions, b.friction_factor)) {
          for (int d = 0; d < std::max(1, n_dist); ++d) {
            TuningScenario s = b;
            s.pipes = p;
            s.mass_factor = m;
            s.friction_factor = f;
            s.name = b.name;
            if (!pipes.empty()) s.name += "_" + Tag("p", p);
            if (!masses.empty()) s.name += "_" + Tag("m", m);
            if (!frictions.empty()) s.name += "_" + Tag("f", f);
            if (n_dist > 0) {
              s.channels.Set(std::string(loop::kChannels[solvers::DisturbanceChannel(
                                 vertical ? LoopKind::kVertical : LoopKind::kRotational)].name),
                             disturbances[d]);
              s.name += "_" + Tag("d", d + 1);
            }
            out.push_back(s);
            where.push_back(base_where[bi] + " with [robust] at " + robust->Where());
          }
        }
      }
    }
  }
  return out;
}

}  // namespace

TuneSpec ReadTuneSpec(const JobTable& root) {
  TuneSpec s;
  s.name = ReadFileSafeName(root, "name");
  s.description = root.String("description", "");
  s.setup.rig = ReadRigSpec(root);

  const JobTable tune = root.Table("tune");
  s.setup.kind = tune.Choice("loop", {"vertical", "rotational"}, "vertical") == "vertical" ? LoopKind::kVertical
                                                                                            : LoopKind::kRotational;
  s.setup.ideal_actuator = tune.Bool("ideal_actuator", false);
  const std::string method = tune.Choice("method", {"least_squares", "requirements"}, "least_squares");
  s.options.derivatives = tune.Choice("derivatives", {"autodiff", "central_differences"}, "autodiff") == "autodiff"
                              ? solvers::Derivatives::kAutomatic
                              : solvers::Derivatives::kCentralDifferences;
  const std::string solver =
      tune.Choice("linear_solver", {"dense_qr", "dense_normal_cholesky", "sparse_normal_cholesky"}, "dense_qr");
  s.options.linear_solver = solver == "dense_qr"                ? solvers::LinearSolver::kDenseQr
                            : solver == "dense_normal_cholesky" ? solvers::LinearSolver::kDenseNormalCholesky
                                                                : solvers::LinearSolver::kSparseNormalCholesky;
  s.options.max_iterations = tune.Int("max_iterations", 50);
  if (s.options.max_iterations < 1 || s.options.max_iterations > 10000) {
    tune.Fail("max_iterations", "must be an integer in 1..10000");
  }
  s.options.function_tolerance = tune.Positive("function_tolerance", 1e-6);
  // A relative change of the cost: at 0.1 a step that lowers the cost by a tenth counts as small,
  // and beyond it every step does (1e300 stopped every run after its first steps as "stalled").
  if (s.options.function_tolerance > 0.1) {
    tune.Fail("function_tolerance", "is a relative change of the cost: expected at most 0.1 (default 1e-6), got " +
                                        FormatNumber(s.options.function_tolerance, 6));
  }
  ReadTuneSolverOptions(root, &s.options, &s.starts);
  const double dt = tune.Positive("dt", 1e-5);
  const double sample_time = tune.Positive("sample_time", 1e-4);
  sim::MultipleOfDt(sample_time, dt, "sample_time", tune.Where("sample_time"));
  const double effort_weight = tune.Positive("effort_weight", 0.0, true);
  s.parameter_table = tune.Has("table") ? tune.Choice("table", {"appendix_b", "appendix_c", "table_10_2"}, "") : "";

  const LoopKind kind = s.setup.kind;
  if (const auto plant = root.OptionalTable("plant")) {
    // The chapter-10 workflow: the controller tuned on a model `derrick identify` fitted to logs.
    if (plant->Choice("type", {"rig", "identified"}, "rig") == "identified") {
      if (kind != LoopKind::kVertical) plant->Fail("type", "an identified model is a plant of the vertical loop");
      if (root.OptionalTable("robust")) plant->Fail("type", "[robust] varies derrick's rig; an identified model has no rig parameters");
      if (root.OptionalTable("schedule")) plant->Fail("type", "[schedule] varies the pipe count; an identified model has none");
      const std::filesystem::path file = plant->InputFile("model_file");
      const std::string model = plant->String("model");
      try {
        s.setup.identified_name = file.string() + ", model '" + model + "'";
        if (IsOeModel(file, model)) {
          const ContinuousTransferFunction tf = ReadSpeedModel(file, model);
          s.setup.identified_numerator = tf.numerator;
          s.setup.identified_denominator = tf.denominator;
        } else {
          // NARX, nonlinear state space, HW, WH: at its own sample time (model::SampledSpeedPlant).
          const SampledSpeedModel sampled = ReadSampledSpeedModel(file, model);
          s.setup.identified_sampled = sampled.start;
          s.setup.identified_sampled_jet = sampled.start_jet;
          s.setup.identified_sample_time = sampled.sample_time;
          sim::MultipleOfDt(sampled.sample_time, dt, "the model's sample time", plant->Where("model"));
        }
      } catch (const InputError& e) {
        plant->Fail(ModelKeyOf(e), e.what());
      }
      s.check_on_rig = plant->Bool("check_on_rig", true);
    }
  }
  // The rig's actuator is simulated unless the plant is an identified model that is not checked on the rig.
  const bool rig_simulated = s.setup.identified_name.empty() || s.check_on_rig;
  if (rig_simulated && !s.setup.ideal_actuator) CheckActuatorStep(root, s.setup.rig.params, dt, tune, "dt");
  s.setup.controller = ReadControllerSpec(root.Table("controller"), kind);
  if (s.setup.controller.type == "none") root.Table("controller").Fail("type", "'none' has nothing to tune");
  const double rig_max = kind == LoopKind::kVertical ? s.setup.rig.params.drawworks_torque_max
                                                     : s.setup.rig.params.top_drive_torque_max;
  s.setup.torque_max = s.setup.controller.torque_max > 0 ? s.setup.controller.torque_max : rig_max;
  std::vector<BoundPlaces> bound_places;
  s.parameters = ReadParameters(root, s, tune, bound_places);
  if (s.starts > 1) {
    try {
      static_cast<void>(solvers::SpreadStartPoints(s.parameters, 1));
    } catch (const InputError& e) {
      root.Table("solver").Fail("starts", e.what());
    }
  }
  for (const auto& p : s.parameters) s.setup.tuned.push_back(p.name);

  std::vector<TuningScenario> base;
  // What [robust] varies, or [schedule] sets, a scenario cannot also fix: its value was replaced
  // without a word (the cost the same with it or without it).
  const auto robust = root.OptionalTable("robust");
  const auto schedule = root.OptionalTable("schedule");
  for (const JobTable& t : root.NonEmptyTableArray("scenario", "a tune job needs at least one [[scenario]]")) {
    // As [robust]: the factors scale derrick's rig, which an identified plant does not have (they
    // were ignored, or failed after the whole tune with no place named).
    for (const char* factor : {"mass_factor", "friction_factor"}) {
      if (!s.setup.identified_name.empty() && t.Has(factor)) {
        t.Fail(factor, "scales derrick's rig; an identified model has no rig parameters (remove it, or tune on [plant] type = \"rig\")");
      }
    }
    for (const auto& [own, varied] : {std::pair{"pipes", "pipes"}, std::pair{"mass_factor", "mass_factors"},
                                      std::pair{"friction_factor", "friction_factors"},
                                      std::pair{"disturbance", "disturbances"}}) {
      if (robust && robust->Has(varied) && t.Has(own)) {
        t.Fail(own, "is varied by [robust] " + std::string(varied) + " (" + robust->Where(varied) +
                        "), which replaces it in every scenario: remove one of them");
      }
    }
    if (schedule && schedule->Has("pipes") && t.Has("pipes")) {
      t.Fail("pipes", "is set by [schedule] pipes (" + schedule->Where("pipes") +
                          "), one operating point each: remove it from the scenario");
    }
    base.push_back(ReadScenario(t, s, dt, sample_time));
    base.back().effort_weight = effort_weight;
    s.scenario_where.push_back(t.Where());
  }
  s.scenarios = ExpandRobust(root, base, kind == LoopKind::kVertical, s.setup.rig.params, s.scenario_where);
  CheckBoundsBuildTheController(s, bound_places);
  for (size_t i = 0; i < s.scenarios.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (s.scenarios[i].name == s.scenarios[j].name) root.Fail("scenario", "two scenarios are named '" + s.scenarios[i].name + "'");
    }
  }

  if (const auto schedule = root.OptionalTable("schedule")) {
    if (root.OptionalTable("robust")) schedule->Fail({}, "[schedule] and [robust] cannot be combined");
    s.schedule_pipes = schedule->Numbers("pipes");
    if (s.schedule_pipes.size() < 2) schedule->Fail("pipes", "a schedule needs at least two operating points");
    for (size_t i = 1; i < s.schedule_pipes.size(); ++i) {
      if (!(s.schedule_pipes[i] > s.schedule_pipes[i - 1])) schedule->Fail("pipes", "must be strictly increasing");
    }
    if (s.schedule_pipes.front() < 0) schedule->Fail("pipes", "pipe counts must be >= 0");
    for (double p : s.schedule_pipes) ReadPipeCount(*schedule, "pipes", p, s.setup.rig.params);
    s.smoothness = schedule->Positive("smoothness", 1.0, true);
    s.compare_linear_solvers = schedule->Bool("compare_linear_solvers", false);
  }

  if (method == "requirements") {
    if (!root.OptionalTable("requirements")) {
      tune.Fail("method", "method = \"requirements\" tunes to a [requirements] table (rise_time, settling_time, "
                          "overshoot, ...): add one");
    }
    const JobTable r = root.Table("requirements");
    RequirementSpec& q = s.requirements;
    q.enabled = true;
    q.rise_time = r.Positive("rise_time", INFINITY);
    q.settling_time = r.Positive("settling_time", INFINITY);
    q.overshoot = r.Positive("overshoot", INFINITY, true);
    q.steady_state_error = r.Positive("steady_state_error", INFINITY, true);
    q.band = r.Positive("settling_band", 0.02);
    q.step_time = r.Positive("step_time", 0.0, true);
    q.algorithm = r.Choice("algorithm", {"cobyla", "bobyqa", "isres", "crs2", "ipopt"}, "cobyla");
    q.max_evaluations = r.Int("max_evaluations", 400);
    if (q.max_evaluations < 1) r.Fail("max_evaluations", "must be >= 1");
    q.seed = r.Int("seed", 1);
    if (s.scenarios.size() != 1) root.Fail("scenario", "requirement tuning takes exactly one step scenario");
    const TuningScenario& step = s.scenarios.front();
    // The step the requirements are about: from the reference at 0 to its value at the end.
    const sim::Signal& reference = solvers::ChannelOf(step, solvers::ReferenceChannel(kind));
    if (reference(step.duration) == reference(0.0)) {
      root.TableArray("scenario").front().Fail(
          "reference", "requirement tuning needs a reference that steps: it is " + FormatNumber(reference(0.0), 6) +
                           " at the start and at the end (" + FormatNumber(step.duration, 6) + " s)");
    }
    // The requirements are measured from step_time: a reference that moves before it would have
    // them measured on a response that has already risen (a rise time of 0, "met"), and one that
    // moves later would have the wait before the step counted in the rise and settling times (the
    // default 0 with a step at 0.1 s reported a settling of 0.134 s for 0.034 s). Left out, it is
    // the sample at which the reference first moves.
    const double start = reference(0.0);
    // Every sample to the first change (FirstSampleBreaking strides over long scenarios and could
    // land a stride late, refusing the step's own time).
    std::optional<double> moves;
    for (int64_t k = 0; !moves && static_cast<double>(k) * step.sample_time < step.duration; ++k) {
      if (reference(static_cast<double>(k) * step.sample_time) != start) moves = static_cast<double>(k) * step.sample_time;
    }
    if (!r.Has("step_time") && moves) q.step_time = *moves;
    if (q.step_time > step.duration - step.sample_time) {  // the solver's own check, located here
      r.Fail("step_time", "at " + FormatNumber(q.step_time, 6) + " s leaves fewer than 2 samples of the response after "
                          "the step (the scenario lasts " + FormatNumber(step.duration, 6) + " s, sampled every " +
                          FormatNumber(step.sample_time, 6) + " s)");
    }
    if (const auto t = FirstSampleBreaking(reference, step.sample_time, q.step_time, [&](double v) { return v == start; })) {
      r.Fail("step_time", "the reference changes at " + FormatNumber(*t, 6) + " s, before step_time = " +
                              FormatNumber(q.step_time, 6) + " s: give the time of the reference's step, or leave it out");
    }
    if (moves && q.step_time < *moves - 0.5 * step.sample_time) {
      r.Fail("step_time", "is " + FormatNumber(q.step_time, 6) + " s, but the reference steps at " + FormatNumber(*moves, 6) +
                              " s: the rise and settling times would count the wait before it; give the step's time, or leave it out");
    }
    // As the step-response measures check them, at their keys.
    solvers::ValidateStepRequirements(q.Bounds(), [&r](const char* key, const std::string& expectation) {
      r.Fail(key, expectation);
    });
    // Requirements the run can check: a rise and a settling within the response after the step
    // (the rules of the bounds themselves are ValidateStepRequirements', above). Otherwise the
    // solve ran to "requirements not met" (exit 1) on what the job asked.
    const double after_step = step.duration - q.step_time;
    for (const auto& [key, value] : {std::pair{"rise_time", q.rise_time}, std::pair{"settling_time", q.settling_time}}) {
      if (std::isfinite(value) && value > after_step) {
        r.Fail(key, FormatNumber(value, 6) + " s is longer than the response the scenario holds after the step (" +
                        FormatNumber(after_step, 6) + " s): it could never be checked");
      }
    }
    if (q.seed < 0) r.Fail("seed", "expected an integer >= 0");
    if (!std::isfinite(q.rise_time) && !std::isfinite(q.settling_time) && !std::isfinite(q.overshoot) &&
        !std::isfinite(q.steady_state_error)) {
      r.Fail({}, "give at least one requirement: rise_time, settling_time, overshoot or steady_state_error");
    }
    if (!s.schedule_pipes.empty()) root.Fail("schedule", "requirement tuning does not schedule gains");
    // Its optimisers are NLopt's and Ipopt's, not the least-squares engine every [solver] key drives:
    // a key there would be ignored.
    if (const std::optional<JobTable> solver = root.OptionalTable("solver")) {
      for (const std::string& key : solver->Keys()) {
        solver->Fail(key, "applies to least-squares tuning, not method = \"requirements\" (its optimiser is "
                          "[requirements] algorithm)");
      }
    }
  } else if (root.OptionalTable("requirements")) {
    root.Table("requirements").Fail({}, "[requirements] needs [tune] method = \"requirements\"");
  }
  return s;
}

std::string TuneHelp() {
  return std::string(
             "Job file keys of `derrick tune JOB.toml` (SI numbers, or strings with units such as \"40 ft/min\"):\n"
             "  name, description\n"
             "[rig]: preset, pipes, convention, inertia_split, [rig.override] (as simulate)\n"
             "[tune]\n"
             "  loop = \"vertical\" (drawworks on the hoist) | \"rotational\" (top drive on a 2-lump string)\n"
             "  method = \"least_squares\" (Levenberg-Marquardt on the ISE, see [solver]) | \"requirements\" (step-response bounds)\n"
             "  table = \"appendix_b\" | \"appendix_c\" | \"table_10_2\": initial values, bounds and scales of the thesis\n"
             "    (a gain written in [controller] is the start instead of the table's initial value)\n"
             "  derivatives = \"autodiff\" | \"central_differences\"; linear_solver = \"dense_qr\" |\n"
             "    \"dense_normal_cholesky\" | \"sparse_normal_cholesky\" (CHOLMOD)\n"
             "  max_iterations = 50; function_tolerance = 1e-6; dt = 1e-5; sample_time = 1e-4 (s);\n"
             "  effort_weight = 0 (rho of rho.integral (u/u_max)^2 dt added to the ISE); ideal_actuator = false\n"
             "  (function_tolerance: 3 accepted steps in a row below it end the run as stalled, not converged)\n"
             "[controller]: as simulate's [controller.*] (type, preset, gains that are not tuned):\n") +
         ControllerHelp() + SolverHelp(true) +
         "[[parameter]] name (a gain key of the controller), initial (default: its value in [controller]), lower,\n"
         "  upper, scale (> 0; the optimiser"
         " works on p/scale), or relative_range = 0.5 for bounds initial.(1 -/+ 0.5). Overrides a table row.\n"
         "  Each bound, and 0 when the box crosses it, must be a value the controller accepts (an ESO's\n"
         "  omega0 > 0, an ADRC's b0 != 0): a box beyond them is refused at its place.\n"
         "[[scenario]] name, duration, analysis_from = 0, pipes (= rig.pipes), weight = 1,\n"
         "  reference (signal: hook speed m/s positive down, or top-drive speed rad/s), target (signal: the\n"
         "  response to track instead of the reference), disturbance (N at the hook or N.m on the top drive),\n"
         "  vertical: initial_hook_position, mass_factor = 1, friction_factor = 1 (plant-only, robust tuning);\n"
         "  rotational: on_bottom = false, hook_speed, rock_stiffness (signals)\n"
         "[plant] type = \"rig\" (default: derrick's model of the [rig]) | \"identified\": the vertical loop's plant is a\n"
         "  model of `derrick identify` (model_file = \"out/<job>/models.json\", relative to this file; model = \"<name>\"),\n"
         "  from the drawworks torque (N.m, deviation from the operating point) to the hook speed (m/s): an OE model in its\n"
         "  continuous form; a NARX, nlss, HW or WH model at its own sample time Ts (a whole number of steps dt: the\n"
         "  torque sampled and held, the speed held between samples; its output must lag its input by a sample, and\n"
         "  an nlss model must be SISO); check_on_rig = true (also simulate the tuned gains on the [rig] model, with\n"
         "  gravity compensation)\n"
         "[robust] pipes = [...], mass_factors = [...], friction_factors = [...],\n"
         "  [[robust.disturbances]] signal = {...}: every scenario at every combination, one gain set\n"
         "[schedule] pipes = [...] (one gain set per pipe count), smoothness = 1 (weight of\n"
         "  sum ((z_i - z_i+1))^2 on the scaled gains), compare_linear_solvers = false\n"
         "[requirements] (method = \"requirements\", one step scenario): step_time = the reference's step, rise_time, settling_time (s),\n"
         "  overshoot, steady_state_error (fractions), settling_band = 0.02, algorithm = \"cobyla\" | \"bobyqa\" |\n"
         "  \"isres\" | \"crs2\" | \"ipopt\" (smooth envelope), max_evaluations = 400, seed = 1\n"
         "Signals:\n" +
         std::string(SignalHelp());
}

}  // namespace derrick::app
