#include "job/model_json.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <tuple>
#include <variant>

#include "derrick/identification/continuous_model.h"
#include "derrick/identification/validation.h"
#include "derrick/model/linear_speed_plant.h"
#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "derrick/text_excerpt.h"
#include "derrick/units/units.h"
#include "job/json_field_reader.h"

namespace derrick::app {
namespace {

namespace id = identification;

nlohmann::json NonlinearityJson(const id::Nonlinearity& n, const std::vector<double>& params) {
  return {{"kind", id::ToString(n.spec())},
          {"breakpoints", n.breakpoints()},
          {"range", {n.range_lo(), n.range_hi()}},
          {"parameters", params}};
}

nlohmann::json OeJson(const id::OeOrders& o, const std::vector<double>& theta) {
  return {{"nb", o.nb},
          {"nf", o.nf},
          {"nk", o.nk},
          {"b", std::vector<double>(theta.begin(), theta.begin() + o.nb)},
          {"f", std::vector<double>(theta.begin() + o.nb, theta.end())}};
}

// Reading: every field is checked, so a hand-edited file fails with the field's name.
class EntryReader final : public JsonFieldReader {
 public:
  using JsonFieldReader::JsonFieldReader;

  id::OeOrders Orders(const nlohmann::json& block, const std::string& at) const {
    id::OeOrders o{Get<int>(block, "nb", at), Get<int>(block, "nf", at), Get<int>(block, "nk", at)};
    id::ValidateOeOrders(o, where() + ": " + at);
    return o;
  }
  std::vector<double> Theta(const nlohmann::json& block, const std::string& at) const {
    std::vector<double> theta = Get<std::vector<double>>(block, "b", at);
    const std::vector<double> f = Get<std::vector<double>>(block, "f", at);
    theta.insert(theta.end(), f.begin(), f.end());
    return theta;
  }
  std::pair<id::Nonlinearity, std::vector<double>> Nonlinear(const nlohmann::json& block, const std::string& at) const {
    const id::NonlinearitySpec spec = id::ParseNonlinearity(Get<std::string>(block, "kind", at), where() + ": " + at);
    const std::vector<double> range = Get<std::vector<double>>(block, "range", at);
    if (range.size() != 2) throw InputError(where() + ": " + at + ".range must be [lo, hi]");
    id::Nonlinearity n;
    switch (spec.kind) {
      case id::NonlinearityKind::kUnitGain: break;
      case id::NonlinearityKind::kPiecewiseLinear:
        n = id::Nonlinearity::PiecewiseLinear(Get<std::vector<double>>(block, "breakpoints", at));
        break;
      case id::NonlinearityKind::kSigmoidNetwork: n = id::Nonlinearity::SigmoidNetwork(spec.size, range[0], range[1]); break;
      case id::NonlinearityKind::kSaturation: n = id::Nonlinearity::Saturation(range[0], range[1]); break;
      case id::NonlinearityKind::kDeadZone: n = id::Nonlinearity::DeadZone(range[0], range[1]); break;
      case id::NonlinearityKind::kPolynomial: n = id::Nonlinearity::Polynomial(spec.size, range[0], range[1]); break;
    }
    std::vector<double> params = Get<std::vector<double>>(block, "parameters", at);
    n.ValidateParameters(params, where() + ": " + at);
    return {n, params};
  }
};

// A block of θ as rows of a matrix.
nlohmann::json Matrix(const std::vector<double>& theta, int offset, int rows, int cols) {
  nlohmann::json m = nlohmann::json::array();
  for (int i = 0; i < rows; ++i) {
    m.push_back(std::vector<double>(theta.begin() + offset + i * cols, theta.begin() + offset + (i + 1) * cols));
  }
  return m;
}

nlohmann::json ChannelsJson(const std::vector<ModelChannel>& channels) {
  nlohmann::json a = nlohmann::json::array();
  for (const ModelChannel& c : channels) a.push_back({{"name", c.name}, {"unit", c.unit}});
  return a;
}

nlohmann::json NlssJson(const id::NonlinearStateSpaceModel& m) {
  auto terms = [&](const std::vector<id::NarxTerm>& list) {
    nlohmann::json a = nlohmann::json::array();
    for (const id::NarxTerm& term : list) a.push_back(term);
    return a;
  };
  const int nz = static_cast<int>(m.state_terms.size()), nh = static_cast<int>(m.output_terms.size());
  nlohmann::json j = {{"states", m.states},
                      {"state_degree", m.state_degree},
                      {"output_degree", m.output_degree},
                      {"feedthrough", m.feedthrough},
                      {"A", Matrix(m.theta, 0, m.states, m.states)},
                      {"B", Matrix(m.theta, m.offset_b(), m.states, m.inputs)},
                      {"C", Matrix(m.theta, m.offset_c(), m.outputs, m.states)},
                      {"state_bias", std::vector<double>(m.theta.begin() + m.offset_state_bias(), m.theta.begin() + m.offset_output_bias())},
                      {"output_bias", std::vector<double>(m.theta.begin() + m.offset_output_bias(), m.theta.begin() + m.offset_e())},
                      {"E", Matrix(m.theta, m.offset_e(), m.states, nz)},
                      {"F", Matrix(m.theta, m.offset_f(), m.outputs, nh)},
                      {"state_terms", terms(m.state_terms)},
                      {"output_terms", terms(m.output_terms)},
                      {"normalisation", {{"u_mean", m.u_mean}, {"u_scale", m.u_scale}, {"y_mean", m.y_mean}, {"y_scale", m.y_scale}}},
                      {"form", "x(k+1) = A x + B ub + state_bias + E zeta(x, ub), yb = C x + D ub + output_bias + F eta(x, ub); ub = (u - u_mean)/u_scale, "
                               "y = y_mean + y_scale yb; zeta, eta: the monomials listed, indices into z = [x; ub]"}};
  if (m.feedthrough) j["D"] = Matrix(m.theta, m.offset_d(), m.outputs, m.inputs);
  return j;
}

}  // namespace

nlohmann::json ModelEntryJson(const IdentifiedModelEntry& e) {
  nlohmann::json j = {{"name", e.name},
                      {"input", {{"name", e.input.name}, {"unit", e.input.unit}}},
                      {"output", {{"name", e.output.name}, {"unit", e.output.unit}}}};
  if (e.inputs.size() > 1 || e.outputs.size() > 1) {
    j["inputs"] = ChannelsJson(e.inputs);
    j["outputs"] = ChannelsJson(e.outputs);
  }
  if (const auto* oe = std::get_if<id::OeModel>(&e.model)) {
    j["type"] = "oe";
    j["sample_time_s"] = oe->sample_time;
    j["discrete"] = OeJson(oe->orders, oe->Parameters());
    j["discrete"]["offset"] = oe->offset;
    if (oe->input_offset != 0.0) j["discrete"]["input_offset"] = oe->input_offset;
    j["discrete"]["form"] = "y(t) = B(q)/F(q) (u(t - nk) - input_offset) + offset, B = b1 + b2 q^-1 + ..., F = 1 + f1 q^-1 + ...";
  } else if (const auto* hw = std::get_if<id::HammersteinWienerModel>(&e.model)) {
    j["type"] = "hw";
    j["sample_time_s"] = hw->sample_time;
    j["input_nonlinearity"] = NonlinearityJson(hw->input, hw->input_params);
    j["linear"] = OeJson(hw->orders, hw->oe_params);
    j["output_nonlinearity"] = NonlinearityJson(hw->output, hw->output_params);
  } else if (const auto* nlss = std::get_if<id::NonlinearStateSpaceModel>(&e.model)) {
    j["type"] = "nlss";
    j["sample_time_s"] = nlss->sample_time;
    j["state_space"] = NlssJson(*nlss);
  } else if (const auto* narx = std::get_if<id::NarxModel>(&e.model)) {
    j["type"] = "narx";
    j["sample_time_s"] = narx->sample_time;
    const id::NarxOrders& o = narx->orders;
    j["orders"] = {{"ny", o.ny}, {"nu", o.nu}, {"nk", o.nk}};
    const bool several = o.outputs > 1 || o.inputs > 1;
    if (several) {
      // The channels, in the order of "inputs" and "outputs", and MATLAB's lag matrices where given.
      j["orders"]["outputs"] = o.outputs;
      j["orders"]["inputs"] = o.inputs;
      if (!o.output_lags.empty()) j["orders"]["output_lags"] = o.output_lags;
      if (!o.input_lags.empty()) j["orders"]["input_lags"] = o.input_lags;
      if (!o.input_delays.empty()) j["orders"]["input_delays"] = o.input_delays;
    }
    nlohmann::json terms = nlohmann::json::array();
    for (int out = 0, i = 0; out < o.outputs; ++out) {
      for (int k = 0; k < narx->TermCount(out); ++k, ++i) {
        nlohmann::json t = {{"term", id::ToString(narx->terms[i], o, out)},
                            {"regressors", narx->terms[i]},
                            {"coefficient", narx->theta[i]}};
        if (several) t["output"] = out;
        terms.push_back(t);
      }
    }
    j["terms"] = terms;
    j["form"] = several
                    ? "y_j(t) = sum over output j's terms of coefficient * product of the regressors phi_j = [y1(t-1) ... "
                      "y1(t-na[j][1]), y2(t-1) ..., u1(t-nk[j][1]) ... u1(t-nk[j][1]-nb[j][1]+1), u2 ...], indices from 0, "
                      "channels counted from 1 in the order of inputs and outputs, na = output_lags, nb = input_lags, "
                      "nk = input_delays (each absent: ny, nu, nk for every pair); every output in free run on the "
                      "simulated outputs"
                    : "y(t) = sum of coefficient * product of the regressors phi = [y(t-1) ... y(t-ny), u(t-nk) ... "
                      "u(t-nk-nu+1)], indices from 0; run in free run on its own past outputs";
  } else {
    const auto& wh = std::get<id::WienerHammersteinModel>(e.model);
    j["type"] = "wh";
    j["sample_time_s"] = wh.sample_time;
    j["first_linear"] = OeJson(wh.first_orders, wh.first_params);
    j["nonlinearity"] = NonlinearityJson(wh.nonlinearity, wh.nonlinearity_params);
    j["second_linear"] = OeJson(wh.second_orders, wh.second_params);
  }
  return j;
}

nlohmann::json FindModelJson(const std::filesystem::path& path, const std::string& name) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path.string() + ": cannot open the models file (run `derrick identify` first; if it wrote "
                     "elsewhere, e.g. with --out or from another folder, give the file on the command line: --set <this key>=DIR/models.json)");
  }
  const nlohmann::json j = ParseJsonFile(in, path.string());
  if (!j.contains("derrick_models") || !j["derrick_models"].is_array()) {
    throw InputError(path.string() + ": not a models.json of derrick identify (no \"derrick_models\" array)");
  }
  std::string names;
  const nlohmann::json* found = nullptr;
  for (const nlohmann::json& m : j["derrick_models"]) {
    const std::string n = m.is_object() && m.contains("name") && m["name"].is_string() ? m["name"].get<std::string>() : "";
    if (n == name) {
      // identify names its models apart; a second entry of the name would be ignored unseen.
      // The file's defect (no model key can tell the two apart), so blamed on the file.
      if (found) throw InputError(path.string() + ": two models are named '" + Excerpt(name) + "': which one is meant?");
      found = &m;
    }
    names += (names.empty() ? "" : ", ") + n;
  }
  if (found) return *found;
  throw InputError(path.string() + ": no model named '" + name + "' (models: " + names + ")", "model");
}

