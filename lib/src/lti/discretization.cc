#include "derrick/lti/discretization.h"

#include <cmath>
#include <sstream>

#include <unsupported/Eigen/MatrixFunctions>

#include "derrick/input_error.h"

namespace derrick::lti {

double TustinScale(double sample_time, double prewarp_frequency) {
  internal::CheckContinuous(0.0, sample_time);
  if (prewarp_frequency == 0.0) return 2.0 / sample_time;
  const double nyquist = M_PI / sample_time;
  if (!(prewarp_frequency > 0.0 && prewarp_frequency < nyquist)) {
    std::ostringstream msg;
    msg << "Tustin prewarp frequency " << prewarp_frequency << " rad/s, expected 0 (none) or between 0 and the "
        << "Nyquist frequency " << nyquist << " rad/s";
    throw InputError(msg.str());
  }
  return prewarp_frequency / std::tan(0.5 * prewarp_frequency * sample_time);
}

StateSpace<double> C2dZoh(const StateSpace<double>& sys, double sample_time) {
  internal::CheckContinuous(sys.sample_time, sample_time);
  const Eigen::Index n = sys.num_states();
  StateSpace<double> out = sys;
  out.sample_time = sample_time;
  if (n == 0) return out;
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + 1, n + 1);
  augmented.topLeftCorner(n, n) = sys.a * sample_time;
  augmented.topRightCorner(n, 1) = sys.b * sample_time;
  const Eigen::MatrixXd e = augmented.exp();
  out.a = e.topLeftCorner(n, n);
  out.b = e.topRightCorner(n, 1);
  return out;
}

TransferFunction C2dZoh(const TransferFunction& g, double sample_time) {
  internal::CheckContinuous(g.sample_time(), sample_time);
  if (!g.is_proper()) throw InputError("c2d ZOH: the transfer function is improper");
  return ToTransferFunction(C2dZoh(Realize(g), sample_time));
}

TransferFunction C2dTustin(const TransferFunction& g, double sample_time, double prewarp_frequency) {
  internal::CheckContinuous(g.sample_time(), sample_time);
  Eigen::VectorXd num_z, den_z;
  TustinPolynomials<double>(g.numerator(), g.denominator(), TustinScale(sample_time, prewarp_frequency), &num_z,
                            &den_z);
  // A pole at s = α maps to z = ∞, which shows up as a zero leading denominator coefficient.
  if (den_z(0) == 0.0) throw InputError("c2d Tustin: the function has a pole at s = α (maps to z = ∞)");
  return TransferFunction(num_z, den_z, sample_time);
}

}  // namespace derrick::lti
