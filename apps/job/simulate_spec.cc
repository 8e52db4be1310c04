#include "job/simulate_spec.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <complex>
#include <optional>
#include <regex>
#include <sstream>
#include <tuple>

#include "derrick/input_error.h"
#include "job/first_repeat.h"
#include "derrick/loop/plant_channels.h"
#include "derrick/loop/run_case.h"
#include "derrick/loop/stop_supervision.h"
#include "derrick/model/linear_speed_plant.h"
#include "derrick/number_format.h"
#include "derrick/units/units.h"
#include "job/fault_spec.h"
#include "job/model_json.h"
#include "job/sampled_speed_model.h"
#include "job/signal_spec.h"

namespace derrick::app {
using loop::Channel;
using loop::PlantTraits;
using loop::kChannels;
using loop::kChannelCount;
using loop::kSupervisedChannels;
using loop::kOperatorChannels;

namespace {

template <class Traits>
bool Accepts(Channel c) {
  for (Channel a : Traits::kAccepts) {
    if (a == c) return true;
  }
  return false;
}

bool PlantAccepts(const std::string& plant, Channel c) {
  if (plant == "torsional") return Accepts<PlantTraits<model::TorsionalPlant<double>>>(c);
  if (plant == "hoist") return Accepts<PlantTraits<model::HoistPlant<double>>>(c);
  if (plant == "identified") return Accepts<PlantTraits<model::LinearSpeedPlant<double>>>(c);
  return Accepts<PlantTraits<model::DrillingPlant<double>>>(c);
}

using NamedUnits = std::vector<std::pair<std::string, std::string>>;

template <class Plant>
NamedUnits SignalsOf() {
  NamedUnits out;
  for (size_t i = 0; i < Plant::kSignalNames.size(); ++i) out.emplace_back(Plant::kSignalNames[i], Plant::kSignalUnits[i]);
  return out;
}

// The plant outputs a switch may watch, with their SI units.
NamedUnits PlantSignals(const std::string& plant) {
  if (plant == "torsional") return SignalsOf<model::TorsionalPlant<double>>();
  if (plant == "hoist") return SignalsOf<model::HoistPlant<double>>();
  if (plant == "identified") return SignalsOf<model::LinearSpeedPlant<double>>();
  return SignalsOf<model::DrillingPlant<double>>();
}

// Every column the run will log (plant outputs, channels, states, commands), as the case runner
// builds them; plots are checked against this list before anything runs.
NamedUnits LoggedSignals(const SimulateSpec& s) {
  NamedUnits out = PlantSignals(s.plant);
  auto add = [&](const std::string& name, const std::string& unit) {
    for (const auto& [n, u] : out) {
      if (n == name) return;
    }
    out.emplace_back(name, unit);
  };
  for (const auto& c : kChannels) {
    if (s.scenario.Has(std::string(c.name))) add(std::string(c.name), std::string(c.unit));
  }
  if (s.supervision.enabled) {
    for (Channel c : kSupervisedChannels) add(std::string(kChannels[c].name), std::string(kChannels[c].unit));
  }
  if (s.faults.enabled) {
    for (const auto& [name, unit] : loop::kStopLogColumns) add(name, unit);
  }
  if (s.log_states) {
    const int sections = *std::max_element(s.sections.begin(), s.sections.end());
    model::StringOptions o;
    o.elements = sections - 1;
    const model::RigParams p = model::FieldRig();
    if (s.plant == "torsional") {
      const auto plant = model::MakeTorsionalPlant<double>(p, o, {});
      for (int i = 0; i < plant.num_states(); ++i) add(plant.StateName(i), plant.StateUnit(i));
    } else if (s.plant == "hoist") {
      for (int i = 0; i < 4; ++i) add(model::HoistPlant<double>::StateName(i), model::HoistPlant<double>::StateUnit(i));
    } else if (s.plant == "identified" && s.identified_sampled) {
      using Sampled = model::SampledSpeedPlant<double>;
      for (size_t i = 0; i < Sampled::kStateNames.size(); ++i) add(Sampled::kStateNames[i], Sampled::kStateUnits[i]);
    } else if (s.plant == "identified") {
      const model::LinearSpeedPlant<double> plant(s.identified_numerator, s.identified_denominator, s.identified_name);
      for (int i = 0; i < plant.num_states(); ++i) add(plant.StateName(i), plant.StateUnit(i));
    } else {
      const auto plant = model::MakeDrillingPlant<double>(p, o, {});
      for (int i = 0; i < plant.num_states(); ++i) add(plant.StateName(i), plant.StateUnit(i));
    }
  }
  if (!s.top_drive.empty()) add("top_drive_command", "N.m");
  if (!s.drawworks.empty()) add("drawworks_command", "N.m");
  return out;
}

std::string NamesOf(const NamedUnits& list) {
  std::string names;
  for (const auto& [n, u] : list) names += (names.empty() ? "" : ", ") + n;
  return names;
}

const std::string* UnitOf(const NamedUnits& list, const std::string& name) {
  for (const auto& [n, u] : list) {
    if (n == name) return &u;
  }
  return nullptr;
}

// A unit given in the job for a quantity whose SI unit is `si`: known, and of the same dimension.
void CheckUnitAt(const JobTable& t, const std::string& key, const std::string& unit, const std::string& si) {
  try {
    units::CheckSameDimension(unit, si, t.Where(key));
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find(t.Where(key)) != std::string::npos) throw;
    t.Fail(key, what);
  }
}

// With both loops compared their entries pair up by index, and the cases are named by the top
// drive's labels alone.
bool BothLoopsCompared(const SimulateSpec& s) { return s.top_drive.size() > 1 && s.drawworks.size() > 1; }


// A case's part of its file names: the label's letters and digits, and a dot between digits
// ("wn 1.5" -> "wn1.5") and a sign before a digit ("wn 1e-05" -> "wn1e-05", which must not be
// "wn 1e+05"'s tag), so that no label ("../x") can make a name that leaves the folder.
std::string FileTag(std::string_view text) {
  std::string tag;
  for (size_t i = 0; i < text.size(); ++i) {
    const auto ch = static_cast<unsigned char>(text[i]);
    const bool digit_after = i + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[i + 1]));
    const bool digit_before = i > 0 && std::isdigit(static_cast<unsigned char>(text[i - 1]));
    if (std::isalnum(ch) || (ch == '.' && digit_before && digit_after) || ((ch == '-' || ch == '+') && digit_after)) {
      tag += static_cast<char>(ch);
    }
  }
  return tag;
}

