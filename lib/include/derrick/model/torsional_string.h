#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "derrick/input_error.h"
#include "derrick/model/friction.h"
#include "derrick/model/rig_params.h"
#include "derrick/scalar.h"

namespace derrick::model {

/// Coefficients of the lumped torsional string, (3.39)–(3.54).
///
/// n elements (spring K and damper C each) join n + 1 lumps: the top drive (Ir), n − 1
/// intermediate lumps (Ik) and the BHA (Ib). The thesis calls the n + 1 lumps "sections" in 9.1.1
/// (2, 3 and 4 sections = n = 1, 2, 3) and the model has 2n + 2 states (3.44).
template <typename T>
struct TorsionalParams {
  T ir;         ///< top-drive lump inertia, kg·m² (3.40)
  T ik;         ///< each intermediate lump, kg·m² (3.41)
  T ib;         ///< BHA lump, kg·m² (3.42)
  T k;          ///< per-element stiffness, N·m/rad
  T c;          ///< per-element damping, N·m·s/rad
  T c_top;      ///< cr (3.55)
  T c_section;  ///< ck, viscous damping of each intermediate lump (3.43)
  T t_coulomb_top;  ///< Tcr (3.55)
};

/// The derived string quantities of (3.39)–(3.42), in the rig's scalar (double for reports and
/// tests; a Jet when a simulation is differentiated with respect to G, rpo, k, …).
template <typename T>
struct BasicStringCoefficients {
  T jp;  ///< polar moment of the pipe JP, m⁴ (3.39)
  T jb;  ///< polar moment of the BHA Jb, m⁴ (3.39)
  T pipe_inertia;  ///< ρ·JP·NP·LP, kg·m²
  T stiffness;     ///< K used by every element
  T damping;       ///< C used by every element
  T ir, ik, ib;    ///< lump inertias
};
using StringCoefficients = BasicStringCoefficients<double>;

/// (3.39)–(3.42) or (3.53)–(3.54) for `pipes` pipes and `elements` = n ≥ 1 elements.
///
/// Thesis convention: C = G·JP/(NP·LP) and K = k_table, the same in every element, as (3.47)
/// prints them. Physical convention: the whole-string stiffness G·JP/(NP·LP) is split into n
/// springs in series, so each element has n·G·JP/(NP·LP), and each element's damping is
/// n·k_table; at n = 1 both conventions are the 2-lump model (3.48)–(3.50).
/// Throws InputError for pipes < 1, elements < 1, or kThirds with n ≠ 1.
template <typename T>
BasicStringCoefficients<T> ComputeStringCoefficients(const BasicRigParams<T>& p, double pipes, int elements,
                                                     StringConvention convention, InertiaSplit split) {
  if (!(pipes >= 1.0)) throw InputError("torsional string: pipes must be >= 1 (C = G·JP/(NP·LP), 3.39)");
  if (elements < 1) throw InputError("torsional string: elements must be >= 1");
  if (split == InertiaSplit::kThirds && elements != 1) {
    throw InputError("torsional string: inertia_split = \"thirds\" (3.53)-(3.54) is defined for 2 sections only");
  }
  // pow as before for double (std::pow, correctly rounded); a Jet's pow is found by ADL.
  using std::pow;
  auto fourth = [](const T& r) { return pow(r, 4.0); };
  BasicStringCoefficients<T> s{};
  s.jp = T(M_PI / 2.0) * (fourth(p.r_pipe_out) - fourth(p.r_pipe_in));  // (3.39)
  s.jb = T(M_PI / 2.0) * (fourth(p.r_bha_out) - fourth(p.r_bha_in));
  const T length = pipes * p.pipe_length;
  s.pipe_inertia = p.steel_density * s.jp * length;
  const T g_jp_over_l = p.shear_modulus * s.jp / length;
  const double n = elements;
  if (convention == StringConvention::kThesis) {
    s.damping = g_jp_over_l;  // (3.39) as the thesis names it
    s.stiffness = p.k_table;
  } else {
    s.stiffness = n * g_jp_over_l;
    s.damping = n * p.k_table;
  }
  const T bha = p.steel_density * s.jb * p.bha_length;
  if (split == InertiaSplit::kEqual) {
    const T share = s.pipe_inertia / (n + 1.0);
    s.ir = p.i_top_drive + share;  // (3.40)
    s.ik = share;                  // (3.41)
    s.ib = bha + share;            // (3.42)
  } else {
    s.ir = p.i_top_drive + 2.0 / 3.0 * s.pipe_inertia;  // (3.53)
    s.ik = T(0.0);
    s.ib = bha + 1.0 / 3.0 * s.pipe_inertia;            // (3.54)
  }
  return s;
}
extern template StringCoefficients ComputeStringCoefficients(const RigParams&, double, int, StringConvention,
                                                             InertiaSplit);

template <typename T, typename P>
TorsionalParams<T> MakeTorsionalParams(const BasicStringCoefficients<P>& s, const BasicRigParams<P>& p) {
  return TorsionalParams<T>{T(s.ir), T(s.ik), T(s.ib), T(s.stiffness), T(s.damping),
                            T(p.c_top), T(p.c_section), T(p.t_coulomb_top)};
}

/// (3.43)–(3.47) the n-element lumped torsional drill string, x = [φr ωr φ1 ω1 … φb ωb].
///
/// Usage:
///   TorsionalString<double> string(params, n);
///   string.CalcDerivatives(x, motor_torque, bit_torque, xdot);   // x, xdot: 2n + 2 values
/// `bit_torque` is the total external torque on the BHA lump (e.g. −Tb + TVA); the top-drive
/// friction Tr (3.55) and the intermediate damping Tk = ck·ωk are applied here. The loop uses the
/// chain structure directly (O(n), no matrix), and allocates nothing. MakeTorsionalLinearModel()
/// returns the sparse A and the input columns of (3.46)–(3.47) for analysis and observers.
template <typename T>
class TorsionalString final {
 public:
  TorsionalString(const TorsionalParams<T>& p, int elements) : p_(p), n_(elements) {
    if (elements < 1) throw InputError("torsional string: elements must be >= 1, got " + std::to_string(elements));
  }

