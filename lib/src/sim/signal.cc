#include "derrick/sim/signal.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string_view>
#include <system_error>
#include <utility>

// fast-cpp-csv-parser is not warning-clean under -Wall -Wextra, and the build includes it as a
// normal (not system) header; its warnings are not ours to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wparentheses"
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#include <csv.h>
#pragma GCC diagnostic pop

#include "derrick/input_error.h"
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
    throw InputError(std::string("Signal::") + factory + ": " + name + " is " + Num(value) +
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

// ---------------------------------------------------------------------------------------------
// CSV

// Comma-separated, optional double quotes, spaces and tabs trimmed, '#' lines and blank lines
// skipped: what spreadsheet and logger exports produce.
using CsvReader = io::CSVReader<2, io::trim_chars<' ', '\t'>, io::double_quote_escape<',', '"'>,
                                io::throw_on_overflow, io::single_and_empty_line_comment<'#'>>;

struct HeaderCell {
  std::string text;  // trimmed and unquoted, exactly as CSVReader::read_header compares it
  std::string name;  // text without a trailing "[unit]" or "(unit)"
  std::string unit;  // the unit inside the brackets, trimmed; empty if none
};

std::string_view TrimSpaces(std::string_view s) {
  const std::size_t first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

HeaderCell SplitUnit(std::string text) {
  HeaderCell cell{text, text, ""};
  if (text.empty()) return cell;
  const char close = text.back();
  if (close != ']' && close != ')') return cell;
  const std::size_t open = text.find_last_of(close == ']' ? '[' : '(');
  if (open == std::string::npos) return cell;
  cell.name = std::string(TrimSpaces(std::string_view(text).substr(0, open)));
  cell.unit =
      std::string(TrimSpaces(std::string_view(text).substr(open + 1, text.size() - open - 2)));
  return cell;
}

// The header cells, split and unquoted by the same fast-cpp-csv-parser routines that
// CSVReader::read_header applies, so that the text found here is the text read_header matches.
// A first pass is needed because read_header takes exact names and a header may carry units.
std::vector<HeaderCell> ReadHeaderCells(const std::string& path) {
  CsvReader reader(path);
  char* line = nullptr;
  do {
    line = reader.next_line();
    if (line == nullptr) {
      throw InputError(path + ": no header line, expected a header naming the columns");
    }
  } while (io::single_and_empty_line_comment<'#'>::is_comment(line));
  std::vector<HeaderCell> cells;
  while (line != nullptr) {
    char* begin = nullptr;
    char* end = nullptr;
    io::detail::chop_next_column<io::double_quote_escape<',', '"'>>(line, begin, end);
    io::trim_chars<' ', '\t'>::trim(begin, end);
    io::double_quote_escape<',', '"'>::unescape(begin, end);
    cells.push_back(SplitUnit(std::string(begin, end)));
  }
  return cells;
}

std::string ListHeader(const std::vector<HeaderCell>& cells) {
  std::string out;
  for (const HeaderCell& c : cells) {
    if (!out.empty()) out += ", ";
    out += "'" + c.text + "'";
  }
  return out;
}

const HeaderCell& FindColumn(const std::vector<HeaderCell>& cells, const std::string& wanted,
                             const std::string& path, const char* role) {
  for (const HeaderCell& c : cells) {
    if (c.text == wanted) return c;
  }
  const HeaderCell* found = nullptr;
  for (const HeaderCell& c : cells) {
    if (c.name != wanted) continue;
    if (found != nullptr) {
      throw InputError(path + ": " + role + " column '" + wanted + "' is ambiguous: it fits '" +
                       found->text + "' and '" + c.text + "'; give the full header text");
    }
    found = &c;
  }
  if (found == nullptr) {
    throw InputError(path + ": no " + role + " column '" + wanted +
                     "' in the header (columns: " + ListHeader(cells) +
                     "); expected the full header text or the name before its [unit]");
  }
  return *found;
}

// A finite double, the whole cell. fast-cpp-csv-parser's own float parsing accepts an empty cell
// as 0 and rounds by repeated multiplication, so cells are read as text and parsed here.
double ParseCell(const char* cell, const std::string& path, unsigned line,
                 const std::string& column) {
  std::string_view text(cell);
  const std::string_view digits = (!text.empty() && text.front() == '+') ? text.substr(1) : text;
  double value = 0.0;
  const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (text.empty() || result.ec != std::errc() || result.ptr != digits.data() + digits.size() ||
      !std::isfinite(value)) {
    throw InputError(path + ":" + std::to_string(line) + ": column '" + column + "': '" +
                     std::string(text) + "' is not a finite number");
  }
  return value;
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
    throw InputError("Signal::Ramp: end_time is " + Num(end_time) +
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
    throw InputError("Signal::Table: no points, expected at least one (time, value) pair");
  }
  if (times.size() != values.size()) {
    throw InputError("Signal::Table: " + std::to_string(times.size()) + " times but " +
                     std::to_string(values.size()) + " values, expected equal lengths");
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]) || !std::isfinite(values[i])) {
      throw InputError("Signal::Table: point " + std::to_string(i) + " is (" + Num(times[i]) +
                       ", " + Num(values[i]) + "), expected finite numbers");
    }
    if (i > 0 && !(times[i] > times[i - 1])) {
      throw InputError("Signal::Table: times[" + std::to_string(i) + "] = " + Num(times[i]) +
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
    throw InputError("Signal::Sine: frequency_hz is " + Num(frequency_hz) + ", expected >= 0");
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
    throw InputError("Signal::Chirp: frequencies are f0_hz = " + Num(f0_hz) +
                     " and f1_hz = " + Num(f1_hz) + ", expected both >= 0");
  }
  if (!(end_time > start_time)) {
    throw InputError("Signal::Chirp: end_time is " + Num(end_time) +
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
    throw InputError("Signal::Prbs: bit_period is " + Num(bit_period) + " s, expected > 0");
  }
  if (register_bits < 2 || register_bits > 31) {
    throw InputError("Signal::Prbs: register_bits is " + std::to_string(register_bits) +
                     ", expected 2 to 31");
  }
  const int n = register_bits;
  const std::uint64_t period = (std::uint64_t{1} << n) - 1;
  if ((seed & period) == 0) {
    throw InputError("Signal::Prbs: seed " + std::to_string(seed) +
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

Signal Signal::FromCsvColumn(const std::string& path, const std::string& time_column,
                             const std::string& value_column, double value_scale,
                             double value_offset) {
  RequireFinite("FromCsvColumn", "value_scale", value_scale);
  RequireFinite("FromCsvColumn", "value_offset", value_offset);
  std::vector<double> times;
  std::vector<double> values;
  try {
    const std::vector<HeaderCell> header = ReadHeaderCells(path);
    const HeaderCell& time_cell = FindColumn(header, time_column, path, "time");
    const HeaderCell& value_cell = FindColumn(header, value_column, path, "value");
    if (&time_cell == &value_cell) {
      throw InputError(path + ": time column '" + time_column + "' and value column '" +
                       value_column + "' are the same column '" + time_cell.text +
                       "', expected two different columns");
    }
    double time_scale = 1.0;
    if (!time_cell.unit.empty()) {
      units::CheckSameDimension(time_cell.unit, "s",
                                path + ": unit of time column '" + time_cell.text + "'");
      time_scale = units::LookupUnit(time_cell.unit).scale;
    }

    CsvReader reader(path);
    reader.read_header(io::ignore_extra_column, time_cell.text, value_cell.text);
    char* time_text = nullptr;
    char* value_text = nullptr;
    unsigned previous_line = 0;
    while (reader.read_row(time_text, value_text)) {
      const unsigned line = reader.get_file_line();
      const double t = time_scale * ParseCell(time_text, path, line, time_cell.text);
      const double v =
          value_scale * ParseCell(value_text, path, line, value_cell.text) + value_offset;
      if (!times.empty() && !(t > times.back())) {
        throw InputError(path + ":" + std::to_string(line) + ": column '" + time_cell.text +
                         "': time " + Num(t) + " s is not greater than " + Num(times.back()) +
                         " s on line " + std::to_string(previous_line) +
                         ", expected strictly increasing times");
      }
      if (!std::isfinite(v)) {
        throw InputError(path + ":" + std::to_string(line) + ": column '" + value_cell.text +
                         "': value_scale * value + value_offset overflows");
      }
      times.push_back(t);
      values.push_back(v);
      previous_line = line;
    }
  } catch (const io::error::can_not_open_file& e) {
    throw InputError(
        "cannot open CSV file '" + path + "'" +
        (e.errno_value != 0 ? std::string(": ") + std::strerror(e.errno_value) : std::string()) +
        ", expected a readable file with a header line");
  } catch (const io::error::base& e) {
    // fast-cpp-csv-parser's messages name the line and column (too few columns, duplicated
    // header, unclosed quote); it truncates file names, so the full path is given in front.
    throw InputError(path + ": " + e.what());
  }
  if (times.empty()) {
    throw InputError(path + ": no data rows after the header, expected at least one row");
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
