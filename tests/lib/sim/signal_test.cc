#include "derrick/sim/signal.h"

#include <stdlib.h>  // mkdtemp

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/units/units.h"

namespace derrick::sim {
namespace {

using Catch::Matchers::Contains;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;

// Closed-form signals are evaluated with a handful of flops, so they agree with the analytic
// value to a few ulps; 1e-12 relative (1e-12 absolute near zero) leaves room for that only.
Approx Near(double x) { return Approx(x).epsilon(1e-12).margin(1e-12); }

TEST_CASE("A default Signal is zero, Constant is constant", "[signal]") {
  const Signal zero;
  const Signal c = Signal::Constant(3.5);
  for (double t : {-10.0, 0.0, 1e-5, 1e6}) {
    CHECK(zero(t) == 0.0);
    CHECK(c(t) == 3.5);
  }
  REQUIRE_THROWS_AS(Signal::Constant(kNaN), InputError);
  REQUIRE_THROWS_WITH(Signal::Constant(kInf), Contains("constant signal") && Contains("value"));
}

TEST_CASE("Step switches at its time, right-continuously", "[signal]") {
  const Signal s = Signal::Step(2.0, -1.0, 4.0);
  CHECK(s(-5.0) == -1.0);
  CHECK(s(std::nextafter(2.0, 0.0)) == -1.0);
  CHECK(s(2.0) == 4.0);
  CHECK(s(100.0) == 4.0);
  REQUIRE_THROWS_AS(Signal::Step(kNaN, 0.0, 1.0), InputError);
}

TEST_CASE("Ramp holds before its start and after its end", "[signal]") {
  const Signal open = Signal::Ramp(/*start_time=*/1.0, /*slope=*/2.0, /*initial=*/5.0);
  CHECK(open(0.0) == 5.0);
  CHECK(open(1.0) == 5.0);
  CHECK(open(3.5) == Near(10.0));
  CHECK(open(1001.0) == Near(2005.0));

  const Signal closed = Signal::Ramp(1.0, -2.0, 5.0, /*end_time=*/4.0);
  CHECK(closed(2.0) == Near(3.0));
  CHECK(closed(4.0) == Near(-1.0));
  CHECK(closed(50.0) == Near(-1.0));

  REQUIRE_THROWS_WITH(Signal::Ramp(3.0, 1.0, 0.0, 3.0),
                      Contains("end_time") && Contains("start_time"));
  REQUIRE_THROWS_AS(Signal::Ramp(0.0, kNaN, 0.0), InputError);
}

TEST_CASE("Table interpolates linearly and holds its end values", "[signal]") {
  const Signal s = Signal::Table({0.0, 1.0, 3.0, 4.0}, {10.0, 20.0, 0.0, 0.0});
  CHECK(s(-1.0) == 10.0);
  CHECK(s(0.0) == 10.0);
  CHECK(s(0.25) == Near(12.5));
  CHECK(s(1.0) == Near(20.0));
  CHECK(s(2.5) == Near(5.0));
  CHECK(s(3.0) == Near(0.0));
  CHECK(s(4.0) == 0.0);
  CHECK(s(1e9) == 0.0);

  const Signal single = Signal::Table({2.0}, {7.0});
  CHECK(single(-3.0) == 7.0);
  CHECK(single(2.0) == 7.0);
  CHECK(single(9.0) == 7.0);
}

TEST_CASE("Table rejects what it cannot interpolate", "[signal]") {
  REQUIRE_THROWS_WITH(Signal::Table({}, {}), Contains("at least one"));
  REQUIRE_THROWS_WITH(Signal::Table({0.0, 1.0}, {1.0}), Contains("2 times but 1 values"));
  REQUIRE_THROWS_WITH(Signal::Table({0.0, 1.0, 1.0}, {1.0, 2.0, 3.0}),
                      Contains("times[2]") && Contains("strictly increasing"));
  REQUIRE_THROWS_WITH(Signal::Table({0.0, 2.0, 1.0}, {1.0, 2.0, 3.0}), Contains("times[2]"));
  REQUIRE_THROWS_WITH(Signal::Table({0.0, 1.0}, {1.0, kNaN}),
                      Contains("point 1") && Contains("finite"));
}

TEST_CASE("Sine follows offset + A sin(2 pi f t + phase)", "[signal]") {
  const Signal s = Signal::Sine(/*amplitude=*/2.0, /*frequency_hz=*/0.5, /*phase_rad=*/0.0,
                                /*offset=*/1.0);
  CHECK(s(0.0) == Near(1.0));
  CHECK(s(0.5) == Near(3.0));   // a quarter period of 2 s
  CHECK(s(1.5) == Near(-1.0));  // three quarters
  const Signal cosine = Signal::Sine(1.0, 10.0, kPi / 2.0);
  CHECK(cosine(0.0) == Near(1.0));
  CHECK(cosine(0.05) == Near(-1.0));
  REQUIRE_THROWS_WITH(Signal::Sine(1.0, -1.0), Contains("frequency_hz") && Contains(">= 0"));
}

// The times where s(t) - level changes sign, located by linear interpolation of a dense sampling.
std::vector<double> Crossings(const Signal& s, double level, double t0, double t1, double dt) {
  std::vector<double> out;
  double t_prev = t0;
  double v_prev = s(t0) - level;
  for (double t = t0 + dt; t <= t1; t += dt) {
    const double v = s(t) - level;
    if ((v_prev < 0.0) != (v < 0.0)) out.push_back(t_prev + dt * v_prev / (v_prev - v));
    t_prev = t;
    v_prev = v;
  }
  return out;
}

TEST_CASE("Chirp sweeps its instantaneous frequency linearly from f0 to f1", "[signal]") {
  // f(tau) = f0 + (f1 - f0) tau / T = 1 + tau Hz over tau in [0, 10] s.
  const double start = 2.0;
  const Signal s = Signal::Chirp(/*amplitude=*/3.0, /*f0_hz=*/1.0, /*f1_hz=*/11.0, start,
                                 /*end_time=*/12.0, /*offset=*/-1.0);
  CHECK(s(start - 0.1) == -1.0);
  CHECK(s(start) == Near(-1.0));  // the sweep starts at phase 0
  CHECK(s(12.1) == -1.0);
  // With a linear frequency, the phase advance between two zero crossings (half a cycle) is the
  // frequency at their midpoint times their spacing, exactly: spacing = 1 / (2 f(mid)).
  const std::vector<double> zeros = Crossings(s, -1.0, start + 1e-3, 12.0 - 1e-3, 1e-4);
  REQUIRE(zeros.size() > 100);
  for (std::size_t i = 1; i < zeros.size(); ++i) {
    const double mid = 0.5 * (zeros[i] + zeros[i - 1]) - start;
    const double expected_spacing = 1.0 / (2.0 * (1.0 + mid));
    // Linear interpolation of crossings sampled every 1e-4 s errs by far less than 1e-6 s here.
    CHECK(zeros[i] - zeros[i - 1] == Approx(expected_spacing).epsilon(1e-4));
  }
  // Half cycles over the sweep: 2 * integral of f = 2 * (1 * 10 + 10 * 10 / 2) = 120.
  CHECK(zeros.size() == 120 - 1);

  REQUIRE_THROWS_WITH(Signal::Chirp(1.0, 1.0, 2.0, 5.0, 5.0), Contains("end_time"));
  REQUIRE_THROWS_AS(Signal::Chirp(1.0, -1.0, 2.0, 0.0, 5.0), InputError);
}

// Bit k of a PRBS, sampled in the middle of the bit so that rounding of t / bit_period is moot.
int PrbsBit(const Signal& s, double bit_period, std::int64_t k, double offset) {
  return s((static_cast<double>(k) + 0.5) * bit_period) > offset ? 1 : 0;
}

TEST_CASE("PRBS is a maximal-length sequence of +-amplitude around the offset", "[signal][prbs]") {
  const int n = GENERATE(range(2, 17));
  const double amplitude = 0.5;
  const double offset = 2.0;
  const double bit_period = 0.01;
  const std::uint32_t seed = 0x5EEDu;
  const Signal s = Signal::Prbs(amplitude, offset, bit_period, n, seed | 1u);
  const std::int64_t period = (std::int64_t{1} << n) - 1;

  std::vector<int> bits(period);
  std::int64_t ones = 0;
  for (std::int64_t k = 0; k < period; ++k) {
    const double v = s((static_cast<double>(k) + 0.5) * bit_period);
    REQUIRE((v == offset + amplitude || v == offset - amplitude));
    bits[k] = v > offset ? 1 : 0;
    ones += bits[k];
  }
  // Maximal length: each of the 2^n - 1 nonzero n-bit windows occurs exactly once per period,
  // which also rules out any shorter period.
  std::vector<char> seen(std::size_t{1} << n, 0);
  for (std::int64_t k = 0; k < period; ++k) {
    std::uint32_t window = 0;
    for (int j = 0; j < n; ++j) window = (window << 1) | bits[(k + j) % period];
    REQUIRE(window != 0);
    REQUIRE(seen[window] == 0);
    seen[window] = 1;
  }
  // The sequence repeats after exactly 2^n - 1 bits, also backwards in time.
  for (std::int64_t k = 0; k < std::min<std::int64_t>(period, 300); ++k) {
    REQUIRE(PrbsBit(s, bit_period, k + period, offset) == bits[k]);
    REQUIRE(PrbsBit(s, bit_period, k - period, offset) == bits[k]);
  }
  // Balance of an m-sequence: one more one than zeros.
  CHECK(ones == (std::int64_t{1} << (n - 1)));
}

TEST_CASE("PRBS holds each bit, starts from the seed and is deterministic", "[signal][prbs]") {
  const double bit_period = 0.2;
  // The first n bits are the seed's stages n, n-1, ..., 1: the register shifts towards stage n.
  const std::uint32_t seed = 0b1011001;
  const Signal s = Signal::Prbs(1.0, 0.0, bit_period, 7, seed);
  for (int k = 0; k < 7; ++k) {
    CHECK(PrbsBit(s, bit_period, k, 0.0) == static_cast<int>((seed >> (6 - k)) & 1u));
  }
  for (int k = 0; k < 50; ++k) {
    const double start = k * bit_period;
    CHECK(s(start + 0.05 * bit_period) == s(start + 0.95 * bit_period));
  }
  const Signal again = Signal::Prbs(1.0, 0.0, bit_period, 7, seed);
  for (double t = -3.0; t < 30.0; t += 0.037) REQUIRE(s(t) == again(t));

  // Another seed starts elsewhere on the same m-sequence: a cyclic shift of it.
  const Signal other = Signal::Prbs(1.0, 0.0, bit_period, 7, 1u);
  std::vector<int> a(127), b(127);
  for (int k = 0; k < 127; ++k) {
    a[k] = PrbsBit(s, bit_period, k, 0.0);
    b[k] = PrbsBit(other, bit_period, k, 0.0);
  }
  CHECK(a != b);
  bool is_shift = false;
  for (int shift = 0; shift < 127 && !is_shift; ++shift) {
    bool all = true;
    for (int k = 0; k < 127 && all; ++k) all = a[k] == b[(k + shift) % 127];
    is_shift = all;
  }
  CHECK(is_shift);
}

// An independent Fibonacci LFSR with the XAPP052 taps, stepped bit by bit: the reference for the
// long registers that Signal evaluates by jump-ahead instead of by stepping.
class ReferenceLfsr {
 public:
  // Stage j (1-based) is bit j - 1 of the register.
  ReferenceLfsr(int n, std::vector<int> taps, std::uint32_t seed)
      : n_(n), taps_(std::move(taps)), register_(seed & ((std::uint64_t{1} << n) - 1)) {}
  int output() const { return static_cast<int>((register_ >> (n_ - 1)) & 1u); }
  void Shift() {
    std::uint64_t feedback = 0;
    for (int t : taps_) feedback ^= (register_ >> (t - 1)) & 1u;
    register_ = ((register_ << 1) | feedback) & ((std::uint64_t{1} << n_) - 1);
  }

