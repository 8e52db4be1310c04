#pragma once

#include <memory>
#include <string>
#include <utility>

#include "derrick/control/loop_input.h"

namespace derrick::loop {

/// A speed-loop controller of any type behind one interface, for jobs that choose the controller
/// at run time (CPID, ADRC, LSC, FEL1, FEL2, SMC, PI, soft torque). One virtual call per controller
/// sample, nothing per plant step. The library's controllers stay templated on the scalar; this
/// wrapper holds one instantiation: double for simulate, a Jet for tune (which differentiates the
/// closed loop with respect to the gains).
template <typename T>
class BasicLoopController final {
 public:
  BasicLoopController() = default;
  template <class Controller>
  BasicLoopController(std::string name, Controller controller)
      : name_(std::move(name)), impl_(std::make_unique<Model<Controller>>(std::move(controller))) {}

  explicit operator bool() const { return impl_ != nullptr; }
  T Update(const control::LoopInput<T>& in) { return impl_->Update(in); }
  void Reset() { impl_->Reset(); }
  const std::string& name() const { return name_; }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual T Update(const control::LoopInput<T>& in) = 0;
    virtual void Reset() = 0;
  };
  template <class Controller>
  struct Model final : Concept {
    explicit Model(Controller c) : controller(std::move(c)) {}
    T Update(const control::LoopInput<T>& in) override { return controller.Update(in); }
    void Reset() override { controller.Reset(); }
    Controller controller;
  };
  std::string name_;
  std::unique_ptr<Concept> impl_;
};

using AnyLoopController = BasicLoopController<double>;

}  // namespace derrick::loop