// Every decaying mode of the rig plant, linearised in motion, must be one RK4 integrates at dt
// (loop::CasePlantStepLimit): a damping or stiffness override far beyond the rig's makes the run
// diverge, or run to nonsense below the state bound (mud_friction = 1e12 threw the hook 5.7e7 m
// with exit 0). Blamed on the override whose preset value would integrate, else on dt.
void CheckPlantStep(const JobTable& root, const SimulateSpec& s) {
  const JobTable simulation = root.Table("simulation");
  for (const int sections : s.sections) {
    const std::optional<sim::Rk4ModeLimit> limit = loop::CasePlantStepLimit(s, sections);
    if (!limit || limit->largest_step >= s.clock.dt) continue;
    const std::complex<double> mode = limit->mode;
    const std::string message =
        "the " + s.plant + " plant" + (s.plant == "hoist" ? "" : " of " + std::to_string(sections) + " sections") +
        " has a mode at " + FormatNumber(mode.real(), 6) +
        (mode.imag() != 0.0 ? " ± " + FormatNumber(std::abs(mode.imag()), 6) + "i" : std::string()) +
        " 1/s, which RK4 cannot integrate at dt = " + FormatNumber(s.clock.dt, 6) +
        " s (the run would diverge or give nonsense): dt at most " + FormatNumber(sim::ShownStepBelow(limit->largest_step), 3) +
        " s, or damping and stiffness nearer the rig's";
    const auto integrates = [&](const model::RigParams& params) {
      loop::SimulationSetup reverted = s;
      reverted.rig.params = params;
      const std::optional<sim::Rk4ModeLimit> without = loop::CasePlantStepLimit(reverted, sections);
      return without && without->largest_step >= s.clock.dt;
    };
    if (const auto blame = OverrideToBlame(root, s.rig.params, integrates)) blame->first.Fail(blame->second, message);
    simulation.Fail("dt", message);
  }
}

}  // namespace

