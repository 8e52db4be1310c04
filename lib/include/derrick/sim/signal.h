#pragma once

// A scenario signal: a scalar function of simulated time, held as data.
//
// A scenario (DESIGN.md §4) drives the plant and the controllers with references (joystick, block
// position, ROP, WOB), disturbances and parameters that change with time (rock stiffness, pipe
// count). Each of those is a Signal: a small value type, built once by a factory from a job file
// or from code, then evaluated at every step of the simulation loop.
//
//   using derrick::sim::Signal;
//   const Signal wob_ref = Signal::Ramp(/*start_time=*/2.0, /*slope=*/5e3, /*initial=*/0.0,
//                                       /*end_time=*/12.0);           // N, ramps to 50 kN
//   const Signal rpm_ref = Signal::Step(1.0, 0.0, 120.0 * units::kRpm);  // rad/s
//   for (double t = 0.0; t < t_end; t += dt) {
//     const double wob = wob_ref(t);
//     ...
//   }
//
// Units. A Signal has no unit: it returns whatever the factory was given, and every factory
// expects SI (seconds for time, and the SI unit of the quantity for values). Convert at the
// boundary, either on the parameters (`Signal::Constant(units::ToSi(6.0, "rpm"))`) or on the whole
// signal with Scaled (`Signal::FromCsvColumn(...).Scaled(units::kKiloPoundForce)`).
//
// Cost. Copying a Signal copies its data (a Table or a short PRBS owns a vector), so copy it
// outside the step loop. Evaluation is const, allocation-free, reentrant and safe to call from
// many threads on the same object: a switch over a std::variant, no virtual call.
//
// Time must be finite. Behaviour for negative times is stated for each factory; most hold their
// initial value.
//
// Every factory throws InputError for a nonsensical parameter (NaN or infinite value, negative
// period, non-increasing table times, ...). The message names the factory and the parameter.

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace derrick::io {
struct Dataset;
}

namespace derrick::sim {

class Signal final {
 public:
  /// The zero signal, so that a Signal can be a default member of a scenario struct.
  Signal();

  /// value for all t.
  static Signal Constant(double value);

  /// `before` for t < time, `after` for t >= time (right-continuous: the value at t = time is
  /// `after`).
  static Signal Step(double time, double before, double after);

  /// `initial` for t < start_time, then initial + slope * (t - start_time) until end_time, then
  /// held at the value reached at end_time. The default end_time (+infinity) ramps for ever.
  /// `slope` is in (value unit)/s. Requires end_time > start_time.
  static Signal Ramp(double start_time, double slope, double initial,
                     double end_time = std::numeric_limits<double>::infinity());

  /// Piecewise-linear interpolation through (times[i], values[i]). Before times.front() the signal
  /// holds values.front() and after times.back() it holds values.back(); it never extrapolates.
  /// A single point gives a constant. Requires at least one point, equal lengths, finite entries
  /// and strictly increasing times. Evaluation is a binary search, O(log n).
  static Signal Table(std::vector<double> times, std::vector<double> values);

  /// offset + amplitude * sin(2*pi*frequency_hz*t + phase_rad), for all t. frequency_hz is the
  /// signal frequency in cycles per second (not a rotational speed); it must be >= 0.
  static Signal Sine(double amplitude, double frequency_hz, double phase_rad = 0.0,
                     double offset = 0.0);

  /// A linear-frequency sweep from f0_hz at start_time to f1_hz at end_time, for frequency-response
  /// identification. With tau = t - start_time and T = end_time - start_time:
  ///   offset + amplitude * sin(2*pi*(f0*tau + (f1 - f0)*tau^2/(2*T)))   for 0 <= tau <= T,
  ///   offset                                                            otherwise.
  /// The instantaneous frequency is f0 + (f1 - f0)*tau/T; the sweep starts at phase 0, so the
  /// signal is continuous at start_time but in general not at end_time. Requires
  /// end_time > start_time and f0_hz, f1_hz >= 0. f1_hz < f0_hz sweeps downwards.
  static Signal Chirp(double amplitude, double f0_hz, double f1_hz, double start_time,
                      double end_time, double offset = 0.0);

  /// A maximal-length pseudo-random binary sequence, for identification: offset + amplitude when
  /// the current bit is 1, offset - amplitude when it is 0, each bit held for bit_period seconds.
  ///
  /// The bits come from a Fibonacci LFSR of register_bits = n stages (2 <= n <= 31) with the
  /// primitive feedback taps of Xilinx XAPP052 (e.g. n = 7: stages 7 and 6). Bit k (k = 0, 1, ...)
  /// is held on [k*bit_period, (k+1)*bit_period) and is the output of the last stage after k
  /// shifts from the register state `seed`; the low n bits of seed are the initial stages, so
  /// they must not all be zero. The sequence is periodic with period (2^n - 1) bits, that is
  /// (2^n - 1)*bit_period seconds, and repeats in both directions (negative t included). Each
  /// period holds 2^(n-1) ones and 2^(n-1) - 1 zeros, so its mean is offset + amplitude/(2^n - 1).
  /// The same arguments always give the same signal.
  ///
  /// Choose n and bit_period so that the period is longer than the settling time of the system
  /// under test, and bit_period short enough to excite its bandwidth.
  ///
  /// For n <= 20 the period is precomputed as a bit vector (at most 128 KiB); evaluation is O(1).
  /// Longer registers are evaluated by polynomial jump-ahead, O(n log k) word operations per call,
  /// so as not to store up to 2^31 bits.
  ///
  /// Misuse: bit switches happen at t = k*bit_period up to floating-point rounding of t/bit_period;
  /// sample inside a bit, not at its edge, when comparing values.
  static Signal Prbs(double amplitude, double offset, double bit_period, int register_bits,
                     std::uint32_t seed);

