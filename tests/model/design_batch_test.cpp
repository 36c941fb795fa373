// The SIMD kernel of payload_batch / check_batch against the scalar reference (DesignBatch::use_kernel =
// false), on every instruction set Highway compiled and this CPU runs (docs/performance.md).
#include "screwprop/model/design_batch.hpp"

#include <gtest/gtest.h>
#include <hwy/highway.h>
#include <hwy/targets.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/check.hpp"

namespace screwprop {
namespace {

std::string fmt_double(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

const std::string kProblem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";

// Runs f under each compiled target the CPU supports, with the dispatch pinned to it.
template <class F>
void for_each_target(F&& f) {
  const std::vector<int64_t> targets = hwy::SupportedAndGeneratedTargets();
  ASSERT_FALSE(targets.empty());
  for (const int64_t t : targets) {
    hwy::SetSupportedTargetsForTest(t);
    SCOPED_TRACE(hwy::TargetName(t));
    ASSERT_STREQ(batch_kernel_target(), hwy::TargetName(t));
    f();
  }
  hwy::SetSupportedTargetsForTest(0);
}

// Equal to the scalar root to 1e-12 relative; below 1 kg both searches stop within their 1e-12 kg floor.
bool close_payload(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)) + 2e-12;
}
bool close_rel(double a, double b, double scale) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= 1e-12 * scale;
}

struct Batch {
  Vehicle base;
  Substrate substrate;
  std::vector<BatchKey> keys;
  std::vector<std::vector<double>> values;
  std::vector<const double*> pointers;
  DesignBatch view(bool kernel) {
    pointers.clear();
    for (const auto& v : values) pointers.push_back(v.data());
    return DesignBatch{&base, &substrate, keys, pointers, values.empty() ? 0 : values[0].size(), kernel};
  }
  void add_key(const std::string& key) {
    keys.push_back(*batch_key(key));
    values.emplace_back();
  }
};

