#include "job/headline.h"

#include <algorithm>
#include <cmath>

#include "support/number_format.h"
#include "support/terminal_table.h"

namespace derrick::app {
namespace {

using json = nlohmann::json;

// A number of the summary with `digits` significant digits; "-" where it is absent or null (a
// method that did not run, a figure that does not exist for this case).
std::string Num(const json& parent, const std::string& key, int digits = 4) {
  if (!parent.is_object() || !parent.contains(key) || !parent[key].is_number()) return "-";
  return FormatNumber(parent[key].get<double>(), digits);
}

std::string Str(const json& parent, const std::string& key) {
  return parent.is_object() && parent.contains(key) && parent[key].is_string() ? parent[key].get<std::string>() : "-";
}

constexpr size_t kMaxRows = 12;  // a table longer than this is cut, the rest is in report.md

std::string More(size_t total) {
  return total > kMaxRows ? "  ... " + std::to_string(total - kMaxRows) + " more rows in report.md\n" : "";
}

// "ise_(m/s)^2.s" → "ISE [(m/s)^2.s]": a loop metric's summary key as a table label.
std::string MetricLabel(const std::string& key) {
  for (const auto& [prefix, name] : std::vector<std::pair<std::string, std::string>>{
           {"rms_effort_", "RMS effort"}, {"rmse_", "RMSE"}, {"itae_", "ITAE"}, {"iae_", "IAE"}, {"ise_", "ISE"}}) {
    if (key.rfind(prefix, 0) == 0) return name + " [" + key.substr(prefix.size()) + "]";
  }
  return key;
}

}  // namespace

std::string SimulateHeadline(const json& s) {
  if (!s.contains("cases")) return "";
  std::vector<std::vector<std::string>> rows;
  bool stick = false;
  for (const json& c : s["cases"]) stick = stick || c.contains("stick_slip");
  std::vector<std::string> headers = {"case", "loop", "ISE", "RMSE", "final hook position [m]", "transitions"};
  if (stick) headers.insert(headers.end(), {"stick events", "stick time [s]", "bit speed min/mean/max [rpm]"});
  headers.push_back("wall [s]");
  for (const json& c : s["cases"]) {
    for (const char* loop : {"hoist_loop", "rotary_loop"}) {
      if (!c.contains(loop)) continue;
      const json& l = c[loop];
      const json& u = l.contains("units") ? l["units"] : json::object();
      std::vector<std::string> row = {Str(c, "label"), loop == std::string("hoist_loop") ? "hoist" : "rotary",
                                      Num(l, "ise") + " " + Str(u, "ise"), Num(l, "rmse") + " " + Str(u, "rmse"),
                                      c.contains("final_values") ? Num(c["final_values"], "hook_position [m]", 6) : "-",
                                      c.contains("transitions") ? std::to_string(c["transitions"].size()) : "-"};
      if (stick) {
        const json& ss = c.contains("stick_slip") ? c["stick_slip"] : json::object();
        row.insert(row.end(), {Num(ss, "stick_events"), Num(ss, "stick_time_s"),
                               Num(ss, "min_bit_speed_rpm", 3) + " / " + Num(ss, "mean_bit_speed_rpm", 3) + " / " +
                                   Num(ss, "max_bit_speed_rpm", 3)});
      }
      row.push_back(Num(c, "wall_time_s", 3));
      rows.push_back(std::move(row));
    }
  }
  if (rows.empty()) return "";
  const size_t total = rows.size();
  if (rows.size() > kMaxRows) rows.resize(kMaxRows);
  std::string out = TerminalTable(headers, rows) + More(total);
  // An emergency stop ([faults]) is the result such a job exists for: one line per case that stopped.
  for (const json& c : s["cases"]) {
    if (!c.contains("emergency_stop") || !c["emergency_stop"].is_object()) continue;
    const json& e = c["emergency_stop"];
    // The first cause set the first category; a later one may escalate it (an overspeed during a
    // Cat 2 stop to brake only): "cause -> final" named the first cause for the escalation.
    const std::string first = Str(e, "category"), final_category = Str(e, "final_category");
    out += "  emergency stop (" + Str(c, "label") + "): " + Str(e, "cause") + " -> " + first + " at " +
           Num(e, "trigger_time_s", 5) + " s" + (final_category != first ? ", escalated to " + final_category : "") + "; " +
           (e.value("came_to_rest", false) ? "at rest after " + Num(e, "time_to_rest_s", 3) + " s and " +
                                                 Num(e, "stopping_distance_m", 3) + " m"
                                           : std::string("not at rest by the end")) +
           (e.value("within_travel_limits", false) ? ", within the travel limits" : ", OUTSIDE the travel limits") + "\n";
  }
  return out;
}

std::string TuneHeadline(const json& s) {
  std::string out;
  const json& solver = s.contains("solver") ? s["solver"] : json::object();
  if (solver.contains("status")) {
    out += "  " + Str(solver, "status") + " after " + Num(solver, "iterations", 6) + " iterations in " +
           Num(solver, "wall_time_s", 3) + " s (" + Str(solver, "method") + "): " + Str(solver, "termination") + "\n";
    out += "  cost " + Num(solver, "initial_cost", 6) + " -> " + Num(solver, "final_cost", 6) + "\n";
  }
  if (solver.contains("starts")) {
    out += "  the best of " + std::to_string(solver["starts"].size()) + " starts: start " + Num(solver, "best_start", 6) +
           " (0 is the job's gains; all starts " + Num(solver, "all_starts_wall_time_s", 3) + " s)\n";
  }
  if (s.contains("gain_sets") && !s["gain_sets"].empty()) {
    const json& sets = s["gain_sets"];
    if (sets.size() == 1) {
      std::vector<std::vector<std::string>> rows;
      for (const json& p : sets[0]["parameters"]) {
        rows.push_back({Str(p, "name"), Num(p, "initial", 8), Num(p, "final", 8), Num(p, "lower", 8), Num(p, "upper", 8),
                        p.value("at_bound", false) ? "at bound" : ""});
      }
      out += TerminalTable({"gain", "initial", "tuned", "lower", "upper", ""}, rows);
    } else {
      // A schedule: one row per set, the tuned gains side by side.
      std::vector<std::string> headers = {"gain set"};
      for (const json& p : sets[0]["parameters"]) headers.push_back(Str(p, "name"));
      std::vector<std::vector<std::string>> rows;
      for (const json& g : sets) {
        std::vector<std::string> row = {Str(g, "name")};
        for (const json& p : g["parameters"]) row.push_back(Num(p, "final", 5) + (p.value("at_bound", false) ? "*" : ""));
        rows.push_back(std::move(row));
      }
      const size_t total = rows.size();
      if (rows.size() > kMaxRows) rows.resize(kMaxRows);
      out += TerminalTable(headers, rows) + More(total) + "  (* at a bound)\n";
    }
  }
  if (s.contains("scenarios") && s["scenarios"].size() == 1 && s["scenarios"][0].contains("after")) {
    // One scenario: every metric before and after, as the demo shows them.
    const json& sc = s["scenarios"][0];
    std::vector<std::vector<std::string>> rows;
    // In the thesis's order (5.83)-(5.87), not the file's alphabetical one.
    for (const char* prefix : {"ise_", "iae_", "itae_", "rmse_", "rms_effort_"}) {
      for (const auto& [key, value] : sc["after"].items()) {
        if (key.rfind(prefix, 0) == 0) rows.push_back({MetricLabel(key), Num(sc["before"], key, 6), Num(sc["after"], key, 6)});
      }
    }
    out += TerminalTable({Str(sc, "name"), "before", "after"}, rows);
  } else if (s.contains("scenarios") && !s["scenarios"].empty()) {
    std::vector<std::vector<std::string>> rows;
    std::string ise_key;
    for (const json& sc : s["scenarios"]) {
      if (!sc.contains("before") || !sc.contains("after")) continue;
      for (const auto& [k, v] : sc["after"].items()) {
        if (k.rfind("ise_", 0) == 0) ise_key = k;
      }
      rows.push_back({Str(sc, "name"), Num(sc["before"], ise_key), Num(sc["after"], ise_key), Num(sc, "weight", 3)});
    }
    if (!rows.empty()) {
      const size_t total = rows.size();
      if (rows.size() > kMaxRows) rows.resize(kMaxRows);
      const std::string label = MetricLabel(ise_key);
      out += TerminalTable({"scenario", label + " before", label + " after", "weight"}, rows) + More(total);
    }
  }
  if (s.contains("worst_case_ise") && s["scenarios"].size() > 1) {
    const json& w = s["worst_case_ise"];
    for (const auto& [k, v] : w.items()) {
      if (k.rfind("after_", 0) == 0) {
        out += "  worst-case ISE after: " + FormatNumber(v.get<double>(), 4) + " " + k.substr(6) + " (" +
               Str(w, "scenario_after") + ")\n";
      }
    }
  }
  return out;
}

std::string ObserversHeadline(const json& s) {
  if (!s.contains("cases")) return "";
  std::vector<std::vector<std::string>> rows;
  for (const json& c : s["cases"]) {
    for (const json& m : c["methods"]) {
      const bool ran = m.value("run", false);
      std::string state = !ran ? "not run" : m.contains("diverged_at_s") && m["diverged_at_s"].is_number()
                                                 ? "diverged at " + Num(m, "diverged_at_s", 4) + " s"
                                                 : "ok";
      rows.push_back({Num(c, "order", 3), Str(m, "method"), state, Num(m, "ise_bit_speed_rad2_per_s"),
                      Num(m, "ise_rock_stiffness_pa2_s"), Num(m, "ise_torque_on_bit_n2m2_s"), Num(m, "step_ns", 3)});
    }
  }
  const size_t total = rows.size();
  if (rows.size() > 2 * kMaxRows) rows.resize(2 * kMaxRows);
  return TerminalTable({"order", "method", "run", "ISE bit speed [rad2/s]", "ISE rock stiffness [Pa2.s]",
                        "ISE torque on bit [N2.m2.s]", "step [ns]"},
                       rows) +
         (total > rows.size() ? "  ... " + std::to_string(total - rows.size()) + " more rows in report.md\n" : "");
}

std::string IdentifyHeadline(const json& s) {
  if (!s.contains("models")) return "";
  std::vector<std::vector<std::string>> rows;
  for (const json& m : s["models"]) {
    std::string fits;
    if (m.contains("experiments")) {
      for (const json& e : m["experiments"]) {
        std::string fit = e.contains("diverged_at_s") ? "diverges at " + Num(e, "diverged_at_s", 4) + " s" : Num(e, "fit_percent", 3);
        if (e.contains("outputs")) {  // a multi-output model: each output's
          fit.clear();
          for (const json& o : e["outputs"]) fit += (fit.empty() ? "" : " / ") + Str(o, "output") + " " + Num(o, "fit_percent", 3);
        }
        fits += (fits.empty() ? "" : ", ") + Str(e, "experiment") + " " + fit;
      }
    }
    rows.push_back({Str(m, "name"), Str(m, "structure"), Str(m, "status"), fits});
  }
  const size_t total = rows.size();
  if (rows.size() > 3 * kMaxRows) rows.resize(3 * kMaxRows);
  return TerminalTable({"model", "structure", "status", "fit % per experiment"}, rows) +
         (total > rows.size() ? "  ... " + std::to_string(total - rows.size()) + " more models in report.md\n" : "");
}

std::string OptimizeHeadline(const json& s) {
  if (!s.contains("problems")) return "";
  std::vector<std::vector<std::string>> rows;
  for (const json& p : s["problems"]) {
    const json& sol = p["solution"];
    const json& first = sol.contains("intervals") && !sol["intervals"].empty() ? sol["intervals"][0] : json::object();
    const size_t n = sol.contains("intervals") ? sol["intervals"].size() : 0;
    // The optimum against the logged WOB/RPM on the same model, where the job has a log.
    std::string vs_logged = "-";
    if (p.contains("logged") && p["logged"].contains("predicted_rop_gain")) {
      vs_logged = "ROP " + FormatNumber(100.0 * p["logged"]["predicted_rop_gain"].get<double>(), 3) + " %";
      if (p["logged"].contains("predicted_cost_saving")) {
        vs_logged += ", cost/ft " + FormatNumber(-100.0 * p["logged"]["predicted_cost_saving"].get<double>(), 3) + " %";
      }
    }
    rows.push_back({Str(p, "label"), Str(sol, "status"), Num(first, "wob_klb"), Num(first, "rotary_speed_rpm"),
                    Num(first, "rop_ft_per_h"), Num(sol, "cost_per_foot_usd", 5), vs_logged,
                    n > 1 ? std::to_string(n) + " intervals (first shown)" : ""});
  }
  const size_t total = rows.size();
  if (rows.size() > 2 * kMaxRows) rows.resize(2 * kMaxRows);
  return TerminalTable({"problem", "status", "WOB [klb]", "rotary speed [rpm]", "ROP [ft/h]", "cost per foot [$/ft]",
                        "vs logged WOB/RPM", ""},
                       rows) +
         (total > rows.size() ? "  ... " + std::to_string(total - rows.size()) + " more problems in report.md\n" : "");
}

}  // namespace derrick::app
