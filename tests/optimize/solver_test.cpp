#include "screwprop/optimize/solver.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "gradient_check.hpp"
#include "hs071.hpp"

using namespace screwprop;

class Hs071EverySolver : public ::testing::TestWithParam<SolverKind> {};

TEST_P(Hs071EverySolver, FindsTheKnownOptimum) {
  const fixtures::Hs071 p;
  SolveOptions o;
  o.global_evaluations = 40000;
  const SolveResult r = solve(p, GetParam(), o);
  ASSERT_EQ(r.status, SolveStatus::converged) << r.message;
  EXPECT_NEAR(r.objective, fixtures::kHs071Optimum, 1e-6 * fixtures::kHs071Optimum) << r.message;
  const Eigen::Vector4d x_star(1, 4.742999644, 3.821149979, 1.379408293);
  EXPECT_LT((r.x - x_star).cwiseAbs().maxCoeff(), 1e-4) << r.x.transpose();
  EXPECT_LT(r.max_violation, 1e-6);
  EXPECT_GT(r.evaluations, 0);
}

INSTANTIATE_TEST_SUITE_P(AllSolvers, Hs071EverySolver,
                         ::testing::Values(SolverKind::ipopt, SolverKind::slsqp, SolverKind::mma, SolverKind::cobyla,
                                           SolverKind::isres),
                         [](const auto& info) { return std::string(solver_info(info.param).name); });

TEST(GradientCheck, Hs071DerivativesAreRightAndAWrongOneIsCaught) {
  const fixtures::Hs071 p;
  const Eigen::Vector4d x(1.3, 4.1, 3.7, 1.6);
  const fixtures::DerivativeCheck good = fixtures::check_gradient(p, x);
  EXPECT_LT(good.error, 1e-7) << good;
  const fixtures::WrongJacobian wrong(p, 1, 2, 0.01);  // 1 % off in one entry
  const fixtures::DerivativeCheck caught = fixtures::check_gradient(wrong, x);
  EXPECT_GT(caught.error, 1e-3);
  // The report names the spoiled entry.
  EXPECT_EQ(caught.row, 1) << caught;
  EXPECT_EQ(caught.column, 2) << caught;
  EXPECT_EQ(caught.row_name, p.constraint_name(1));
  EXPECT_EQ(caught.column_name, p.variable_name(2));
}

TEST(GradientCheck, Hs071HessianIsRightAndAWrongOneIsCaught) {
  const fixtures::Hs071 p;
  const Eigen::Vector4d x(1.3, 4.1, 3.7, 1.6);
  const Eigen::Vector2d lambda(-0.55, 0.16);
  const fixtures::DerivativeCheck good = fixtures::check_hessian(p, x, 1.0, lambda);
  EXPECT_LT(good.error, 1e-7) << good;
  const fixtures::WrongJacobian wrong(p, -1, 0, 0.01);
  const fixtures::DerivativeCheck caught = fixtures::check_hessian(wrong, x, 1.0, lambda);
  EXPECT_GT(caught.error, 1e-3);
  EXPECT_EQ(caught.row, 0) << caught;
  EXPECT_EQ(caught.column, 0) << caught;
}

TEST(Solver, IpoptWithTheExactHessianFindsHs071) {
  const fixtures::Hs071 p;
  SolveOptions o;
  o.exact_hessian = true;
  const SolveResult r = solve(p, SolverKind::ipopt, o);
  ASSERT_EQ(r.status, SolveStatus::converged) << r.message;
  EXPECT_NEAR(r.objective, fixtures::kHs071Optimum, 1e-6 * fixtures::kHs071Optimum);
  EXPECT_LE(r.iterations, 10);  // Ipopt's own example takes 8 with the exact Hessian
}

TEST(Solver, NamesRoundTrip) {
  for (const auto& s : kSolvers) EXPECT_EQ(parse_solver(s.name), s.kind);
  EXPECT_FALSE(parse_solver("simplex"));
  EXPECT_NE(solver_names().find("ipopt"), std::string::npos);
}

TEST(Solver, EmptyBoundsAreInfeasible) {
  struct Empty : fixtures::Hs071 {
    void bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const override {
      Hs071::bounds(lo, hi);
      lo[2] = 6;  // above the upper bound 5
    }
  } p;
  for (auto k : {SolverKind::ipopt, SolverKind::slsqp}) EXPECT_EQ(solve(p, k).status, SolveStatus::infeasible);
}

TEST(Solver, InfeasibleConstraintsAreReported) {
  struct Impossible : fixtures::Hs071 {
    void constraint_bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const override {
      Hs071::constraint_bounds(lo, hi);
      lo[0] = 1000;  // x1 x2 x3 x4 <= 625 within the bounds
    }
  } p;
  for (auto k : {SolverKind::ipopt, SolverKind::slsqp, SolverKind::cobyla}) {
    const SolveResult r = solve(p, k);
    EXPECT_NE(r.status, SolveStatus::converged) << solver_info(k).name << ": " << r.message;
  }
}

TEST(Solver, CallbackExceptionStopsTheSolverAndIsRethrown) {
  struct Throws : fixtures::Hs071 {
    mutable int calls = 0;
    Eigen::VectorXd constraints(const Eigen::VectorXd& x) const override {
      if (++calls == 5) throw std::runtime_error("callback failed on purpose");
      return Hs071::constraints(x);
    }
  };
  for (auto k : {SolverKind::ipopt, SolverKind::slsqp, SolverKind::mma, SolverKind::cobyla}) {
    Throws p;
    EXPECT_THROW(
        {
          try {
            solve(p, k);
          } catch (const std::runtime_error& e) {
            EXPECT_STREQ(e.what(), "callback failed on purpose");
            throw;
          }
        },
        std::runtime_error)
        << solver_info(k).name;
    EXPECT_LE(p.calls, 6) << solver_info(k).name << " went on calling after the exception";
  }
}

TEST(Solver, MultiStartIsReproducible) {
  const fixtures::Hs071 p;
  SolveOptions o;
  o.starts = 4;
  o.seed = 42;
  const SolveResult a = solve(p, SolverKind::slsqp, o), b = solve(p, SolverKind::slsqp, o);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.start_index, b.start_index);
  EXPECT_EQ(a.evaluations, b.evaluations);
}
