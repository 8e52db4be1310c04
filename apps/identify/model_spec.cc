#include "identify/model_spec.h"

#include <algorithm>
#include <cmath>

#include "derrick/input_error.h"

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

// A NARX model's keys, each checked at its own line.
identification::NarxSpec ReadNarx(const JobTable& t) {
  auto integer = [&](const std::string& key, int fallback, int lowest, int highest) {
    const int64_t v = t.Integer(key, fallback);
    if (v < lowest || v > highest) {
      t.Fail(key, "expected an integer in " + std::to_string(lowest) + ".." + std::to_string(highest) + ", got " + std::to_string(v));
    }
    return static_cast<int>(v);
  };
  identification::NarxSpec s;
  if (t.Has("lags")) {
    // The candidates (and so max_terms's range) are those of the longest lag.
    if (t.Has("ny") || t.Has("nu")) t.Fail("lags", "sets ny = nu for each candidate: give either lags or ny and nu");
    const std::vector<int64_t> lags = t.Integers("lags");
    if (lags.empty()) t.Fail("lags", "give at least one lag");
    for (int64_t lag : lags) {
      if (lag < 1 || lag > 16) t.Fail("lags", "expected lags in 1..16, got " + std::to_string(lag));
    }
    s.orders.ny = s.orders.nu = static_cast<int>(*std::max_element(lags.begin(), lags.end()));
  } else {
    s.orders.ny = integer("ny", 2, 0, 16);
    s.orders.nu = integer("nu", 2, 1, 16);
  }
  s.orders.nk = integer("nk", 1, 0, 16);
  s.degree = integer("degree", 2, 1, 5);
  const int candidates = static_cast<int>(identification::CandidateTerms(s.orders, s.degree).size());
  if (candidates > 5000) {
    t.Fail("degree", std::to_string(candidates) + " candidate terms for ny + nu = " + std::to_string(s.orders.num_regressors()) +
                         " and degree " + std::to_string(s.degree) + ", at most 5000: lower the lags or the degree");
  }
  s.max_terms = integer("max_terms", std::min(20, candidates), 1, candidates);
  const std::string c = t.Choice("criterion", {"bic", "aic", "err"}, "bic");
  s.criterion = c == "aic" ? identification::TermCriterion::kAic
                : c == "err" ? identification::TermCriterion::kErr
                             : identification::TermCriterion::kBic;
  s.selection = t.Choice("selection", {"frols", "simulation"}, "frols") == "frols"
                    ? identification::TermSelectionMethod::kFrols
                    : identification::TermSelectionMethod::kSimulationError;
  s.err_tolerance = t.Number("err_tolerance", 1e-4);
  if (!(s.err_tolerance > 0.0 && s.err_tolerance < 1.0)) t.Fail("err_tolerance", "expected a number in (0, 1)");
  return s;
}

}  // namespace

std::vector<ModelSpec> ReadModels(const JobTable& root, const std::vector<std::string>& groups) {
  std::vector<ModelSpec> out;
  for (const JobTable& t : root.TableArray("model")) {
    ModelSpec m;
    m.name = ReadFileSafeName(t, "name");
    m.type = t.Choice("type", {"oe", "hw", "wh", "narx", "nlss"}, "oe");
    if (m.type == "narx") {
      m.narx = ReadNarx(t);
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
    }
    if (t.Has("groups")) {
      m.groups = t.Strings("groups");
      if (m.groups.empty()) t.Fail("groups", "name at least one experiment group (or leave the key out: every group)");
      for (const std::string& g : m.groups) {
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
  if (out.empty()) root.Fail({}, "an identify job needs at least one [[model]]");
  return out;
}

}  // namespace derrick::app
