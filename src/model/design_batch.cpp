#include "screwprop/model/design_batch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "model/kernel/batch_kernel.hpp"

namespace screwprop {

std::optional<BatchKey> batch_key(const std::string& key) {
  BatchKey k{key};
  if (key.rfind("substrate.", 0) == 0) {
    for (const auto& f : substrate_fields())
      if (f.spec.key == key.substr(10)) k.substrate = &f;
    if (!k.substrate) return std::nullopt;
    return k;
  }
  for (const auto& f : vehicle_fields())
    if (f.spec.key == key) k.vehicle = &f;
  if (!k.vehicle) return std::nullopt;
  return k;
}

bool DesignBatch::design(std::size_t i, Vehicle& v, Substrate& s, std::string& why) const {
  v = *base;
  s = *substrate;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const double x = values[k][i];
    // The readers' check of a value against its key's range: a file or --set could not give it.
    if (!std::isfinite(x) || !in_range(keys[k].spec(), x)) {
      why = fmt::format("{}: {} and finite (got {})", keys[k].key, range_requirement(keys[k].spec().range), x);
      return false;
    }
    if (keys[k].vehicle) keys[k].vehicle->field(v) = x;
    else keys[k].substrate->set(s, x);
  }
  return true;
}

namespace {

// The scalar reference for one design of a batch.
void payload_scalar(const DesignBatch& batch, std::size_t i, Vehicle& v, Substrate& s, PayloadPoint& p) {
  p = PayloadPoint{};
  if (!batch.design(i, v, s, p.message)) {
    p.invalid = true;
    return;
  }
  try {
    p.payload = max_payload(v, s);
  } catch (const DesignError& e) {
    p.invalid = true;
    p.message = e.what();
  }
}

void check_scalar(const DesignBatch& batch, std::size_t i, Vehicle& v, Substrate& s, CheckPoint& p) {
  p = CheckPoint{};
  if (!batch.design(i, v, s, p.message)) {
    p.invalid = true;
    return;
  }
  try {
    const CheckResult r = check_design(v, s);
    p.fails = !r.limits_hold();
    p.utilization = r.utilization;
    p.tau_max = r.tau_max;
    p.strength = r.strength;
    p.sigma_at_max_shear = r.sigma_at_max_shear;
    p.drive_mass = r.drive_mass;
    p.normal_force = r.steady.normal_force;
    p.motor_torque = r.steady.motor_torque;
  } catch (const DesignError& e) {
    p.invalid = true;
    p.message = e.what();
  }
}

// Which kernel input each batch key feeds, and the base value of every input (docs/performance.md).
struct KernelPlan {
  bool usable = false;
  kernel::Options options;
  double base[kernel::kInputs] = {};
  int source[kernel::kInputs];  ///< the batch key that sets the input, or -1 (the base value)
  /// Per batch key, 1 where the kernel's own domain test is the key's range test (positive and finite: D,
  /// h, L, s), so that a value out of range makes the lane undecided and the scalar path gives the design's
  /// message anyway: the block needs no range loop of its own for that key.
  std::vector<char> kernel_tests_range;
};

KernelPlan kernel_plan(const DesignBatch& batch) {
  KernelPlan plan;
  std::fill(std::begin(plan.source), std::end(plan.source), -1);
  const Vehicle& v = *batch.base;
  const Substrate& sub = *batch.substrate;
  // The tier has no kernel: its whole batch is scalar.
  if (!batch.use_kernel || tier_on(v)) return plan;
  const ModelOptions& o = v.options;
  plan.options = {o.pitch_mode == PitchMode::fixed_angle, o.sinkage_reference == SinkageReference::ballast,
                  o.load_sharing == LoadSharing::distributed, o.failure_criterion == FailureCriterion::paper,
                  v.drive.mass_model == DriveMassModel::shell};
  using namespace kernel;
  const bool fixed_angle = plan.options.fixed_angle;
  double* b = plan.base;
  b[kBallastDiameter] = v.drive.ballast_diameter;
  b[kBladeHeight] = v.drive.blade_height;
  b[kPitch] = fixed_angle ? v.drive.pitch_angle : v.drive.pitch_length;
  b[kLength] = v.drive.length;
  b[kSinkage] = v.drive.sinkage;
  b[kDriveMass] = v.drive.mass;
  b[kShellThickness] = v.drive.shell_thickness;
  b[kBladeThickness] = v.drive.blade_thickness;
  b[kMaterialDensity] = v.drive.material_density;
  b[kFittingsMass] = v.drive.fittings_mass;
  b[kMuDrive] = v.contact.mu_drive;
  b[kMuSubstrate] = v.contact.mu_substrate;
  b[kCohesion] = sub.cohesion;
  b[kFrictionAngle] = sub.friction_angle;
  b[kDensity] = sub.density;
  b[kPayload] = v.rover.payload;
  // A vehicle key is known by the member its field names.
  Vehicle probe = v;
  const std::pair<const double*, int> members[] = {
      {&probe.rover.payload, kPayload},
      {&probe.drive.ballast_diameter, kBallastDiameter},
      {&probe.drive.blade_height, kBladeHeight},
      {&probe.drive.pitch_angle, fixed_angle ? kPitch : -2},
      {&probe.drive.pitch_length, fixed_angle ? -2 : kPitch},
      {&probe.drive.length, kLength},
      {&probe.drive.sinkage, kSinkage},
      {&probe.drive.mass, kDriveMass},
      {&probe.drive.shell_thickness, kShellThickness},
      {&probe.drive.blade_thickness, kBladeThickness},
      {&probe.drive.material_density, kMaterialDensity},
      {&probe.drive.fittings_mass, kFittingsMass},
      {&probe.contact.mu_drive, kMuDrive},
      {&probe.contact.mu_substrate, kMuSubstrate},
      // Inputs of the transient model or of the tier only: no part of check or payload without the tier.
      {&probe.rover.half_track, -2},
      {&probe.rover.yaw_inertia, -2},
      {&probe.drive.inertia, -2},
      {&probe.options.max_slip, -2},
  };
  for (std::size_t k = 0; k < batch.keys.size(); ++k) {
    const BatchKey& key = batch.keys[k];
    int input = -1;
    if (key.vehicle) {
      const double* member = &key.vehicle->field(probe);
      for (const auto& [m, in] : members)
        if (m == member) input = in;
    } else {
      const std::string_view name = key.substrate->spec.key;
      if (name == "cohesion") input = kCohesion;
      else if (name == "friction_angle") input = kFrictionAngle;
      else if (name == "density") input = kDensity;
      else input = -2;  // the Bekker and Janosi values: the tier's
    }
    if (input == -1) return plan;  // a key the kernel does not know (the drawbar pull turns the tier on)
    if (input >= 0) plan.source[input] = static_cast<int>(k);
    // (Prepare in batch_kernel.cpp: every lane with D, h, L or s not positive and finite is undecided)
    const bool tested = input == kBallastDiameter || input == kBladeHeight || input == kLength || input == kSinkage;
    plan.kernel_tests_range.push_back(tested && key.spec().range == KeySpec::Range::positive ? 1 : 0);
  }
  for (int k = 0; k < kInputs; ++k)
    if (plan.source[k] < 0) plan.options.uniform |= 1u << k;
  plan.usable = true;
  return plan;
}

// Designs per block of the kernel's input arrays.
constexpr std::size_t kBlock = 512;
static_assert(kBlock % kernel::kBlockMultiple == 0);

// Marks valid[j] = 0 where src[j] fails its key's range check (keys.cpp in_range, and finite): the range's
// test chosen once per key, not per value.
template <class InRange>
void mark_out_of_range(const double* src, std::size_t n, char* valid, InRange in_range_of) {
  for (std::size_t j = 0; j < n; ++j)
    if (!(std::isfinite(src[j]) && in_range_of(src[j]))) valid[j] = 0;
}

// The same for a lower bound `lo` (v > lo, or v >= lo with `closed`), without branches so that the loop
// vectorises: v > lo and v < inf hold exactly when v is finite and above lo (NaN fails both).
template <bool closed>
void mark_below(const double* src, std::size_t n, char* valid, double lo) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < n; ++j) {
    const double v = src[j];
    valid[j] = static_cast<char>(valid[j] & static_cast<char>((closed ? v >= lo : v > lo) & (v < inf)));
  }
}

