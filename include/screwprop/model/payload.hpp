#pragma once
// Maximum payload of a design on a substrate, and the blade-force capacity N_fail(W) (docs/model.md §4).
#include <optional>
#include <string>
#include <string_view>

#include "screwprop/model/check.hpp"

namespace screwprop {

enum class PayloadStatus {
  ok,          ///< a finite maximum payload was found
  infeasible,  ///< the substrate fails already with no payload
  unbounded,   ///< no failure at any payload (compression strengthens faster than shear grows)
  buried,      ///< tier: the empty rover already sinks its bearing cylinder 2R deep (docs/model.md §9.1)
  immobile,    ///< tier: the empty rover cannot give the thrust it needs at any slip (docs/model.md §9.4)
};
std::string_view status_name(PayloadStatus s);

/// The limit that decides the maximum payload (docs/model.md §9.5).
enum class PayloadLimit {
  none,      ///< unbounded
  element,   ///< the substrate element between two blades fails (U = 1, eq 64-66)
  bearing,   ///< the contact pressure reaches the bearing capacity (U_b = 1)
  slip,      ///< the operating slip reaches model.max_slip
  buried,    ///< the bearing cylinder is sunk 2R deep
  immobile,  ///< the required thrust reaches F(1)
};
std::string_view limit_name(PayloadLimit l);

/// The first window of payloads that hold every limit when the empty rover fails (docs/model.md §9.5,
/// "Payload windows"): more weight can give more traction, or press an element that the fixed blade forces of a
/// light drive break. Found by a scan of [0, scan_top] at `resolution` and refined by bisection on "every limit
/// holds" to kWindowTolerance relative, so a window narrower than the resolution can be missed (said so).
struct PayloadWindow {
  bool found = false;              ///< a payload in [0, scan_top] holds every limit
  double lower = 0;                ///< window_min_payload_kg: the lowest payload from which every limit holds
  double upper = 0;                ///< window_max_payload_kg: the top of that window (its holding side)
  bool open_above = false;         ///< every limit still holds at scan_top: upper = scan_top is the scan's end
  PayloadLimit limit_below = PayloadLimit::element;  ///< what fails just below `lower`
  PayloadLimit limit_above = PayloadLimit::none;     ///< what fails just above `upper` (none when open_above)
  bool more_windows = false;       ///< a payload above the window, within the scan, holds every limit again
  double scan_top = 0;             ///< [kg]
  double resolution = 0;           ///< the scan's step [kg]
};

/// The scan's number of steps and the refinement's relative tolerance.
inline constexpr int kWindowScanSteps = 200;
inline constexpr double kWindowTolerance = 1e-9;

struct PayloadResult {
  PayloadStatus status = PayloadStatus::ok;
  double max_payload = 0;       ///< m_cc* [kg]; meaningful only with status ok
  double utilization_at_max = 0;  ///< U at m_cc* (1 to the root tolerance) [-]
  int evaluations = 0;          ///< failure-check evaluations spent
  // The terramechanics tier (set when any of its options is on):
  bool tier = false;                           ///< made by the tier's search (docs/model.md §9.5)
  PayloadLimit limit = PayloadLimit::element;  ///< what binds at m_cc* (or fails at 0 when infeasible)
  std::string reason;                          ///< why, for infeasible, buried and immobile
  std::optional<CheckResult> at_max;           ///< the tier's check at m_cc* (every limit's value there)
  std::optional<PayloadWindow> window;         ///< set by add_payload_window for a rover that fails empty
};

/// Absolute floor of the payload root tolerance [kg]; the relative part is 4 machine epsilons.
inline constexpr double kPayloadTolerance = 1e-12;
/// Masses above this count as unbounded where no closed-form test exists [kg].
inline constexpr double kUnboundedPayload = 1e7;

/// The largest m_cc >= 0 with U < 1 on all of [0, m_cc] -- and, with the terramechanics tier, every enabled
/// limit of docs/model.md §9.5 holding there. Ignores v.rover.payload.
PayloadResult max_payload(const Vehicle& v, const Substrate& sub);
PayloadResult max_payload(const Geometry& g, const Vehicle& v, const Substrate& sub);

/// Whether every limit holds at payload m_cc, and if not, the first that fails (the order of §9.5: element,
/// bearing, slip, immobile; buried before all). Ignores v.rover.payload.
std::optional<PayloadLimit> failing_limit_at(const Vehicle& v, const Substrate& sub, double payload);

/// The first payload window of a rover whose empty state fails (status infeasible or immobile), scanned on
/// [0, scan_top]; nullopt for the other statuses (ok starts its window at 0; a buried empty rover only sinks
/// deeper with more weight).
std::optional<PayloadWindow> payload_window(const Vehicle& v, const Substrate& sub, double scan_top);

/// The default top of the window scan: 100 x the empty rover's mass [kg].
double default_window_scan_top(const Vehicle& v);

/// Whether r's status calls for a payload window: the empty rover fails (infeasible or immobile).
bool wants_window(const PayloadResult& r);

/// Fills r.window when wants_window(r) (see payload_window).
void add_payload_window(PayloadResult& r, const Vehicle& v, const Substrate& sub, double scan_top);

/// The motor torque per drive the rover needs at the result's maximum payload (eq 50; with the tier, with its
/// thrust, docs/model.md §9.3) [N m]; nullopt unless the result is ok.
std::optional<double> motor_torque_at_max(const Vehicle& v, const Substrate& sub, const PayloadResult& r);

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
