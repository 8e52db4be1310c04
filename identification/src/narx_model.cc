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
  auto in = [&](const char* name, int v, int lo, int hi) {
    if (v < lo || v > hi) {
      throw InputError(where + ": " + name + " = " + std::to_string(v) + ", expected " + std::to_string(lo) + ".." +
                       std::to_string(hi));
    }
  };
  in("ny", o.ny, 0, kMaxLag);
  in("nu", o.nu, 1, kMaxLag);
  in("nk", o.nk, 0, kMaxLag);
}

std::string ToString(const NarxTerm& term, const NarxOrders& o) {
  if (term.empty()) return "1";
  std::string s;
  for (size_t i = 0; i < term.size();) {
    size_t j = i;
    while (j < term.size() && term[j] == term[i]) ++j;
    const int k = term[i];
    // Appended piece by piece (GCC 12 warns falsely on "literal" + std::string temporaries).
    const int lag = k < o.ny ? k + 1 : o.nk + k - o.ny;
    if (!s.empty()) s += '*';
    s += k < o.ny ? 'y' : 'u';
    s += lag == 0 ? std::string("(t)") : std::string("(t-").append(std::to_string(lag)).append(")");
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

std::vector<NarxTerm> CandidateTerms(const NarxOrders& orders, int degree) {
  return PolynomialTerms(orders.num_regressors(), 0, degree);
}

void ValidateNarxModel(const NarxModel& m, const std::string& where) {
  ValidateNarxOrders(m.orders, where);
  if (m.terms.empty()) throw InputError(where + ": a NARX model needs at least one term");
  if (m.theta.size() != m.terms.size()) {
    throw InputError(where + ": " + std::to_string(m.theta.size()) + " coefficients for " + std::to_string(m.terms.size()) +
                     " terms");
  }
  for (size_t i = 0; i < m.terms.size(); ++i) {
    const NarxTerm& t = m.terms[i];
    const std::string at = where + ", term " + std::to_string(i);
    if (static_cast<int>(t.size()) > kMaxDegree) throw InputError(at + ": degree above " + std::to_string(kMaxDegree));
    for (size_t k = 0; k < t.size(); ++k) {
      if (t[k] < 0 || t[k] >= m.orders.num_regressors()) {
        throw InputError(at + ": regressor " + std::to_string(t[k]) + ", expected 0.." +
                         std::to_string(m.orders.num_regressors() - 1) + " (ny + nu regressors)");
      }
      if (k > 0 && t[k] < t[k - 1]) throw InputError(at + ": regressor indices must be sorted");
    }
    if (!std::isfinite(m.theta[i])) throw InputError(at + ": coefficient is not finite");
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
  DERRICK_CHECK(state.empty() || static_cast<int>(state.size()) == InitialStateSize(m),
                std::to_string(state.size()) + " initial-state values for a NARX model of " +
                    std::to_string(InitialStateSize(m)));
  std::vector<double> y(u.size());
  SimulateNarx(m, m.theta.data(), u.data(), static_cast<int>(u.size()), y.data(), 0, state.empty() ? nullptr : state.data());
  return y;
}

std::vector<double> PredictOneStep(const NarxModel& m, const std::vector<double>& u, const std::vector<double>& y) {
  DERRICK_CHECK(u.size() == y.size(), "u and y of different lengths");
  std::vector<double> out(u.size(), std::numeric_limits<double>::quiet_NaN());
  double phi[32];
  for (int t = m.orders.max_lag(); t < static_cast<int>(u.size()); ++t) {
    FillRegressors(m.orders, [&](int s) { return y[s]; }, u.data(), t, phi);
    out[t] = EvaluateTerms(m.terms, m.theta.data(), phi);
  }
  return out;
}

}  // namespace derrick::identification
