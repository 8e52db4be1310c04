#include "job/supervision_spec.h"

#include "derrick/supervisor/operation_modes.h"
#include "derrick/number_format.h"
#include "derrick/units/units.h"

namespace derrick::app {

SupervisionSpec ReadSupervisionSpec(const JobTable& root, bool prototype) {
  SupervisionSpec s;
  const auto t = root.OptionalTable("supervisor");
  if (!t) return s;
  s.enabled = true;
  s.stations = t->Choice("stations", {"field", "prototype", "none"}, prototype ? "prototype" : "field");
  s.vsl_max = t->Quantity("vsl_max", "m/s", (prototype ? 8.0 : 120.0) * units::kFeetPerMinute);
  // A speed limit a drawworks can have: > 0 and at most 10 m/s (1968.5 ft/min; field drawworks hoist
  // at 1 ... 3 m/s). 0 was refused by the joystick with no place named, 1e300 gave references of 1e189.
  if (!(s.vsl_max > 0.0 && s.vsl_max <= 10.0)) {
    t->Fail("vsl_max", "expected a hook speed limit in (0, 10] m/s (1968.5 ft/min), got " + FormatNumber(s.vsl_max, 6) + " m/s");
  }
  s.shaper_wn = t->Positive("shaping_wn", 100.0);
  s.shaper_zeta = t->Positive("shaping_zeta", 1.0);
  s.rotary_shaper_wn = t->Positive("rotary_shaping_wn", 20.0, true);
  s.dwt = t->Quantity("dwt", "s", prototype ? supervisor::kPrototypeDrawworksWaitTime
                                            : supervisor::kFieldDrawworksWaitTime);
  if (s.dwt < 0) t->Fail("dwt", "must be >= 0");
  s.forward_hoists = t->Bool("forward_hoists", false);
  // An empty list of mode changes ran as the default TVC at 0 s without a word.
  const std::vector<JobTable> mode_changes =
      t->Has("mode") ? t->NonEmptyTableArray("mode", "[[supervisor.mode]] lists the mode changes: give at least one, or leave it out for TVC from 0 s")
                     : std::vector<JobTable>{};
  for (const JobTable& m : mode_changes) {
    // A mode change is its mode: one left out ran as TVC without a word.
    if (!m.Has("mode")) m.Fail({}, "a [[supervisor.mode]] change needs its mode: \"idle\", \"TPC\", \"TVC\", \"DVC\", \"RVC\" or \"BRVC\"");
    SupervisionSpec::ModeChange c{m.Positive("time", std::nullopt, true),
                                  m.Choice("mode", {"idle", "TPC", "TVC", "DVC", "RVC", "BRVC"}, "TVC")};
    if (!s.modes.empty() && c.time < s.modes.back().time) m.Fail("time", "mode changes must be in time order");
    s.modes.push_back(c);
  }
  if (s.modes.empty()) s.modes.push_back({0.0, "TVC"});
  s.wob_limiter = t->Choice("wob_limiter", {"none", "rop", "rpm", "rpm_then_rop"}, "none");
  s.wob_max = t->Quantity("wob_max", "N", s.wob_max);
  s.omega_max = t->Quantity("omega_max", "rad/s", s.omega_max);
  // The limiter's set-points, as a rig has them: a WOB up to 1e7 N (1000 t) and a rotary speed up to
  // 100 rad/s (955 rpm). 0 was refused by the limiter without a place; 1e300 ran.
  if (!(s.wob_max > 0.0 && s.wob_max <= 1e7)) {
    t->Fail("wob_max", "expected a WOB in (0, 1e7] N, got " + FormatNumber(s.wob_max, 6) + " N");
  }
  if (!(s.omega_max > 0.0 && s.omega_max <= 100.0)) {
    t->Fail("omega_max", "expected a rotary speed in (0, 100] rad/s (955 rpm), got " + FormatNumber(s.omega_max, 6) + " rad/s");
  }
  s.wob_limiter_gain = t->Positive("wob_limiter_gain", 1.0);
  if (s.wob_limiter_gain >= 2.0) t->Fail("wob_limiter_gain", "must be in (0, 2)");
  s.wob_limiter_as_printed = t->Bool("wob_limiter_as_printed", false);
  s.autonomous = t->Choice("autonomous", {"none", "rop", "wob1", "wob2"}, "none");
  s.wob_setpoint = t->Quantity("wob_setpoint", "N", s.wob_setpoint);
  s.wob_start_speed = t->Quantity("wob_start_speed", "m/s", 0.0);
  if (s.wob_start_speed < 0.0) t->Fail("wob_start_speed", "expected a speed >= 0");
  if (s.autonomous != "none" && s.wob_limiter != "none") {
    t->Fail("autonomous", "choose either an autonomous mode or a WOB limiter");
  }
  // Keys of a mode the job does not run would be read and ignored.
  if (s.autonomous != "wob1" && s.autonomous != "wob2") {
    for (const char* key : {"wob_setpoint", "wob_start_speed"}) {
      if (t->Has(key)) t->Fail(key, "is the WOB mode's (8.2): it needs autonomous = \"wob1\" or \"wob2\"");
    }
  }
  if (s.wob_limiter == "none") {
    for (const char* key : {"wob_max", "omega_max", "wob_limiter_gain", "wob_limiter_as_printed"}) {
      if (t->Has(key)) t->Fail(key, "is the WOB limiter's (10.15)-(10.17): it needs a wob_limiter (rop, rpm, rpm_then_rop)");
    }
  }
  return s;
}

std::string SupervisionHelp() {
  return "[supervisor]   the operator chain of chapters 4-6 in front of the speed loops (hoist and drilling plants)\n"
         "  stations = \"field\" | \"prototype\" | \"none\"   TTL/TTS/DTS/DTL of parameters.md\n"
         "  vsl_max = \"120 ft/min\" (prototype 8 ft/min)   (5.68), scaled by Ws0/Ws\n"
         "  shaping_wn = 100, shaping_zeta = 1            (5.69)-(5.72) hook-speed profile\n"
         "  rotary_shaping_wn = 20 (0 = none)             top-drive reference shaping\n"
         "  dwt = 0.1 s (prototype 0.02 s)                drawworks wait time at drilling initiation\n"
         "  forward_hoists = false                        joystick direction\n"
         "  [[supervisor.mode]] time = 0, mode = \"TVC\"    operator's mode requests: idle TPC TVC DVC RVC BRVC\n"
         "  wob_limiter = \"none\" | \"rop\" | \"rpm\" | \"rpm_then_rop\", wob_max = \"650 lbf\", omega_max = \"220 rpm\",\n"
         "    wob_limiter_gain = 1 (incremental form; about h/tau when W lags), wob_limiter_as_printed = false\n"
         "  autonomous = \"none\" | \"rop\" | \"wob1\" | \"wob2\", wob_setpoint = \"50 lbf\"   (8.1), (8.2)\n"
         "  wob_start_speed = 0 (m/s: wob2 reads the hook speed as at least this below the set-point, so it\n"
         "    starts from rest; 0 = the printed (8.2), which stays at rest from rest)\n"
         "  operator channels in [scenario]: joystick [1], dead_man [1], override [1], position_reference [m],\n"
         "  rop_reference [m/s], rpm_reference [rad/s]\n";
}

}  // namespace derrick::app
