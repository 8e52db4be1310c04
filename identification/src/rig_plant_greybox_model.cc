// The Jet instantiations of the rig-plant grey-box models live here (greybox_model.h).

#include "derrick/identification/rig_plant_greybox_model.h"

#include "derrick/input_error.h"
#include "derrick/model/drilling_plant.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_plant.h"

namespace derrick::identification {
namespace {

// What every rig plant shares: the rig with the parameters p written into their fields.
struct RigFields {
  model::RigParams rig;
  RigPlantOptions options;
  std::vector<int> fields;  // per parameter: its position in model::ZipRigFields
  GreyBoxSignature sig;

  template <typename T>
  model::BasicRigParams<T> Rig(const T* p) const {
    model::BasicRigParams<T> r = rig.cast<T>();
    int k = 0;
    model::ZipRigFields(r, r, [&](T& field, T&) {
      for (size_t i = 0; i < fields.size(); ++i) {
        if (fields[i] == k) field = p[i];
      }
      ++k;
    });
    return r;
  }
  model::StringOptions String() const {
    model::StringOptions o;
    o.pipes = options.pipes;
    o.elements = options.elements;
    return o;
  }
};

struct HoistGreyBox : RigFields {
  GreyBoxSignature signature() const { return sig; }
  template <typename T>
  model::HoistPlant<T> Plant(const T* p) const {
    return model::MakeHoistPlant<T>(Rig(p), options.pipes, options.ideal_actuators);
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

// ẋ of a plant with a dynamic-size Eigen state, from and into the grey-box model's arrays.
template <class Plant, typename T>
void PlantDerivatives(const Plant& plant, const T* x, const typename Plant::Input& in, T* xdot) {
  const int n = plant.num_states();
  typename Plant::State s(n), ds(n);
  for (int i = 0; i < n; ++i) s[i] = x[i];
  plant.CalcDerivatives(s, in, ds);
  for (int i = 0; i < n; ++i) xdot[i] = ds[i];
}

struct TorsionalGreyBox : RigFields {
  GreyBoxSignature signature() const { return sig; }
  template <typename T>
  model::TorsionalPlant<T> Plant(const T* p) const {
    return model::MakeTorsionalPlant<T, Eigen::Dynamic, T>(Rig(p), String(), {}, options.ideal_actuators);
  }
  template <typename T>
  static model::TorsionalInput<T> Input(const double* u) {
    return {T(u[0]), T(u[1]), T(u[2]), T(u[3])};
  }
  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    PlantDerivatives(Plant(p), x, Input<T>(u), xdot);
  }
  template <typename T>
  void Outputs(const T* x, const double* u, const T* p, T* y) const {
    const model::TorsionalPlant<T> plant = Plant(p);
    const int n = plant.num_states(), e = options.elements;
    typename model::TorsionalPlant<T>::State s(n);
    for (int i = 0; i < n; ++i) s[i] = x[i];
    const model::TorsionalInput<T> in = Input<T>(u);
    const model::BitEndState<T> b = plant.BitEndAt(s, in);
    y[0] = x[3];
    y[1] = x[2 * e + 3];
    y[2] = plant.actuator().Output(x[0], in.motor_command);
    y[3] = b.friction.total;
    y[4] = b.forces.wob;
    y[5] = b.forces.depth_of_cut;
  }
};

struct DrillingGreyBox : RigFields {
  GreyBoxSignature signature() const { return sig; }
  template <typename T>
  model::DrillingPlant<T> Plant(const T* p) const {
    return model::MakeDrillingPlant<T, Eigen::Dynamic, T>(Rig(p), String(), {}, options.ideal_actuators);
  }
  template <typename T>
  static model::DrillingInput<T> Input(const double* u) {
    return {T(u[0]), T(u[1]), T(u[2]), T(u[3]), T(u[4])};
  }
  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    PlantDerivatives(Plant(p), x, Input<T>(u), xdot);
  }
  template <typename T>
  void Outputs(const T* x, const double* u, const T* p, T* y) const {
    const model::DrillingPlant<T> plant = Plant(p);
    const int e = options.elements;
    const model::DrillingInput<T> in = Input<T>(u);
    const model::BitEndState<T> b = plant.bit_end().Evaluate(plant.string(), x + 6, x[3], in.rock_stiffness, in.contact);
    y[0] = x[2];
    y[1] = x[3];
    y[2] = plant.hoist().actuator().Output(x[0], in.drawworks_command);
    y[3] = x[7];
    y[4] = x[2 * e + 7];
    y[5] = plant.top_drive().Output(x[4], in.top_drive_command);
    y[6] = b.friction.total;
    y[7] = b.forces.wob;
    y[8] = b.forces.depth_of_cut;
  }
};

// The signature's parameters and each key's field position, found by address on a double set;
// returns the keys' values on the rig.
std::vector<double> AddKeys(RigFields& m, const std::string& what, const std::vector<std::string>& keys) {
  std::vector<double> values;
  model::RigParams probe = m.rig;
  for (const std::string& key : keys) {
    const model::RigParamEntry* entry = nullptr;
    for (const model::RigParamEntry& e : model::RigParamTable()) {
      if (e.key == key) entry = &e;
    }
    if (!entry) throw InputError(what + " grey-box model: '" + key + "' is not a rig parameter (see [rig.override])");
    int k = 0, found = -1;
    model::ZipRigFields(probe, probe, [&](double& field, double&) {
      if (&field == &(probe.*(entry->member))) found = k;
      ++k;
    });
    for (const auto& q : m.sig.parameters) {
      if (q.name == key) throw InputError(what + " grey-box model: '" + key + "' is named twice");
    }
    m.fields.push_back(found);
    m.sig.parameters.push_back({key, std::string(entry->unit), std::string(entry->meaning),
                                entry->must_be_positive ? PhysicalRange::kPositive : PhysicalRange::kNonNegative});
    values.push_back(probe.*(entry->member));
  }
  return values;
}

template <class Plant>
void AddStates(GreyBoxSignature& sig, const Plant& plant) {
  for (int i = 0; i < plant.num_states(); ++i) sig.states.push_back({plant.StateName(i), plant.StateUnit(i), ""});
}

}  // namespace

RigPlantKind ParseRigPlantKind(const std::string& name) {
  if (name == "hoist") return RigPlantKind::kHoist;
  if (name == "torsional") return RigPlantKind::kTorsional;
  if (name == "drilling") return RigPlantKind::kDrilling;
  throw InputError("unknown rig plant '" + name + "' (expected \"hoist\", \"torsional\" or \"drilling\")");
}

std::string ToString(RigPlantKind kind) {
  switch (kind) {
    case RigPlantKind::kHoist: return "hoist";
    case RigPlantKind::kTorsional: return "torsional";
    case RigPlantKind::kDrilling: return "drilling";
  }
  return "?";
}

std::unique_ptr<GreyBoxModel> MakeRigPlantGreyBoxModel(RigPlantKind kind, const model::RigParams& rig,
                                                       const RigPlantOptions& options,
                                                       const std::vector<std::string>& keys) {
  const std::string what = ToString(kind);
  if (options.elements < 1 || options.elements > 100) throw InputError(what + " grey-box model: elements must be in 1 ... 100");
  RigFields f{rig, options, {}, {}};
  f.sig.name = what;
  const std::vector<double> values = AddKeys(f, what, keys);
  const GreyBoxQuantity wob_out{"wob", "N", "weight on bit (3.33)"};
  const GreyBoxQuantity tob_out{"bit_torque", "N.m", "the bit's friction torque (3.56)"};
  const GreyBoxQuantity doc_out{"depth_of_cut", "m", "per revolution (3.32)"};
  switch (kind) {
    case RigPlantKind::kHoist: {
      HoistGreyBox m{f};
      for (int i = 0; i < 4; ++i) {
        m.sig.states.push_back({model::HoistPlant<double>::StateName(i), model::HoistPlant<double>::StateUnit(i), ""});
      }
      m.sig.inputs = {{"motor_command", "N.m", "the drawworks motor torque command"},
                      {"wob", "N", "weight on bit"},
                      {"disturbance", "N", "external vertical force, positive down"}};
      m.sig.outputs = {{"hook_position", "m", "positive down"}, {"hook_speed", "m/s", "positive down"},
                       {"motor_torque", "N.m", "the actuator's output (3.1)"}};
      return std::make_unique<GreyBoxModelOf<HoistGreyBox>>(std::move(m));
    }
    case RigPlantKind::kTorsional: {
      TorsionalGreyBox m{f};
      AddStates(m.sig, m.Plant(values.data()));
      m.sig.inputs = {{"motor_command", "N.m", "the top-drive motor torque command"},
                      {"hook_speed", "m/s", "positive down: sets the depth of cut (3.32)"},
                      {"rock_stiffness", "Pa", "the rock's intrinsic specific energy (3.22)"},
                      {"disturbance", "N.m", "external torque on the top drive"}};
      m.sig.outputs = {{"top_drive_speed", "rad/s", "the top of the string"},
                       {"bit_speed", "rad/s", "the bit"},
                       {"motor_torque", "N.m", "the actuator's output (3.1)"},
                       tob_out, wob_out, doc_out};
      return std::make_unique<GreyBoxModelOf<TorsionalGreyBox>>(std::move(m));
    }
    case RigPlantKind::kDrilling: {
      DrillingGreyBox m{f};
      AddStates(m.sig, m.Plant(values.data()));
      m.sig.inputs = {{"drawworks_command", "N.m", "the drawworks motor torque command"},
                      {"top_drive_command", "N.m", "the top-drive motor torque command"},
                      {"rock_stiffness", "Pa", "the rock's intrinsic specific energy (3.22)"},
                      {"vertical_disturbance", "N", "external vertical force, positive down"},
                      {"rotational_disturbance", "N.m", "external torque on the top drive"}};
      m.sig.outputs = {{"hook_position", "m", "positive down"},
                       {"hook_speed", "m/s", "positive down"},
                       {"drawworks_torque", "N.m", "the drawworks actuator's output (3.1)"},
                       {"top_drive_speed", "rad/s", "the top of the string"},
                       {"bit_speed", "rad/s", "the bit"},
                       {"top_drive_torque", "N.m", "the top-drive actuator's output (3.1)"},
                       tob_out, wob_out, doc_out};
      return std::make_unique<GreyBoxModelOf<DrillingGreyBox>>(std::move(m));
    }
  }
  throw InputError("unknown rig plant");
}

std::unique_ptr<GreyBoxModel> MakeHoistGreyBoxModel(const model::RigParams& rig, double pipes, bool ideal_actuator,
                                                    const std::vector<std::string>& keys) {
  RigPlantOptions o;
  o.pipes = pipes;
  o.ideal_actuators = ideal_actuator;
  return MakeRigPlantGreyBoxModel(RigPlantKind::kHoist, rig, o, keys);
}

}  // namespace derrick::identification
