#include "support/plot.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "support/number_format.h"
#include "support/output_directory.h"

extern char** environ;

namespace derrick::app {
namespace fs = std::filesystem;
namespace {

constexpr std::array<std::string_view, 6> kStyles = {"lines", "steps", "points", "linespoints", "impulses", "dots"};

// A colour-blind-friendly cycle (Matplotlib's "tab10") instead of gnuplot's default, whose fifth
// colour is a yellow that is unreadable on white.
constexpr std::array<std::string_view, 8> kColours = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                      "#9467bd", "#8c564b", "#e377c2", "#17becf"};

bool Plottable(double x, double y, const PlotSpec& spec) {
  return std::isfinite(x) && std::isfinite(y) && (!spec.log_x || x > 0) && (!spec.log_y || y > 0);
}

void Validate(const PlotSpec& spec) {
  if (spec.series.empty()) throw std::invalid_argument("plot '" + spec.title + "': no series");
  bool any_point = false;
  for (const PlotSeries& s : spec.series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument("plot '" + spec.title + "', series '" + s.label + "': " +
                                  std::to_string(s.x.size()) + " x values but " + std::to_string(s.y.size()) +
                                  " y values");
    }
    if (std::find(kStyles.begin(), kStyles.end(), s.style) == kStyles.end()) {
      throw std::invalid_argument("plot '" + spec.title + "', series '" + s.label + "': unknown style '" +
                                  s.style + "'");
    }
    for (std::size_t i = 0; i < s.x.size() && !any_point; ++i) any_point = Plottable(s.x[i], s.y[i], spec);
  }
  // gnuplot would fail with "x range is invalid"; say what is actually wrong instead.
  if (!any_point) {
    throw std::invalid_argument("plot '" + spec.title + "': no series has a finite" +
                                std::string(spec.log_x || spec.log_y ? ", positive (log axis)" : "") + " point");
  }
}

void AppendPlotNumber(std::string& out, double value) {
  if (std::isfinite(value)) {
    AppendNumber(out, value, 10);
  } else {
    out += "NaN";  // gnuplot treats it as undefined and breaks the line there.
  }
}

std::string PlotCommand(const PlotSpec& spec) {
  std::string command = "plot ";
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& s = spec.series[i];
    const std::string style = (spec.steps && s.style == "lines") ? "steps" : s.style;
    if (i > 0) command += ", \\\n     ";
    command += "$D" + std::to_string(i) + " using 1:2 with " + style + " lt " + std::to_string(i % kColours.size() + 1);
    if (s.dashed) command += " dt 2";
    if (style == "points" || style == "linespoints") command += " pt 7 ps 0.6";
    command += s.axis == PlotAxis::kY2 ? " axes x1y2" : " axes x1y1";
    command += s.label.empty() ? " notitle" : " title " + GnuplotQuote(s.label);
  }
  return command + "\n";
}

struct ChildResult {
  std::string status;  // "exit status 1", "killed by signal 9"; empty if it exited with 0.
  std::string stderr_text;
};

// Writes all of `data` to `fd`. SIGPIPE is blocked meanwhile, so a gnuplot that dies early makes
// write() fail with EPIPE instead of killing derrick; a SIGPIPE raised here is consumed again.
bool WriteAllWithoutSigpipe(int fd, std::string_view data) {
  sigset_t sigpipe_set, old_set, pending;
  sigemptyset(&sigpipe_set);
  sigaddset(&sigpipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &sigpipe_set, &old_set);
  sigpending(&pending);
  const bool was_pending = sigismember(&pending, SIGPIPE) == 1;

  bool ok = true;
  bool got_epipe = false;
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      got_epipe = errno == EPIPE;
      ok = false;
      break;
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
  if (got_epipe && !was_pending) {
    const timespec zero{};
    sigtimedwait(&sigpipe_set, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  return ok;
}

std::string ReadAll(std::FILE* file) {
  std::rewind(file);
  std::string text;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file)) > 0) text.append(buffer, n);
  return text;
}

