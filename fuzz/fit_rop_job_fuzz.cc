// libFuzzer target: a `derrick fit-rop` job file, read as RunFitRopJob reads it before it fits
// (fuzz/job_fuzz.h): the [data] log (LoadDataset) and its channels, [filter], [fit], [solver],
// [fit.bounds.<model>], CheckAllKeysUsed. No model is fitted.
//
// RunFitRopJob reads its spec inline (apps/rop/fit_rop_job.cc), so the reading is mirrored here
// key for key; keep the two in step (a ReadFitRopSpec in the apps would let this call it instead).

#include <algorithm>
#include <map>

#include "derrick/identification/rop_fit.h"
#include "derrick/units/units.h"
#include "fuzz/job_fuzz.h"
#include "identify/experiment_spec.h"
#include "job/solver_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace derrick;
  using namespace derrick::app;
  namespace id = derrick::identification;
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    const JobTable root = job.root();
    ReadFileSafeName(root, "name");
    root.String("description", "");
    const JobTable data_t = root.Table("data");
    const io::Dataset log = LoadDataset(data_t);
    const auto channel = [&](const char* key, bool required) {
      if (!required && !data_t.Has(key)) return;
      const std::string c = data_t.String(key);
      try {
        log.Find(c);
      } catch (const InputError& e) {
        data_t.Fail(key, e.what());
      }
    };
    for (const char* key : {"depth", "wob", "rotary_speed", "rop"}) channel(key, true);
    for (const char* key : {"flow", "pump_pressure"}) channel(key, false);
    if (const auto f = root.OptionalTable("filter")) {
      f->Quantity("min_wob", "N", 0.0);
      f->Quantity("min_rotary_speed", "rad/s", 0.0);
      const double min_rop = f->Quantity("min_rop", "m/s", 2.0 * units::kFeetPerHour);
      const double max_rop = f->Quantity("max_rop", "m/s", 400.0 * units::kFeetPerHour);
      f->Quantity("min_flow", "m3/s", 0.0);
      if (!(max_rop > min_rop)) f->Fail("max_rop", "must be above min_rop");
    }
    const JobTable fit_t = root.Table("fit");
    for (const std::string& m : fit_t.Has("models") ? fit_t.Strings("models") : std::vector<std::string>{"bourgoyne_young"}) {
      try {
        id::ParseRopModelKind(m);
      } catch (const InputError& e) {
        fit_t.Fail("models", e.what());
      }
    }
    fit_t.Quantity("window", "m", 1000.0 * units::kFoot);
    const double holdout = fit_t.Number("holdout", 0.25);
    if (!(holdout > 0.0 && holdout < 0.9)) fit_t.Fail("holdout", "must be a fraction in (0, 0.9)");
    fit_t.Choice("holdout_mode", {"deepest", "blocks"}, "deepest");
    fit_t.Quantity("block_length", "m", 50.0 * units::kFoot);
    if (fit_t.Integer("min_samples", 50) < 10) fit_t.Fail("min_samples", "must be >= 10");
    fit_t.Choice("loss", {"huber", "cauchy", "none"}, "cauchy");
    fit_t.Positive("loss_scale", 0.3);
    fit_t.Quantity("bit_diameter", "m", 8.75 * units::kInch);
    fit_t.Quantity("mud_weight", "kg/m3", 1000.0);
    solvers::LeastSquaresOptions solver;
    ReadSolverOptions(root, &solver);
    if (const auto bt = fit_t.OptionalTable("bounds")) {
      for (const std::string& model_name : bt->Keys()) {
        id::RopModelKind kind;
        try {
          kind = id::ParseRopModelKind(model_name);
        } catch (const InputError& e) {
          bt->Fail(model_name, e.what());
        }
        const JobTable mt = bt->Table(model_name);
        const id::RopCoefficientBounds d = id::DefaultBounds(kind);
        for (const std::string& c : mt.Keys()) {
          if (std::find(d.names.begin(), d.names.end(), c) == d.names.end()) mt.Fail(c, "not a coefficient");
          const std::vector<double> v = mt.Numbers(c);
          if (v.size() != 2 || !(v[0] < v[1])) mt.Fail(c, "must be [lower, upper] with lower < upper");
        }
      }
    }
    job.CheckAllKeysUsed();
  });
}