 private:
  int n_;
  std::vector<int> taps_;
  std::uint64_t register_;
};

TEST_CASE("Long PRBS registers (jump-ahead) match bit-by-bit stepping", "[signal][prbs]") {
  struct Case {
    int n;
    std::vector<int> taps;
    std::int64_t far;  // a second window, far into the sequence
  };
  const Case c = GENERATE(Case{21, {21, 19}, 1'500'000}, Case{24, {24, 23, 22, 17}, 3'000'000},
                          Case{31, {31, 28}, 2'000'000});
  const std::uint32_t seed = 0x2468ACE1u;
  const double bit_period = 1e-3;
  const Signal s = Signal::Prbs(1.0, 0.0, bit_period, c.n, seed);
  ReferenceLfsr ref(c.n, c.taps, seed);
  std::int64_t k = 0;
  for (; k < 2000; ++k, ref.Shift()) REQUIRE(PrbsBit(s, bit_period, k, 0.0) == ref.output());
  for (; k < c.far; ++k) ref.Shift();
  for (; k < c.far + 2000; ++k, ref.Shift()) {
    REQUIRE(PrbsBit(s, bit_period, k, 0.0) == ref.output());
  }
  // The period is 2^n - 1 bits on the jump-ahead path too.
  const std::int64_t period = (std::int64_t{1} << c.n) - 1;
  for (std::int64_t j = 0; j < 200; ++j) {
    REQUIRE(PrbsBit(s, bit_period, j + period, 0.0) == PrbsBit(s, bit_period, j, 0.0));
  }
}

TEST_CASE("PRBS rejects nonsensical parameters", "[signal][prbs]") {
  REQUIRE_THROWS_WITH(Signal::Prbs(1.0, 0.0, 0.0, 7, 1), Contains("bit_period"));
  REQUIRE_THROWS_WITH(Signal::Prbs(1.0, 0.0, -0.1, 7, 1), Contains("bit_period"));
  REQUIRE_THROWS_WITH(Signal::Prbs(1.0, 0.0, 0.1, 1, 1), Contains("bits (the shift register"));
  REQUIRE_THROWS_WITH(Signal::Prbs(1.0, 0.0, 0.1, 32, 1), Contains("bits (the shift register"));
  REQUIRE_THROWS_WITH(Signal::Prbs(1.0, 0.0, 0.1, 7, 0), Contains("seed"));
  REQUIRE_THROWS_WITH(Signal::Prbs(1.0, 0.0, 0.1, 7, 1u << 20), Contains("low 7 bits"));
  REQUIRE_THROWS_AS(Signal::Prbs(kNaN, 0.0, 0.1, 7, 1), InputError);
}

TEST_CASE("Scaled applies factor times s(t) plus offset, and composes", "[signal]") {
  const Signal ramp = Signal::Ramp(0.0, 1.0, 0.0);
  const Signal once = ramp.Scaled(2.0, 1.0);
  CHECK(once(3.0) == Near(7.0));
  const Signal twice = once.Scaled(-0.5, 4.0);  // -0.5 * (2 s + 1) + 4
  CHECK(twice(3.0) == Near(0.5));
  CHECK(ramp(3.0) == Near(3.0));  // the original is untouched
  const Signal rpm = Signal::Step(1.0, 0.0, 60.0).Scaled(units::kRpm);
  CHECK(rpm(2.0) == Near(2.0 * kPi));
  REQUIRE_THROWS_AS(ramp.Scaled(kInf), InputError);
}

// A fresh directory under the system temp dir, removed with everything in it at scope exit.
class TempDir final {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "derrick_signal_XXXXXX").string();
    REQUIRE(mkdtemp(pattern.data()) != nullptr);
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string PathOf(const std::string& name) const { return (path_ / name).string(); }
  std::string Write(const std::string& name, const std::string& content) const {
    const std::string file = PathOf(name);
    std::ofstream(file, std::ios::binary) << content;
    return file;
  }

