#include "jobs.h"

#include <algorithm>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/stl.h>

#include "convert.h"
#include "demo_job.h"  // generated (apps/CMakeLists.txt): the CLI's embedded identify job
#include "derrick/input_error.h"
#include "identify/identify_job.h"
#include "job/experiment_spec.h"
#include "job/job_table.h"
#include "support/csv_writer.h"
#include "job/run_options.h"
#include "job/sweep.h"
#include "model.h"
#include "observers/observers_job.h"
#include "rop/fit_rop_job.h"
#include "rop/optimize_job.h"
#include "run_control.h"
#include "simulate/simulate_job.h"
#include "tune/tune_job.h"

namespace derrick::python {
namespace {
namespace fs = std::filesystem;

}  // namespace

fs::path TemporaryBase() {
  // $TMPDIR when the user sets one. Otherwise a RAM filesystem where there is one: the folder only
  // holds outputs that are read back into memory at once, and on a disk each of the job's directory
  // operations (the staging folder, its rename, the removal) can cost milliseconds under load, more
  // than a small job itself (measured: mkdir + rename + rmdir 0.35 ms on ext4, 0.02 ms on /dev/shm).
  if (const char* tmpdir = std::getenv("TMPDIR"); tmpdir != nullptr && *tmpdir != '\0') return tmpdir;
  std::error_code ec;
  if (fs::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK | X_OK) == 0) return "/dev/shm";
  return fs::temp_directory_path();
}

