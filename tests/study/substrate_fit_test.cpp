// The substrate fit on synthetic data made from known parameters with seeded Gaussian noise: it recovers them,
// and its 95 % confidence intervals cover the true values at about the stated rate over many seeds.
#include "screwprop/study/substrate_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <algorithm>
#include <cstdlib>
#include <random>

namespace screwprop {
namespace {

// Portable standard normal (Box-Muller on 53-bit uniforms): the same on every platform.
struct Normal {
  std::mt19937_64 rng;
  explicit Normal(std::uint64_t seed) : rng(seed) {}
  double u() { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }
  double operator()() { return std::sqrt(-2 * std::log(u())) * std::cos(2 * std::numbers::pi * u()); }
};

constexpr double kN = 0.9, kKc = 30e3, kKphi = 1.0e6, kSdP = 2e3;  // SI; sd of a pressure reading [Pa]
constexpr double kC = 2e3, kPhi = 25 * std::numbers::pi / 180, kK = 0.010, kSdTau = 300;

SinkageData synthetic_sinkage(std::uint64_t seed, double sd = kSdP) {
  Normal g(seed);
  SinkageData d;
  d.file = "synthetic";
  int row = 2;
  for (double b : {0.05, 0.10, 0.20}) {
    for (int i = 1; i <= 10; ++i) {
      const double z = 0.005 * i;
      d.points.push_back({std::to_string(b), b, z, bekker_pressure(kN, kKc, kKphi, b, z) + sd * g(), row++});
    }
  }
  d.plate_sizes = 3;
  return d;
}

// Janosi-Hanamoto curves at four normal pressures, each reading with Gaussian noise of sd `sd_of(tau)`.
template <class Sd>
ShearData synthetic_shear_with(std::uint64_t seed, Sd sd_of) {
  Normal g(seed);
  ShearData d;
  d.file = "synthetic";
  int row = 2;
  for (double sigma : {10e3, 20e3, 40e3, 60e3}) {
    const double tmax = kC + sigma * std::tan(kPhi);
    for (int i = 0; i <= 25; ++i) {
      const double j = 0.004 * i;  // to 10 K: the last reading is the asymptote to 5e-5
      const double t = tmax * (1 - std::exp(-j / kK));
      d.points.push_back({std::to_string(sigma), sigma, j, t + sd_of(t) * g(), row++});
    }
  }
  d.normal_pressures = 4;
  return d;
}

ShearData synthetic_shear(std::uint64_t seed) {
  return synthetic_shear_with(seed, [](double) { return kSdTau; });
}

bool covers(const Estimate& e, double truth) { return std::abs(e.value - truth) <= e.ci95; }

// 200 seeds by default; SCREWPROP_FIT_SEEDS=N for a finer measurement (results/substrates/REPORT.md).
int seed_count() {
  const char* e = std::getenv("SCREWPROP_FIT_SEEDS");
  return e ? std::max(20, std::atoi(e)) : 200;
}

TEST(SubstrateFit, BekkerRecoversExactParametersWithoutNoise) {
  const auto f = fit_bekker(synthetic_sinkage(1, 0.0));
  EXPECT_NEAR(f.n.value, kN, 1e-6);
  EXPECT_NEAR(f.k_c.value / kKc, 1, 1e-5);
  EXPECT_NEAR(f.k_phi.value / kKphi, 1, 1e-6);
  EXPECT_GT(f.r_squared, 0.999999);
}

TEST(SubstrateFit, BekkerNeedsTwoPlateSizes) {
  auto d = synthetic_sinkage(1);
  for (auto& p : d.points) p.b = 0.1;
  EXPECT_THROW(fit_bekker(d), std::invalid_argument);
}

TEST(SubstrateFit, BekkerIntervalsCoverAtTheStatedRate) {
  int cover_n = 0, cover_kc = 0, cover_kphi = 0;
  const int seeds = seed_count();
  for (int s = 0; s < seeds; ++s) {
    const auto f = fit_bekker(synthetic_sinkage(1000 + static_cast<std::uint64_t>(s)));
    cover_n += covers(f.n, kN);
    cover_kc += covers(f.k_c, kKc);
    cover_kphi += covers(f.k_phi, kKphi);
  }
  RecordProperty("coverage_n", cover_n);
  RecordProperty("coverage_k_c", cover_kc);
  RecordProperty("coverage_k_phi", cover_kphi);
  std::printf("Bekker 95%% coverage over %d seeds: n %d, k_c %d, k_phi %d\n", seeds, cover_n, cover_kc, cover_kphi);
  for (int c : {cover_n, cover_kc, cover_kphi}) {
    EXPECT_GE(c, 0.90 * seeds);
    EXPECT_LE(c, 0.99 * seeds);
  }
}

TEST(SubstrateFit, BekkerDropsAnOutlierAndSaysWhich) {
  auto d = synthetic_sinkage(7);
  d.points[12].p += 30 * kSdP;
  const auto f = fit_bekker(d);
  ASSERT_EQ(f.dropped.size(), 1u);
  EXPECT_EQ(f.dropped[0].row, d.points[12].row);
  EXPECT_FALSE(f.used[12]);
  EXPECT_TRUE(covers(f.n, kN));
}

TEST(SubstrateFit, ShearIntervalsCoverAtTheStatedRate) {
  int cover_c = 0, cover_phi = 0, cover_k = 0;
  const int seeds = seed_count();
  for (int s = 0; s < seeds; ++s) {
    const auto f = fit_shear(synthetic_shear(5000 + static_cast<std::uint64_t>(s)), ShearStrength::residual);
    cover_c += covers(f.cohesion, kC);
    cover_phi += covers(f.friction_angle, kPhi);
    cover_k += covers(f.K, kK);
  }
  std::printf("Shear 95%% coverage over %d seeds: c %d, phi %d, K %d\n", seeds, cover_c, cover_phi, cover_k);
  for (int c : {cover_c, cover_phi, cover_k}) {
    EXPECT_GE(c, 0.90 * seeds);
    EXPECT_LE(c, 0.99 * seeds);
  }
}

TEST(SubstrateFit, ShearPeakModeIsCloseAndNeedsTwoPressures) {
  const auto f = fit_shear(synthetic_shear(3), ShearStrength::peak);
  EXPECT_NEAR(f.cohesion.value, kC, 1500);
  EXPECT_NEAR(f.friction_angle.value, kPhi, 0.02);
  EXPECT_NEAR(f.K.value, kK, 0.001);
  auto d = synthetic_shear(3);
  for (auto& p : d.points) p.sigma = 10e3;
  EXPECT_THROW(fit_shear(d), std::invalid_argument);
}

}  // namespace
}  // namespace screwprop

