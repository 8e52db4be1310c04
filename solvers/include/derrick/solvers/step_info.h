#pragma once

#include <functional>

#include <cmath>
#include <string>
#include <vector>

namespace derrick::solvers {

/// Step-response characteristics in the manner of MATLAB's stepinfo, as the thesis's requirements
/// state them (5.2, 10.4.3 and Table 10.2: rise time, settling time, overshoot).
///
/// The response y is read as a deviation from its pre-step operating point: the step goes from 0
/// to `target` at `step_time`. Only samples with t ≥ step_time are measured. Let v = y/target, the
/// progress towards the target in the step's direction (this mirrors a negative step onto a
/// positive one). Crossing times are interpolated linearly between samples. Then:
///
/// - rise_time: t₉₀ − t₁₀, where t₁₀ is the first time v reaches 0.1 and t₉₀ the first time at or
///   after t₁₀ that v reaches 0.9 (if the first measured sample is already past a level, that
///   sample's time counts). +inf when v never reaches 0.9 within the record;
/// - settling_time: the last time |y − target| > band·|target|, measured from step_time; 0 if the
///   response is inside the band from step_time on, and +inf if it is still outside the band at
///   the last sample (it has not settled within the record, so the last exit is unknown);
/// - overshoot: max(0, max v − 1), a fraction of |target| (0.163 for 16.3 %);
/// - peak: the y at which v is largest (the extreme excursion in the step's direction);
/// - final_value: the mean of the samples y_k with t_k ≥ t_end − 0.05·(t_end − t_0), the last 5 %
///   of the record's duration (a plain mean of the samples, at least the last one);
/// - steady_state_error: |final_value − target|/|target|, a fraction.
///
/// Make the record long enough for the response to settle; otherwise final_value is not the
/// steady state and settling_time is +inf.
struct StepInfo {
  double rise_time = INFINITY;      ///< s
  double settling_time = INFINITY;  ///< s, after the step time
  double overshoot = 0.0;           ///< fraction of |target|
  double steady_state_error = 0.0;  ///< fraction of |target|
  double peak = 0.0;                ///< units of y
  double final_value = 0.0;         ///< units of y
};

/// Computes StepInfo of the samples (t_k, y_k). Throws InputError when t and y differ in length,
/// there are fewer than 3 samples or fewer than 2 at or after step_time, t is not strictly
/// increasing, target is 0, band is not in (0, 1), or any value is not finite.
StepInfo ComputeStepInfo(const std::vector<double>& t, const std::vector<double>& y, double target,
                         double step_time = 0.0, double band = 0.02);

/// Upper bounds on the characteristics; +inf means "no requirement". The thesis's vertical-motion
/// requirement (5.2) is {rise_time = 0.3, settling_time = 1.0, overshoot = 0.01}; the rotational
/// one {0.2, 0.6, 0.01}; the prototype's (Table 10.2) {0.15, 0.3, 0.01}. `band` is the settling
/// band (2 % as in stepinfo), passed to ComputeStepInfo.
struct StepRequirements {
  double rise_time = INFINITY;           ///< s, > 0
  double settling_time = INFINITY;       ///< s, > 0
  double overshoot = INFINITY;           ///< fraction, > 0
  double steady_state_error = INFINITY;  ///< fraction, > 0
  double band = 0.02;                    ///< in (0, 1)
};

/// Throws InputError, prefixed by `where`, when a bound is not > 0 (NaN included), the band is not
/// in (0, 1), the overshoot or steady-state error bound is a whole step or more (a percentage read
/// as a fraction). A settling bound below the rise bound is accepted: both are upper bounds, and a
/// response that settles into a band under 10 % has risen by then. A bound
/// of exactly 0 is refused because no sampled response meets it robustly, and because the tuners
/// normalise each requirement by its bound.
void ValidateStepRequirements(const StepRequirements& requirements, const std::string& where);
/// The same checks; the first broken one calls fail(field, expectation), which must not return.
/// The fields are named as a job's [requirements] keys: rise_time, settling_time, overshoot,
/// steady_state_error, settling_band.
void ValidateStepRequirements(const StepRequirements& requirements,
                              const std::function<void(const char* field, const std::string& expectation)>& fail);

/// One requirement compared with its bound: met when value ≤ bound.
struct RequirementCheck {
  std::string name;  ///< "rise_time_s", "settling_time_s", "overshoot_fraction", "steady_state_error_fraction"
  double value = 0.0;
  double bound = 0.0;
  bool met = false;
};

/// The checks of the finite bounds, in the order rise time, settling time, overshoot, steady-state
/// error (an infinite bound gives no check). Throws InputError for invalid requirements
/// (ValidateStepRequirements). An infinite value (a response that never rises or never settles)
/// does not meet its bound.
std::vector<RequirementCheck> CheckRequirements(const StepInfo& info, const StepRequirements& requirements);

}  // namespace derrick::solvers
