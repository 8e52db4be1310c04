#include "derrick/identification/narx_model.h"

#include <cmath>
#include <limits>

#include "derrick/check.h"
#include "derrick/input_error.h"

namespace derrick::identification {
namespace {

constexpr int kMaxLag = 16;
constexpr int kMaxDegree = 8;

// Every sorted multiset of `degree` indices in [first, regressors): the monomials of one degree.
void Monomials(int regressors, int degree, int first, NarxTerm& current, std::vector<NarxTerm>& out) {
  if (degree == 0) {
    out.push_back(current);
    return;
  }
  for (int k = first; k < regressors; ++k) {
    current.push_back(k);
    Monomials(regressors, degree - 1, k, current, out);
    current.pop_back();
  }
}

}  // namespace

void ValidateNarxOrders(const NarxOrders& o, const std::string& where) {
  auto in = [&](const std::string& name, int v, int lo, int hi) {
    if (v < lo || v > hi) {
      throw InputError(where + ": " + name + " = " + std::to_string(v) + ", expected " + std::to_string(lo) + ".." +
                       std::to_string(hi));
    }
  };
  in("ny", o.ny, 0, kMaxLag);
  in("nu", o.nu, 1, kMaxLag);
  in("nk", o.nk, 0, kMaxLag);
  in("outputs", o.outputs, 1, kMaxNarxChannels);
  in("inputs", o.inputs, 1, kMaxNarxChannels);
  // MATLAB's shapes: na is outputs x outputs, nb and nk outputs x inputs.
  auto matrix = [&](const char* name, const std::vector<std::vector<int>>& m, int columns, const char* of) {
    if (m.empty()) return;
    const std::string shape = std::to_string(o.outputs) + " x " + std::to_string(columns) + " (outputs x " + of + ")";
    if (static_cast<int>(m.size()) != o.outputs) {
      throw InputError(where + ": " + name + " has " + std::to_string(m.size()) + " rows, expected " + shape);
    }
    for (size_t j = 0; j < m.size(); ++j) {
      if (static_cast<int>(m[j].size()) != columns) {
        throw InputError(where + ": " + name + " row " + std::to_string(j + 1) + " has " + std::to_string(m[j].size()) +
                         " entries, expected " + shape);
      }
      for (size_t c = 0; c < m[j].size(); ++c) {
        in(std::string(name) + "[" + std::to_string(j + 1) + "][" + std::to_string(c + 1) + "]", m[j][c], 0, kMaxLag);
      }
    }
  };
  matrix("na", o.output_lags, o.outputs, "outputs");
  matrix("nb", o.input_lags, o.inputs, "inputs");
  matrix("nk", o.input_delays, o.inputs, "inputs");
  for (int j = 0; j < o.outputs; ++j) {
    const int n = o.num_regressors(j);
    if (n < 1 || n > kMaxNarxRegressors) {
      throw InputError(where + ": output " + std::to_string(j + 1) + "'s equation has " + std::to_string(n) +
                       " regressors, expected 1.." + std::to_string(kMaxNarxRegressors) + " (the sum of its row of na and nb)");
    }
  }
}

std::string ToString(const NarxTerm& term, const NarxOrders& o, int output) {
  if (term.empty()) return "1";
  const bool single = o.outputs == 1 && o.inputs == 1;
  // Regressor k of the equation as (signal, channel, lag), in FillRegressors's order.
  std::vector<std::string> names;
  for (int c = 0; c < o.outputs; ++c) {
    std::string y(1, 'y');
    if (!single) y += std::to_string(c + 1);
    for (int l = 1; l <= o.OutputLag(output, c); ++l) names.push_back(std::string(y).append("(t-").append(std::to_string(l)).append(")"));
  }
  for (int i = 0; i < o.inputs; ++i) {
    std::string u(1, 'u');
    if (!single) u += std::to_string(i + 1);
    for (int l = 0; l < o.InputLag(output, i); ++l) {
      const int lag = o.InputDelay(output, i) + l;
      names.push_back(lag == 0 ? std::string(u).append("(t)") : std::string(u).append("(t-").append(std::to_string(lag)).append(")"));
    }
  }
  std::string s;
  for (size_t i = 0; i < term.size();) {
    size_t j = i;
    while (j < term.size() && term[j] == term[i]) ++j;
    // Appended piece by piece (GCC 12 warns falsely on "literal" + std::string temporaries).
    if (!s.empty()) s += '*';
    s += term[i] >= 0 && term[i] < static_cast<int>(names.size()) ? names[term[i]] : std::string("?");
    if (j - i > 1) s.append("^").append(std::to_string(j - i));
    i = j;
  }
  return s;
}

std::vector<NarxTerm> PolynomialTerms(int variables, int lowest_degree, int highest_degree) {
  std::vector<NarxTerm> out;
  NarxTerm current;
  for (int d = lowest_degree; d <= highest_degree; ++d) Monomials(variables, d, 0, current, out);
  return out;
}

std::vector<NarxTerm> CandidateTerms(const NarxOrders& orders, int degree, int output) {
  return PolynomialTerms(orders.num_regressors(output), 0, degree);
}

void ValidateNarxModel(const NarxModel& m, const std::string& where) {
  ValidateNarxOrders(m.orders, where);
  if (m.terms.empty()) throw InputError(where + ": a NARX model needs at least one term");
  if (m.theta.size() != m.terms.size()) {
    throw InputError(where + ": " + std::to_string(m.theta.size()) + " coefficients for " + std::to_string(m.terms.size()) +
                     " terms");
  }
  const int outputs = m.orders.outputs;
  if (m.terms_per_output.empty() ? outputs != 1 : static_cast<int>(m.terms_per_output.size()) != outputs) {
    throw InputError(where + ": " + std::to_string(m.terms_per_output.size()) + " term counts for " + std::to_string(outputs) +
                     " outputs (one count per output's equation)");
  }
  int total = 0;
  for (int j = 0; j < outputs; ++j) {
    if (m.TermCount(j) < 1) throw InputError(where + ": output " + std::to_string(j + 1) + "'s equation has no term");
    total += m.TermCount(j);
  }
  if (total != static_cast<int>(m.terms.size())) {
    throw InputError(where + ": the term counts add up to " + std::to_string(total) + ", the model has " +
                     std::to_string(m.terms.size()) + " terms");
  }
  for (int j = 0, i = 0; j < outputs; ++j) {
    const int regressors = m.orders.num_regressors(j);
    for (int k = 0; k < m.TermCount(j); ++k, ++i) {
      const NarxTerm& t = m.terms[i];
      const std::string at = where + ", term " + std::to_string(i);
      if (static_cast<int>(t.size()) > kMaxDegree) throw InputError(at + ": degree above " + std::to_string(kMaxDegree));
      for (size_t r = 0; r < t.size(); ++r) {
        if (t[r] < 0 || t[r] >= regressors) {
          throw InputError(at + ": regressor " + std::to_string(t[r]) + ", expected 0.." + std::to_string(regressors - 1) +
                           (outputs == 1 ? std::string(" (ny + nu regressors)")
                                         : " (the regressors of output " + std::to_string(j + 1) + "'s equation)"));
        }
        if (r > 0 && t[r] < t[r - 1]) throw InputError(at + ": regressor indices must be sorted");
      }
      if (!std::isfinite(m.theta[i])) throw InputError(at + ": coefficient is not finite");
    }
  }
  if (!(m.sample_time > 0.0) || !std::isfinite(m.sample_time)) throw InputError(where + ": sample_time must be > 0");
}

int NumParameters(const NarxModel& m) { return static_cast<int>(m.terms.size()); }

std::vector<double> PackParameters(const NarxModel& m) { return m.theta; }

void UnpackParameters(const std::vector<double>& theta, NarxModel& m) {
  DERRICK_CHECK(theta.size() == m.terms.size(),
                std::to_string(theta.size()) + " coefficients for a NARX model of " + std::to_string(m.terms.size()) + " terms");
  m.theta = theta;
}

std::vector<double> Simulate(const NarxModel& m, const std::vector<double>& u, const std::vector<double>& state) {
  DERRICK_CHECK(m.orders.inputs == 1, "a single input record for a NARX model of " + std::to_string(m.orders.inputs) + " inputs");
  DERRICK_CHECK(state.empty() || static_cast<int>(state.size()) == InitialStateSize(m),
                std::to_string(state.size()) + " initial-state values for a NARX model of " +
                    std::to_string(InitialStateSize(m)));
  const int n = static_cast<int>(u.size()), outputs = m.orders.outputs;
  std::vector<double> all(static_cast<size_t>(n) * outputs);
  SimulateNarx(m, m.theta.data(), u.data(), n, all.data(), 0, state.empty() ? nullptr : state.data());
  if (outputs == 1) return all;
  std::vector<double> y(u.size());
  for (int t = 0; t < n; ++t) y[t] = all[static_cast<size_t>(t) * outputs];
  return y;
}

std::vector<std::vector<double>> Simulate(const NarxModel& m, const MimoRecord& r, const std::vector<double>& state) {
  DERRICK_CHECK(static_cast<int>(r.u.size()) == m.orders.inputs,
                std::to_string(r.u.size()) + " input records for a NARX model of " + std::to_string(m.orders.inputs) + " inputs");
  DERRICK_CHECK(state.empty() || static_cast<int>(state.size()) == InitialStateSize(m),
                std::to_string(state.size()) + " initial-state values for a NARX model of " +
                    std::to_string(InitialStateSize(m)));
  const int n = r.samples(), outputs = m.orders.outputs;
  std::vector<const double*> u;
  for (const std::vector<double>& c : r.u) u.push_back(c.data());
  std::vector<double> all(static_cast<size_t>(n) * outputs);
  SimulateNarx(m, m.theta.data(), u.data(), n, all.data(), 0, state.empty() ? nullptr : state.data());
  std::vector<std::vector<double>> y(outputs, std::vector<double>(n));
  for (int t = 0; t < n; ++t) {
    for (int j = 0; j < outputs; ++j) y[j][t] = all[static_cast<size_t>(t) * outputs + j];
  }
  return y;
}

std::vector<std::vector<double>> PredictOneStep(const NarxModel& m, const MimoRecord& r) {
  DERRICK_CHECK(static_cast<int>(r.u.size()) == m.orders.inputs && static_cast<int>(r.y.size()) == m.orders.outputs,
                "a record whose channels do not fit the NARX model");
  const int n = r.samples();
  std::vector<std::vector<double>> out(m.orders.outputs, std::vector<double>(n, std::numeric_limits<double>::quiet_NaN()));
  double phi[kMaxNarxRegressors];
  const auto y_of = [&](int c, int s) { return r.y[c][s]; };
  const auto u_of = [&](int i, int s) { return r.u[i][s]; };
  for (int j = 0, first = 0; j < m.orders.outputs; first += m.TermCount(j), ++j) {
    for (int t = m.orders.max_lag(); t < n; ++t) {
      FillRegressors(m.orders, j, y_of, u_of, t, phi);
      out[j][t] = EvaluateTerms(m.terms.data() + first, m.TermCount(j), m.theta.data() + first, phi);
    }
  }
  return out;
}

std::vector<double> PredictOneStep(const NarxModel& m, const std::vector<double>& u, const std::vector<double>& y) {
  DERRICK_CHECK(u.size() == y.size(), "u and y of different lengths");
  return PredictOneStep(m, MimoRecord{{u}, {y}})[0];
}

}  // namespace derrick::identification
