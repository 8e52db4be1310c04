// derrick::estimators through its installed headers and library only: a Luenberger (bit-speed)
// observer of the field rig's two-lump drill string, with its gain placed at the string's own
// eigenvalues shifted 2/s to the left. Checked against what the consumer computes itself: the
// eigenvalues of A − L·C (Eigen, from the model's matrices), and the convergence of the estimate
// from a wrong start onto a plant integrated here.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

#include <Eigen/Dense>

#include <derrick/estimators/luenberger_observer.h>
#include <derrick/estimators/observer_gains.h>
#include <derrick/estimators/observer_model.h>
#include <derrick/model/rig_params.h>
#include <derrick/model/torsional_string.h>

#include "check.h"

using consumer::Check;
namespace est = derrick::estimators;
namespace model = derrick::model;

int main() {
  const model::RigParams rig = model::FieldRig();
  const model::StringCoefficients s = model::ComputeStringCoefficients(rig, 100.0, /*elements=*/1,
                                                                       model::StringConvention::kPhysical,
                                                                       model::InertiaSplit::kEqual);
  const est::ObserverModel m = est::MakeObserverModel(model::MakeTorsionalParams<double>(s, rig), 1);
  Check(m.num_states() == 4, "a one-element string has 4 states");
  if (m.num_states() != 4) return consumer::Finish("estimators_consumer");

  constexpr double kShift = 2.0;
  const Eigen::MatrixXd l = est::PlaceObserverPoles(m, est::ShiftedPoles(m, kShift)).gain;
  const Eigen::MatrixXd a = Eigen::MatrixXd(m.a);
  const Eigen::VectorXcd plant_poles = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
  const Eigen::VectorXcd observer_poles = Eigen::EigenSolver<Eigen::MatrixXd>(a - l * m.c, false).eigenvalues();
  // Each pole of the string, moved by −2, is a pole of the observer (to round-off of a 4×4 problem
  // whose entries reach ~1e3: 1e-6 relative is loose enough for it and tight for a wrong gain).
  for (Eigen::Index i = 0; i < plant_poles.size(); ++i) {
    const std::complex<double> wanted = plant_poles(i) - kShift;
    double nearest = 1e300;
    for (Eigen::Index j = 0; j < observer_poles.size(); ++j) nearest = std::min(nearest, std::abs(observer_poles(j) - wanted));
    std::printf("pole %+.6f%+.6fi -> nearest observer pole at distance %.3g\n", wanted.real(), wanted.imag(), nearest);
    Check(nearest < 1e-6 * std::max(1.0, std::abs(wanted)), "observer pole at a string pole shifted by -2/s");
  }
  Check(est::AnalyseObserver(m, l).stable, "AnalyseObserver calls the placed observer stable");

  // The plant: the same linear string, RK4 with the torque held over each step, spinning at 6 rad/s;
  // the observer starts at rest. After 20 s (40 time constants of the slowest pole) only the O(dt)
  // error of the held measurement remains: below 1e-3 of the initial error at dt = 1e-4 s.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
  x(1) = x(3) = 6.0;
  est::LuenbergerObserver observer(m, l, Eigen::VectorXd::Zero(4));
  const double initial_error = std::abs(x(3) - observer.bit_speed());
  constexpr double kDt = 1e-4;
  for (int k = 0; k < 200000; ++k) {
    const double tm = 2e4 * (1.0 + std::sin(0.7 * k * kDt));
    observer.Step(kDt, tm, x(0), x(1));
    const auto f = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd { return a * z + m.b * tm; };
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * kDt * k1), k3 = f(x + 0.5 * kDt * k2), k4 = f(x + kDt * k3);
    x += kDt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  const double final_error = std::abs(x(3) - observer.bit_speed());
  std::printf("bit-speed error: %.3g rad/s at the start, %.3g after 20 s\n", initial_error, final_error);
  Check(initial_error == 6.0, "the observer starts 6 rad/s off");
  Check(final_error < 1e-3 * initial_error, "the bit-speed estimate converges onto the plant");
  return consumer::Finish("estimators_consumer");
}
