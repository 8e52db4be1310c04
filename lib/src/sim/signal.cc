#include "derrick/sim/signal.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <numbers>
#include <utility>

#include "derrick/input_error.h"
#include "derrick/io/text.h"
#include "derrick/io/csv_dataset.h"
#include "derrick/io/dataset.h"
#include "derrick/units/units.h"

namespace derrick::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Shortest text that reads back as the same double, so messages show what the user wrote.
std::string Num(double x) {
  std::array<char, 32> buffer;
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), x);
  return std::string(buffer.data(), result.ptr);
}

void RequireFinite(const char* factory, const char* name, double value) {
  if (!std::isfinite(value)) {
    throw InputError(io::ToLower(factory) + " signal: " + name + " is " + Num(value) +
                     ", expected a finite number");
  }
}

// ---------------------------------------------------------------------------------------------
// PRBS

// Feedback taps (1-based stage numbers) of maximal-length Fibonacci LFSRs, from Xilinx XAPP052
// "Efficient Shift Registers, LFSR Counters, and Long Pseudo-Random Sequence Generators", table 3.
// Index = number of stages. Every entry was checked to give period 2^n - 1 by stepping a whole
// period; signal_test.cc repeats that for n <= 16 and checks the jump-ahead against stepping.
// clang-format off
constexpr std::array<std::array<int, 4>, 32> kTaps = {{
    {},             {},             {2, 1},         {3, 2},         {4, 3},
    {5, 3},         {6, 5},         {7, 6},         {8, 6, 5, 4},   {9, 5},
    {10, 7},        {11, 9},        {12, 6, 4, 1},  {13, 4, 3, 1},  {14, 5, 3, 1},
    {15, 14},       {16, 15, 13, 4}, {17, 14},      {18, 11},       {19, 6, 2, 1},
    {20, 17},       {21, 19},       {22, 21},       {23, 18},       {24, 23, 22, 17},
    {25, 22},       {26, 6, 2, 1},  {27, 5, 2, 1},  {28, 25},       {29, 27},
    {30, 6, 4, 1},  {31, 28},
}};
// clang-format on

constexpr int kMaxTabulatedRegisterBits = 20;

// Bit (t - 1) set for each tap t: the stages XOR-ed into the feedback.
std::uint32_t TapMask(int n) {
  std::uint32_t mask = 0;
  for (int t : kTaps[n]) {
    if (t > 0) mask |= std::uint32_t{1} << (t - 1);
  }
  return mask;
}

// Register convention: bit (j - 1) of `state` is stage j. A shift feeds parity(taps) into stage 1
// and moves stage j to j + 1; the output is stage n.
class FibonacciLfsr {
 public:
  FibonacciLfsr(int n, std::uint32_t seed)
      : n_(n),
        mask_(static_cast<std::uint32_t>((std::uint64_t{1} << n) - 1)),
        taps_(TapMask(n)),
        state_(seed & mask_) {}
  int output() const { return static_cast<int>((state_ >> (n_ - 1)) & 1u); }
  void Shift() {
    const std::uint32_t feedback = std::popcount(state_ & taps_) & 1u;
    state_ = ((state_ << 1) | feedback) & mask_;
  }

 private:
  int n_;
  std::uint32_t mask_, taps_, state_;
};

// The output bits a_k satisfy a_k = XOR over taps t of a_{k-t}, whose characteristic polynomial is
// p(x) = x^n + sum over taps t of x^(n - t) over GF(2) (the tap t = n gives the constant 1).
// Then a_k = sum_i r_i a_i, where x^k mod p = sum_i r_i x^i: bit k costs one modular power
// instead of k shifts.
std::uint64_t FeedbackPolynomial(int n) {
  std::uint64_t p = std::uint64_t{1} << n;
  for (int t : kTaps[n]) {
    if (t > 0) p |= std::uint64_t{1} << (n - t);
  }
  return p;
}

// a * b mod p over GF(2), for a, b of degree < n.
std::uint64_t MulMod(std::uint64_t a, std::uint64_t b, std::uint64_t p, int n) {
  std::uint64_t r = 0;
  for (int i = n - 1; i >= 0; --i) {
    r <<= 1;
    if ((r >> n) & 1u) r ^= p;
    if ((b >> i) & 1u) r ^= a;
  }
  return r;
}

