#include "observers/observers_job.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <tuple>

#include "derrick/estimators/joint_bit_estimator.h"
#include "derrick/estimators/luenberger_observer.h"
#include "derrick/estimators/moving_horizon_estimator.h"
#include "derrick/estimators/observer_gains.h"
#include "derrick/estimators/rock_stiffness_estimator.h"
#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "observers/observer_spec.h"
#include "job/headline.h"
#include "job/resource_estimate.h"
#include "derrick/loop/run_case.h"
#include "job/simulate_spec.h"
#include "support/csv_writer.h"
#include "support/number_format.h"
#include "support/output_directory.h"
#include "support/plot.h"
#include "support/progress.h"
#include "support/report.h"
#include "job/job_summary.h"
#include "support/summary.h"
#include "support/warning.h"

namespace derrick::app {
using loop::CaseResult;
using loop::RunOneCase;

namespace {

namespace est = estimators;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// One colour and marker per method in every figure, so that a method is found at a glance across
// them; the simulated truth is black. The placement and Kalman designs often agree: the Kalman
// curve is dashed, with open markers, and so drawn on top without hiding the other.
PlotSeries Styled(PlotSeries s, const std::string& method) {
  if (method == "thesis") s.colour = PlotColour::kPurple, s.marker = PlotMarker::kTriangle;
  if (method == "placement") s.colour = PlotColour::kBlue, s.marker = PlotMarker::kDot;
  if (method == "kalman") s.colour = PlotColour::kRed, s.marker = PlotMarker::kSquare, s.dashed = true;
  if (method == "joint_ekf") s.colour = PlotColour::kGreen, s.marker = PlotMarker::kDiamond;
  // The MHE equals the EKF where the model is nearly linear (low orders): dashed, open markers, so
  // the EKF's curve shows through.
  if (method == "mhe") s.colour = PlotColour::kOrange, s.marker = PlotMarker::kCircle, s.dashed = true;
  if (s.marker != PlotMarker::kDot) s.marker_size = 1.0;
  return s;
}

// The eigenvalues of `series` without those far to the left of the cluster (real part below ten
// times the median's): a single fast pole sets the scale of the whole plane and squashes the rest
// into a line at its right edge. Sets `left_out` to how many were dropped and `below` to the bound.
std::vector<PlotSeries> EigenvalueCluster(const std::vector<PlotSeries>& series, int& left_out, double& below) {
  std::vector<double> real;
  for (const PlotSeries& s : series) real.insert(real.end(), s.x.begin(), s.x.end());
  left_out = 0;
  below = -INFINITY;
  if (real.empty()) return series;
  std::nth_element(real.begin(), real.begin() + real.size() / 2, real.end());
  const double median = real[real.size() / 2];
  if (!(median < 0.0)) return series;
  below = 10.0 * median;
  std::vector<PlotSeries> cluster;
  for (const PlotSeries& s : series) {
    PlotSeries kept = s;
    kept.x.clear(), kept.y.clear();
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (s.x[i] < below) {
        ++left_out;
        continue;
      }
      kept.x.push_back(s.x[i]);
      kept.y.push_back(s.y[i]);
    }
    if (!kept.x.empty()) cluster.push_back(std::move(kept));
  }
  return cluster;
}

// The surface and downhole signals of one simulated case, as the estimators see them.
struct CaseSignals {
  const std::vector<double> *time, *tm, *phi, *omega, *wob, *rop, *bit_speed, *eps, *tob;
};

CaseSignals SignalsOf(const sim::SignalLog& log) {
  const auto col = [&](const char* name) -> const std::vector<double>* {
    if (log.Find(name) < 0) {
      throw InputError(std::string("observers: the simulation logs no '") + name +
                       "' (give [scenario] hook_speed and rock_stiffness, the inputs the estimators need)");
    }
    return &log.Column(name);
  };
  return {&log.time(),        col("motor_torque"), col("top_drive_angle"), col("top_drive_speed"), col("wob"),
          col("hook_speed"),  col("bit_speed"),    col("rock_stiffness"),  col("bit_torque")};
}

// One method on one case: its gain's analysis (linear observers), estimates, ISEs and cost.
struct MethodRun {
  std::string method;
  bool run = false;
  std::string note;
  bool linear = false;
  est::ObserverAnalysis analysis;
  double condition = std::numeric_limits<double>::quiet_NaN();  // pole placement's cond(X)
  double synthesis_s = 0, step_ns = 0;
  int substeps = 1;
  double diverged_at = std::numeric_limits<double>::quiet_NaN();
  double ise_bit_speed = 0, ise_rock_stiffness = 0, ise_torque_on_bit = 0;
  long unconverged_solves = -1;  // the MHE's solves that ended before the engine's optimality test held
  std::vector<double> bit_speed, rock_stiffness, torque_on_bit;
};

// Runs `step(k)` (which advances the estimate to sample k + 1 and returns ω̂b, ε̂, T̂ there) over the
// record, accumulating the ISEs by the rectangle rule and stopping at the first non-finite estimate
// (the samples after it stay NaN: no estimate). `initial` is the estimate at sample 0, the start.
template <class Step>
void Track(const CaseSignals& s, MethodRun& r, std::tuple<double, double, double> initial, Step step) {
  const size_t n = s.time->size();
  r.bit_speed.assign(n, std::numeric_limits<double>::quiet_NaN());
  r.rock_stiffness = r.bit_speed;
  r.torque_on_bit = r.bit_speed;
  std::tie(r.bit_speed[0], r.rock_stiffness[0], r.torque_on_bit[0]) = initial;
  const auto start = Clock::now();
  size_t done = 0;
  for (size_t k = 0; k + 1 < n; ++k, ++done) {
    const double h = (*s.time)[k + 1] - (*s.time)[k];
    const auto [wb, eps, tob] = step(k, h);
    if (!std::isfinite(wb) || !std::isfinite(eps) || !std::isfinite(tob) || std::abs(wb) > 1e9) {
      r.diverged_at = (*s.time)[k + 1];
      break;
    }
    r.bit_speed[k + 1] = wb;
    r.rock_stiffness[k + 1] = eps;
    r.torque_on_bit[k + 1] = tob;
    r.ise_bit_speed += h * std::pow((*s.bit_speed)[k + 1] - wb, 2);       // (7.11)
    r.ise_rock_stiffness += h * std::pow((*s.eps)[k + 1] - eps, 2);      // (7.16)
    r.ise_torque_on_bit += h * std::pow((*s.tob)[k + 1] - tob, 2);       // (7.17)
  }
  r.step_ns = done > 0 ? 1e9 * Since(start) / static_cast<double>(done * r.substeps) : 0.0;
  r.run = true;
}

MethodRun RunLinear(const std::string& method, const est::ObserverModel& m, const ObserverSpec& o,
                    const est::DragBitLaw& bit, const CaseSignals& s) {
  MethodRun r;
  r.method = method;
  r.linear = true;
  const auto t0 = Clock::now();
  Eigen::MatrixXd l;
  Eigen::VectorXcd poles;  // placement's targets
  if (method == "thesis") {
    l = est::ThesisBinomialGain(m.num_states(), o.omega1, o.omega2);
  } else if (method == "placement") {
    poles = est::ShiftedPoles(m, o.placement_shift);
    const est::PolePlacement p = est::PlaceObserverPoles(m, poles);
    l = p.gain;
    r.condition = p.condition;
  } else {
    const Eigen::Matrix2d rr = Eigen::Vector2d(o.noise.angle_measurement, o.noise.speed_measurement).asDiagonal();
    l = est::SteadyStateKalmanGain(m, est::TorqueProcessNoise(m, o.noise.torque_variance, o.noise.angle_variance), rr)
            .gain;
  }
  r.synthesis_s = Since(t0);
  r.analysis = est::AnalyseObserver(m, l);
  if (method == "placement") est::CheckPolesPlaced(poles, r.analysis, r.condition);
  const double h = (*s.time)[1] - (*s.time)[0];
  // RK4 is stable for h·|λ| < 2.78: substeps keep the integration from deciding stability.
  r.substeps = std::max(1, static_cast<int>(std::ceil(h * r.analysis.max_magnitude / 2.0)));
  if (r.substeps > 100000) {
    r.note = "not run: its fastest pole needs " + std::to_string(r.substeps) + " substeps per sample";
    return r;
  }
  est::LuenbergerObserver observer(m, l, Eigen::VectorXd::Zero(m.num_states()));
  est::RockStiffnessParams p = bit.bit;  // (7.13) keeps the thesis's cutting law whatever the joint estimators use
  p.gamma = o.gamma;
  est::RockStiffnessEstimator rock(p, o.initial_rock_stiffness);
  Track(s, r, {observer.bit_speed(), rock.rock_stiffness(), rock.TorqueOnBit((*s.wob)[0], (*s.rop)[0], observer.bit_speed())},
        [&](size_t k, double dt) {
    for (int i = 0; i < r.substeps; ++i) observer.Step(dt / r.substeps, (*s.tm)[k], (*s.phi)[k], (*s.omega)[k]);
    rock.Step(dt, (*s.wob)[k], (*s.rop)[k], observer.bit_speed());
    return std::tuple{observer.bit_speed(), rock.rock_stiffness(),
                      rock.TorqueOnBit((*s.wob)[k + 1], (*s.rop)[k + 1], observer.bit_speed())};
  });
  return r;
}

// A joint estimator of [state, ε] (the EKF or the MHE, which share Step and the estimates) run
// from a zero state, unless the order is above `max_order` (the job key `max_key`).
template <class Make>
MethodRun RunJoint(const std::string& method, int max_order, const std::string& max_key, const est::ObserverModel& m,
                   const CaseSignals& s, Make make) {
  MethodRun r;
  r.method = method;
  if (m.num_states() > max_order) {
    r.note = "not run: order " + std::to_string(m.num_states()) + " > " + max_key + " = " + std::to_string(max_order);
    return r;
  }
  const auto t0 = Clock::now();
  auto estimator = make();
  r.synthesis_s = Since(t0);
  Track(s, r, {estimator.bit_speed(), estimator.rock_stiffness(), estimator.TorqueOnBit((*s.wob)[0], (*s.rop)[0])},
        [&](size_t k, double dt) {
    estimator.Step(dt, (*s.tm)[k], (*s.rop)[k], (*s.phi)[k + 1], (*s.omega)[k + 1], (*s.wob)[k + 1]);
    return std::tuple{estimator.bit_speed(), estimator.rock_stiffness(),
                      estimator.TorqueOnBit((*s.wob)[k + 1], (*s.rop)[k + 1])};
  });
  if constexpr (requires { estimator.unconverged_solves(); }) r.unconverged_solves = estimator.unconverged_solves();
  return r;
}

MethodRun RunJointMethod(const std::string& method, const est::ObserverModel& m, const ObserverSpec& o,
                         const est::DragBitLaw& bit, const CaseSignals& s) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.num_states());
  if (method == "joint_ekf") {
    return RunJoint(method, o.ekf_max_order, "ekf_max_order", m, s, [&] {
      return est::JointBitEstimator(m, bit, o.noise, zero, o.initial_rock_stiffness, o.initial_stiffness_variance);
    });
  }
  est::MovingHorizonOptions mo;
  mo.window = o.mhe_window;
  mo.arrival_prior = o.mhe_arrival_prior;
  return RunJoint(method, o.mhe_max_order, "mhe_max_order", m, s, [&] {
    return est::MovingHorizonEstimator(m, bit, o.noise, zero, o.initial_rock_stiffness, o.initial_stiffness_variance, mo);
  });
}

