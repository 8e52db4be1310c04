#include "block_parameterization.h"

#include <string>
#include <utility>

#include "derrick/check.h"

namespace derrick::identification::internal {

void Parameterization::AddNonlinear(const Nonlinearity& n, bool unit_slope) {
  Block b;
  b.linear = false;
  b.nonlinearity = &n;
  b.unit_slope = unit_slope && AbsorbsAffine(n.kind());
  b.full_size = n.num_parameters();
  b.free_size = b.full_size;
  if (b.unit_slope) b.free_size -= 1;  // see ExpandUnitSlope
  Add(b);
}

void Parameterization::AddPlain(int n) {
  Block b;
  b.full_size = n;
  b.free_size = n;
  Add(b);
}

void Parameterization::AddLinear(const OeOrders& o, bool unit_gain, bool frozen, const std::vector<double>& theta) {
  // Every front door validates the orders; Stable's buffer relies on it.
  DERRICK_CHECK(o.nf >= 0 && o.nf <= kMaxOrder, "a linear block with nf = " + std::to_string(o.nf));
  DERRICK_CHECK(static_cast<int>(theta.size()) == o.num_parameters(),
                std::to_string(theta.size()) + " coefficients for a linear block of " +
                    std::to_string(o.num_parameters()));
  Block b;
  b.linear = true;
  b.orders = o;
  b.unit_gain = unit_gain && !frozen;
  b.frozen = frozen;
  b.frozen_theta = theta;
  b.full_size = o.num_parameters();
  b.free_size = frozen ? 0 : b.full_size - (b.unit_gain ? 1 : 0);
  Add(b);
}

std::vector<double> Parameterization::Compress(const std::vector<double>& full) const {
  DERRICK_CHECK(static_cast<int>(full.size()) == num_full_,
                std::to_string(full.size()) + " entries for a packed θ of " + std::to_string(num_full_));
  std::vector<double> free;
  for (const Block& b : blocks_) {
    const double* in = full.data() + b.full_offset;
    if (b.linear) {
      if (b.frozen) continue;
      const OeOrders& o = b.orders;
      free.insert(free.end(), in, in + o.nb - (b.unit_gain ? 1 : 0));
      free.insert(free.end(), in + o.nb, in + o.nb + o.nf);
    } else if (!b.unit_slope) {
      free.insert(free.end(), in, in + b.full_size);
    } else {
      const int derived = DerivedIndex(*b.nonlinearity);
      for (int i = 0; i < b.full_size; ++i) {
        if (i != derived) free.push_back(in[i]);
      }
    }
  }
  return free;
}

void Parameterization::Perturb(std::vector<double>& free, const std::vector<double>& scales, double delta,
                               Uniform& rng) const {
  for (const Block& b : blocks_) {
    if (b.linear && b.frozen) continue;
    int pole_begin = -1;
    if (b.linear) pole_begin = b.free_offset + b.orders.nb - (b.unit_gain ? 1 : 0);
    for (int i = b.free_offset; i < b.free_offset + b.free_size; ++i) {
      if (pole_begin >= 0 && i >= pole_begin) break;
      free[i] += delta * scales[i] * rng();
    }
    if (pole_begin >= 0) PerturbPoles(free.data() + pole_begin, b.orders.nf, delta, rng);
  }
}

void Parameterization::Add(Block b) {
  b.full_offset = num_full_;
  b.free_offset = num_free_;
  num_full_ += b.full_size;
  num_free_ += b.free_size;
  blocks_.push_back(std::move(b));
}

}  // namespace derrick::identification::internal
