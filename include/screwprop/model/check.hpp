#pragma once
// One full evaluation of a design on a substrate at its payload: what `screwprop check` prints.
#include <stdexcept>
#include <string>
#include <vector>

#include "screwprop/model/geometry.hpp"
#include "screwprop/model/parameters.hpp"
#include "screwprop/model/steady_state.hpp"
#include "screwprop/model/stress.hpp"

namespace screwprop {

/// A design outside the model's domain (buried drive, self-locking helix, ...). The message says why.
class DesignError : public std::runtime_error {
 public:
  /// `key`: the config key at fault ("" when none is); what() is "key: message".
  DesignError(std::string key, std::string message)
      : std::runtime_error(key.empty() ? message : key + ": " + message), key_(std::move(key)), detail_(std::move(message)) {}
  const std::string& key() const { return key_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string key_, detail_;
};

struct CheckResult {
  Geometry geometry;
  double drive_mass = 0;          ///< m_HD from the drive-mass model [kg]
  SteadyState steady;
  ElementStressesT<double> element;
  PrincipalStresses principal;
  double tau_max = 0;             ///< eq 64 [Pa]
  double sigma_at_max_shear = 0;  ///< eq 66 [Pa]
  double strength = 0;            ///< eq 65 (as corrected) [Pa]
  double utilization = 0;         ///< U = tau_max / strength [-]
  bool fails = false;             ///< U >= 1 or strength <= 0
};

/// Inputs that are finite but so large or so small that the model's products overflow or underflow: the keys
/// (problem keys, and "substrate.KEY" for the substrate's) whose |value| exceeds 1e100 or is below 1e-100.
std::vector<std::string> extreme_inputs(const Vehicle& v, const Substrate& sub);

/// Throws DesignError for a non-finite intermediate `what` of the model: every result is finite or is a
/// status, never a verdict drawn from a NaN. Names the extreme inputs (the first one as the key), or all of
/// the vehicle's and substrate's inputs when none stands out.
[[noreturn]] void throw_non_finite(const std::string& what, const Vehicle& v, const Substrate& sub);

/// Throws DesignError when the vehicle is outside the model's domain.
void require_valid(const Vehicle& v);

/// The geometry of a valid vehicle (throws DesignError otherwise).
Geometry valid_geometry(const Vehicle& v);

/// Steady state, stress tensor and failure check at the vehicle's payload (docs/model.md §2–4).
CheckResult check_design(const Vehicle& v, const Substrate& sub);

/// The same for a geometry already computed (hot path of the payload search).
CheckResult check_design(const Geometry& g, const Vehicle& v, const Substrate& sub);

}  // namespace screwprop