// Compares kernel and scalar payload and check answers of the whole batch; returns the kernel's share.
double expect_kernel_equals_scalar(Batch& b, bool check_too = true, std::vector<PayloadPoint>* scalar_out = nullptr) {
  const DesignBatch kernel = b.view(true), scalar = b.view(false);
  const std::size_t n = kernel.size;
  std::vector<PayloadPoint> pk(n), ps(n);
  BatchStats stats;
  payload_batch(kernel, 0, n, pk.data(), &stats);
  payload_batch(scalar, 0, n, ps.data());
  EXPECT_EQ(stats.kernel + stats.scalar, n);
  int bad = 0;
  for (std::size_t i = 0; i < n && bad < 5; ++i) {
    const auto &k = pk[i], &s = ps[i];
    bool same = k.invalid == s.invalid && k.message == s.message && k.payload.status == s.payload.status &&
                close_payload(k.payload.max_payload, s.payload.max_payload);
    if (same && !close_rel(k.payload.utilization_at_max, s.payload.utilization_at_max,
                           std::abs(s.payload.utilization_at_max))) {
      // Both roots are within the search's 1e-12 kg floor, where U can move by more than 1e-12 for a light
      // payload: then the kernel's U must be the scalar check's U at the kernel's own root.
      Vehicle v;
      Substrate sub;
      std::string why;
      const bool valid = scalar.design(i, v, sub, why);
      v.rover.payload = k.payload.max_payload;
      const double u = valid ? check_design(v, sub).utilization : 0.0;
      same = valid && close_rel(k.payload.utilization_at_max, u, std::abs(u)) &&
             std::abs(s.payload.max_payload - k.payload.max_payload) <= 2e-12;
    }
    if (!same) {
      ++bad;
      ADD_FAILURE() << "design " << i << ": kernel " << status_name(k.payload.status) << " "
                    << fmt_double(k.payload.max_payload) << " U " << fmt_double(k.payload.utilization_at_max) << " '"
                    << k.message << "' vs scalar " << status_name(s.payload.status) << " "
                    << fmt_double(s.payload.max_payload) << " U " << fmt_double(s.payload.utilization_at_max) << " '"
                    << s.message << "'";
    }
  }
  if (scalar_out) *scalar_out = ps;
  // The column form gives the struct form's answers bit for bit (the same kernel; here every column asked).
  {
    std::vector<unsigned char> state(n, 7);
    std::vector<double> mp(n, -1), u(n, -1);
    std::vector<int> ev(n, -1);
    BatchMessages messages;
    BatchStats cs;
    payload_batch(kernel, 0, n, PayloadColumns{state.data(), mp.data(), u.data(), ev.data(), &messages}, &cs);
    EXPECT_EQ(cs.kernel, stats.kernel);
    std::size_t m = 0;
    for (std::size_t i = 0; i < n && bad < 5; ++i) {
      const PayloadPoint& k = pk[i];
      const unsigned char want = k.invalid ? kInvalidState : static_cast<unsigned char>(k.payload.status);
      const bool same_message = !k.invalid || (m < messages.size() && messages[m].first == i && messages[m++].second == k.message);
      if (state[i] != want || mp[i] != k.payload.max_payload || u[i] != k.payload.utilization_at_max ||
          ev[i] != k.payload.evaluations || !same_message) {
        ++bad;
        ADD_FAILURE() << "payload columns, design " << i << ": state " << int(state[i]) << " " << fmt_double(mp[i])
                      << " vs " << int(want) << " " << fmt_double(k.payload.max_payload);
      }
    }
    EXPECT_EQ(m, messages.size());
  }
  if (check_too) {
    std::vector<CheckPoint> ck(n), cs(n);
    BatchStats cstats;
    check_batch(kernel, 0, n, ck.data(), &cstats);
    check_batch(scalar, 0, n, cs.data());
    EXPECT_EQ(cstats.kernel + cstats.scalar, n);
    for (std::size_t i = 0; i < n && bad < 10; ++i) {
      const auto &k = ck[i], &s = cs[i];
      const double stress = std::abs(s.tau_max) + std::abs(s.strength) + std::abs(s.sigma_at_max_shear);
      const bool same = k.invalid == s.invalid && k.message == s.message && k.fails == s.fails &&
                        close_rel(k.utilization, s.utilization, std::abs(s.utilization)) &&
                        close_rel(k.tau_max, s.tau_max, stress) && close_rel(k.strength, s.strength, stress) &&
                        close_rel(k.sigma_at_max_shear, s.sigma_at_max_shear, stress) &&
                        close_rel(k.drive_mass, s.drive_mass, std::abs(s.drive_mass)) &&
                        close_rel(k.normal_force, s.normal_force, std::abs(s.normal_force)) &&
                        close_rel(k.motor_torque, s.motor_torque, std::abs(s.motor_torque));
      if (!same) {
        ++bad;
        ADD_FAILURE() << "check of design " << i << ": kernel fails " << k.fails << " U " << fmt_double(k.utilization)
                      << " tau " << fmt_double(k.tau_max) << " '" << k.message << "' vs scalar fails " << s.fails
                      << " U " << fmt_double(s.utilization) << " tau " << fmt_double(s.tau_max) << " '" << s.message
                      << "'";
      }
    }
    // The column form, with every column, and with only the state and U (the kernel skips the others).
    std::vector<unsigned char> state(n, 7), state_u(n, 7);
    std::vector<std::vector<double>> col(7, std::vector<double>(n, -1));
    std::vector<double> u_only(n, -1);
    BatchMessages messages;
    check_batch(kernel, 0, n,
                CheckColumns{state.data(), col[0].data(), col[1].data(), col[2].data(), col[3].data(), col[4].data(),
                             col[5].data(), col[6].data(), &messages});
    CheckColumns some;
    some.state = state_u.data();
    some.utilization = u_only.data();
    check_batch(kernel, 0, n, some);
    std::size_t m = 0;
    for (std::size_t i = 0; i < n && bad < 10; ++i) {
      const CheckPoint& k = ck[i];
      const unsigned char want = k.invalid ? kInvalidState : static_cast<unsigned char>(k.fails ? 1 : 0);
      const double fields[] = {k.utilization, k.tau_max, k.strength, k.sigma_at_max_shear,
                               k.drive_mass, k.normal_force, k.motor_torque};
      bool same = state[i] == want && state_u[i] == want && u_only[i] == k.utilization;
      for (int c = 0; c < 7; ++c) same = same && col[c][i] == fields[c];
      if (k.invalid) same = same && m < messages.size() && messages[m].first == i && messages[m++].second == k.message;
      if (!same) {
        ++bad;
        ADD_FAILURE() << "check columns, design " << i << ": state " << int(state[i]) << " U " << fmt_double(col[0][i])
                      << " vs " << int(want) << " U " << fmt_double(k.utilization);
      }
    }
    EXPECT_EQ(m, messages.size());
  }
  return n ? double(stats.kernel) / double(n) : 0.0;
}