// The observers' order at a case: MakeObserverModel of sections − 1 elements, 2n + 2 states
// (every lump's angle and speed).
int ObserverOrder(const CaseSpec& c) { return 2 * c.sections; }

// The largest order a method runs at (the joint estimators are skipped above theirs).
int MaxOrderOf(const std::string& method, const ObserverSpec& o) {
  return method == "joint_ekf" ? o.ekf_max_order : method == "mhe" ? o.mhe_max_order : INT_MAX;
}

// A job in which no method runs at any order would write tables of "not run": refused before
// anything runs (exit 2); a method that runs at no order is said on stderr, with `warn` (not in a
// sweep's look ahead at the case, which would say it twice).
void CheckSomethingRuns(const ObserverSpec& o, const std::vector<CaseSpec>& cases, const JobTable& root, bool warn) {
  // A method's own keys with the method not run are read and ignored (mhe_window = 999 ran without
  // a word). Said, not refused: `--set observers.methods=[...]` on a job that sets them is a
  // subset of its methods, not a mistake.
  const JobTable t = root.Table("observers");
  std::map<std::string, std::string> unused;  // method -> its keys
  for (const auto& [key, method] : {std::pair{"mhe_window", "mhe"}, std::pair{"mhe_max_order", "mhe"},
                                    std::pair{"mhe_arrival_prior", "mhe"}, std::pair{"ekf_max_order", "joint_ekf"}}) {
    if (t.Has(key) && std::find(o.methods.begin(), o.methods.end(), method) == o.methods.end()) {
      std::string& keys = unused[method];
      keys += (keys.empty() ? "" : ", ") + std::string(key);
    }
  }
  for (const auto& [method, keys] : unused) {
    if (warn) PrintWarning("observers", keys + " (" + t.Where() + ") set the " + method + " method, which methods does not run: not used");
  }
  int smallest = INT_MAX;
  for (const CaseSpec& c : cases) smallest = std::min(smallest, ObserverOrder(c));
  std::vector<std::string> idle;
  for (const std::string& method : o.methods) {
    if (MaxOrderOf(method, o) < smallest) idle.push_back(method);
  }
  if (idle.empty()) return;
  const auto why = [&](const std::string& m) {
    return m + " (" + (m == "mhe" ? "mhe_max_order = " : "ekf_max_order = ") + std::to_string(MaxOrderOf(m, o)) + ")";
  };
  std::string list;
  for (const std::string& m : idle) list += (list.empty() ? "" : ", ") + why(m);
  const std::string orders = "the smallest order here is " + std::to_string(smallest) + " ([plant] sections)";
  if (idle.size() == o.methods.size()) {
    root.Table("observers").Fail("methods", "no method runs at any order: " + list + "; " + orders);
  }
  if (warn) PrintWarning("observers", list + " runs at no order of this job: " + orders);
}

