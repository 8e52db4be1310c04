// Issue 18 item 1: every emergency-stop example (examples/estop_*.toml) runs its stop sequence as
// 6.4 defines its category, and the rig stops inside its travel limits (TTL ≤ x ≤ DTL, 6.2).
// What each category must do, from 6.4 (after IEC 60204-32):
//   Cat 0: "immediate removal of power": the drawworks torque falls to zero, the brake sets;
//   Cat 2: "a controlled stop with power left available": the torque stays, no brake, the hook's
//          reference falls no faster than the Cat 2 ramp;
//   Cat 2 brake only: "torque is zeroed ... using the friction brakes";
//   soft trip: a normal stop with power and torque kept, at the normal deceleration.
// The bounds below follow from those definitions and the job's own settings (the ramp's
// deceleration, the brake's set time, the actuator's lag), not from the examples' results.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "apps/support/quiet_run.h"
#include "apps/support/temp_dir.h"
#include "derrick/io/csv_dataset.h"
#include "job/headline.h"
#include "job/job_table.h"
#include "simulate/simulate_job.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

struct StopRun {
  nlohmann::json stop;  ///< cases[0].emergency_stop
  std::string headline;  ///< what the terminal shows
  io::Dataset log;
  const std::vector<double>& Column(const std::string& name) const { return log.Find(name).values; }
  const std::vector<double>& time() const { return log.index; }
};

StopRun RunExample(const std::string& example, const testing::TempDir& tmp) {
  const fs::path out = tmp.path() / example;
  nlohmann::json summary;
  REQUIRE(RunSimulateJob(JobFile::Load(fs::path(DERRICK_SOURCE_DIR) / "examples" / (example + ".toml")),
                         testing::QuietInto(out), &summary) == kExitOk);
  StopRun r;
  r.stop = summary["cases"][0]["emergency_stop"];
  r.headline = SimulateHeadline(summary);
  REQUIRE(r.stop.is_object());
  io::CsvOptions csv;
  csv.index_column = "time";
  r.log = io::ReadCsvDataset(out / "timeseries.csv", csv);
  // The target of the issue, for every example: at rest, inside the travel limits.
  CHECK(r.stop["came_to_rest"].get<bool>());
  CHECK(r.stop["within_travel_limits"].get<bool>());
  return r;
}

// The largest |column| over rows with time in [t0, t1].
double MaxAbs(const StopRun& r, const std::string& name, double t0, double t1) {
  double m = 0.0;
  for (size_t k = 0; k < r.log.rows(); ++k) {
    if (r.time()[k] >= t0 && r.time()[k] <= t1) m = std::max(m, std::abs(r.Column(name)[k]));
  }
  return m;
}

double ValueAt(const StopRun& r, const std::string& name, double t) {
  size_t k = 0;
  while (k + 1 < r.log.rows() && r.time()[k] < t) ++k;
  return r.Column(name)[k];
}

// Cat 0 and brake only: the torque is off from one actuator settling time (5/ωn, ωn = 1e4 rad/s,
// rounded up to 10 ms) after the trigger, and the brake reaches its full capacity after its set
// time (0.3 s), linearly.
void CheckTorqueOffAndBrake(const StopRun& r) {
  const double t = r.stop["trigger_time_s"].get<double>();
  const double end = r.time().back();
  CHECK(MaxAbs(r, "motor_torque", t + 0.01, end) < 1.0);  // N·m, of ~6 kN·m before
  const double full = ValueAt(r, "brake_capacity", end);
  CHECK(full > 0.0);
  CHECK(ValueAt(r, "brake_capacity", t - 0.002) == 0.0);
  CHECK(ValueAt(r, "brake_capacity", t + 0.15) == Approx(0.5 * full).epsilon(0.02));
  CHECK(ValueAt(r, "brake_capacity", t + 0.31) == full);
  // Held: from rest to the end the hook does not move.
  const double rest = t + r.stop["time_to_rest_s"].get<double>();
  CHECK(std::abs(ValueAt(r, "hook_position", end) - ValueAt(r, "hook_position", rest)) < 1e-3);
}

// Cat 2 and soft trip: powered, no brake, and the reference inside the ramp from max(|v|, |vref|).
void CheckControlledRamp(const StopRun& r, double deceleration) {
  const double t = r.stop["trigger_time_s"].get<double>();
  const double end = r.time().back();
  CHECK(MaxAbs(r, "brake_capacity", 0.0, end) == 0.0);
  CHECK(MaxAbs(r, "motor_torque", t, end) > 1e3);  // the drive still holds the load
  const double v0 = std::max(std::abs(ValueAt(r, "hook_speed", t)), std::abs(ValueAt(r, "hook_speed_reference", t)));
  for (size_t k = 0; k < r.log.rows(); ++k) {
    if (r.time()[k] < t + 0.002) continue;  // the logged row at the trigger may precede the sample
    const double bound = std::max(0.0, v0 - deceleration * (r.time()[k] - t)) + 1e-3;
    if (std::abs(r.Column("hook_speed_reference")[k]) > bound) {
      FAIL_CHECK("reference " << r.Column("hook_speed_reference")[k] << " m/s at " << r.time()[k]
                              << " s beyond the ramp's " << bound);
      break;
    }
  }
  // The hook cannot be at rest before its reference reaches standstill (1 mm/s).
  const double speed = std::abs(r.stop["hook_speed_at_trigger_m_per_s"].get<double>());
  CHECK(r.stop["time_to_rest_s"].get<double>() >= (speed - 1e-3) / deceleration - 2e-3);
}