namespace {

// An OE entry's continuous form is a copy: identify converts the discrete model it fitted. The
// vertical loop's identified plant and the LSC's model read the copy, simulate's sampled plant and
// Model.simulate read the discrete model, so an edit to one of them alone would make two jobs on
// the same entry run different plants. The copy must be the discrete model's conversion by its
// method, to 1e-8 of each polynomial's largest coefficient (a conversion recomputed by another
// build differs in the last digits; an edit that matters does not).
void CheckContinuousCopy(const nlohmann::json& c, const id::OeModel& m, const JsonFieldReader& r) {
  const std::string method = r.Get<std::string>(c, "method", "continuous");
  if (method != "zoh" && method != "tustin") r.Fail("continuous.method is '" + Excerpt(method) + "'; expected zoh or tustin");
  const id::Method how = method == "zoh" ? id::Method::kZoh : id::Method::kTustin;
  const lti::TransferFunction converted = [&] {
    try {
      return id::ToContinuous(m, how);
    } catch (const InputError& e) {
      r.Fail("has a continuous form, but its discrete model has none (" + std::string(e.what()) +
             "): derrick reads both, so edit the discrete model and delete 'continuous'");
    }
  }();
  const auto differs = [](const std::vector<double>& a, const Eigen::VectorXd& b) {
    if (static_cast<Eigen::Index>(a.size()) != b.size()) return true;
    const double size = std::max(b.cwiseAbs().maxCoeff(), 1e-300);
    for (Eigen::Index i = 0; i < b.size(); ++i) {
      if (!(std::abs(a[static_cast<size_t>(i)] - b[i]) <= 1e-8 * size)) return true;
    }
    return false;
  };
  const auto shown = [](const Eigen::VectorXd& v) {
    std::string t;
    for (Eigen::Index i = 0; i < v.size(); ++i) t += (i ? ", " : "") + FormatNumber(v[i], 10);
    return "[" + t + "]";
  };
  const auto fail = [&](const std::string& key, const std::string& expected) {
    r.Fail("continuous." + key + " is not the " + method + " conversion of the discrete model (" + expected +
           "): derrick reads both, so edit the discrete model and delete 'continuous' (or identify again)");
  };
  if (differs(r.Get<std::vector<double>>(c, "numerator", "continuous"), converted.numerator())) {
    fail("numerator", shown(converted.numerator()));
  }
  if (differs(r.Get<std::vector<double>>(c, "denominator", "continuous"), converted.denominator())) {
    fail("denominator", shown(converted.denominator()));
  }
  const double dead = id::ContinuousDeadTime(m, how);
  if (c.contains("dead_time_s") && !(std::abs(r.Get<double>(c, "dead_time_s", "continuous") - dead) <= 1e-9 * m.sample_time)) {
    fail("dead_time_s", FormatNumber(dead, 10) + " s");
  }
  for (const auto& [key, value] : {std::pair{"offset", m.offset}, std::pair{"input_offset", m.input_offset}}) {
    if (c.contains(key) && !(std::abs(r.Get<double>(c, key, "continuous") - value) <= 1e-12 * std::max(1.0, std::abs(value)))) {
      fail(key, FormatNumber(value, 10) + ", the discrete model's");
    }
  }
}

}  // namespace

