#include "rop/shared_rop_fits.h"

#include <chrono>
#include <mutex>

#include "derrick/solvers/distributed.h"

namespace derrick::app {
namespace {

namespace dist = solvers::distributed;
namespace id = identification;

void Put(dist::ByteWriter& w, const SharedRopFit& f) {
  const id::RopFitResult& r = f.fit;
  dist::PutSolverOutcome(w, r);
  w.Put(r.model.kind);
  w.Put(r.model.coefficients);
  w.Put(static_cast<std::uint64_t>(r.model.names.size()));
  for (size_t i = 0; i < r.model.names.size(); ++i) w.Put(r.model.names[i]);
  w.Put(static_cast<std::uint64_t>(r.model.estimated.size()));
  for (bool e : r.model.estimated) w.Put(e);
  w.Put(r.model.bit_diameter);
  const model::BourgoyneYoungNormals& n = r.model.normals;
  for (double v : {n.normal_depth_ft, n.normal_pore_gradient_ppg, n.wob_per_diameter_klb_in, n.threshold_klb_in,
                   n.rotary_speed_rpm, n.jet_force_lbf}) {
    w.Put(v);
  }
  w.Put(r.samples);
  w.Put(r.reweightings);
  w.Put(static_cast<std::uint64_t>(r.at_bound.size()));
  for (const std::string& a : r.at_bound) w.Put(a);
  w.Put(r.reduction);
  w.Put(f.seconds);
}

SharedRopFit Get(dist::ByteReader& in) {
  SharedRopFit f;
  id::RopFitResult& r = f.fit;
  dist::GetSolverOutcome(in, r);
  r.model.kind = in.Get<id::RopModelKind>();
  r.model.coefficients = in.GetDoubles();
  r.model.names.resize(in.Get<std::uint64_t>());
  for (std::string& name : r.model.names) name = in.GetString();
  r.model.estimated.resize(in.Get<std::uint64_t>());
  for (size_t i = 0; i < r.model.estimated.size(); ++i) r.model.estimated[i] = in.Get<bool>();
  r.model.bit_diameter = in.Get<double>();
  model::BourgoyneYoungNormals& n = r.model.normals;
  for (double* v : {&n.normal_depth_ft, &n.normal_pore_gradient_ppg, &n.wob_per_diameter_klb_in, &n.threshold_klb_in,
                    &n.rotary_speed_rpm, &n.jet_force_lbf}) {
    *v = in.Get<double>();
  }
  r.samples = in.Get<int>();
  r.reweightings = in.Get<int>();
  r.at_bound.resize(in.Get<std::uint64_t>());
  for (std::string& a : r.at_bound) a = in.GetString();
  r.reduction = in.GetString();
  f.seconds = in.Get<double>();
  return f;
}

}  // namespace

std::vector<SharedRopFit> FitRopTasks(const std::vector<RopFitTask>& tasks, int threads,
                                      const std::function<void(int)>& on_done) {
  std::mutex mutex;
  int done = 0;
  const std::vector<std::string> results =
      dist::ForEachItem(static_cast<int>(tasks.size()), threads, [&](int i) {
        const auto t0 = std::chrono::steady_clock::now();
        SharedRopFit f;
        f.fit = id::FitRopModel(tasks[i].kind, *tasks[i].train, tasks[i].options);
        f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (on_done) {
          std::lock_guard<std::mutex> lock(mutex);
          on_done(++done);
        }
        dist::ByteWriter w;
        Put(w, f);
        return std::move(w.bytes());
      });
  std::vector<SharedRopFit> fits;
  for (const std::string& bytes : results) {
    dist::ByteReader in(bytes);
    fits.push_back(Get(in));
  }
  return fits;
}

}  // namespace derrick::app