void mark_out_of_range(const KeySpec& spec, const double* src, std::size_t n, char* valid) {
  switch (spec.range) {
    case KeySpec::Range::positive: return mark_below<false>(src, n, valid, 0.0);
    case KeySpec::Range::non_negative: return mark_below<true>(src, n, valid, 0.0);
    default: return mark_out_of_range(src, n, valid, [&spec](double v) { return in_range(spec, v); });
  }
}

// Rounds up to the kernel's block multiple.
std::size_t padded_size(std::size_t n) {
  return (n + kernel::kBlockMultiple - 1) / kernel::kBlockMultiple * kernel::kBlockMultiple;
}

// One block's inputs as the kernel reads them, and which designs pass their keys' range checks. The arrays
// hold min(kBlock, the call's padded size) designs, left uninitialised until filled.
struct BlockInputs {
  std::size_t capacity;
  std::unique_ptr<double[]> storage;
  std::unique_ptr<char[]> valid;
  const double* pointers[kernel::kInputs];
  explicit BlockInputs(std::size_t count)
      : capacity(std::min(kBlock, padded_size(count))),
        storage(new double[kernel::kInputs * capacity]),
        valid(new char[capacity]) {
    for (int k = 0; k < kernel::kInputs; ++k) pointers[k] = storage.get() + static_cast<std::size_t>(k) * capacity;
  }
  double* values(int k) { return storage.get() + static_cast<std::size_t>(k) * capacity; }
  // Designs [first, first + n) of the batch; returns n rounded up to kBlockMultiple (padded with the last).
  std::size_t fill(const DesignBatch& batch, const KernelPlan& plan, std::size_t first, std::size_t n) {
    const std::size_t padded = padded_size(n);
    for (int k = 0; k < kernel::kInputs; ++k) {
      double* x = values(k);
      if (plan.source[k] < 0) {
        x[0] = plan.base[k];  // the kernel reads a uniform input from element 0 only
      } else {
        const double* src = batch.values[static_cast<std::size_t>(plan.source[k])] + first;
        if (padded == n) {
          pointers[k] = src;  // a whole block: the kernel reads the key's own array
        } else {
          std::copy(src, src + n, x);
          std::fill(x + n, x + padded, src[n - 1]);
          pointers[k] = x;
        }
      }
    }
    std::fill(valid.get(), valid.get() + n, 1);
    for (std::size_t k = 0; k < batch.keys.size(); ++k)
      if (!plan.kernel_tests_range[k]) mark_out_of_range(batch.keys[k].spec(), batch.values[k] + first, n, valid.get());
    return padded;
  }
};