IdentifiedModelEntry ReadIdentifiedModel(const std::filesystem::path& path, const std::string& name) {
  const nlohmann::json j = FindModelJson(path, name);
  const EntryReader r(path.string() + ", model '" + name + "'");
  IdentifiedModelEntry e;
  e.name = name;
  for (auto [key, channel] : {std::pair{"input", &e.input}, std::pair{"output", &e.output}}) {
    if (j.contains(key)) {
      channel->name = r.Get<std::string>(j[key], "name", key);
      channel->unit = r.Get<std::string>(j[key], "unit", key);
    }
  }
  const std::string type = r.Get<std::string>(j, "type", "the entry");
  const double ts = r.Get<double>(j, "sample_time_s", "the entry");
  if (!(ts > 0.0) || !std::isfinite(ts)) {
    throw InputError(path.string() + ", model '" + name + "': sample_time_s must be a positive time");
  }
  const std::string where = path.string() + ", model '" + name + "'";
  if (type == "oe") {
    id::OeModel m;
    const nlohmann::json& d = r.Field(j, "discrete", "the entry");
    m.orders = r.Orders(d, "discrete");
    m.b = r.Get<std::vector<double>>(d, "b", "discrete");
    m.f = r.Get<std::vector<double>>(d, "f", "discrete");
    m.offset = d.contains("offset") ? r.Get<double>(d, "offset", "discrete") : 0.0;
    m.input_offset = d.contains("input_offset") ? r.Get<double>(d, "input_offset", "discrete") : 0.0;
    m.sample_time = ts;
    if (static_cast<int>(m.b.size()) != m.orders.nb || static_cast<int>(m.f.size()) != m.orders.nf) {
      throw InputError(where + ": discrete.b and .f do not have nb and nf values");
    }
    if (j.contains("continuous") && j["continuous"].is_object() && !j["continuous"].contains("error")) {
      CheckContinuousCopy(j["continuous"], m, r);
    }
    e.model = m;
  } else if (type == "hw") {
    id::HammersteinWienerModel m;
    std::tie(m.input, m.input_params) = r.Nonlinear(r.Field(j, "input_nonlinearity", "the entry"), "input_nonlinearity");
    m.orders = r.Orders(r.Field(j, "linear", "the entry"), "linear");
    m.oe_params = r.Theta(j["linear"], "linear");
    std::tie(m.output, m.output_params) =
        r.Nonlinear(r.Field(j, "output_nonlinearity", "the entry"), "output_nonlinearity");
    m.sample_time = ts;
    id::ValidateHammersteinWienerModel(m, where);
    e.model = m;
  } else if (type == "wh") {
    id::WienerHammersteinModel m;
    m.first_orders = r.Orders(r.Field(j, "first_linear", "the entry"), "first_linear");
    m.first_params = r.Theta(j["first_linear"], "first_linear");
    std::tie(m.nonlinearity, m.nonlinearity_params) = r.Nonlinear(r.Field(j, "nonlinearity", "the entry"), "nonlinearity");
    m.second_orders = r.Orders(r.Field(j, "second_linear", "the entry"), "second_linear");
    m.second_params = r.Theta(j["second_linear"], "second_linear");
    m.sample_time = ts;
    id::ValidateWienerHammersteinModel(m, where);
    e.model = m;
  } else if (type == "nlss") {
    const nlohmann::json& s = r.Field(j, "state_space", "the entry");
    id::NonlinearStateSpaceModel m;
    const int nx = r.Get<int>(s, "states", "state_space");
    const std::vector<std::vector<double>> b = r.Get<std::vector<std::vector<double>>>(s, "B", "state_space");
    const std::vector<std::vector<double>> c = r.Get<std::vector<std::vector<double>>>(s, "C", "state_space");
    if (nx < 1 || nx > 12 || b.empty() || c.empty() || static_cast<int>(b.size()) != nx || b[0].empty() || b[0].size() > 8 ||
        c.size() > 8) {
      throw InputError(where + ": state_space.states, B and C do not agree (states x inputs, outputs x states)");
    }
    m.SetStructure(nx, static_cast<int>(b[0].size()), static_cast<int>(c.size()), r.Get<int>(s, "state_degree", "state_space"),
                   r.Get<int>(s, "output_degree", "state_space"), r.Get<bool>(s, "feedthrough", "state_space"));
    auto take = [&](const char* key, int offset, int rows, int cols) {
      const std::vector<std::vector<double>> a = r.Get<std::vector<std::vector<double>>>(s, key, "state_space");
      if (static_cast<int>(a.size()) != rows) throw InputError(where + ": state_space." + key + " has the wrong number of rows");
      for (int i = 0; i < rows; ++i) {
        if (static_cast<int>(a[i].size()) != cols) throw InputError(where + ": state_space." + key + " has the wrong number of columns");
        for (int k = 0; k < cols; ++k) m.theta[offset + i * cols + k] = a[i][k];
      }
    };
    take("A", 0, m.states, m.states);
    take("B", m.offset_b(), m.states, m.inputs);
    take("C", m.offset_c(), m.outputs, m.states);
    if (m.feedthrough) take("D", m.offset_d(), m.outputs, m.inputs);
    const std::vector<double> sb = r.Get<std::vector<double>>(s, "state_bias", "state_space");
    const std::vector<double> ob = r.Get<std::vector<double>>(s, "output_bias", "state_space");
    if (static_cast<int>(sb.size()) != m.states || static_cast<int>(ob.size()) != m.outputs) {
      throw InputError(where + ": state_space.state_bias and output_bias need states and outputs values");
    }
    std::copy(sb.begin(), sb.end(), m.theta.begin() + m.offset_state_bias());
    std::copy(ob.begin(), ob.end(), m.theta.begin() + m.offset_output_bias());
    take("E", m.offset_e(), m.states, static_cast<int>(m.state_terms.size()));
    take("F", m.offset_f(), m.outputs, static_cast<int>(m.output_terms.size()));
    const nlohmann::json& n = r.Field(s, "normalisation", "state_space");
    m.u_mean = r.Get<std::vector<double>>(n, "u_mean", "normalisation");
    m.u_scale = r.Get<std::vector<double>>(n, "u_scale", "normalisation");
    m.y_mean = r.Get<std::vector<double>>(n, "y_mean", "normalisation");
    m.y_scale = r.Get<std::vector<double>>(n, "y_scale", "normalisation");
    m.sample_time = ts;
    id::ValidateNonlinearStateSpaceModel(m, where);
    e.model = m;
  } else if (type == "narx") {
    id::NarxModel m;
    const nlohmann::json& o = r.Field(j, "orders", "the entry");
    m.orders.ny = r.Get<int>(o, "ny", "orders");
    m.orders.nu = r.Get<int>(o, "nu", "orders");
    m.orders.nk = r.Get<int>(o, "nk", "orders");
    if (o.contains("outputs")) m.orders.outputs = r.Get<int>(o, "outputs", "orders");
    if (o.contains("inputs")) m.orders.inputs = r.Get<int>(o, "inputs", "orders");
    for (auto [key, matrix] : {std::pair{"output_lags", &m.orders.output_lags}, std::pair{"input_lags", &m.orders.input_lags},
                               std::pair{"input_delays", &m.orders.input_delays}}) {
      if (o.contains(key)) *matrix = r.Get<std::vector<std::vector<int>>>(o, key, "orders");
    }
    const nlohmann::json& terms = r.Field(j, "terms", "the entry");
    if (!terms.is_array()) throw InputError(where + ": terms must be an array");
    for (size_t i = 0; i < terms.size(); ++i) {
      const std::string at = "terms[" + std::to_string(i) + "]";
      m.terms.push_back(r.Get<std::vector<int>>(terms[i], "regressors", at));
      m.theta.push_back(r.Get<double>(terms[i], "coefficient", at));
      // Several outputs: each term names its equation, and the equations come in output order.
      if (m.orders.outputs > 1) {
        const int out = r.Get<int>(terms[i], "output", at);
        if (out < 0 || out >= m.orders.outputs) {
          throw InputError(where + ": " + at + ".output = " + std::to_string(out) + ", expected 0.." +
                           std::to_string(m.orders.outputs - 1));
        }
        if (m.terms_per_output.empty()) m.terms_per_output.assign(m.orders.outputs, 0);
        for (int later = out + 1; later < m.orders.outputs; ++later) {
          if (m.terms_per_output[later] > 0) throw InputError(where + ": " + at + ": the terms must be grouped by output, in output order");
        }
        ++m.terms_per_output[out];
      }
    }
    m.sample_time = ts;
    id::ValidateNarxModel(m, where);
    e.model = m;
  } else {
    throw InputError(where + ": type \"" + type + "\", expected \"oe\", \"hw\", \"wh\", \"narx\" or \"nlss\"");
  }
  // The channels of a multi-channel (nlss or narx) model, in the order its matrices use them.
  for (auto [key, list] : {std::pair{"inputs", &e.inputs}, std::pair{"outputs", &e.outputs}}) {
    if (!j.contains(key)) continue;
    for (const nlohmann::json& ch : j[key]) list->push_back({r.Get<std::string>(ch, "name", key), r.Get<std::string>(ch, "unit", key)});
  }
  // The job's signals are checked against these units, which must therefore be SI strings.
  std::vector<const ModelChannel*> channels = {&e.input, &e.output};
  for (const ModelChannel& c : e.inputs) channels.push_back(&c);
  for (const ModelChannel& c : e.outputs) channels.push_back(&c);
  for (const ModelChannel* c : channels) {
    if (!units::IsSiUnitString(c->unit)) {
      throw InputError(where + ": channel '" + c->name + "' has the unit '" + Excerpt(c->unit) +
                       "', not an SI unit derrick knows (m/s, N.m, rad/s, V, 1, ...)");
    }
  }
  return e;
}