SimulateSpec ReadSimulateSpec(const JobTable& root) {
  SimulateSpec s;
  s.name = ReadFileSafeName(root, "name");
  s.description = root.String("description", "");
  s.rig = ReadRigSpec(root);

  const JobTable plant = root.Table("plant");
  s.plant = plant.Choice("type", {"torsional", "hoist", "drilling", "identified"}, "torsional");
  if (s.plant == "identified") {
    // A model of `derrick identify` with a controller closed around it (without [controller], the
    // model runs open loop: identified_model_job.h).
    const std::filesystem::path file = plant.InputFile("model_file");
    s.identified_name = plant.String("model");
    try {
      const std::string model = s.identified_name;
      s.identified_name = file.string() + ", model '" + model + "'";
      if (IsOeModel(file, model)) {
        const ContinuousTransferFunction tf = ReadSpeedModel(file, model);
        s.identified_numerator = tf.numerator;
        s.identified_denominator = tf.denominator;
      } else {
        // NARX, nonlinear state space, HW, WH: at its own sample time (model::SampledSpeedPlant).
        const SampledSpeedModel sampled = ReadSampledSpeedModel(file, model);
        s.identified_sampled = sampled.start;
        s.identified_sample_time = sampled.sample_time;
      }
    } catch (const InputError& e) {
      plant.Fail(ModelKeyOf(e), e.what());
    }
  }
  for (int64_t n : plant.IntegerOrIntegers("sections", 2)) {
    if (n < 2 || n > 100001) plant.Fail("sections", "each entry must be an integer in 2 ... 100001 (top drive + BHA, and the elements between)");
    s.sections.push_back(static_cast<int>(n));
  }
  if (s.sections.empty()) plant.Fail("sections", "give a count (e.g. 2) or a list of counts, not an empty list");
  if (const auto twice = FirstRepeat(s.sections)) {
    plant.Fail("sections", std::to_string(*twice) + " is listed twice: each count is one case");
  }
  if ((s.plant == "hoist" || s.plant == "identified") && plant.Has("sections")) {
    plant.Fail("sections", "the " + s.plant + " plant has no drill string");
  }
  s.ideal_actuators = plant.Bool("ideal_actuators", false);
  s.bit.cutting_torque = plant.Bool("cutting_torque", false);
  s.bit.absorber = plant.Bool("absorber", false);
  s.bit.absorber_reaction_on_top = plant.Bool("absorber_reaction_on_top", false);
  s.bit.force_model = plant.Choice("bit_force_model", {"cutting", "cutting_and_friction"}, "cutting") == "cutting"
                          ? model::BitForceModel::kCutting
                          : model::BitForceModel::kCuttingAndFriction;
  s.initial_hook_position = ReadHookPosition(plant, "initial_hook_position");
  s.initial_rotary_speed = plant.Quantity("initial_rotary_speed", "rad/s", 0.0);
  s.wob_manipulation_p = plant.Positive("wob_manipulation_p", 0.0, true);
  if (s.wob_manipulation_p > 0 && s.plant != "torsional") {
    plant.Fail("wob_manipulation_p", "WOB manipulation sets the prescribed hook speed of the torsional plant");
  }
  if (s.wob_manipulation_p > 0 && s.wob_manipulation_p < 1) plant.Fail("wob_manipulation_p", "P must be >= 1 (5.77)");

  const JobTable simulation = root.Table("simulation");
  // Each key is checked where it is written, so the message points at its own line.
  const double dt = simulation.Positive("dt");
  const double duration = simulation.Positive("duration");
  const double sample_time = simulation.Number("sample_time", 1e-3);
  const double log_interval = simulation.Number("log_interval", 1e-3);
  if (dt > duration) {
    simulation.Fail("dt", "dt = " + FormatNumber(dt, 6) + " s is longer than the run (duration = " +
                              FormatNumber(duration, 6) + " s)");
  }
  sim::MultipleOfDt(sample_time, dt, "sample_time", simulation.Where("sample_time"));
  sim::MultipleOfDt(log_interval, dt, "log_interval", simulation.Where("log_interval"));
  // A log interval beyond the run logs its first row alone: timeseries.csv held t = 0 and nothing else.
  if (log_interval > duration) {
    simulation.Fail("log_interval", FormatNumber(log_interval, 6) + " s is longer than the run (duration = " +
                                        FormatNumber(duration, 6) + " s): only the first row would be logged");
  }
  s.clock = sim::MakeClock(dt, duration, sample_time, log_interval, simulation.Where());
  if (s.identified_sampled) {
    sim::MultipleOfDt(s.identified_sample_time, dt, "the identified model's sample time", simulation.Where("dt"));
  }
  s.state_bound = simulation.Positive("state_bound", 1e12);
  if (s.plant != "identified" && !s.ideal_actuators) CheckActuatorStep(root, s.rig.params, dt, simulation, "dt");
  if (s.plant != "hoist" && s.plant != "identified") {
    // The stiffest torsional mode of a string lumped into N sections is ω ≈ 2·N·√(G/ρ)/L (a wave
    // crossing one section); RK4 is stable for ω·dt < 2.78. Beyond it the run diverges within
    // milliseconds (10 000 sections at dt = 1e-4 s on 100 pipes): an unstable configuration,
    // refused here with what would work.
    const double length = std::max(1.0, s.rig.pipes) * s.rig.params.pipe_length + s.rig.params.bha_length;
    const double wave_speed = std::sqrt(s.rig.params.shear_modulus / s.rig.params.steel_density);
    const int most = *std::max_element(s.sections.begin(), s.sections.end());
    const double omega = 2.0 * most * wave_speed / length;
    if (omega * dt > 2.78) {
      std::ostringstream os;
      os << most << " sections (" << 2 * most + 2 << " states, a model of order " << 2 * most + 2 << ") of a " << length << " m string have a torsional mode at about " << omega
         << " rad/s, too fast for RK4 at dt = " << dt << " s (stable below omega*dt = 2.78): use at most "
         << static_cast<int>(2.78 / dt * length / (2.0 * wave_speed)) << " sections, or dt below " << 2.78 / omega << " s";
      plant.Fail("sections", os.str());
    }
  }

  if (const auto scenario = root.OptionalTable("scenario")) {
    // Signals that must stay in a range are checked at the control samples (at most a million, spread).
    const double sample_time = s.clock.dt * static_cast<double>(s.clock.control_every);
    for (int c = 0; c < kChannelCount; ++c) {
      const std::string name(kChannels[c].name);
      if (!scenario->Has(name)) continue;
      if (!PlantAccepts(s.plant, static_cast<Channel>(c))) {
        scenario->Fail(name, "is not an input of the " + s.plant + " plant");
      }
      s.scenario.Set(name, ReadSignal(*scenario, name, kChannels[c].unit));
      if (static_cast<Channel>(c) == Channel::kRockStiffness) {
        CheckRockStiffness(*scenario, name, s.scenario.signals()[static_cast<size_t>(s.scenario.Index(name))],
                           sample_time, s.clock.duration + 0.5 * sample_time);
      }
    }
    for (const JobTable& sw : scenario->TableArray("switch")) {
      sim::LatchedSwitch l;
      l.channel = sw.String("channel");
      int c = -1;
      for (int i = 0; i < kChannelCount; ++i) {
        if (kChannels[i].name == l.channel) c = i;
      }
      if (c < 0 || !s.scenario.Has(l.channel)) sw.Fail("channel", "must name a channel set in [scenario]");
      l.watch = sw.String("watch");
      const NamedUnits watchable = PlantSignals(s.plant);
      const std::string* watch_unit = UnitOf(watchable, l.watch);
      if (!watch_unit) sw.Fail("watch", "unknown signal '" + l.watch + "' (the " + s.plant + " plant has: " + NamesOf(watchable) + ")");
      const bool above = sw.Has("above");
      if (above == sw.Has("below")) sw.Fail({}, "give exactly one of 'above' or 'below'");
      l.rising = above;
      // The threshold is in SI, or "3 rpm" with the unit of the watched plant signal.
      const std::string key = above ? "above" : "below";
      if (sw.TypeOf(key) == "number") {
        l.threshold = sw.Number(key);
      } else {
        std::istringstream is(sw.String(key));
        std::string unit;
        if (!(is >> l.threshold)) sw.Fail(key, "expected a number or \"value unit\"");
        std::getline(is, unit);
        unit.erase(0, unit.find_first_not_of(' '));
        if (!unit.empty()) {
          CheckUnitAt(sw, key, unit, *watch_unit);
          l.threshold = units::ToSi(l.threshold, unit);
        }
      }
      l.then = ReadSignal(sw, "then", kChannels[c].unit);
      // What a switch sets is held to what the channel itself is (a rock of 1e20 Pa was switched in).
      if (static_cast<Channel>(c) == Channel::kRockStiffness) {
        CheckRockStiffness(sw, "then", l.then, sample_time, s.clock.duration + 0.5 * sample_time);
      }
      s.scenario.AddSwitch(std::move(l));
    }
  }

  s.supervision = ReadSupervisionSpec(root, s.rig.params.name == "prototype");
  if (s.supervision.enabled) {
    const std::vector<JobTable> modes = root.Table("supervisor").TableArray("mode");
    for (size_t i = 0; i < modes.size(); ++i) {
      if (s.supervision.modes[i].time >= s.clock.duration) {
        modes[i].Fail("time", FormatNumber(s.supervision.modes[i].time, 6) + " s is not before the run ends at " +
                                  FormatNumber(s.clock.duration, 6) + " s ([simulation] duration): the mode would never run");
      }
    }
    if (s.plant == "torsional") root.Fail("supervisor", "the supervisor drives the drawworks: use the hoist or drilling plant");
    for (Channel c : kSupervisedChannels) {
      if (s.scenario.Has(std::string(kChannels[c].name))) {
        root.Fail("scenario", "'" + std::string(kChannels[c].name) + "' is set by the [supervisor]; remove it from [scenario]");
      }
    }
  } else {
    for (Channel c : kOperatorChannels) {
      if (s.scenario.Has(std::string(kChannels[c].name))) {
        root.Fail("scenario", "'" + std::string(kChannels[c].name) + "' is an operator input of [supervisor], which this job lacks");
      }
    }
  }
  s.faults = ReadFaultSchedule(root, s);
  // [controller.X] is one controller; [[compare.X]] replaces it by one case per entry.
  // [controller] from = "tuned.toml": the controllers of a file `derrick tune` wrote (its tuned
  // gains, or its gain schedule), instead of tables written here; the file stays open while read.
  std::optional<JobTable> controller = root.OptionalTable("controller");
  std::optional<JobFile> gains_file;
  std::optional<JobTable> from_table;  // the job's [controller], which names the gains file
  if (controller && controller->Has("from")) {
    from_table = controller;
    if (controller->Keys().size() > 1) {
      controller->Fail("from", "takes the controllers from a file: give either it or [controller.*] tables, not both");
    }
    const std::filesystem::path from = controller->InputFile("from");
    try {
      gains_file = JobFile::Load(from);
    } catch (const InputError& e) {
      controller->Fail("from", std::string(e.what()) + " (run `derrick tune` first; it writes tuned.toml)");
    }
    const JobTable at = *controller;
    controller = gains_file->root().OptionalTable("controller");
    if (!controller) at.Fail("from", from.string() + " has no [controller] table (expected a tuned.toml of derrick tune)");
    if (controller->Has("from")) controller->Fail("from", "a tuned.toml gives its controllers, it does not take them from another file");
    if (!controller->OptionalTable("top_drive") && !controller->OptionalTable("drawworks")) {
      at.Fail("from", from.string() + " has no [controller.top_drive] or [controller.drawworks] table: no controller to run");
    }
  }
  const auto compare = root.OptionalTable("compare");
  // Built once here as the cases build it, so that a gain its constructor refuses (an observer
  // bandwidth of 0, an unstable loop-shaping design) is blamed on its table before anything runs.
  auto read_controller = [&](const JobTable& t, LoopKind kind) {
    ControllerSpec c = ReadControllerSpec(t, kind, &s.rig);
    const double rig_max =
        kind == LoopKind::kRotational ? s.rig.params.top_drive_torque_max : s.rig.params.drawworks_torque_max;
    for (const int sections : s.sections) {  // a string design quantity depends on the count
      try {
        (void)loop::MakeLoopController(c, LoopContext{kind, s.clock.dt * static_cast<double>(s.clock.control_every),
                                                      c.torque_max > 0 ? c.torque_max : rig_max, &s.rig, sections});
      } catch (const InputError& e) {
        t.Fail({}, e.what() + (s.sections.size() > 1 ? " (at " + std::to_string(sections) + " sections)" : std::string()));
      }
    }
    return c;
  };
  // Each loop's controllers and, for a compared list, the table of each (for its label's place).
  std::vector<JobTable> top_tables, draw_tables;
  auto read_loop = [&](const std::string& loop, LoopKind kind, std::vector<ControllerSpec>& out,
                       std::vector<JobTable>& tables) {
    if (controller) {
      if (const auto t = controller->OptionalTable(loop)) out.push_back(read_controller(*t, kind)), tables.push_back(*t);
    }
    if (compare && compare->Has(loop)) {
      out.clear();
      tables = compare->TableArray(loop);
      for (const JobTable& t : tables) {
        out.push_back(read_controller(t, kind));
        // A compared entry is a case: "none" was dropped from the list without a word (and with
        // both loops compared, the lists then no longer paired up).
        if (out.back().type == "none") {
          t.Fail("type", "\"none\" is no controller to compare: the open loop is a job of its own (its [scenario] torques)");
        }
      }
      if (out.empty()) compare->Fail(loop, "needs at least one [[compare." + loop + "]] entry");
    }
    for (size_t i = out.size(); i-- > 0;) {
      if (out[i].type != "none") continue;
      out.erase(out.begin() + static_cast<std::ptrdiff_t>(i));
      tables.erase(tables.begin() + static_cast<std::ptrdiff_t>(i));
    }
  };
  read_loop("top_drive", LoopKind::kRotational, s.top_drive, top_tables);
  read_loop("drawworks", LoopKind::kVertical, s.drawworks, draw_tables);
  // A key of the gains file that was not read (another type's gains, a table of its own) would be
  // ignored as the job's own unknown keys are not.
  if (gains_file) gains_file->CheckAllKeysUsed();
  if (gains_file && s.top_drive.empty() && s.drawworks.empty()) {
    from_table->Fail("from", "the file's controllers are all type = \"none\": no controller to run");
  }
  // Cases are named by the labels of the loops that vary, as EnumerateCases names them (with both
  // loops compared, by the top drive's alone). A label left to its default (the type) that another
  // entry shares gets the entry's number, "PI 2"; labels written in the job that name the same
  // files are refused.
  const bool both = BothLoopsCompared(s);
  auto name_cases = [&](std::vector<ControllerSpec>& out, const std::vector<JobTable>& tables) {
    std::vector<bool> numbered(out.size(), false);
    for (size_t i = 0; i < out.size(); ++i) {
      for (size_t j = 0; j < out.size() && !tables[i].Has("label"); ++j) {
        if (j != i && FileTag(out[i].label) == FileTag(out[j].label)) numbered[i] = true;
      }
    }
    for (size_t i = 0; i < out.size(); ++i) {
      if (numbered[i]) out[i].label += " " + std::to_string(i + 1);
    }
    for (size_t i = 1; i < out.size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (FileTag(out[i].label) != FileTag(out[j].label)) continue;
        const JobTable& at = tables[i].Has("label") ? tables[i] : tables[j];
        at.Fail("label", "'" + out[i].label + "' and '" + out[j].label + "' name their cases' files alike (files take a "
                         "label's letters and digits): give labels that differ in those");
      }
    }
  };
  if (s.top_drive.size() > 1) name_cases(s.top_drive, top_tables);
  if (s.drawworks.size() > 1 && !both) name_cases(s.drawworks, draw_tables);
  if (compare && compare->Has("top_drive") && compare->Has("drawworks") && s.top_drive.size() != s.drawworks.size()) {
    compare->Fail("top_drive", "when both loops are compared, their entries pair up by index: give as many of each");
  }
  if (compare && compare->Has("shaping_wn")) {
    if (!s.supervision.enabled) compare->Fail("shaping_wn", "the shaping sweep needs a [supervisor]");
    s.shaping_sweep = compare->Numbers("shaping_wn");
    if (s.shaping_sweep.empty()) compare->Fail("shaping_wn", "give at least one wn to sweep");
    for (double w : s.shaping_sweep) {
      if (!(w > 0)) compare->Fail("shaping_wn", "every wn must be > 0");
    }
    if (const auto twice = FirstRepeat(s.shaping_sweep)) {
      compare->Fail("shaping_wn", FormatNumber(*twice, 6) + " is listed twice: each wn is one case");
    }
  }
  if (!s.top_drive.empty() && (s.plant == "hoist" || s.plant == "identified")) {
    // Blamed where the top-drive controllers were given: [compare] top_drive or [controller.top_drive].
    const std::string message = "the " + s.plant + " plant has no top drive";
    if (compare && compare->Has("top_drive")) compare->Fail("top_drive", message);
    const auto controller = root.OptionalTable("controller");
    if (controller && controller->Has("top_drive")) controller->Fail("top_drive", message);
    root.Fail("controller", message);
  }
  if (s.plant == "identified" && s.supervision.enabled) {
    root.Fail("supervisor", "the operator chain drives derrick's hoist; an identified model has no stations or travel limits");
  }
  if (!s.drawworks.empty() && s.plant == "torsional") {
    root.Fail("controller", "the torsional plant has no drawworks (its hook speed is prescribed)");
  }
  if (!s.top_drive.empty() && !s.scenario.Has("rotary_speed_reference") && !s.supervision.enabled) {
    root.Fail("controller", "a top-drive controller needs [scenario] rotary_speed_reference");
  }
  if (!s.drawworks.empty() && !s.scenario.Has("hook_speed_reference") && !s.supervision.enabled) {
    root.Fail("controller", "a drawworks controller needs [scenario] hook_speed_reference");
  }
  // The open-loop commands drive a loop that has no controller; with one they were ignored, and
  // the run was the same as without them.
  for (const auto& [channel, controllers, loop] : {std::tuple{"top_drive_torque", &s.top_drive, "top-drive"},
                                                   std::tuple{"drawworks_torque", &s.drawworks, "drawworks"}}) {
    if (controllers->empty() || !s.scenario.Has(channel)) continue;
    root.Table("scenario").Fail(channel, std::string("is the open-loop ") + loop + " command, which the " + loop +
                                             " controller replaces (it would be ignored): remove it, or the controller");
  }

  std::vector<JobTable> plot_tables;
  if (const auto output = root.OptionalTable("output")) {
    s.log_states = output->Bool("states", false);
    for (const JobTable& p : output->TableArray("plot")) {
      PlotRequest r;
      r.file = p.String("file");
      if (!std::regex_match(r.file, std::regex("[A-Za-z0-9_-]+"))) p.Fail("file", "must be a plain base name");
      for (size_t i = 0; i < s.plots.size(); ++i) {
        if (s.plots[i].file == r.file) {
          p.Fail("file", "'" + r.file + "' is also the file of the plot at " + plot_tables[i].Where("file") +
                             ": one would overwrite the other");
        }
      }
      r.title = p.String("title", r.file);
      r.signals = p.Strings("signals");
      r.unit = p.String("unit", "");
      r.overlay_cases = p.Bool("overlay_cases", false);
      plot_tables.push_back(p);
      s.plots.push_back(std::move(r));
    }
  }
  // Every plotted signal must be logged, in a unit of its dimension.
  const NamedUnits logged = LoggedSignals(s);
  for (size_t i = 0; i < s.plots.size(); ++i) {
    const PlotRequest& r = s.plots[i];
    const JobTable& p = plot_tables[i];
    if (r.signals.empty()) p.Fail("signals", "must name at least one signal");
    if (r.overlay_cases && r.signals.size() != 1) p.Fail("signals", "an overlay_cases plot takes exactly one signal");
    for (const std::string& sig : r.signals) {
      const std::string* unit = UnitOf(logged, sig);
      if (!unit) p.Fail("signals", "unknown signal '" + sig + "' (this job logs: " + NamesOf(logged) + ")");
      if (!r.unit.empty()) CheckUnitAt(p, "unit", r.unit, *unit);
    }
  }
  if (const auto analysis = root.OptionalTable("analysis")) {
    s.analysis_from = analysis->Positive("from", 0.0, true);
    if (s.analysis_from >= s.clock.duration) {
      analysis->Fail("from", FormatNumber(s.analysis_from, 6) + " s is at or after the end of the run (duration = " +
                                 FormatNumber(s.clock.duration, 6) + " s): the statistics would have no samples");
    }
    // The statistics read the logged rows: at least two after `from` (one log_interval before the
    // end left none, and mean, max and severity came out 0 with exit 0).
    const double last_row = s.clock.TimeAt((s.clock.LoggedRows() - 1) * s.clock.log_every);
    const double log_interval = s.clock.TimeAt(s.clock.log_every);
    if (s.analysis_from > last_row - log_interval) {
      analysis->Fail("from", FormatNumber(s.analysis_from, 6) + " s leaves fewer than two logged rows before the end (the last at " +
                                 FormatNumber(last_row, 6) + " s, every " + FormatNumber(log_interval, 6) +
                                 " s): the statistics would have nothing to average");
    }
  }
  // Every figure's file, as SimulateFigures names them (the plot's file, the case's suffix, a
  // _steady zoom), once: a per-case plot "a" of a case "CPID" and an overlay plot "a_CPID" both
  // wrote a_CPID.png, and one figure was lost.
  if (!s.plots.empty()) {
    const std::vector<CaseSpec> cases = EnumerateCases(s);
    std::map<std::string, size_t> owner;
    constexpr size_t kMeasureFigure = static_cast<size_t>(-1);
    if (cases.size() >= 2) owner = {{kHookIseByCaseFile, kMeasureFigure}, {kTopDriveIseByCaseFile, kMeasureFigure}};
    for (size_t i = 0; i < s.plots.size(); ++i) {
      const PlotRequest& r = s.plots[i];
      std::vector<std::string> names;
      const bool overlaid = r.overlay_cases && cases.size() >= 2;
      if (overlaid) names = {r.file, r.file + "_steady"};
      // Three or more overlaid cases: their tracking errors in small multiples too (SimulateFigures).
      if (overlaid && cases.size() >= 3) names.insert(names.end(), {r.file + "_error_by_case", r.file + "_error_by_case_steady"});
      if (!overlaid || cases.size() >= 3) {
        for (const CaseSpec& c : cases) {
          names.push_back(r.file + c.file_suffix);
          names.push_back(r.file + "_steady" + c.file_suffix);
        }
      }
      for (const std::string& n : names) {
        const auto [it, fresh] = owner.emplace(n, i);
        if (!fresh && it->second == kMeasureFigure) {
          plot_tables[i].Fail("file", "'" + r.file + "' makes the figure " + n +
                                          ".png, the name of the job's own figure of every case's ISE: choose another name");
        }
        if (!fresh && it->second != i) {
          plot_tables[i].Fail("file", "'" + r.file + "' makes the figure " + n + ".png, which the plot at " +
                                          plot_tables[it->second].Where("file") +
                                          " makes too (a case's label is added to the file): one would overwrite the other");
        }
      }
    }
  }
  if (root.Has("notes")) s.reference_notes = root.Strings("notes");
  CheckPlantStep(root, s);
  return s;
}

