#include "observers/observer_spec.h"

#include <set>

#include "derrick/estimators/moving_horizon_estimator.h"
#include "support/number_format.h"

namespace derrick::app {

ObserverSpec ReadObserverSpec(const JobTable& root) {
  const JobTable t = root.Table("observers");
  ObserverSpec s;
  s.methods = t.Has("methods") ? t.Strings("methods") : std::vector<std::string>{"thesis", "placement", "kalman", "joint_ekf"};
  const std::string known = "\"thesis\", \"placement\", \"kalman\", \"joint_ekf\" or \"mhe\"";
  if (s.methods.empty()) t.Fail("methods", "give at least one of " + known);
  std::set<std::string> seen;
  for (const std::string& m : s.methods) {
    if (m != "thesis" && m != "placement" && m != "kalman" && m != "joint_ekf" && m != "mhe") {
      t.Fail("methods", "unknown method '" + m + "': expected " + known);
    }
    if (!seen.insert(m).second) t.Fail("methods", "'" + m + "' is given twice: each method runs once");
  }
  s.omega1 = t.Positive("omega1", s.omega1);
  s.omega2 = t.Positive("omega2", s.omega2);
  s.placement_shift = t.Positive("placement_shift", s.placement_shift);
  // The filters square and invert variances (P·Hᵀ·(H·P·Hᵀ + R)⁻¹): beyond 1e±100 that overflows,
  // and the estimates turned to NaN a few samples in (stiffness_noise = 1e300).
  auto variance = [&](const char* key, double fallback, bool zero_allowed) {
    const double v = t.Positive(key, fallback, zero_allowed);
    if (v > 1e100 || (v != 0.0 && v < 1e-100)) {
      t.Fail(key, FormatNumber(v, 6) + " is outside 1e-100 ... 1e100: the filters square and invert it");
    }
    return v;
  };
  s.noise.torque_variance = variance("torque_noise", s.noise.torque_variance, false);
  s.noise.angle_variance = variance("angle_noise", s.noise.angle_variance, true);
  s.noise.stiffness_variance = variance("stiffness_noise", s.noise.stiffness_variance, false);
  s.noise.angle_measurement = variance("angle_measurement_noise", s.noise.angle_measurement, false);
  s.noise.speed_measurement = variance("speed_measurement_noise", s.noise.speed_measurement, false);
  s.noise.wob_measurement = variance("wob_measurement_noise", s.noise.wob_measurement, false);
  s.gamma = t.Positive("gamma", s.gamma);
  s.initial_rock_stiffness = t.Positive("initial_rock_stiffness", s.initial_rock_stiffness, true);  // Pa, >= 0
  // Within the MHE's bound on the stiffness (and far above any rock's 1e9 Pa); beyond it the
  // estimator's own check was blamed on [observers.methods] with the noise keys listed.
  if (s.initial_rock_stiffness > estimators::MovingHorizonOptions{}.max_rock_stiffness) {
    t.Fail("initial_rock_stiffness", "is " + FormatNumber(s.initial_rock_stiffness, 6) + " Pa; expected at most " +
                                         FormatNumber(estimators::MovingHorizonOptions{}.max_rock_stiffness, 6) + " Pa (hard rock: below 1e9 Pa)");
  }
  s.initial_stiffness_variance = variance("initial_stiffness_variance", s.initial_stiffness_variance, false);
  s.ekf_max_order = t.Int("ekf_max_order", s.ekf_max_order);
  if (s.ekf_max_order < 4) t.Fail("ekf_max_order", "must be >= 4");
  s.mhe_max_order = t.Int("mhe_max_order", s.mhe_max_order);
  if (s.mhe_max_order < 4) t.Fail("mhe_max_order", "must be >= 4 (the smallest observer order)");
  s.mhe_window = t.Int("mhe_window", s.mhe_window);
  // Above a few hundred samples one solve costs seconds: a window that long is a typo, not a design.
  if (s.mhe_window < 1 || s.mhe_window > 1000) t.Fail("mhe_window", "must be 1 ... 1000 samples");
  s.mhe_arrival_prior = t.Choice("mhe_arrival_prior", {"filtered", "smoothed"}, "filtered") == "smoothed"
                            ? estimators::ArrivalPrior::kSmoothed
                            : estimators::ArrivalPrior::kFiltered;
  s.bit_model = t.Choice("bit_model", {"cutting", "plant"}, "cutting") == "plant" ? estimators::DragBitLaw::Form::kPlantSlip
                                                                             : estimators::DragBitLaw::Form::kCutting;
  return s;
}

std::string ObserverSpecHelp() {
  return "[observers]\n"
         "  methods = [\"thesis\", \"placement\", \"kalman\", \"joint_ekf\"]   (7.10) as printed; poles at the string's\n"
         "    modes shifted left; steady-state Kalman; joint EKF on [state, rock stiffness] (beyond the thesis);\n"
         "    also \"mhe\" (not in the default list: it is the dearest): moving-horizon estimation of [state, rock\n"
         "    stiffness] with the EKF's model and noise, solved each sample by the least-squares engine\n"
         "  omega1 = 2.3, omega2 = 1 (rad/s, (7.10)); placement_shift = 2 (1/s)\n"
         "  torque_noise = 1e6 ((N.m)^2/s), angle_noise = 1e-8, angle_measurement_noise = 1e-6 (rad^2),\n"
         "  speed_measurement_noise = 1e-4 ((rad/s)^2), wob_measurement_noise = 1e6 (N^2), stiffness_noise = 1e2 (Pa^2/s)\n"
         "  gamma = 5e7 ((7.13)), initial_rock_stiffness = 0 (Pa), initial_stiffness_variance = 1e4 (Pa^2),\n"
         "  ekf_max_order = 30 (the joint EKF is skipped above this order)\n"
         "  mhe_max_order = 8 (the MHE is skipped above this order), mhe_window = 10 (samples in its window, 1 ... 1000),\n"
         "  mhe_arrival_prior = \"filtered\" (the arrival cost an EKF one window behind) or \"smoothed\" (centred on the\n"
         "    previous solution; estimators/include/derrick/estimators/moving_horizon_estimator.h)\n"
         "  bit_model = \"cutting\" (the joint EKF's and the MHE's bit: the cutting terms (3.25) alone, as (7.12)-(7.15))\n"
         "    or \"plant\" (the simulated plant's bit in its slip phase: its W with the wear-flat term where its\n"
         "    bit_force_model has it, the viscous cb.wb and dry friction Rb.W.mu_b(wb) (3.56)-(3.61), and the\n"
         "    cutting torque where cutting_torque = true; not with absorber = true;\n"
         "    estimators/include/derrick/estimators/drag_bit_law.h)\n";
}

}  // namespace derrick::app