// Runs `gnuplot -d` (-d: ignore the user's ~/.gnuplot, so output does not depend on who runs it)
// with `script` on its stdin, stdout discarded and stderr captured. posix_spawnp rather than
// popen: no shell to quote for, and stderr can be captured for the error message.
ChildResult RunGnuplot(const std::string& script) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> stderr_file(std::tmpfile(), &std::fclose);
  if (!stderr_file) throw std::runtime_error(std::string("gnuplot: cannot create a temporary file: ") + std::strerror(errno));
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("gnuplot: pipe failed: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, ::fileno(stderr_file.get()), STDERR_FILENO);
  char arg0[] = "gnuplot";
  char arg1[] = "-d";
  char* argv[] = {arg0, arg1, nullptr};
  pid_t pid = 0;
  const int spawn_error = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[0]);
  if (spawn_error != 0) {
    ::close(pipe_fds[1]);
    if (spawn_error == ENOENT) {
      throw std::runtime_error("gnuplot: not found on PATH (install the gnuplot-nox package)");
    }
    throw std::runtime_error(std::string("gnuplot: cannot start: ") + std::strerror(spawn_error));
  }
  const bool written = WriteAllWithoutSigpipe(pipe_fds[1], script);
  ::close(pipe_fds[1]);  // EOF makes gnuplot finish and exit.

  int wait_status = 0;
  while (::waitpid(pid, &wait_status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("gnuplot: waitpid failed: ") + std::strerror(errno));
  }
  ChildResult result;
  result.stderr_text = ReadAll(stderr_file.get());
  if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) != 0) {
    result.status = "exit status " + std::to_string(WEXITSTATUS(wait_status));
  } else if (WIFSIGNALED(wait_status)) {
    result.status = "killed by signal " + std::to_string(WTERMSIG(wait_status));
  } else if (!written) {
    result.status = "closed its input early";
  }
  return result;
}

bool NonEmptyFile(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  return !ec && size > 0;
}

}  // namespace

std::string GnuplotQuote(const std::string& text) {
  // In single-quoted gnuplot strings backslashes are literal and only ' needs escaping (as '').
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "''";
    } else if (c == '\n' || c == '\r') {
      quoted += ' ';  // A line break would end the gnuplot command.
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

std::vector<std::size_t> DecimationIndices(const std::vector<double>& y, std::size_t max_points) {
  const std::size_t n = y.size();
  std::vector<std::size_t> kept;
  if (n <= max_points) {
    kept.resize(n);
    for (std::size_t i = 0; i < n; ++i) kept[i] = i;
    return kept;
  }
  if (max_points < 4) throw std::invalid_argument("DecimationIndices: max_points must be at least 4");
  const std::size_t buckets = (max_points - 2) / 2;
  kept.reserve(2 * buckets + 2);
  kept.push_back(0);
  // Buckets cover the interior samples 1 .. n-2; bucket b holds [begin_b, begin_{b+1}).
  const std::size_t interior = n - 2;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = 1 + b * interior / buckets;
    const std::size_t end = 1 + (b + 1) * interior / buckets;
    std::size_t lo = end, hi = end;
    for (std::size_t i = begin; i < end; ++i) {
      if (!std::isfinite(y[i])) continue;
      if (lo == end || y[i] < y[lo]) lo = i;
      if (hi == end || y[i] > y[hi]) hi = i;
    }
    if (lo == end) {
      if (begin < end) kept.push_back(begin);  // All non-finite: keep one, as a gap.
      continue;
    }
    kept.push_back(std::min(lo, hi));
    if (hi != lo) kept.push_back(std::max(lo, hi));
  }
  kept.push_back(n - 1);
  return kept;
}

