// libFuzzer target: an `derrick optimize` job file, read as RunOptimizeJob reads it before it
// solves (fuzz/job_fuzz.h): ReadProblem (objective, limits, stick-slip region, wear, costs,
// normals, bit), the [[interval]]s or the [intervals] from_fit file, CheckAllKeysUsed. Neither
// Ipopt nor SLSQP runs.
//
// ReadProblem and ReadInterval are file-local in optimize_job.cc; that file is compiled into this
// target (its external functions renamed, so they cannot clash with derrick_app's) so that the
// fuzzer reads the job with the very code the subcommand runs. Two exceptions:
//  - [limits.stick_slip.simulate] makes ReadProblem compute the safe region by closed-loop
//    simulations (ComputeStickSlipMap). Here it is replaced by FuzzCheckStickSlipMap below: the
//    map's own checks, and each probe's simulate job read (ReadSimulateSpec) but not run.
//  - the reading in RunOptimizeJob itself (name, the intervals) is inline there and mirrored below.

#define RunOptimizeJob FuzzCopyOfRunOptimizeJob
#define OptimizeHelp FuzzCopyOfOptimizeHelp
#define ComputeStickSlipMap FuzzCheckStickSlipMap
#include "rop/optimize_job.cc"
#undef RunOptimizeJob
#undef OptimizeHelp
#undef ComputeStickSlipMap

#include <sstream>

#include "fuzz/job_fuzz.h"
#include "job/simulate_spec.h"

namespace derrick::app {

// ComputeStickSlipMap (apps/rop/stick_slip_map.cc) without its simulations: the same checks, and
// the simulate job of each probe (as its Simulate() writes it) read and checked.
StickSlipMap FuzzCheckStickSlipMap(const StickSlipMapSpec& s) {
  if (s.hook_speeds.empty()) throw InputError("stick-slip map: give at least one hook speed");
  if (!(s.min_speed > 0.0) || !(s.max_speed > s.min_speed) || !(s.duration > 0.0) || !(s.dt > 0.0) || s.bisections < 1) {
    throw InputError("stick-slip map: needs 0 < min_speed < max_speed, a positive duration and dt, bisections >= 1");
  }
  StickSlipMap map;
  for (double v : s.hook_speeds) {
    if (!(v > 0.0)) throw InputError("stick-slip map: hook speeds must be positive (drilling down)");
    std::ostringstream job;
    job.precision(17);
    job << "name = \"stick_slip_map\"\n[rig]\npreset = \"" << s.rig_preset << "\"\npipes = " << s.pipes
        << "\nconvention = \"" << s.convention << "\"\n[plant]\ntype = \"torsional\"\nsections = 2\n"
        << "[simulation]\ndt = " << s.dt << "\nduration = " << s.duration << "\nsample_time = " << s.dt
        << "\nlog_interval = " << 100 * s.dt << "\n[scenario]\nrotary_speed_reference = " << s.max_speed
        << "\nhook_speed = " << v << "\nrock_stiffness = " << s.rock_stiffness
        << "\n[controller.top_drive]\ntype = \"pi\"\nkp = " << s.kp << "\nki = " << s.ki << "\n[analysis]\nfrom = "
        << 0.5 * s.duration << "\n";
    const JobFile file = JobFile::Parse(job.str(), "stick_slip_map.toml");
    EnumerateCases(ReadSimulateSpec(file.root()));
    map.wob.push_back(v * (1.0 + static_cast<double>(map.wob.size())));
    map.min_speed.push_back(s.min_speed);
  }
  return map;
}

}  // namespace derrick::app

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace derrick::app;
  namespace units = derrick::units;
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    // RunOptimizeJob's reading, in its order.
    const JobTable root = job.root();
    ReadFileSafeName(root, "name");
    root.String("description", "");
    OptimizeSettings settings;
    settings.limits = ReadResourceLimits(root, RunOptions{});
    settings.job_path = job.path().string();
    const sv::DrillingProblem base = ReadProblem(root, settings);
    if (const auto from = root.OptionalTable("intervals")) {
      // The windows of a fit-rop result, every field checked as RunOptimizeJob checks it.
      const std::filesystem::path file = from->InputFile("from_fit");
      from->Quantity("footage", "m", 100.0 * units::kFoot);
      std::ifstream in(file);
      if (!in) from->Fail("from_fit", "cannot open " + file.string());
      nlohmann::json fits;
      try {
        in >> fits;
      } catch (const nlohmann::json::exception& e) {
        from->Fail("from_fit", file.string() + ": not valid JSON: " + e.what());
      }
      if (!fits.contains("derrick_rop_models")) from->Fail("from_fit", file.string() + " is not a rop_models.json");
      int windows = 0;
      try {
        for (const nlohmann::json& w : fits.at("derrick_rop_models")) {
          sv::DrillingInterval iv;
          const double threshold = fits["normals"]["threshold_klb_in"], normal_depth = fits["normals"]["normal_depth_ft"];
          const std::vector<double> a = w.at("coefficients");
          if (a.size() != iv.coefficients.a.size()) from->Fail("from_fit", "not eight coefficients");
          std::copy(a.begin(), a.end(), iv.coefficients.a.begin());
          iv.conditions.depth = w.at("depth_m");
          iv.conditions.bit_diameter = fits.at("bit_diameter_m");
          const nlohmann::json& jf = w["logged_median"]["jet_force_n"];
          iv.conditions.jet_force = jf.is_number() ? jf.get<double>() : 1000.0 * units::kPoundForce;
          const double from_m = w["from_m"].get<double>(), to_m = w["to_m"].get<double>();
          const double wob = w["logged_median"]["wob_n"], speed = w["logged_median"]["rotary_speed_rad_per_s"],
                       rop = w["logged_median"]["rop_m_per_s"];
          (void)threshold, (void)normal_depth, (void)from_m, (void)to_m, (void)wob, (void)speed, (void)rop;
          ++windows;
        }
      } catch (const nlohmann::json::exception& e) {
        from->Fail("from_fit", file.string() + ": not a rop_models.json of fit-rop (" + e.what() + ")");
      }
      if (windows == 0) from->Fail("from_fit", file.string() + " has no window");
    } else {
      int intervals = 0;
      for (const JobTable& t : root.TableArray("interval")) ReadInterval(t, settings), ++intervals;
      if (intervals == 0) root.Fail({}, "give [[interval]] tables, or [intervals] from_fit");
    }
    (void)base;
    job.CheckAllKeysUsed();
  });
}
