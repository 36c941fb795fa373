#include "screwprop/model/design_batch.hpp"

#include <fmt/format.h>

#include <cmath>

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

void payload_batch(const DesignBatch& batch, std::size_t first, std::size_t count, PayloadPoint* out) {
  Vehicle v;
  Substrate s;
  for (std::size_t i = 0; i < count; ++i) {
    PayloadPoint& p = out[i];
    p = PayloadPoint{};
    if (!batch.design(first + i, v, s, p.message)) {
      p.invalid = true;
      continue;
    }
    try {
      p.payload = max_payload(v, s);
    } catch (const DesignError& e) {
      p.invalid = true;
      p.message = e.what();
    }
  }
}

void check_batch(const DesignBatch& batch, std::size_t first, std::size_t count, CheckPoint* out) {
  Vehicle v;
  Substrate s;
  for (std::size_t i = 0; i < count; ++i) {
    CheckPoint& p = out[i];
    p = CheckPoint{};
    if (!batch.design(first + i, v, s, p.message)) {
      p.invalid = true;
      continue;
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
}

}  // namespace screwprop
