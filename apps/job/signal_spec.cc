#include "job/signal_spec.h"

#include <limits>

#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "derrick/units/units.h"

namespace derrick::app {

sim::Signal ReadSignal(const JobTable& parent, std::string_view key, std::string_view si_unit) {
  const std::string type_of = parent.TypeOf(key);
  if (type_of != "table") return sim::Signal::Constant(parent.Quantity(key, si_unit));
  const JobTable t = parent.Table(key);
  if (!t.Has("type") && t.Has("value")) return sim::Signal::Constant(parent.Quantity(key, si_unit));
  const std::string type =
      t.Choice("type", {"constant", "step", "ramp", "table", "sine", "chirp", "prbs", "csv"}, "constant");
  const std::string unit = t.String("unit", si_unit);
  try {
    units::CheckSameDimension(unit, si_unit, t.Where("unit"));
  } catch (const InputError& e) {
    t.Fail("unit", std::string("has the wrong dimension: ") + e.what());
  }
  // Values are converted by scale and offset (the offset matters only for temperatures).
  const double scale = units::ToSi(1.0, unit) - units::ToSi(0.0, unit);
  const double offset = units::ToSi(0.0, unit);
  auto si = [&](double v) { return v * scale + offset; };
  try {
    if (type == "constant") return sim::Signal::Constant(si(t.Number("value")));
    if (type == "step") {
      return sim::Signal::Step(t.Number("time"), si(t.Number("before", 0.0)), si(t.Number("after")));
    }
    if (type == "ramp") {
      return sim::Signal::Ramp(t.Number("start", 0.0), t.Number("slope") * scale, si(t.Number("initial", 0.0)),
                               t.Number("end", std::numeric_limits<double>::infinity()));
    }
    if (type == "table") {
      std::vector<double> v = t.Numbers("value");
      for (double& x : v) x = si(x);
      return sim::Signal::Table(t.Numbers("time"), std::move(v));
    }
    if (type == "sine") {
      return sim::Signal::Sine(t.Number("amplitude") * scale, t.Positive("frequency", std::nullopt, true),
                               t.Number("phase", 0.0), si(t.Number("offset", 0.0)));
    }
    if (type == "chirp") {
      return sim::Signal::Chirp(t.Number("amplitude") * scale, t.Number("f0"), t.Number("f1"), t.Number("start"),
                                t.Number("end"), si(t.Number("offset", 0.0)));
    }
    if (type == "prbs") {
      const int64_t seed = t.Integer("seed", 1);
      if (seed <= 0 || seed > 0xffffffffLL) t.Fail("seed", "expected an integer in 1 .. 2^32-1");
      return sim::Signal::Prbs(t.Number("amplitude") * scale, si(t.Number("offset", 0.0)), t.Positive("bit_period"),
                               t.Int("bits", 10), static_cast<uint32_t>(seed));
    }
    // csv
    const std::filesystem::path file = t.InputFile("file");
    // The column's header unit converts it where it has one ("v [ft/min]" was read as m/s).
    return sim::Signal::FromCsvColumnIn(file.string(), t.String("time_column"), t.String("value_column"), si_unit,
                                        t.Has("unit") ? std::string_view(unit) : std::string_view());
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find(t.Where()) == 0 || what.rfind(t.file().string() + ":", 0) == 0) throw;  // already placed
    t.Fail({}, what);
  }
}

void CheckRockStiffness(const JobTable& parent, std::string_view key, const sim::Signal& eps, double sample_time,
                        double end) {
  if (const auto t = FirstSampleBreaking(eps, sample_time, end, [](double v) { return v >= 0.0 && v <= 1e12; })) {
    parent.Fail(key, "is " + FormatNumber(eps(*t), 6) + " Pa at t = " + FormatNumber(*t, 6) +
                         " s: a rock's intrinsic specific energy (3.22) is >= 0 and at most 1e12 Pa");
  }
}

std::string_view SignalHelp() {
  return R"(Signals (references, disturbances, rock stiffness, ...) are written as
  key = 3.0                        a constant in SI
  key = "6 rpm"                    a constant with a unit
  key = { type = "step", time = 1.0, before = 0, after = 6, unit = "rpm" }
  types and their keys (values in `unit`, times in s, frequencies in Hz):
    constant: value | step: time, before = 0, after | ramp: start = 0, slope (unit/s), initial = 0, end = inf
    table: time = [...], value = [...] (piecewise linear) | sine: amplitude, frequency, phase = 0, offset = 0
    chirp: amplitude, f0, f1, start, end, offset = 0 | prbs: amplitude, offset = 0, bit_period, bits = 10, seed = 1
    csv: file (relative to the job file), time_column, value_column; the values are in the value
      column's header unit ("v [ft/min]") where it has one, else in `unit` (a `unit` that differs
      from the header's is an error))";
}

}  // namespace derrick::app
