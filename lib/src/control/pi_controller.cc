#include "derrick/control/pi_controller.h"

namespace derrick::control {

// The double instantiation of the header's extern template: every user of PiController<double> links this
// one instead of compiling the class again.
template class PiController<double>;

}  // namespace derrick::control