// The [observers] keys a method's design reads, for a message when the design fails on them.
std::string KeysOfMethod(const std::string& method) {
  if (method == "thesis") return "omega1, omega2";
  if (method == "placement") return "placement_shift";
  const std::string noise = "torque_noise, angle_noise, angle_measurement_noise, speed_measurement_noise";
  if (method == "kalman") return noise;
  return noise + ", wob_measurement_noise, stiffness_noise, initial_stiffness_variance";
}

// One method at one order. A design that fails on the job's values (a Riccati equation without
// a stabilising solution for a variance of 1e308, a gain overflowing for ω1 = 1e300) is the job's
// error: exit 2 at [observers] methods, with the keys the design read.
MethodRun RunMethod(const std::string& method, const est::ObserverModel& m, const ObserverSpec& o,
                    const est::DragBitLaw& bit, const CaseSignals& s, const JobTable& observers) {
  try {
    return method == "joint_ekf" || method == "mhe" ? RunJointMethod(method, m, o, bit, s)
                                                    : RunLinear(method, m, o, bit, s);
  } catch (const InputError& e) {
    observers.Fail("methods", "\"" + method + "\" at order " + std::to_string(m.num_states()) +
                                  " cannot be designed from this job's " + KeysOfMethod(method) + ": " + e.what());
  }
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

ResourceEstimate EstimateObserversResources(const SimulateSpec& spec, const ObserverSpec& obs,
                                            const std::vector<CaseSpec>& cases, const JobTable& root) {
  ResourceEstimate e = EstimateSimulateResources(spec, cases, root);
  const std::optional<JobTable> plant = root.OptionalTable("plant");
  const std::string sections = plant ? plant->Where("sections") : root.Where();
  e.flops_where = sections;
  const double steps = static_cast<double>(spec.clock.steps);
  const double samples = steps / static_cast<double>(spec.clock.control_every);
  double matrices = 0;
  double mhe_share = 0, mhe_order = 0;  // the MHE's largest share, to name its keys when it dominates
  for (const CaseSpec& c : cases) {
    const double n = ObserverOrder(c);
    e.flops_what = "observers of order up to " + FormatNumber(n, 6);
    for (const std::string& m : obs.methods) {
      // Synthesis: eigenvalues or placement, O(N³) with a constant of tens; the Kalman gain's
      // matrix-sign iteration on the 2N Hamiltonian, up to 100 iterations of an LU and an
      // inverse (≈ 21·N³ each). Then N² a sample to run the observer, N³ for the joint EKF's covariance.
      const bool ekf = m == "joint_ekf", mhe = m == "mhe";
      if (n > MaxOrderOf(m, obs)) continue;  // skipped, as the job does
      e.flops += (m == "kalman" ? 2200.0 : 30.0) * n * n * n;
      // The MHE: about three Levenberg–Marquardt iterations a sample, each a Jacobian of
      // ⌈v/4⌉ Jet passes (5 flops a Jet operation) over the window and the normal equations of its
      // v = n + 1 + window·(n/2) variables, plus the arrival cost's EKF step.
      const double w = obs.mhe_window, v = n + 1 + w * n / 2.0;
      const double mhe_flops = 3.0 * (std::ceil(v / 4.0) * w * 4.0 * 5.0 * 10.0 * n + (w * (3.0 + n / 2.0) + n) * v * v) +
                               4.0 * n * n * n;
      e.flops += samples * (ekf ? 4.0 * n * n * n : mhe ? mhe_flops : 2.0 * n * n);
      if (mhe && samples * mhe_flops > mhe_share) mhe_share = samples * mhe_flops, mhe_order = n;
      matrices = std::max(matrices, 20.0 * n * n * 8.0);
    }
    e.Add("estimates of " + std::to_string(c.sections) + " sections", samples * 4.0 * 8.0 * obs.methods.size());
  }
  e.Add("observer matrices", matrices, sections);
  if (mhe_share > 0.5 * e.flops) {
    const std::optional<JobTable> observers = root.OptionalTable("observers");
    e.flops_where = observers && observers->Has("mhe_window") ? observers->Where("mhe_window") : root.Where();
    e.flops_what = "moving-horizon estimation over " + std::to_string(obs.mhe_window) + " samples at order " +
                   FormatNumber(mhe_order, 6) + ", most of the total";
  }
  return e;
}

int RunObserversJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary_out) {
  const JobTable root = job.root();
  SimulateSpec spec = ReadSimulateSpec(root);
  const ObserverSpec obs = ReadObserverSpec(root);
  const ResourceLimits limits = ReadResourceLimits(root, options);
  job.CheckAllKeysUsed();
  if (spec.plant != "torsional") {
    root.Table("plant").Fail("type", "the observers job runs the torsional plant (type = \"torsional\")");
  }
  if (!spec.drawworks.empty() || spec.top_drive.size() > 1) {
    root.Fail({}, "the observers job compares observers, not controllers: give one [controller.top_drive] at most");
  }
  spec.log_states = true;  // φr is a state, not a plant signal
  // The MHE's window is in the estimators' samples, the logged rows: a window longer than the run
  // never fills, and the job ran and reported the MHE without a word.
  const bool runs_mhe = std::find(obs.methods.begin(), obs.methods.end(), "mhe") != obs.methods.end();
  const int64_t logged_rows = spec.clock.LoggedRows();
  if (runs_mhe && obs.mhe_window >= logged_rows) {
    const JobTable t = root.Table("observers");
    t.Fail(t.Has("mhe_window") ? "mhe_window" : "methods",
           std::to_string(obs.mhe_window) + " samples of the MHE's window are not fewer than the " + std::to_string(logged_rows) +
               " samples the estimators see (the logged rows of [simulation]): a shorter window or a longer run");
  }
  const std::vector<CaseSpec> cases = EnumerateCases(spec);
  CheckSomethingRuns(obs, cases, root, /*warn=*/options.estimate_only == nullptr);
  const ResourceEstimate estimate = EstimateObserversResources(spec, obs, cases, root);
  CheckResources(estimate, limits, job.path().string());
  est::RockStiffnessParams rock;
  rock.bit_radius = spec.rig.params.bit_radius;
  rock.xi = spec.rig.params.xi;
  // The joint estimators' bit: the thesis's cutting terms, or the simulated plant's in its slip phase
  // (refused before anything is written where the law cannot describe the plant).
  est::DragBitLaw bit(rock);
  if (obs.bit_model == est::DragBitLaw::Form::kPlantSlip) {
    try {
      bit = est::PlantBitLaw(rock, spec.rig.params, spec.bit);
    } catch (const InputError& e) {
      root.Table("observers").Fail("bit_model", e.what());
    }
  }
  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / spec.name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);
  ProgressPrinter progress("observers " + spec.name, ProgressOptions{options.quiet});
  nlohmann::json case_json = nlohmann::json::array();
  std::vector<PlotFiles> case_plots;  // one bit-speed figure per case, listed after the figures against order
  std::vector<std::vector<std::string>> rows;
  // Per method: order and the three ISEs of the cases where it ran to the end, for the plots.
  std::map<std::string, std::array<std::vector<double>, 4>> curves;
  std::vector<double> eig_order, eig_method, eig_real, eig_imag;
  // The designed gains at the largest order, and the thesis's gains at its own orders (≤ 8): at
  // higher orders (7.10)'s eigenvalues reach 1e12 and would hide every other point.
  std::vector<PlotSeries> eigen_series, thesis_eigen_series;
  for (const CaseSpec& c : cases) {
    progress.Update("simulating " + std::to_string(c.sections) + " sections");
    CaseResult sim;
    try {
      sim = RunOneCase(spec, c);
    } catch (const DivergenceError& e) {
      std::cerr << ("derrick observers: the simulation of " + c.label + " diverged: " + e.what() + "\n");  // one write
      return kExitJobFailed;
    }
    const CaseSignals s = SignalsOf(sim.log);
    if (s.time->size() < 3) throw InputError("observers: the simulation logged fewer than 3 samples");
    const model::StringCoefficients coeff = model::ComputeStringCoefficients(
        spec.rig.params, std::max(1.0, spec.rig.pipes), c.sections - 1, spec.rig.convention, spec.rig.split);
    const est::ObserverModel m =
        est::MakeObserverModel(model::MakeTorsionalParams<double>(coeff, spec.rig.params), c.sections - 1);
    const int order = m.num_states();
    const double sample_time = (*s.time)[1] - (*s.time)[0];
    nlohmann::json methods = nlohmann::json::array();
    std::vector<std::string> est_names = {"bit_speed_simulated"};
    std::vector<Column> est_columns = {{"time", "s", *s.time},
                                       {"bit_speed_simulated", "rad/s", *s.bit_speed},
                                       {"rock_stiffness_simulated", "Pa", *s.eps},
                                       {"torque_on_bit_simulated", "N.m", *s.tob}};
    PlotSpec speeds{"Bit speed, simulated and estimated: " + std::to_string(c.sections) + " sections (order " +
                        std::to_string(order) + ")",
                    "time [s]", "bit speed [rpm]", "", {}};
    const auto rpm = [](const std::vector<double>& v) {
      std::vector<double> out(v.size());
      for (size_t i = 0; i < v.size(); ++i) out[i] = v[i] / units::kRpm;
      return out;
    };
    PlotSeries simulated{"simulated", *s.time, rpm(*s.bit_speed)};
    simulated.colour = PlotColour::kBlack;
    speeds.series.push_back(std::move(simulated));
    for (const std::string& method : obs.methods) {
      progress.Update(std::to_string(c.sections) + " sections, " + method);
      const MethodRun r = RunMethod(method, m, obs, bit, s, root.Table("observers"));
      nlohmann::json j = {{"method", method}, {"run", r.run}, {"synthesis_s", r.synthesis_s}};
      if (!r.note.empty()) j["note"] = r.note;
      if (r.linear) {
        j["eigenvalues"] = {{"max_real_part_per_s", r.analysis.max_real_part},
                            {"stable", r.analysis.stable},
                            {"fastest_rad_per_s", r.analysis.max_magnitude}};
        if (std::isfinite(r.condition)) j["placement_condition"] = r.condition;
        j["substeps_per_sample"] = r.substeps;
        PlotSeries es{method + " (order " + std::to_string(order) + ")", {}, {}, "points"};
        for (Eigen::Index i = 0; i < r.analysis.eigenvalues.size(); ++i) {
          eig_order.push_back(order);
          eig_method.push_back(method == "thesis" ? 1 : method == "placement" ? 2 : 3);
          eig_real.push_back(r.analysis.eigenvalues(i).real());
          eig_imag.push_back(r.analysis.eigenvalues(i).imag());
          es.x.push_back(r.analysis.eigenvalues(i).real());
          es.y.push_back(r.analysis.eigenvalues(i).imag());
        }
        if (method == "thesis") {
          if (order <= 8) thesis_eigen_series.push_back(es);
        } else if (&c == &cases.back()) {
          // Styled as the method is elsewhere (the thesis's figure tells its orders apart by colour).
          eigen_series.push_back(Styled(es, method));
        }
      }
      const bool ok = r.run && !std::isfinite(r.diverged_at);
      if (r.run) {
        j["diverged_at_s"] = Number(r.diverged_at);
        j["ise_bit_speed_rad2_per_s"] = ok ? Number(r.ise_bit_speed) : nlohmann::json();  // (7.11)
        j["ise_rock_stiffness_pa2_s"] = ok ? Number(r.ise_rock_stiffness) : nlohmann::json();  // (7.16)
        j["ise_torque_on_bit_n2m2_s"] = ok ? Number(r.ise_torque_on_bit) : nlohmann::json();  // (7.17)
        j["step_ns"] = r.step_ns;
        // Real time: one sample's estimate (all its substeps) costs less than the sample time.
        j["sample_ns"] = r.step_ns * r.substeps;
        j["real_time"] = r.step_ns * r.substeps < 1e9 * sample_time;
        if (r.unconverged_solves >= 0) j["unconverged_solves"] = r.unconverged_solves;
        est_columns.push_back({"bit_speed_" + method, "rad/s", r.bit_speed});
        est_columns.push_back({"rock_stiffness_" + method, "Pa", r.rock_stiffness});
        est_columns.push_back({"torque_on_bit_" + method, "N.m", r.torque_on_bit});
        // A diverged estimate would set the plot's scale (1e9 rpm); the title names it instead.
        if (std::isfinite(r.diverged_at)) {
          speeds.title += "; " + method + " diverged at " + FormatNumber(r.diverged_at, 3) + " s (not shown)";
        } else {
          speeds.series.push_back(Styled({method, *s.time, rpm(r.bit_speed)}, method));
          // The estimates lie on the simulated speed at this scale: each one's error in the lower panel.
          std::vector<double> error = rpm(r.bit_speed), truth = rpm(*s.bit_speed);
          for (size_t k = 0; k < error.size() && k < truth.size(); ++k) error[k] -= truth[k];
          PlotSeries es = Styled({method + " - simulated", *s.time, error}, method);
          es.axis = PlotAxis::kLower;
          es.dashed = false;  // solid: dashed, the start-up spikes the errors are read for broke into dashes
          speeds.series.push_back(es);
          speeds.lower_label = "estimate - simulated [rpm]";
        }
        auto& cv = curves[method];
        if (ok) {
          cv[0].push_back(order);
          cv[1].push_back(r.ise_bit_speed);
          cv[2].push_back(r.ise_rock_stiffness);
          cv[3].push_back(r.ise_torque_on_bit);
        }
      }
      methods.push_back(j);
      std::string status = !r.run ? r.note
                           : !ok   ? "diverged at " + FormatNumber(r.diverged_at, 4) + " s"
                                   : "ok";
      if (r.unconverged_solves > 0) status += " (" + std::to_string(r.unconverged_solves) + " solves not converged)";
      rows.push_back({std::to_string(order), method,
                      r.linear ? (r.analysis.stable ? "stable" : "unstable") + std::string(" (max Re ") +
                                     FormatNumber(r.analysis.max_real_part, 3) + ")"
                               : "-",
                      ok ? FormatNumber(r.ise_bit_speed, 4) : "-", ok ? FormatNumber(r.ise_rock_stiffness, 4) : "-",
                      ok ? FormatNumber(r.ise_torque_on_bit, 4) : "-", r.run ? FormatNumber(r.step_ns, 4) : "-",
                      r.run ? (r.step_ns * r.substeps < 1e9 * sample_time ? "yes" : "no") : "-",
                      FormatNumber(r.synthesis_s, 3), status});
    }
    // The MHE's cost as a ratio to the EKF's, both measured in this run on this machine (DESIGN.md
    // §7: speed is reported against a baseline of the same run).
    const auto ekf = std::find_if(methods.begin(), methods.end(), [](const auto& j) { return j["method"] == "joint_ekf"; });
    for (nlohmann::json& j : methods) {
      if (j["method"] == "mhe" && j.contains("step_ns") && ekf != methods.end() && ekf->contains("step_ns")) {
        j["step_cost_to_joint_ekf"] = j["step_ns"].get<double>() / (*ekf)["step_ns"].get<double>();
      }
    }
    const std::string base = "bit_speed_" + std::to_string(c.sections) + "_sections";
    const PlotFiles speed_plot = dir.Plot(speeds, base);
    WriteCsv(dir.PathFor("estimates_" + std::to_string(c.sections) + "_sections.csv"), est_columns);
    case_json.push_back({{"sections", c.sections}, {"order", order}, {"sample_time_s", sample_time}, {"methods", methods}, {"plot", speed_plot.files.empty() ? nlohmann::json() : nlohmann::json(speed_plot.image())}});
    case_plots.push_back(speed_plot);
  }
  progress.Finish(std::to_string(cases.size()) + " cases");

  // Plots against order, one series per method, ticked at the orders run.
  std::vector<double> orders;
  for (const nlohmann::json& cj : case_json) {
    const double o = cj["order"].get<double>();
    if (std::find(orders.begin(), orders.end(), o) == orders.end()) orders.push_back(o);
  }
  std::sort(orders.begin(), orders.end());
  const auto against_order = [&](int which, const std::string& file, const std::string& title, const std::string& y) {
    PlotSpec ps{title, "observer order 2n+2", y, "", {}};
    ps.log_y = true;
    ps.log_x = true;  // orders 4 ... 102: the low orders, where the methods differ, would crowd at the left
    ps.x_ticks = orders;
    for (const auto& [method, cv] : curves) {
      if (!cv[0].empty()) ps.series.push_back(Styled({method, cv[0], cv[which], "linespoints"}, method));
    }
    if (ps.series.empty()) return PlotFiles{};
    // Every ISE exactly 0 (a string at rest, whose estimates start at the truth and stay there):
    // a linear axis, since a log one has nothing to draw (the valid job exited 1 on it).
    bool any_positive = false;
    for (const PlotSeries& s : ps.series) {
      for (double v : s.y) any_positive = any_positive || (std::isfinite(v) && v > 0.0);
    }
    ps.log_y = any_positive;
    if (!any_positive) ps.title += ": 0 for every method";
    return dir.Plot(ps, file);
  };
  std::vector<PlotFiles> plots;
  for (const PlotFiles& p : {against_order(1, "ise_bit_speed", "ISE of the bit-speed estimate (7.11)", "ISE [(rad/s)^2.s]"),
                               against_order(2, "ise_rock_stiffness", "ISE of the rock-stiffness estimate (7.16)", "ISE [Pa^2.s]"),
                               against_order(3, "ise_torque_on_bit", "ISE of the torque-on-bit estimate (7.17)", "ISE [(N.m)^2.s]")}) {
    if (!p.files.empty()) plots.push_back(p);
  }
  {
    PlotSpec cost{"Cost of one observer step against order", "observer order 2n+2", "ns per step", "", {}};
    cost.log_y = true;
    cost.log_x = true;
    cost.x_ticks = orders;
    std::map<std::string, PlotSeries> by_method;
    for (const nlohmann::json& cj : case_json) {
      for (const nlohmann::json& mj : cj["methods"]) {
        if (!mj.contains("step_ns")) continue;
        PlotSeries& ps = by_method[mj["method"]];
        ps.label = mj["method"];
        ps.style = "linespoints";
        ps.x.push_back(cj["order"].get<double>());
        ps.y.push_back(mj["step_ns"].get<double>());
      }
    }
    for (auto& [name, ps] : by_method) cost.series.push_back(Styled(ps, name));
    if (!cost.series.empty()) {
      // The real-time limit: a method whose sample costs more than this cannot keep up on the rig.
      std::vector<double> orders;
      for (const nlohmann::json& cj : case_json) orders.push_back(cj["order"].get<double>());
      const auto [lo, hi] = std::minmax_element(orders.begin(), orders.end());
      const double limit = 1e9 * case_json.front()["sample_time_s"].get<double>();
      PlotSeries budget{"sample time (real-time limit)", {*lo, *hi}, {limit, limit}};
      budget.colour = PlotColour::kBlack;
      budget.dashed = true;
      cost.series.push_back(std::move(budget));
      plots.push_back(dir.Plot(cost, "cost_per_step"));
    }
  }
  const auto eigen_plot = [&](const std::string& file, const std::string& title, const std::vector<PlotSeries>& series) {
    if (series.empty()) return;
    PlotSpec ps{title, "real part [1/s]", "imaginary part [rad/s]", "", series};
    // The stability boundary Re = 0, over the points' imaginary span: how far each mode sits from
    // it is what the figure is read for.
    double lo = INFINITY, hi = -INFINITY;
    for (const PlotSeries& s : series) {
      for (double y : s.y) lo = std::min(lo, y), hi = std::max(hi, y);
    }
    if (hi > lo) {
      PlotSeries axis{"Re = 0 (stability boundary)", {0.0, 0.0}, {lo, hi}};
      axis.colour = PlotColour::kBlack;
      axis.dashed = true;
      ps.series.push_back(std::move(axis));
    }
    plots.push_back(dir.Plot(ps, file));
  };
  {
    int left_out = 0;
    double below = 0.0;
    const std::vector<PlotSeries> cluster = EigenvalueCluster(eigen_series, left_out, below);
    const bool zoom = left_out > 0 && !cluster.empty();
    eigen_plot("eigenvalues",
               "Eigenvalues of A - L C at the largest order" + std::string(zoom ? " (the cluster: eigenvalues_cluster)" : ""),
               eigen_series);
    if (zoom) {
      eigen_plot("eigenvalues_cluster",
                 "Eigenvalues of A - L C at the largest order, the cluster: " + std::to_string(left_out) +
                     " with real part below " + FormatNumber(below, 3) + " 1/s left out",
                 cluster);
    }
  }
  eigen_plot("eigenvalues_thesis", "Eigenvalues of A - L C with the thesis's gains (7.10), orders up to 8",
             thesis_eigen_series);
  if (!eig_order.empty()) {
    WriteCsv(dir.PathFor("eigenvalues.csv"),
             {{"order", "1", eig_order}, {"method_1_thesis_2_placement_3_kalman", "1", eig_method},
              {"real_part", "1/s", eig_real}, {"imaginary_part", "rad/s", eig_imag}});
  }
  plots.insert(plots.end(), case_plots.begin(), case_plots.end());
  nlohmann::json plot_files = nlohmann::json::array();
  for (const PlotFiles& p : plots) {
    for (const std::string& f : p.files) plot_files.push_back(f);
  }

  nlohmann::json summary = NewJobSummary(spec.name, "observers", job);
  summary["resources"] = ResourceJson(estimate, limits);
  summary["description"] = spec.description;
  summary["cases"] = case_json;
  summary["plots"] = plot_files;
  summary["ise_definitions"] = {{"bit_speed", "(7.11) integral of (wb - wb_hat)^2 dt"},
                                {"rock_stiffness", "(7.16) integral of (eps - eps_hat)^2 dt"},
                                {"torque_on_bit", "(7.17) integral of (T - T_hat)^2 dt, T the simulated bit torque"}};
  ReportBuilder report;
  report.Heading(1, "observers: " + spec.name);
  if (!spec.description.empty()) report.Paragraph(spec.description);
  report.Heading(2, "ISE of the estimates by order and method (9.3)")
      .Table({"order", "method", "A - LC", "ISE bit speed [(rad/s)^2.s]", "ISE rock stiffness [Pa^2.s]",
              "ISE torque on bit [(N.m)^2.s]", "step [ns]", "real time", "synthesis [s]", "status"},
             rows);
  for (const PlotFiles& p : plots) report.Image(p.image(), p);
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick observers: " << spec.name << " -> " << dir.final_dir().string() << "\n"
              << ObserversHeadline(summary);
  }
  if (summary_out) *summary_out = summary;
  return kExitOk;
}

std::string ObserversHelp() {
  return "Job file: a simulate job of the torsional plant ([rig], [plant] type = \"torsional\", sections = [2, 3, 4],\n"
         "[simulation], [scenario] with rotary_speed_reference, hook_speed and rock_stiffness, [controller.top_drive]),\n"
         "plus:\n" +
         ObserverSpecHelp();
}

}  // namespace derrick::app
