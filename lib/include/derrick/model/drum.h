#pragma once

#include <cmath>

#include "derrick/model/rig_params.h"
#include "derrick/scalar.h"

namespace derrick::model {

/// Geometry and masses of the drawworks drum with cable layers, (3.4)–(3.8).
template <typename T>
struct DrumParams {
  T r1;             ///< R1, bare cylinder radius, m
  T r2;             ///< R2, radius in the inertia formula (3.8), m
  T r_cable;        ///< rc, m
  T rows;           ///< i, turns per layer
  int layers0;      ///< j, layers wound at x = 0
  T lines;          ///< n, lines through the sheaves
  T m_cable0;       ///< mca0, kg
  T m_cyl0;         ///< mcyl0, kg
  T m_cable_per_m;  ///< mca1, kg/m
  T disk_inertia;   ///< 2·(½·mdisk·rdisk²), kg·m²
  bool constant_radius = false;  ///< freeze r at its x = 0 value (a smooth variant for solvers)
};

template <typename T, typename P>
DrumParams<T> MakeDrumParams(const BasicRigParams<P>& p) {
  return DrumParams<T>{T(p.r1),     T(p.r2),     T(p.r_cable),       T(p.rows),
                       static_cast<int>(ValueOf(p.layers)), T(p.lines), T(p.m_cable0), T(p.m_cyl0),
                       T(p.m_cable_per_m), T(p.m_disk * p.r_disk * p.r_disk)};
}

/// The drum quantities at one hook position.
template <typename T>
struct DrumState {
  T radius;       ///< r(x) = R1 + R(x), m (3.4)
  int layer;      ///< active cable layer (R = layer·2rc)
  T m_cable;      ///< mca(x), hanging cable mass, kg (3.6)
  T m_cylinder;   ///< mcyl(x), mass on the drum, kg (3.7)
  T inertia;      ///< Id(x), kg·m² (3.8)
};

/// (3.4)–(3.8) drum with cable layers.
///
/// x is the hook position, positive downward (x < 0 is higher). At x = 0 the drum holds j layers,
/// so r = R1 + j·2rc. Layer ℓ has radius R1 + ℓ·2rc and holds i turns, which is a hook travel of
/// Lℓ = 2π·i·(R1 + ℓ·2rc)/n. Lowering the hook (x > 0) unwinds layer j−1, j−2, ...; hoisting
/// (x < 0) winds layer j, j+1, ... This is our reading of (3.4), whose printed bounds mix R1 with
/// layer counts (see docs/models.md). r is piecewise constant in x, so dr/dx = 0 between layer
/// changes, as in the thesis; `constant_radius` freezes r for solvers that need smoothness.
/// The bare drum (layer 0) is a hard floor: the cable never unwinds below R1.
template <typename T>
class Drum final {
 public:
  explicit Drum(const DrumParams<T>& p)
      : p_(p),
        two_pi_i_over_n_(2.0 * M_PI * ValueOf(p.rows) / ValueOf(p.lines)),
        r1_(ValueOf(p.r1)),
        d_(2.0 * ValueOf(p.r_cable)) {}

  /// Active layer at hook position x (a discrete choice, so it uses the value of x only).
  /// The search walks the layers from x = 0, a few steps for a rig's travel of tens of metres.
  int LayerAt(const T& x) const {
    if (p_.constant_radius) return p_.layers0;
    const double xv = ValueOf(x);
    const double two_pi_i_over_n = two_pi_i_over_n_, r1 = r1_, d = d_;
    int layer = p_.layers0;
    if (xv <= 0.0) {
      // Hoisting winds on: the boundary below layer ℓ (going up) is at −Σ_{k=j}^{ℓ} Lk.
      double bound = 0.0;
      for (;;) {
        bound -= two_pi_i_over_n * (r1 + layer * d);
        if (xv > bound || layer > p_.layers0 + 1000) return layer;
        ++layer;
      }
    }
    double bound = 0.0;
    while (layer > 0) {
      --layer;
      bound += two_pi_i_over_n * (r1 + layer * d);
      if (xv <= bound) return layer;
    }
    return 0;
  }

  T RadiusAt(int layer) const { return p_.r1 + T(2.0 * layer) * p_.r_cable; }

  DrumState<T> At(const T& x) const {
    DrumState<T> s;
    s.layer = LayerAt(x);
    s.radius = RadiusAt(s.layer);
    s.m_cable = p_.m_cable0 + p_.lines * x * p_.m_cable_per_m;      // (3.6)
    s.m_cylinder = p_.m_cyl0 - p_.lines * x * p_.m_cable_per_m;     // (3.7)
    s.inertia = T(0.5) * s.m_cylinder * (s.radius * s.radius + p_.r2 * p_.r2) + p_.disk_inertia;  // (3.8)
    return s;
  }

  /// (3.9) fastline force Ff = (τD − Id·φ̈)/r.
  static T FastlineForce(const T& drum_torque, const T& drum_accel, const DrumState<T>& s) {
    return (drum_torque - s.inertia * drum_accel) / s.radius;
  }

  const DrumParams<T>& params() const { return p_; }

 private:
  DrumParams<T> p_;
  // Layer geometry in double, computed once: LayerAt runs four times per RK4 step.
  double two_pi_i_over_n_, r1_, d_;
};

}  // namespace derrick::model