std::string GnuplotScript(const PlotSpec& spec, const fs::path& png, const fs::path& svg) {
  Validate(spec);
  std::string script;
  script.reserve(64 * 1024);
  script += "set encoding utf8\n";
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& s = spec.series[i];
    script += "$D" + std::to_string(i) + " << EOD\n";
    for (std::size_t k : DecimationIndices(s.y, kMaxPlotPoints)) {
      AppendPlotNumber(script, s.x[k]);
      script += ' ';
      AppendPlotNumber(script, s.y[k]);
      script += '\n';
    }
    script += "EOD\n";
  }
  for (std::size_t i = 0; i < kColours.size(); ++i) {
    script += "set linetype " + std::to_string(i + 1) + " lc rgb '" + std::string(kColours[i]) + "' lw 1.5 dt solid\n";
  }
  script += "set linetype cycle " + std::to_string(kColours.size()) + "\n";
  script += "set title " + GnuplotQuote(spec.title) + " font ',12'\n";
  script += "set xlabel " + GnuplotQuote(spec.x_label) + "\n";
  script += "set ylabel " + GnuplotQuote(spec.y_label) + "\n";
  const bool uses_y2 = std::any_of(spec.series.begin(), spec.series.end(),
                                   [](const PlotSeries& s) { return s.axis == PlotAxis::kY2; });
  if (uses_y2) {
    script += "set y2label " + GnuplotQuote(spec.y2_label) + "\n";
    script += "set ytics nomirror\nset y2tics\n";
    if (spec.log_y) script += "set logscale y2\n";
  }
  if (spec.log_x) script += "set logscale x\n";
  if (spec.log_y) script += "set logscale y\n";
  script += "set mxtics\nset mytics\n";
  script += "set grid xtics ytics mxtics mytics lt 1 lc rgb '#c8c8c8' lw 1, lt 1 lc rgb '#ececec' lw 1\n";
  // Time series start and end at the data; y keeps gnuplot's margin to the next tic.
  script += "set autoscale xfix\n";
  script += "set key outside below center horizontal Left reverse samplen 3 width 2 height 1.5\n";
  script += "set border lw 1\n";

  const std::string plot = PlotCommand(spec);
  if (!png.empty()) {
    script += "set terminal pngcairo size 1200,700 font 'Sans,10' noenhanced background '#ffffff'\n";
    script += "set output " + GnuplotQuote(png.string()) + "\n" + plot;
  }
  if (!svg.empty()) {
    script += "set terminal svg size 1200,700 fixed font 'Sans,10' noenhanced background '#ffffff'\n";
    script += "set output " + GnuplotQuote(svg.string()) + "\n" + plot;
  }
  script += "unset output\n";  // Closes (flushes) the last file before gnuplot exits.
  return script;
}

void RenderPlot(const PlotSpec& spec, const fs::path& png, const fs::path& svg) {
  if (png.empty() && svg.empty()) throw std::invalid_argument("RenderPlot: no output path");
  const fs::path png_temp = png.empty() ? fs::path() : UniqueSiblingPath(png, "tmp");
  const fs::path svg_temp = svg.empty() ? fs::path() : UniqueSiblingPath(svg, "tmp");
  const std::string script = GnuplotScript(spec, png_temp, svg_temp);
  auto remove_temps = [&] {
    std::error_code ignored;
    if (!png_temp.empty()) fs::remove(png_temp, ignored);
    if (!svg_temp.empty()) fs::remove(svg_temp, ignored);
  };
  try {
    const ChildResult result = RunGnuplot(script);
    std::string problem = result.status;
    if (problem.empty() && ((!png_temp.empty() && !NonEmptyFile(png_temp)) ||
                            (!svg_temp.empty() && !NonEmptyFile(svg_temp)))) {
      problem = "exit status 0 but an output file is missing or empty";
    }
    if (!problem.empty()) {
      std::string text = result.stderr_text;
      constexpr std::size_t kMaxText = 4000;  // The tail holds the error; the head may be data echo.
      if (text.size() > kMaxText) text = "..." + text.substr(text.size() - kMaxText);
      throw std::runtime_error("gnuplot failed to render '" + spec.title + "' (" + problem + ")" +
                               (text.empty() ? std::string() : ":\n" + text));
    }
    if (!png.empty()) fs::rename(png_temp, png);
    if (!svg.empty()) fs::rename(svg_temp, svg);
  } catch (...) {
    remove_temps();
    throw;
  }
}

bool IsGnuplotAvailable() {
  const char* path_env = std::getenv("PATH");
  std::string_view path = path_env != nullptr ? path_env : "/usr/bin:/bin";
  while (true) {
    const std::size_t colon = path.find(':');
    const std::string_view dir = path.substr(0, colon);
    const fs::path candidate = (dir.empty() ? fs::path(".") : fs::path(dir)) / "gnuplot";
    struct stat info{};
    if (::stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) && ::access(candidate.c_str(), X_OK) == 0) {
      return true;
    }
    if (colon == std::string_view::npos) return false;
    path.remove_prefix(colon + 1);
  }
}

}  // namespace derrick::app
