#pragma once

// The free parameters of a block-oriented fit (nonlinear_fit.h): the packed θ of a Hammerstein–Wiener
// or Wiener–Hammerstein model minus what its gauge or freeze_linear fixes. The multi-start
// (multi_start.h) optimises the free vector; Expand rebuilds the full θ the simulations take, in
// double and in Jet, so the gauge's constraints hold exactly at every iterate instead of being
// penalised.
//
// Blocks are added in the order of the packed θ (PackParameters). The Parameterization keeps a
// pointer to each Nonlinearity it is given: the model they belong to must outlive it.

#include <algorithm>
#include <vector>

#include "derrick/identification/denominator.h"
#include "derrick/identification/nonlinearity.h"
#include "derrick/identification/oe_model.h"
#include "derrick/scalar.h"
#include "nonlinear_fit_start.h"

namespace derrick::identification::internal {

class Parameterization final {
 public:
  /// A nonlinearity; with unit_slope (and a kind that can absorb an affine map) its mean slope over
  /// its range is held at 1 by deriving one parameter (ExpandUnitSlope).
  void AddNonlinear(const Nonlinearity& n, bool unit_slope);
  /// A linear block: frozen (all of θ fixed at `theta`), or free with unit static gain B(1)/F(1) = 1
  /// held by deriving b_nb, or entirely free. nf ≤ 50 (ValidateOeOrders).
  void AddLinear(const OeOrders& o, bool unit_gain, bool frozen, const std::vector<double>& theta);

  /// n coefficients without structure (a NARX model's terms): copied, perturbed by their scales.
  void AddPlain(int n);

  int num_free() const { return num_free_; }
  int num_full() const { return num_full_; }

  /// The full θ (num_full entries) from the free vector (num_free entries).
  template <typename T>
  void Expand(const T* free, T* full) const {
    for (const Block& b : blocks_) {
      const T* in = free + b.free_offset;
      T* out = full + b.full_offset;
      if (b.linear) {
        ExpandLinear(b, in, out);
      } else if (!b.nonlinearity || !b.unit_slope) {
        std::copy(in, in + b.full_size, out);
      } else {
        ExpandUnitSlope(*b.nonlinearity, in, out);
      }
    }
  }

  /// The free entries of a full vector (derived entries dropped), for parameters and scales alike.
  std::vector<double> Compress(const std::vector<double>& full) const;

  /// Stability of every estimated denominator (the frozen ones are the caller's), on the value of the
  /// free vector (a Jet's derivatives do not matter to a discrete decision).
  template <typename T>
  bool Stable(const T* free) const {
    double f[kMaxOrder];
    for (const Block& b : blocks_) {
      if (!b.linear || b.frozen) continue;
      const int first = b.free_offset + b.orders.nb - (b.unit_gain ? 1 : 0);
      for (int i = 0; i < b.orders.nf; ++i) f[i] = ValueOf(free[first + i]);
      if (!IsStableDenominator(f, b.orders.nf)) return false;
    }
    return true;
  }

  /// Replaces the poles of each estimated denominator in `free` with perturbed ones (PerturbPoles),
  /// and the other free entries by delta·scale·U(−1, 1).
  void Perturb(std::vector<double>& free, const std::vector<double>& scales, double delta, Uniform& rng) const;

 private:
  static constexpr int kMaxOrder = 50;  // ValidateOeOrders' bound; sizes Stable's buffer

  struct Block {
    bool linear = false;
    const Nonlinearity* nonlinearity = nullptr;
    bool unit_slope = false;
    OeOrders orders;
    bool unit_gain = false, frozen = false;
    std::vector<double> frozen_theta;
    int full_offset = 0, full_size = 0, free_offset = 0, free_size = 0;
  };

  void Add(Block b);

  template <typename T>
  static void ExpandLinear(const Block& b, const T* in, T* out) {
    const OeOrders& o = b.orders;
    if (b.frozen) {
      for (int i = 0; i < b.full_size; ++i) out[i] = T(b.frozen_theta[i]);
      return;
    }
    if (!b.unit_gain) {
      std::copy(in, in + b.full_size, out);
      return;
    }
    // b_nb = F(1) − Σ_{j<nb} b_j, so that B(1)/F(1) = 1.
    const T* f = in + o.nb - 1;
    T last(1.0);
    for (int i = 0; i < o.nf; ++i) {
      out[o.nb + i] = f[i];
      last += f[i];
    }
    for (int j = 0; j < o.nb - 1; ++j) {
      out[j] = in[j];
      last -= in[j];
    }
    out[o.nb - 1] = last;
  }

  // The parameter that the unit mean slope determines: pwlinear's last y-value, poly's c_1,
  // sigmoid's linear term l.
  static int DerivedIndex(const Nonlinearity& n) {
    return n.kind() == NonlinearityKind::kPiecewiseLinear ? n.num_parameters() - 1 : 1;
  }

  // (f(hi) − f(lo))/(hi − lo) = 1, solved for the derived parameter. f is linear in it, with
  // coefficient 1 (pwlinear's y_N at hi, and not at lo) or x (poly's c_1, sigmoid's l), so
  // evaluating f with it set to 0 gives the rest.
  template <typename T>
  static void ExpandUnitSlope(const Nonlinearity& n, const T* in, T* out) {
    const double lo = n.range_lo(), hi = n.range_hi();
    const int size = n.num_parameters(), derived = DerivedIndex(n);
    for (int i = 0, j = 0; i < size; ++i) out[i] = i == derived ? T(0.0) : in[j++];
    const T rest = (n.Evaluate(out, hi) - n.Evaluate(out, lo)) / (hi - lo);
    if (n.kind() == NonlinearityKind::kPiecewiseLinear) {
      out[derived] = (T(1.0) - rest) * (hi - lo);  // y_N enters f(hi) with weight 1
    } else {
      out[derived] = T(1.0) - rest;
    }
  }

  std::vector<Block> blocks_;
  int num_full_ = 0, num_free_ = 0;
};

}  // namespace derrick::identification::internal
