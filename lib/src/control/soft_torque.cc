#include "derrick/control/soft_torque.h"

namespace derrick::control {

// The double instantiation of the header's extern template: every user of SoftTorqueController<double> links this
// one instead of compiling the class again.
template class SoftTorqueController<double>;

}  // namespace derrick::control
