#include "sratrl/sim/numeric.h"

namespace sratrl::sim {

double LibmPow(double x, double y) { return std::pow(x, y); }

}  // namespace sratrl::sim