// x^k mod p, by square-and-multiply from the top bit of k.
std::uint64_t PowXMod(std::uint64_t k, std::uint64_t p, int n) {
  std::uint64_t r = 1;
  for (int i = 63 - std::countl_zero(k | 1u); i >= 0; --i) {
    r = MulMod(r, r, p, n);
    if ((k >> i) & 1u) {
      r <<= 1;
      if ((r >> n) & 1u) r ^= p;
    }
  }
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Factories

Signal::Signal() : Signal(ConstantData{0.0}) {}

Signal::Signal(Data data) : data_(std::move(data)) {}

Signal Signal::Constant(double value) {
  RequireFinite("Constant", "value", value);
  return Signal(ConstantData{value});
}

Signal Signal::Step(double time, double before, double after) {
  RequireFinite("Step", "time", time);
  RequireFinite("Step", "before", before);
  RequireFinite("Step", "after", after);
  return Signal(StepData{time, before, after});
}

Signal Signal::Ramp(double start_time, double slope, double initial, double end_time) {
  RequireFinite("Ramp", "start_time", start_time);
  RequireFinite("Ramp", "slope", slope);
  RequireFinite("Ramp", "initial", initial);
  if (std::isnan(end_time) || !(end_time > start_time)) {
    throw InputError("ramp signal: end_time is " + Num(end_time) +
                     ", expected greater than start_time (" + Num(start_time) + ")");
  }
  if (std::isfinite(end_time)) {
    RequireFinite("Ramp", "the value reached at end_time",
                  initial + slope * (end_time - start_time));
  }
  return Signal(RampData{start_time, slope, initial, end_time});
}

Signal Signal::Table(std::vector<double> times, std::vector<double> values) {
  if (times.empty()) {
    throw InputError("table signal: no points, expected at least one (time, value) pair");
  }
  if (times.size() != values.size()) {
    throw InputError("table signal: " + std::to_string(times.size()) + " times but " +
                     std::to_string(values.size()) + " values, expected equal lengths");
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]) || !std::isfinite(values[i])) {
      throw InputError("table signal: point " + std::to_string(i) + " is (" + Num(times[i]) +
                       ", " + Num(values[i]) + "), expected finite numbers");
    }
    if (i > 0 && !(times[i] > times[i - 1])) {
      throw InputError("table signal: times[" + std::to_string(i) + "] = " + Num(times[i]) +
                       " is not greater than times[" + std::to_string(i - 1) +
                       "] = " + Num(times[i - 1]) + ", expected strictly increasing times");
    }
  }
  return Signal(TableData{std::move(times), std::move(values)});
}

Signal Signal::Sine(double amplitude, double frequency_hz, double phase_rad, double offset) {
  RequireFinite("Sine", "amplitude", amplitude);
  RequireFinite("Sine", "frequency_hz", frequency_hz);
  RequireFinite("Sine", "phase_rad", phase_rad);
  RequireFinite("Sine", "offset", offset);
  if (frequency_hz < 0.0) {
    throw InputError("sine signal: frequency_hz is " + Num(frequency_hz) + ", expected >= 0");
  }
  return Signal(SineData{amplitude, kTwoPi * frequency_hz, phase_rad, offset});
}

Signal Signal::Chirp(double amplitude, double f0_hz, double f1_hz, double start_time,
                     double end_time, double offset) {
  RequireFinite("Chirp", "amplitude", amplitude);
  RequireFinite("Chirp", "f0_hz", f0_hz);
  RequireFinite("Chirp", "f1_hz", f1_hz);
  RequireFinite("Chirp", "start_time", start_time);
  RequireFinite("Chirp", "end_time", end_time);
  RequireFinite("Chirp", "offset", offset);
  if (f0_hz < 0.0 || f1_hz < 0.0) {
    throw InputError("chirp signal: frequencies are f0_hz = " + Num(f0_hz) +
                     " and f1_hz = " + Num(f1_hz) + ", expected both >= 0");
  }
  if (!(end_time > start_time)) {
    throw InputError("chirp signal: end_time is " + Num(end_time) +
                     ", expected greater than start_time (" + Num(start_time) + ")");
  }
  return Signal(ChirpData{amplitude, f0_hz, f1_hz, start_time, end_time - start_time, offset});
}