// Scratch lanes for `columns` outputs of one block (uninitialised).
struct Lanes {
  std::size_t capacity;
  std::unique_ptr<double[]> storage;
  Lanes(std::size_t columns, std::size_t count)
      : capacity(std::min(kBlock, padded_size(count))), storage(new double[columns * capacity]) {}
  double* operator[](std::size_t c) const { return storage.get() + c * capacity; }
};

}  // namespace

const char* batch_kernel_target() { return kernel::dispatch_target_name(); }

void payload_batch(const DesignBatch& batch, std::size_t first, std::size_t count, PayloadPoint* out,
                   BatchStats* stats) {
  Vehicle v;
  Substrate s;
  BatchStats local;
  const KernelPlan plan = kernel_plan(batch);
  if (!plan.usable) {
    for (std::size_t i = 0; i < count; ++i) payload_scalar(batch, first + i, v, s, out[i]);
    local.scalar = count;
  } else {
    BlockInputs in(count);
    const Lanes l(4, count);
    const kernel::PayloadLanes res{l[0], l[1], l[2], l[3]};
    for (std::size_t b0 = 0; b0 < count; b0 += kBlock) {
      const std::size_t n = std::min(kBlock, count - b0);
      const std::size_t padded = in.fill(batch, plan, first + b0, n);
      kernel::payload_lanes(plan.options, in.pointers, padded, res);
      for (std::size_t j = 0; j < n; ++j) {
        PayloadPoint& p = out[b0 + j];
        const int code = static_cast<int>(res.code[j]);
        if (!in.valid[j] || code == kernel::kUndecided) {
          payload_scalar(batch, first + b0 + j, v, s, p);
          ++local.scalar;
          continue;
        }
        ++local.kernel;
        p.invalid = false;
        p.message.clear();
        // (field by field: assigning a whole PayloadResult{} costs more than the kernel's answer)
        p.payload.tier = false;
        p.payload.limit = PayloadLimit::element;
        p.payload.reason.clear();
        p.payload.at_max.reset();
        p.payload.status = code == kernel::kOk ? PayloadStatus::ok
                           : code == kernel::kInfeasible ? PayloadStatus::infeasible
                                                         : PayloadStatus::unbounded;
        p.payload.max_payload = code == kernel::kInfeasible ? 0.0 : res.max_payload[j];
        p.payload.utilization_at_max = res.utilization[j];
        p.payload.evaluations = static_cast<int>(res.evaluations[j]);
      }
    }
  }
  if (stats) {
    stats->kernel += local.kernel;
    stats->scalar += local.scalar;
  }
}

