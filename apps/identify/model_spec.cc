#include "identify/model_spec.h"

#include <algorithm>
#include <cmath>

#include "derrick/input_error.h"
#include "derrick/number_format.h"

namespace derrick::app {
namespace {

identification::OeOrders ReadOrders(const JobTable& t, const std::string& suffix) {
  // Each order checked at its own key (ValidateOeOrders's ranges), so the message points at the
  // line that is wrong and names the place once.
  auto order = [&](const std::string& key, int fallback, int lowest) {
    const int64_t v = t.Integer(key, fallback);
    if (v < lowest || v > 50) t.Fail(key, "expected an integer in " + std::to_string(lowest) + "..50, got " + std::to_string(v));
    return static_cast<int>(v);
  };
  identification::OeOrders o;
  o.nb = order("nb" + suffix, 2, 1);
  o.nf = order("nf" + suffix, 2, 0);
  o.nk = order("nk" + suffix, 1, 0);
  identification::ValidateOeOrders(o, t.Where());
  return o;
}

identification::NonlinearitySpec ReadNonlinearity(const JobTable& t, const std::string& key, const std::string& fallback) {
  const std::string text = t.String(key, fallback);
  try {
    return identification::ParseNonlinearity(text, t.Where(key));
  } catch (const InputError& e) {
    t.Fail(key, e.what());
  }
  return {};
}

// A lag key of a model of several channels given per output (MATLAB's [na nb nk] matrices, row j
// for output j): an array of rows in the order of the experiments' outputs, or a table of rows
// named by output channel ({y1 = [2, 1], y2 = [1, 2]}); each row has one entry per channel of
// `columns`. Empty when the key is one integer (or absent): every pair takes it.
std::vector<std::vector<int>> LagRows(const JobTable& t, const std::string& key, const ModelChannels& channels,
                                      const std::vector<std::string>& columns, const std::string& columns_are,
                                      int lowest) {
  const std::string type = t.TypeOf(key);
  if (type != "array" && type != "table") return {};
  const std::vector<std::string>& outputs = channels.outputs;
  std::vector<std::vector<int64_t>> rows;
  if (type == "array") {
    rows = t.IntegerRows(key);
    if (rows.size() != outputs.size()) {
      t.Fail(key, std::to_string(rows.size()) + " rows, expected one per output: " + std::to_string(outputs.size()) + " x " +
                      std::to_string(columns.size()) + " (outputs x " + columns_are + "s)");
    }
  } else {
    const JobTable table = t.Table(key);
    rows.resize(outputs.size());
    std::vector<bool> given(outputs.size(), false);
    for (const std::string& name : table.Keys()) {
      const auto at = std::find(outputs.begin(), outputs.end(), name);
      if (at == outputs.end()) {
        std::string known;
        for (const std::string& o : outputs) known += (known.empty() ? "" : ", ") + o;
        table.Fail(name, "is not an output of the experiments (the outputs: " + known + ")");
      }
      rows[at - outputs.begin()] = table.Integers(name);
      given[at - outputs.begin()] = true;
    }
    for (size_t j = 0; j < outputs.size(); ++j) {
      if (!given[j]) t.Fail(key, "has no row for output '" + outputs[j] + "' (give every output's row)");
    }
  }
  std::vector<std::vector<int>> out;
  for (size_t j = 0; j < rows.size(); ++j) {
    if (rows[j].size() != columns.size()) {
      t.Fail(key, "the row of output '" + outputs[j] + "' has " + std::to_string(rows[j].size()) + " entries, expected " +
                      std::to_string(columns.size()) + " (one per " + columns_are + ": " + [&] {
                        std::string names;
                        for (const std::string& c : columns) names += (names.empty() ? "" : ", ") + c;
                        return names;
                      }() + ")");
    }
    out.emplace_back();
    for (int64_t v : rows[j]) {
      if (v < lowest || v > 16) {
        t.Fail(key, "the row of output '" + outputs[j] + "': expected integers in " + std::to_string(lowest) + "..16, got " +
                        std::to_string(v));
      }
      out.back().push_back(static_cast<int>(v));
    }
  }
  return out;
}

// A NARX model's keys, each checked at its own line.
identification::NarxSpec ReadNarx(const JobTable& t, const ModelChannels& channels) {
  auto integer = [&](const std::string& key, int fallback, int lowest, int highest) {
    const int64_t v = t.Integer(key, fallback);
    if (v < lowest || v > highest) {
      t.Fail(key, "expected an integer in " + std::to_string(lowest) + ".." + std::to_string(highest) + ", got " + std::to_string(v));
    }
    return static_cast<int>(v);
  };
  identification::NarxSpec s;
  s.orders.outputs = static_cast<int>(channels.outputs.size());
  s.orders.inputs = static_cast<int>(channels.inputs.size());
  if (s.orders.outputs > identification::kMaxNarxChannels || s.orders.inputs > identification::kMaxNarxChannels) {
    t.Fail("type", "a NARX model maps at most " + std::to_string(identification::kMaxNarxChannels) +
                       " inputs and outputs; the experiments have " + std::to_string(s.orders.inputs) + " and " +
                       std::to_string(s.orders.outputs));
  }
  const bool several = s.orders.outputs > 1 || s.orders.inputs > 1;
  if (t.Has("lags")) {
    // The candidates (and so max_terms's range) are those of the longest lag.
    if (t.Has("ny") || t.Has("nu")) t.Fail("lags", "sets ny = nu for each candidate: give either lags or ny and nu");
    const std::vector<int64_t> lags = t.Integers("lags");
    if (lags.empty()) t.Fail("lags", "give at least one lag");
    for (size_t i = 0; i < lags.size(); ++i) {
      if (lags[i] < 1 || lags[i] > 16) t.Fail("lags", "expected lags in 1..16, got " + std::to_string(lags[i]));
      // A candidate given twice is fitted and scored twice, and the table of candidates shows it twice.
      if (std::find(lags.begin(), lags.begin() + static_cast<std::ptrdiff_t>(i), lags[i]) != lags.begin() + static_cast<std::ptrdiff_t>(i)) {
        t.Fail("lags", "the lag " + std::to_string(lags[i]) + " is given twice: each candidate once");
      }
    }
    s.orders.ny = s.orders.nu = static_cast<int>(*std::max_element(lags.begin(), lags.end()));
  } else {
    if (several) {
      s.orders.output_lags = LagRows(t, "ny", channels, channels.outputs, "output", 0);
      s.orders.input_lags = LagRows(t, "nu", channels, channels.inputs, "input", 0);
    }
    if (s.orders.output_lags.empty()) s.orders.ny = integer("ny", 2, 0, 16);
    if (s.orders.input_lags.empty()) s.orders.nu = integer("nu", 2, 1, 16);
  }
  // Every input lag 0: the outputs depend on their own past alone, an autonomous model, not a
  // model of the inputs' effect (fitted as "converged" with fit -0.7 %).
  if (!s.orders.input_lags.empty()) {
    bool any_input = false;
    for (const std::vector<int>& row : s.orders.input_lags) {
      for (int lag : row) any_input = any_input || lag > 0;
    }
    if (!any_input) t.Fail("nu", "gives every input lag 0: no output depends on any input (give some input a lag of at least 1)");
  }
  if (several) s.orders.input_delays = LagRows(t, "nk", channels, channels.inputs, "input", 0);
  if (s.orders.input_delays.empty()) s.orders.nk = integer("nk", 1, 0, 16);
  // An equation without regressors, or with more than the simulation holds, is named at its key.
  try {
    identification::ValidateNarxOrders(s.orders, "NARX orders");
  } catch (const InputError& e) {
    t.Fail(t.Has("ny") ? "ny" : t.Has("nu") ? "nu" : "type", e.what());
  }
  s.degree = integer("degree", 2, 1, 5);
  int candidates = 0;
  for (int j = 0; j < s.orders.outputs; ++j) {
    const int c = static_cast<int>(identification::CandidateTerms(s.orders, s.degree, j).size());
    if (c > 5000) {
      t.Fail("degree", std::to_string(c) + " candidate terms for " +
                           (several ? "the " + std::to_string(s.orders.num_regressors(j)) + " regressors of output '" +
                                          channels.outputs[j] + "'"
                                    : "ny + nu = " + std::to_string(s.orders.num_regressors())) +
                           " and degree " + std::to_string(s.degree) + ", at most 5000: lower the lags or the degree");
    }
    candidates = j == 0 ? c : std::min(candidates, c);
  }
  s.max_terms = integer("max_terms", std::min(20, candidates), 1, candidates);
  const std::string c = t.Choice("criterion", {"bic", "aic", "err"}, "bic");
  s.criterion = c == "aic" ? identification::TermCriterion::kAic
                : c == "err" ? identification::TermCriterion::kErr
                             : identification::TermCriterion::kBic;
  s.selection = t.Choice("selection", {"frols", "simulation"}, "frols") == "frols"
                    ? identification::TermSelectionMethod::kFrols
                    : identification::TermSelectionMethod::kSimulationError;
  if (s.orders.outputs > 1 && s.selection == identification::TermSelectionMethod::kSimulationError) {
    t.Fail("selection", "\"simulation\" scores one output's terms by its free run, which needs the other outputs' "
                        "equations: with " + std::to_string(s.orders.outputs) + " outputs use \"frols\"");
  }
  s.err_tolerance = t.Number("err_tolerance", 1e-4);
  // The unexplained fraction at which selection stops (1 - sum ERR < err_tolerance). Above one
  // half it stops after any first term that explains half the output (0.9999, read as "99.99 %
  // explained", kept y(t-1) alone: a model whose free run never responds to the input).
  if (!(s.err_tolerance > 0.0 && s.err_tolerance <= 0.5)) {
    t.Fail("err_tolerance", "is the fraction of the output's variance left unexplained at which term selection stops "
                            "(1 - sum ERR < err_tolerance): expected a number in (0, 0.5], e.g. 1e-4 for 99.99 % explained");
  }
  // FROLS under an information criterion stops at the criterion's minimum: the tolerance is read
  // only by criterion = "err" and by selection = "simulation" (0.5 kept the same terms as 1e-4).
  if (t.Has("err_tolerance") && s.criterion != identification::TermCriterion::kErr &&
      s.selection != identification::TermSelectionMethod::kSimulationError) {
    t.Fail("err_tolerance", "stops the term selection of criterion = \"err\" or selection = \"simulation\"; with criterion = \"" + c +
                                "\" and FROLS it is not used: remove it, or choose one of them");
  }
  return s;
}

}  // namespace

std::vector<ModelSpec> ReadModels(const JobTable& root, const std::vector<std::string>& groups, const ModelChannels& channels) {
  std::vector<ModelSpec> out;
  for (const JobTable& t : root.NonEmptyTableArray("model", "an identify job needs at least one [[model]]")) {
    ModelSpec m;
    m.name = ReadFileSafeName(t, "name");
    m.type = t.Choice("type", {"oe", "hw", "wh", "narx", "nlss"}, "oe");
    if (m.type == "narx") {
      m.narx = ReadNarx(t, channels);
    } else if (m.type == "nlss") {
      auto integer = [&](const char* key, int fallback, int lowest, int highest) {
        const int64_t v = t.Integer(key, fallback);
        if (v < lowest || v > highest) {
          t.Fail(key, "expected an integer in " + std::to_string(lowest) + ".." + std::to_string(highest) + ", got " + std::to_string(v));
        }
        return static_cast<int>(v);
      };
      m.nlss.states = integer("states", 2, 1, 12);
      m.nlss.state_degree = integer("state_degree", 3, 1, 4);
      m.nlss.output_degree = integer("output_degree", 3, 1, 4);
      m.nlss.feedthrough = t.Bool("feedthrough", false);
    } else {
      m.orders = ReadOrders(t, "");
    }
    if (m.type == "narx" && t.Has("lags")) {
      for (int64_t lag : t.Integers("lags")) m.narx_lags.push_back(static_cast<int>(lag));  // checked by ReadNarx
    }
    if (m.type == "oe" && t.Has("known_poles")) {
      m.known_poles = t.Numbers("known_poles");
      if (static_cast<int>(m.known_poles.size()) > m.orders.nf) {
        t.Fail("known_poles", std::to_string(m.known_poles.size()) + " known poles for nf = " + std::to_string(m.orders.nf) +
                                  " (they are counted in nf)");
      }
      // A known pole is a real root of F(z) of the sampled model: an integrator (z = 1) or a stable mode.
      // Outside the unit circle the model's free run, which OE fits, grows without bound.
      for (const double p : m.known_poles) {
        if (!(std::abs(p) <= 1.0)) {
          // 17 digits: 1.0000000001 shown at 6 read "z = 1 lies outside the unit circle".
          t.Fail("known_poles", "the pole z = " + FormatNumber(p, 17) +
                                    " lies outside the unit circle: expected -1 <= z <= 1 (z = 1: an integrator)");
        }
      }
    }
    if (t.Has("groups")) {
      m.groups = t.Strings("groups");
      if (m.groups.empty()) t.Fail("groups", "name at least one experiment group (or leave the key out: every group)");
      for (size_t i = 0; i < m.groups.size(); ++i) {
        const std::string& g = m.groups[i];
        if (std::find(m.groups.begin(), m.groups.begin() + static_cast<std::ptrdiff_t>(i), g) != m.groups.begin() + static_cast<std::ptrdiff_t>(i)) {
          t.Fail("groups", "the group '" + g + "' is named twice: each once");
        }
        if (std::find(groups.begin(), groups.end(), g) != groups.end()) continue;
        std::string known;
        for (const std::string& k : groups) known += (known.empty() ? "" : ", ") + k;
        t.Fail("groups", "no experiment is in group '" + g + "' (the groups: " + known + ")");
      }
    }
    if (t.Has("offset")) {
      if (m.type != "oe" && m.type != "nlss") t.Fail("offset", "an output offset is estimated for oe and nlss models only");
      m.offset = t.Bool("offset", false);
    }
    if (m.type == "hw") {
      m.input = ReadNonlinearity(t, "input", "pwlinear(10)");
      m.output = ReadNonlinearity(t, "output", "unitgain");
    } else if (m.type == "wh") {
      m.middle = ReadNonlinearity(t, "nonlinearity", "pwlinear(10)");
      m.second = ReadOrders(t, "2");
    }
    for (const ModelSpec& other : out) {
      if (other.name == m.name) t.Fail("name", "two models are named '" + m.name + "'");
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace derrick::app
