#include "derrick/model/torsional_string.h"

#include <cmath>
#include <vector>

namespace derrick::model {

// The double instantiation, once for the whole tree (the header declares it extern).
template StringCoefficients ComputeStringCoefficients(const RigParams&, double, int, StringConvention, InertiaSplit);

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
