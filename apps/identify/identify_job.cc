#include "identify/identify_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <tuple>
#include <type_traits>
#include <variant>

#include "derrick/identification/continuous_model.h"
#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/initial_state.h"
#include "derrick/identification/narx_fit.h"
#include "derrick/identification/narx_order_selection.h"
#include "derrick/identification/state_space_uncertainty.h"
#include "derrick/identification/nonlinear_state_space_fit.h"
#include "derrick/identification/nonlinear_fit.h"
#include "derrick/identification/oe_fit.h"
#include "derrick/identification/oe_uncertainty.h"
#include "derrick/identification/validation.h"
#include "derrick/identification/wiener_hammerstein.h"
#include "derrick/input_error.h"
#include "job/headline.h"
#include "job/experiment_spec.h"
#include "job/model_json.h"
#include "identify/greybox_job.h"
#include "identify/model_spec.h"
#include "identify/prototype_logs.h"
#include "job/resource_estimate.h"
#include "job/solver_spec.h"
#include "support/csv_writer.h"
#include "support/log_band_axis.h"
#include "support/number_format.h"
#include "support/output_directory.h"
#include "support/plot.h"
#include "support/progress.h"
#include "support/report.h"
#include "job/job_summary.h"
#include "support/summary.h"
#include "support/warning.h"