std::vector<double> SimulateIdentified(const IdentifiedModel& model, const std::vector<double>& u,
                                       const std::vector<double>& initial_state) {
  if (const auto* oe = std::get_if<id::OeModel>(&model)) return id::SimulateModel(*oe, u, initial_state);
  if (const auto* hw = std::get_if<id::HammersteinWienerModel>(&model)) return id::Simulate(*hw, u, initial_state);
  if (const auto* narx = std::get_if<id::NarxModel>(&model)) {
    if (narx->orders.inputs != 1 || narx->orders.outputs != 1) {
      throw InputError("this NARX model has " + std::to_string(narx->orders.inputs) + " inputs and " +
                       std::to_string(narx->orders.outputs) + " outputs; a single-signal simulation needs one of each");
    }
    return id::Simulate(*narx, u, initial_state);
  }
  if (const auto* nlss = std::get_if<id::NonlinearStateSpaceModel>(&model)) {
    if (nlss->inputs != 1 || nlss->outputs != 1) {
      throw InputError("this state-space model has " + std::to_string(nlss->inputs) + " inputs and " +
                       std::to_string(nlss->outputs) + " outputs; a single-signal simulation needs one of each");
    }
    return id::Simulate(*nlss, id::MimoRecord{{u}, {}}, initial_state)[0];  // NaN after a divergence
  }
  return id::Simulate(std::get<id::WienerHammersteinModel>(model), u, initial_state);
}

