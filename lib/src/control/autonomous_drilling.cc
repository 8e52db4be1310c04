#include "derrick/control/autonomous_drilling.h"

// The laws are header templates so that ceres::Jet instantiates them where it is used; the double
// instantiations are compiled once here.
namespace derrick::control {

template class RopMode<double>;
template class WobMode<double>;
template class DeltaPMode<double>;
template class TorqueMode<double>;
template class AutonomousDriller<double>;
template class PrototypeRopMode<double>;
template class PrototypeWobMode<double>;

}  // namespace derrick::control
