#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "derrick/control/eso_gains.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// How the continuous observer (5.15), (5.28) is turned into a sampled one.
enum class EsoDiscretization {
  /// Zero-order-hold model Φ = e^(A·h), Γ = ∫e^(A·t)dt·B, current-estimator correction with y[k],
  /// every error pole at e^(−ω0·h) (DiscreteEsoGains). The default: exact for the held input, no
  /// sample of lag, stable for every ω0·h.
  kZohCurrent,
  /// The same model, predictor correction (the estimate lags y by one sample).
  kZohPredictor,
  /// Forward Euler of (5.15) with the continuous gains (5.16): ẑ[k+1] = ẑ[k] + h·(A·ẑ + B·u +
  /// L·(y − ẑ1)), the literal fixed-step reading of the thesis. Error poles at 1 − ω0·h, so it
  /// needs ω0·h < 2 (and ω0·h ≪ 1 to match the continuous observer).
  kForwardEuler,
};

/// Parameters of an extended state observer. All T, so ω0 and b0 can be tuned.
template <typename T>
struct EsoParams {
  /// n, the number of observer states: the plant's relative degree plus the extended states.
  /// 2 is the observer of (5.5)–(5.11); Tables 9.4–9.5 compare 2, 3 and 4. 1…kMaxEsoOrder.
  int order = 2;
  /// r, the number of integrators from the input to y (1 for a speed loop, (5.3), (5.19)). States
  /// z1…zr are y and its derivatives, z(r+1) the generalised disturbance, z(r+2)… its derivatives.
  int relative_degree = 1;
  T omega0 = T(50.0);  ///< observer bandwidth ω0, rad/s (all poles at −ω0)
  /// b0, the signed input gain: y^(r) = f + b0·u. In the thesis's notation (5.3) the vertical input
  /// enters as −bv·uv with bv = 1/M, so b0 = −bv per newton of hook force; (5.19) has +br = 1/Ir.
  /// See VerticalInputGain / RotationalInputGain in adrc.h for b0 per N·m of motor torque.
  T b0 = T(1.0);
  EsoDiscretization discretization = EsoDiscretization::kZohCurrent;
};

/// (5.12)–(5.15) and (5.25)–(5.29): linear extended state observer of any order for a plant
/// y^(r) = f + b0·u, with the lumped unknown dynamics f modelled as a chain f^(n−r) ≈ 0 (5.4),
/// (5.12) and every observer pole at −ω0 (5.16), sampled as EsoDiscretization says.
///
///   Update(y[k], u[k−1])   // one sample: measured output, input applied over the last interval
///   disturbance()          // ẑ(r+1), the estimate of f, for the cancellation u = (u0 − f̂)/b0
///
/// Feed it the input the plant actually received: the clamped command (or the measured actuator
/// torque), never the controller's unclamped wish. With the applied input, the model ẏ = f + b0·u
/// stays true while the actuator saturates, so f̂ keeps tracking the real disturbance. With the
/// unclamped one, f̂ absorbs b0·(u_wish − u_applied), and since an ADRC commands −f̂/b0, that error
/// feeds back on itself and winds up (tests/lib/control/eso_test.cc shows both).
///
/// The first Update() after construction or Reset() sets ẑ1 = y (and the other states 0), so a loop
/// that starts away from y = 0 has no start-up transient in ẑ1. Update() is allocation-free: the
/// state lives in a fixed-capacity vector of at most kMaxEsoOrder entries.
template <typename T>
class ExtendedStateObserver final {
 public:
  using State = Eigen::Matrix<T, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxEsoOrder, 1>;