TEST(DesignBatchKernel, PaperGridEveryVariantAndSubstrate) {
  const char* pitch[] = {"fixed_angle", "fixed_length"};
  const char* reference[] = {"ballast", "blade_tip"};
  const char* sharing[] = {"distributed", "single"};
  const char* criterion[] = {"paper", "mohr_coulomb"};
  double grid_kernel = 0;
  int grids = 0;
  for_each_target([&] {
    for (auto pm : pitch)
      for (auto sr : reference)
        for (auto ls : sharing)
          for (auto fc : criterion) {
            const Problem p = load_problem(kProblem, {std::string("model.pitch_mode=") + pm,
                                                      std::string("model.sinkage_reference=") + sr,
                                                      std::string("model.load_sharing=") + ls,
                                                      std::string("model.failure_criterion=") + fc});
            ASSERT_EQ(p.substrates.size(), 4u);
            for (const Substrate& sub : p.substrates) {
              SCOPED_TRACE(std::string(pm) + " " + sr + " " + ls + " " + fc + " on " + sub.name);
              Batch b{p.vehicle, sub};
              b.add_key("drive.ballast_diameter");
              b.add_key("drive.blade_height");
              const double D = p.vehicle.drive.ballast_diameter, h = p.vehicle.drive.blade_height;
              for (int j = 0; j < 24; ++j)
                for (int i = 0; i < 24; ++i) {
                  b.values[0].push_back(D * (0.5 + 2.5 * i / 23.0));
                  b.values[1].push_back(h * (0.5 + 2.5 * j / 23.0));
                }
              const double share = expect_kernel_equals_scalar(b);
              // The fallback is rare on the paper grid: the kernel decides nearly every design (blade_tip
              // designs with h >= s leave the domain and are the scalar path's by rule).
              if (std::string(sr) == "ballast") EXPECT_GT(share, 0.9);
              grid_kernel += share;
              ++grids;
            }
          }
  });
  std::printf("paper grids: the kernel decided %.2f %% of the designs\n", 100 * grid_kernel / grids);
}

// Random designs under every option combination: every kernel input varies, substrate keys included, with
// out-of-domain values (negative, zero, NaN, infinite, huge) mixed in.
TEST(DesignBatchKernel, RandomDesignsEveryOptionCombination) {
  const Problem p = load_problem(kProblem);
  std::mt19937_64 rng(20261214);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto log_uniform = [&](double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); };
  const double bad_values[] = {-1.0, 0.0, std::nan(""), std::numeric_limits<double>::infinity(), 1e300, 1e-300};
  constexpr double deg = std::numbers::pi / 180;
  std::size_t kernel_total = 0, total = 0;
  for_each_target([&] {
    for (int combo = 0; combo < 32; ++combo) {
      Vehicle v = p.vehicle;
      v.options.pitch_mode = combo & 1 ? PitchMode::fixed_length : PitchMode::fixed_angle;
      v.options.sinkage_reference = combo & 2 ? SinkageReference::blade_tip : SinkageReference::ballast;
      v.options.load_sharing = combo & 4 ? LoadSharing::single : LoadSharing::distributed;
      v.options.failure_criterion = combo & 8 ? FailureCriterion::mohr_coulomb : FailureCriterion::paper;
      v.drive.mass_model = combo & 16 ? DriveMassModel::shell : DriveMassModel::fixed;
      v.drive.shell_thickness = 2.5e-3;
      v.drive.blade_thickness = 2e-3;
      v.drive.material_density = 950;
      v.drive.fittings_mass = 1.6;
      v.drive.pitch_length = 0.05;
      SCOPED_TRACE("option combination " + std::to_string(combo));
      Batch b{v, p.substrates[static_cast<std::size_t>(combo) % p.substrates.size()]};
      struct Gen {
        std::string key;
        double lo, hi;
        bool log;
      };
      const bool shell = v.drive.mass_model == DriveMassModel::shell;
      std::vector<Gen> gens{{"drive.ballast_diameter", 0.01, 0.3, true},
                            {"drive.blade_height", 0.002, 0.1, true},
                            {"drive.length", 0.1, 1.0, false},
                            {"drive.sinkage", 0.002, 0.2, true},
                            {"contact.mu_drive", 0.0, 0.8, false},
                            {"contact.mu_substrate", 0.05, 1.0, false},
                            {"rover.payload", 0.0, 40.0, false},
                            {"rover.half_track", 0.1, 0.5, false},
                            {"substrate.cohesion", 0.0, 1e4, false},
                            {"substrate.friction_angle", 10 * deg, 60 * deg, false},
                            {"substrate.density", 100, 2500, false},
                            {"substrate.bekker_n", 0.5, 1.5, false}};
      gens.push_back(v.options.pitch_mode == PitchMode::fixed_angle ? Gen{"drive.pitch_angle", 5 * deg, 70 * deg, false}
                                                                    : Gen{"drive.pitch_length", 0.005, 0.3, true});
      if (shell) {
        gens.push_back({"drive.shell_thickness", 1e-3, 5e-3, false});
        gens.push_back({"drive.material_density", 500, 3000, false});
        gens.push_back({"drive.fittings_mass", 0.0, 3.0, false});
      } else {
        gens.push_back({"drive.mass", 0.5, 5.0, false});
      }
      for (const auto& g : gens) b.add_key(g.key);
      constexpr int kDesigns = 300;  // not a multiple of the lane count: the padded tail is tested too
      for (int i = 0; i < kDesigns + (combo % 7); ++i)
        for (std::size_t k = 0; k < gens.size(); ++k) {
          const auto& g = gens[k];
          double x = g.log ? log_uniform(g.lo, g.hi) : uniform(g.lo, g.hi);
          if (uniform(0, 1) < 0.01) x = bad_values[rng() % std::size(bad_values)];
          b.values[k].push_back(x);
        }
      const DesignBatch view = b.view(true);
      BatchStats stats;
      std::vector<PayloadPoint> out(view.size), scalar;
      payload_batch(view, 0, view.size, out.data(), &stats);
      kernel_total += stats.kernel;
      expect_kernel_equals_scalar(b, true, &scalar);
      // The designs the kernel should take: valid ones with a convex margin (docs/performance.md).
      const std::size_t phi_key = 9;
      ASSERT_EQ(gens[phi_key].key, "substrate.friction_angle");
      for (std::size_t i = 0; i < view.size; ++i)
        if (!scalar[i].invalid && (v.options.failure_criterion == FailureCriterion::mohr_coulomb ||
                                   b.values[phi_key][i] < 44 * deg))
          ++total;
    }
  });
  // Of the valid designs with a convex margin, the kernel decides nearly all.
  EXPECT_GT(double(kernel_total) / double(total), 0.9) << kernel_total << " of " << total;
  std::printf("random designs: the kernel decided %zu of %zu valid convex designs\n", kernel_total, total);
}

