#pragma once
// The lane-wise kernel under payload_batch and check_batch (docs/performance.md): structure of arrays over
// designs, one Highway implementation per instruction set, the best the CPU runs picked at run time.
// Internal to the model library: design_batch.cpp gathers the inputs and sends the lanes the kernel leaves
// undecided to the scalar reference.
#include <cstddef>
#include <cstdint>

namespace screwprop::kernel {

/// The model inputs a lane reads, each an array over the designs of one block (SI).
enum Input : int {
  kBallastDiameter,
  kBladeHeight,
  kPitch,  ///< phi [rad] with fixed_angle, P [m] with fixed_length
  kLength,
  kSinkage,
  kDriveMass,
  kShellThickness,
  kBladeThickness,
  kMaterialDensity,
  kFittingsMass,
  kMuDrive,
  kMuSubstrate,
  kCohesion,
  kFrictionAngle,
  kDensity,
  kPayload,  ///< rover.payload (check only)
  kInputs
};

/// The batch-wide model options, as flags.
struct Options {
  bool fixed_angle = true;      ///< model.pitch_mode = fixed_angle
  bool ballast_reference = true;  ///< model.sinkage_reference = ballast
  bool distributed = true;      ///< model.load_sharing = distributed
  bool paper_criterion = true;  ///< model.failure_criterion = paper
  bool shell_mass = false;      ///< drive.mass_model = shell
  /// Bit k set: input k holds one value for the whole call (its terms are worked out once, not per lane).
  unsigned uniform = 0;
};

/// Every block holds a multiple of this many designs (the widest vector, AVX-512's 8 doubles).
inline constexpr std::size_t kBlockMultiple = 8;

/// What a lane decided: the scalar codes of PayloadStatus it can give, or `undecided` (scalar path).
enum Code : int { kOk = 0, kInfeasible = 1, kUnbounded = 2, kUndecided = 3 };

struct PayloadLanes {
  double* code;         ///< a Code
  double* max_payload;  ///< [kg]
  double* utilization;  ///< U at the maximum payload [-]
  double* evaluations;  ///< margin evaluations of the lane
};

/// A null array other than `code` and `fails` is not written.
struct CheckLanes {
  double* code;  ///< kOk or kUndecided
  double* fails;  ///< 1 when margin >= 0
  double* utilization;
  double* tau_max;
  double* strength;
  double* sigma_at_max_shear;
  double* drive_mass;
  double* normal_force;
  double* motor_torque;
};

/// Maximum payload of designs [0, n) of `in` (n a multiple of kBlockMultiple).
void payload_lanes(const Options& opt, const double* const* in, std::size_t n, const PayloadLanes& out);
/// Failure check at kPayload of designs [0, n).
void check_lanes(const Options& opt, const double* const* in, std::size_t n, const CheckLanes& out);
/// The name of the instruction set the dispatch picks now ("AVX3", "AVX2", "SSE4", ...).
const char* dispatch_target_name();

}  // namespace screwprop::kernel
