#include "support/report.h"

#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

TEST_CASE("ReportBuilder produces the expected Markdown", "[app]") {
  ReportBuilder report;
  report.Heading(1, "simulate: stick_slip")
      .Paragraph("The bit speed settles in *8 s*.")
      .KeyValue({{"ISE", "0.0123"}, {"job file", "examples/simulate/stick_slip.toml"}})
      .Table({"controller", "ISE [rad^2 s]"}, {{"PI", "0.12"}, {"ADRC | tuned", "0.03"}})
      .Heading(2, "Plots")
      .Image("bit speed against reference", "bit speed (1).png");
  CHECK(report.str() ==
        "# simulate: stick_slip\n"
        "\n"
        "The bit speed settles in *8 s*.\n"
        "\n"
        "- **ISE**: 0.0123\n"
        "- **job file**: examples/simulate/stick_slip.toml\n"
        "\n"
        "| controller | ISE [rad^2 s] |\n"
        "| --- | --- |\n"
        "| PI | 0.12 |\n"
        "| ADRC \\| tuned | 0.03 |\n"
        "\n"
        "## Plots\n"
        "\n"
        "![bit speed against reference](bit%20speed%20%281%29.png)\n");
}

TEST_CASE("ReportBuilder rejects misuse", "[app]") {
  ReportBuilder report;
  CHECK(report.str().empty());
  CHECK_THROWS_AS(report.Heading(0, "x"), std::invalid_argument);
  CHECK_THROWS_AS(report.Heading(7, "x"), std::invalid_argument);
  CHECK_THROWS_AS(report.Table({"a", "b"}, {{"1"}}), std::invalid_argument);
  CHECK_THROWS_AS(report.Table({}, {}), std::invalid_argument);
  CHECK_THROWS_AS(report.Image("plot", "/tmp/plot.png"), std::invalid_argument);
  CHECK_THROWS_AS(report.Image("plot", ""), std::invalid_argument);
  CHECK(report.str().empty());  // Nothing half-added.
}

TEST_CASE("ReportBuilder keeps line breaks from breaking headings and tables", "[app]") {
  ReportBuilder report;
  report.Heading(3, "two\nlines").Table({"a"}, {{"x\ny"}});
  CHECK(report.str() == "### two lines\n\n| a |\n| --- |\n| x<br>y |\n");
}

}  // namespace
}  // namespace derrick::app
