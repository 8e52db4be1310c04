#include "derrick/control/cpid.h"

namespace derrick::control {

// The double instantiation of the header's extern template: every user of Cpid<double> links this
// one instead of compiling the class again.
template class Cpid<double>;

}  // namespace derrick::control
