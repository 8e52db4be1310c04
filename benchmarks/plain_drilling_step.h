#pragma once

// The drilling plant of DrillingPlant<double, 1> (hoist + 2-lump string + stick-slip + drag bit)
// written out as one plain function over a double array, with no templates, classes or Eigen.
// It is the baseline that shows what the abstractions of lib/model cost (issue: ratio ≤ 1.3).
// It must compute the same numbers; model_benchmark checks that before timing.

#include <cmath>

#include "derrick/model/rig_params.h"

namespace derrick::bench {

struct PlainDrilling {
  // Constants precomputed once, as any hand-written loop would.
  double wn2, two_zeta_wn, draw_max, top_max, rg;
  double r1, r2sq, d_cable, travel_per_radius, disk_i, m_cable0, m_cyl0, m_cable_per_m, lines;
  int layers0;
  double m_fixed, g_bf, kf;
  double ir, ib, k, c, cr, tcr, cb, rb, mus, muc, gammab, dw, xi, guard;
  // Inputs.
  double u_draw, u_top, eps;

  static PlainDrilling Make(const model::RigParams& p, double pipes, double ir, double ib, double k, double c) {
    PlainDrilling q{};
    q.wn2 = p.actuator_wn * p.actuator_wn;
    q.two_zeta_wn = 2 * p.actuator_zeta * p.actuator_wn;
    q.draw_max = p.drawworks_torque_max;
    q.top_max = p.top_drive_torque_max;
    q.rg = p.rg;
    q.r1 = p.r1;
    q.r2sq = p.r2 * p.r2;
    q.d_cable = 2 * p.r_cable;
    q.travel_per_radius = 2 * M_PI * p.rows / p.lines;
    q.disk_i = p.m_disk * p.r_disk * p.r_disk;
    q.m_cable0 = p.m_cable0;
    q.m_cyl0 = p.m_cyl0;
    q.m_cable_per_m = p.m_cable_per_m;
    q.lines = p.lines;
    q.layers0 = static_cast<int>(p.layers);
    q.m_fixed = pipes * p.pipe_mass + p.m_top;
    q.g_bf = p.g * (1.0 - p.mud_density / p.hook_density);
    q.kf = p.mud_friction;
    q.ir = ir;
    q.ib = ib;
    q.k = k;
    q.c = c;
    q.cr = p.c_top;
    q.tcr = p.t_coulomb_top;
    q.cb = p.c_bit;
    q.rb = p.bit_radius;
    q.mus = p.mu_static_bit;
    q.muc = p.mu_coulomb_bit;
    q.gammab = p.stribeck_decay;
    q.dw = p.stick_band;
    q.xi = p.xi;
    q.guard = p.omega_guard;
    return q;
  }

  static double Sat(double v, double m) { return v > m ? m : (v < -m ? -m : v); }
  static double Sgn(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

  int Layer(double x) const {
    int layer = layers0;
    double bound = 0;
    if (x <= 0) {
      for (;;) {
        bound -= travel_per_radius * (r1 + layer * d_cable);
        if (x > bound) return layer;
        ++layer;
      }
    }
    while (layer > 0) {
      --layer;
      bound += travel_per_radius * (r1 + layer * d_cable);
      if (x <= bound) return layer;
    }
    return 0;
  }

  // s = [τD τ̇D x v τT τ̇T φr ωr φb ωb]
  void Derivatives(const double* s, double* d) const {
    // Bit: depth of cut (3.32), WOB (3.33), friction (3.56)–(3.62).
    const double wb = s[9];
    const double aw = wb < 0 ? -wb : wb;
    double dc = 2 * M_PI * s[3] / (aw > guard ? aw : guard);
    if (dc < 0) dc = 0;
    const double wob = rb * xi * eps * dc;
    const double string_torque = k * (s[6] - s[8]) + c * (s[7] - s[9]);
    const double applied = string_torque - cb * wb;
    const double tsb = rb * wob * mus;
    double dry;
    if (aw < dw) {
      dry = (applied < 0 ? -applied : applied) <= tsb ? applied : tsb * Sgn(applied);
    } else {
      dry = rb * wob * (muc + (mus - muc) * std::exp(-gammab * aw)) * Sgn(wb);
    }
    const double bit_external = -(cb * wb + dry);
    // Drawworks actuator, drum, hook.
    d[0] = s[1];
    d[1] = wn2 * (u_draw - s[0]) - two_zeta_wn * s[1];
    const double drum_torque = rg * Sat(s[0], draw_max);
    const double r = r1 + Layer(s[2]) * d_cable;
    const double m_cyl = m_cyl0 - lines * s[2] * m_cable_per_m;
    const double id = 0.5 * m_cyl * (r * r + r2sq) + disk_i;
    const double mh = m_fixed + m_cable0 + lines * s[2] * m_cable_per_m;
    const double m_eq = mh + lines * lines / (r * r) * id;
    d[2] = s[3];
    d[3] = (mh * g_bf - wob - lines / r * drum_torque - kf * s[3]) / m_eq;
    // Top drive actuator and the string.
    d[4] = s[5];
    d[5] = wn2 * (u_top - s[4]) - two_zeta_wn * s[5];
    const double tm = Sat(s[4], top_max);
    d[6] = s[7];
    d[7] = (tm - (cr * s[7] + tcr * Sgn(s[7])) - string_torque) / ir;
    d[8] = s[9];
    d[9] = (string_torque + bit_external) / ib;
  }

  void Step(double* s, double dt) const {
    double k1[10], k2[10], k3[10], k4[10], t[10];
    Derivatives(s, k1);
    for (int i = 0; i < 10; ++i) t[i] = s[i] + 0.5 * dt * k1[i];
    Derivatives(t, k2);
    for (int i = 0; i < 10; ++i) t[i] = s[i] + 0.5 * dt * k2[i];
    Derivatives(t, k3);
    for (int i = 0; i < 10; ++i) t[i] = s[i] + dt * k3[i];
    Derivatives(t, k4);
    for (int i = 0; i < 10; ++i) s[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
  }
};

}  // namespace derrick::bench