void check_batch(const DesignBatch& batch, std::size_t first, std::size_t count, CheckPoint* out, BatchStats* stats) {
  Vehicle v;
  Substrate s;
  BatchStats local;
  const KernelPlan plan = kernel_plan(batch);
  if (!plan.usable) {
    for (std::size_t i = 0; i < count; ++i) check_scalar(batch, first + i, v, s, out[i]);
    local.scalar = count;
  } else {
    BlockInputs in(count);
    const Lanes l(9, count);
    const kernel::CheckLanes res{l[0], l[1], l[2], l[3], l[4], l[5], l[6], l[7], l[8]};
    for (std::size_t b0 = 0; b0 < count; b0 += kBlock) {
      const std::size_t n = std::min(kBlock, count - b0);
      const std::size_t padded = in.fill(batch, plan, first + b0, n);
      kernel::check_lanes(plan.options, in.pointers, padded, res);
      for (std::size_t j = 0; j < n; ++j) {
        CheckPoint& p = out[b0 + j];
        if (!in.valid[j] || static_cast<int>(res.code[j]) == kernel::kUndecided) {
          check_scalar(batch, first + b0 + j, v, s, p);
          ++local.scalar;
          continue;
        }
        ++local.kernel;
        p.invalid = false;
        p.message.clear();
        p.fails = res.fails[j] != 0;
        p.utilization = res.utilization[j];
        p.tau_max = res.tau_max[j];
        p.strength = res.strength[j];
        p.sigma_at_max_shear = res.sigma_at_max_shear[j];
        p.drive_mass = res.drive_mass[j];
        p.normal_force = res.normal_force[j];
        p.motor_torque = res.motor_torque[j];
      }
    }
  }
  if (stats) {
    stats->kernel += local.kernel;
    stats->scalar += local.scalar;
  }
}

namespace {

void put_payload(const PayloadColumns& out, std::size_t j, PayloadPoint& p) {
  out.state[j] = p.invalid ? kInvalidState : static_cast<unsigned char>(p.payload.status);
  if (out.max_payload) out.max_payload[j] = p.payload.max_payload;
  if (out.utilization) out.utilization[j] = p.payload.utilization_at_max;
  if (out.evaluations) out.evaluations[j] = p.payload.evaluations;
  if (p.invalid && out.messages) out.messages->emplace_back(j, std::move(p.message));
}

void put_check(const CheckColumns& out, std::size_t j, CheckPoint& p) {
  out.state[j] = p.invalid ? kInvalidState : static_cast<unsigned char>(p.fails ? 1 : 0);
  const std::pair<double*, double> fields[] = {
      {out.utilization, p.utilization},   {out.tau_max, p.tau_max},           {out.strength, p.strength},
      {out.sigma_at_max_shear, p.sigma_at_max_shear}, {out.drive_mass, p.drive_mass},
      {out.normal_force, p.normal_force}, {out.motor_torque, p.motor_torque}};
  for (const auto& [column, x] : fields)
    if (column) column[j] = x;
  if (p.invalid && out.messages) out.messages->emplace_back(j, std::move(p.message));
}

}  // namespace

