#include "derrick/model/torsional_plant.h"

namespace derrick::model {

// The double instantiation of the header's extern template: every user of TorsionalPlant<double> links this one
// instead of compiling the class again.
template class TorsionalPlant<double>;

}  // namespace derrick::model