namespace derrick::app {
namespace {

namespace id = identification;

struct IdentifySettings {
  int init_samples = 0, fit_skip = 0, starts = 3, max_iterations = 100;
  unsigned seed = 1;
  std::string continuous = "zoh";
  bool estimate_state = false;  ///< initial_state = "estimate"
  bool offset = false;          ///< OE models carry an output offset
  solvers::LeastSquaresOptions solver;  ///< only [solver]'s method and optimality_tolerance are read
};

// The initial-state size of the model a spec describes (oe_model.h).
int InitialStateSize(const ModelSpec& m) {
  if (m.type == "narx") return m.narx.orders.max_lag() * m.narx.orders.outputs;
  if (m.type == "nlss") return m.nlss.states;
  return id::InitialStateSize(m.orders) + (m.type == "wh" ? id::InitialStateSize(m.second) : 0);
}

IdentifySettings ReadSettings(const JobTable& root) {
  IdentifySettings s;
  if (const auto t = root.OptionalTable("identify")) {
    // Read as 64-bit and checked before narrowing: 2^32 must not turn into 0.
    auto count = [&](const char* key, int64_t fallback, int64_t lowest, int64_t highest) {
      const int64_t v = t->Integer(key, fallback);
      if (v < lowest || v > highest) {
        t->Fail(key, "expected an integer in " + std::to_string(lowest) + ".." + std::to_string(highest) + ", got " +
                         std::to_string(v));
      }
      return static_cast<int>(v);
    };
    s.init_samples = count("init_samples", 0, 0, 1'000'000'000);
    s.fit_skip = count("fit_skip", s.init_samples, 0, 1'000'000'000);
    s.starts = count("starts", 3, 1, 100);
    s.max_iterations = count("max_iterations", 100, 1, 1'000'000);
    s.seed = t->Seed("seed", 1);
    s.continuous = t->Choice("continuous", {"zoh", "tustin", "none"}, "zoh");
    s.estimate_state = t->Choice("initial_state", {"zero", "estimate"}, "zero") == "estimate";
    s.offset = t->Bool("offset", false);
  }
  ReadSolverOptions(root, &s.solver);
  return s;
}

using FittedModel = IdentifiedModel;

// An experiment's channels as a record of every input and output.
id::MimoRecord RecordOf(const ExperimentSpec& e) {
  id::MimoRecord r;
  for (const std::string& c : e.inputs) r.u.push_back(e.data.Find(c).values);
  for (const std::string& c : e.outputs) r.y.push_back(e.data.Find(c).values);
  return r;
}

// The state of a record from its first `window` samples, the model fixed (initial_state.h).
std::vector<double> WindowState(const FittedModel& m, const id::MimoRecord& r, int window) {
  return std::visit(
      [&](const auto& model) -> std::vector<double> {
        using Model = std::decay_t<decltype(model)>;
        if constexpr (std::is_same_v<Model, id::NonlinearStateSpaceModel> || std::is_same_v<Model, id::NarxModel>) {
          return id::EstimateInitialState(model, r, window);  // every channel
        } else {
          return id::EstimateInitialState(model, r.u[0], r.y[0], window);
        }
      },
      m);
}

// Every output of a model's free run on an experiment (one for a single-output model); NaN from
// where a state-space model diverges on.
std::vector<std::vector<double>> SimulateOutputs(const FittedModel& m, const id::MimoRecord& r, const std::vector<double>& state) {
  if (const auto* nlss = std::get_if<id::NonlinearStateSpaceModel>(&m)) {
    return id::Simulate(*nlss, r, state);
  }
  if (const auto* narx = std::get_if<id::NarxModel>(&m)) return id::Simulate(*narx, r, state);
  return {SimulateIdentified(m, r.u[0], state)};
}

nlohmann::json ModelJson(const ModelSpec& spec, const FittedModel& m, const IdentifySettings& s, const ExperimentSpec& source) {
  IdentifiedModelEntry entry{spec.name, m, {source.input, source.data.Find(source.input).unit},
                             {source.output, source.data.Find(source.output).unit}, {}, {}};
  for (const std::string& c : source.inputs) entry.inputs.push_back({c, source.data.Find(c).unit});
  for (const std::string& c : source.outputs) entry.outputs.push_back({c, source.data.Find(c).unit});
  nlohmann::json j = ModelEntryJson(entry);
  if (const auto* oe = std::get_if<id::OeModel>(&m); oe && s.continuous != "none") {
    const id::Method method = s.continuous == "zoh" ? id::Method::kZoh : id::Method::kTustin;
    try {
      const lti::TransferFunction c = id::ToContinuous(*oe, method);
      j["continuous"] = {{"method", s.continuous},
                         {"numerator", std::vector<double>(c.numerator().data(), c.numerator().data() + c.numerator().size())},
                         {"denominator",
                          std::vector<double>(c.denominator().data(), c.denominator().data() + c.denominator().size())},
                         {"dead_time_s", id::ContinuousDeadTime(*oe, method)},
                         {"offset", oe->offset},
                         {"input_offset", oe->input_offset},
                         {"form", "N(s)/D(s) (u - input_offset) + offset, highest power first"}};
    } catch (const InputError& e) {
      j["continuous"] = {{"error", e.what()}};
      // The discrete model stands; a job that asked for the continuous one hears why it has none.
      PrintWarning("identify", "model '" + spec.name + "' has no continuous form (" + e.what() + ")");
    }
  }
  return j;
}

std::string Describe(const ModelSpec& m) {
  auto orders = [](const id::OeOrders& o) {
    return "nb=" + std::to_string(o.nb) + " nf=" + std::to_string(o.nf) + " nk=" + std::to_string(o.nk);
  };
  if (m.type == "oe") {
    std::string known;
    for (double p : m.known_poles) known += (known.empty() ? ", known poles " : " ") + FormatNumber(p, 6);
    return "OE " + orders(m.orders) + known;
  }
  if (m.type == "nlss") {
    const id::NonlinearStateSpaceSpec& s = m.nlss;
    return "NLSS " + std::to_string(s.states) + " states, degree " + std::to_string(s.state_degree) + "/" +
           std::to_string(s.output_degree) + (s.feedthrough ? ", feedthrough" : "");
  }
  if (m.type == "narx") {
    const id::NarxSpec& s = m.narx;
    std::string lags;
    for (int l : m.narx_lags) lags += (lags.empty() ? "" : " ") + std::to_string(l);
    // A lag matrix as MATLAB writes it: rows by output, [2 1; 1 2].
    const auto matrix = [](const std::vector<std::vector<int>>& rows, int scalar) {
      if (rows.empty()) return std::to_string(scalar);
      std::string text = "[";
      for (size_t j = 0; j < rows.size(); ++j) {
        for (size_t c = 0; c < rows[j].size(); ++c) text += (c ? " " : j ? "; " : "") + std::to_string(rows[j][c]);
      }
      return text + "]";
    };
    const std::string channels = s.orders.outputs > 1 || s.orders.inputs > 1
                                     ? ", " + std::to_string(s.orders.outputs) + " outputs x " + std::to_string(s.orders.inputs) + " inputs"
                                     : "";
    return "NARX " +
           (lags.empty() ? "ny=" + matrix(s.orders.output_lags, s.orders.ny) + " nu=" + matrix(s.orders.input_lags, s.orders.nu)
                         : "ny=nu from [" + lags + "] by BIC") +
           " nk=" + matrix(s.orders.input_delays, s.orders.nk) + " degree " + std::to_string(s.degree) + channels;
  }
  if (m.type == "hw") return "HW " + id::ToString(m.input) + " | " + orders(m.orders) + " | " + id::ToString(m.output);
  return "WH " + orders(m.orders) + " | " + id::ToString(m.middle) + " | " + orders(m.second);
}

struct FitOutcome {
  FittedModel model;
  std::string status, termination;
  std::optional<bool> stable;  ///< OE: whether the fitted denominator is stable
  int iterations = 0;
  double cost = 0, wall_s = 0;
  /// Per estimation record (in the group's order): the initial state fitted with the model, empty
  /// where none was.
  std::vector<std::vector<double>> initial_states;
  /// Every start: its name, status, and initial and final cost.
  nlohmann::json starts = nlohmann::json::array();
  /// A NARX fit's term selection (FROLS): each step's term, ERR and criterion, the kept count.
  nlohmann::json term_selection;
  /// A NARX fit over candidate lags: each lag's terms, free-run cost and BIC, and the chosen lag.
  nlohmann::json order_selection;
  /// The linearised parameter uncertainty at the optimum (null where none was formed).
  nlohmann::json uncertainty;
  /// An OE model's frequency response with the standard deviations of magnitude and phase.
  /// Per input–output pair, when it has one. Without bounds: a nonlinear or unstable model.
  struct Bode {
    int input = 0, output = 0;
    id::FrequencyResponseBounds bounds;
  };
  std::vector<Bode> bodes;
};

nlohmann::json UncertaintyJson(const id::ParameterUncertainty& u) {
  if (u.names.empty()) return nullptr;
  nlohmann::json params = nlohmann::json::array();
  for (size_t i = 0; i < u.names.size(); ++i) {
    params.push_back({{"name", u.names[i]},
                      {"value", u.values[i]},
                      {"standard_deviation", u.standard_deviations[i]},
                      {"lower_95", u.lower95[i]},
                      {"upper_95", u.upper95[i]}});
  }
  return {{"method", "linearised: s^2 (J^T J)^-1 at the optimum, s^2 = sum r^2 / (m - p); 95 % = value -/+ 1.96 sigma"},
          {"parameters", params},
          {"residual_variance", u.residual_variance},
          {"rank", u.rank},
          {"condition", u.condition},
          {"warnings", u.warnings}};
}

// The lag choice as summary.json carries it (narx_order_selection.h).
nlohmann::json OrderSelectionJson(const id::NarxOrderSelection& s) {
  nlohmann::json candidates = nlohmann::json::array();
  const auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  for (const id::NarxOrderCandidate& c : s.candidates) {
    candidates.push_back({{"lag", c.lag}, {"terms", c.terms}, {"parameters", c.parameters},
                          {"free_run_cost_sum_squared_error", finite(c.cost)}, {"bic", finite(c.bic)},
                          {"status", c.status}});
  }
  return {{"criterion", "BIC = N ln(SSE/N) + k ln N of the free-run error on the estimation records, "
                        "k = terms + fitted initial states"},
          {"candidates", candidates},
          {"chosen_lag", s.chosen_lag}};
}

// One output's selection steps as summary.json carries them.
nlohmann::json SelectionStepsJson(const id::NarxFit& r, int output) {
  const id::TermSelection& s = r.selection;
  const id::OutputTermSelection& sel = s.output(output);
  const auto first = s.model.terms.begin() + s.model.FirstTerm(output);
  const auto last = first + s.model.TermCount(output);
  nlohmann::json steps = nlohmann::json::array();
  for (size_t k = 0; k < sel.steps.size(); ++k) {
    const id::SelectedTerm& step = sel.steps[k];
    const bool in_model = std::find(first, last, step.term) != last;
    nlohmann::json st = {{"term", id::ToString(step.term, s.model.orders, output)}, {"in_model", in_model}};
    if (std::isfinite(step.err)) st["error_reduction_ratio"] = step.err;
    if (std::isfinite(step.criterion)) st["criterion"] = step.criterion;
    if (r.selection_method == id::TermSelectionMethod::kSimulationError) {
      st["free_run_cost"] = step.free_run_cost;
      nlohmann::json pruned = nlohmann::json::array();
      for (const id::NarxTerm& p : step.pruned) pruned.push_back(id::ToString(p, s.model.orders, output));
      st["pruned"] = pruned;
    }
    steps.push_back(st);
  }
  return steps;
}

// The selection as summary.json carries it (narx_fit.h's TermSelection): a single-output model's
// steps at the top level, several outputs' each under "outputs" with its channel.
nlohmann::json TermSelectionJson(const id::NarxFit& r, const std::vector<std::string>& output_names) {
  const id::TermSelection& s = r.selection;
  nlohmann::json j = {{"method", r.selection_method == id::TermSelectionMethod::kFrols
                                     ? "FROLS (forward-regression orthogonal least squares, one step ahead)"
                                     : "simulation error with pruning (SEMP: each candidate scored by its free run)"},
                      {"candidates", s.candidates},
                      {"regression_rows", s.rows},
                      {"kept_terms", s.model.terms.size()},
                      {"chosen_step", s.kept},
                      {"steps", SelectionStepsJson(r, 0)},
                      {"free_run_cost_before_refinement", r.selection_free_run_cost}};
  if (s.model.orders.outputs > 1) {
    // Each output's FROLS on its own regression; the terms' names count channels from 1 (y1, u2).
    nlohmann::json outputs = nlohmann::json::array();
    for (int k = 0; k < s.model.orders.outputs; ++k) {
      const id::OutputTermSelection& o = s.output(k);
      outputs.push_back({{"output", k < static_cast<int>(output_names.size()) ? output_names[k] : "y" + std::to_string(k + 1)},
                         {"candidates", o.candidates},
                         {"regression_rows", o.rows},
                         {"kept_terms", s.model.TermCount(k)},
                         {"chosen_step", o.kept},
                         {"steps", SelectionStepsJson(r, k)}});
    }
    j["outputs"] = outputs;
    j["steps"] = outputs[0]["steps"];
  }
  return j;
}

// What every fit reports alike: its model, the solver's outcome, the states fitted with it.
template <class Result>
void TakeOutcome(const Result& r, FitOutcome& out) {
  out.model = r.model;
  out.status = id::ToString(r.status);
  out.termination = r.termination;
  out.iterations = r.iterations;
  out.cost = r.final_cost;
  out.initial_states = r.initial_states;
}

// The block-oriented fits report alike (NonlinearFit<Model>).
template <class Model>
void Take(const id::NonlinearFit<Model>& r, FitOutcome& out) {
  TakeOutcome(r, out);
  out.uncertainty = UncertaintyJson(r.uncertainty);
  for (size_t i = 0; i < r.starts.size(); ++i) {
    const id::NonlinearFitStart& st = r.starts[i];
    out.starts.push_back({{"start", i == 0 ? "base" : "perturbed " + std::to_string(i)},
                          {"status", id::ToString(st.status)},
                          {"initial_cost", st.initial_cost},
                          {"final_cost", st.final_cost},
                          {"stable", st.stable}});
  }
}

// The settings both kinds of fit share (OeFitOptions and NonlinearFitOptions name them alike).
template <class Options>
Options FitOptions(const IdentifySettings& s, int threads) {
  Options o;
  o.init_samples = s.init_samples;
  o.max_iterations = s.max_iterations;
  o.starts = s.starts;
  o.seed = s.seed;
  o.threads = threads;
  o.estimate_initial_state = s.estimate_state;
  o.method = s.solver.method;
  o.optimality_tolerance = s.solver.optimality_tolerance;
  return o;
}

FitOutcome Fit(const ModelSpec& spec, const std::vector<id::Experiment>& est, const std::vector<id::MimoRecord>& records,
               const std::vector<std::string>& output_names, double ts, const IdentifySettings& s, int threads) {
  const auto start = std::chrono::steady_clock::now();
  FitOutcome out;
  std::vector<std::vector<double>> us, ys;
  for (const auto& e : est) us.push_back(e.u), ys.push_back(e.y);
  if (spec.type == "oe") {
    id::OeFitOptions o = FitOptions<id::OeFitOptions>(s, threads);
    o.estimate_offset = spec.offset.value_or(s.offset);
    o.known_poles = spec.known_poles;
    const id::OeFitResult r = id::FitOe(spec.orders, est, ts, o);
    // The solver's word, as for the block-oriented fits; stability is its own field (an OE fit
    // ends stable or reports why not), so a failed OE fit is "failed" and fails the job.
    TakeOutcome(r, out);
    out.stable = r.stable;
    const id::ParameterUncertainty u = id::OeParameterUncertainty(r.model, est, r.initial_states, s.init_samples,
                                                                  spec.offset.value_or(s.offset));
    out.uncertainty = UncertaintyJson(u);
    if (!u.names.empty() && r.stable) out.bodes.push_back({0, 0, id::OeFrequencyResponse(r.model, u)});
    for (const id::OeFitStart& st : r.starts) {
      out.starts.push_back({{"start", st.name},
                            {"status", id::ToString(st.status)},
                            {"initial_cost", st.initial_cost},
                            {"final_cost", st.final_cost}});
    }
  } else {
    const id::NonlinearFitOptions o = FitOptions<id::NonlinearFitOptions>(s, threads);
    if (spec.type == "nlss") {
      id::NonlinearStateSpaceSpec ss = spec.nlss;
      ss.sample_time = ts;
      ss.offsets = spec.offset.value_or(s.offset);
      const id::NonlinearStateSpaceFit r = id::FitNonlinearStateSpace(ss, records, o);
      TakeOutcome(r, out);
      out.uncertainty = UncertaintyJson(r.uncertainty);
      // A linear, stable model has a frequency response per input-output pair, with its bounds.
      const bool linear = r.model.state_terms.empty() && r.model.output_terms.empty();
      if (linear && !r.uncertainty.names.empty() && id::SpectralRadiusOfA(r.model, r.model.theta.data()) < 1.0) {
        for (int j = 0; j < r.model.outputs; ++j) {
          for (int i = 0; i < r.model.inputs; ++i) {
            out.bodes.push_back({i, j, id::StateSpaceFrequencyResponse(r.model, r.uncertainty, i, j)});
          }
        }
      }
      out.starts.push_back({{"start", "ARX realised in state space"}, {"status", "-"}, {"initial_cost", r.start_cost},
                            {"final_cost", r.start_cost}});
      out.starts.push_back({{"start", "linear stage"}, {"status", id::ToString(r.linear_status)}, {"initial_cost", r.start_cost},
                            {"final_cost", r.linear_cost}});
      out.starts.push_back({{"start", "nonlinear stage"}, {"status", id::ToString(r.status)}, {"initial_cost", r.linear_cost},
                            {"final_cost", r.final_cost}});
    } else if (spec.type == "narx") {
      id::NarxSpec ns = spec.narx;
      ns.sample_time = ts;
      // Every input and output of the records (a SISO record is the case of one of each).
      if (spec.narx_lags.empty()) {
        const id::NarxFit r = id::FitNarx(ns, records, o);
        Take(r, out);
        out.term_selection = TermSelectionJson(r, output_names);
      } else {
        const id::NarxOrderSelection sel = id::SelectNarxOrder(ns, spec.narx_lags, records, o);
        Take(sel.fit, out);
        out.term_selection = TermSelectionJson(sel.fit, output_names);
        out.order_selection = OrderSelectionJson(sel);
      }
    } else if (spec.type == "hw") {
      id::HammersteinWienerSpec hs;
      hs.input = spec.input;
      hs.output = spec.output;
      hs.orders = spec.orders;
      hs.sample_time = ts;
      Take(id::FitHammersteinWiener(hs, us, ys, o), out);
    } else {
      id::WienerHammersteinSpec ws;
      ws.first_orders = spec.orders;
      ws.nonlinearity = spec.middle;
      ws.second_orders = spec.second;
      ws.sample_time = ts;
      Take(id::FitWienerHammerstein(ws, us, ys, o), out);
    }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// MATLAB's bode with showConfidence: the magnitude with its 95 % band (±1.96 σ, dashed) on log
// axes, the phase with its band in the lower panel; and, since a well-determined model's band is
// thinner than the line, a second figure with the band's half-widths against frequency. The
// response and its σ also as a CSV.
std::vector<PlotFiles> BodeFigures(const id::FrequencyResponseBounds& b, const std::string& label, const std::string& structure,
                     const std::string& input_unit, const std::string& output_unit, OutputDirectory& dir) {
  const size_t n = b.frequency_hz.size();
  std::vector<double> mag_lo(n), mag_hi(n), ph_lo(n), ph_hi(n);
  for (size_t k = 0; k < n; ++k) {
    mag_lo[k] = b.magnitude[k] - 1.96 * b.magnitude_sigma[k];
    mag_hi[k] = b.magnitude[k] + 1.96 * b.magnitude_sigma[k];
    // Beyond ±180° the phase is undetermined (near a zero of G the linearised σ blows up, and the
    // band jumped from −200° to +230° around a phase of 90°): the band stops at ±180° about it.
    const double half = std::min(180.0, 1.96 * b.phase_sigma_deg[k]);
    ph_lo[k] = b.phase_deg[k] - half;
    ph_hi[k] = b.phase_deg[k] + half;
  }
  PlotSpec ps;
  ps.title = "Model " + label + " (" + structure + "): response, 95 % bounds (linearised)";
  ps.x_label = "frequency [Hz]";
  const std::string gain_unit = "(" + (output_unit.empty() ? std::string("1") : output_unit) + ")/(" +
                                (input_unit.empty() ? std::string("1") : input_unit) + ")";
  ps.y_label = "|G| [" + gain_unit + "]";
  ps.lower_label = "phase [deg]";
  ps.log_x = true;
  ps.log_y = true;
  const LogBandAxis axis = FitLogBandAxis(b.magnitude, mag_lo, mag_hi);
  ps.y_range = axis.range;
  if (axis.peak_cut) {
    const auto peak = std::max_element(b.magnitude.begin(), b.magnitude.end());
    ps.title += "; peak " + FormatNumber(*peak, 2) + " at " + FormatNumber(b.frequency_hz[peak - b.magnitude.begin()], 3) +
                " Hz off the axis";
  }
  const bool lower_edge_clipped = axis.lower_clipped;
  ps.series.push_back({"|G|", b.frequency_hz, b.magnitude});
  // Each band's two edges as one series (a NaN breaks the line between them): one colour, one entry.
  const auto band = [&](const std::string& name, const std::vector<double>& lo, const std::vector<double>& hi) {
    PlotSeries s{name, b.frequency_hz, lo};
    s.x.push_back(NAN), s.y.push_back(NAN);
    s.x.insert(s.x.end(), b.frequency_hz.begin(), b.frequency_hz.end());
    s.y.insert(s.y.end(), hi.begin(), hi.end());
    s.dashed = true;
    return s;
  };
  ps.series.push_back(band(lower_edge_clipped ? "95 % bounds (lower: along the frame's bottom where it is below it, or |G| - 1.96 sigma <= 0)"
                                              : "95 % bounds",
                           mag_lo, mag_hi));
  PlotSeries phase{"phase", b.frequency_hz, b.phase_deg};
  PlotSeries phase_band = band("95 % bounds", ph_lo, ph_hi);
  phase.axis = phase_band.axis = PlotAxis::kLower;
  ps.series.push_back(phase);
  ps.series.push_back(phase_band);
  WriteCsv(dir.PathFor("bode_" + label + ".csv"), {{"frequency", "Hz", b.frequency_hz},
                                                   {"magnitude", gain_unit, b.magnitude},
                                                   {"magnitude_sigma", gain_unit, b.magnitude_sigma},
                                                   {"phase", "deg", b.phase_deg},
                                                   {"phase_sigma", "deg", b.phase_sigma_deg}});
  std::vector<PlotFiles> files = {dir.Plot(ps, "bode_" + label)};
  PlotSpec ws;
  ws.title = "Model " + label + ": half-width of the 95 % bounds of its frequency response";
  ws.x_label = "frequency [Hz]";
  ws.y_label = "|G|: 1.96 sigma / |G| [%]";
  ws.lower_label = "phase: 1.96 sigma [deg]";
  ws.log_x = true;
  std::vector<double> relative(n), phase_width(n);
  for (size_t k = 0; k < n; ++k) {
    relative[k] = 100.0 * 1.96 * b.magnitude_sigma[k] / b.magnitude[k];
    phase_width[k] = std::min(180.0, 1.96 * b.phase_sigma_deg[k]);  // beyond, the phase is undetermined (as the Bode band)
  }
  // The magnitude's width on a log axis where it spans a decade: it grows towards the Nyquist
  // frequency (tens of per cent) and on a linear axis flattened the excitation band's tenths of a
  // per cent to the zero line. The phase's width in a panel of its own: on a right axis its zero
  // and the left one's were at different heights.
  const auto [lo, hi] = std::minmax_element(relative.begin(), relative.end());
  ws.log_y = *lo > 0.0 && std::isfinite(*hi) && *hi > 10.0 * *lo;
  // From the decade below the values (labelled) to a little above them: gnuplot's whole decades
  // left the top one empty.
  if (ws.log_y) ws.y_range = std::make_pair(std::pow(10.0, std::floor(std::log10(*lo))), *hi * 1.5);
  ws.series.push_back({"|G|", b.frequency_hz, relative});
  PlotSeries pw{"phase", b.frequency_hz, phase_width};
  pw.axis = PlotAxis::kLower;
  ws.series.push_back(pw);
  files.push_back(dir.Plot(ws, "bode_bounds_" + label));
  return files;
}

// A NARX selection as sysidentpy draws it: the information criterion against the number of terms,
// the kept count marked (absent for the ERR threshold, which has no criterion to draw).
std::optional<PlotSpec> TermSelectionFigure(const nlohmann::json& selection, const std::string& label) {
  // One curve per output (a single-output model's steps are at the top level).
  const bool several = selection.contains("outputs");
  const nlohmann::json outputs = several ? selection["outputs"] : nlohmann::json::array({selection});
  PlotSpec ps;
  ps.title = "Model " + label + ": the information criterion against the number of terms selected" +
             (several ? std::string(", per output") : std::string());
  ps.x_label = "terms selected [1]";
  ps.y_label = "information criterion [1]";
  double lo = INFINITY, hi = -INFINITY;
  for (const nlohmann::json& o : outputs) {
    const std::string kept = std::to_string(o["kept_terms"].get<int>());
    PlotSeries curve{several ? o["output"].get<std::string>() + " (kept " + kept + ")" : std::string("criterion"), {}, {},
                     "linespoints"};
    for (size_t k = 0; k < o["steps"].size(); ++k) {
      const nlohmann::json& st = o["steps"][k];
      if (!st.contains("criterion")) return std::nullopt;
      curve.x.push_back(static_cast<double>(k + 1));
      curve.y.push_back(st["criterion"].get<double>());
      lo = std::min(lo, curve.y.back()), hi = std::max(hi, curve.y.back());
    }
    if (curve.x.size() < 2) return std::nullopt;
    ps.series.push_back(curve);
  }
  if (!several) {
    const double kept = selection["kept_terms"].get<double>();
    PlotSeries mark{"kept: " + std::to_string(static_cast<int>(kept)) + " terms", {kept, kept}, {lo, hi}};
    mark.dashed = true;
    ps.series.push_back(mark);
  }
  return ps;
}

nlohmann::json CorrelationJson(const id::CorrelationTest& c) {
  return {{"max_lag_samples", c.lags.empty() ? 0.0 : c.lags.back()},
          {"bound_99_percent", c.bound},
          {"lags_outside", c.outside},
          {"lags", c.lags.size()}};
}

// A generated log is simulated while the job is read: its size is known from its keys alone, and
// is checked before it is made (a 1e9-s log would otherwise run into std::bad_alloc).
ResourceEstimate EstimateGeneratedLogs(const JobTable& root) {
  ResourceEstimate e;
  for (const JobTable& t : root.TableArray("experiment")) {
    if (!t.Has("generate")) continue;
    const double duration = t.Positive("duration", PrototypeLogSpec{}.duration);
    const double interval = t.Positive("log_interval", PrototypeLogSpec{}.log_interval);
    // The prototype loop at 1e-4 s, logged at its 1 kHz controller, then resampled to the interval.
    e.steps += duration / 1e-4;
    e.steps_where = t.Where("duration");
    e.Add("generated log of '" + t.String("name", "experiment") + "'", (duration / 1e-3 + duration / interval) * 6.0 * 8.0,
          t.Where(t.Has("log_interval") && duration / interval > duration / 1e-3 ? "log_interval" : "duration"));
  }
  return e;
}

// A polynomial state-space model's coefficients: each state equation and each output equation has
// one per monomial of degree at most its degree in the states and inputs, C(n + d, d) of them.
double NlssParameters(const ModelSpec& m, const std::vector<ExperimentSpec>& experiments) {
  const double inputs = experiments.empty() ? 1.0 : static_cast<double>(experiments.front().inputs.size());
  const double outputs = experiments.empty() ? 1.0 : static_cast<double>(experiments.front().outputs.size());
  const auto monomials = [](double n, int degree) {
    double c = 1.0;
    for (int k = 1; k <= std::max(degree, 1); ++k) c = c * (n + k) / k;
    return c;
  };
  const double n = m.nlss.states + inputs;
  return m.nlss.states * monomials(n, m.nlss.state_degree) + outputs * monomials(n, m.nlss.output_degree);
}

// The fits: each model's Jacobian over every estimation sample (dense, as the OE and block-oriented
// fits form it), for its parameters and the initial state, times the parallel starts.
void AddFitResources(const std::vector<ExperimentSpec>& experiments, const std::vector<ModelSpec>& models,
                     const IdentifySettings& settings, ResourceEstimate& e) {
  double samples = 0, data = 0;
  for (const ExperimentSpec& x : experiments) {
    data += static_cast<double>(x.data.rows()) * x.data.channels.size() * 8.0;
    if (x.role == "estimation") samples += static_cast<double>(x.data.rows());
  }
  e.Add("experiment data", data);
  double largest = 0;
  for (const ModelSpec& m : models) {
    // Breakpoints, units or degrees each carry at most two parameters; 8 more for offsets and gains.
    double parameters = m.orders.nb + m.orders.nf + m.second.nb + m.second.nf +
                        2.0 * (m.input.size + m.output.size + m.middle.size) + 8.0 + InitialStateSize(m);
    // NARX: term selection holds the candidates' regression twice (the values and their orthogonal
    // parts); the refinement's Jacobian has max_terms columns.
    if (m.type == "nlss") {
      const double outputs = experiments.empty() ? 1.0 : static_cast<double>(experiments.front().outputs.size());
      parameters = NlssParameters(m, experiments);
      // Every iteration of every start forms the Jacobian (every monomial's derivative in every
      // parameter's direction, at every sample) and factors it (samples x outputs rows, a column
      // per parameter): about 2·rows·P² each. 12 states of degree 4 on 300 samples asked for
      // 1e13 operations in 20 iterations, for hours.
      const double rows = samples * outputs;
      const double flops = settings.max_iterations * std::max(settings.starts, 1) * 2.0 * rows * parameters * parameters;
      if (flops > e.flops) {
        e.flops = flops;
        e.flops_what = "the Jacobian factorisations of model '" + m.name + "' (" + FormatNumber(parameters, 6) +
                       " parameters over " + FormatNumber(rows, 6) + " residuals, " + std::to_string(settings.max_iterations) +
                       " iterations)";
      }
    }
    if (m.type == "narx") {
      // Term selection holds one output's regression at a time; the refinement's Jacobian has
      // every output's terms and, per residual, every output's sample.
      double candidates = 0;
      for (int j = 0; j < m.narx.orders.outputs; ++j) {
        candidates = std::max<double>(candidates, id::CandidateTerms(m.narx.orders, m.narx.degree, j).size());
      }
      parameters = std::max<double>(2.0 * candidates,
                                    (m.narx.max_terms * m.narx.orders.outputs + InitialStateSize(m)) * m.narx.orders.outputs);
    }
    largest = std::max(largest, samples * parameters * 8.0);
  }
  e.Add("Jacobian of the largest model", largest * (settings.starts > 1 ? 2.0 : 1.0));
}

// Everything RunIdentifyJob reads and checks before its output folder: the job as data.
struct IdentifyJob {
  std::string name, description;
  IdentifySettings settings;
  ResourceLimits limits;
  ResourceEstimate estimate;
  std::vector<ExperimentSpec> experiments;
  std::vector<ModelSpec> models;
  double sample_time = 0;                               ///< s, every experiment's
  std::vector<std::string> groups;                       ///< experiment groups, in order of appearance
  std::vector<std::vector<id::Experiment>> estimation;   ///< per group, its estimation records
  std::vector<std::vector<id::MimoRecord>> records;      ///< the same with every input and output
};

// Reads the job and makes every check that needs no fit (the fuzz target runs exactly this).
IdentifyJob ReadIdentifyJob(const JobFile& job, const RunOptions& options) {
  const JobTable root = job.root();
  IdentifyJob r;
  r.name = ReadFileSafeName(root, "name");
  r.description = root.String("description", "");
  r.settings = ReadSettings(root);
  r.limits = ReadResourceLimits(root, options);
  r.estimate = EstimateGeneratedLogs(root);
  CheckResources(r.estimate, r.limits, job.path().string(), /*complete=*/false);  // before the logs are generated
  r.experiments = ReadExperiments(root);
  std::vector<std::string> known_groups;
  for (const ExperimentSpec& e : r.experiments) {
    if (std::find(known_groups.begin(), known_groups.end(), e.group) == known_groups.end()) known_groups.push_back(e.group);
  }
  ModelChannels channels;
  if (!r.experiments.empty()) channels = {r.experiments[0].inputs, r.experiments[0].outputs};
  r.models = ReadModels(root, known_groups, channels);
  job.CheckAllKeysUsed();
  AddFitResources(r.experiments, r.models, r.settings, r.estimate);
  CheckResources(r.estimate, r.limits, job.path().string());
  const IdentifySettings& settings = r.settings;
  const std::vector<ExperimentSpec>& experiments = r.experiments;
  const std::vector<ModelSpec>& models = r.models;
  double& ts = r.sample_time;
  std::vector<std::string>& groups = r.groups;

  const std::vector<JobTable> experiment_tables = job.root().TableArray("experiment");
  for (size_t i = 0; i < experiments.size(); ++i) {
    const ExperimentSpec& e = experiments[i];
    if (ts == 0) ts = e.data.sample_time;
    if (std::abs(e.data.sample_time - ts) > 1e-9 * ts) {
      // To 12 digits: 0.1 against 0.1000001 read "0.1 s differs from 0.1 s" at 6.
      const std::string message = "experiment '" + e.name + "': sample time " + FormatNumber(e.data.sample_time, 12) +
                                  " s differs from the first experiment's " + FormatNumber(ts, 12) +
                                  " s (resample one of them)";
      if (experiment_tables.size() == experiments.size()) {
        const JobTable& t = experiment_tables[i];
        t.Fail(TimeStepKey(t), message);
      }
      throw InputError(message);
    }
    if (std::find(groups.begin(), groups.end(), e.group) == groups.end()) groups.push_back(e.group);
  }
  // Each group's estimation data, checked before anything is written.
  r.estimation.resize(groups.size());
  r.records.resize(groups.size());
  std::vector<std::vector<id::Experiment>>& estimation = r.estimation;
  // A single-channel model cannot map several channels: say which model and which experiment.
  for (const ExperimentSpec& e : experiments) {
    if (e.inputs.size() == 1 && e.outputs.size() == 1) continue;
    for (const ModelSpec& m : models) {
      if (m.type == "nlss" || m.type == "narx") continue;
      throw InputError("model '" + m.name + "' (type = \"" + m.type + "\") maps one input to one output, and experiment '" +
                       e.name + "' has " + std::to_string(e.inputs.size()) + " inputs and " + std::to_string(e.outputs.size()) +
                       " outputs: use type = \"nlss\" (a multi-input, multi-output state-space model) or \"narx\"");
    }
  }
  // [identify] keys of model types the job does not fit were read and ignored (offset = true on a
  // NARX-only job was even written into summary.json's settings).
  if (const auto identify = root.OptionalTable("identify")) {
    const auto fits = [&](std::initializer_list<const char*> types) {
      return std::any_of(models.begin(), models.end(), [&](const ModelSpec& m) {
        return std::any_of(types.begin(), types.end(), [&](const char* type) { return m.type == type; });
      });
    };
    if (identify->Has("offset") && !fits({"oe", "nlss"})) {
      identify->Fail("offset", "estimates the output offset of oe and nlss models, and the job fits none: remove it");
    }
    if (identify->Has("continuous") && !fits({"oe"})) {
      identify->Fail("continuous", "converts oe models to continuous time, and the job fits none: remove it");
    }
  }
  double estimation_residuals = 0;
  for (const ExperimentSpec& e : experiments) {
    if (e.role == "estimation") estimation_residuals += static_cast<double>(e.data.rows() * e.outputs.size());
  }
  for (const ModelSpec& m : models) {
    // More coefficients than residuals leave the fit undetermined (it ran for hours on a 300-sample
    // record at 12 states of degree 4, 30940 coefficients).
    if (m.type == "nlss") {
      const double parameters = NlssParameters(m, experiments);
      if (parameters > estimation_residuals) {
        const std::vector<JobTable> tables = root.TableArray("model");
        tables[&m - models.data()].Fail("states", "with its degrees gives " + FormatNumber(parameters, 6) +
                                                      " coefficients for " + FormatNumber(estimation_residuals, 6) +
                                                      " residuals of the estimation records: fewer states or lower degrees");
      }
    }
    // The same for the block-structured models: pwlinear(1000) at both ends of an OE block on a
    // 300-sample record "fitted 100 %", an interpolation of the record, at 2 s per iteration.
    if (m.type == "hw" || m.type == "wh") {
      const bool hw = m.type == "hw";
      const double parameters = hw ? id::NumParameters(m.input) + m.orders.num_parameters() + id::NumParameters(m.output)
                                   : m.orders.num_parameters() + id::NumParameters(m.middle) + m.second.num_parameters();
      if (parameters >= estimation_residuals) {
        const std::vector<JobTable> tables = root.TableArray("model");
        const JobTable& t = tables[&m - models.data()];
        const char* key = hw ? (t.Has("input") ? "input" : "output") : "nonlinearity";
        t.Fail(t.Has(key) ? key : "", "the model has " + FormatNumber(parameters, 6) + " coefficients for " +
                                          FormatNumber(estimation_residuals, 6) +
                                          " residuals of the estimation records: fewer breakpoints or units in its nonlinearities, or more data");
      }
    }
    if (m.type == "nlss" && m.nlss.states % static_cast<int>(experiments[0].outputs.size()) != 0) {
      const std::vector<JobTable> tables = root.TableArray("model");
      const size_t i = &m - models.data();
      tables[i].Fail("states", std::to_string(m.nlss.states) + " states for " + std::to_string(experiments[0].outputs.size()) +
                                   " outputs: expected a multiple of the outputs (the linear start gives each output as many)");
    }
  }
  for (size_t i = 0; i < experiments.size(); ++i) {
    const ExperimentSpec& e = experiments[i];
    // Blamed at the experiment's channel keys where the job has one table per experiment.
    const auto fail = [&](const char* many, const char* one, const std::string& message) {
      if (experiment_tables.size() == experiments.size()) {
        const JobTable& t = experiment_tables[i];
        t.Fail(t.Has(many) ? many : t.Has(one) ? one : "", message);
      }
      throw InputError(message);
    };
    if (e.inputs.size() != experiments[0].inputs.size() || e.outputs.size() != experiments[0].outputs.size()) {
      fail("inputs", "input", "experiment '" + e.name + "' has " + std::to_string(e.inputs.size()) + " inputs and " +
                                  std::to_string(e.outputs.size()) + " outputs, the first experiment " +
                                  std::to_string(experiments[0].inputs.size()) + " and " +
                                  std::to_string(experiments[0].outputs.size()));
    }
    // Channels pair up by position: the first experiment's channels in another order fitted one
    // record's u1 against the other's u2 (validation 77 % where it was 99.8 %).
    for (const auto& [names, first, many, one] :
         {std::tuple{&e.inputs, &experiments[0].inputs, "inputs", "input"},
          std::tuple{&e.outputs, &experiments[0].outputs, "outputs", "output"}}) {
      if (*names == *first || !std::is_permutation(names->begin(), names->end(), first->begin(), first->end())) continue;
      std::string order;
      for (const std::string& c : *first) order += (order.empty() ? "" : ", ") + c;
      fail(many, one, "experiment '" + e.name + "' lists the first experiment's " + many + " in another order: channels pair up "
                      "by position, so give them as it does (" + order + ")");
    }
  }
  for (const ExperimentSpec& e : experiments) {
    if (e.role != "estimation") continue;
    const size_t g = std::find(groups.begin(), groups.end(), e.group) - groups.begin();
    r.records[g].push_back(RecordOf(e));
    estimation[g].push_back({e.data.Find(e.input).values, e.data.Find(e.output).values});
    if (settings.init_samples >= static_cast<int>(e.data.rows()) - 2 || settings.fit_skip >= static_cast<int>(e.data.rows()) - 2) {
      const std::string what = "init_samples / fit_skip leave fewer than 2 of the " + std::to_string(e.data.rows()) +
                               " samples of '" + e.name + "' to fit";
      if (const auto identify = root.OptionalTable("identify")) {
        identify->Fail(settings.init_samples >= static_cast<int>(e.data.rows()) - 2 ? "init_samples" : "fit_skip", what);
      }
      throw InputError(job.path().string() + ": " + what);
    }
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    if (estimation[g].empty()) {
      // Point at the group's first experiment: its role is what the user must change.
      const std::vector<JobTable> tables = root.TableArray("experiment");
      for (size_t i = 0; i < experiments.size(); ++i) {
        if (experiments[i].group == groups[g]) {
          tables[i].Fail("role", "group '" + groups[g] + "' has no experiment with role = \"estimation\"");
        }
      }
      throw InputError("group '" + groups[g] + "' has no experiment with role = \"estimation\"");
    }
  }
  if (settings.estimate_state) {
    for (const ModelSpec& m : models) {
      if (settings.init_samples < InitialStateSize(m)) {
        // At the key that sets the count, or where the estimate is asked for (the file and line
        // were missing).
        const JobTable identify = root.Table("identify");
        identify.Fail(identify.Has("init_samples") ? "init_samples" : "initial_state",
                      "initial_state = \"estimate\" takes each record's state from its first init_samples = " +
                          std::to_string(settings.init_samples) + " samples, fewer than the " +
                          std::to_string(InitialStateSize(m)) + " values of model '" + m.name + "' (set init_samples >= " +
                          std::to_string(InitialStateSize(m)) + ")");
      }
    }
  }
  return r;
}

}  // namespace

int RunIdentifyJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary_out) {
  if (job.root().Has("greybox")) return RunGreyBoxJob(job, options, summary_out);
  const IdentifyJob input = ReadIdentifyJob(job, options);
  const JobTable root = job.root();
  const std::string& name = input.name;
  const std::string& description = input.description;
  const IdentifySettings& settings = input.settings;
  const ResourceLimits& limits = input.limits;
  const ResourceEstimate& estimate = input.estimate;
  const std::vector<ExperimentSpec>& experiments = input.experiments;
  const std::vector<ModelSpec>& models = input.models;
  const double ts = input.sample_time;
  const std::vector<std::string>& groups = input.groups;
  const std::vector<std::vector<id::Experiment>>& estimation = input.estimation;
  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);

  nlohmann::json summary = NewJobSummary(name, "identify", job);
  summary["description"] = description;
  summary["resources"] = ResourceJson(estimate, limits);
  nlohmann::json exp_json = nlohmann::json::array();
  for (const ExperimentSpec& e : experiments) {
    exp_json.push_back({{"name", e.name},
                        {"role", e.role},
                        {"group", e.group},
                        {"source", e.data.source},
                        {"samples", e.data.rows()},
                        {"sample_time_s", e.data.sample_time},
                        {"input", e.input + " [" + e.data.Find(e.input).unit + "]"},
                        {"output", e.output + " [" + e.data.Find(e.output).unit + "]"}});
    // The data as fitted, so that a result can be checked (and generated logs reused) elsewhere.
    std::vector<Column> columns = {{"time", "s", e.data.index}};
    for (const auto* names : {&e.inputs, &e.outputs}) {
      for (const std::string& c : *names) columns.push_back({c, e.data.Find(c).unit, e.data.Find(c).values});
    }
    WriteCsv(dir.PathFor("data_" + e.name + ".csv"), columns);
  }
  summary["experiments"] = exp_json;
  summary["settings"] = {{"init_samples", settings.init_samples},
                         {"fit_skip", settings.fit_skip},
                         {"starts", settings.starts},
                         {"max_iterations", settings.max_iterations},
                         {"continuous", settings.continuous},
                         {"initial_state", settings.estimate_state ? "estimate" : "zero"},
                         {"offset", settings.offset},
                         {"fit_percent", settings.estimate_state
                                             ? "100 (1 - |y - yhat| / |y - mean y|) after fit_skip samples, free-run "
                                               "simulation from the state estimated on the first init_samples"
                                             : "100 (1 - |y - yhat| / |y - mean y|) after fit_skip samples, free-run "
                                               "simulation from rest"}};

  ReportBuilder report;
  report.Heading(1, "identify: " + name);
  if (!description.empty()) report.Paragraph(description);
  std::vector<std::string> headers = {"model", "structure"};
  for (const ExperimentSpec& e : experiments) headers.push_back("fit % " + e.name + " (" + e.role + ")");
  for (const ExperimentSpec& e : experiments) headers.push_back("RMS " + e.name);
  std::vector<std::vector<std::string>> rows(models.size());
  for (size_t mi = 0; mi < models.size(); ++mi) rows[mi] = {models[mi].name, Describe(models[mi])};
  std::vector<std::vector<std::string>> rms_cells(models.size());
  nlohmann::json models_json = nlohmann::json::array(), results = nlohmann::json::array();
  ProgressPrinter progress("identify " + name, ProgressOptions{options.quiet});
  bool all_ok = true;
  std::vector<std::string> unconverged_fits;  // a model, but its optimality test did not hold: said on stderr
  std::vector<std::string> failed_fits;
  std::vector<PlotFiles> plots;
  // The units of a group's model channels: those of its first estimation record.
  auto source_of = [&](const std::string& group) -> const ExperimentSpec& {
    return *std::find_if(experiments.begin(), experiments.end(),
                         [&](const ExperimentSpec& e) { return e.group == group && e.role == "estimation"; });
  };
  for (size_t g = 0; g < groups.size(); ++g) {
    // Compare plots and residual tests on the group's first validation experiment (else its first).
    const ExperimentSpec* plot_exp = nullptr;
    for (const ExperimentSpec& e : experiments) {
      if (e.group != groups[g]) continue;
      if (!plot_exp || (plot_exp->role != "validation" && e.role == "validation")) plot_exp = &e;
    }
    for (size_t mi = 0; mi < models.size(); ++mi) {
      const ModelSpec& spec = models[mi];
      if (!spec.FitsGroup(groups[g])) {  // not fitted on this group: its cells say so
        for (const ExperimentSpec& e : experiments) {
          if (e.group == groups[g]) rows[mi].push_back("-"), rms_cells[mi].push_back("-");
        }
        continue;
      }
      const std::string label = groups.size() > 1 ? spec.name + "_" + groups[g] : spec.name;
      progress.Fraction(static_cast<long>(g * models.size() + mi), static_cast<long>(groups.size() * models.size()),
                        "group " + groups[g] + ", model " + spec.name);
      FitOutcome fit;
      try {
        fit = Fit(spec, estimation[g], input.records[g], source_of(groups[g]).outputs, ts, settings, options.threads);
      } catch (const InputError& e) {
        // The data cannot determine this model (an input that does not excite it, a constant output):
        // said at the model's table, with the group whose data it is.
        const std::vector<JobTable> tables = root.TableArray("model");
        if (tables.size() != models.size()) throw;
        tables[mi].Fail({}, "fitted to group '" + groups[g] + "': " + e.what());
      }
      all_ok = all_ok && fit.status != "failed";
      if (fit.status == "failed") failed_fits.push_back(label);
      if (fit.status != "failed" && fit.status != "converged") unconverged_fits.push_back(label + " (" + fit.status + ")");
      nlohmann::json r = {{"name", label},
                          {"model", spec.name},
                          {"group", groups[g]},
                          {"structure", Describe(spec)},
                          {"status", fit.status},
                          {"termination", fit.termination},
                          {"iterations", fit.iterations},
                          {"cost_sum_squared_error", fit.cost},
                          {"wall_time_s", fit.wall_s}};
      if (fit.stable) r["stable"] = *fit.stable;
      r["starts"] = fit.starts;
      if (!fit.order_selection.is_null()) r["order_selection"] = fit.order_selection;
      if (!fit.term_selection.is_null()) {
        r["term_selection"] = fit.term_selection;
        if (const std::optional<PlotSpec> ps = TermSelectionFigure(fit.term_selection, label)) {
          plots.push_back(dir.Plot(*ps, "term_selection_" + label));
        }
      }
      {
        const ExperimentSpec& source = source_of(groups[g]);
        const bool pairs = fit.bodes.size() > 1;
        for (const FitOutcome::Bode& b : fit.bodes) {
          // One pair keeps the model's name; several are named by their channels.
          const std::string& in = source.inputs[b.input];
          const std::string& outc = source.outputs[b.output];
          const std::string pair = pairs ? "_" + outc + "_from_" + in : "";
          for (PlotFiles& f : BodeFigures(b.bounds, label + pair, Describe(spec) + (pairs ? ", " + in + " -> " + outc : ""),
                                          source.data.Find(in).unit, source.data.Find(outc).unit, dir)) {
            plots.push_back(std::move(f));
          }
        }
      }
      if (!fit.uncertainty.is_null()) r["uncertainty"] = fit.uncertainty;
      // The spread of the starts' final costs: several minima show as a spread, a bad one labelled
      // "converged" would otherwise pass unseen.
      double best_start = INFINITY, worst_start = 0;
      for (const nlohmann::json& st : fit.starts) {
        const double c = st["final_cost"].is_number() ? st["final_cost"].get<double>() : NAN;  // null: diverged
        if (std::isfinite(c)) best_start = std::min(best_start, c), worst_start = std::max(worst_start, c);
      }
      if (fit.starts.size() > 1 && std::isfinite(best_start)) {
        r["start_cost_spread"] = best_start > 0 ? worst_start / best_start - 1.0 : 0.0;
      }
      nlohmann::json per = nlohmann::json::array();
      size_t estimation_index = 0;
      nlohmann::json fitted_states = nlohmann::json::array();
      for (const ExperimentSpec& e : experiments) {
        if (e.group != groups[g]) continue;
        const std::vector<double>& u = e.data.Find(e.input).values;
        const std::vector<double>& y = e.data.Find(e.output).values;
        const id::MimoRecord record = RecordOf(e);
        // An estimation record starts from the state fitted with the model (what the fit's cost
        // was computed from); a validation record from one estimated on its first init_samples.
        const std::vector<double>* own = nullptr;
        if (e.role == "estimation") {
          if (estimation_index < fit.initial_states.size() && !fit.initial_states[estimation_index].empty()) {
            own = &fit.initial_states[estimation_index];
            fitted_states.push_back({{"experiment", e.name}, {"state", *own}});
          }
          ++estimation_index;
        }
        const std::vector<double> state =
            own ? *own
                : settings.estimate_state ? WindowState(fit.model, record, settings.init_samples) : std::vector<double>{};
        const std::string state_source = own ? "fitted with the model"
                                         : settings.estimate_state
                                             ? "estimated on the first " + std::to_string(settings.init_samples) + " samples"
                                             : "rest";
        const std::vector<std::vector<double>> outputs = SimulateOutputs(fit.model, record, state);
        std::vector<double> yhat = outputs[0];
        // A NARX model can be unstable in free run on a record it was not fitted on: that is a
        // result (it diverges), reported as such, not bad input.
        size_t diverged_at = yhat.size();
        for (size_t k = 0; k < yhat.size() && diverged_at == yhat.size(); ++k) {
          if (!std::isfinite(yhat[k])) diverged_at = k;
        }
        const bool diverged = diverged_at < yhat.size();
        for (size_t k = diverged_at; k < yhat.size(); ++k) yhat[k] = NAN;
        const double fitp = diverged ? NAN : id::FitPercent(y, yhat, settings.fit_skip);
        const double rms = diverged ? NAN : id::RmsError(y, yhat, settings.fit_skip);
        nlohmann::json pe = {{"experiment", e.name}, {"role", e.role}, {"fit_percent", fitp},
                             {"rms_error", rms}, {"rms_error_unit", e.data.Find(e.output).unit}};
        if (diverged) {
          pe["diverged_at_s"] = e.data.index[diverged_at];
          pe["fit_percent"] = nullptr;
          pe["rms_error"] = nullptr;
        }
        if (settings.estimate_state) pe["initial_state"] = state;
        pe["initial_state_from"] = state_source;
        // A multi-output model: every output's fit (the fields above are the first output's).
        std::string cell = diverged ? "diverges at " + FormatNumber(e.data.index[diverged_at], 4) + " s" : FormatNumber(fitp, 4);
        std::string rms_cell = diverged ? cell : FormatNumber(rms, 4);
        if (outputs.size() > 1) {
          nlohmann::json per_output = nlohmann::json::array();
          cell.clear();
          rms_cell.clear();
          for (size_t j = 0; j < outputs.size(); ++j) {
            const std::vector<double>& yj = record.y[j];
            const bool ok = std::all_of(outputs[j].begin(), outputs[j].end(), [](double v) { return std::isfinite(v); });
            const double fj = ok ? id::FitPercent(yj, outputs[j], settings.fit_skip) : NAN;
            const double rj = ok ? id::RmsError(yj, outputs[j], settings.fit_skip) : NAN;
            const std::string unit = e.data.Find(e.outputs[j]).unit;
            per_output.push_back({{"output", e.outputs[j]}, {"fit_percent", ok ? nlohmann::json(fj) : nlohmann::json(nullptr)},
                                  {"rms_error", ok ? nlohmann::json(rj) : nlohmann::json(nullptr)}, {"rms_error_unit", unit}});
            cell += (j ? " / " : "") + e.outputs[j] + " " + (ok ? FormatNumber(fj, 4) : "diverges");
            rms_cell += (j ? " / " : "") + e.outputs[j] + " " + (ok ? FormatNumber(rj, 4) : "diverges");
            if (&e == plot_exp && ok && j > 0) {
              PlotSpec os;
              os.title = "Model " + label + " on " + e.name + ", output " + e.outputs[j] + ": fit " + FormatFitPercent(fj) + " %";
              os.x_label = "time [s]";
              os.y_label = e.outputs[j] + (unit.empty() ? "" : " [" + unit + "]");
              os.series.push_back({DataLabel(e.data), e.data.index, yj});
              os.series.push_back({"simulated (free run)", e.data.index, outputs[j]});
              std::vector<double> res(yj.size());
              for (size_t k = 0; k < yj.size(); ++k) res[k] = yj[k] - outputs[j][k];
              PlotSeries err{"measured - simulated", e.data.index, res};
              err.axis = PlotAxis::kLower;
              os.series.push_back(err);
              os.lower_label = "error" + (unit.empty() ? std::string() : " [" + unit + "]");
              plots.push_back(dir.Plot(os, "compare_" + label + "_" + e.outputs[j]));
            }
          }
          pe["outputs"] = per_output;
        }
        if (&e == plot_exp && !diverged) {
          std::vector<double> res(y.size());
          for (size_t k = 0; k < y.size(); ++k) res[k] = y[k] - yhat[k];
          const std::vector<double> tail_res(res.begin() + settings.fit_skip, res.end());
          const std::vector<double> tail_u(u.begin() + settings.fit_skip, u.end());
          // MATLAB resid's 25 lags, fewer on a record too short for them (a validation record of 8
          // samples after resampling failed the job with the test's own range message).
          const int lags = std::min<int>(25, static_cast<int>(tail_res.size()) - 1);
          const id::CorrelationTest auto_test = id::ResidualAutocorrelation(tail_res, std::max(lags, 1));
          const id::CorrelationTest cross_test = id::InputResidualCrossCorrelation(tail_u, tail_res, std::max(lags, 1));
          pe["residual_autocorrelation"] = CorrelationJson(auto_test);
          pe["input_residual_cross_correlation"] = CorrelationJson(cross_test);
          // MATLAB resid's two panels as two series against lag, with the 99 % band drawn.
          PlotSpec rs;
          rs.title = "Model " + label + " on " + e.name + ": residual tests (99 % bounds dashed)";
          rs.x_label = "lag [samples]";
          rs.y_label = "normalised correlation [1]";
          rs.series.push_back({"autocorrelation of the residuals", auto_test.lags, auto_test.values, "linespoints"});
          rs.series.push_back({"cross-correlation input-residuals", cross_test.lags, cross_test.values, "linespoints"});
          const double lo = std::min(auto_test.lags.front(), cross_test.lags.front());
          const double hi = std::max(auto_test.lags.back(), cross_test.lags.back());
          // Both bounds as one series (a NaN breaks the line between them): one colour, one legend entry.
          const double b = auto_test.bound;
          PlotSeries band{"99 % bounds", {lo, hi, NAN, lo, hi}, {b, b, NAN, -b, -b}};
          band.dashed = true;
          rs.series.push_back(band);
          plots.push_back(dir.Plot(rs, "residuals_" + label));
          PlotSpec ps;
          ps.title = "Model " + label + " (" + Describe(spec) + ") on " + e.name + ": fit " + FormatFitPercent(fitp) + " %";
          ps.x_label = "time [s]";
          ps.y_label = e.output + " [" + e.data.Find(e.output).unit + "]";
          ps.series.push_back({DataLabel(e.data), e.data.index, y});
          ps.series.push_back({"simulated (free run)", e.data.index, yhat});
          // The two lines cover each other where the model is good: the error in a panel of its own.
          PlotSeries err{"measured - simulated", e.data.index, res};
          err.axis = PlotAxis::kLower;
          ps.series.push_back(err);
          ps.lower_label = "error [" + e.data.Find(e.output).unit + "]";
          const std::string base = "compare_" + label;
          plots.push_back(dir.Plot(ps, base));
          // A long record (a high-rate log) draws as a band: a zoom on 1000 samples from its middle.
          if (y.size() > 5000) {
            const size_t from = y.size() / 2, to = std::min(y.size(), from + 1000);
            PlotSpec zs = ps;
            zs.title = "Model " + label + " on " + e.name + ": 1000 samples from the middle of the record";
            for (PlotSeries& z : zs.series) {
              z.x.assign(z.x.begin() + from, z.x.begin() + to);
              z.y.assign(z.y.begin() + from, z.y.begin() + to);
            }
            plots.push_back(dir.Plot(zs, base + "_zoom"));
          }
          WriteCsv(dir.PathFor(base + ".csv"), {{"time", "s", e.data.index},
                                                {"measured_" + e.output, e.data.Find(e.output).unit, y},
                                                {"simulated_" + e.output, e.data.Find(e.output).unit, yhat}});
        }
        per.push_back(pe);
        rows[mi].push_back(cell);
        rms_cells[mi].push_back(rms_cell);
      }
      r["experiments"] = per;
      results.push_back(r);
      // The channels the model maps: those of the group's first estimation record.
      const ExperimentSpec& source = *std::find_if(experiments.begin(), experiments.end(), [&](const ExperimentSpec& e) {
        return e.group == groups[g] && e.role == "estimation";
      });
      nlohmann::json mj = ModelJson(spec, fit.model, settings, source);
      mj["name"] = label;
      // The initial states fitted with the model, per estimation record: what reproduces its fit.
      if (!fitted_states.empty()) mj["initial_states"] = fitted_states;
      if (!fit.uncertainty.is_null()) mj["uncertainty"] = fit.uncertainty;
      models_json.push_back(mj);
    }
  }
  for (size_t mi = 0; mi < models.size(); ++mi) rows[mi].insert(rows[mi].end(), rms_cells[mi].begin(), rms_cells[mi].end());
  // Experiments are listed in file order in the headers; rows were filled group by group.
  std::vector<std::string> ordered = {"model", "structure"};
  for (const std::string& gname : groups) {
    for (const ExperimentSpec& e : experiments) {
      if (e.group == gname) {
        const std::string from = e.role == "estimation" && settings.estimate_state
                                     ? "state fitted with the model"
                                     : settings.estimate_state ? "state from its first " + std::to_string(settings.init_samples) + " samples"
                                                               : "from rest";
        ordered.push_back("fit % " + e.name + " (" + e.role + "; " + from + ")");
      }
    }
  }
  for (const std::string& gname : groups) {
    for (const ExperimentSpec& e : experiments) {
      if (e.group == gname) ordered.push_back("RMS " + e.name + " [" + e.data.Find(e.output).unit + "]");
    }
  }
  headers = ordered;
  progress.Finish(std::to_string(results.size()) + " fits");
  summary["models"] = results;
  summary["plots"] = dir.plot_files();
  report.Heading(2, "Fit % and RMS error by free-run simulation (the layout of Table 10.1)").Table(headers, rows);
  // Each fit's solver outcome and its starts, and the residual tests: a local minimum labelled
  // "converged", or residuals that are not white, show here.
  std::vector<std::vector<std::string>> solver_rows, whiteness_rows;
  for (const nlohmann::json& r : results) {
    std::string spread = "-";
    if (r.contains("start_cost_spread")) spread = FormatNumber(100.0 * r["start_cost_spread"].get<double>(), 3) + " %";
    solver_rows.push_back({r["name"].get<std::string>(), r["status"].get<std::string>(), std::to_string(r["iterations"].get<int>()),
                           r["cost_sum_squared_error"].is_number() ? FormatNumber(r["cost_sum_squared_error"].get<double>(), 5) : "-",
                           std::to_string(r["starts"].size()), spread,
                           FormatNumber(r["wall_time_s"].get<double>(), 3)});
    for (const nlohmann::json& e : r["experiments"]) {
      if (!e.contains("residual_autocorrelation")) continue;
      const nlohmann::json& a = e["residual_autocorrelation"];
      const nlohmann::json& x = e["input_residual_cross_correlation"];
      // A 99 % bound leaves about 1 % of the lags outside by chance.
      auto verdict = [](const nlohmann::json& c) {
        const double outside = c["lags_outside"].get<double>(), lags = c["lags"].get<double>();
        return outside <= std::max(1.0, 0.05 * lags) ? std::string("passes") : std::string("FAILS");
      };
      whiteness_rows.push_back({r["name"].get<std::string>(), e["experiment"].get<std::string>(),
                                std::to_string(a["lags_outside"].get<int>()) + " of " + std::to_string(a["lags"].get<int>()),
                                verdict(a),
                                std::to_string(x["lags_outside"].get<int>()) + " of " + std::to_string(x["lags"].get<int>()),
                                verdict(x)});
    }
  }
  report.Heading(2, "Solver outcome per fit").Table(
      {"fit", "status", "iterations", "cost [sum of squared errors]", "starts", "spread of the starts' final costs", "wall [s]"},
      solver_rows);
  report.Heading(2, "Residual tests (99 % bounds; a model whose residuals are not white has left dynamics unexplained)")
      .Table({"fit", "experiment", "autocorrelation: lags outside", "white?", "input cross-correlation: lags outside",
              "independent of the input?"},
             whiteness_rows);
  // A NARX fit over candidate lags: every lag's outcome, the chosen one marked.
  std::vector<std::vector<std::string>> lag_rows;
  for (const nlohmann::json& r : results) {
    if (!r.contains("order_selection")) continue;
    const int chosen = r["order_selection"]["chosen_lag"].get<int>();
    for (const nlohmann::json& c : r["order_selection"]["candidates"]) {
      const auto cell = [](const nlohmann::json& v, int digits) {
        return v.is_number() ? FormatNumber(v.get<double>(), digits) : std::string("-");
      };
      lag_rows.push_back({r["name"].get<std::string>(), std::to_string(c["lag"].get<int>()) + (c["lag"] == chosen ? " (chosen)" : ""),
                          std::to_string(c["terms"].get<int>()), cell(c["free_run_cost_sum_squared_error"], 5),
                          cell(c["bic"], 6), c["status"].get<std::string>()});
    }
  }
  if (!lag_rows.empty()) {
    report.Heading(2, "NARX lags chosen by the BIC of the free-run error on the estimation records")
        .Table({"fit", "ny = nu", "terms", "free-run SSE", "BIC", "status"}, lag_rows);
  }
  // A NARX model's coefficients are its terms': each with its standard deviation and interval.
  std::vector<std::vector<std::string>> term_rows;
  for (const nlohmann::json& r : results) {
    if (!r.contains("term_selection") || !r.contains("uncertainty")) continue;
    for (const nlohmann::json& p : r["uncertainty"]["parameters"]) {
      const std::string name = p["name"].get<std::string>();
      if (name.rfind("state ", 0) == 0) continue;
      term_rows.push_back({r["name"].get<std::string>(), name, FormatNumber(p["value"].get<double>(), 5),
                           FormatNumber(p["standard_deviation"].get<double>(), 3),
                           "[" + FormatNumber(p["lower_95"].get<double>(), 4) + ", " + FormatNumber(p["upper_95"].get<double>(), 4) + "]"});
    }
  }
  if (!term_rows.empty()) {
    report.Heading(2, "NARX terms: coefficients with their linearised standard deviations (output unit over the term's)")
        .Table({"fit", "term", "coefficient", "standard deviation", "95 % interval"}, term_rows);
  }
  if (!dir.plot_files().empty()) report.Heading(2, "Measured against simulated");
  for (const PlotFiles& p : plots) report.Image(p.image(), p);

  WriteJson({{"derrick_models", models_json}, {"job_name", name}}, dir.PathFor("models.json"));
  AddClusterTraffic(summary);
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) std::cout << "derrick identify: " << name << " -> " << dir.final_dir().string() << "\n" << IdentifyHeadline(summary);
  if (summary_out) *summary_out = summary;
  WarnUnconvergedFits(unconverged_fits);
  if (!all_ok) {
    // Exit 1 always says why on stderr, --quiet or not (issue 13, item 7).
    std::string names;
    for (const std::string& f : failed_fits) names += (names.empty() ? "" : ", ") + f;
    if (!options.sweep_case) std::cerr << "derrick identify: " << name << ": " << failed_fits.size() << " fit(s) failed (" << names
              << "); every model's status is in " << (dir.final_dir() / "summary.json").string() << "\n";
  }
  return all_ok ? kExitOk : kExitJobFailed;
}

void WarnUnconvergedFits(const std::vector<std::string>& fits) {
  if (fits.empty()) return;
  std::string names;
  for (const std::string& f : fits) names += (names.empty() ? "" : ", ") + f;
  PrintWarning("identify", std::to_string(fits.size()) + " fit(s) ended before their optimality test held: " + names);
}

std::string IdentifyHelp() {
  return "Job file keys of `derrick identify JOB.toml`:\n"
         "  name, description\n"
         "[identify] init_samples = 0 (simulated, not fitted: the initialisation window), fit_skip = init_samples\n"
         "  (samples left out of fit % and RMS), starts = 3 (multi-start), max_iterations = 100, seed = 1,\n"
         "  continuous = \"zoh\" | \"tustin\" | \"none\" (the continuous form of OE models in models.json),\n"
         "  initial_state = \"zero\" | \"estimate\" (estimated with the fit, and for every record from its first\n"
         "  init_samples samples), offset = false (OE models fit an output offset, nlss models constant terms: records need no detrending)\n" +
         SolverHelp() + ExperimentHelp() +
         "[[model]] name, type = \"oe\" | \"hw\" | \"wh\" | \"narx\" | \"nlss\"; nb = 2, nf = 2, nk = 1 (samples);\n"
         "  oe: known_poles = [] (real poles held fixed, counted in nf: [1.0] for a plant that integrates)\n"
         "  oe, nlss: offset = [identify] offset (this model's own: estimate an output offset)\n"
         "  groups = [\"case2\"] (fit the model on these experiment groups only; default: every group)\n"
         "  hw: input = \"pwlinear(10)\", output = \"unitgain\" (pwlinear(N), sigmoid(N), saturation, deadzone,\n"
         "  poly(N), unitgain); wh: nonlinearity = \"pwlinear(10)\", nb2 nf2 nk2 (the second linear block)\n"
         "  narx (polynomial NARX, terms chosen by FROLS one step ahead, then fitted in free run): ny = 2 past\n"
         "  outputs, nu = 2 past inputs from the delay nk = 1 [samples], degree = 2 (every monomial up to it is a\n"
         "  candidate), max_terms = min(20, candidates), criterion = \"bic\" | \"aic\" | \"err\" (how many terms to\n"
         "  keep: the information criterion's minimum, or until 1 - sum ERR < err_tolerance = 1e-4 [1], at most 0.5),\n"
         "  selection = \"frols\" | \"simulation\" (terms scored one step ahead, or by their free run, with pruning)\n"
         "  lags = [1, 2, 3, 4, 5] instead of ny, nu: a NARX per lag ny = nu, the lowest BIC of the free-run error on\n"
         "  the estimation records kept (terms and fitted initial states penalised)\n"
         "  narx with several inputs and outputs (inputs = [...], outputs = [...] in the experiments; MATLAB's nlarx):\n"
         "  one equation per output whose candidates are the past values of every output and the lagged values of\n"
         "  every input, its terms chosen by FROLS on its own, then all outputs refined together in free run.\n"
         "  ny, nu, nk are one integer for every channel pair, or one row per output (MATLAB's [na nb nk]):\n"
         "  ny = [[2, 1], [1, 2]] (outputs x outputs: past values of each output in each output's equation),\n"
         "  nu = [[2, 2], [2, 2]], nk = [[1, 1], [1, 1]] (outputs x inputs), rows in the experiments' output order, or\n"
         "  a table of rows named by output channel: ny = {y1 = [2, 1], y2 = [1, 2]}; an entry 0 leaves that channel\n"
         "  out; max_terms is per output; selection = \"frols\" only\n"
         "  nlss (polynomial nonlinear state space, PNLSS; any number of inputs and outputs: inputs = [...],\n"
         "  outputs = [...] in the experiments): states = 2 (a multiple of the outputs), state_degree = 3,\n"
         "  output_degree = 3 (monomials of degree 2..d of [x; u] in the state and output equations; 1 = linear),\n"
         "  feedthrough = false; fitted from an ARX start, first linear, then with the polynomial terms\n" +
         GreyBoxHelp();
}

}  // namespace derrick::app
