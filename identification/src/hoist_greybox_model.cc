// The Jet instantiation of the hoist grey-box model lives here (greybox_model.h).

#include "derrick/identification/hoist_greybox_model.h"

#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"

namespace derrick::identification {
namespace {

struct HoistGreyBox {
  model::RigParams rig;
  double pipes;
  bool ideal;
  std::vector<int> fields;  // per parameter: its position in model::ZipRigFields
  GreyBoxSignature sig;

  GreyBoxSignature signature() const { return sig; }

  template <typename T>
  model::HoistPlant<T> Plant(const T* p) const {
    model::BasicRigParams<T> r = rig.cast<T>();
    int k = 0;
    model::ZipRigFields(r, r, [&](T& field, T&) {
      for (size_t i = 0; i < fields.size(); ++i) {
        if (fields[i] == k) field = p[i];
      }
      ++k;
    });
    return model::MakeHoistPlant<T>(r, pipes, ideal);
  }

  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    const model::HoistPlant<T> plant = Plant(p);
    typename model::HoistPlant<T>::State s, ds;
    for (int i = 0; i < 4; ++i) s[i] = x[i];
    plant.CalcDerivatives(s, model::HoistInput<T>{T(u[0]), T(u[1]), T(u[2])}, ds);
    for (int i = 0; i < 4; ++i) xdot[i] = ds[i];
  }

  template <typename T>
  void Outputs(const T* x, const double* u, const T* p, T* y) const {
    y[0] = x[2];
    y[1] = x[3];
    y[2] = Plant(p).actuator().Output(x[0], T(u[0]));
  }
};

}  // namespace

std::unique_ptr<GreyBoxModel> MakeHoistGreyBoxModel(const model::RigParams& rig, double pipes, bool ideal_actuator,
                                                    const std::vector<std::string>& keys) {
  HoistGreyBox m{rig, pipes, ideal_actuator, {}, {}};
  m.sig.name = "hoist";
  for (int i = 0; i < 4; ++i) {
    m.sig.states.push_back({model::HoistPlant<double>::StateName(i), model::HoistPlant<double>::StateUnit(i), ""});
  }
  m.sig.inputs = {{"motor_command", "N.m", "the drawworks motor torque command"},
                  {"wob", "N", "weight on bit"},
                  {"disturbance", "N", "external vertical force, positive down"}};
  m.sig.outputs = {{"hook_position", "m", "positive down"}, {"hook_speed", "m/s", "positive down"},
                   {"motor_torque", "N.m", "the actuator's output (3.1)"}};
  // Each key's position in ZipRigFields, found by address on a double set.
  model::RigParams probe = rig;
  for (const std::string& key : keys) {
    const model::RigParamEntry* entry = nullptr;
    for (const model::RigParamEntry& e : model::RigParamTable()) {
      if (e.key == key) entry = &e;
    }
    if (!entry) throw InputError("hoist grey-box model: '" + key + "' is not a rig parameter (see [rig.override])");
    int k = 0, found = -1;
    model::ZipRigFields(probe, probe, [&](double& field, double&) {
      if (&field == &(probe.*(entry->member))) found = k;
      ++k;
    });
    for (const auto& q : m.sig.parameters) {
      if (q.name == key) throw InputError("hoist grey-box model: '" + key + "' is named twice");
    }
    m.fields.push_back(found);
    m.sig.parameters.push_back({key, std::string(entry->unit), std::string(entry->meaning)});
  }
  return std::make_unique<GreyBoxModelOf<HoistGreyBox>>(std::move(m));
}

}  // namespace derrick::identification