  /// Throws InputError for an order outside 1…kMaxEsoOrder, a relative degree outside 1…order−1
  /// (order 1 allows relative degree 1 and no extended state), h ≤ 0, ω0 ≤ 0, or kForwardEuler with
  /// ω0·h ≥ 2 (the discrete observer would be unstable).
  ExtendedStateObserver(const EsoParams<T>& p, double sample_time) : p_(p), h_(sample_time) {
    CheckEsoOrder(p.order, "ExtendedStateObserver");
    const int n = p.order, r = p.relative_degree;
    if (r < 1 || (r >= n && n > 1) || (n == 1 && r != 1)) {
      throw InputError("ExtendedStateObserver: relative degree must be in 1..order-1, got " + std::to_string(r) +
                       " for order " + std::to_string(n));
    }
    if (!(sample_time > 0.0)) throw InputError("ExtendedStateObserver: sample time must be > 0");
    if (!(ValueOf(p.omega0) > 0.0)) throw InputError("ExtendedStateObserver: omega0 must be > 0");
    const double h = sample_time;
    // Φ is upper-triangular Toeplitz: store its first row. Γ = b0·(h^(r−i)/(r−i)!) for i < r.
    phi_.fill(T(0.0));
    gamma_ = State::Zero(n);
    gains_ = State::Zero(n);
    if (p.discretization == EsoDiscretization::kForwardEuler) {
      if (!(ValueOf(p.omega0) * h < 2.0)) {
        throw InputError("ExtendedStateObserver: forward Euler needs omega0*h < 2, got " +
                         std::to_string(ValueOf(p.omega0) * h));
      }
      phi_[0] = T(1.0);
      if (n > 1) phi_[1] = T(h);
      gamma_[r - 1] = p.b0 * T(h);
      const VectorX<T> beta = BinomialEsoGains(n, p.omega0);
      for (int i = 0; i < n; ++i) gains_[i] = T(h) * beta[i];
      current_ = false;
    } else {
      double power = 1.0, factorial = 1.0;
      for (int k = 0; k < n; ++k) {
        phi_[k] = T(power / factorial);
        power *= h;
        factorial *= (k + 1);
      }
      for (int i = 0; i < r; ++i) gamma_[i] = p.b0 * phi_[r - i];
      current_ = p.discretization == EsoDiscretization::kZohCurrent;
      const VectorX<T> l =
          DiscreteEsoGains(n, p.omega0, h, current_ ? EsoForm::kCurrent : EsoForm::kPredictor);
      for (int i = 0; i < n; ++i) gains_[i] = l[i];
    }
    z_ = State::Zero(n);
    scratch_ = State::Zero(n);
  }

  /// One sample: y = y[k], applied_input = u[k−1], the input held over the last interval.
  void Update(const T& y, const T& applied_input) {
    const int n = p_.order;
    if (!primed_) {
      z_.setZero();
      z_[0] = y;
      last_y_ = y;
      primed_ = true;
      return;
    }
    if (current_) {
      Predict(applied_input);
      const T innovation = y - scratch_[0];
      for (int i = 0; i < n; ++i) z_[i] = scratch_[i] + gains_[i] * innovation;
    } else {
      // Predictor: the innovation is that of the previous sample, y[k−1] − ẑ1[k−1|k−2].
      const T innovation = last_y_ - z_[0];
      Predict(applied_input);
      for (int i = 0; i < n; ++i) z_[i] = scratch_[i] + gains_[i] * innovation;
    }
    last_y_ = y;
  }

  /// Back to the unprimed state; the next Update() starts from ẑ1 = y.
  void Reset() {
    z_.setZero();
    last_y_ = T(0.0);
    primed_ = false;
  }

  /// Sets ẑ1 = y, ẑ(r+1) = disturbance and the other states 0 (bumpless start of an ADRC).
  void Initialize(const T& y, const T& disturbance) {
    z_.setZero();
    z_[0] = y;
    if (p_.relative_degree < p_.order) z_[p_.relative_degree] = disturbance;
    last_y_ = y;
    primed_ = true;
  }

  /// ẑ[k] (kZohCurrent), or ẑ[k|k−1] (the predictor forms).
  const State& state() const { return z_; }
  const T& output_estimate() const { return z_[0]; }
  /// f̂ = ẑ(r+1), the generalised disturbance of (5.3)/(5.19); 0 when order = relative degree.
  T disturbance() const { return p_.relative_degree < p_.order ? z_[p_.relative_degree] : T(0.0); }
  /// The correction gains in use (discrete, per sample): (5.16) times h for kForwardEuler,
  /// DiscreteEsoGains for the ZOH forms.
  const State& gains() const { return gains_; }
  const EsoParams<T>& params() const { return p_; }
  double sample_time() const { return h_; }
  bool primed() const { return primed_; }

 private:
  // scratch_ = Φ·z_ + Γ·u.
  void Predict(const T& u) {
    const int n = p_.order;
    for (int i = 0; i < n; ++i) {
      T acc = gamma_[i] * u;
      for (int j = i; j < n; ++j) acc += phi_[j - i] * z_[j];
      scratch_[i] = acc;
    }
  }

  EsoParams<T> p_;
  double h_;
  std::array<T, kMaxEsoOrder> phi_;
  State gamma_, gains_, z_, scratch_;
  T last_y_ = T(0.0);
  bool current_ = true;
  bool primed_ = false;
};

}  // namespace derrick::control