namespace screwprop {
namespace {
// Readings that leave a parameter free are refused, not reported with meaningless standard errors.
TEST(SubstrateFit, UndeterminedParametersAreRefused) {
  auto d = synthetic_sinkage(2);
  for (auto& p : d.points) p.z = 0.02;  // one sinkage: n and the moduli trade off exactly
  EXPECT_THROW(fit_bekker(d), std::invalid_argument);
  auto h = synthetic_shear(2);
  for (auto& p : h.points) p.j = 0.005;  // one displacement: K and the asymptotes trade off exactly
  EXPECT_THROW(fit_shear(h), std::invalid_argument);
}
}  // namespace
}  // namespace screwprop

namespace screwprop {
namespace {

// The noises bevameters give (issue 30): additive (a transducer's floor), proportional (2 % of the reading:
// a load cell's class) and both at once.
enum class Noise { additive, proportional, mixed };
double noisy(double v, Noise n, Normal& g) {
  const double add = n == Noise::proportional ? 0.0 : kSdP / 4, rel = n == Noise::additive ? 0.0 : 0.02;
  return v + std::hypot(add, rel * v) * g();
}

// Plates pressed from 1 mm to 60 mm in even steps: a plate test's pressures span two decades, and with
// proportional noise the deep readings carry most of the spread.
SinkageData synthetic_sinkage_noise(std::uint64_t seed, Noise n) {
  Normal g(seed);
  SinkageData d;
  d.file = "synthetic";
  int row = 2;
  for (double b : {0.05, 0.10, 0.20})
    for (int i = 0; i < 12; ++i) {
      const double z = 0.001 * std::pow(60.0, i / 11.0);
      d.points.push_back({std::to_string(b), b, z, noisy(bekker_pressure(kN, kKc, kKphi, b, z), n, g), row++});
    }
  d.plate_sizes = 3;
  return d;
}

ShearData synthetic_shear_noise(std::uint64_t seed, Noise n) {
  const double add = n == Noise::proportional ? 0.0 : kSdTau / 2, rel = n == Noise::additive ? 0.0 : 0.02;
  return synthetic_shear_with(seed, [&](double t) { return std::hypot(add, rel * t); });
}

struct Coverage {
  int n = 0, k_c = 0, k_phi = 0, c = 0, phi = 0, K = 0;
};

Coverage coverage(Noise noise, Covariance cov, int seeds, PressureWeighting weighting = PressureWeighting::uniform) {
  Coverage out;
  for (int s = 0; s < seeds; ++s) {
    const auto f = fit_bekker(synthetic_sinkage_noise(9000 + static_cast<std::uint64_t>(s), noise), weighting, cov);
    out.n += covers(f.n, kN), out.k_c += covers(f.k_c, kKc), out.k_phi += covers(f.k_phi, kKphi);
    const auto h = fit_shear(synthetic_shear_noise(19000 + static_cast<std::uint64_t>(s), noise),
                             ShearStrength::residual, cov);
    out.c += covers(h.cohesion, kC), out.phi += covers(h.friction_angle, kPhi), out.K += covers(h.K, kK);
  }
  return out;
}

const char* name(Noise n) { return n == Noise::additive ? "additive" : n == Noise::proportional ? "proportional" : "mixed"; }

}  // namespace

// The default fit (weights from the residuals' spread, HC3 standard errors) on readings whose spread is
// additive, proportional or both: measured over 1000 seeds (SCREWPROP_FIT_SEEDS=1000) every parameter's 95 %
// interval covered in 92.4-97.4 % of them; over the default 200 seeds the test asks 90-99 %.
TEST(SubstrateFit, SandwichIntervalsCoverUnderEveryNoise) {
  const int seeds = seed_count();
  for (Noise noise : {Noise::additive, Noise::proportional, Noise::mixed}) {
    const Coverage c = coverage(noise, Covariance::sandwich, seeds, PressureWeighting::estimated);
    std::printf("estimated weights + sandwich, %s noise, 95%% coverage over %d seeds: n %d k_c %d k_phi %d | c %d phi %d K %d\n",
                name(noise), seeds, c.n, c.k_c, c.k_phi, c.c, c.phi, c.K);
    for (int v : {c.n, c.k_c, c.k_phi, c.c, c.phi, c.K}) {
      EXPECT_GE(v, 0.90 * seeds) << name(noise);
      EXPECT_LE(v, 0.99 * seeds) << name(noise);
    }
  }
}

TEST(SubstrateFit, TheClassicalCovarianceFailsUnderProportionalNoise) {
  // What the default was before (issue 30): s^2 (J^T J)^-1 with uniform weights assumes one spread for every
  // reading; under 2 % proportional noise some of its 95 % intervals cover far less often.
  const int seeds = seed_count();
  const Coverage c = coverage(Noise::proportional, Covariance::classical, seeds);
  std::printf("classical, proportional noise, 95%% coverage over %d seeds: n %d k_c %d k_phi %d | c %d phi %d K %d\n",
              seeds, c.n, c.k_c, c.k_phi, c.c, c.phi, c.K);
  EXPECT_LT(std::min({c.n, c.k_c, c.k_phi, c.K}), 0.90 * seeds);
}

}  // namespace screwprop

