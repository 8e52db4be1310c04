#include "derrick/model/torsional_string.h"

#include <cmath>
#include <vector>

namespace derrick::model {

StringCoefficients ComputeStringCoefficients(const RigParams& p, double pipes, int elements,
                                             StringConvention convention, InertiaSplit split) {
  if (!(pipes >= 1.0)) throw InputError("torsional string: pipes must be >= 1 (C = G·JP/(NP·LP), 3.39)");
  if (elements < 1) throw InputError("torsional string: elements must be >= 1");
  if (split == InertiaSplit::kThirds && elements != 1) {
    throw InputError("torsional string: inertia_split = \"thirds\" (3.53)-(3.54) is defined for 2 sections only");
  }
  StringCoefficients s{};
  s.jp = M_PI / 2.0 * (std::pow(p.r_pipe_out, 4) - std::pow(p.r_pipe_in, 4));  // (3.39)
  s.jb = M_PI / 2.0 * (std::pow(p.r_bha_out, 4) - std::pow(p.r_bha_in, 4));
  const double length = pipes * p.pipe_length;
  s.pipe_inertia = p.steel_density * s.jp * length;
  const double g_jp_over_l = p.shear_modulus * s.jp / length;
  const double n = elements;
  if (convention == StringConvention::kThesis) {
    s.damping = g_jp_over_l;  // (3.39) as the thesis names it
    s.stiffness = p.k_table;
  } else {
    s.stiffness = n * g_jp_over_l;
    s.damping = n * p.k_table;
  }
  const double bha = p.steel_density * s.jb * p.bha_length;
  if (split == InertiaSplit::kEqual) {
    const double share = s.pipe_inertia / (n + 1.0);
    s.ir = p.i_top_drive + share;  // (3.40)
    s.ik = share;                  // (3.41)
    s.ib = bha + share;            // (3.42)
  } else {
    s.ir = p.i_top_drive + 2.0 / 3.0 * s.pipe_inertia;  // (3.53)
    s.ik = 0.0;
    s.ib = bha + 1.0 / 3.0 * s.pipe_inertia;            // (3.54)
  }
  return s;
}

TorsionalLinearModel MakeTorsionalLinearModel(const TorsionalParams<double>& p, int n, bool include_viscous,
                                              double c_bit) {
  const int ns = 2 * n + 2;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(8 * ns);
  auto inertia = [&](int lump) { return lump == 0 ? p.ir : (lump == n ? p.ib : p.ik); };
  for (int lump = 0; lump <= n; ++lump) {
    const int row = 2 * lump + 1;
    const double in = inertia(lump);
    t.emplace_back(2 * lump, 2 * lump + 1, 1.0);
    // Each neighbour contributes K·(φnb − φ) + C·(ωnb − ω).
    for (int nb : {lump - 1, lump + 1}) {
      if (nb < 0 || nb > n) continue;
      t.emplace_back(row, 2 * lump, -p.k / in);
      t.emplace_back(row, 2 * lump + 1, -p.c / in);
      t.emplace_back(row, 2 * nb, p.k / in);
      t.emplace_back(row, 2 * nb + 1, p.c / in);
    }
    if (include_viscous) {
      const double visc = lump == 0 ? p.c_top : (lump == n ? c_bit : p.c_section);
      t.emplace_back(row, 2 * lump + 1, -visc / in);
    }
  }
  TorsionalLinearModel m;
  m.a.resize(ns, ns);
  m.a.setFromTriplets(t.begin(), t.end());  // duplicates are summed
  m.b = Eigen::VectorXd::Zero(ns);
  m.b(1) = 1.0 / p.ir;
  m.e_bit = Eigen::VectorXd::Zero(ns);
  m.e_bit(ns - 1) = 1.0 / p.ib;
  return m;
}

}  // namespace derrick::model
