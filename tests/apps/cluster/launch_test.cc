// `derrick launch` (apps/cluster/launch.h, issue 19 item 5): how a launch's end becomes derrick's
// exit code, and the launcher's command line. The launch itself, with a rank killed, is
// tests/cluster/rank_killed.sh (ctest -L cluster).

#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdlib>

#include "cluster/cluster.h"
#include "cluster/launch.h"
#include "derrick/input_error.h"
#include "skip.h"

namespace derrick::cluster {
namespace {

// A wait status as waitpid builds it (glibc's layout: the code in bits 8-15, a signal in 0-6).
int Exited(int code) { return code << 8; }
int Signalled(int signal) { return signal; }

TEST_CASE("launch: a rank killed by a signal ends the launch with exit 1 and says which signal", "[launch]") {
  REQUIRE(WIFEXITED(Exited(137)));
  REQUIRE(WEXITSTATUS(Exited(137)) == 137);
  const LaunchOutcome killed = InterpretLaunchStatus(Exited(128 + 9), "mpirun");
  CHECK(killed.exit_code == 1);
  CHECK_THAT(killed.message, Catch::Contains("a rank died of signal 9") && Catch::Contains("nothing was written"));
  // mpirun also exits in that range for its own failures (132: it cannot run the program): said.
  CHECK_THAT(killed.message, Catch::Contains("or mpirun could not start the ranks"));
  const LaunchOutcome segfault = InterpretLaunchStatus(Exited(128 + 11), "srun");
  CHECK(segfault.exit_code == 1);
  CHECK_THAT(segfault.message, Catch::Contains("signal 11") && !Catch::Contains("could not start"));
}

TEST_CASE("launch: the job's own exit codes pass through, bad input stays 2", "[launch]") {
  CHECK(InterpretLaunchStatus(Exited(0), "mpirun").exit_code == 0);
  CHECK(InterpretLaunchStatus(Exited(0), "mpirun").message.empty());
  const LaunchOutcome bad = InterpretLaunchStatus(Exited(2), "mpirun");
  CHECK(bad.exit_code == 2);
  CHECK(bad.message.empty());  // every rank has already said what was wrong
  const LaunchOutcome failed = InterpretLaunchStatus(Exited(1), "mpirun");
  CHECK(failed.exit_code == 1);
  CHECK_THAT(failed.message, Catch::Contains("failed on a rank"));
  // Any other code of the launcher (its own failure) is a failed run, never 0 or 2.
  CHECK(InterpretLaunchStatus(Exited(3), "mpirun").exit_code == 1);
  CHECK(InterpretLaunchStatus(Exited(127), "mpirun").exit_code == 1);
  CHECK_THAT(InterpretLaunchStatus(Exited(127), "mpirun").message, Catch::Contains("ended with code 127"));
  const LaunchOutcome launcher_killed = InterpretLaunchStatus(Signalled(15), "mpirun");
  CHECK(launcher_killed.exit_code == 1);
  CHECK_THAT(launcher_killed.message, Catch::Contains("mpirun itself was ended by signal 15"));
  CHECK(InterpretLaunchStatus(-1, "mpirun").exit_code == 1);
}

TEST_CASE("launch: requests that cannot run are bad input", "[launch]") {
  LaunchRequest r;
  r.ranks = 2;
  r.command = {"tune", "job.toml"};
  if (!Available()) {
    CHECK_THROWS_WITH(LaunchCommandLine(r, "/bin/derrick"), Catch::Contains("built without MPI"));
    return;
  }
  LaunchRequest no_command = r;
  no_command.command.clear();
  CHECK_THROWS_AS(LaunchCommandLine(no_command, "/bin/derrick"), InputError);
  LaunchRequest nested = r;
  nested.command = {"launch", "-n", "2", "tune", "job.toml"};
  CHECK_THROWS_WITH(LaunchCommandLine(nested, "/bin/derrick"), Catch::Contains("cannot launch another launch"));
  LaunchRequest zero = r;
  zero.ranks = 0;
  CHECK_THROWS_WITH(LaunchCommandLine(zero, "/bin/derrick"), Catch::Contains("at least 1"));
  LaunchRequest unknown = r;
  unknown.launcher = "qsub";
  CHECK_THROWS_WITH(LaunchCommandLine(unknown, "/bin/derrick"), Catch::Contains("expected auto, mpirun or srun"));
  // Inside a launch (the variable every OpenMPI rank has), a second mpirun is refused.
  ::setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  CHECK_THROWS_WITH(LaunchCommandLine(r, "/bin/derrick"), Catch::Contains("already running under an MPI launcher"));
  ::unsetenv("OMPI_COMM_WORLD_SIZE");
}

TEST_CASE("launch: mpirun's command line holds the ranks, the options, the program and the command in order", "[launch]") {
  if (!Available() || std::system("command -v mpirun > /dev/null 2>&1") != 0) DERRICK_SKIP("no MPI here: nothing to launch");
  LaunchRequest r;
  r.ranks = 3;
  r.launcher = "mpirun";
  r.launcher_options = {"--oversubscribe", "--allow-run-as-root"};
  r.command = {"tune", "job.toml", "--out", "out/x"};
  const std::vector<std::string> line = LaunchCommandLine(r, "/opt/derrick");
  const std::vector<std::string> expected{"mpirun", "-n", "3", "--oversubscribe", "--allow-run-as-root",
                                          "/opt/derrick", "tune", "job.toml", "--out", "out/x"};
  CHECK(line == expected);  // as root the flag is not added twice
}

}  // namespace
}  // namespace derrick::cluster