 private:
  std::filesystem::path path_;
};

TEST_CASE("FromCsvColumn reads two named columns into a Table", "[signal][csv]") {
  const TempDir dir;
  const std::string path = dir.Write("log.csv",
                                     "# exported by a rig logger\n"
                                     "time [s],WOB (klb),\"Depth(ft)\",note\n"
                                     "0,10,100.5,a\n"
                                     "1,20,101,\"b, quoted\"\n"
                                     "\n"
                                     "3,+0,1.02e2,c\n");
  SECTION("by the name before the unit, converting with value_scale") {
    const Signal wob = Signal::FromCsvColumn(path, "time", "WOB", units::kKiloPoundForce);
    CHECK(wob(-1.0) == Near(10.0 * units::kKiloPoundForce));
    CHECK(wob(0.5) == Near(15.0 * units::kKiloPoundForce));
    CHECK(wob(2.0) == Near(10.0 * units::kKiloPoundForce));
    CHECK(wob(9.0) == Near(0.0));
  }
  SECTION("by the exact header text, quoted or not, with an offset") {
    const Signal depth = Signal::FromCsvColumn(path, "time [s]", "Depth(ft)", units::kFoot, -1.0);
    CHECK(depth(0.0) == Near(100.5 * units::kFoot - 1.0));
    CHECK(depth(3.0) == Near(102.0 * units::kFoot - 1.0));
    CHECK(depth(2.0) == Near(101.5 * units::kFoot - 1.0));
  }
}

TEST_CASE("FromCsvColumn converts a time column given in another time unit", "[signal][csv]") {
  const TempDir dir;
  const std::string path = dir.Write("minutes.csv", "t (min),x\r\n0,1\r\n2,5\r\n");
  const Signal s = Signal::FromCsvColumn(path, "t", "x");
  CHECK(s(60.0) == Near(3.0));
  CHECK(s(120.0) == Near(5.0));

  const std::string depth = dir.Write("depth.csv", "Depth(ft),ROP(ft/h)\n0,1\n1,2\n");
  REQUIRE_THROWS_WITH(Signal::FromCsvColumn(depth, "Depth", "ROP"),
                      Contains(depth + ":1: ") && Contains("'Depth'") && Contains("'ft'") &&
                          Contains("not a unit of time"));
  // A unit the unit table does not know is refused too, naming the column.
  const std::string odd = dir.Write("odd.csv", "t (fortnights),x\n0,1\n");
  REQUIRE_THROWS_WITH(Signal::FromCsvColumn(odd, "t", "x"),
                      Contains(odd + ":1: ") && Contains("'t'") && Contains("'fortnights'") &&
                          Contains("expected a unit of s"));
}

TEST_CASE("FromCsvColumnIn converts the values by their header unit, else by the declared unit, and refuses a clash",
          "[signal][csv]") {
  const TempDir dir;
  const std::string ft = dir.Write("speed.csv", "t [s],v [ft/min]\n0,0\n1,1\n");
  CHECK(Signal::FromCsvColumnIn(ft, "t", "v", "m/s")(1.0) == Near(0.00508));          // 1 ft/min, not 1 m/s
  CHECK(Signal::FromCsvColumnIn(ft, "t", "v", "m/s", "ft/min")(1.0) == Near(0.00508));  // the same unit twice
  REQUIRE_THROWS_WITH(Signal::FromCsvColumnIn(ft, "t", "v", "m/s", "m/s"),
                      Contains(ft + ":1: the value column 'v' is in ft/min by its header, but the signal's unit is m/s"));
  REQUIRE_THROWS_WITH(Signal::FromCsvColumnIn(ft, "t", "v", "rad/s"), Contains(ft + ":1: the value column 'v'"));
  const std::string odd = dir.Write("odd.csv", "t,v [furlong]\n0,1\n");
  REQUIRE_THROWS_WITH(Signal::FromCsvColumnIn(odd, "t", "v", "m/s"), Contains("furlong"));
  // No unit in the header: the declared unit, else SI.
  const std::string bare = dir.Write("bare.csv", "t,v\n0,6\n1,6\n");
  CHECK(Signal::FromCsvColumnIn(bare, "t", "v", "rad/s", "rpm")(0.5) == Near(6.0 * units::kRpm));
  CHECK(Signal::FromCsvColumnIn(bare, "t", "v", "rad/s")(0.5) == Near(6.0));
}

TEST_CASE("FromCsvColumn errors name the file, line and column", "[signal][csv]") {
  const TempDir dir;
  const std::string good_header = "time [s],speed [rpm]\n";
  SECTION("missing file") {
    const std::string missing = dir.PathOf("nope.csv");
    REQUIRE_THROWS_AS(Signal::FromCsvColumn(missing, "time", "speed"), InputError);
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(missing, "time", "speed"),
                        Contains("cannot open") && Contains(missing));
  }
  SECTION("missing column") {
    const std::string p = dir.Write("a.csv", good_header + "0,1\n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "torque"),
                        Contains(p + ":1: ") && Contains("'torque'") && Contains("'speed'"));
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "clock", "speed"),
                        Contains(p + ":1: ") && Contains("'clock'") && Contains("'time'"));
  }
  SECTION("a name in two units: the first keeps it, the second is called with its unit") {
    // The CSV reader's rule (derrick/io/csv_dataset.h), the same for a job's index_column.
    const std::string p = dir.Write("b.csv", "time,depth [m],depth [ft]\n0,1,3.3\n");
    CHECK(Signal::FromCsvColumn(p, "time", "depth")(0.0) == Near(1.0));
    CHECK(Signal::FromCsvColumn(p, "time", "depth [m]")(0.0) == Near(1.0));
    CHECK(Signal::FromCsvColumn(p, "time", "depth [ft]")(0.0) == Near(3.3));
  }
  SECTION("non-numeric cell") {
    const std::string p = dir.Write("c.csv", good_header + "0,1\n1,fast\n2,3\n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed"),
                        Contains(p + ":3: ") && Contains("column 2 'speed'") && Contains("'fast'"));
  }
  SECTION("empty cell is not zero") {
    const std::string p = dir.Write("d.csv", good_header + "0,1\n1, \n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed"),
                        Contains(p + ":3: ") && Contains("column 2 'speed'") &&
                            Contains("expected a finite number, found ''"));
  }
  SECTION("an empty or non-numeric time is located too") {
    const std::string p = dir.Write("d2.csv", good_header + "0,1\n,2\n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed"),
                        Contains(p + ":3: ") && Contains("column 1 'time'"));
  }
  SECTION("non-increasing time") {
    const std::string p = dir.Write("e.csv", good_header + "0,1\n2,1\n2,1\n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed"),
                        Contains(p + ":4: ") && Contains("row 3") && Contains("'time'") &&
                            Contains("increasing"));
  }
  SECTION("lines are counted in the file, rows in the data") {
    const std::string p = dir.Write("e2.csv", "# note\n" + good_header + "\n0,1\n# pause\n1,x\n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed"), Contains(p + ":6: "));
  }
  SECTION("a value that overflows value_scale names its data row") {
    const std::string p = dir.Write("o.csv", good_header + "0,1\n1,1e300\n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed", 1e10),
                        Contains(p + ": data row 2") && Contains("'speed'") && Contains("overflows"));
  }
  SECTION("no data rows") {
    const std::string p = dir.Write("f.csv", good_header);
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed"),
                        Contains(p) && Contains("no data rows"));
  }
  SECTION("empty file") {
    const std::string p = dir.Write("g.csv", "");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed"), Contains(p));
  }
  SECTION("short row") {
    const std::string p = dir.Write("h.csv", good_header + "0,1\n1\n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "speed"),
                        Contains(p + ":3: ") && Contains("expected 2 cells"));
  }
  SECTION("same column twice") {
    const std::string p = dir.Write("i.csv", good_header + "0,1\n");
    REQUIRE_THROWS_WITH(Signal::FromCsvColumn(p, "time", "time [s]"),
                        Contains(p + ":1: ") && Contains("same column"));
  }
  SECTION("one data row is a constant") {
    const std::string p = dir.Write("j.csv", good_header + "5,7\n");
    const Signal s = Signal::FromCsvColumn(p, "time", "speed");
    CHECK(s(0.0) == Near(7.0));
    CHECK(s(9.0) == Near(7.0));
  }
}

}  // namespace
}  // namespace derrick::sim
