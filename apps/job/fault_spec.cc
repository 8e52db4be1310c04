#include "job/fault_spec.h"

#include <array>
#include <cmath>

#include "derrick/model/drawworks_brake.h"
#include "derrick/number_format.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/supervisor/travel_stations.h"
#include "derrick/units/units.h"

namespace derrick::app {
namespace {

using supervisor::EmergencyCondition;
using supervisor::StopCategory;

// The job-file name of each condition (EmergencyCondition order).
constexpr std::array<const char*, supervisor::kNumEmergencyConditions> kConditionKeys = {
    "emergency_button",        "hook_load_low",         "topdrive_torque_high", "mud_delta_p_change",
    "torque_transfer_failure", "lowering_while_hoisting", "encoder_failure",    "load_cell_failure",
    "speed_not_following",     "joystick_fault",        "power_loss",           "overspeed",
    "station_passed"};

const std::vector<std::string> kCategoryNames = {"none", "soft_trip", "category_2", "category_2_brake_only",
                                                 "category_0"};

// The time of the run's last controller sample, where the stop chart looks at the faults for the
// last time: a fault after it (inside the last step, 3.99995 s in a 4 s run) never acts.
double LastSample(const sim::SimulationClock& c) {
  return c.TimeAt(((c.steps - 1) / c.control_every) * c.control_every);
}

// A fault's time: at or after 0, and before the run's end, where it would never act (a silent
// no-op); one the stop chart alone reads (`chart_only`: a button, a power loss, a sensor), at or
// before the last controller sample too. A force or a torque acts on the plant at every step.
void CheckFaultTime(const JobTable& t, const char* key, double time, const sim::SimulationClock& clock, bool chart_only) {
  if (!(std::isfinite(time) && time >= 0.0)) t.Fail(key, "expected a time >= 0 s");
  if (!(time < clock.duration)) {
    t.Fail(key, "at " + FormatNumber(time, 6) + " s, not before the run ends at " + FormatNumber(clock.duration, 6) +
                    " s ([simulation] duration): the fault would never act");
  }
  if (chart_only && time > LastSample(clock) * (1.0 + 1e-12)) {
    t.Fail(key, "at " + FormatNumber(time, 9) + " s, after the run's last controller sample at " +
                    FormatNumber(LastSample(clock), 9) + " s ([simulation] duration, sample_time): the fault would never act");
  }
}

// A fault given as a time ("12 s" or 12), or as a table with its time and its size.
loop::TimedFault ReadTimed(const JobTable& t, const char* key, const char* size_key, const char* size_unit,
                           const sim::SimulationClock& clock) {
  loop::TimedFault f;
  if (!t.Has(key)) return f;
  if (!size_key) {
    f.time = t.Quantity(key, "s");
    CheckFaultTime(t, key, f.time, clock, true);
  } else {
    const JobTable e = t.Table(key);
    f.time = e.Quantity("time", "s");
    CheckFaultTime(e, "time", f.time, clock, false);
    f.amount = size_unit ? e.Quantity(size_key, size_unit) : e.Number(size_key);
    if (!(std::isfinite(f.amount) && f.amount > 0.0)) e.Fail(size_key, "expected a value > 0");
  }
  return f;
}

}  // namespace

loop::FaultSchedule ReadFaultSchedule(const JobTable& root, const loop::SimulationSetup& s) {
  loop::FaultSchedule f;
  const auto faults = root.OptionalTable("faults");
  const auto stops = root.OptionalTable("emergency_stops");
  if (!faults && !stops) return f;
  f.enabled = true;
  const JobTable& where = faults ? *faults : *stops;
  if (s.plant != "hoist" && s.plant != "drilling") {
    where.Fail({}, "the emergency stops act on derrick's drawworks: use the hoist or drilling plant (this job has '" +
                       s.plant + "')");
  }
  if (s.clock.dt > model::kMaxBrakeStep) {
    root.Table("simulation").Fail("dt", "the emergency stops' brake model holds the hook only with steps up to 2.5 ms "
                                        "(drawworks_brake.h): lower dt");
  }
  if (faults) {
    const JobTable& t = *faults;
    const sim::SimulationClock& d = s.clock;
    f.emergency_button = ReadTimed(t, "emergency_button", nullptr, nullptr, d);
    f.power_loss = ReadTimed(t, "power_loss", nullptr, nullptr, d);
    f.joystick_fault = ReadTimed(t, "joystick_fault", nullptr, nullptr, d);
    f.station_passed = ReadTimed(t, "station_passed", nullptr, nullptr, d);
    f.overload = ReadTimed(t, "overload", "torque", "N.m", d);
    f.slack_cable = ReadTimed(t, "slack_cable", "force", "N", d);
    f.overspeed = ReadTimed(t, "overspeed", "torque_loss", nullptr, d);
    if (f.overspeed.amount > 1.0) t.Table("overspeed").Fail("torque_loss", "expected the share of the drive's torque lost, in (0, 1]");
    if (t.Has("sensor_freeze")) {
      const JobTable e = t.Table("sensor_freeze");
      f.sensor_freeze.time = e.Quantity("time", "s");
      CheckFaultTime(e, "time", f.sensor_freeze.time, d, true);
      const std::string sensor = e.Choice("sensor", {"hook_position", "hook_speed", "hook_load"}, "hook_speed");
      f.frozen = sensor == "hook_position" ? loop::FrozenSensor::kHookPosition
                 : sensor == "hook_speed"  ? loop::FrozenSensor::kHookSpeed
                                           : loop::FrozenSensor::kHookLoad;
    }
    if (f.overload.Injected() && s.plant != "drilling") t.Fail("overload", "a torque on the top drive needs the drilling plant");
    // A stuck bit holds the string back with at most what it can twist off; 100 times the top
    // drive's torque is far beyond that (1e12 N.m spun the top drive at -5.6e9 rad/s, exit 0).
    const double most_overload = 100.0 * s.rig.params.top_drive_torque_max;
    if (f.overload.Injected() && std::abs(f.overload.amount) > most_overload) {
      t.Table("overload").Fail("torque", FormatNumber(f.overload.amount, 6) + " N.m is beyond 100 times the top drive's torque (" +
                                             FormatNumber(most_overload, 6) + " N.m): no stuck bit holds the string back that hard");
    }
    if (f.station_passed.Injected() && !s.supervision.enabled) {
      t.Fail("station_passed", "the travel-station chart is the [supervisor]'s: add a [supervisor] table");
    }
    if (f.station_passed.Injected() && s.supervision.stations == "none") {
      t.Fail("station_passed", "the [supervisor] has no travel stations (stations = \"none\"): the fault would act on nothing");
    }
  }

  // Defaults from the job: a brake that holds twice the hook's load at the start; thresholds around
  // the load and speeds of this job. The thesis gives the chart's conditions but none of these numbers.
  const model::RigParams& p = s.rig.params;
  const model::HoistPlant<double> hoist = model::MakeHoistPlant<double>(p, s.rig.pipes);
  const double hook_weight = hoist.motion().LoadAt(s.initial_hook_position).submerged_weight;
  const bool prototype = p.name == "prototype";
  const double vsl = s.supervision.enabled ? s.supervision.vsl_max : (prototype ? 8.0 : 120.0) * units::kFeetPerMinute;
  supervisor::EmergencyStopsParams& e = f.stops;
  e.min_hook_load = 0.5 * hook_weight;
  e.topdrive_torque_limit = 0.9 * p.top_drive_torque_max;
  e.overspeed_limit = 1.25 * vsl;
  const std::string stations = s.supervision.enabled ? s.supervision.stations : (prototype ? "prototype" : "field");
  if (stations != "none") {
    const supervisor::TravelStationsParams st =
        stations == "prototype" ? supervisor::PrototypeTravelStations() : supervisor::FieldTravelStations();
    e.top_stop = st.tts;
    e.bottom_stop = st.dts;
    f.top_limit = st.ttl;
    f.bottom_limit = st.dtl;
  }
  // A set-down takes at most the hook's whole load off the cable; more would push the hook up.
  if (f.slack_cable.Injected() && f.slack_cable.amount > hook_weight) {
    faults->Table("slack_cable").Fail("force", FormatNumber(f.slack_cable.amount, 6) + " N is more than the hook's load at the start (" +
                                                   FormatNumber(hook_weight, 6) + " N), all a string setting down can take off the cable");
  }
  const double holding = hoist.motion().StaticDrumTorque(s.initial_hook_position, 0.0);
  f.brake_capacity = 2.0 * holding;
  if (stops) {
    const JobTable& t = *stops;
    f.brake_capacity = t.Quantity("brake_torque", "N.m", f.brake_capacity);
    if (!(f.brake_capacity > 0.0)) t.Fail("brake_torque", "expected a torque > 0 N.m at the drum");
    // Brakes are sized at two to three times the holding torque; 100 times bounds the stiffness of
    // the brake's dry friction that RK4 meets (1e12 N.m threw the hook 2e6 m with exit 0).
    if (f.brake_capacity > 100.0 * holding) {
      t.Fail("brake_torque", FormatNumber(f.brake_capacity, 6) + " N.m is beyond 100 times the drum torque that holds the hook (" +
                                 FormatNumber(holding, 6) + " N.m): a brake is sized at 2 ... 3 times it");
    }
    f.brake_set_time = t.Quantity("brake_set_time", "s", f.brake_set_time);
    if (!(f.brake_set_time >= 0.0)) t.Fail("brake_set_time", "expected a time >= 0 s");
    f.top_drive_deceleration = t.Positive("top_drive_deceleration", f.top_drive_deceleration);
    e.min_hook_load = t.Quantity("min_hook_load", "N", e.min_hook_load);
    e.topdrive_torque_limit = t.Quantity("topdrive_torque_limit", "N.m", e.topdrive_torque_limit);
    if (!(e.topdrive_torque_limit > 0.0)) t.Fail("topdrive_torque_limit", "expected a torque > 0 N.m");
    e.overspeed_limit = t.Quantity("overspeed_limit", "m/s", e.overspeed_limit);
    e.following_tolerance = t.Quantity("following_tolerance", "m/s", e.following_tolerance);
    e.following_time = t.Quantity("following_time", "s", e.following_time);
    e.category2_deceleration = t.Quantity("category2_deceleration", "m/s2", e.category2_deceleration);
    e.soft_trip_deceleration = t.Quantity("soft_trip_deceleration", "m/s2", e.soft_trip_deceleration);
    e.station_pass_speed = t.Quantity("station_pass_speed", "m/s", e.station_pass_speed);
    f.encoder_tolerance = t.Quantity("encoder_tolerance", "m/s", f.encoder_tolerance);
    if (!(f.encoder_tolerance > 0.0 && std::isfinite(f.encoder_tolerance))) t.Fail("encoder_tolerance", "expected a speed > 0");
    f.load_cell_tolerance = t.Quantity("load_cell_tolerance", "N", f.load_cell_tolerance);
    if (!(f.load_cell_tolerance >= 0.0 && std::isfinite(f.load_cell_tolerance))) {
      t.Fail("load_cell_tolerance", "expected a force >= 0 (0: 10 % of the first line pull)");
    }
    f.sensor_check_time = t.Quantity("sensor_check_time", "s", f.sensor_check_time);
    if (!(f.sensor_check_time >= 0.0 && std::isfinite(f.sensor_check_time))) t.Fail("sensor_check_time", "expected a time >= 0 s");
    if (const auto c = t.OptionalTable("categories")) {
      for (int i = 0; i < supervisor::kNumEmergencyConditions; ++i) {
        const std::string name = c->Choice(kConditionKeys[i], kCategoryNames, kCategoryNames[static_cast<int>(e.category[i])]);
        for (size_t k = 0; k < kCategoryNames.size(); ++k) {
          if (kCategoryNames[k] == name) e.category[i] = static_cast<StopCategory>(k);
        }
      }
    }
    // A hook load is >= 0; the library's -inf (the check off) is no job's value.
    if (!(e.min_hook_load >= 0.0)) t.Fail("min_hook_load", "expected a force >= 0 N, got " + FormatNumber(e.min_hook_load, 6));
    // At or above the hook's load at the start the chart trips at t = 0, before any fault acts.
    if (e.min_hook_load >= hook_weight) {
      t.Fail("min_hook_load", FormatNumber(e.min_hook_load, 6) + " N is not below the hook's load at the start (" +
                                  FormatNumber(hook_weight, 6) + " N): the stop would trip at t = 0 s, before any fault");
    }
    // The top drive's torque limit and speed keys act only where there is a top drive.
    if (s.plant != "drilling") {
      for (const char* key : {"topdrive_torque_limit", "top_drive_deceleration"}) {
        if (t.Has(key)) t.Fail(key, "is the top drive's: it needs the drilling plant ([plant] type = \"drilling\")");
      }
    }
    // Above what the top drive can deliver the check never trips: an overload fault could not act.
    if (e.topdrive_torque_limit >= p.top_drive_torque_max) {
      t.Fail("topdrive_torque_limit", FormatNumber(e.topdrive_torque_limit, 6) + " N.m is not below the top drive's maximum (" +
                                          FormatNumber(p.top_drive_torque_max, 6) + " N.m): the check would never trip");
    }
    // The same for the hook speed: a limit beyond what any drawworks hoists at (10 m/s) never trips.
    if (t.Has("overspeed_limit") && !(e.overspeed_limit > 0.0 && e.overspeed_limit <= 10.0)) {
      t.Fail("overspeed_limit", "expected a hook speed in (0, 10] m/s (1968.5 ft/min), got " + FormatNumber(e.overspeed_limit, 6) + " m/s");
    }
    // EmergencyStopsParams::Validate's rules, at the job's key where it has the field, else at
    // the table.
    e.Validate([&t](const char* field, const std::string& expectation) {
      t.Fail(t.Has(field) ? std::string_view(field) : std::string_view(), std::string(field) + " " + expectation);
    });
  }
  return f;
}

std::string FaultsHelp() {
  std::string conditions;
  for (const char* k : kConditionKeys) conditions += std::string(conditions.empty() ? "" : ", ") + k;
  return "[faults]   faults injected into the case (hoist and drilling plants); each starts at its time and stays\n"
         "  emergency_button = 12 (s)    the operator presses the pushbutton            -> emergency_button\n"
         "  power_loss = 12 (s)          the drawworks drive loses its power            -> power_loss\n"
         "  joystick_fault = 12 (s)      the joystick reports its fault state (10.2.1)  -> joystick_fault\n"
         "  overload = {time, torque}    N.m against the top drive: a stuck bit (drilling plant) -> topdrive_torque_high\n"
         "  slack_cable = {time, force}  N lifting the hook's load: the string sets down -> hook_load_low\n"
         "  overspeed = {time, torque_loss}  share (0, 1] of the drawworks torque lost unnoticed -> overspeed\n"
         "  station_passed = 12 (s)      the travel-station chart's position input freezes -> station_passed\n"
         "  sensor_freeze = {time, sensor = \"hook_speed\" | \"hook_position\" | \"hook_load\"} -> encoder_failure / load_cell_failure\n"
         "[emergency_stops]   the chart of 6.4 (the thesis gives its conditions, not these numbers: derrick's defaults)\n"
         "  brake_torque = twice the drum torque that holds the hook at the start (N.m at the drum),\n"
         "  brake_set_time = 0.3 s (linear rise)\n"
         "  top_drive_deceleration = 10 rad/s^2 (the top drive's reference ramps to 0 in every stop)\n"
         "  min_hook_load = 50 % of the hook's weight at the start (N), topdrive_torque_limit = 90 % of its maximum (N.m),\n"
         "  overspeed_limit = 1.25 * vsl_max (m/s), following_tolerance = off (m/s), following_time = 0.2 s,\n"
         "  category2_deceleration = 1 m/s^2, soft_trip_deceleration = 0.3 m/s^2, station_pass_speed = 0.05 m/s,\n"
         "  encoder_tolerance = 0.05 m/s, load_cell_tolerance = 10 % of the first line pull (N), sensor_check_time = 0.2 s\n"
         "  [emergency_stops.categories] <condition> = \"none\" | \"soft_trip\" | \"category_2\" | \"category_2_brake_only\" |\n"
         "    \"category_0\"; conditions: " + conditions + "\n"
         "  Soft trip and Cat 2 ramp the hook-speed reference to 0; Cat 2 brake only zeroes the drawworks torque and\n"
         "  sets the brake; Cat 0 removes the power and sets the brake.\n";
}

}  // namespace derrick::app