Signal Signal::Prbs(double amplitude, double offset, double bit_period, int register_bits,
                    std::uint32_t seed) {
  RequireFinite("Prbs", "amplitude", amplitude);
  RequireFinite("Prbs", "offset", offset);
  RequireFinite("Prbs", "bit_period", bit_period);
  if (!(bit_period > 0.0)) {
    throw InputError("prbs signal: bit_period is " + Num(bit_period) + " s, expected > 0");
  }
  if (register_bits < 2 || register_bits > 31) {
    throw InputError("prbs signal: bits (the shift register's length) is " + std::to_string(register_bits) +
                     ", expected 2 to 31");
  }
  const int n = register_bits;
  const std::uint64_t period = (std::uint64_t{1} << n) - 1;
  if ((seed & period) == 0) {
    throw InputError("prbs signal: seed " + std::to_string(seed) +
                     " has no bit set among its low " + std::to_string(n) +
                     " bits, expected a nonzero initial register");
  }

  PrbsData d{amplitude, offset, bit_period, n, period, {}, FeedbackPolynomial(n), 0};
  FibonacciLfsr lfsr(n, seed);
  if (n <= kMaxTabulatedRegisterBits) {
    d.bits.assign((period + 63) / 64, 0);
    for (std::uint64_t k = 0; k < period; ++k, lfsr.Shift()) {
      d.bits[k / 64] |= static_cast<std::uint64_t>(lfsr.output()) << (k % 64);
    }
  } else {
    for (int i = 0; i < n; ++i, lfsr.Shift()) {
      d.first_bits |= static_cast<std::uint64_t>(lfsr.output()) << i;
    }
  }
  return Signal(std::move(d));
}

namespace {

// The two columns of a signal CSV, values as written (the callers convert them), the time column's
// header unit still to be checked.
io::Dataset ReadSignalColumns(const std::string& path, const std::string& time_column, const std::string& value_column) {
  // The project's one CSV reader, so that this file means what it means to an identify or fit-rop
  // job, and fails with the same located messages (derrick/io/csv_dataset.h).
  io::CsvOptions options;
  options.delimiter = ',';
  options.comment = '#';
  options.index_column = time_column;
  options.index_kind = "time";  // a column without a unit is in seconds
  options.to_si = false;        // values as written: value_scale and value_offset convert them
  options.null_values = {};     // an empty cell is an error, never a missing sample or zero
  options.columns = {value_column};
  const io::Dataset data = io::ReadCsvDataset(path, options);
  if (data.channels.empty()) {
    throw InputError(data.header_where + ": the time column '" + time_column + "' and the value column '" +
                     value_column + "' are the same column '" + data.index_name +
                     "', expected two different columns");
  }
  return data;
}

}  // namespace

Signal Signal::FromCsvColumn(const std::string& path, const std::string& time_column,
                             const std::string& value_column, double value_scale,
                             double value_offset) {
  RequireFinite("FromCsvColumn", "value_scale", value_scale);
  RequireFinite("FromCsvColumn", "value_offset", value_offset);
  const io::Dataset data = ReadSignalColumns(path, time_column, value_column);
  return FromCsvData(path, data, value_scale, value_offset);
}

Signal Signal::FromCsvColumnIn(const std::string& path, const std::string& time_column,
                               const std::string& value_column, std::string_view si_unit,
                               std::string_view declared_unit) {
  const io::Dataset data = ReadSignalColumns(path, time_column, value_column);
  const io::Channel& column = data.channels.front();
  const std::string where = data.header_where + ": the value column '" + column.name + "'";
  std::string unit = declared_unit.empty() ? std::string(si_unit) : std::string(declared_unit);
  if (!column.source_unit.empty()) {
    units::CheckSameDimension(column.source_unit, si_unit, where);
    if (!declared_unit.empty()) {
      const auto same = [&](double v) { return units::ToSi(v, declared_unit) == units::ToSi(v, column.source_unit); };
      if (!same(0.0) || !same(1.0)) {
        throw InputError(where + " is in " + column.source_unit + " by its header, but the signal's unit is " +
                         std::string(declared_unit) + ": give the header's unit or none");
      }
    }
    unit = column.source_unit;
  }
  const double offset = units::ToSi(0.0, unit);
  return FromCsvData(path, data, units::ToSi(1.0, unit) - offset, offset);
}

