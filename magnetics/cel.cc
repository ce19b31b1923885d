// Bulirsch's cel in double precision; the algorithm and its references are in cel.h.
#include "magnetics/cel.h"

namespace capsim::magnetics {

double Cel(double kc, double p, double a, double b) { return CelGeneric<double>(kc, p, a, b); }

}  // namespace capsim::magnetics
