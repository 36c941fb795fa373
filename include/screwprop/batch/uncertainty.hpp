#pragma once
// Reliability of a design under uncertain substrate and contact properties: sample c, phi_F, rho, mu1, mu2
// from stated distributions (seeded, platform-independent), take each sample's maximum payload, and read off
// the probability of substrate failure against payload and the payload that holds with a stated reliability.
#include <atomic>
#include <string>
#include <vector>

#include "screwprop/batch/manifest.hpp"
#include "screwprop/model/parameters.hpp"

namespace screwprop {

struct ReliabilityResult {
  double nominal_payload = 0;          ///< m* at the nominal properties [kg]
  std::vector<double> sample_payloads;  ///< m* per sample, sorted; 0 for a sample that fails empty, inf unbounded
  int rejected = 0;                     ///< draws outside the model's domain, drawn again
  int no_motion = 0;                    ///< draws the model rejects (DesignError, e.g. a self-locking helix): payload 0
  double reliable_payload = 0;          ///< payloads below this have P(failure) <= 1 - reliability [kg]
  double probability_at_nominal = 0;    ///< P(failure) at the nominal maximum payload
  /// P(failure) at a payload: the fraction of samples whose maximum payload is at or below it.
  double probability_of_failure(double payload) const;
};

/// Draws outside the model's domain (negative cohesion, a friction angle outside (0, 90 deg), ...) are drawn
/// again, at most kMaxRedraws times in a row; a study whose rejected draws exceed kMaxRejectionRate of all
/// draws throws std::runtime_error naming the rate (its numbers would describe the redraw rule, not the
/// spread). A draw the model rejects with DesignError counts as no motion (payload 0); any other exception
/// propagates. `cancel`, when given and set, stops the study between two draws (std::runtime_error).
ReliabilityResult reliability_study(const Vehicle& v, const Substrate& s, const UncertaintySpec& spec,
                                    const std::atomic<bool>* cancel = nullptr);

/// CSV: payload_kg, probability_of_failure over 0 .. 1.5 x the largest finite sample, 201 rows.
std::string reliability_csv(const ReliabilityResult& r);

}  // namespace screwprop
