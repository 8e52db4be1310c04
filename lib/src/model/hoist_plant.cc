#include "derrick/model/hoist_plant.h"

namespace derrick::model {

// The double instantiation of the header's extern template: every user of HoistPlant<double> links this one
// instead of compiling the class again.
template class HoistPlant<double>;

}  // namespace derrick::model
