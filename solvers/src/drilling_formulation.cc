#include "drilling_formulation.h"

namespace derrick::solvers::drilling {

const char* ConstraintName(int c) {
  switch (c) {
    case kWear: return "wear";
    case kTorque: return "max_torque";
    case kPower: return "max_drawworks_power";
    default: return "stick_slip";
  }
}

std::vector<double> StartingPoint(const Formulation& f, const std::vector<double>& lo, const std::vector<double>& hi) {
  std::vector<double> x(f.num_variables());
  for (int i = 0; i < f.intervals(); ++i) {
    x[f.Global(i, 0)] = lo[f.Global(i, 0)] + 0.5 * (hi[f.Global(i, 0)] - lo[f.Global(i, 0)]);
    x[f.Global(i, 1)] = lo[f.Global(i, 1)] + 0.5 * (hi[f.Global(i, 1)] - lo[f.Global(i, 1)]);
    if (f.bit_run()) continue;
    double v[4], o, g[kConstraintCount];
    x[f.Global(i, 3)] = 0.0;
    f.Gather(i, x.data(), v, false);
    v[3] = 0.0;
    f.Local(i, v, &o, g);
    // g[kWear] = h − h_prev − Δh at h = 0, so h = h_prev + Δh = −g, clamped into the bounds.
    x[f.Global(i, 3)] = std::clamp(-g[kWear], lo[f.Global(i, 3)], hi[f.Global(i, 3)]);
  }
  return x;
}

}  // namespace derrick::solvers::drilling
