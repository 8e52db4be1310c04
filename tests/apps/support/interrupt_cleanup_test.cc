// A job stopped by SIGINT, SIGTERM or SIGHUP leaves nothing (issue 13, item 3): the real program is
// started on an observer study of a few seconds, stopped once its staging folder exists, and must die of that signal with
// no folder left behind.

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "temp_dir.h"

extern char** environ;

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

bool HasStaging(const fs::path& folder) {
  for (const auto& e : fs::directory_iterator(folder)) {
    if (e.path().filename().string().find(".partial-") != std::string::npos) return true;
  }
  return false;
}

TEST_CASE("A job stopped by a signal removes its staging folder and dies of the signal", "[app][signals]") {
  const fs::path cli = fs::path(DERRICK_BINARY_DIR) / "apps" / "derrick_cli";
  REQUIRE(fs::exists(cli));  // tests/CMakeLists.txt builds it with the tests
  const int signal_number = GENERATE(SIGINT, SIGTERM, SIGHUP);
  INFO("signal " << signal_number);
  testing::TempDir tmp;
  const std::string job = std::string(DERRICK_SOURCE_DIR) + "/examples/observer_orders.toml";
  const std::string out = (tmp.path() / "run").string();
  std::vector<std::string> args = {cli.string(), "observers", job, "--out", out, "--quiet", "--plots", "none"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  REQUIRE(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) == 0);
  // The study simulates its cases for seconds after making its staging folder: wait for the folder
  // (at most 60 s, for slow sanitizer builds).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  bool exited = false;
  while (!HasStaging(tmp.path()) && std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE_FALSE(exited);
  REQUIRE(HasStaging(tmp.path()));
  ::kill(pid, signal_number);
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  CHECK(WIFSIGNALED(status));
  if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == signal_number);
  CHECK(testing::Entries(tmp.path()).empty());
}

}  // namespace
}  // namespace derrick::app
