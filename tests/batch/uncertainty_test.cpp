// The uncertainty study's additions (docs/batch.md "Uncertainty studies"): the Monte Carlo stream unchanged,
// Latin hypercube sampling, the per-draw table, and Sobol indices checked against functions whose indices are
// known in closed form.
#include "screwprop/batch/uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/optimize/design_optimizer.hpp"

using namespace screwprop;

namespace {
const std::string kSource = SCREWPROP_SOURCE_DIR;

// Inputs of a test function: two independent samples A and B of k uniforms on [-1, 1].
struct PickFreeze {
  std::vector<std::vector<double>> a, b;
};
PickFreeze uniform_samples(int n, int k, unsigned seed) {
  std::mt19937_64 rng(seed);
  PickFreeze s{std::vector<std::vector<double>>(n, std::vector<double>(k)), std::vector<std::vector<double>>(n, std::vector<double>(k))};
  for (auto* m : {&s.a, &s.b})
    for (auto& row : *m)
      for (double& x : row) x = 2 * uniform01(rng) - 1;
  return s;
}
template <class F>
std::vector<std::pair<double, double>> indices_of(F&& f, int n, int k) {
  const PickFreeze s = uniform_samples(n, k, 11);
  std::vector<double> fa, fb;
  for (int j = 0; j < n; ++j) fa.push_back(f(s.a[j])), fb.push_back(f(s.b[j]));
  std::vector<std::vector<double>> fab(k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < n; ++j) {
      std::vector<double> x = s.a[j];
      x[i] = s.b[j][i];
      fab[i].push_back(f(x));
    }
  return sobol_indices(fa, fb, fab).value();
}
}  // namespace

TEST(Sobol, AdditiveModelGivesTheSquaredWeights) {
  // f = sum a_i x_i, x_i uniform on [-1, 1]: Var = sum a_i^2 / 3, S_i = S_Ti = a_i^2 / sum a^2 (0.64, 0.32, 0.04).
  const double w[] = {4, std::sqrt(8.0), 1};
  const auto idx = indices_of([&](const std::vector<double>& x) { return w[0] * x[0] + w[1] * x[1] + w[2] * x[2]; }, 20000, 3);
  const double expected[] = {16.0 / 25, 8.0 / 25, 1.0 / 25};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(idx[i].first, expected[i], 0.02) << i;
    EXPECT_NEAR(idx[i].second, expected[i], 0.02) << i;
  }
}

TEST(Sobol, PureInteractionHasNoFirstOrderShare) {
  // f = x1 x2 (+ 0 x3): neither input explains anything alone (S_1 = S_2 = 0), each is in all of it (S_T = 1),
  // and x3 in nothing: a first-order estimator swapped for the total one fails here.
  const auto idx = indices_of([](const std::vector<double>& x) { return x[0] * x[1]; }, 20000, 3);
  EXPECT_NEAR(idx[0].first, 0.0, 0.03);
  EXPECT_NEAR(idx[1].first, 0.0, 0.03);
  EXPECT_NEAR(idx[0].second, 1.0, 0.03);
  EXPECT_NEAR(idx[1].second, 1.0, 0.03);
  EXPECT_NEAR(idx[2].first, 0.0, 1e-12);
  EXPECT_NEAR(idx[2].second, 0.0, 1e-12);
}

TEST(Sobol, UndefinedWithoutAFiniteVariance) {
  EXPECT_FALSE(sobol_indices({1, 1, 1}, {1, 1, 1}, {{1, 1, 1}}));
  EXPECT_FALSE(sobol_indices({1, INFINITY, 2}, {1, 3, 2}, {{1, 1, 1}}));
}

TEST(UncertaintyStudy, MonteCarloStreamIsTheOneBefore) {
  // The sampler's Monte Carlo rows are those of the study's own draw loop before the sampler existed (kept here
  // as the reference): five draws per row in a fixed order, a row outside the domain drawn again.
  UncertaintySpec spec;
  spec.samples = 300;
  spec.seed = 2026;
  spec.distributions["cohesion"] = {Distribution::Shape::lognormal, 0.3, 0};
  spec.distributions["friction_angle"] = {Distribution::Shape::normal, 0, 2 * std::numbers::pi / 180};
  spec.distributions["mu_drive"] = {Distribution::Shape::uniform, 0.15, 0};
  const Problem p = load_problem(kSource + "/problems/maarco_reliability.yaml");
  const Substrate& s = p.substrates.back();
  spec.sobol = false;
  const ReliabilityResult r = reliability_study(p.vehicle, s, spec);
  std::mt19937_64 rng(spec.seed);
  auto draw = [&](const Distribution* d, double nominal) {
    const Distribution dd = d ? *d : Distribution{};
    const double sd = dd.sd > 0 ? dd.sd : dd.cv * std::abs(nominal);
    switch (dd.shape) {
      case Distribution::Shape::normal: return nominal + sd * standard_normal(rng);
      case Distribution::Shape::lognormal: {
        const double cv = sd / nominal, s2 = std::log(1 + cv * cv);
        return nominal * std::exp(-0.5 * s2 + std::sqrt(s2) * standard_normal(rng));
      }
      case Distribution::Shape::uniform: return nominal + sd * (2 * uniform01(rng) - 1);
    }
    return nominal;
  };
  auto get = [&](const char* k) { return spec.distributions.count(k) ? &spec.distributions.at(k) : nullptr; };
  const double centre[] = {s.cohesion, s.friction_angle, s.density, p.vehicle.contact.mu_drive, p.vehicle.contact.mu_substrate};
  const char* names[] = {"cohesion", "friction_angle", "density", "mu_drive", "mu_substrate"};
  for (int k = 0; k < spec.samples; ++k) {
    double x[5];
    for (;;) {
      for (int q = 0; q < 5; ++q) {
        const double v = draw(get(names[q]), centre[q]);
        x[q] = get(names[q]) ? v : centre[q];
      }
      if (x[0] >= 0 && x[1] > 0 && x[1] < std::numbers::pi / 2 && x[2] > 0 && x[3] >= 0 && x[4] >= 0) break;
    }
    for (int q = 0; q < 5; ++q) ASSERT_EQ(r.inputs[k][q], x[q]) << "draw " << k << " property " << q;
  }
  EXPECT_FALSE(r.sobol);  // not asked
}

