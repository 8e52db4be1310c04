#include "derrick/loop/controller_factory.h"

#include "derrick/input_error.h"

namespace derrick::loop {

template BasicLoopController<double> MakeController(const GainValues<double>&, const LoopContext&);

BasicLoopController<double> MakeLoopController(const ControllerConfig& config, const LoopContext& context) {
  return MakeController(GainValues<double>(config), context);
}

lti::TransferFunction LoopShapingPlant(const ControllerConfig& s, const LoopContext& c) {
  const std::string plant = GainValues<double>(s).String("plant", "design");
  if (plant == "stf1_c1") return control::PrototypeStf1C1();
  if (plant == "stf1_c2") return control::PrototypeStf1C2();
  if (plant == "file") {
    // Read by the job layer (an identified model in a models.json), so that a bad file fails when
    // the job is read, not when a case starts.
    if (!s.design_plant) throw InputError("controller '" + s.label + "': plant = \"file\" has no design plant loaded");
    return *s.design_plant;
  }
  if (c.kind == LoopKind::kVertical) {
    const auto hoist = DesignHoist(c);
    const model::HookLoad<double> l = hoist.motion().LoadAt(0.0);
    const double per_torque = hoist.motion().hook().lines * hoist.gear_ratio() / l.drum.radius;
    return lti::TransferFunction(lti::Coefficients({-per_torque}),
                                 lti::Coefficients({l.equivalent_mass, c.rig->params.mud_friction}));
  }
  const auto string = DesignString(c);
  return control::RotationalDesignPlant(string.params().ir + string.params().ib, c.rig->params.c_top, 0.0);
}

}  // namespace derrick::loop
