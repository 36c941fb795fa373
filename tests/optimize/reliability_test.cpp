// Reliability-based design (docs/optimize.md "Reliability-based design"): the sampler, the smoothed quantile
// and its exact derivatives, the chance row in the design NLP, and the closed-form checks of the optimum.
#include "screwprop/optimize/reliability.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cmath>
#include <numbers>

#include "gradient_check.hpp"
#include "screwprop/config/errors.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/autodiff.hpp"
#include "screwprop/optimize/design_optimizer.hpp"

using namespace screwprop;

namespace {
const std::string kSource = SCREWPROP_SOURCE_DIR;

Problem load(const std::string& name, const std::vector<std::string>& sets = {}) {
  return load_problem(kSource + "/problems/" + name, sets);
}
Substrate named(const Problem& p, const std::string& name) {
  for (const auto& s : p.substrates)
    if (s.name == name) return s;
  throw std::runtime_error("no substrate " + name);
}
SolveOptions tight() {
  SolveOptions o;
  o.tolerance = 1e-12;
  return o;
}
}  // namespace

TEST(PropertySample, NormalQuantileInvertsTheDistributionFunction) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-13);
  EXPECT_NEAR(normal_quantile(0.05), -1.6448536269514729, 1e-13);
  for (double p : {1e-12, 1e-6, 0.01, 0.02425, 0.3, 0.5, 0.77, 0.97575, 0.999, 1 - 1e-9}) {
    const double x = normal_quantile(p);
    const double back = p < 0.5 ? normal_cdf(x) : 1 - 0.5 * std::erfc(x / std::numbers::sqrt2);
    EXPECT_NEAR(back / p, 1.0, 1e-12) << p;
  }
}

TEST(PropertySample, LatinHypercubePutsOneDrawInEveryStratum) {
  // Uniform cohesion (domain never binds) and normal density: every one of the n equal-probability strata of each
  // property holds exactly one draw.
  const std::size_t n = 157;
  PropertyDistributions d;
  d[0] = Distribution{Distribution::Shape::uniform, 0.5, 0};
  d[2] = Distribution{Distribution::Shape::normal, 0.1, 0};
  PropertySampler s(d, {1000, 0.5, 1500, 0.3, 0.2}, n, 7, Sampling::latin_hypercube);
  std::vector<int> c(n, 0), rho(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    PropertyValues x, xi;
    s.next(x, xi);
    c[static_cast<std::size_t>((xi[0] + 1) / 2 * n)]++;
    rho[static_cast<std::size_t>(normal_cdf(xi[2]) * n)]++;
    EXPECT_NEAR(x[0], 1000 + 500 * xi[0], 1e-9);
    EXPECT_NEAR(x[2], 1500 + 150 * xi[2], 1e-9);
    EXPECT_EQ(x[1], 0.5);  // not uncertain: nominal
  }
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(c[k], 1) << k;
    EXPECT_EQ(rho[k], 1) << k;
  }
  EXPECT_NEAR(s.truncated_mass(), 0.0, 1e-15);
}

TEST(PropertySample, ALognormalAroundZeroIsAnErrorNotNaNDraws) {
  // A cohesionless soil (c = 0) with a lognormal cohesion: its formulas give NaN; refused, naming the property.
  PropertyDistributions d;
  d[0] = Distribution{Distribution::Shape::lognormal, 0, 100};
  for (Sampling sampling : {Sampling::monte_carlo, Sampling::latin_hypercube}) {
    try {
      PropertySampler s(d, {0, 0.5, 1500, 0.3, 0.2}, 100, 3, sampling);
      FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("cohesion: a lognormal distribution needs a positive nominal value"),
                std::string::npos) << e.what();
    }
  }
  d[0] = Distribution{Distribution::Shape::normal, 0, 100};  // a normal around 0 is fine (truncated at 0)
  PropertySampler s(d, {0, 0.5, 1500, 0.3, 0.2}, 100, 3, Sampling::latin_hypercube);
  PropertyValues x, xi;
  s.next(x, xi);
  EXPECT_TRUE(std::isfinite(x[0]) && x[0] >= 0);
}

