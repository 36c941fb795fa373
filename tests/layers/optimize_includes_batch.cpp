// Must NOT compile: the optimiser sits below config, study, report and batch.
#include "screwprop/batch/manifest.hpp"

int layering_probe() { return 0; }