TEST(UncertaintyStudy, LatinHypercubeTableAndSobolIndices) {
  UncertaintySpec spec;
  spec.samples = 400;
  spec.seed = 5;
  spec.sampling = Sampling::latin_hypercube;
  spec.distributions["cohesion"] = {Distribution::Shape::lognormal, 0.3, 0};
  spec.distributions["density"] = {Distribution::Shape::normal, 0.1, 0};
  spec.distributions["mu_substrate"] = {Distribution::Shape::uniform, 0.2, 0};
  const Problem p = load_problem(kSource + "/problems/maarco_reliability.yaml");
  const Substrate& s = p.substrates.back();  // snow
  const ReliabilityResult r = reliability_study(p.vehicle, s, spec);
  ASSERT_EQ(r.inputs.size(), 400u);
  ASSERT_EQ(r.draw_payloads.size(), 400u);
  // The table: a header and a row per draw, the payload column the draw's m*.
  const std::string csv = samples_csv(r);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "draw,cohesion_pa,friction_angle_deg,density_kgm3,mu_drive,mu_substrate,max_payload_kg");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 400);
  // Latin hypercube: the lognormal cohesion's strata each hold one draw.
  std::vector<int> strata(400, 0);
  const double s2 = std::log(1 + 0.09);
  for (const auto& x : r.inputs)
    strata[static_cast<std::size_t>(normal_cdf((std::log(x[0] / s.cohesion) + 0.5 * s2) / std::sqrt(s2)) * 400)]++;
  for (int c : strata) EXPECT_EQ(c, 1);
  // Sobol: the cohesion's scatter (cv 0.3) dominates that of the density and the wall friction; every index is
  // a share, and the first-order shares of a nearly additive response add up to about 1.
  ASSERT_TRUE(r.sobol);
  ASSERT_EQ(r.sobol->size(), 3u);
  double sum = 0;
  for (const auto& x : *r.sobol) {
    EXPECT_GT(x.first_order, -0.1) << x.property;
    EXPECT_LT(x.total, 1.1) << x.property;
    sum += x.first_order;
  }
  EXPECT_EQ((*r.sobol)[0].property, "cohesion");
  EXPECT_GT((*r.sobol)[0].first_order, 0.5);
  EXPECT_GT((*r.sobol)[0].first_order, (*r.sobol)[1].first_order);
  EXPECT_NEAR(sum, 1.0, 0.15);
}

TEST(UncertaintyStudy, AgreesWithTheReliabilityOfAReliabilityBasedOptimum) {
  // Two independent routes to one probability: the optimiser's fresh Monte Carlo checks U at the optimum's
  // payload per draw (check_batch); the uncertainty study searches each draw's maximum payload m* at the
  // optimum's geometry. The design holds on a draw exactly when m* exceeds its payload.
  const Problem p = load_problem(kSource + "/problems/maarco_design_reliability.yaml");
  const OptimizeSection sec = read_optimize_section(p);
  const Substrate& snow = p.substrates.back();
  const DesignResult d = optimize_design(p.vehicle, {snow}, sec.spec, SolverKind::slsqp);
  ASSERT_EQ(d.solve.status, SolveStatus::converged) << d.solve.message;
  const ReliabilityReport& fresh = d.reliability.at(0);
  UncertaintySpec spec;
  spec.samples = 20000;
  spec.seed = 99;
  spec.sobol = false;
  spec.distributions = sec.spec.reliability->distributions;
  const ReliabilityResult r = reliability_study(d.design, snow, spec);
  const double holds = 1 - r.probability_of_failure(d.max_payload);
  const double se = std::hypot(fresh.fresh_standard_error, std::sqrt(holds * (1 - holds) / spec.samples));
  EXPECT_NEAR(holds, fresh.fresh_reliability, 3 * se);
  EXPECT_NEAR(holds, 0.95, 3 * std::hypot(se, fresh.sample_standard_error));
}