  int elements() const { return n_; }
  int num_states() const { return 2 * n_ + 2; }

  /// Name of string state j (0-based in [φr ωr … φb ωb]): top_drive_angle, section1_speed, bit_speed, …
  std::string StateName(int j) const {
    const int lump = j / 2;
    const std::string what = j % 2 == 0 ? "angle" : "speed";
    if (lump == 0) return "top_drive_" + what;
    if (lump == n_) return "bit_" + what;
    return "section" + std::to_string(lump) + "_" + what;
  }
  static const char* StateUnit(int j) { return j % 2 == 0 ? "rad" : "rad/s"; }

  /// Torque of element e (0-based, between lumps e and e + 1) on lump e + 1.
  T ElementTorque(const T* x, int e) const {
    return p_.k * (x[2 * e] - x[2 * e + 2]) + p_.c * (x[2 * e + 1] - x[2 * e + 3]);
  }
  /// C·(ωn − ωb) + K·(φn − φb): the string's torque on the bit lump, the first part of (3.58).
  T TorqueOnBit(const T* x) const { return ElementTorque(x, n_ - 1); }

  /// ẋ of (3.43). `motor_torque` is Tm; `bit_torque` the external torque on the BHA lump.
  void CalcDerivatives(const T* x, const T& motor_torque, const T& bit_torque, T* xdot) const {
    T upper = ElementTorque(x, 0);
    xdot[0] = x[1];
    xdot[1] = (motor_torque - TopDriveFriction(x[1], p_.c_top, p_.t_coulomb_top) - upper) / p_.ir;
    for (int lump = 1; lump < n_; ++lump) {
      const T lower = ElementTorque(x, lump);
      xdot[2 * lump] = x[2 * lump + 1];
      xdot[2 * lump + 1] = (upper - lower - p_.c_section * x[2 * lump + 1]) / p_.ik;
      upper = lower;
    }
    xdot[2 * n_] = x[2 * n_ + 1];
    xdot[2 * n_ + 1] = (upper + bit_torque) / p_.ib;
  }

  /// Sum of kinetic and spring energy, J. With no damping and no friction it is conserved.
  T Energy(const T* x) const {
    T e = T(0.5) * p_.ir * x[1] * x[1] + T(0.5) * p_.ib * x[2 * n_ + 1] * x[2 * n_ + 1];
    for (int lump = 1; lump < n_; ++lump) e += T(0.5) * p_.ik * x[2 * lump + 1] * x[2 * lump + 1];
    for (int el = 0; el < n_; ++el) {
      const T twist = x[2 * el] - x[2 * el + 2];
      e += T(0.5) * p_.k * twist * twist;
    }
    return e;
  }

  const TorsionalParams<T>& params() const { return p_; }

 private:
  TorsionalParams<T> p_;
  int n_;
};

/// (3.46)–(3.47): ẋ = A·x + B·Tm + e_bit·Tbit for the linear part. With include_viscous = false, A
/// holds only K and C, exactly as (3.47) and, for n = 1, (3.48); the thesis's E vector of friction
/// torques is then the caller's: Tbit enters through e_bit, and Tr, Tk are not represented. With
/// include_viscous = true the viscous parts cr, ck (and `c_bit`) are moved into A, which is the
/// linear model observers need; the Coulomb part Tcr·sign(ωr) of (3.55) is never in this model.
struct TorsionalLinearModel {
  Eigen::SparseMatrix<double> a;
  Eigen::VectorXd b;      ///< input column of Tm
  Eigen::VectorXd e_bit;  ///< input column of the external bit torque
};
TorsionalLinearModel MakeTorsionalLinearModel(const TorsionalParams<double>& p, int elements, bool include_viscous,
                                              double c_bit = 0.0);

}  // namespace derrick::model
