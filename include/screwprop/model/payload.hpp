#pragma once
// Maximum payload of a design on a substrate, and the blade-force capacity N_fail(W) (docs/model.md §4).
#include <string_view>

#include "screwprop/model/check.hpp"

namespace screwprop {

enum class PayloadStatus {
  ok,          ///< a finite maximum payload was found
  infeasible,  ///< the substrate fails already with no payload
  unbounded,   ///< no failure at any payload (compression strengthens faster than shear grows)
};
std::string_view status_name(PayloadStatus s);

struct PayloadResult {
  PayloadStatus status = PayloadStatus::ok;
  double max_payload = 0;       ///< m_cc* [kg]; meaningful only with status ok
  double utilization_at_max = 0;  ///< U at m_cc* (1 to the root tolerance) [-]
  int evaluations = 0;          ///< failure-check evaluations spent
};

/// Absolute floor of the payload root tolerance [kg]; the relative part is 4 machine epsilons.
inline constexpr double kPayloadTolerance = 1e-12;
/// Masses above this count as unbounded where no closed-form test exists [kg].
inline constexpr double kUnboundedPayload = 1e7;

/// The largest m_cc >= 0 with U < 1 on all of [0, m_cc]. Ignores v.rover.payload.
PayloadResult max_payload(const Vehicle& v, const Substrate& sub);
PayloadResult max_payload(const Geometry& g, const Vehicle& v, const Substrate& sub);

/// The blade forces an element holds under a drive load W (both per drive): U < 1 for N in (lower, upper).
/// The blade force compresses the element along x (eq 54), which narrows Mohr's circle at first, so a
/// weight that alone fails the element can be held once the blades push: `lower` may be above 0.
struct BladeForceWindow {
  bool holds = false;  ///< false: no blade force keeps the element intact under this W
  double lower = 0;    ///< N below which the element fails (0 when it holds at N = 0) [N]
  double upper = 0;    ///< N_fail(W): the blade force at which the element fails by thrust [N]
};

/// The window of blade forces, found on the convex failure margin (docs/model.md §4, N_fail(W)).
/// Used by the transient model's slip regime.
BladeForceWindow blade_force_window(const Geometry& g, double drive_load, const Contact& contact,
                                    const Substrate& sub, FailureCriterion criterion);

}  // namespace screwprop