// The invalid-design messages come from the scalar path, word for word.
TEST(DesignBatchKernel, InvalidDesignsKeepTheScalarMessages) {
  const Problem p = load_problem(kProblem, {"model.sinkage_reference=blade_tip"});
  Batch b{p.vehicle, p.substrates[0]};
  b.add_key("drive.ballast_diameter");
  b.add_key("drive.sinkage");
  b.add_key("contact.mu_drive");
  const double D = p.vehicle.drive.ballast_diameter, s = p.vehicle.drive.sinkage, mu = p.vehicle.contact.mu_drive;
  const std::vector<std::array<double, 3>> designs{
      {D, s, mu},                    // valid
      {-D, s, mu},                   // out of range: DesignBatch::design's message
      {D, std::nan(""), mu},         // not finite
      {D, 0.5 * p.vehicle.drive.blade_height, mu},  // blade tip above the ballast: geometry_problem
      {D, s, 50.0},                  // self-locking
      {D, 10.0, mu},                 // buried
  };
  for (const auto& d : designs)
    for (int k = 0; k < 3; ++k) b.values[static_cast<std::size_t>(k)].push_back(d[static_cast<std::size_t>(k)]);
  for_each_target([&] {
    const DesignBatch kernel = b.view(true), scalar = b.view(false);
    std::vector<PayloadPoint> pk(designs.size()), ps(designs.size());
    payload_batch(kernel, 0, designs.size(), pk.data());
    payload_batch(scalar, 0, designs.size(), ps.data());
    EXPECT_FALSE(pk[0].invalid);
    for (std::size_t i = 1; i < designs.size(); ++i) {
      EXPECT_TRUE(pk[i].invalid) << i;
      EXPECT_FALSE(pk[i].message.empty()) << i;
      EXPECT_EQ(pk[i].message, ps[i].message) << i;
    }
    EXPECT_NE(pk[1].message.find("drive.ballast_diameter"), std::string::npos);
    EXPECT_NE(pk[4].message.find("self-locks"), std::string::npos);
    std::vector<CheckPoint> ck(designs.size()), cs(designs.size());
    check_batch(kernel, 0, designs.size(), ck.data());
    check_batch(scalar, 0, designs.size(), cs.data());
    for (std::size_t i = 1; i < designs.size(); ++i) {
      EXPECT_TRUE(ck[i].invalid) << i;
      EXPECT_EQ(ck[i].message, cs[i].message) << i;
    }
  });
}

// The tier has no kernel: its batches are the scalar path's, whole.
TEST(DesignBatchKernel, TierBatchesAreScalar) {
  const Problem p = load_problem(kProblem);
  Batch b{p.vehicle, p.substrates[0]};
  b.base.rover.drawbar_pull = 5.0;
  b.add_key("drive.blade_height");
  b.values[0] = {0.005, 0.009, 0.02};
  const DesignBatch view = b.view(true);
  std::vector<PayloadPoint> out(3);
  BatchStats stats;
  payload_batch(view, 0, 3, out.data(), &stats);
  EXPECT_EQ(stats.kernel, 0u);
  EXPECT_EQ(stats.scalar, 3u);
  EXPECT_TRUE(out[1].payload.tier);
}

}  // namespace
}  // namespace screwprop