TEST(PropertySample, LatinHypercubeTruncatesToTheDomainAsRejectionDoes) {
  // Normal cohesion with cv 1: P(c < 0) = Phi(-1) = 0.1587 is cut off; every draw is >= 0 and the draws follow
  // the truncated normal: their mean is c (1 + phi(1) / (1 - Phi(-1))).
  PropertyDistributions d;
  d[0] = Distribution{Distribution::Shape::normal, 1.0, 0};
  const std::size_t n = 4000;
  PropertySampler s(d, {1000, 0.5, 1500, 0.3, 0.2}, n, 3, Sampling::latin_hypercube);
  EXPECT_NEAR(s.truncated_mass(), normal_cdf(-1), 1e-12);
  double mean = 0;
  for (std::size_t k = 0; k < n; ++k) {
    PropertyValues x, xi;
    s.next(x, xi);
    EXPECT_GE(x[0], 0);
    mean += x[0] / n;
  }
  const double expected = 1000 * (1 + std::exp(-0.5) / std::sqrt(2 * std::numbers::pi) / (1 - normal_cdf(-1)));
  EXPECT_NEAR(mean / expected, 1.0, 2e-3);
}

TEST(SmoothedQuantile, EstimatesAQuantileAndIsShiftEquivariant) {
  // A stratified standard normal sample: the 0.95 quantile is 1.6449. The variance-keeping shrink leaves the
  // kernel's bias small; a plain kernel estimate of bandwidth b s is about 0.3 % high here (5e-3), and one that
  // shrinks the values but not the bandwidth 3e-5 high, so the tolerance below catches both.
  const int n = 2000;
  std::vector<double> y(n);
  for (int i = 0; i < n; ++i) y[i] = normal_quantile((i + 0.5) / n);
  const double q = smoothed_quantile(y, 0.95);
  EXPECT_NEAR(q, 1.6448536269514729, 1e-5);
  std::vector<double> shifted = y;
  for (double& v : shifted) v += 3.25;
  EXPECT_NEAR(smoothed_quantile(shifted, 0.95) - q, 3.25, 1e-12);
  // Zero variance: the quantile is the common value (to the bandwidth floor).
  EXPECT_NEAR(smoothed_quantile(std::vector<double>(50, 0.7), 0.95), 0.7, 1e-8);
}

TEST(SmoothedQuantile, DerivativesAreExactToSecondOrder) {
  // y_i(t) = a_i + b_i t + c_i t^2 with t the one variable: first derivative by AutoDiff against a central
  // difference of the double function, second by AutoDiff2 against a central difference of the first.
  const int n = 60;
  std::vector<double> a(n), b(n), c(n);
  for (int i = 0; i < n; ++i)
    a[i] = normal_quantile((i + 0.5) / n), b[i] = std::sin(1.3 * i), c[i] = 0.1 * std::cos(0.7 * i);
  auto value = [&](double t) {
    std::vector<double> y(n);
    for (int i = 0; i < n; ++i) y[i] = a[i] + b[i] * t + c[i] * t * t;
    return smoothed_quantile(y, 0.9);
  };
  auto first = [&](double t) {
    std::vector<AutoDiff> y(n);
    const AutoDiff tt = ad_variable(t, 1, 0);
    for (int i = 0; i < n; ++i) y[i] = a[i] + b[i] * tt + c[i] * tt * tt;
    const AutoDiff q = smoothed_quantile(y, 0.9);
    EXPECT_NEAR(q.value(), value(t), 1e-13);
    return q.derivatives()[0];
  };
  const double t0 = 0.4, h = 1e-5;
  const double fd1 = (value(t0 + h) - value(t0 - h)) / (2 * h);
  EXPECT_NEAR(first(t0), fd1, 1e-7 * std::max(1.0, std::abs(fd1)));
  std::vector<AutoDiff2> y(n);
  const AutoDiff2 tt = ad2_variable(t0, 1, 0);
  for (int i = 0; i < n; ++i) y[i] = a[i] + b[i] * tt + c[i] * tt * tt;
  const AutoDiff2 q2 = smoothed_quantile(y, 0.9);
  const double fd2 = (first(t0 + h) - first(t0 - h)) / (2 * h);
  EXPECT_NEAR(q2.derivatives()[0].value(), fd1, 1e-7 * std::max(1.0, std::abs(fd1)));
  EXPECT_NEAR(q2.derivatives()[0].derivatives()[0], fd2, 1e-5 * std::max(1.0, std::abs(fd2)));
  EXPECT_GT(std::abs(fd2), 1e-3);  // a second derivative worth checking
}

