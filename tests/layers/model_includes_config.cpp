// Must NOT compile: the model is the lowest layer and cannot see the config layer's headers.
// Built only by the ctest `layers.model_cannot_include_config` (WILL_FAIL), never by the default build.
#include "screwprop/config/errors.hpp"

int layering_probe() { return 0; }
