#include "derrick/solvers/solver_logging.h"

#include <mutex>

#include <glog/logging.h>

namespace derrick::solvers {

void QuietSolverLogging(const char* program_name) {
  static std::once_flag once;
  std::call_once(once, [program_name] {
    // FATAL only: Ceres's LOG(ERROR) on a failed evaluation duplicates derrick's own report.
    FLAGS_minloglevel = google::GLOG_FATAL;
    FLAGS_logtostderr = true;
    google::InitGoogleLogging(program_name);
  });
}

}  // namespace derrick::solvers
