#include "derrick/estimators/luenberger_observer.h"

namespace derrick::estimators {

// The double observer is compiled here once, for every program that links the library; other
// scalars are instantiated where they are used.
template class BasicLuenbergerObserver<double>;

}  // namespace derrick::estimators