  /// A Table read from two named columns of a CSV file by the project's CSV reader
  /// (io::ReadCsvDataset, derrick/io/csv_dataset.h), so the file follows its rules and its errors
  /// read like every other CSV error: comma-separated, the header on the first line that is not
  /// blank and not a '#' comment, blank and '#' lines skipped anywhere, optional double quotes,
  /// UTF-8 BOM and CRLF accepted, and a cell for every header cell on every row. Only the two
  /// named columns are parsed; the others may hold anything (a note, a date).
  ///
  /// A header cell may carry a unit after the name, in brackets or parentheses: "time [s]",
  /// "Depth(ft)". A column is named as CsvOptions::index_column names it: by the name before the
  /// unit ("time" finds "time [s]"), or by the whole header cell ("Depth(ft)"). When two columns
  /// share a name in different units, the first keeps the bare name and a later one is called
  /// "name [unit]": in "depth [m],depth [ft]", "depth" is the metres and "depth [ft]" the feet.
  ///
  /// Time: if the time column's header has a unit, it must be a time unit and the times are
  /// converted to seconds ("t [min]" is multiplied by 60); with no unit they are taken as seconds.
  /// Times must be strictly increasing.
  /// Values: the value column's unit is not interpreted; each value is read as a number v and
  /// stored as value_scale * v + value_offset, so give the conversion to SI there, e.g.
  /// value_scale = units::kKiloPoundForce for a "WOB [klb]" column.
  ///
  /// Every cell of the two columns must be a finite number (an empty cell is an error, not zero).
  /// At least one data row is required. Errors (missing file, missing column, bad cell,
  /// non-increasing time, no rows, the same column twice) throw InputError naming the file, then
  /// the line ("path:3: ") and the column where there is one; an overflow of value_scale or of
  /// the time unit names the data row instead, since the reader keeps no line numbers.
  static Signal FromCsvColumn(const std::string& path, const std::string& time_column,
                              const std::string& value_column, double value_scale = 1.0,
                              double value_offset = 0.0);

  /// As FromCsvColumn, the values converted to `si_unit` by the unit they are in: the value
  /// column's header unit ("v [ft/min]") where it has one, which must measure what si_unit
  /// measures (a known unit, else InputError), otherwise `declared_unit`, otherwise si_unit. A
  /// declared unit that converts otherwise than the header's is an InputError: which one is meant
  /// cannot be told (a "v [ft/min]" column was read as m/s, 197 times too fast).
  static Signal FromCsvColumnIn(const std::string& path, const std::string& time_column,
                                const std::string& value_column, std::string_view si_unit,
                                std::string_view declared_unit = {});

  /// The signal factor * s(t) + offset, e.g. to convert a signal given in rig units to SI.
  /// Both arguments must be finite.
  Signal Scaled(double factor, double offset = 0.0) const;

  /// The value at time t (s).
  double operator()(double t) const;

 private:
  // The two columns ReadSignalColumns read, as a Table: times converted by their header unit,
  // values by value_scale and value_offset.
  static Signal FromCsvData(const std::string& path, const io::Dataset& data, double value_scale, double value_offset);

  struct ConstantData {
    double value;
  };
  struct StepData {
    double time, before, after;
  };
  struct RampData {
    double start_time, slope, initial, end_time;
  };
  struct TableData {
    std::vector<double> times, values;
  };
  struct SineData {
    double amplitude, omega, phase, offset;
  };
  struct ChirpData {
    double amplitude, f0, f1, start_time, duration, offset;
  };
  struct PrbsData {
    double amplitude, offset, bit_period;
    int register_bits;
    std::uint64_t period_bits;  // 2^n - 1
    // n <= 20: bit k of the period at bits[k / 64] >> (k % 64).
    std::vector<std::uint64_t> bits;
    // n > 20, jump-ahead: feedback polynomial (bit i = coefficient of x^i, x^n included), and the
    // first n output bits as a mask (bit i = output bit i); see signal.cc.
    std::uint64_t polynomial;
    std::uint64_t first_bits;
  };
  using Data =
      std::variant<ConstantData, StepData, RampData, TableData, SineData, ChirpData, PrbsData>;

  explicit Signal(Data data);

  static double Evaluate(const ConstantData& d, double t);
  static double Evaluate(const StepData& d, double t);
  static double Evaluate(const RampData& d, double t);
  static double Evaluate(const TableData& d, double t);
  static double Evaluate(const SineData& d, double t);
  static double Evaluate(const ChirpData& d, double t);
  static double Evaluate(const PrbsData& d, double t);

  Data data_;
  // Applied after the variant, so that Scaled composes without nesting signals.
  double factor_ = 1.0;
  double offset_ = 0.0;
};

}  // namespace derrick::sim