namespace screwprop {
namespace {
bool has_warning(const std::vector<FitWarning>& w, const std::string& kind) {
  return std::any_of(w.begin(), w.end(), [&](const FitWarning& x) { return x.kind == kind; });
}
}  // namespace

TEST(SubstrateFit, CleanDataRaiseNoWarning) {
  EXPECT_TRUE(fit_bekker(synthetic_sinkage(11)).warnings.empty());
  EXPECT_TRUE(fit_shear(synthetic_shear(11), ShearStrength::residual).warnings.empty());
}

TEST(SubstrateFit, AHumpedShearCurveIsWarnedAsStructured) {
  // Wong's type B curve: a peak at j ~ 2 K then a fall to 70 % of it; Janosi-Hanamoto cannot follow it.
  ShearData d = synthetic_shear(12);
  for (auto& p : d.points) {
    const double tmax = kC + p.sigma * std::tan(kPhi), k_w = 0.008, k_r = 0.7;
    const double e = std::exp(1 - p.j / k_w);
    p.tau = tmax * k_r * (1 + (1 / (k_r * (1 - std::exp(-1.0))) - 1) * e) * (1 - std::exp(-p.j / k_w));
  }
  const auto f = fit_shear(d, ShearStrength::peak);
  EXPECT_TRUE(has_warning(f.warnings, "structured")) << (f.warnings.empty() ? "" : f.warnings[0].message);
  EXPECT_GT(f.k_r_squared, 0.9);   // a high R^2 alone would not have said it
}

TEST(SubstrateFit, ProportionalNoiseUnderUniformWeightsIsWarnedAsFanning) {
  int warned = 0, warned_estimated = 0;
  for (int s = 0; s < 20; ++s) {
    const auto d = synthetic_sinkage_noise(700 + static_cast<std::uint64_t>(s), Noise::proportional);
    warned += has_warning(fit_bekker(d, PressureWeighting::uniform).warnings, "fanning");
    warned_estimated += has_warning(fit_bekker(d, PressureWeighting::estimated).warnings, "fanning");
  }
  EXPECT_GE(warned, 15);            // the trend in |r| is strong under 2 % proportional noise
  EXPECT_LE(warned_estimated, 3);   // and gone once the weights follow the spread
}

TEST(SubstrateFit, InseparableAndPinnedValuesAreWarned) {
  SinkageData close = synthetic_sinkage(13);
  for (auto& p : close.points) p.b = p.b > 0.15 ? 0.0505 : (p.b > 0.07 ? 0.0503 : 0.05);  // plate sizes within 1 %
  for (auto& p : close.points) p.p = bekker_pressure(kN, kKc, kKphi, p.b, p.z) + 200 * std::sin(1e3 * p.z + p.b);
  EXPECT_TRUE(has_warning(fit_bekker(close, PressureWeighting::uniform).warnings, "inseparable"));
  // A soil with a tiny k_c: noise puts the fitted value below zero in some seeds, and the fit says so.
  int pinned = 0, negative = 0;
  for (int s = 0; s < 40; ++s) {
    SinkageData d = synthetic_sinkage(800 + static_cast<std::uint64_t>(s));
    Normal g(900 + static_cast<std::uint64_t>(s));
    for (auto& p : d.points) p.p = bekker_pressure(kN, 50.0, kKphi, p.b, p.z) + kSdP * g();
    const auto f = fit_bekker(d, PressureWeighting::uniform);
    negative += f.k_c.value < 0;
    pinned += has_warning(f.warnings, "pinned");
  }
  EXPECT_GT(negative, 0);
  EXPECT_EQ(pinned, negative);
}

}  // namespace screwprop

