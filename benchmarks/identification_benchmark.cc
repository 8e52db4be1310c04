// Benchmark of issue 5: the time to fit a Hammerstein–Wiener model (pwlinear(10) → OE(2,2,1) →
// pwlinear(10)) on 100 000 samples with automatic differentiation, on 1 and 2 threads, and the
// parsing throughput of the CSV, LAS 2.0 and WITSML readers on generated ~20 MB files (in memory).
//
// Run: build/release/benchmarks/identification_benchmark [--json identification_benchmark.json]
// It prints a table and writes JSON; it asserts nothing (DESIGN.md §7).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/nonlinear_fit.h"
#include "derrick/io/csv_dataset.h"
#include "derrick/io/las_reader.h"
#include "derrick/io/witsml_reader.h"
#include "derrick/solvers/solver_logging.h"

namespace {

namespace id = derrick::identification;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// y = g(B/F·f(u)) with f a saturation-like curve and g a mild polynomial, plus noise: a system the
// piecewise-linear estimators must approximate, not represent exactly.
void HwData(int n, std::vector<double>& u, std::vector<double>& y) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> level(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  u.resize(n);
  y.resize(n);
  double held = 0.0;
  double x1 = 0.0, x2 = 0.0, v1 = 0.0, v2 = 0.0;
  for (int t = 0; t < n; ++t) {
    if (t % 10 == 0) held = level(rng);
    u[t] = held;
    const double v = std::tanh(1.5 * u[t]);
    const double x = 1.5 * x1 - 0.7 * x2 + 0.12 * v1 + 0.08 * v2;
    x2 = x1, x1 = x, v2 = v1, v1 = v;
    y[t] = x + 0.3 * x * x + noise(rng);
  }
}

struct Throughput {
  std::string format;
  double megabytes, seconds;
};

template <class Parse>
Throughput Time(const std::string& format, const std::string& text, Parse parse) {
  double best = 1e9;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = Clock::now();
    parse(text);
    best = std::min(best, Seconds(t0));
  }
  return {format, text.size() / 1e6, best};
}

std::string CsvText(int rows) {
  std::ostringstream os;
  os.precision(10);
  os << "time [s],wob [klb],rpm [rpm],torque [kN.m],spp [psi],hookload [klb],flow [m3/s],rop [m/h]\n";
  for (int i = 0; i < rows; ++i) {
    os << 0.1 * i << ',' << 20.0 + std::sin(i * 0.01) << ',' << 120.0 + i % 7 << ',' << 15.3 + 0.001 * (i % 100)
       << ',' << 3000.5 << ',' << 250.25 + 0.01 * (i % 13) << ',' << 0.045 << ',' << 12.5 + 0.1 * (i % 5) << '\n';
  }
  return os.str();
}

std::string LasText(int rows) {
  std::ostringstream os;
  os.precision(10);
  os << "~VERSION INFORMATION\nVERS.   2.0 : CWLS LAS 2.0\nWRAP.   NO : one line per depth step\n"
     << "~WELL INFORMATION\nSTRT.FT 1000.0 : start\nSTOP.FT " << 1000.0 + 0.5 * (rows - 1)
     << " : stop\nSTEP.FT 0.5 : step\nNULL.  -999.25 : null\nWELL.  BENCH : well\n"
     << "~CURVE INFORMATION\nDEPT.FT : depth\nWOB.KLB : weight on bit\nRPM.RPM : rotary speed\nTQ.KN.M : torque\n"
     << "SPP.PSI : pump pressure\nHKLD.KLB : hook load\nROP.M/H : rate of penetration\nFLOW.M3/S : flow\n~A\n";
  for (int i = 0; i < rows; ++i) {
    os << 1000.0 + 0.5 * i << ' ' << 20.0 + std::sin(i * 0.01) << ' ' << 120 + i % 7 << ' ' << 15.3 << ' ' << 3000.5
       << ' ' << 250.25 << ' ' << 12.5 << ' ' << 0.045 << '\n';
  }
  return os.str();
}