namespace {
// The maarco_design_reliability problem on one substrate.
struct Rbdo {
  Problem problem;
  OptimizeSpec spec;
  Substrate substrate;
};
Rbdo reliability_problem(const std::string& substrate, const std::vector<std::string>& sets = {}) {
  Problem p = load("maarco_design_reliability.yaml", sets);
  OptimizeSpec spec = read_optimize_section(p).spec;
  const Substrate s = named(p, substrate);
  return {std::move(p), std::move(spec), s};
}
}  // namespace

TEST(ReliabilityDesign, ChanceRowDerivativesMatchCentralDifferences) {
  for (const char* sub : {"snow", "sandy_loam"}) {
    const Rbdo r = reliability_problem(sub);
    const DesignProblem p(r.problem.vehicle, {r.substrate}, r.spec);
    const int row = p.row(ConstraintKind::reliability, 0);
    ASSERT_GE(row, 0);
    EXPECT_EQ(p.row(ConstraintKind::substrate, 0), -1);  // the chance row replaces the deterministic one
    Eigen::VectorXd lo, hi;
    p.bounds(lo, hi);
    Eigen::VectorXd z = p.start();
    for (int i = 0; i < z.size(); ++i)
      if (hi[i] < kNoBound) z[i] = lo[i] + 0.37 * (hi[i] - lo[i]);
    const fixtures::DerivativeCheck g = fixtures::check_gradient(p, z);
    EXPECT_LT(g.error, 1e-6) << sub << ": " << g;
    const fixtures::WrongJacobian wrong(p, row, p.column(VariableKind::geometry), 0.01);
    EXPECT_GT(fixtures::check_gradient(wrong, z).error, 1e-3);
    Eigen::VectorXd lambda(p.num_constraints());
    for (int j = 0; j < lambda.size(); ++j) lambda[j] = 0.3 + 0.17 * j;
    ASSERT_TRUE(p.has_exact_hessian());
    const fixtures::DerivativeCheck hess = fixtures::check_hessian(p, p.start(), 1.0, lambda);
    EXPECT_LT(hess.error, 1e-5) << sub << ": " << hess;
  }
}

TEST(ReliabilityDesign, FreshMonteCarloReachesTheTargetWithinTheSamplingError) {
  // The done-when of issue 14 item 3 on maarco_design snow: the fresh Monte Carlo reliability of the optimum is
  // within 3 standard errors of the fixed sample's sampling error (sqrt(R (1 - R) / N) with N = 200, combined
  // with the fresh estimate's own) of the target, for both samplings.
  for (const char* sampling : {"lhs", "monte_carlo"}) {
    const Rbdo r = reliability_problem("snow", {std::string("optimize.reliability.sampling=") + sampling});
    const auto t0 = std::chrono::steady_clock::now();
    const DesignResult d = optimize_design(r.problem.vehicle, {r.substrate}, r.spec, SolverKind::slsqp);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(d.solve.status, SolveStatus::converged) << sampling << ": " << d.solve.message;
    ASSERT_EQ(d.reliability.size(), 1u);
    const ReliabilityReport& x = d.reliability[0];
    const double bound = 3 * std::hypot(x.sample_standard_error, x.fresh_standard_error);
    EXPECT_NEAR(x.fresh_reliability, 0.95, bound) << sampling;
    EXPECT_TRUE(x.active) << sampling;
    EXPECT_TRUE(x.within_sampling_error) << sampling;
    EXPECT_EQ(x.fresh_samples, 10000);
    EXPECT_NEAR(x.quantile_utilization, 1.0, 1e-6) << sampling;  // the chance row is active
    EXPECT_NEAR(x.sample_reliability, 0.95, 0.03) << sampling;
    // The deterministic SF 1.2 design carries more: the scatter costs payload at 95 %.
    EXPECT_GT(x.nominal_utilization, 0.0);
    EXPECT_LT(x.nominal_utilization, 1.0) << "the nominal U of a 95 % design stays below 1";
  }
}

