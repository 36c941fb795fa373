// Must compile: the control for the probes beside it (an area sees its own headers).
#include "screwprop/model/check.hpp"

int layering_probe() { return 0; }
