#pragma once

// lib's plants and controllers for small studies from Python (docs/python.md, "Plants and
// controllers"): derrick.Rig (a preset with overrides), derrick.HoistPlant and
// derrick.TorsionalPlant (the double instantiations of lib/model, stepped by sim::Rk4), and
// derrick.Controller (any speed-loop controller of loop/controller_factory, by type and preset).

#include <pybind11/pybind11.h>

namespace derrick::python {
namespace py = pybind11;

void RegisterPlants(py::module_& m);

}  // namespace derrick::python
