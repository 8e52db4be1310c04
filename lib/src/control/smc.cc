#include "derrick/control/smc.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "derrick/model/drum.h"
#include "derrick/model/hook.h"
#include "derrick/model/torsional_string.h"

namespace derrick::control {
namespace {

void CheckRange(const ParameterRange& r, const char* what, bool positive) {
  const bool finite = std::isfinite(r.lower) && std::isfinite(r.upper);
  if (!finite || r.lower > r.upper || (positive && !(r.lower > 0.0)) || (!positive && r.lower < 0.0)) {
    std::ostringstream os;
    os << "SMC uncertainty: the range of " << what << " must satisfy " << (positive ? "0 < " : "0 <= ")
       << "lower <= upper, got [" << r.lower << ", " << r.upper << "]";
    throw InputError(os.str());
  }
}

}  // namespace

SmcUncertainty<double> VerticalSmcUncertaintyFromAlpha(const ParameterRange& alpha) {
  CheckRange(alpha, "alpha", false);
  SmcUncertainty<double> u;
  u.rate_coefficient = alpha.Midpoint();  // (5.45)
  u.rate_bound = alpha.HalfWidth();       // (5.47)
  return u;
}

SmcUncertainty<double> VerticalSmcUncertainty(const ParameterRange& equivalent_mass, double mud_friction) {
  CheckRange(equivalent_mass, "the equivalent mass M", true);
  if (!(mud_friction >= 0.0) || !std::isfinite(mud_friction)) {
    throw InputError("SMC uncertainty: mud friction Kf must be >= 0");
  }
  // (5.42)–(5.44): α = Kf/M falls as M grows.
  return VerticalSmcUncertaintyFromAlpha({mud_friction / equivalent_mass.upper, mud_friction / equivalent_mass.lower});
}

SmcUncertainty<double> RotationalSmcUncertainty(const ParameterRange& a, const ParameterRange& b) {
  CheckRange(a, "a", false);
  CheckRange(b, "b", false);
  SmcUncertainty<double> u;
  u.rate_coefficient = a.Midpoint();      // (5.57)
  u.position_coefficient = b.Midpoint();  // (5.57)
  u.rate_bound = a.HalfWidth();           // (5.59)
  u.position_bound = b.HalfWidth();       // (5.59)
  return u;
}

RotationalSmcRanges RotationalRangesFrom(const ParameterRange& inertia, const ParameterRange& damping,
                                         double stiffness, RangePairing pairing) {
  CheckRange(inertia, "the top-drive inertia Ir", true);
  CheckRange(damping, "the damping C", false);
  if (!(stiffness >= 0.0) || !std::isfinite(stiffness)) throw InputError("SMC uncertainty: stiffness K must be >= 0");
  RotationalSmcRanges r;
  r.b = {stiffness / inertia.upper, stiffness / inertia.lower};
  if (pairing == RangePairing::kThesis) {
    r.a = {damping.lower / inertia.lower, damping.upper / inertia.upper};
    // The thesis's pairing is not an interval bound, so it can come out reversed for other models.
    if (r.a.lower > r.a.upper) std::swap(r.a.lower, r.a.upper);
  } else {
    r.a = {damping.lower / inertia.upper, damping.upper / inertia.lower};
  }
  return r;
}

ParameterRange EquivalentMassRange(const model::RigParams& rig, double pipes_min, double pipes_max, double x) {
  if (!(pipes_min >= 0.0) || pipes_min > pipes_max) {
    throw InputError("EquivalentMassRange: need 0 <= pipes_min <= pipes_max");
  }
  const model::DrumParams<double> drum = model::MakeDrumParams<double>(rig);
  auto mass = [&](double pipes) {
    const model::VerticalMotion<double> motion(model::MakeHookParams<double>(rig, pipes), drum);
    return motion.LoadAt(x).equivalent_mass;
  };
  return {mass(pipes_min), mass(pipes_max)};
}

RotationalSmcRanges RotationalRangesFromRig(const model::RigParams& rig, double pipes_min, double pipes_max,
                                            model::StringConvention convention, RangePairing pairing) {
  if (!(pipes_min >= 1.0) || pipes_min > pipes_max) {
    throw InputError("RotationalRangesFromRig: need 1 <= pipes_min <= pipes_max");
  }
  const model::StringCoefficients lo =
      model::ComputeStringCoefficients(rig, pipes_min, 1, convention, model::InertiaSplit::kThirds);
  const model::StringCoefficients hi =
      model::ComputeStringCoefficients(rig, pipes_max, 1, convention, model::InertiaSplit::kThirds);
  const ParameterRange inertia{std::min(lo.ir, hi.ir), std::max(lo.ir, hi.ir)};
  const ParameterRange damping{std::min(lo.damping, hi.damping), std::max(lo.damping, hi.damping)};
  // K is the same at every pipe count in the thesis convention (the table's k); in the physical
  // convention it varies, and the smallest and largest K bound b together with Ir.
  if (lo.stiffness == hi.stiffness) return RotationalRangesFrom(inertia, damping, lo.stiffness, pairing);
  RotationalSmcRanges r = RotationalRangesFrom(inertia, damping, std::max(lo.stiffness, hi.stiffness), pairing);
  r.b.lower = std::min(lo.stiffness, hi.stiffness) / inertia.upper;
  return r;
}

// The double instantiation of the header's extern template.
template class Smc<double>;

}  // namespace derrick::control
