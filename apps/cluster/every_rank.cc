#include "cluster/every_rank.h"

#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <optional>
#include <system_error>

#include "cluster/cluster.h"
#include "derrick/input_error.h"

namespace derrick::cluster {

bool SharesSolves(std::string_view subcommand, const app::JobFile& job) {
  if (subcommand == "tune") {
    const std::optional<app::JobTable> tune = job.root().OptionalTable("tune");
    return !tune || tune->String("method", "least_squares") != "requirements";
  }
  return subcommand == "identify" || subcommand == "fit-rop";
}

int RunOnEveryRank(const app::JobFile& job, const app::JobRunner& run, const app::RunOptions& options) {
  app::RunOptions here = options;
  std::filesystem::path scratch;
  if (Rank() != 0) {
    // This rank's copy of the outputs goes where nobody looks and is removed at the end.
    scratch = std::filesystem::temp_directory_path() /
              ("derrick-rank" + std::to_string(Rank()) + "-" + std::to_string(::getpid()));
    here.out_dir = scratch / "out";
    here.quiet = true;
    here.plots = app::PlotFormats::kNone;
  }
  const auto remove_scratch = [&] {
    std::error_code ignored;
    if (!scratch.empty()) std::filesystem::remove_all(scratch, ignored);
  };
  int code = app::kExitOk;
  try {
    // Rank 0's messages (progress, headline, an exit 1's reason) are the run's; the others say
    // the same things and are silenced, except for their own failures below.
    std::streambuf* const cout_buffer = std::cout.rdbuf();
    std::streambuf* const cerr_buffer = std::cerr.rdbuf();
    struct Restore {
      std::streambuf *out, *err;
      ~Restore() {
        std::cout.rdbuf(out);
        std::cerr.rdbuf(err);
        std::cout.clear();  // a null buffer set badbit
        std::cerr.clear();
      }
    } restore{cout_buffer, cerr_buffer};
    if (Rank() != 0) {
      std::cout.rdbuf(nullptr);
      std::cerr.rdbuf(nullptr);
    }
    code = run(job, here, nullptr);
  } catch (const InputError& e) {
    remove_scratch();
    // One write per message: the ranks' messages went out piece by piece and interleaved.
    std::cerr << ("derrick: error (rank " + std::to_string(Rank()) + "): " + e.what() + "\n");
    Abort(app::kExitBadInput);
  } catch (const std::exception& e) {
    remove_scratch();
    std::cerr << ("derrick: job failed (rank " + std::to_string(Rank()) + "): " + e.what() + "\n");
    Abort(app::kExitJobFailed);
  }
  remove_scratch();
  return Rank() == 0 ? code : app::kExitOk;
}

}  // namespace derrick::cluster
