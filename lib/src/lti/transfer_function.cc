#include "derrick/lti/transfer_function.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "derrick/input_error.h"
#include "derrick/lti/polynomial.h"

namespace derrick::lti {
namespace {

void CheckFinite(const Eigen::VectorXd& p, const char* which) {
  if (p.size() == 0) throw InputError(std::string("transfer function: the ") + which + " is empty");
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p(i))) {
      std::ostringstream msg;
      msg << "transfer function: " << which << " coefficient " << i << " is " << p(i)
          << ", expected a finite number";
      throw InputError(msg.str());
    }
  }
}

// The sample time of a binary operation's result, or InputError if the operands do not combine.
double CommonSampleTime(const TransferFunction& a, const TransferFunction& b, const char* operation) {
  if (a.sample_time() == b.sample_time()) return a.sample_time();
  if (a.is_static_gain() && !a.is_discrete()) return b.sample_time();
  if (b.is_static_gain() && !b.is_discrete()) return a.sample_time();
  std::ostringstream msg;
  msg << "transfer function " << operation << ": sample times differ (" << a.sample_time() << " s and "
      << b.sample_time() << " s; 0 means continuous)";
  throw InputError(msg.str());
}

}  // namespace

TransferFunction::TransferFunction(Eigen::VectorXd numerator, Eigen::VectorXd denominator, double sample_time)
    : num_(std::move(numerator)), den_(std::move(denominator)), sample_time_(sample_time) {
  CheckFinite(num_, "numerator");
  CheckFinite(den_, "denominator");
  if (den_(0) == 0.0) {
    throw InputError("transfer function: the leading denominator coefficient is zero; give the denominator "
                     "without leading zeros, highest power first");
  }
  if (!std::isfinite(sample_time_) || sample_time_ < 0.0) {
    std::ostringstream msg;
    msg << "transfer function: sample time " << sample_time_ << " s, expected 0 (continuous) or a positive time";
    throw InputError(msg.str());
  }
  num_ = TrimLeadingZeros(num_);
}

TransferFunction TransferFunction::Gain(double k, double sample_time) {
  return TransferFunction(Coefficients({k}), Coefficients({1.0}), sample_time);
}

std::complex<double> TransferFunction::Evaluate(std::complex<double> x) const {
  return PolyEvaluate(num_, x) / PolyEvaluate(den_, x);
}

std::complex<double> TransferFunction::FrequencyResponseAt(double omega) const {
  if (is_discrete()) return Evaluate(std::polar(1.0, omega * sample_time_));
  return Evaluate(std::complex<double>(0.0, omega));
}

Eigen::VectorXcd TransferFunction::Poles() const { return PolyRoots(den_); }
Eigen::VectorXcd TransferFunction::Zeros() const { return PolyRoots(num_); }

double TransferFunction::DcGain() const {
  const double x = is_discrete() ? 1.0 : 0.0;
  const double n = PolyEvaluate(num_, x);
  const double d = PolyEvaluate(den_, x);
  if (d == 0.0) {
    if (n == 0.0) return std::numeric_limits<double>::quiet_NaN();
    return n > 0.0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
  }
  return n / d;
}

TransferFunction TransferFunction::Inverse() const {
  if ((num_.array() == 0.0).all()) throw InputError("transfer function inverse: the numerator is zero");
  return TransferFunction(den_, num_, sample_time_);
}

TransferFunction TransferFunction::Normalized() const {
  return TransferFunction(num_ / den_(0), den_ / den_(0), sample_time_);
}

TransferFunction operator*(const TransferFunction& a, const TransferFunction& b) {
  const double h = CommonSampleTime(a, b, "product");
  return TransferFunction(PolyMultiply(a.numerator(), b.numerator()), PolyMultiply(a.denominator(), b.denominator()),
                          h);
}

TransferFunction operator+(const TransferFunction& a, const TransferFunction& b) {
  const double h = CommonSampleTime(a, b, "sum");
  return TransferFunction(PolySum(Eigen::VectorXd(PolyMultiply(a.numerator(), b.denominator())),
                                  Eigen::VectorXd(PolyMultiply(b.numerator(), a.denominator()))),
                          PolyMultiply(a.denominator(), b.denominator()), h);
}

TransferFunction operator-(const TransferFunction& a) {
  return TransferFunction(-a.numerator(), a.denominator(), a.sample_time());
}

TransferFunction operator-(const TransferFunction& a, const TransferFunction& b) { return a + (-b); }

TransferFunction Feedback(const TransferFunction& forward, const TransferFunction& feedback, int sign) {
  if (sign != -1 && sign != 1) {
    throw InputError("feedback: sign " + std::to_string(sign) + ", expected -1 (negative) or +1 (positive)");
  }
  const double h = CommonSampleTime(forward, feedback, "feedback");
  // G/(1 − σGH) = Gn·Hd / (Gd·Hd − σ·Gn·Hn).
  const Eigen::VectorXd num = PolyMultiply(forward.numerator(), feedback.denominator());
  const Eigen::VectorXd loop_den = PolyMultiply(forward.denominator(), feedback.denominator());
  const Eigen::VectorXd loop_num = PolyMultiply(forward.numerator(), feedback.numerator());
  Eigen::VectorXd den = PolySum(loop_den, Eigen::VectorXd(-static_cast<double>(sign) * loop_num));
  // An improper loop gain can cancel the leading term (G = −1 with unity feedback); the closed loop
  // is then ill-posed, which is worth saying rather than dividing by zero.
  den = TrimLeadingZeros(den);
  if (den.size() == 1 && den(0) == 0.0) throw InputError("feedback: 1 − σ·G·H is identically zero (ill-posed loop)");
  return TransferFunction(num, den, h);
}

TransferFunction Feedback(const TransferFunction& forward) {
  return Feedback(forward, TransferFunction::Gain(1.0, forward.sample_time()), -1);
}

}  // namespace derrick::lti
