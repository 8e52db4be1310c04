#include "tune/recorded_responses.h"

#include <cstdint>
#include <optional>

#include "derrick/solvers/distributed.h"

namespace derrick::app {
namespace {

namespace dist = solvers::distributed;
using solvers::TuningResponse;

void Put(dist::ByteWriter& w, const TuningResponse& r) {
  for (const std::vector<double>* v : {&r.t, &r.reference, &r.measurement, &r.command}) w.Put(*v);
  const metrics::Performance& p = r.performance;
  for (double x : {p.ise, p.iae, p.itae, p.rmse, p.rms_effort, p.duration}) w.Put(x);
}

TuningResponse Get(dist::ByteReader& in) {
  TuningResponse r;
  for (std::vector<double>* v : {&r.t, &r.reference, &r.measurement, &r.command}) *v = in.GetDoubles();
  metrics::Performance& p = r.performance;
  for (double* x : {&p.ise, &p.iae, &p.itae, &p.rmse, &p.rms_effort, &p.duration}) *x = in.Get<double>();
  return r;
}

}  // namespace

void GatherRecordedResponses(const std::vector<std::shared_ptr<solvers::ResponseMemo>>& memos,
                             const std::vector<std::vector<double>>& start, const std::vector<std::vector<double>>& end) {
  if (!dist::Active()) return;
  // (scenario, point) entries this rank recorded; point 0 is the start, 1 the end.
  dist::ByteWriter mine;
  if (dist::Rank() != 0) {
    for (size_t i = 0; i < memos.size(); ++i) {
      for (int point = 0; point < 2; ++point) {
        if (std::optional<TuningResponse> r = memos[i]->Find(point == 0 ? start[i] : end[i])) {
          mine.Put(static_cast<std::uint64_t>(i));
          mine.Put(point);
          Put(mine, *r);
        }
      }
    }
  }
  const std::vector<std::string> all = dist::GatherToRoot(mine.bytes());
  for (size_t rank = 1; rank < all.size(); ++rank) {
    dist::ByteReader in(all[rank]);
    while (!in.done()) {
      const auto i = static_cast<size_t>(in.Get<std::uint64_t>());
      const int point = in.Get<int>();
      TuningResponse r = Get(in);
      const std::vector<double>& values = point == 0 ? start.at(i) : end.at(i);
      if (!memos.at(i)->Find(values)) memos[i]->Record(values, std::move(r));
    }
  }
}

}  // namespace derrick::app
