#pragma once

// derrick.simulate, tune, identify, observers, fit_rop, optimize: the CLI's subcommands as
// functions (docs/python.md, "Jobs"). Each runs the apps' own job runner (RunSimulateJob, ...) on
// the job given as a dict, TOML text or a job file, into a private temporary folder that is read
// back and removed (or into `out=`, kept, as the CLI's --out).

#include <filesystem>

#include <pybind11/pybind11.h>

namespace derrick::python {
namespace py = pybind11;

void RegisterJobs(py::module_& m);

/// Where a call without out= makes its private folder: $TMPDIR if set, else /dev/shm where it is
/// writable, else std::filesystem::temp_directory_path().
std::filesystem::path TemporaryBase();

}  // namespace derrick::python