void payload_batch(const DesignBatch& batch, std::size_t first, std::size_t count, const PayloadColumns& out,
                   BatchStats* stats) {
  Vehicle v;
  Substrate s;
  PayloadPoint p;
  BatchStats local;
  const KernelPlan plan = kernel_plan(batch);
  if (!plan.usable) {
    for (std::size_t j = 0; j < count; ++j) {
      payload_scalar(batch, first + j, v, s, p);
      put_payload(out, j, p);
    }
    local.scalar = count;
  } else {
    BlockInputs in(count);
    const Lanes l(4, count);
    for (std::size_t b0 = 0; b0 < count; b0 += kBlock) {
      const std::size_t n = std::min(kBlock, count - b0);
      const std::size_t padded = in.fill(batch, plan, first + b0, n);
      // A whole block goes straight into the caller's arrays; a padded one through the scratch lanes.
      const bool direct = padded == n;
      const kernel::PayloadLanes res{l[0], direct && out.max_payload ? out.max_payload + b0 : l[1],
                                     direct && out.utilization ? out.utilization + b0 : l[2], l[3]};
      kernel::payload_lanes(plan.options, in.pointers, padded, res);
      for (std::size_t j = 0; j < n; ++j) {
        const int code = static_cast<int>(res.code[j]);
        if (!in.valid[j] || code == kernel::kUndecided) {
          payload_scalar(batch, first + b0 + j, v, s, p);
          put_payload(out, b0 + j, p);
          ++local.scalar;
          continue;
        }
        ++local.kernel;
        // (the kernel's max_payload is 0 where infeasible, +inf where unbounded)
        out.state[b0 + j] = static_cast<unsigned char>(code == kernel::kOk           ? PayloadStatus::ok
                                                       : code == kernel::kInfeasible ? PayloadStatus::infeasible
                                                                                     : PayloadStatus::unbounded);
        if (out.evaluations) out.evaluations[b0 + j] = static_cast<int>(res.evaluations[j]);
        if (!direct) {
          if (out.max_payload) out.max_payload[b0 + j] = res.max_payload[j];
          if (out.utilization) out.utilization[b0 + j] = res.utilization[j];
        }
      }
    }
  }
  if (stats) {
    stats->kernel += local.kernel;
    stats->scalar += local.scalar;
  }
}

void check_batch(const DesignBatch& batch, std::size_t first, std::size_t count, const CheckColumns& out,
                 BatchStats* stats) {
  Vehicle v;
  Substrate s;
  CheckPoint p;
  BatchStats local;
  const KernelPlan plan = kernel_plan(batch);
  if (!plan.usable) {
    for (std::size_t j = 0; j < count; ++j) {
      check_scalar(batch, first + j, v, s, p);
      put_check(out, j, p);
    }
    local.scalar = count;
  } else {
    BlockInputs in(count);
    double* const columns[] = {out.utilization, out.tau_max, out.strength, out.sigma_at_max_shear,
                               out.drive_mass, out.normal_force, out.motor_torque};
    constexpr std::size_t kColumns = std::size(columns);
    const Lanes l(2 + kColumns, count);
    for (std::size_t b0 = 0; b0 < count; b0 += kBlock) {
      const std::size_t n = std::min(kBlock, count - b0);
      const std::size_t padded = in.fill(batch, plan, first + b0, n);
      // A whole block goes straight into the caller's arrays; a padded one through the scratch lanes. A
      // column not asked for stays null, and the kernel does not store it.
      const bool direct = padded == n;
      double* to[kColumns];
      for (std::size_t c = 0; c < kColumns; ++c)
        to[c] = !columns[c] ? nullptr : direct ? columns[c] + b0 : l[2 + c];
      const kernel::CheckLanes res{l[0], l[1], to[0], to[1], to[2], to[3], to[4], to[5], to[6]};
      kernel::check_lanes(plan.options, in.pointers, padded, res);
      // Every design's kernel answer in straight (vectorisable) loops, then the scalar path over those the
      // kernel left undecided or whose keys are out of range.
      unsigned char* state = out.state + b0;
      for (std::size_t j = 0; j < n; ++j) state[j] = res.fails[j] != 0 ? 1 : 0;
      if (!direct)
        for (std::size_t c = 0; c < kColumns; ++c)
          if (columns[c]) std::copy(to[c], to[c] + n, columns[c] + b0);
      std::size_t scalar = 0;
      for (std::size_t j = 0; j < n; ++j)
        scalar += (!in.valid[j]) | (res.code[j] == static_cast<double>(kernel::kUndecided));
      if (scalar)
        for (std::size_t j = 0; j < n; ++j)
          if (!in.valid[j] || res.code[j] == static_cast<double>(kernel::kUndecided)) {
            check_scalar(batch, first + b0 + j, v, s, p);
            put_check(out, b0 + j, p);
          }
      local.scalar += scalar;
      local.kernel += n - scalar;
    }
  }
  if (stats) {
    stats->kernel += local.kernel;
    stats->scalar += local.scalar;
  }
}

}  // namespace screwprop
