#pragma once
// Check and maximum payload for many designs at once: a base vehicle and substrate with some numeric keys
// taking one value per design (a sweep's grid, a batch's cases, an uncertainty study's draws, a Python array).
// The scalar functions of check.hpp and payload.hpp are the reference: every batch answer equals theirs for
// the same design (docs/performance.md says how the batched kernel keeps to it).
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "screwprop/model/check.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/payload.hpp"

namespace screwprop {

/// One input that varies across a batch: a problem key ("drive.blade_height") or "substrate.KEY".
struct BatchKey {
  std::string key;
  const VehicleField* vehicle = nullptr;      ///< set for a problem key
  const SubstrateField* substrate = nullptr;  ///< set for a substrate key
  const KeySpec& spec() const { return vehicle ? vehicle->spec : substrate->spec; }
};

/// The batch key of a numeric problem key or "substrate.KEY"; nullopt when there is no such numeric key.
std::optional<BatchKey> batch_key(const std::string& key);

/// n designs: design i is `base` on `substrate` with keys[k] set to values[k][i] (SI).
struct DesignBatch {
  const Vehicle* base = nullptr;
  const Substrate* substrate = nullptr;
  std::span<const BatchKey> keys;
  std::span<const double* const> values;  ///< one array of `size` values per key
  std::size_t size = 0;
  /// false: every design through the scalar functions (the reference the kernel is tested against).
  bool use_kernel = true;

  /// Design i as a vehicle and substrate; false with `why` when a value is outside its key's range.
  bool design(std::size_t i, Vehicle& v, Substrate& s, std::string& why) const;
};

/// What one design of a batch gave.
struct PayloadPoint {
  PayloadResult payload;
  bool invalid = false;  ///< outside the model's domain (a value out of range, a DesignError): see message
  std::string message;
};

/// The failure check of one design of a batch (the fields of CheckResult a map needs).
struct CheckPoint {
  bool invalid = false;
  std::string message;
  bool fails = false;              ///< check_design's verdict (every enabled limit, with the tier)
  double utilization = 0;          ///< U [-]
  double tau_max = 0;              ///< eq 64 [Pa]
  double strength = 0;             ///< eq 65 [Pa]
  double sigma_at_max_shear = 0;   ///< eq 66 [Pa]
  double drive_mass = 0;           ///< m_HD [kg]
  double normal_force = 0;         ///< N per drive, eq 51 [N]
  double motor_torque = 0;         ///< tau per drive, eq 50 [N m]
};

/// How a batch call's designs were answered (docs/performance.md, the fallback rules).
struct BatchStats {
  std::size_t kernel = 0;  ///< decided by the SIMD kernel
  std::size_t scalar = 0;  ///< by the scalar functions: out of the kernel's reach, or undecided by it
};

/// max_payload of designs [first, first + count) of the batch into out[0 .. count). Without the
/// terramechanics tier the SIMD kernel answers (PayloadResult::evaluations then counts its own margin
/// evaluations); every status, maximum payload and utilisation equals the scalar one to rounding.
void payload_batch(const DesignBatch& batch, std::size_t first, std::size_t count, PayloadPoint* out,
                   BatchStats* stats = nullptr);
/// check_design (at each design's own rover.payload) of designs [first, first + count) into out[0 .. count).
void check_batch(const DesignBatch& batch, std::size_t first, std::size_t count, CheckPoint* out,
                 BatchStats* stats = nullptr);

/// Batch answers as plain arrays, one element per design of the call (index 0 is design `first`), for callers
/// that read a few fields and need no per-design struct (a sweep, an array for Python). A null array other
/// than `state` is not written; `messages`, when set, gets (index, message) for each invalid design.
using BatchMessages = std::vector<std::pair<std::size_t, std::string>>;

/// `state` of a column answer for a design outside the model's domain (see `messages`).
inline constexpr unsigned char kInvalidState = 255;

struct PayloadColumns {
  unsigned char* state = nullptr;  ///< the PayloadStatus as its integer, or kInvalidState
  double* max_payload = nullptr;   ///< [kg]; meaningful with status ok (+inf unbounded, 0 infeasible)
  double* utilization = nullptr;   ///< utilization_at_max [-]
  int* evaluations = nullptr;      ///< PayloadResult::evaluations
  BatchMessages* messages = nullptr;
};

struct CheckColumns {
  unsigned char* state = nullptr;  ///< 1 when the design fails (CheckPoint::fails), 0 when it holds, or kInvalidState
  double* utilization = nullptr;
  double* tau_max = nullptr;
  double* strength = nullptr;
  double* sigma_at_max_shear = nullptr;
  double* drive_mass = nullptr;
  double* normal_force = nullptr;
  double* motor_torque = nullptr;
  BatchMessages* messages = nullptr;
};

/// payload_batch into columns: the same answers, written where the kernel puts them.
void payload_batch(const DesignBatch& batch, std::size_t first, std::size_t count, const PayloadColumns& out,
                   BatchStats* stats = nullptr);
/// check_batch into columns: the same answers, written where the kernel puts them.
void check_batch(const DesignBatch& batch, std::size_t first, std::size_t count, const CheckColumns& out,
                 BatchStats* stats = nullptr);

/// The instruction set the kernel runs on this machine now ("AVX3" is AVX-512, "AVX2", "SSE4", ...).
const char* batch_kernel_target();

}  // namespace screwprop
