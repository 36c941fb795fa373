#pragma once
// Batch manifests: read by the config layer beside the other file readers (config/manifest_file.hpp).
#include "screwprop/config/manifest_file.hpp"