std::string WitsmlText(int rows) {
  std::ostringstream os;
  os.precision(10);
  os << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<logs xmlns=\"http://www.witsml.org/schemas/1series\" "
        "version=\"1.4.1.1\">\n<log uid=\"bench\"><nameWell>BENCH</nameWell><name>bench</name>"
        "<indexType>measured depth</indexType><indexCurve>DEPT</indexCurve><nullValue>-999.25</nullValue>\n";
  const char* names[] = {"DEPT", "WOB", "RPM", "TQ", "SPP", "HKLD", "ROP", "FLOW"};
  const char* units[] = {"m", "kN", "c/s", "kN.m", "kPa", "kN", "m/h", "m3/s"};
  for (int c = 0; c < 8; ++c) {
    os << "<logCurveInfo uid=\"" << names[c] << "\"><mnemonic>" << names[c] << "</mnemonic><unit>" << units[c]
       << "</unit><typeLogData>double</typeLogData></logCurveInfo>\n";
  }
  os << "<logData><mnemonicList>DEPT,WOB,RPM,TQ,SPP,HKLD,ROP,FLOW</mnemonicList>"
        "<unitList>m,kN,c/s,kN.m,kPa,kN,m/h,m3/s</unitList>\n";
  for (int i = 0; i < rows; ++i) {
    os << "<data>" << 300.0 + 0.15 * i << ',' << 90.0 + std::sin(i * 0.01) << ',' << 2.0 + 0.01 * (i % 7) << ','
       << 15.3 << ',' << 20700.5 << ',' << 1113.5 << ',' << 12.5 << ',' << 0.045 << "</data>\n";
  }
  os << "</logData></log></logs>\n";
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  derrick::solvers::QuietSolverLogging(argv[0]);
  std::string json_path = "identification_benchmark.json";
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--json") json_path = argv[i + 1];
  }
  nlohmann::json out;
  std::vector<double> u, y;
  HwData(100000, u, y);
  id::HammersteinWienerSpec spec;
  spec.input = id::ParseNonlinearity("pwlinear(10)");
  spec.output = id::ParseNonlinearity("pwlinear(10)");
  spec.orders = {2, 2, 1};
  spec.sample_time = 1.0;
  std::printf("Hammerstein-Wiener pwlinear(10) + OE(2,2,1) + pwlinear(10), 100 000 samples, autodiff\n");
  for (int threads : {1, 2}) {
    id::NonlinearFitOptions o;
    o.threads = threads;
    o.starts = 1;
    o.max_iterations = 100;
    const auto t0 = Clock::now();
    const id::HammersteinWienerFit fit = id::FitHammersteinWiener(spec, {u}, {y}, o);
    const double s = Seconds(t0);
    // The solver's own wall time beside the whole call: after the solve the fit computes its
    // parameter covariance (one more Jacobian and an SVD) and its fit percentage.
    const double solver_s = fit.starts.empty() ? 0.0 : fit.starts[fit.best_start].wall_s;
    std::printf("  %d thread(s): %.3f s (solver %.3f s), %d iterations, fit %.2f %%, %s\n", threads, s, solver_s,
                fit.iterations, fit.fit_percent.empty() ? 0.0 : fit.fit_percent.front(), id::ToString(fit.status).c_str());
    out["hammerstein_wiener_fit"].push_back(
        {{"threads", threads}, {"wall_time_s", s}, {"solver_wall_time_s", solver_s}, {"iterations", fit.iterations},
         {"starts", 1}, {"fit_percent", fit.fit_percent.empty() ? 0.0 : fit.fit_percent.front()}});
  }
  std::printf("\nparsing throughput (best of 3, text in memory)\n");
  const std::vector<Throughput> results = {
      Time("csv", CsvText(250000), [](const std::string& t) { derrick::io::ParseCsvDataset(t, "bench.csv"); }),
      Time("las", LasText(300000), [](const std::string& t) { derrick::io::ParseLas(t, "bench.las"); }),
      Time("witsml", WitsmlText(200000), [](const std::string& t) { derrick::io::ParseWitsmlLogs(t, "bench.xml"); })};
  for (const Throughput& r : results) {
    std::printf("  %-7s %6.1f MB in %.3f s: %6.1f MB/s\n", r.format.c_str(), r.megabytes, r.seconds, r.megabytes / r.seconds);
    out["parsing"].push_back({{"format", r.format}, {"megabytes", r.megabytes}, {"seconds", r.seconds},
                              {"megabytes_per_second", r.megabytes / r.seconds}});
  }
  std::ofstream(json_path) << out.dump(2) << "\n";
  std::printf("\nwrote %s\n", json_path.c_str());
  return 0;
}