TEST_CASE("6.4 estop examples: Cat 0 by the pushbutton and by a power loss", "[app][simulate][estop][examples]") {
  testing::TempDir tmp;
  const StopRun button = RunExample("estop_cat0_button", tmp);
  CHECK(button.stop["category"] == "category_0");
  CHECK(button.stop["cause"] == "emergency pushbutton pressed");
  CHECK(button.stop["trigger_time_s"].get<double>() == Approx(2.0).margin(1e-4));  // the fault's time, one sample
  CheckTorqueOffAndBrake(button);
  // The terminal says what stopped the rig and how.
  CHECK_THAT(button.headline, Catch::Matchers::Contains("emergency stop (hoist): emergency pushbutton pressed -> category_0") &&
                                  Catch::Matchers::Contains("within the travel limits"));
  const StopRun power = RunExample("estop_cat0_power_loss", tmp);
  CHECK(power.stop["category"] == "category_0");
  CHECK(power.stop["cause"] == "drive power lost");
  CheckTorqueOffAndBrake(power);
  // Lowering with the brake still setting, the load falls first: it ends faster than it was going.
  CHECK(MaxAbs(power, "hook_speed", 2.0, 4.0) > std::abs(power.stop["hook_speed_at_trigger_m_per_s"].get<double>()));
}

TEST_CASE("6.4 estop examples: Cat 2 by a slack cable, a soft trip by a joystick fault", "[app][simulate][estop][examples]") {
  testing::TempDir tmp;
  const StopRun slack = RunExample("estop_cat2_slack_cable", tmp);
  CHECK(slack.stop["category"] == "category_2");
  CHECK(slack.stop["cause"] == "hook load below minimum");
  CheckControlledRamp(slack, 1.0);  // category2_deceleration, m/s^2
  const StopRun soft = RunExample("estop_soft_trip_joystick", tmp);
  CHECK(soft.stop["category"] == "soft_trip");
  CHECK(soft.stop["cause"] == "joystick fault");
  CheckControlledRamp(soft, 0.3);  // soft_trip_deceleration
}

TEST_CASE("6.4 estop examples: Cat 2 brake only by a frozen encoder, by overspeed, by a missed travel stop",
          "[app][simulate][estop][examples]") {
  testing::TempDir tmp;
  const StopRun encoder = RunExample("estop_cat2_brake_only_encoder", tmp);
  CHECK(encoder.stop["category"] == "category_2_brake_only");
  CHECK(encoder.stop["cause"] == "encoder failed");
  // Frozen at 2 s at a steady speed, it can be seen only once the hook slows (from 2.5 s), after
  // 0.2 s of disagreement.
  CHECK(encoder.stop["trigger_time_s"].get<double>() >= 2.5 + 0.2);
  CheckTorqueOffAndBrake(encoder);

  const StopRun overspeed = RunExample("estop_overspeed_escalation", tmp);
  CHECK(overspeed.stop["final_category"] == "category_2_brake_only");
  // Escalated when |v| passed 1.25 VSL (0.762 m/s).
  CHECK(MaxAbs(overspeed, "hook_speed", 2.0, 4.0) > 1.25 * 0.6096);
  // The headline names the first cause with the category it set, then the escalation (it read
  // "hook load below minimum -> category_2_brake_only", the first cause for the later category).
  CHECK_THAT(overspeed.headline, Catch::Matchers::Contains("-> " + overspeed.stop["category"].get<std::string>() + " at ") &&
                                     Catch::Matchers::Contains(", escalated to category_2_brake_only;"));

  const StopRun station = RunExample("estop_station_passed", tmp);
  CHECK(station.stop["category"] == "category_2_brake_only");
  CHECK(station.stop["cause"] == "travel stop passed");
  const double tts = -99.0 * 0.3048;
  CHECK(station.stop["hook_position_at_trigger_m"].get<double>() < tts);
  CheckTorqueOffAndBrake(station);
}

TEST_CASE("6.4 estop example: Cat 2 by a stuck bit while drilling, both drives ramp to rest",
          "[app][simulate][estop][examples]") {
  testing::TempDir tmp;
  const StopRun overload = RunExample("estop_overload_drilling", tmp);
  CHECK(overload.stop["category"] == "category_2");
  CHECK(overload.stop["cause"] == "topdrive torque above limit");
  CHECK(overload.stop["trigger_time_s"].get<double>() >= 2.5);  // not before the bit sticks
  // The top drive's reference falls at 10 rad/s^2 from its speed at the trigger.
  const double t = overload.stop["trigger_time_s"].get<double>();
  const double w0 = std::abs(ValueAt(overload, "rotary_speed_reference", t - 0.002));
  REQUIRE(overload.stop["top_drive_time_to_rest_s"].is_number());
  CHECK(overload.stop["top_drive_time_to_rest_s"].get<double>() >= (w0 - 0.1) / 10.0 - 2e-3);
  CHECK(MaxAbs(overload, "brake_capacity", 0.0, 6.0) == 0.0);
}

}  // namespace
}  // namespace derrick::app
