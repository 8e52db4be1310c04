#include "rop/stick_slip_map.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "job/job_table.h"
#include "derrick/loop/run_case.h"
#include "job/simulate_spec.h"
#include "support/number_format.h"

namespace derrick::app {
using loop::CaseResult;
using loop::RunOneCase;

namespace {

struct Probe {
  bool sticks = false;
  double mean_wob = 0;  ///< N, over the analysis window
};

// One closed-loop simulation of the 9.1.2 scenario at reference speed `speed` and hook speed `v`,
// written as a simulate job so that it runs exactly what `derrick simulate` would.
Probe Simulate(const StickSlipMapSpec& s, double speed, double v) {
  std::ostringstream job;
  job.precision(17);
  job << "name = \"stick_slip_map\"\n[rig]\npreset = \"" << s.rig_preset << "\"\npipes = " << s.pipes
      << "\nconvention = \"" << s.convention << "\"\n[plant]\ntype = \"torsional\"\nsections = 2\n"
      << "[simulation]\ndt = " << s.dt << "\nduration = " << s.duration << "\nsample_time = " << s.dt
      << "\nlog_interval = " << 100 * s.dt << "\n[scenario]\nrotary_speed_reference = " << speed
      << "\nhook_speed = " << v << "\nrock_stiffness = " << s.rock_stiffness
      << "\n[controller.top_drive]\ntype = \"pi\"\nkp = " << s.kp << "\nki = " << s.ki << "\n[analysis]\nfrom = "
      << 0.5 * s.duration << "\n";
  const JobFile file = JobFile::Parse(job.str(), "stick_slip_map.toml");
  const SimulateSpec spec = ReadSimulateSpec(file.root());
  const std::vector<CaseSpec> cases = EnumerateCases(spec);
  const CaseResult r = RunOneCase(spec, cases.front());
  Probe p;
  p.sticks = r.stick_slip.stick_events > 0;
  const std::vector<double>& t = r.log.time();
  const std::vector<double>& w = r.log.Column("wob");
  double sum = 0;
  int n = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] >= 0.5 * s.duration) sum += w[k], ++n;
  }
  p.mean_wob = n > 0 ? sum / n : 0.0;
  return p;
}

}  // namespace

StickSlipMap ComputeStickSlipMap(const StickSlipMapSpec& s) {
  if (s.hook_speeds.empty()) throw InputError("stick-slip map: give at least one hook speed");
  if (!(s.min_speed > 0.0) || !(s.max_speed > s.min_speed) || !(s.duration > 0.0) || !(s.dt > 0.0) || s.bisections < 1) {
    throw InputError("stick-slip map: needs 0 < min_speed < max_speed, a positive duration and dt, bisections >= 1");
  }
  StickSlipMap map;
  struct Point {
    double wob, boundary, hook_speed;
  };
  std::vector<Point> points;
  for (double v : s.hook_speeds) {
    if (!(v > 0.0)) throw InputError("stick-slip map: hook speeds must be positive (drilling down)");
    Probe hi = Simulate(s, s.max_speed, v), lo = Simulate(s, s.min_speed, v);
    map.simulations += 2;
    double a = s.min_speed, b = s.max_speed, boundary;
    Probe at;
    if (hi.sticks) {
      map.notes.push_back("at the hook speed " + FormatNumber(v, 4) + " m/s (" + FormatNumber(v / units::kFeetPerMinute, 4) +
                          " ft/min; a WOB of " + FormatNumber(hi.mean_wob, 4) + " N) the string sticks even at the map's max_rotary_speed (" +
                          FormatNumber(s.max_speed / units::kRpm, 4) + " rpm): no safe rotary speed up to it");
      boundary = s.max_speed * 1.001;  // above the bracket, which the job then treats as unknown
      at = hi;
    } else if (!lo.sticks) {
      boundary = s.min_speed;
      at = lo;
    } else {
      at = hi;
      for (int i = 0; i < s.bisections; ++i) {
        const double m = 0.5 * (a + b);
        const Probe p = Simulate(s, m, v);
        ++map.simulations;
        if (p.sticks) {
          a = m;
        } else {
          b = m;
          at = p;
        }
      }
      boundary = b;
    }
    points.push_back({at.mean_wob, boundary, v});
  }
  std::sort(points.begin(), points.end(), [](const Point& a, const Point& b) {
    return std::tie(a.wob, a.boundary) < std::tie(b.wob, b.boundary);  // ties: the lower boundary first
  });
  for (const Point& p : points) {
    if (!map.wob.empty() && !(p.wob > map.wob.back())) {
      map.notes.push_back("two hook speeds gave the same WOB; the second point is dropped");
      continue;
    }
    map.wob.push_back(p.wob);
    map.min_speed.push_back(p.boundary);
    map.hook_speed.push_back(p.hook_speed);
  }
  return map;
}

bool SticksAt(const StickSlipMapSpec& spec, double speed, double hook_speed) {
  return Simulate(spec, speed, hook_speed).sticks;
}

}  // namespace derrick::app
