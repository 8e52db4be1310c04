#include "derrick/solvers/step_info.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "derrick/input_error.h"

namespace derrick::solvers {
namespace {

// The time at which the straight line through (t0, v0) and (t1, v1) reaches `level`; v0 and v1 lie
// on either side of it (or v1 on it).
double Crossing(double t0, double v0, double t1, double v1, double level) {
  if (v1 == v0) return t1;
  return t0 + (level - v0) / (v1 - v0) * (t1 - t0);
}

void Validate(const std::vector<double>& t, const std::vector<double>& y, double target, double step_time,
              double band) {
  const std::string where = "step response: ";
  if (t.size() != y.size()) {
    std::ostringstream os;
    os << where << t.size() << " times but " << y.size() << " values";
    throw InputError(os.str());
  }
  if (t.size() < 3) throw InputError(where + "at least 3 samples are needed");
  if (!std::isfinite(target) || target == 0.0) throw InputError(where + "the target must be finite and non-zero");
  if (!std::isfinite(step_time)) throw InputError(where + "the step time must be finite");
  if (!(band > 0.0 && band < 1.0)) throw InputError(where + "the settling band must lie in (0, 1)");
  int after_step = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(y[k])) {
      std::ostringstream os;
      os << where << "sample " << k << " is not finite (t = " << t[k] << ", y = " << y[k] << ")";
      throw InputError(os.str());
    }
    if (k > 0 && !(t[k] > t[k - 1])) {
      std::ostringstream os;
      os << where << "time is not strictly increasing at sample " << k;
      throw InputError(os.str());
    }
    if (t[k] >= step_time) ++after_step;
  }
  if (after_step < 2) throw InputError(where + "at least 2 samples at or after the step time are needed");
}

}  // namespace

StepInfo ComputeStepInfo(const std::vector<double>& t, const std::vector<double>& y, double target, double step_time,
                         double band) {
  Validate(t, y, target, step_time, band);
  const size_t n = t.size();
  size_t first = 0;
  while (t[first] < step_time) ++first;
  auto v = [&](size_t k) { return y[k] / target; };

  StepInfo info;
  // Rise: the first sample at or above each level, interpolated back to the sample before it
  // unless that one precedes the step (then the response was already past the level at the step).
  double t10 = NAN;
  size_t k = first;
  for (; k < n; ++k) {
    if (v(k) >= 0.1) {
      t10 = k == first ? t[k] : Crossing(t[k - 1], v(k - 1), t[k], v(k), 0.1);
      break;
    }
  }
  for (; k < n; ++k) {
    if (v(k) >= 0.9) {
      const double t90 = k == first ? t[k] : std::max(t10, Crossing(t[k - 1], v(k - 1), t[k], v(k), 0.9));
      info.rise_time = t90 - t10;
      break;
    }
  }

  // Settling: the last sample outside the band, then the crossing into it on the side it left from.
  const double tolerance = band * std::abs(target);
  size_t last_outside = n;
  for (size_t j = n; j-- > first;) {
    if (std::abs(y[j] - target) > tolerance) {
      last_outside = j;
      break;
    }
  }
  if (last_outside == n) {
    info.settling_time = 0.0;
  } else if (last_outside == n - 1) {
    info.settling_time = INFINITY;
  } else {
    const size_t j = last_outside;
    const double level = target + (y[j] > target ? tolerance : -tolerance);
    info.settling_time = Crossing(t[j], y[j], t[j + 1], y[j + 1], level) - step_time;
  }

  size_t peak = first;
  for (size_t j = first; j < n; ++j) {
    if (v(j) > v(peak)) peak = j;
  }
  info.peak = y[peak];
  info.overshoot = std::max(0.0, v(peak) - 1.0);

  const double tail_start = t[n - 1] - 0.05 * (t[n - 1] - t[0]);
  double sum = 0.0;
  int count = 0;
  for (size_t j = n; j-- > 0 && t[j] >= tail_start;) {
    sum += y[j];
    ++count;
  }
  info.final_value = sum / count;
  info.steady_state_error = std::abs(info.final_value - target) / std::abs(target);
  return info;
}

void ValidateStepRequirements(const StepRequirements& r, const std::string& where) {
  ValidateStepRequirements(r, [&](const char* field, const std::string& expectation) {
    throw InputError(where + ": " + field + " " + expectation);
  });
}

void ValidateStepRequirements(const StepRequirements& r,
                              const std::function<void(const char* field, const std::string& expectation)>& fail) {
  const struct {
    const char* name;
    double bound;
  } bounds[] = {{"rise_time", r.rise_time},
                {"settling_time", r.settling_time},
                {"overshoot", r.overshoot},
                {"steady_state_error", r.steady_state_error}};
  for (const auto& b : bounds) {
    if (!(b.bound > 0.0)) {
      std::ostringstream os;
      os << "must be > 0 (leave it out, or +inf, for no bound), got " << b.bound;
      fail(b.name, os.str());
    }
  }
  if (!(r.band > 0.0 && r.band < 1.0)) {
    std::ostringstream os;
    os << "must lie in (0, 1), a fraction of the step, got " << r.band;
    fail("settling_band", os.str());
  }
  // Fractions of the step: a whole step or more is a percentage read as a fraction (5 for 5 %).
  for (const auto& [name, bound] : {std::pair{"overshoot", r.overshoot}, std::pair{"steady_state_error", r.steady_state_error}}) {
    if (std::isfinite(bound) && bound >= 1.0) {
      std::ostringstream os;
      os << "is a fraction of the step: expected a value below 1 (0.1 = 10 %), got " << bound;
      fail(name, os.str());
    }
  }
  // No rule between the rise and the settling bound: both are upper bounds, so a fast enough
  // response meets any pair (a settling bound below the rise bound makes the rise bound redundant).
}

std::vector<RequirementCheck> CheckRequirements(const StepInfo& info, const StepRequirements& r) {
  ValidateStepRequirements(r, "step requirements");
  std::vector<RequirementCheck> checks;
  auto add = [&](const char* name, double value, double bound) {
    if (std::isfinite(bound)) checks.push_back({name, value, bound, value <= bound});
  };
  add("rise_time_s", info.rise_time, r.rise_time);
  add("settling_time_s", info.settling_time, r.settling_time);
  add("overshoot_fraction", info.overshoot, r.overshoot);
  add("steady_state_error_fraction", info.steady_state_error, r.steady_state_error);
  return checks;
}

}  // namespace derrick::solvers
