#include "derrick/lti/discrete_filter.h"

namespace derrick::lti {

// The double instantiation is compiled once here; Jet instantiations happen where they are used.
template class DiscreteFilter<double>;

}  // namespace derrick::lti
