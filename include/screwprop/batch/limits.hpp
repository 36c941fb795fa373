#pragma once
// The bounds of a batch: every loop a manifest or a command line can make long has a cap, so a typo is an
// error at load (exit 2, naming the limit) and not hours of work or an allocation the machine cannot give.
#include <cstddef>

namespace screwprop {

inline constexpr int kMaxJobs = 1024;                             ///< -j
inline constexpr int kMaxStarts = 10000;                          ///< optimize.starts of a problem in a batch
inline constexpr std::size_t kMaxSweepPoints = 10'000'000;        ///< points of one sweep case
inline constexpr long kMaxReplaySamples = 10'000'000;             ///< duration / output_interval of one replay
inline constexpr int kMaxUncertaintySamples = 10'000'000;         ///< uncertainty.samples
inline constexpr double kMaxCoefficientOfVariation = 10;          ///< cv of a distribution
inline constexpr int kMaxRedraws = 100;                           ///< draws in a row outside the domain, per sample
inline constexpr double kMaxRejectionRate = 0.2;                  ///< rejected / all draws of an uncertainty case
inline constexpr double kDefaultCaseTimeout = 3600;               ///< --case-timeout [s]

}  // namespace screwprop
