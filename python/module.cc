// The `derrick` Python module (issue 20; docs/python.md). One file per concept: jobs.cc (the
// subcommands as functions), convert.cc (dict ↔ TOML/JSON, tables ↔ CSV/NumPy), model.cc
// (identified models), plants.cc (lib's plants and controllers), run_control.cc (errors, progress,
// Ctrl-C).

#include <pybind11/pybind11.h>

#include "jobs.h"
#include "model.h"
#include "plants.h"
#include "run_control.h"

PYBIND11_MODULE(derrick, m) {
  m.doc() = R"doc(derrick: models, closed-loop simulation, controller tuning, system identification, observers and
ROP optimisation for drilling rigs, from Python.

    import derrick
    result = derrick.simulate({"name": "step", ...})     # a job as a dict, TOML text or a pathlib.Path
    result["summary"]                                     # summary.json as a dict
    result["series"]["timeseries"]["hook_speed [m/s]"]    # NumPy arrays, keyed "name [unit]"

Bad input raises ValueError with the command line's located message. Progress goes to
logging.getLogger("derrick"); Ctrl-C stops a run and leaves nothing. See docs/python.md.)doc";
  m.attr("__version__") = DERRICK_VERSION;
  derrick::python::RegisterErrors(m);
  derrick::python::RegisterJobs(m);
  derrick::python::RegisterModel(m);
  derrick::python::RegisterPlants(m);
}