std::vector<CaseSpec> EnumerateCases(const SimulateSpec& s) {
  std::vector<CaseSpec> cases;
  const bool no_string = s.plant == "hoist" || s.plant == "identified";
  const std::vector<int> sections = no_string ? std::vector<int>{2} : s.sections;
  // Compared controllers: both loops compared pair up by index (Tables 9.2-9.3 put one controller
  // type on both loops); one loop compared varies alone.
  std::vector<std::pair<const ControllerSpec*, const ControllerSpec*>> pairs;
  const bool both = BothLoopsCompared(s);
  const size_t nt = std::max<size_t>(1, s.top_drive.size()), nd = std::max<size_t>(1, s.drawworks.size());
  for (size_t i = 0; i < nt; ++i) {
    for (size_t j = 0; j < nd; ++j) {
      if (both && i != j) continue;
      pairs.emplace_back(s.top_drive.empty() ? nullptr : &s.top_drive[i], s.drawworks.empty() ? nullptr : &s.drawworks[j]);
    }
  }
  const std::vector<double> sweep = s.shaping_sweep.empty() ? std::vector<double>{0.0} : s.shaping_sweep;
  const size_t count = sections.size() * pairs.size() * sweep.size();
  for (int n : sections) {
    for (const auto& [top, draw] : pairs) {
      for (double wn : sweep) {
        CaseSpec c;
        c.sections = n;
        c.top_drive = top;
        c.drawworks = draw;
        c.shaping_wn = wn;
        std::vector<std::string> parts;
        if (sections.size() > 1) parts.push_back(std::to_string(n) + " sections");
        if (both) {
          parts.push_back(top->label);
        } else {
          if (s.top_drive.size() > 1) parts.push_back(top->label);
          if (s.drawworks.size() > 1) parts.push_back(draw->label);
        }
        if (wn > 0) {
          std::ostringstream os;
          os.precision(12);  // 1.0 and 1.0000001 were both "wn 1", and shared one file
          os << "wn " << wn;
          parts.push_back(os.str());
        }
        for (const auto& p : parts) c.label += (c.label.empty() ? "" : ", ") + p;
        if (c.label.empty()) c.label = no_string ? s.plant : std::to_string(n) + " sections";
        if (count > 1) {
          for (const auto& p : parts) c.file_suffix += '_' + FileTag(p);
        }
        cases.push_back(std::move(c));
      }
    }
  }
  return cases;
}

ResourceEstimate EstimateSimulateResources(const SimulateSpec& spec, const std::vector<CaseSpec>& cases,
                                           const JobTable& root) {
  ResourceEstimate e;
  const std::optional<JobTable> simulation = root.OptionalTable("simulation");
  const std::string where = simulation ? simulation->Where(simulation->Has("log_interval") ? "log_interval" : "duration")
                                       : root.Where();
  e.steps_where = simulation ? simulation->Where(simulation->Has("dt") ? "dt" : "duration") : root.Where();
  double logged = 0;
  for (const CaseSpec& c : cases) {
    // About 20 signals a row (speeds, torques, forces, references, supervisor state; 13 to 19 in
    // the examples), and every lump's two states with log_states. Every case's log is kept for
    // the overlay plots.
    const double channels = 24.0 + (spec.log_states ? 2.0 * (c.sections + 1) + 4.0 : 0.0);
    logged += static_cast<double>(spec.clock.LoggedRows()) * channels * 8.0;
    e.steps += static_cast<double>(spec.clock.steps);
  }
  e.Add("logged signals (duration / log_interval rows)", logged, where);
  return e;
}

}  // namespace derrick::app
