#pragma once

#include <string>
#include <vector>

#include "derrick/estimators/joint_bit_estimator.h"
#include "derrick/estimators/moving_horizon_estimator.h"
#include "job/job_table.h"

namespace derrick::app {

/// The [observers] table of `derrick observers JOB.toml` (the rest of the job is a simulate job of
/// the torsional plant, whose [plant] sections list sets the observer orders 2·sections).
struct ObserverSpec {
  std::vector<std::string> methods;  ///< "thesis", "placement", "kalman", "joint_ekf", "mhe"
  double omega1 = 2.3, omega2 = 1.0;  ///< rad/s, (7.10)
  double placement_shift = 2.0;       ///< 1/s: the string's modes moved left by this
  estimators::JointEstimatorNoise noise;  ///< Kalman (first four) and joint EKF (all)
  double gamma = 5e7;                 ///< (7.13)
  double initial_rock_stiffness = 0;  ///< Pa, ε̂(0)
  double initial_stiffness_variance = 1e4;  ///< Pa², the EKF's
  int ekf_max_order = 30;             ///< the joint EKF is dense O(N³) per step: skipped above
  int mhe_max_order = 8;              ///< the MHE costs O(window²·N²) per step: skipped above
  int mhe_window = 10;                ///< samples in the MHE's window
  estimators::ArrivalPrior mhe_arrival_prior = estimators::ArrivalPrior::kFiltered;
  /// The joint estimators' bit law (drag_bit_law.h): the thesis's cutting terms (3.25), or the
  /// simulated plant's slip law (its W and bit torque, (3.24)–(3.26) and (3.60)–(3.61)).
  estimators::DragBitLaw::Form bit_model = estimators::DragBitLaw::Form::kCutting;
};

ObserverSpec ReadObserverSpec(const JobTable& root);
std::string ObserverSpecHelp();

}  // namespace derrick::app
