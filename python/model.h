#pragma once

// derrick.Model: a model fitted by `derrick identify` (OE, Hammerstein–Wiener, Wiener–Hammerstein,
// NARX, nonlinear state space), rebuilt from models.json by apps/job/model_json.h, the reader
// `derrick simulate` uses, and simulated by the same free-run code that validated it.

#include <filesystem>

#include <pybind11/pybind11.h>

namespace derrick::python {
namespace py = pybind11;

void RegisterModel(py::module_& m);

/// {name: derrick.Model} for every model of the models.json at `path` (identify's result).
py::dict LoadAllModels(const std::filesystem::path& path);

}  // namespace derrick::python
