#include "derrick/model/drilling_plant.h"

namespace derrick::model {

// The double instantiation of the header's extern template: every user of DrillingPlant<double> links this one
// instead of compiling the class again.
template class DrillingPlant<double>;

}  // namespace derrick::model
