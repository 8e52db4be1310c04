#include "job/sweep.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <chrono>
#include <functional>
#include <optional>
#include <thread>

#include "cluster/cluster.h"
#include <vector>

#include "derrick/input_error.h"
#include "support/embedding.h"
#include "derrick/check.h"
#include "job/job_summary.h"
#include "job/resource_estimate.h"
#include "support/exact_json.h"
#include "support/interrupt_cleanup.h"
#include "support/number_format.h"
#include "support/output_directory.h"
#include "support/plot.h"
#include "support/progress.h"
#include "support/report.h"
#include "support/summary.h"
#include "support/terminal_table.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr size_t kMaxCases = 10000;

struct SweptKey {
  std::string key;                  ///< dotted, as --set takes it
  std::vector<std::string> values;  ///< TOML text
};

struct SweepCase {
  std::vector<std::string> values;  ///< per swept key
  int exit_code = 0;
  std::string error;
  json collected = json::object();           ///< per collect path: the case's value, or null
  std::map<std::string, std::string> units;  ///< per collect path, where the summary states it
  std::vector<std::string> absent;           ///< the collect paths its summary.json does not have
};

// fn(i) for every i < n, `threads` at a time, each i once, in any order. The first exception
// any fn throws (an embedded job's stop, from the calling thread) ends the handing out, and is
// rethrown once every thread has been joined (a joinable thread left behind ended the process).
void OnThreads(size_t n, int threads, const std::function<void(size_t)>& fn) {
  std::atomic<size_t> next{0};
  std::mutex failure_mutex;
  std::exception_ptr failure;
  const auto worker = [&] {
    for (size_t i = next++; i < n; i = next++) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

// The swept keys of a grid or list table: its leaves, a nested table giving a dotted key.
void Leaves(const JobTable& t, const std::string& prefix, std::vector<SweptKey>& out) {
  for (const std::string& k : t.Keys()) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (t.TypeOf(k) == "table") {
      Leaves(t.Table(k), key, out);
      continue;
    }
    // A case's value is set as "key=value", whose key parts are trimmed: "kp " and "kp" set the
    // same key, and sweep.csv showed the one while the cases ran with the other.
    for (size_t at = 0; at <= key.size();) {
      const size_t dot = std::min(key.find('.', at), key.size());
      const std::string part = key.substr(at, dot - at);
      if (part.empty() || std::isspace(static_cast<unsigned char>(part.front())) ||
          std::isspace(static_cast<unsigned char>(part.back()))) {
        t.Fail(k, "the swept key '" + key + "' has a part that is empty or starts or ends with a space");
      }
      at = dot + 1;
    }
    for (const SweptKey& other : out) {
      if (other.key == key) t.Fail(k, "'" + key + "' is swept twice (written once as a dotted key, once as a table)");
    }
    SweptKey s{key, t.ValuesAsToml(k)};
    if (s.values.empty()) t.Fail(k, "give at least one value");
    out.push_back(std::move(s));
  }
}

// A summary value at a dotted path ("cases.0.hoist_loop.ise"), or null.
const json* At(const json& root, const std::string& path) {
  const json* node = &root;
  size_t at = 0;
  while (at <= path.size()) {
    const size_t dot = std::min(path.find('.', at), path.size());
    const std::string part = path.substr(at, dot - at);
    if (node->is_array()) {
      char* end = nullptr;
      const unsigned long i = std::strtoul(part.c_str(), &end, 10);
      if (part.empty() || *end != '\0' || i >= node->size()) return nullptr;
      node = &(*node)[i];
    } else if (node->is_object() && node->contains(part)) {
      node = &(*node)[part];
    } else {
      return nullptr;
    }
    at = dot + 1;
  }
  return node;
}

// The unit of a collected value where the summary says it: a "units" object beside it (the loop
// metrics), or "" (the key itself then usually carries it, as "ise_(m/s)^2.s" does).
std::string UnitAt(const json& root, const std::string& path) {
  const size_t dot = path.rfind('.');
  if (dot == std::string::npos) return "";
  const json* parent = At(root, path.substr(0, dot));
  const std::string leaf = path.substr(dot + 1);
  if (parent && parent->is_object() && parent->contains("units") && (*parent)["units"].contains(leaf)) {
    return (*parent)["units"][leaf].get<std::string>();
  }
  return "";
}

std::string CsvCell(std::string text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string q = "\"";
  for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string CellOf(const json& v) {
  if (v.is_null()) return "-";
  if (v.is_number()) return FormatNumber(v.get<double>(), 6);
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::optional<double> NumberOf(const std::string& toml_text);

// A swept value for people: a number with 10 digits (TOML writes -1.1 as -1.1000000000000001),
// anything else as written.
std::string Display(const std::string& toml_text) {
  const std::optional<double> v = NumberOf(toml_text);
  return v ? FormatNumber(*v, 10) : toml_text;
}

std::optional<double> NumberOf(const std::string& toml_text) {
  char* end = nullptr;
  const double v = std::strtod(toml_text.c_str(), &end);
  if (end == toml_text.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

namespace {

// A case's outcome as one message from the rank that ran it to rank 0. JSON numbers round-trip
// exactly (nlohmann writes the shortest text that reads back to the same double), and NaN and
// infinities travel tagged (support/exact_json.h), so a sweep's numbers do not depend on which
// rank ran which case.
std::string EncodeCase(size_t i, const SweepCase& c) {
  // An error text need not be valid UTF-8 (a path, a solver's message): replaced, not thrown on.
  return json{{"case", i}, {"exit_code", c.exit_code}, {"error", c.error}, {"collected", EncodeNonFinite(c.collected)},
              {"units", c.units}, {"absent", c.absent}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

void DecodeCase(const std::string& text, std::vector<SweepCase>& cases) {
  const json j = json::parse(text);
  SweepCase& c = cases.at(j.at("case").get<size_t>());
  c.exit_code = j.at("exit_code").get<int>();
  c.error = j.at("error").get<std::string>();
  c.collected = DecodeNonFinite(j.at("collected"));  // a NaN stays NaN, as in the run without MPI
  c.units = j.at("units").get<std::map<std::string, std::string>>();
  c.absent = j.at("absent").get<std::vector<std::string>>();
}

// The messages of a distributed sweep: a rank asks with its last outcome (empty at first), rank 0
// answers with a case index or tells it to stop.
constexpr int kTagReady = 1, kTagCase = 2, kTagStop = 3;

// Rank 0's main thread: answers the other ranks until each has been told to stop. `take` hands
// out the next case (shared with rank 0's own case threads), or nothing when none is left. It
// polls every millisecond instead of blocking: a blocking receive spins a core in OpenMPI, which
// rank 0's own case threads need (a case lasts seconds; a millisecond of latency is nothing).
void DispatchSweepCases(int ranks, const std::function<std::optional<size_t>()>& take,
                        const std::function<void(const std::string&)>& on_outcome) {
  for (int stopped = 0; stopped < ranks - 1;) {
    const std::optional<cluster::Message> m = cluster::TryReceive();
    if (!m) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (m->tag != kTagReady) cluster::Abort(kExitJobFailed);  // a protocol error: nothing sane to write
    if (!m->text.empty()) on_outcome(m->text);
    if (const std::optional<size_t> i = take()) {
      cluster::Send(m->source, kTagCase, std::to_string(*i));
    } else {
      cluster::Send(m->source, kTagStop, "");
      ++stopped;
    }
  }
}

void ServeSweepCases(const std::function<std::string(size_t)>& run) {
  std::string outcome;
  for (;;) {
    cluster::Send(0, kTagReady, outcome);
    const cluster::Message m = cluster::Receive();
    if (m.tag == kTagStop) return;
    outcome = run(static_cast<size_t>(std::stoull(m.text)));
  }
}

// Each case is within the limits on its own (its run checks that), but the sweep as a whole
// must be too: 10000 cases of an hour each were run without a word. Every case reads and checks
// its input and stops at its resource check (RunOptions::estimate_only), `threads` at a time;
// the steps add up, and the memory of the `threads` largest cases is held at once.
// Returns each case's bad input found on the way (empty where none): refused before any case runs,
// as the run would refuse it after the cases before it had run (38 s for a -1 s duration in case 6).
std::vector<std::string> CheckSweepResources(size_t count, int threads, const std::function<JobFile(size_t)>& case_job,
                                             const JobRunner& run, const RunOptions& options, const fs::path& scratch,
                                             const JobFile& job, const std::string& where) {
  std::vector<ResourceEstimate> estimates(count);
  std::vector<std::string> bad_input(count);
  std::vector<char> ran_whole(count, 0);  // not vector<bool>: its elements are written from several threads
  OnThreads(count, threads, [&](size_t i) {
    RunOptions o;
    o.quiet = true;
    o.sweep_case = true;
    o.plots = PlotFormats::kNone;
    o.threads = 1;
    o.max_memory_bytes = options.max_memory_bytes;
    o.max_steps = options.max_steps;
    o.out_dir = scratch / ("estimate_" + std::to_string(i));
    o.estimate_only = &estimates[i];
    try {
      run(case_job(i), o, nullptr);
      ran_whole[i] = 1;
    } catch (const ResourcesEstimated&) {
    } catch (const InputError& e) {
      bad_input[i] = e.what();
    } catch (const StopRequested&) {
      throw;  // an embedded job stopped: the whole sweep ends
    } catch (const std::exception&) {
      // A failure is the run's to record, with its exit code.
    }
    std::error_code ec;
    fs::remove_all(o.out_dir, ec);
  });
  // Every job checks its resources once it has read its input (job/resource_estimate.h); one
  // that does not ran the whole case here, twice in all, and outside the sweep's limits.
  for (size_t i = 0; i < count; ++i) {
    if (ran_whole[i]) {
      throw InternalError("the sweep's look ahead ran case " + std::to_string(i) +
                          " to its end: its job reached no resource check (CheckResources)");
    }
  }
  double steps = 0, largest_steps = 0;
  size_t largest = 0;
  std::vector<double> memory;
  for (size_t i = 0; i < count; ++i) {
    steps += estimates[i].steps;
    if (estimates[i].steps > largest_steps) largest_steps = estimates[i].steps, largest = i;
    memory.push_back(estimates[i].memory_bytes());
  }
  std::sort(memory.rbegin(), memory.rend());
  double at_once = 0;
  for (size_t i = 0; i < std::min<size_t>(memory.size(), static_cast<size_t>(threads)); ++i) at_once += memory[i];
  const ResourceLimits limits = ReadResourceLimits(job.root(), options);
  std::vector<std::string> problems;
  if (steps > limits.max_steps) {
    problems.push_back(FormatNumber(steps, 3) + " integration steps over its " + std::to_string(count) +
                       " cases (the largest, case " + std::to_string(largest) + ", " + FormatNumber(largest_steps, 3) +
                       "), above the limit of " + FormatNumber(limits.max_steps, 3) +
                       " (raise it with --max-steps or [resources] max_steps)");
  }
  if (at_once > limits.max_memory_bytes) {
    problems.push_back("about " + FormatBytes(at_once) + " of memory with " + std::to_string(threads) +
                       " cases at a time, above the limit of " + FormatBytes(limits.max_memory_bytes) +
                       " (run fewer at a time with --threads, or raise it with --max-memory or [resources] max_memory)");
  }
  if (problems.empty()) return bad_input;
  std::string text = where + " the sweep would need ";
  for (size_t i = 0; i < problems.size(); ++i) text += (i ? "; and " : "") + problems[i];
  throw InputError(text + ". Nothing was run.");
}

}  // namespace

bool HasSweep(const JobFile& job) { return job.root().Has("sweep"); }

int RunSweep(const JobFile& job, std::string_view subcommand, const JobRunner& run, const RunOptions& options,
             json* summary_out) {
  const JobTable root = job.root();
  const std::string name = ReadFileSafeName(root, "name");
  const JobTable sweep = root.Table("sweep");
  const bool grid = sweep.Has("grid"), list = sweep.Has("list");
  if (grid == list) sweep.Fail({}, "give exactly one of grid = {...} (every combination) or list = {...} (the i-th values together)");
  std::vector<SweptKey> keys;
  Leaves(sweep.Table(grid ? "grid" : "list"), "", keys);
  if (keys.empty()) sweep.Fail(grid ? "grid" : "list", "name at least one key and its values");
  for (const SweptKey& k : keys) {
    // Each case is the job without its [sweep]: a swept sweep key was "[sweep] unknown key".
    if (k.key == "sweep" || k.key.rfind("sweep.", 0) == 0) {
      sweep.Fail(grid ? "grid" : "list", "'" + k.key + "' is the sweep's own key: a sweep cannot sweep itself");
    }
    // A --set of a swept key: every case would set it again, and the --set be dropped without a word.
    for (const std::string& assignment : job.overrides()) {
      if (JobFile::OverrideKey(assignment) == k.key) {
        sweep.Fail(grid ? "grid" : "list", "'" + k.key + "' is swept, and --set " + assignment +
                                               " sets it too, which every case would override: drop the --set or change the sweep's values");
      }
    }
  }
  const std::vector<std::string> collect = sweep.Strings("collect");
  if (collect.empty()) sweep.Fail("collect", "name the summary.json numbers to collect, e.g. [\"cases.0.hoist_loop.ise\"]");
  // The sweep's own keys; each case checks the rest of the job.
  for (const std::string& k : sweep.Keys()) {
    if (k != "grid" && k != "list" && k != "collect") sweep.Fail(k, "unknown key (a [sweep] has grid or list, and collect)");
  }

  std::vector<SweepCase> cases;
  if (list) {
    for (const SweptKey& k : keys) {
      if (k.values.size() != keys.front().values.size()) {
        sweep.Fail("list", "'" + k.key + "' has " + std::to_string(k.values.size()) + " values, '" + keys.front().key +
                               "' " + std::to_string(keys.front().values.size()) + ": a list takes as many of each");
      }
    }
    for (size_t i = 0; i < keys.front().values.size(); ++i) {
      SweepCase c;
      for (const SweptKey& k : keys) c.values.push_back(k.values[i]);
      cases.push_back(std::move(c));
    }
  } else {
    double total = 1;
    for (const SweptKey& k : keys) total *= static_cast<double>(k.values.size());
    if (total > kMaxCases) sweep.Fail("grid", "has " + FormatNumber(total, 6) + " combinations: at most 10000");
    std::vector<size_t> index(keys.size(), 0);
    for (size_t n = 0; n < static_cast<size_t>(total); ++n) {
      SweepCase c;
      for (size_t j = 0; j < keys.size(); ++j) c.values.push_back(keys[j].values[index[j]]);
      cases.push_back(std::move(c));
      for (size_t j = keys.size(); j-- > 0;) {  // the last key fastest
        if (++index[j] < keys[j].values.size()) break;
        index[j] = 0;
      }
    }
  }
  if (cases.size() > kMaxCases) sweep.Fail("list", "has " + std::to_string(cases.size()) + " cases: at most 10000");
  // A value given twice runs the same case twice (grid = {x = [1, 1]}): the table of results then
  // shows two rows that can only agree.
  {
    std::map<std::vector<std::string>, size_t> first;
    for (size_t i = 0; i < cases.size(); ++i) {
      const auto [at, fresh] = first.emplace(cases[i].values, i);
      if (fresh) continue;
      std::string which;
      for (size_t j = 0; j < keys.size(); ++j) which += (which.empty() ? "" : ", ") + keys[j].key + " = " + cases[i].values[j];
      sweep.Fail(grid ? "grid" : "list", "cases " + std::to_string(at->second) + " and " + std::to_string(i) +
                                             " are the same (" + which + "): give each value once");
    }
  }

  const fs::path out = options.out_dir.empty() ? fs::path("out") / name : options.out_dir;
  OutputDirectory::Check(out, job.inputs());
  static std::atomic<int> serial{0};
  const fs::path scratch = fs::temp_directory_path() /
                           ("derrick-sweep-" + std::to_string(::getpid()) + "-" + std::to_string(serial++));
  fs::create_directories(scratch);
  RegisterForCleanup(scratch);
  struct ScratchGuard {
    fs::path p;
    ~ScratchGuard() {
      std::error_code ec;
      fs::remove_all(p, ec);
      UnregisterForCleanup(p);
    }
  } guard{scratch};

  const auto case_job = [&](size_t i) {
    JobFile cj = job.Fresh();
    cj.Erase("sweep");
    for (size_t j = 0; j < keys.size(); ++j) cj.Override(keys[j].key + "=" + cases[i].values[j], OverrideOrigin::kSweep);
    return cj;
  };
  const int threads = std::max(1, std::min<int>(options.threads, static_cast<int>(cases.size())));
  const std::vector<std::string> bad_input =
      CheckSweepResources(cases.size(), threads, case_job, run, options, scratch, job, sweep.Where(grid ? "grid" : "list"));
  // Bad input in a case is bad input of the sweep: the first one, by case order. The same error
  // in every case is the job's own (a --set, a key outside the sweep), not one of the swept values':
  // it was blamed on "[sweep.grid] case 0 (kp=-1.1, ...)", the place of the sweep in the file.
  const auto refuse_bad_cases = [&] {
    const bool same_everywhere = std::all_of(cases.begin(), cases.end(), [&](const SweepCase& c) {
      return c.exit_code == kExitBadInput && c.error == cases.front().error;
    });
    if (same_everywhere && !cases.front().error.empty()) throw InputError(cases.front().error);
    for (size_t i = 0; i < cases.size(); ++i) {
      if (cases[i].exit_code != kExitBadInput) continue;
      std::string label;
      for (size_t j = 0; j < keys.size(); ++j) label += (j ? ", " : "") + keys[j].key + "=" + Display(cases[i].values[j]);
      throw InputError(sweep.Where(grid ? "grid" : "list") + " case " + std::to_string(i) + " (" + label +
                       "): " + (cases[i].error.empty() ? "bad input" : cases[i].error));
    }
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    if (!bad_input[i].empty()) cases[i].exit_code = kExitBadInput, cases[i].error = bad_input[i];
  }
  refuse_bad_cases();

  ProgressPrinter progress("sweep " + name, ProgressOptions{options.quiet});
  std::atomic<size_t> next{0}, done{0};
  std::mutex progress_mutex;
  // One case, start to end: run into its scratch folder, keep the collected numbers, remove it.
  // `inner_threads`: the case's own threads (1 when cases run side by side on a rank's threads).
  auto run_case = [&](size_t i, int inner_threads) {
      SweepCase& c = cases[i];
      RunOptions o;
      o.quiet = true;
      o.sweep_case = true;
      o.plots = PlotFormats::kNone;
      o.threads = inner_threads;
      o.max_memory_bytes = options.max_memory_bytes;
      o.max_steps = options.max_steps;
      o.out_dir = scratch / ("case_" + std::to_string(i));
      json s;
      try {
        c.exit_code = run(case_job(i), o, &s);
      } catch (const InputError& e) {
        c.exit_code = kExitBadInput;
        c.error = e.what();
      } catch (const std::exception& e) {
        c.exit_code = kExitJobFailed;
        c.error = e.what();
      }
      for (const std::string& path : collect) {
        const json* v = At(s, path);
        c.collected[path] = v ? *v : json();
        if (!v) c.absent.push_back(path);
        const std::string unit = UnitAt(s, path);
        if (!unit.empty()) c.units[path] = unit;
      }
      std::error_code ec;
      fs::remove_all(o.out_dir, ec);
  };
  const auto count_done = [&] {
    std::lock_guard lock(progress_mutex);
    progress.Fraction(static_cast<long>(++done), static_cast<long>(cases.size()), "cases");
  };
  const int ranks = cluster::Size();
  if (ranks > 1) {
    // Across the ranks of an MPI launch (issue 19): rank 0 hands out one case at a time to whichever
    // rank asks (dynamic load balancing: cases differ in cost), and runs cases itself on its
    // --threads threads from the same queue; it collects each case's outcome and alone writes the
    // output folder below. The other ranks run one case at a time with --threads threads inside
    // it (threads within a rank, ranks across nodes) and write nothing.
    if (cluster::Rank() != 0) {
      ServeSweepCases([&](size_t i) {
        run_case(i, options.threads);
        return EncodeCase(i, cases[i]);
      });
      return kExitOk;
    }
    std::mutex outcome_mutex;  // rank 0's case threads and its dispatcher both complete cases
    const auto take = [&]() -> std::optional<size_t> {
      const size_t i = next++;
      return i < cases.size() ? std::optional<size_t>(i) : std::nullopt;
    };
    std::vector<std::thread> local;
    for (int t = 0; t < options.threads; ++t) {
      local.emplace_back([&] {
        for (std::optional<size_t> i = take(); i; i = take()) {
          run_case(*i, 1);
          count_done();
        }
      });
    }
    try {
      DispatchSweepCases(ranks, take, [&](const std::string& outcome) {
        std::lock_guard lock(outcome_mutex);
        DecodeCase(outcome, cases);
        count_done();
      });
    } catch (const std::exception& e) {
      // The case threads are still running and the other ranks wait for answers: end the launch.
      std::cerr << "derrick: sweep dispatch failed on rank 0: " << e.what() << "\n";
      cluster::Abort(kExitJobFailed);
    }
    for (std::thread& t : local) t.join();
  } else {
    OnThreads(cases.size(), threads, [&](size_t i) {
      run_case(i, 1);
      count_done();
    });
  }
  progress.Finish(std::to_string(cases.size()) + " cases");

  // Bad input that a case's run found past its reading (a configuration found unstable as it runs).
  refuse_bad_cases();

  // A collect path that no case which ran to its end has in its summary.json is a typo, not a
  // column of nulls.
  for (const std::string& path : collect) {
    bool ran = false, found = false;
    for (const SweepCase& c : cases) {
      if (c.exit_code != kExitOk) continue;
      ran = true;
      found = found || std::find(c.absent.begin(), c.absent.end(), path) == c.absent.end();
    }
    if (ran && !found) {
      sweep.Fail("collect", "'" + path + "' is in no case's summary.json (a dotted path into it, as "
                            "cases.0.hoist_loop.ise; run one case and read its summary.json)");
    }
    // A column holds one value per case: a table or a list there would be escaped JSON in a cell.
    for (const SweepCase& c : cases) {
      if (c.exit_code != kExitOk || !c.collected.contains(path)) continue;
      const json& v = c.collected.at(path);
      if (v.is_object() || v.is_array()) {
        sweep.Fail("collect", "'" + path + "' is " + (v.is_object() ? "a table" : "a list") +
                              " in summary.json, not one value: collect one of its numbers (" + path + ".<key>)");
      }
    }
  }

  std::map<std::string, std::string> units;
  for (const SweepCase& c : cases) units.insert(c.units.begin(), c.units.end());
  auto header_of = [&](const std::string& path) {
    return path + (units.count(path) ? " [" + units[path] + "]" : "");
  };

  OutputDirectory dir(out, job.inputs(), options.plots);
  // sweep.csv: one row per case, the swept values as the job reads them (its own units), then
  // the collected numbers.
  std::string csv = "case [1]";
  for (const SweptKey& k : keys) csv += "," + CsvCell(k.key + " [as in the job]");
  csv += ",exit_code [1]";
  for (const std::string& path : collect) csv += "," + CsvCell(header_of(path));
  csv += "\n";
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> headers = {"case"};
  for (const SweptKey& k : keys) headers.push_back(k.key);
  headers.push_back("exit");
  for (const std::string& path : collect) headers.push_back(header_of(path));
  json cases_json = json::array();
  bool any_failed = false;
  for (size_t i = 0; i < cases.size(); ++i) {
    const SweepCase& c = cases[i];
    any_failed = any_failed || c.exit_code != kExitOk;
    csv += std::to_string(i);
    std::vector<std::string> row = {std::to_string(i)};
    json values = json::object();
    for (size_t j = 0; j < keys.size(); ++j) {
      csv += "," + CsvCell(c.values[j]);
      row.push_back(Display(c.values[j]));
      values[keys[j].key] = c.values[j];
    }
    csv += "," + std::to_string(c.exit_code);
    row.push_back(std::to_string(c.exit_code));
    json collected = json::object();
    for (const std::string& path : collect) {
      const json& v = c.collected[path];
      csv += "," + CsvCell(v.is_number() ? FormatNumber(v.get<double>(), 17) : v.is_null() ? "nan" : CellOf(v));
      row.push_back(CellOf(v));
      collected[path] = v;
    }
    csv += "\n";
    rows.push_back(std::move(row));
    json cj = {{"case", i}, {"values", values}, {"exit_code", c.exit_code}, {"collected", collected}};
    if (!c.error.empty()) cj["error"] = c.error;
    cases_json.push_back(cj);
  }
  WriteTextFileAtomically(dir.PathFor("sweep.csv"), csv);

  // A figure per collected number against the first numeric swept key, one line per combination
  // of the others (a grid's small multiples in one frame); log axes where values span decades.
  std::vector<std::pair<std::string, PlotFiles>> figures;
  int x_key = -1;
  for (size_t j = 0; j < keys.size() && x_key < 0; ++j) {
    bool numeric = keys[j].values.size() > 1;
    for (const std::string& v : keys[j].values) numeric = numeric && NumberOf(v).has_value();
    if (numeric) x_key = static_cast<int>(j);
  }
  if (x_key >= 0) {
    for (size_t m = 0; m < collect.size(); ++m) {
      // A timing (…wall_time_s) is this machine's load, not a result of the swept keys: it stays in
      // the table and the CSV, without a figure that would read as a trend.
      const std::string& path = collect[m];
      if (path.size() >= 11 && path.compare(path.size() - 11, 11, "wall_time_s") == 0) continue;
      std::map<std::string, PlotSeries> lines;  // by the other keys' values
      double lo = INFINITY, hi = 0, xlo = INFINITY, xhi = 0;
      for (const SweepCase& c : cases) {
        const json& v = c.collected[collect[m]];
        if (!v.is_number()) continue;
        std::string label;
        for (size_t j = 0; j < keys.size(); ++j) {
          if (static_cast<int>(j) != x_key) label += (label.empty() ? "" : ", ") + keys[j].key + "=" + Display(c.values[j]);
        }
        PlotSeries& s = lines[label];
        s.label = label.empty() ? collect[m] : label;
        s.style = "linespoints";
        const double x = *NumberOf(c.values[x_key]), y = v.get<double>();
        s.x.push_back(x);
        s.y.push_back(y);
        lo = std::min(lo, std::abs(y)), hi = std::max(hi, std::abs(y));
        xlo = std::min(xlo, x), xhi = std::max(xhi, x);
      }
      if (lines.empty()) continue;
      PlotSpec ps;
      ps.title = name + ": " + collect[m] + " against " + keys[x_key].key;
      ps.x_label = keys[x_key].key;
      ps.y_label = header_of(collect[m]);
      for (auto& [label, s] : lines) ps.series.push_back(std::move(s));
      bool positive = true, x_positive = xlo > 0;
      for (const PlotSeries& s : ps.series) {
        for (double y : s.y) positive = positive && y > 0;
      }
      ps.log_y = positive && lo > 0 && hi / lo > 100.0;
      ps.log_x = x_positive && xhi / xlo > 100.0;
      // A spread of a millionth drawn across the whole frame reads as a trend: the title says how
      // small it is.
      double ylo = INFINITY, yhi = -INFINITY;
      for (const PlotSeries& s : ps.series) {
        for (double y : s.y) ylo = std::min(ylo, y), yhi = std::max(yhi, y);
      }
      const double size = std::max(std::abs(ylo), std::abs(yhi));
      if (size > 0 && yhi > ylo && (yhi - ylo) < 1e-3 * size) {
        ps.title += " (every value within " + FormatNumber((yhi - ylo) / size, 2) + " of the largest: a flat result)";
      }
      figures.emplace_back(ps.title, dir.Plot(ps, "sweep_" + std::to_string(m)));
    }
  }

  json summary = NewJobSummary(name, std::string(subcommand) + " (sweep)", job);
  json keys_json = json::array();
  for (const SweptKey& k : keys) keys_json.push_back({{"key", k.key}, {"values", k.values}});
  summary["sweep"] = {{"mode", grid ? "grid" : "list"},
                      {"keys", keys_json},
                      {"collect", collect},
                      {"units", units},
                      {"cases", cases_json},
                      {"threads", threads},
                      {"ranks", ranks},
                      {"sweep_csv", "sweep.csv"}};
  summary["plots"] = dir.plot_files();
  ReportBuilder report;
  report.Heading(1, std::string(subcommand) + " sweep: " + name);
  report.Paragraph(std::to_string(cases.size()) + " cases (" + (grid ? "every combination" : "the i-th values together") +
                   ") of `derrick " + std::string(subcommand) + "`, " +
                   (ranks > 1 ? "shared out over " + std::to_string(ranks) + " MPI ranks (rank 0 hands them out and runs " +
                                    std::to_string(options.threads) + " at a time itself; the others one at a time with " +
                                    std::to_string(options.threads) + " threads)"
                              : std::to_string(threads) + " at a time") +
                   ". Swept values are as the job reads them (in its own units); '-' is a number the case's "
                   "summary does not have.");
  report.Table(headers, rows);
  for (const auto& [title, files] : figures) report.Image(title, files);
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick " << subcommand << " (sweep): " << name << " -> " << out.string() << "\n";
    const size_t total = rows.size();
    if (rows.size() > 24) rows.resize(24);
    std::cout << TerminalTable(headers, rows)
              << (total > rows.size() ? "  ... " + std::to_string(total - rows.size()) + " more cases in sweep.csv\n" : "");
  }
  if (any_failed && !options.quiet) {
    std::cerr << "derrick " << subcommand << " (sweep): " << name << ": some cases failed (exit column; summary.json has why)\n";
  }
  if (summary_out) *summary_out = summary;
  return any_failed ? kExitJobFailed : kExitOk;
}

std::string SweepHelp() {
  return "[sweep] (any subcommand): run the job over values of any of its keys, cases in parallel (--threads)\n"
         "  grid = { \"key.path\" = [v1, v2, ...], ... } (every combination) | list = { ... } (the i-th of each together)\n"
         "  collect = [\"summary.json.path\", ...] (dots, array indices: \"cases.0.hoist_loop.ise\"), required\n"
         "  writes sweep.csv, summary.json, a figure per collected number, report.md; at most 10000 cases\n";
}

}  // namespace derrick::app
