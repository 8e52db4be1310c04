// DataLabel: a figure calls a record "simulated" only when derrick generated it, whatever its file
// is called (a measured log named simulated_run.csv was drawn as derrick's simulation).

#include "job/experiment_spec.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

TEST_CASE("DataLabel: generated records are simulated logs, files are measured whatever their name", "[app]") {
  io::Dataset file;
  file.source = "simulated_run.csv";
  CHECK(DataLabel(file) == "measured");
  io::Dataset generated;
  generated.source = "simulated: derrick's prototype model";
  generated.generated = true;
  CHECK(DataLabel(generated) == "simulated log (derrick's model)");
}

}  // namespace
}  // namespace derrick::app
