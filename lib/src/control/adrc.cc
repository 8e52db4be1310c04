#include "derrick/control/adrc.h"

namespace derrick::control {

// The double instantiation of the header's extern template: every user of Adrc<double> links this
// one instead of compiling the class again.
template class Adrc<double>;

}  // namespace derrick::control
