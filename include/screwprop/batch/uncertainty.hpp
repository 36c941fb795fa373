#pragma once
// Reliability of a design under uncertain substrate and contact properties: sample c, phi_F, rho, mu1, mu2
// from stated distributions (seeded, platform-independent; Monte Carlo or Latin hypercube), take each sample's
// maximum payload, and read off the probability of substrate failure against payload, the payload that holds
// with a stated reliability, and which property's scatter the payload's scatter comes from (Sobol indices).
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "screwprop/batch/manifest.hpp"
#include "screwprop/model/parameters.hpp"
#include "screwprop/optimize/property_sample.hpp"

namespace screwprop {

/// The share of Var(m*) one property's scatter explains alone (first order) and with all its interactions
/// (total), by pick-freeze on two independent samples A and B (docs/batch.md "Uncertainty studies").
struct SobolIndex {
  std::string property;
  double first_order = 0;  ///< S_i (Saltelli 2010)
  double total = 0;        ///< S_Ti (Jansen 1999)
};

struct ReliabilityResult {
  double nominal_payload = 0;          ///< m* at the nominal properties [kg]
  std::vector<double> sample_payloads;  ///< m* per sample, sorted; 0 for a sample that fails empty, inf unbounded
  std::vector<PropertyValues> inputs;   ///< the draws, in draw order (SI)
  std::vector<double> draw_payloads;    ///< m* per draw, in draw order
  int rejected = 0;                     ///< Monte Carlo draws outside the model's domain, drawn again
  double truncated_mass = 0;            ///< Latin hypercube: the probability outside the model's domain, cut off
  int no_motion = 0;                    ///< draws the model rejects (DesignError, e.g. a self-locking helix): payload 0
  double reliable_payload = 0;          ///< payloads below this have P(failure) <= 1 - reliability [kg]
  double probability_at_nominal = 0;    ///< P(failure) at the nominal maximum payload
  /// Per uncertain property, in the order of kUncertainProperties; empty unless spec.sobol. Nullopt when a
  /// sample's m* is not finite (an unbounded draw) or m* does not vary: the variance has no meaning then.
  std::optional<std::vector<SobolIndex>> sobol;
  /// P(failure) at a payload: the fraction of samples whose maximum payload is at or below it.
  double probability_of_failure(double payload) const;
};

/// Draws outside the model's domain (negative cohesion, a friction angle outside (0, 90 deg), ...) are drawn
/// again (Monte Carlo) at most kMaxRedraws times in a row, or cut off the distributions (Latin hypercube); a
/// study whose rejected draws (or truncated probability) exceed kMaxRejectionRate throws std::runtime_error
/// naming the rate (its numbers would describe the redraw rule, not the spread). A draw the model rejects with
/// DesignError counts as no motion (payload 0); any other exception propagates. `cancel`, when given and set,
/// stops the study between two chunks of draws (std::runtime_error). With spec.sobol a second independent
/// sample B (the seed's derived stream 2) and one pick-freeze sample per uncertain property are evaluated too.
ReliabilityResult reliability_study(const Vehicle& v, const Substrate& s, const UncertaintySpec& spec,
                                    const std::atomic<bool>* cancel = nullptr);

/// First-order (Saltelli 2010) and total (Jansen 1999) Sobol indices from f(A), f(B) and, per input i, f(A_B^i)
/// (A with column i taken from B): S_i = mean(f_B (f_ABi - f_A)) / V, S_Ti = mean((f_A - f_ABi)^2) / (2 V), V the
/// variance of f_A and f_B pooled. Nullopt when a value is not finite or V = 0.
std::optional<std::vector<std::pair<double, double>>> sobol_indices(const std::vector<double>& f_a, const std::vector<double>& f_b,
                                                                   const std::vector<std::vector<double>>& f_ab);

/// CSV: payload_kg, probability_of_failure over 0 .. 1.5 x the largest finite sample, 201 rows.
std::string reliability_csv(const ReliabilityResult& r);

/// CSV of every draw: draw, cohesion_pa, friction_angle_deg, density_kgm3, mu_drive, mu_substrate,
/// max_payload_kg (inf for an unbounded draw).
std::string samples_csv(const ReliabilityResult& r);

}  // namespace screwprop