std::vector<std::vector<double>> SimulateIdentifiedChannels(const IdentifiedModel& model,
                                                            const std::vector<std::vector<double>>& u) {
  int inputs = 1;
  if (const auto* narx = std::get_if<id::NarxModel>(&model)) inputs = narx->orders.inputs;
  if (const auto* nlss = std::get_if<id::NonlinearStateSpaceModel>(&model)) inputs = nlss->inputs;
  if (static_cast<int>(u.size()) != inputs) {
    throw InputError("the model has " + std::to_string(inputs) + " inputs, " + std::to_string(u.size()) + " signals were given");
  }
  if (const auto* narx = std::get_if<id::NarxModel>(&model)) return id::Simulate(*narx, id::MimoRecord{u, {}});
  if (const auto* nlss = std::get_if<id::NonlinearStateSpaceModel>(&model)) return id::Simulate(*nlss, id::MimoRecord{u, {}});
  return {SimulateIdentified(model, u[0])};
}

double SampleTimeOf(const IdentifiedModel& model) {
  return std::visit([](const auto& m) { return m.sample_time; }, model);
}

ContinuousTransferFunction ReadSpeedModel(const std::filesystem::path& path, const std::string& name, bool rotational,
                                          bool design_only) {
  const IdentifiedModelEntry entry = ReadIdentifiedModel(path, name);  // validates the entry as a whole
  const std::string where = path.string() + ", model '" + name + "'";
  if (!std::holds_alternative<id::OeModel>(entry.model)) {
    throw InputError(where + ": a controller is closed around a linear (OE) model; this one is nonlinear (HW, WH or NARX)");
  }
  if (std::get<id::OeModel>(entry.model).input_offset != 0.0) {
    throw InputError(where + ": the model has an input offset (an integrating plant's operating point, from known_poles); "
                     "the loop's plant takes a model in deviations without one");
  }
  if (entry.input.unit != "N.m" || entry.output.unit != (rotational ? "rad/s" : "m/s")) {
    throw InputError(where + (rotational ? ": the rotational loop needs a model from a top-drive torque (N.m) to the rotary speed (rad/s)"
                                         : ": the vertical loop needs a model from a drawworks torque (N.m) to the hook speed (m/s)") +
                     "; this one maps " + entry.input.name + " [" + entry.input.unit + "] to " + entry.output.name + " [" +
                     entry.output.unit + "]");
  }
  const nlohmann::json j = FindModelJson(path, name);
  const JsonFieldReader r(where);
  if (!j.contains("continuous")) {
    r.Fail("has no continuous form (identify it with [identify] continuous = \"zoh\" or \"tustin\")");
  }
  const nlohmann::json& c = j["continuous"];
  if (c.contains("error")) r.Fail("identify could not convert it to continuous time: " + c.value("error", std::string()));
  ContinuousTransferFunction tf;
  tf.numerator = r.Get<std::vector<double>>(c, "numerator", "continuous");
  tf.denominator = r.Get<std::vector<double>>(c, "denominator", "continuous");
  tf.method = c.value("method", std::string());
  if (c.contains("offset") && r.Get<double>(c, "offset", "continuous") != 0.0) {
    r.Fail("has an output offset; the loop's model is in deviations from the operating point (fit it with offset = false)");
  }
  if (!design_only && c.contains("dead_time_s") && r.Get<double>(c, "dead_time_s", "continuous") != 0.0) {
    r.Fail("continuous.dead_time_s = " + FormatNumber(r.Get<double>(c, "dead_time_s", "continuous"), 6) +
           " s: the loop's model takes no dead time (identify writes one for nk > 1)");
  }
  tf.input = entry.input;
  tf.output = entry.output;
  // The simulated loop's plant takes it (strictly proper, finite); a design plant need not be.
  if (!design_only) model::LinearSpeedPlant<double>(tf.numerator, tf.denominator, where);
  return tf;
}

}  // namespace derrick::app
