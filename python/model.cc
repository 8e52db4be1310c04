#include "model.h"

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "convert.h"
#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "job/model_json.h"

namespace derrick::python {
namespace {
namespace fs = std::filesystem;
namespace id = derrick::identification;
using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

struct Model {
  app::IdentifiedModelEntry entry;
  nlohmann::json json;  // the entry as models.json holds it (parameters, covariance, continuous form)
};

std::string TypeOf(const app::IdentifiedModel& m) {
  switch (m.index()) {
    case 0: return "oe";
    case 1: return "hw";
    case 2: return "wh";
    case 3: return "narx";
    default: return "nlss";
  }
}

Model Load(const fs::path& path, const std::string& name) {
  Model m{app::ReadIdentifiedModel(path, name), app::FindModelJson(path, name)};
  return m;
}

py::dict Channel(const app::ModelChannel& c) {
  py::dict d;
  d["name"] = c.name;
  d["unit"] = c.unit;
  return d;
}

std::vector<double> Vector(const py::object& a, const std::string& what) {
  const Doubles v = py::cast<Doubles>(py::module_::import("numpy").attr("asarray")(a, "float64"));
  if (v.ndim() != 1) throw py::value_error(what + " must be 1-D, got " + std::to_string(v.ndim()) + "-D");
  return std::vector<double>(v.data(), v.data() + v.size());
}

// NaN or infinity in u or x0, refused by where it is: a model run on it returns NaN from that sample
// on (or a nonlinearity's saturation of inf, which looks like data).
void CheckFinite(const double* v, py::ssize_t n, py::ssize_t columns, const std::string& what) {
  for (py::ssize_t i = 0; i < n; ++i) {
    if (std::isfinite(v[i])) continue;
    const std::string at = columns > 1 ? std::to_string(i / columns) + ", " + std::to_string(i % columns) : std::to_string(i);
    throw py::value_error(what + "[" + at + "] is " + FormatNumber(v[i], 6) + "; expected finite values");
  }
}

py::array_t<double> Simulate(const Model& m, const py::object& u, const py::object& x0) {
  const std::vector<double> initial = x0.is_none() ? std::vector<double>{} : Vector(x0, "x0");
  const Doubles input = py::cast<Doubles>(py::module_::import("numpy").attr("asarray")(u, "float64"));
  CheckFinite(initial.data(), static_cast<py::ssize_t>(initial.size()), 1, "x0");
  CheckFinite(input.data(), input.size(), input.ndim() == 2 ? input.shape(1) : 1, "u");
  const auto* nlss = std::get_if<id::NonlinearStateSpaceModel>(&m.entry.model);
  const auto* narx = std::get_if<id::NarxModel>(&m.entry.model);
  if ((nlss || narx) && input.ndim() == 2) {
    // Several inputs (a state-space or NARX model): u is samples × inputs, and so is the result
    // (samples × outputs).
    const int inputs = nlss ? nlss->inputs : narx->orders.inputs;
    const int state_size = nlss ? nlss->states : id::InitialStateSize(*narx);
    if (!initial.empty() && static_cast<int>(initial.size()) != state_size) {
      throw py::value_error("x0 has " + std::to_string(initial.size()) + " values; model '" + m.entry.name + "' takes " +
                            std::to_string(state_size) + " (its initial state)");
    }
    if (input.shape(1) != inputs) {
      throw py::value_error("u has " + std::to_string(input.shape(1)) + " columns; model '" + m.entry.name + "' has " +
                            std::to_string(inputs) + " inputs");
    }
    id::MimoRecord record;
    record.u.assign(static_cast<size_t>(inputs), std::vector<double>(static_cast<size_t>(input.shape(0))));
    for (py::ssize_t i = 0; i < input.shape(0); ++i) {
      for (py::ssize_t j = 0; j < input.shape(1); ++j) record.u[j][i] = input.at(i, j);
    }
    std::vector<std::vector<double>> y;
    {
      py::gil_scoped_release release;
      y = nlss ? id::Simulate(*nlss, record, initial) : id::Simulate(*narx, record, initial);
    }
    py::array_t<double> out({input.shape(0), static_cast<py::ssize_t>(y.size())});
    auto o = out.mutable_unchecked<2>();
    for (size_t j = 0; j < y.size(); ++j) {
      for (py::ssize_t i = 0; i < input.shape(0); ++i) o(i, j) = y[j][i];
    }
    return out;
  }
  if (input.ndim() != 1) throw py::value_error("u must be 1-D (one input channel), got " + std::to_string(input.ndim()) + "-D");
  const std::vector<double> samples(input.data(), input.data() + input.size());
  std::vector<double> y;
  {
    py::gil_scoped_release release;  // a long record of a nonlinear model takes a while
    y = app::SimulateIdentified(m.entry.model, samples, initial);
  }
  return py::array_t<double>(static_cast<py::ssize_t>(y.size()), y.data());
}

}  // namespace

py::dict LoadAllModels(const fs::path& path) {
  std::ifstream in(path);
  const nlohmann::json file = nlohmann::json::parse(in);
  py::dict models;
  for (const auto& e : file.at("derrick_models")) {
    const std::string name = e.at("name").get<std::string>();
    models[py::str(name)] = py::cast(Load(path, name));
  }
  return models;
}

void RegisterModel(py::module_& m) {
  py::class_<Model>(m, "Model", R"doc(A model fitted by `derrick identify`, as models.json holds it.

    model = derrick.Model.load("out/identify_prototype/models.json", "STF1_case1")
    y = model.simulate(u)            # free run from rest, u in model.input["unit"]
    y = model.simulate(u, x0=[...])  # from an initial state (identify's init window estimates one)

identify()'s result holds every fitted model under result["models"].)doc")
      .def_static(
          "load",
          [](const py::object& path, const py::object& name) {
            const fs::path p = py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
            if (!name.is_none()) return Load(p, name.cast<std::string>());
            std::ifstream in(p);
            if (!in) throw InputError(p.string() + ": cannot be read");
            nlohmann::json file;
            try {
              file = nlohmann::json::parse(in);
            } catch (const nlohmann::json::exception& e) {
              throw InputError(p.string() + ": not JSON: " + e.what());
            }
            const auto models = file.value("derrick_models", nlohmann::json::array());
            if (models.size() != 1) {
              // FindModelJson's message lists the names to choose from.
              app::FindModelJson(p, "");
            }
            return Load(p, models.at(0).at("name").get<std::string>());
          },
          py::arg("path"), py::arg("name") = py::none(),
          "Model `name` of a models.json (name may be left out when the file holds one model). "
          "ValueError naming the file for a missing file, an unknown name (the message lists them) or a malformed entry.")
      .def_property_readonly("name", [](const Model& m) { return m.entry.name; })
      .def_property_readonly("type", [](const Model& m) { return TypeOf(m.entry.model); })
      .def_property_readonly("sample_time", [](const Model& m) { return app::SampleTimeOf(m.entry.model); },
                             "s")
      .def_property_readonly("input", [](const Model& m) { return Channel(m.entry.input); })
      .def_property_readonly("output", [](const Model& m) { return Channel(m.entry.output); })
      .def_property_readonly("json", [](const Model& m) { return JsonToPython(m.json); },
                             "the models.json entry: parameters, their covariance, the continuous form")
      .def("simulate", &Simulate, py::arg("u"), py::arg("x0") = py::none(),
           "Free-run output for the input samples u (1-D; samples x inputs for a multi-input state-space model), "
           "from rest or from the initial state x0, as identify validated it. Returns a NumPy array.")
      .def("__repr__", [](const Model& m) {
        return "<derrick.Model " + m.entry.name + " (" + TypeOf(m.entry.model) + "), " + m.entry.input.name + " [" +
               m.entry.input.unit + "] -> " + m.entry.output.name + " [" + m.entry.output.unit + "]>";
      });
}

}  // namespace derrick::python