namespace {

// A private folder (mkdtemp: mode 0700) under TemporaryBase(), removed with everything in it when
// the call ends, however it ends (a result read back, a ValueError, a KeyboardInterrupt).
class TemporaryFolder final {
 public:
  TemporaryFolder() {
    const fs::path base = TemporaryBase();
    std::string pattern = (base / "derrick-python-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("cannot create a temporary folder in " + base.string());
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

fs::path PathOf(const py::handle p) {
  return fs::path(py::str(py::module_::import("os").attr("fspath")(p)).cast<std::string>());
}

bool IsPath(const py::handle p) { return py::isinstance(p, py::module_::import("os").attr("PathLike")); }

// The job as the CLI would see it, before it is parsed: TOML text and the file it is taken to be.
struct JobSource {
  std::string text;    // TOML (dict or text); empty for a file
  fs::path file;       // the job file, real or virtual: relative names in the job are relative to its folder
  bool load = false;   // read `file` (a path was given)
};

JobSource SourceOf(const std::string& subcommand, const py::object& job, const fs::path& base_dir,
                   std::vector<InMemoryTable>* tables) {
  JobSource s;
  if (job.is_none()) {
    // `derrick identify` without a job file: the embedded prototype job of 10.4.2.
    if (subcommand != "identify") throw py::type_error(subcommand + "(): a job is required (a dict, TOML text or a pathlib.Path)");
    s.text = kIdentifyJobText;
    s.file = kIdentifyJobName;
  } else if (py::isinstance<py::dict>(job)) {
    s.text = DictToToml(job, tables);
    s.file = base_dir / "python_job.toml";  // virtual: names a dict job in messages
  } else if (py::isinstance<py::str>(job)) {
    s.text = job.cast<std::string>();
    s.file = base_dir / "python_job.toml";
  } else if (IsPath(job)) {
    s.file = fs::absolute(PathOf(job));
    s.load = true;
  } else {
    throw py::type_error("job: expected a dict, TOML text (str) or a job file (pathlib.Path), got " +
                         py::str(job.get_type().attr("__name__")).cast<std::string>());
  }
  return s;
}

app::JobRunner RunnerOf(const std::string& subcommand) {
  if (subcommand == "simulate") return app::RunSimulateJob;
  if (subcommand == "tune") return app::RunTuneJob;
  if (subcommand == "identify") return app::RunIdentifyJob;
  if (subcommand == "observers") return app::RunObserversJob;
  if (subcommand == "fit-rop") return app::RunFitRopJob;
  return app::RunOptimizeJob;
}

// Text outputs other than the summary and the CSVs (already returned) and the report: tuned.toml,
// rig_override.toml, models.json, rop_models.json, by file name.
py::dict ReadDocuments(const fs::path& folder) {
  py::dict documents;
  for (const auto& e : fs::directory_iterator(folder)) {
    const fs::path& p = e.path();
    const std::string name = p.filename().string();
    if (!e.is_regular_file() || name == "summary.json" || name.front() == '.') continue;
    std::ifstream in(p);
    std::stringstream text;
    text << in.rdbuf();
    if (p.extension() == ".json") {
      documents[py::str(name)] = JsonToPython(nlohmann::json::parse(text.str()));
    } else if (p.extension() == ".toml" || p.extension() == ".md") {
      documents[py::str(name)] = text.str();
    }
  }
  return documents;
}

py::dict RunJob(const std::string& subcommand, const py::object& job, const py::object& out,
                const py::object& base_dir, const py::object& plots, int threads,
                const std::vector<std::string>& overrides, const py::object& files) {
  const fs::path base = base_dir.is_none() ? fs::current_path() : fs::absolute(PathOf(base_dir));
  std::vector<InMemoryTable> tables;
  const JobSource source = SourceOf(subcommand, job, base, &tables);
  if (!files.is_none()) {
    for (py::handle item : files.attr("items")()) {
      const py::tuple kv = py::reinterpret_borrow<py::tuple>(item);
      const std::string name = py::str(kv[0]).cast<std::string>();
      tables.push_back({name, TableToCsv(kv[1], "files['" + name + "']")});
    }
  }
  // Keyed as JobTable::InputFile resolves a name: against the job's folder, or, for a name set by
  // an override (set=), the working directory.
  std::map<fs::path, std::string> memory;
  for (const InMemoryTable& t : tables) {
    memory[(source.file.parent_path() / t.file).lexically_normal()] = t.csv;
    memory[fs::absolute(t.file).lexically_normal()] = t.csv;
  }

  // As the CLI's --threads: 1 ... 256 (0, the default, the machine's cores).
  if (threads < 0 || threads > 256) {
    throw InputError("threads=" + std::to_string(threads) + ": expected 1 ... 256, or 0 for the machine's cores");
  }
  app::RunOptions options;
  options.threads = threads > 0 ? threads : static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 256u));
  options.quiet = true;  // no headline on stdout; progress goes to logging (run_control.h)
  options.overrides = overrides;
  std::optional<TemporaryFolder> temporary;
  // Without out= the CSVs are only read back: written with 17 significant digits, the arrays are
  // the job's doubles exactly. With out= they are the CLI's files, 10 digits, and read as written.
  std::optional<app::ScopedCsvDigits> exact;
  fs::path folder;
  if (out.is_none()) {
    exact.emplace(17);
    if (!plots.is_none() && plots.cast<std::string>() != "none") {
      throw py::value_error("plots='" + plots.cast<std::string>() + "': figures are files; give out= the folder to write them to");
    }
    temporary.emplace();
    folder = temporary->path() / "out";
    options.plots = app::PlotFormats::kNone;  // nobody would see them
  } else {
    folder = fs::absolute(PathOf(out));
    const std::string formats = plots.is_none() ? "png" : plots.cast<std::string>();
    const std::optional<app::PlotFormats> parsed = app::ParsePlotFormats(formats);
    if (!parsed) throw py::value_error("plots: '" + formats + "' is not one of png, svg, all, none");
    options.plots = *parsed;
  }
  options.out_dir = folder;

  // The tables are installed wherever a job runs: on the worker thread below and, for a [sweep], on
  // each of the sweep's own threads, which run its cases.
  const app::JobRunner run = [&memory, inner = RunnerOf(subcommand)](const app::JobFile& j, const app::RunOptions& o,
                                                                    nlohmann::json* s) {
    app::ScopedInMemoryTables scope(&memory);
    return inner(j, o, s);
  };
  int code = app::kExitJobFailed;
  nlohmann::json summary;
  bool has_summary = false;
  std::string messages;
  try {
    messages = RunInterruptible([&] {
      app::ScopedInMemoryTables scope(&memory);
      app::JobFile file = source.load ? app::JobFile::Load(source.file) : app::JobFile::Parse(source.text, source.file);
      for (const std::string& o : overrides) file.Override(o);
      code = app::HasSweep(file) ? app::RunSweep(file, subcommand, run, options, &summary) : run(file, options, &summary);
      has_summary = !summary.is_null();
    });
  } catch (const InputError& e) {
    if (source.load || job.is_none()) throw;  // a file the user can open, or the CLI's own job
    // The message's line and column point into TOML the caller never saw (a dict's) or typed
    // without line numbers: the text goes along as a note (Python 3.11), the message unchanged.
    py::object error = py::module_::import("builtins").attr("ValueError")(e.what());
    if (py::hasattr(error, "add_note")) {
      std::string numbered;
      std::istringstream lines(source.text);
      int n = 0;
      for (std::string line; std::getline(lines, line);) numbered += std::to_string(++n) + "  " + line + "\n";
      error.attr("add_note")("the job as TOML (" + source.file.filename().string() + "):\n" + numbered);
    }
    PyErr_SetObject(PyExc_ValueError, error.ptr());
    throw py::error_already_set();
  }

  // Every job hands its summary over only after it committed its folder: without one, whatever
  // is at `folder` (a previous run's output under out=) is not this run's.
  const bool written = has_summary && fs::is_directory(folder);
  if (code != app::kExitOk && !written) {
    // A job that failed before writing anything (a simulation that diverged): its message is all there is.
    throw std::runtime_error("derrick " + subcommand + ": job failed" + (messages.empty() ? std::string() : ": " + messages));
  }
  py::dict result;
  result["status"] = code == app::kExitOk ? "ok" : "failed";
  result["exit_code"] = code;
  result["summary"] = has_summary ? JsonToPython(summary) : py::object(py::none());
  result["series"] = written ? ReadCsvFolder(folder) : py::dict();
  result["documents"] = written ? ReadDocuments(folder) : py::dict();
  result["messages"] = messages;
  result["out"] = out.is_none() ? py::object(py::none()) : py::object(py::str(folder.string()));
  if (written && fs::exists(folder / "models.json")) result["models"] = LoadAllModels(folder / "models.json");
  return result;
}

constexpr const char* kJobDoc = R"doc(

job: a dict (as the TOML job file would hold it: {"name": ..., "simulation": {...}, "experiment": [{...}, ...]}),
     TOML text (str), or a job file (pathlib.Path; relative names in it are relative to the file).
     identify() without a job runs the CLI's default, examples/identify_prototype.toml (embedded).
out: None (default): the outputs are read back and nothing stays on disk; a folder: written there as
     `--out` writes it (with figures in `plots` = "png" | "svg" | "all" | "none").
base_dir: what relative file names in a dict or TOML text are relative to (default: the current directory).
threads: worker threads (default 0: the machine's cores; results do not depend on it).
set: overrides, as the CLI's --set KEY=VALUE, e.g. ["simulation.duration=2"].
files: {"name.csv": table} tables in memory that the job names as files (a dict of columns
     {"time [s]": array, ...} or {"u": (array, "N.m")}, a DataFrame, or a 2-D array with header = [...]).

Returns {"status": "ok" | "failed", "exit_code": 0 | 1, "summary": summary.json as a dict,
"series": {csv stem: {"name [unit]": numpy array}}, "documents": {"models.json": dict, "tuned.toml": str, ...},
"messages": what the job wrote on stderr, "out": the folder or None}, and for identify "models": {name: Model}.
Bad input raises ValueError with the CLI's located message; a job that fails before writing anything
raises RuntimeError; Ctrl-C raises KeyboardInterrupt and leaves nothing.)doc";

void Define(py::module_& m, const char* python_name, const std::string& subcommand, const std::string& summary) {
  m.def(
      python_name,
      [subcommand](const py::object& job, const py::object& out, const py::object& base_dir, const py::object& plots,
                   int threads, const std::vector<std::string>& set, const py::object& files) {
        return RunJob(subcommand, job, out, base_dir, plots, threads, set, files);
      },
      py::arg("job") = py::none(), py::kw_only(), py::arg("out") = py::none(), py::arg("base_dir") = py::none(),
      py::arg("plots") = py::none(), py::arg("threads") = 0, py::arg("set") = std::vector<std::string>{},
      py::arg("files") = py::none(), (summary + kJobDoc).c_str());
}

}  // namespace

void RegisterJobs(py::module_& m) {
  m.def("temporary_directory", [] { return TemporaryBase().string(); },
        "Where a call without out= makes its private folder (derrick-python-XXXXXX, removed when the call ends): "
        "$TMPDIR if set, else /dev/shm where it is writable, else the system's temporary directory.");
  Define(m, "simulate", "simulate", "`derrick simulate`: run a simulate job (closed-loop cases, sweeps).");
  Define(m, "tune", "tune", "`derrick tune`: tune a controller offline; documents['tuned.toml'] is the result.");
  Define(m, "identify", "identify",
         "`derrick identify`: fit models to experiments (files, generated logs, or tables in memory: "
         "[[experiment]] file = {column: array}); result['models'] holds them.");
  Define(m, "observers", "observers", "`derrick observers`: the observer-order benchmark (9.3).");
  Define(m, "fit_rop", "fit-rop", "`derrick fit-rop`: fit ROP models to a drilling log ([data] file = a table in memory too).");
  Define(m, "optimize", "optimize", "`derrick optimize`: WOB/RPM optimisation with Ipopt.");
}

}  // namespace derrick::python