Signal Signal::FromCsvData(const std::string& path, const io::Dataset& data, double value_scale, double value_offset) {
  const io::Channel& column = data.channels.front();

  // The reader has refused a known unit that is not one of time; one it does not know is refused
  // here, since to_si = false lets it through.
  double time_scale = 1.0;
  if (!data.index_source_unit.empty()) {
    units::CheckSameDimension(data.index_source_unit, "s",
                              data.header_where + ": the time column '" + data.index_name + "'");
    time_scale = units::LookupUnit(data.index_source_unit).scale;
  }
  std::vector<double> times(data.rows());
  std::vector<double> values(data.rows());
  for (std::size_t k = 0; k < data.rows(); ++k) {
    times[k] = time_scale * data.index[k];
    values[k] = value_scale * column.values[k] + value_offset;
    // Rows rather than lines: the reader keeps no line numbers, and rows skip blank and '#' lines.
    if (!std::isfinite(times[k])) {
      throw InputError(path + ": data row " + std::to_string(k + 1) + ": the time column '" + data.index_name +
                       "': " + Num(data.index[k]) + " " + data.index_source_unit + " overflows in seconds");
    }
    if (!std::isfinite(values[k])) {
      throw InputError(path + ": data row " + std::to_string(k + 1) + ": the value column '" + column.name +
                       "': value_scale * value + value_offset overflows");
    }
  }
  return Table(std::move(times), std::move(values));
}

Signal Signal::Scaled(double factor, double offset) const {
  RequireFinite("Scaled", "factor", factor);
  RequireFinite("Scaled", "offset", offset);
  Signal result = *this;
  result.factor_ = factor * factor_;
  result.offset_ = factor * offset_ + offset;
  return result;
}

// ---------------------------------------------------------------------------------------------
// Evaluation

double Signal::operator()(double t) const {
  const double raw = std::visit([t](const auto& d) { return Evaluate(d, t); }, data_);
  return factor_ * raw + offset_;
}

double Signal::Evaluate(const ConstantData& d, double /*t*/) { return d.value; }

double Signal::Evaluate(const StepData& d, double t) { return t < d.time ? d.before : d.after; }

double Signal::Evaluate(const RampData& d, double t) {
  if (t < d.start_time) return d.initial;
  return d.initial + d.slope * (std::min(t, d.end_time) - d.start_time);
}

double Signal::Evaluate(const TableData& d, double t) {
  if (std::isnan(t)) return t;  // the search below would index past the end
  if (t <= d.times.front()) return d.values.front();
  if (t >= d.times.back()) return d.values.back();
  const std::size_t i = static_cast<std::size_t>(
      std::upper_bound(d.times.begin(), d.times.end(), t) - d.times.begin() - 1);
  const double w = (t - d.times[i]) / (d.times[i + 1] - d.times[i]);
  return d.values[i] + w * (d.values[i + 1] - d.values[i]);
}

double Signal::Evaluate(const SineData& d, double t) {
  return d.offset + d.amplitude * std::sin(d.omega * t + d.phase);
}

double Signal::Evaluate(const ChirpData& d, double t) {
  const double tau = t - d.start_time;
  if (!(tau >= 0.0 && tau <= d.duration)) return d.offset;
  const double cycles = d.f0 * tau + (d.f1 - d.f0) * tau * tau / (2.0 * d.duration);
  return d.offset + d.amplitude * std::sin(kTwoPi * cycles);
}

double Signal::Evaluate(const PrbsData& d, double t) {
  const double bit_index = std::floor(t / d.bit_period);
  // Converting a non-finite double to an integer is undefined; there is no bit to give.
  if (!std::isfinite(bit_index)) return std::numeric_limits<double>::quiet_NaN();
  // fmod is exact here, and keeps the index in range for times far beyond 2^63 bits.
  const double period = static_cast<double>(d.period_bits);
  double k_real = std::fmod(bit_index, period);
  if (k_real < 0.0) k_real += period;
  const auto k = static_cast<std::uint64_t>(k_real);
  const bool bit =
      d.bits.empty() ? (std::popcount(PowXMod(k, d.polynomial, d.register_bits) & d.first_bits) & 1)
                     : ((d.bits[k / 64] >> (k % 64)) & 1u);
  return bit ? d.offset + d.amplitude : d.offset - d.amplitude;
}

}  // namespace derrick::sim
