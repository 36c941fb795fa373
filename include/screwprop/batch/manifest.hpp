#pragma once
// Batch manifests: read and expanded by the config layer beside the other file readers
// (config/manifest_file.hpp); checked and content-addressed here, in the batch layer, before any case runs.
#include <string>

#include "screwprop/config/manifest_file.hpp"

namespace screwprop {

/// Checks the expanded manifest before any case runs: parameter keys and values, substrate names, study
/// sizes, distributions, the work inside a case (multi-starts, replay samples). Throws ConfigError naming the
/// manifest, the study and the key (manifest_validation.cpp). The problem files it parses go into `parsed`
/// when given (a file already there is not parsed again).
void validate_manifest(const Manifest& m, const ManifestLimits& limits = {}, ParsedProblems* parsed = nullptr);

/// Gives every case its content-addressed id and its list of input files with their hashes (case_inputs.cpp):
/// the hashes of the text m.problems parsed, the files it lacks parsed (and kept) here. Throws ConfigError
/// when a file cannot be read.
void address_cases(Manifest& m);

/// load_manifest, validate_manifest and address_cases: what `screwprop batch` runs on.
Manifest prepare_manifest(const std::string& path, const ManifestLimits& limits = {});

/// A digest of the whole expanded manifest (every case id, in order): equal for two runs exactly when they
/// would compute the same cases. Shards carry it, and merge compares it.
std::string manifest_digest(const Manifest& m);

}  // namespace screwprop