namespace {
OptimizeSpec with_reliability(OptimizeSpec spec, double target, int samples, Sampling sampling,
                              std::map<std::string, Distribution> distributions) {
  spec.reliability = ReliabilitySpec{};
  spec.reliability->target = target;
  spec.reliability->samples = samples;
  spec.reliability->sampling = sampling;
  spec.reliability->distributions = std::move(distributions);
  return spec;
}
}  // namespace

TEST(ReliabilityDesign, ZeroScatterGivesTheDeterministicOptimum) {
  // Distributions of zero spread: every draw is the nominal soil, the smoothed quantile of one repeated value is
  // that value, so the reliability-based optimum is the deterministic one (SF 1.2) to 1e-6.
  Problem p = load("maarco_design.yaml");
  OptimizeSpec spec = read_optimize_section(p).spec;
  for (const char* name : {"snow", "dry_sand"}) {
    const Substrate s = named(p, name);
    const DesignResult det = optimize_design(p.vehicle, {s}, spec, SolverKind::slsqp, tight());
    const OptimizeSpec rel = with_reliability(spec, 0.95, 20, Sampling::monte_carlo,
                                              {{"cohesion", {Distribution::Shape::lognormal, 0, 0}},
                                               {"mu_drive", {Distribution::Shape::uniform, 0, 0}}});
    const DesignResult r = optimize_design(p.vehicle, {s}, rel, SolverKind::slsqp, tight());
    ASSERT_EQ(r.solve.status, SolveStatus::converged) << r.solve.message;
    EXPECT_NEAR(r.max_payload / det.max_payload, 1.0, 1e-6) << name;
    EXPECT_NEAR(r.design.drive.pitch_angle / det.design.drive.pitch_angle, 1.0, 1e-5) << name;
  }
}

TEST(ReliabilityDesign, MedianTargetGivesTheNominalDesign) {
  // paper_maarco: the optimum is the upper corner of the D x h box with the soil row active, so the payload is
  // set by that row alone. ln U is decreasing in the cohesion, so its median over the draws is ln U at the
  // median cohesion; a normal cohesion is symmetric about the nominal value, so at target 0.5 the chance row is
  // U(nominal) <= 1/SF: the deterministic optimum, up to the smoothing and the sample's median (LHS, 400 draws).
  Problem p = load("paper_maarco.yaml");
  OptimizeSpec spec = read_optimize_section(p).spec;
  for (const char* name : {"snow", "dry_sand"}) {
    const Substrate s = named(p, name);
    const DesignResult det = optimize_design(p.vehicle, {s}, spec, SolverKind::slsqp, tight());
    OptimizeSpec rel = with_reliability(spec, 0.5, 400, Sampling::latin_hypercube,
                                        {{"cohesion", {Distribution::Shape::normal, 0.2, 0}}});
    const DesignResult r = optimize_design(p.vehicle, {s}, rel, SolverKind::slsqp, tight());
    ASSERT_EQ(r.solve.status, SolveStatus::converged) << r.solve.message;
    EXPECT_NEAR(r.max_payload / det.max_payload, 1.0, 3e-3) << name;
    EXPECT_NEAR(r.design.drive.ballast_diameter, det.design.drive.ballast_diameter, 1e-9) << name;  // the same corner
    // ... and a higher target costs payload, monotonically.
    double last = r.max_payload;
    for (double target : {0.8, 0.95, 0.99}) {
      rel.reliability->target = target;
      const DesignResult t = optimize_design(p.vehicle, {s}, rel, SolverKind::slsqp, tight());
      ASSERT_EQ(t.solve.status, SolveStatus::converged) << t.solve.message;
      EXPECT_LT(t.max_payload, last) << name << " " << target;
      last = t.max_payload;
    }
  }
}