namespace screwprop {
TEST(SubstrateFit, TheHumpModelIsChosenForAHumpAndNotOtherwise) {
  const double k_w = 0.008, k_r = 0.7;
  ShearData d = synthetic_shear(21);
  Normal g(22);
  for (auto& p : d.points) {
    const double tmax = kC + p.sigma * std::tan(kPhi);
    const double e = std::exp(1 - p.j / k_w);
    p.tau = tmax * k_r * (1 + (1 / (k_r * (1 - std::exp(-1.0))) - 1) * e) * (1 - std::exp(-p.j / k_w)) + kSdTau * g();
  }
  const auto humped = fit_shear(d, ShearStrength::peak, Covariance::sandwich, ShearModel::auto_select);
  ASSERT_TRUE(humped.hump.has_value());
  EXPECT_EQ(humped.chosen, ShearModel::hump);
  EXPECT_TRUE(covers(humped.hump->K_w, k_w)) << humped.hump->K_w.value;
  EXPECT_TRUE(covers(humped.hump->K_r, k_r)) << humped.hump->K_r.value;
  EXPECT_LT(humped.hump->aic, humped.k_aic - kHumpAic);   // (Janosi-Hanamoto may have found no K at all: +inf)
  // The hump explains the curves: no runs-test warning; K is finite and positive (Janosi's, or the hump's
  // initial-stiffness equivalent, said so in a warning).
  EXPECT_FALSE(std::any_of(humped.warnings.begin(), humped.warnings.end(),
                           [](const FitWarning& w) { return w.message.find("runs test") != std::string::npos; }));
  EXPECT_GT(humped.K.value, 0.0);
  EXPECT_TRUE(std::isfinite(humped.K.value));
  const auto plain = fit_shear(synthetic_shear(23), ShearStrength::peak, Covariance::sandwich, ShearModel::auto_select);
  ASSERT_TRUE(plain.hump.has_value());
  EXPECT_EQ(plain.chosen, ShearModel::janosi);
}
}  // namespace screwprop
