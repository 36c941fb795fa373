// Must NOT compile: no library area may include the command line's headers.
#include "screwprop/cli/commands.hpp"

int layering_probe() { return 0; }