TEST(ReliabilityDesign, IpoptAndSlsqpAgree) {
  const Rbdo r = reliability_problem("snow");
  SolveOptions exact = tight();
  exact.exact_hessian = true;
  const DesignResult a = optimize_design(r.problem.vehicle, {r.substrate}, r.spec, SolverKind::ipopt, exact);
  const DesignResult b = optimize_design(r.problem.vehicle, {r.substrate}, r.spec, SolverKind::slsqp, tight());
  ASSERT_EQ(a.solve.status, SolveStatus::converged) << a.solve.message;
  ASSERT_EQ(b.solve.status, SolveStatus::converged) << b.solve.message;
  EXPECT_NEAR(a.max_payload / b.max_payload, 1.0, 1e-6);
}

TEST(ReliabilityDesign, BadBlocksNameTheFileAndTheKey) {
  const std::string file = kSource + "/problems/maarco_design_reliability.yaml";
  auto error_of = [&](const std::string& set) -> std::string {
    try {
      const Problem p = load_problem(file, {set});
      (void)read_optimize_section(p);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  const std::string target = error_of("optimize.reliability.target=1.5");
  EXPECT_NE(target.find("maarco_design_reliability.yaml"), std::string::npos) << target;
  EXPECT_NE(target.find("optimize.reliability.target"), std::string::npos) << target;
  EXPECT_NE(error_of("optimize.reliability.target=0").find("(0, 1)"), std::string::npos);
  const std::string samples = error_of("optimize.reliability.samples=5");
  EXPECT_NE(samples.find("optimize.reliability.samples"), std::string::npos) << samples;
  // A misspelt property and an unknown distribution, in a copy of the file in the temporary folder (its
  // substrate by path).
  auto error_in_copy = [&](const std::string& from, const std::string& to) -> std::string {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    std::string body = text.str();
    body.replace(body.find(from), from.size(), to);
    const std::string list = "substrates: [dry_sand, sandy_loam, clayey_soil, snow]";
    body.replace(body.find(list), list.size(), "substrates: [" + kSource + "/problems/substrates/snow.yaml]");
    const std::string copy = (std::filesystem::temp_directory_path() /
                              ("reliability_test_" + std::to_string(::getpid()) + ".yaml")).string();
    std::ofstream(copy) << body;
    std::string what;
    try {
      (void)read_optimize_section(load_problem(copy));
    } catch (const ConfigError& e) {
      what = e.what();
    }
    std::remove(copy.c_str());
    return what;
  };
  const std::string property = error_in_copy("cohesion: {dist: lognormal", "cohesio: {dist: lognormal");
  EXPECT_NE(property.find("optimize.reliability.distributions.cohesio"), std::string::npos) << property;
  EXPECT_NE(property.find("did you mean 'cohesion'"), std::string::npos) << property;
  const std::string shape = error_in_copy("dist: lognormal", "dist: weibull");
  EXPECT_NE(shape.find("optimize.reliability.distributions.cohesion.dist"), std::string::npos) << shape;
  const std::string wide = error_in_copy("cohesion: {dist: lognormal, cv: 0.3}", "cohesion: {dist: normal, cv: 2}");
  EXPECT_NE(wide.find("optimize.reliability.distributions"), std::string::npos) << wide;
  EXPECT_NE(wide.find("outside the model's domain"), std::string::npos) << wide;
  const std::string sampling = error_of("optimize.reliability.sampling=sobol");
  EXPECT_NE(sampling.find("optimize.reliability.sampling"), std::string::npos) << sampling;
  EXPECT_NE(sampling.find("lhs"), std::string::npos) << sampling;
}

TEST(ReliabilityDesign, RefusedWithTheTerramechanicsTier) {
  // Each draw would need its own Bekker sinkage and slip: a DesignError naming the block, not a silent nominal.
  Problem p = load("maarco_terramechanics.yaml");
  OptimizeSpec spec = read_optimize_section(p).spec;
  spec.reliability = ReliabilitySpec{};
  spec.reliability->distributions["cohesion"] = Distribution{Distribution::Shape::lognormal, 0.3, 0};
  try {
    const DesignProblem problem(p.vehicle, p.substrates, spec);
    FAIL() << "a reliability block with the tier was accepted";
  } catch (const DesignError& e) {
    EXPECT_EQ(e.key(), "optimize.reliability");
  }
}
