#include "screwprop/study/substrate_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <unsupported/Eigen/NonLinearOptimization>

namespace screwprop {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Residuals r(x) and their Jacobian dr/dx, for Eigen's MINPACK-style Levenberg-Marquardt.
struct LsqProblem {
  int m = 0, nx = 0;
  Covariance covariance = Covariance::sandwich;
  std::function<void(const VectorXd&, VectorXd&)> residual;
  std::function<void(const VectorXd&, MatrixXd&)> jacobian;
};

struct LmFunctor {
  const LsqProblem& p;
  int values() const { return p.m; }
  int inputs() const { return p.nx; }
  int operator()(const VectorXd& x, VectorXd& f) const {
    p.residual(x, f);
    return f.allFinite() ? 0 : -1;
  }
  int df(const VectorXd& x, MatrixXd& j) const {
    p.jacobian(x, j);
    return j.allFinite() ? 0 : -1;
  }
};

struct LmResult {
  VectorXd x;
  VectorXd r;
  MatrixXd cov;  // the covariance the fit reports: HC3 sandwich or s^2 (J^T J)^-1 (LsqProblem::covariance)
  double s = 0;
  int dof = 0, iterations = 0;
};

// The heteroscedasticity-consistent covariance HC3 (MacKinnon & White 1985; Long & Ervin 2000 recommend it for
// small samples): (J^T J)^-1 [sum_i J_i^T J_i r_i^2 / (1 - h_ii)^2] (J^T J)^-1, h the hat matrix's diagonal.
// It stays right when the readings' spread grows with the reading, which bevameters give and the classical
// s^2 (J^T J)^-1 misses (docs/model.md §9.8). `inv` is (J^T J)^-1 of the same (column-scaled) Jacobian.
MatrixXd hc3(const MatrixXd& j, const VectorXd& r, const MatrixXd& inv) {
  MatrixXd meat = MatrixXd::Zero(j.cols(), j.cols());
  for (int i = 0; i < j.rows(); ++i) {
    const Eigen::RowVectorXd ji = j.row(i);
    const double h = (ji * inv * ji.transpose())(0, 0);
    const double w = r[i] / std::max(1 - h, 1e-12);
    meat += ji.transpose() * ji * (w * w);
  }
  return inv * meat * inv;
}

LmResult solve(const LsqProblem& p, VectorXd x, const char* what) {
  LmFunctor f{p};
  Eigen::LevenbergMarquardt<LmFunctor> lm(f);
  lm.parameters.maxfev = 2000;
  lm.parameters.xtol = 1e-12;
  lm.parameters.ftol = 1e-12;
  const auto status = lm.minimize(x);
  if (status == Eigen::LevenbergMarquardtSpace::ImproperInputParameters ||
      status == Eigen::LevenbergMarquardtSpace::UserAsked || !x.allFinite())
    throw std::invalid_argument(fmt::format("the {} fit did not converge (Levenberg-Marquardt status {})", what, static_cast<int>(status)));
  LmResult out;
  out.x = x;
  out.r.resize(p.m);
  p.residual(x, out.r);
  MatrixXd j(p.m, p.nx);
  p.jacobian(x, j);
  out.dof = p.m - p.nx;
  out.iterations = static_cast<int>(lm.iter);
  out.s = out.dof > 0 ? std::sqrt(out.r.squaredNorm() / out.dof) : kNaN;
  // The readings must determine every parameter: the Jacobian, its columns scaled to unit length (k_phi's is
  // a million times n's), has full rank. One sinkage for every reading, or one displacement for every shear
  // reading, leaves a direction free; the fit is then refused rather than reported with meaningless errors.
  Eigen::VectorXd norms = j.colwise().norm().transpose();
  if (!(norms.array() > 0).all())
    throw std::invalid_argument(fmt::format("the readings do not determine the {} parameters (a parameter has no effect on them)", what));
  const MatrixXd js = j * norms.cwiseInverse().asDiagonal();
  Eigen::ColPivHouseholderQR<MatrixXd> qr(js);
  qr.setThreshold(1e-9);
  if (qr.rank() < p.nx)
    throw std::invalid_argument(fmt::format(
        "the readings do not determine the {} parameters (rank {} of {}): give readings at more than one sinkage or displacement",
        what, qr.rank(), p.nx));
  const MatrixXd inv = (js.transpose() * js).inverse();
  const auto unscale = [&](const MatrixXd& c) { return MatrixXd(norms.cwiseInverse().asDiagonal() * c * norms.cwiseInverse().asDiagonal()); };
  out.cov = unscale(p.covariance == Covariance::sandwich ? hc3(js, out.r, inv) : MatrixXd(inv * (out.s * out.s)));
  return out;
}

double t95(int dof) {
  if (dof <= 0) return kNaN;
  return boost::math::quantile(boost::math::complement(boost::math::students_t(dof), 0.025));
}

Estimate estimate(double value, double se, int dof) { return {value, se, se * t95(dof)}; }

// A parameter fitted as its logarithm (so that it stays positive): its value and, by the delta method, its
// standard error value * se(ln value).
Estimate log_estimate(double log_value, double log_variance, int dof) {
  const double v = std::exp(log_value);
  return estimate(v, v * std::sqrt(log_variance), dof);
}

// Akaike's information criterion of a least-squares fit under Gaussian residuals: N ln(RSS/N) + 2 p.
double aic(double rss, int points, int parameters) {
  return points * std::log(rss / points) + 2.0 * parameters;
}

// Points whose |standardised residual| exceeds the rule's limit.
std::vector<int> outliers(const VectorXd& r, double s) {
  std::vector<int> out;
  if (!(s > 0)) return out;
  for (int i = 0; i < r.size(); ++i)
    if (std::abs(r[i] / s) > kOutlierLimit) out.push_back(i);
  return out;
}

double r_squared(const std::vector<double>& y, const std::vector<double>& res) {
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double ss_tot = 0, ss_res = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    ss_tot += (y[i] - mean) * (y[i] - mean);
    ss_res += res[i] * res[i];
  }
  return ss_tot > 0 ? 1 - ss_res / ss_tot : kNaN;
}

// The start of the Bekker fit: n from the slopes of ln p on ln z per plate, then k_c, k_phi by linear least
// squares of p / z^n against 1/b.
VectorXd bekker_start(const std::vector<const PlatePoint*>& pts, const std::vector<double>& w) {
  std::map<double, std::vector<const PlatePoint*>> by_plate;
  for (const auto* p : pts)
    if (p->p > 0) by_plate[p->b].push_back(p);
  double n_sum = 0;
  int n_count = 0;
  for (const auto& [b, ps] : by_plate) {
    if (ps.size() < 2) continue;
    double mx = 0, my = 0;
    for (const auto* p : ps) mx += std::log(p->z), my += std::log(p->p);
    mx /= static_cast<double>(ps.size()), my /= static_cast<double>(ps.size());
    double sxy = 0, sxx = 0;
    for (const auto* p : ps) sxy += (std::log(p->z) - mx) * (std::log(p->p) - my), sxx += (std::log(p->z) - mx) * (std::log(p->z) - mx);
    if (sxx > 0) n_sum += sxy / sxx * static_cast<double>(ps.size()), n_count += static_cast<int>(ps.size());
  }
  const double n0 = n_count > 0 && n_sum / n_count > 0 ? n_sum / n_count : 1.0;
  MatrixXd a(static_cast<int>(pts.size()), 2);
  VectorXd y(static_cast<int>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double zn = std::pow(pts[i]->z, n0);
    a(static_cast<int>(i), 0) = w[i] * zn / pts[i]->b;
    a(static_cast<int>(i), 1) = w[i] * zn;
    y[static_cast<int>(i)] = w[i] * pts[i]->p;
  }
  const Eigen::Vector2d k = a.colPivHouseholderQr().solve(y);
  return Eigen::Vector3d(n0, k[0], k[1]);
}

}  // namespace

HumpFit fit_hump(const ShearData& d, const std::vector<ShearCurve>& curves) {
  const int m = static_cast<int>(curves.size());
  std::map<std::string, int> curve_of;
  for (int k = 0; k < m; ++k) curve_of[curves[static_cast<std::size_t>(k)].test] = k;
  // x = (ln K_w, K_r, tau_p,1..m); start: K_w where each test peaks (median), K_r = last / peak (mean).
  VectorXd x(m + 2);
  std::vector<double> kw;
  double kr = 0;
  for (int k = 0; k < m; ++k) {
    double top = 0, at = 0, last = 0;
    for (const auto& p : d.points)
      if (p.test == curves[static_cast<std::size_t>(k)].test) {
        if (p.tau > top) top = p.tau, at = p.j;
        last = p.tau;
      }
    x[k + 2] = top;
    kw.push_back(std::max(at, 1e-6));
    kr += top > 0 ? std::clamp(last / top, 0.05, 1.0) : 1.0;
  }
  std::sort(kw.begin(), kw.end());
  x[0] = std::log(kw[kw.size() / 2]);
  x[1] = kr / m;
  const double em1 = 1 - std::exp(-1.0);
  LsqProblem pr;
  pr.m = static_cast<int>(d.points.size());
  pr.nx = m + 2;
  auto shape = [&](double j, double kwv, double krv, double* d_kw, double* d_kr) {
    const double a = 1 / (krv * em1) - 1, e1 = std::exp(1 - j / kwv), e2 = std::exp(-j / kwv);
    const double f = krv * (1 + a * e1) * (1 - e2);
    if (d_kw) {  // d f / d ln K_w = K_w df/dK_w
      const double dk = krv * (a * e1 * j / (kwv * kwv) * (1 - e2) + (1 + a * e1) * (-e2 * j / (kwv * kwv)));
      *d_kw = dk * kwv;
    }
    if (d_kr) *d_kr = (1 + a * e1) * (1 - e2) + krv * (-1 / (krv * krv * em1)) * e1 * (1 - e2);
    return f;
  };
  pr.residual = [&](const VectorXd& v, VectorXd& r) {
    for (int i = 0; i < pr.m; ++i) {
      const auto& p = d.points[static_cast<std::size_t>(i)];
      r[i] = p.tau - v[curve_of[p.test] + 2] * shape(p.j, std::exp(v[0]), v[1], nullptr, nullptr);
    }
  };
  pr.jacobian = [&](const VectorXd& v, MatrixXd& j) {
    j.setZero();
    for (int i = 0; i < pr.m; ++i) {
      const auto& p = d.points[static_cast<std::size_t>(i)];
      const int c = curve_of[p.test] + 2;
      double dkw = 0, dkr = 0;
      const double f = shape(p.j, std::exp(v[0]), v[1], &dkw, &dkr);
      j(i, 0) = -v[c] * dkw;
      j(i, 1) = -v[c] * dkr;
      j(i, c) = -f;
    }
  };
  const LmResult fit = solve(pr, x, "hump (Wong type B)");
  HumpFit out;
  out.K_w = log_estimate(fit.x[0], fit.cov(0, 0), fit.dof);
  out.K_r = estimate(fit.x[1], std::sqrt(fit.cov(1, 1)), fit.dof);
  for (int k = 0; k < m; ++k) out.peaks.push_back(estimate(fit.x[k + 2], std::sqrt(fit.cov(k + 2, k + 2)), fit.dof));
  std::vector<double> y, r;
  for (int i = 0; i < pr.m; ++i) y.push_back(d.points[static_cast<std::size_t>(i)].tau), r.push_back(fit.r[i]);
  out.r_squared = r_squared(y, r);
  const double ss = fit.r.squaredNorm();
  out.rms_residual = std::sqrt(ss / pr.m);
  out.aic = aic(ss, pr.m, pr.nx);
  out.points = pr.m;
  out.dof = fit.dof;
  return out;
}

double runs_test_z(const std::vector<std::vector<double>>& sequences) {
  double runs = 0, mean = 0, var = 0;
  int used = 0;
  for (const auto& r : sequences) {
    double np = 0, nm = 0;
    int seq_runs = 0;
    int last = 0;
    for (double v : r) {
      const int sign = v > 0 ? 1 : (v < 0 ? -1 : 0);
      if (sign == 0) continue;
      (sign > 0 ? np : nm) += 1;
      if (sign != last) ++seq_runs;
      last = sign;
    }
    const double n = np + nm;
    if (n < 2) continue;
    runs += seq_runs;
    mean += 2 * np * nm / n + 1;
    var += 2 * np * nm * (2 * np * nm - n) / (n * n * (n - 1));
    used += static_cast<int>(n);
  }
  return used >= 10 && var > 0 ? (runs - mean) / std::sqrt(var) : kNaN;
}

namespace {
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {  // ties get their mean rank
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return r;
}
}  // namespace

double spread_trend(const std::vector<double>& fitted, const std::vector<double>& residuals) {
  if (fitted.size() < 10) return kNaN;
  std::vector<double> a(residuals.size());
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = std::abs(residuals[i]);
  const auto rx = ranks(fitted), ry = ranks(a);
  const double n = static_cast<double>(rx.size()), m = (n - 1) / 2;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i)
    sxy += (rx[i] - m) * (ry[i] - m), sxx += (rx[i] - m) * (rx[i] - m), syy += (ry[i] - m) * (ry[i] - m);
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : kNaN;
}

namespace {
// The thresholds of the diagnostics: a runs test at z < -3 (one-sided p ~ 0.001: rarely by chance), a spread
// trend above 0.5 with at least 10 readings, parameters correlated beyond 0.99.
constexpr double kRunsZ = -3.0, kSpreadTrend = 0.5, kInseparable = 0.99;

void diagnose_residuals(std::vector<FitWarning>& out, const std::vector<std::vector<double>>& sequences,
                        const std::vector<double>& fitted, const std::vector<double>& weighted, const char* what,
                        bool suggest_weights) {
  const double z = runs_test_z(sequences);
  if (z < kRunsZ)
    out.push_back({"structured", fmt::format("the {} residuals run in long stretches of one sign (runs test z = {:.2f}): "
                                             "the model misses the curves' shape", what, z)});
  const double rho = spread_trend(fitted, weighted);
  if (rho > kSpreadTrend)
    out.push_back({"fanning", fmt::format("the {} residuals' spread grows with the reading (Spearman rho = {:.2f}){}", what, rho,
                                          suggest_weights ? ": fit with --weights estimated or relative" : "")});
}
}  // namespace

double bekker_pressure(double n, double k_c, double k_phi, double b, double z) { return (k_c / b + k_phi) * std::pow(z, n); }

namespace {
// Weights from the residuals of a first, uniform fit (docs/model.md §9.8): the readings' variance modelled as
// sigma^2(p) = a + b p^2 (a transducer floor and a class of the reading), a and b >= 0 by least squares on the
// squared residuals; each reading weighted by 1 / sigma(p_fitted). b = 0 gives uniform weights back.
std::vector<double> estimated_weights(const SinkageData& d, const BekkerFit& first, double& floor_sd, double& relative_sd) {
  std::vector<double> f2, r2;
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    if (!first.used[i]) continue;
    const auto& p = d.points[i];
    const double fitted = p.p - first.residuals[i];
    f2.push_back(fitted * fitted);
    r2.push_back(first.residuals[i] * first.residuals[i]);
  }
  const int m = static_cast<int>(f2.size());
  MatrixXd a(m, 2);
  VectorXd y(m);
  for (int i = 0; i < m; ++i) a(i, 0) = 1, a(i, 1) = f2[static_cast<std::size_t>(i)], y[i] = r2[static_cast<std::size_t>(i)];
  // Squared residuals scatter like sd^2 chi^2_1, so after a first unweighted round the regression is reweighted
  // by 1/sd^4 of the previous estimate, three times (iteratively reweighted least squares for a variance function).
  Eigen::Vector2d ab(y.mean(), 0.0);
  for (int round = 0; round < 4; ++round) {
    VectorXd w(m);
    for (int i = 0; i < m; ++i) {
      const double v = round == 0 ? 1.0 : std::max(ab[0] + ab[1] * a(i, 1), 1e-300);
      w[i] = 1 / v;
    }
    Eigen::Vector2d next = (w.asDiagonal() * a).colPivHouseholderQr().solve(w.asDiagonal() * y);
    if (next[1] < 0) next = {y.mean(), 0.0};                                  // no growth with the reading: uniform
    if (next[0] < 0) {                                                       // all proportional
      const VectorXd wa = w.asDiagonal() * a.col(1);
      next = {0.0, wa.dot(w.asDiagonal() * y) / wa.squaredNorm()};
    }
    ab = next;
  }
  floor_sd = std::sqrt(ab[0]);
  relative_sd = std::sqrt(ab[1]);
  std::vector<double> w(d.points.size(), 1.0);
  double mean = 0;
  int count = 0;
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const double fitted = first.used[i] ? d.points[i].p - first.residuals[i] : d.points[i].p;
    const double sd = std::sqrt(ab[0] + ab[1] * fitted * fitted);
    w[i] = sd > 0 ? 1 / sd : 1.0;
    if (first.used[i]) mean += w[i], ++count;
  }
  for (auto& v : w) v /= (count ? mean / count : 1.0);                   // weights of mean 1: s keeps its scale
  return w;
}
}  // namespace

BekkerFit fit_bekker(const SinkageData& d, PressureWeighting weighting, Covariance covariance) {
  BekkerFit out;
  out.weighting = weighting;
  out.covariance_estimator = covariance;
  out.used.assign(d.points.size(), false);
  std::vector<double> weight_of(d.points.size(), 1.0);
  if (weighting == PressureWeighting::estimated) {
    const BekkerFit first = fit_bekker(d, PressureWeighting::uniform, covariance);
    weight_of = estimated_weights(d, first, out.noise_floor_sd, out.noise_relative_sd);
  }
  for (std::size_t i = 0; i < d.points.size(); ++i)
    if (weighting == PressureWeighting::relative && d.points[i].p > 0) weight_of[i] = 1 / d.points[i].p;
  std::vector<int> index;  // input points in the fit
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const auto& p = d.points[i];
    if (p.z > 0 && (weighting != PressureWeighting::relative || p.p > 0)) index.push_back(static_cast<int>(i));
  }
  VectorXd x;
  LmResult res;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<const PlatePoint*> pts;
    std::vector<double> w;
    std::vector<double> sizes;
    for (int i : index) {
      pts.push_back(&d.points[static_cast<std::size_t>(i)]);
      w.push_back(weight_of[static_cast<std::size_t>(i)]);
      sizes.push_back(pts.back()->b);
    }
    std::sort(sizes.begin(), sizes.end());
    if (std::unique(sizes.begin(), sizes.end()) - sizes.begin() < 2)
      throw std::invalid_argument("the Bekker fit needs readings (z > 0) under at least two plate sizes to separate k_c from k_phi");
    if (pts.size() < 4) throw std::invalid_argument(fmt::format("the Bekker fit needs at least 4 readings with z > 0, has {}", pts.size()));
    LsqProblem pr;
    pr.m = static_cast<int>(pts.size());
    pr.nx = 3;
    pr.covariance = covariance;
    pr.residual = [&](const VectorXd& v, VectorXd& r) {
      for (int i = 0; i < pr.m; ++i) {
        const auto* p = pts[static_cast<std::size_t>(i)];
        r[i] = w[static_cast<std::size_t>(i)] * (p->p - bekker_pressure(v[0], v[1], v[2], p->b, p->z));
      }
    };
    pr.jacobian = [&](const VectorXd& v, MatrixXd& j) {
      for (int i = 0; i < pr.m; ++i) {
        const auto* p = pts[static_cast<std::size_t>(i)];
        const double zn = std::pow(p->z, v[0]), wi = w[static_cast<std::size_t>(i)];
        j(i, 0) = -wi * (v[1] / p->b + v[2]) * zn * std::log(p->z);
        j(i, 1) = -wi * zn / p->b;
        j(i, 2) = -wi * zn;
      }
    };
    x = pass == 0 ? bekker_start(pts, w) : x;
    res = solve(pr, x, "Bekker");
    x = res.x;
    const auto bad = outliers(res.r, res.s);
    if (pass == 1 || bad.empty()) break;
    std::vector<int> keep;
    for (int k = 0; k < static_cast<int>(index.size()); ++k) {
      if (std::find(bad.begin(), bad.end(), k) != bad.end())
        out.dropped.push_back({d.points[static_cast<std::size_t>(index[static_cast<std::size_t>(k)])].row, res.r[k] / res.s});
      else
        keep.push_back(index[static_cast<std::size_t>(k)]);
    }
    index = keep;
  }
  out.covariance = res.cov;
  out.n = estimate(x[0], std::sqrt(res.cov(0, 0)), res.dof);
  out.k_c = estimate(x[1], std::sqrt(res.cov(1, 1)), res.dof);
  out.k_phi = estimate(x[2], std::sqrt(res.cov(2, 2)), res.dof);
  out.s = res.s;
  out.dof = res.dof;
  out.points = static_cast<int>(index.size());
  out.iterations = res.iterations;
  out.residuals.assign(d.points.size(), 0.0);
  std::vector<double> y, r;
  for (int i : index) {
    const auto& p = d.points[static_cast<std::size_t>(i)];
    const double ri = p.p - bekker_pressure(x[0], x[1], x[2], p.b, p.z);
    out.residuals[static_cast<std::size_t>(i)] = ri;
    out.used[static_cast<std::size_t>(i)] = true;
    y.push_back(p.p);
    r.push_back(ri);
  }
  out.r_squared = r_squared(y, r);
  double ss = 0;
  for (double v : r) ss += v * v;
  out.rms_residual = std::sqrt(ss / static_cast<double>(r.size()));
  // Diagnostics: residuals per plate in the order of sinkage; the spread trend on the weighted residuals
  // (what the fit assumed of equal spread).
  std::map<double, std::vector<std::pair<double, double>>> by_plate;
  std::vector<double> fitted, weighted;
  for (int i : index) {
    const auto& p = d.points[static_cast<std::size_t>(i)];
    const double ri = out.residuals[static_cast<std::size_t>(i)];
    by_plate[p.b].push_back({p.z, ri});
    fitted.push_back(p.p - ri);
    weighted.push_back(ri * weight_of[static_cast<std::size_t>(i)]);
  }
  std::vector<std::vector<double>> sequences;
  for (auto& [b, pts] : by_plate) {
    std::sort(pts.begin(), pts.end());
    sequences.emplace_back();
    for (const auto& [z, ri] : pts) sequences.back().push_back(ri);
  }
  diagnose_residuals(out.warnings, sequences, fitted, weighted, "plate-sinkage", weighting == PressureWeighting::uniform);
  const double corr = out.covariance(1, 2) / std::sqrt(out.covariance(1, 1) * out.covariance(2, 2));
  if (std::abs(corr) > kInseparable)
    out.warnings.push_back({"inseparable", fmt::format("k_c and k_phi are nearly inseparable (correlation {:.4f}): the plate "
                                                       "sizes do not tell them apart; test plates that differ more", corr)});
  if (out.k_c.value < 0)
    out.warnings.push_back({"pinned", fmt::format("k_c is fitted below zero ({:.4g} N/m^(n+1)), outside its range: a substrate file "
                                                  "writes 0, and the fit's intervals do not hold for the value written",
                                                  out.k_c.value)});
  return out;
}

ShearFit fit_shear(const ShearData& d, ShearStrength strength, Covariance covariance, ShearModel model) {
  ShearFit out;
  out.strength = strength;
  // The tests in the order they appear, each with its points.
  std::vector<std::string> order;
  std::map<std::string, std::vector<int>> members;
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const auto& p = d.points[i];
    if (!members.count(p.test)) order.push_back(p.test);
    members[p.test].push_back(static_cast<int>(i));
  }
  for (const auto& name : order) {
    const auto& idx = members[name];
    ShearCurve c;
    c.test = name;
    c.sigma = d.points[static_cast<std::size_t>(idx.front())].sigma;
    int at = idx.back();
    if (strength == ShearStrength::peak)
      for (int i : idx)
        if (d.points[static_cast<std::size_t>(i)].tau > d.points[static_cast<std::size_t>(at)].tau) at = i;
    c.strength = d.points[static_cast<std::size_t>(at)].tau;
    c.strength_row = d.points[static_cast<std::size_t>(at)].row;
    if (!(c.strength > 0))
      throw std::invalid_argument(fmt::format("shear test '{}' (row {}) has no positive shear stress", name, c.strength_row));
    out.curves.push_back(c);
  }
  // Mohr-Coulomb: linear least squares of the strengths on [1, sigma].
  const int m = static_cast<int>(out.curves.size());
  MatrixXd a(m, 2);
  VectorXd y(m);
  std::vector<double> sig;
  for (int i = 0; i < m; ++i) {
    a(i, 0) = 1;
    a(i, 1) = out.curves[static_cast<std::size_t>(i)].sigma;
    y[i] = out.curves[static_cast<std::size_t>(i)].strength;
    sig.push_back(a(i, 1));
  }
  std::sort(sig.begin(), sig.end());
  if (std::unique(sig.begin(), sig.end()) - sig.begin() < 2)
    throw std::invalid_argument("the Mohr-Coulomb fit needs shear tests at at least two normal pressures");
  const Eigen::Vector2d beta = a.colPivHouseholderQr().solve(y);
  const VectorXd res = y - a * beta;
  out.mc_dof = m - 2;
  const double s2 = out.mc_dof > 0 ? res.squaredNorm() / out.mc_dof : kNaN;
  out.covariance = (a.transpose() * a).inverse() * s2;
  std::vector<double> yv(y.data(), y.data() + m), rv(res.data(), res.data() + m);
  out.mc_r_squared = r_squared(yv, rv);
  out.cohesion = estimate(beta[0], std::sqrt(out.covariance(0, 0)), out.mc_dof);
  const double tp = beta[1];
  if (!(tp > 0)) throw std::invalid_argument(fmt::format("the Mohr-Coulomb line falls with normal pressure (tan phi = {:.4g}): no friction angle", tp));
  out.friction_angle = estimate(std::atan(tp), std::sqrt(out.covariance(1, 1)) / (1 + tp * tp), out.mc_dof);

  bool janosi_ok = true;
  std::vector<std::vector<double>> janosi_sequences;
  std::vector<double> janosi_fitted, janosi_residuals;
  try {
    // Janosi-Hanamoto: tau = A_k (1 - exp(-j/K)), one asymptote A_k per test and one K, x = (ln K, A_1..A_m).
    std::vector<int> index(d.points.size());
    for (std::size_t i = 0; i < index.size(); ++i) index[i] = static_cast<int>(i);
    std::map<std::string, int> curve_of;
    for (int k = 0; k < m; ++k) curve_of[out.curves[static_cast<std::size_t>(k)].test] = k;
    VectorXd x(m + 1);
    {
      std::vector<double> ks;  // per test: where the curve first reaches 63.2 % of its maximum
      for (int k = 0; k < m; ++k) {
        const auto& idx = members[out.curves[static_cast<std::size_t>(k)].test];
        double top = 0, jmax = 0;
        for (int i : idx) top = std::max(top, d.points[static_cast<std::size_t>(i)].tau), jmax = std::max(jmax, d.points[static_cast<std::size_t>(i)].j);
        x[k + 1] = top;
        double prev_j = 0, prev_t = 0;
        for (int i : idx) {
          const auto& p = d.points[static_cast<std::size_t>(i)];
          if (p.tau >= (1 - std::exp(-1.0)) * top) {
            const double f = p.tau > prev_t ? ((1 - std::exp(-1.0)) * top - prev_t) / (p.tau - prev_t) : 1.0;
            ks.push_back(std::max(prev_j + f * (p.j - prev_j), 1e-6 * std::max(jmax, 1e-9)));
            break;
          }
          prev_j = p.j, prev_t = p.tau;
        }
      }
      std::sort(ks.begin(), ks.end());
      x[0] = std::log(ks.empty() ? 0.01 : ks[ks.size() / 2]);
    }
    LmResult fit;
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<const ShearPoint*> pts;
      std::vector<int> cv;
      for (int i : index) {
        pts.push_back(&d.points[static_cast<std::size_t>(i)]);
        cv.push_back(curve_of[pts.back()->test]);
      }
      if (static_cast<int>(pts.size()) < m + 2)
        throw std::invalid_argument(fmt::format("the Janosi-Hanamoto fit needs at least {} readings, has {}", m + 2, pts.size()));
      LsqProblem pr;
      pr.m = static_cast<int>(pts.size());
      pr.nx = m + 1;
      pr.covariance = covariance;
      pr.residual = [&](const VectorXd& v, VectorXd& r) {
        const double kk = std::exp(v[0]);
        for (int i = 0; i < pr.m; ++i) {
          const auto* p = pts[static_cast<std::size_t>(i)];
          r[i] = p->tau - v[cv[static_cast<std::size_t>(i)] + 1] * (1 - std::exp(-p->j / kk));
        }
      };
      pr.jacobian = [&](const VectorXd& v, MatrixXd& j) {
        const double kk = std::exp(v[0]);
        j.setZero();
        for (int i = 0; i < pr.m; ++i) {
          const auto* p = pts[static_cast<std::size_t>(i)];
          const int c = cv[static_cast<std::size_t>(i)] + 1;
          const double e = std::exp(-p->j / kk);
          j(i, 0) = v[c] * e * p->j / kk;
          j(i, c) = -(1 - e);
        }
      };
      fit = solve(pr, x, "Janosi-Hanamoto");
      x = fit.x;
      const auto bad = outliers(fit.r, fit.s);
      if (pass == 1 || bad.empty()) break;
      std::vector<int> keep;
      for (int k = 0; k < static_cast<int>(index.size()); ++k) {
        if (std::find(bad.begin(), bad.end(), k) != bad.end())
          out.k_dropped.push_back({d.points[static_cast<std::size_t>(index[static_cast<std::size_t>(k)])].row, fit.r[k] / fit.s});
        else
          keep.push_back(index[static_cast<std::size_t>(k)]);
      }
      index = keep;
    }
    const double kk = std::exp(x[0]);
    out.K = log_estimate(x[0], fit.cov(0, 0), fit.dof);
    for (int k = 0; k < m; ++k)
      out.curves[static_cast<std::size_t>(k)].tau_max = estimate(x[k + 1], std::sqrt(fit.cov(k + 1, k + 1)), fit.dof);
    out.k_s = fit.s;
    out.k_dof = fit.dof;
    out.k_points = static_cast<int>(index.size());
    out.k_iterations = fit.iterations;
    out.k_residuals.assign(d.points.size(), 0.0);
    out.k_used.assign(d.points.size(), false);
    std::vector<double> ty, tr;
    for (int i : index) {
      const auto& p = d.points[static_cast<std::size_t>(i)];
      const double ri = p.tau - x[curve_of[p.test] + 1] * (1 - std::exp(-p.j / kk));
      out.k_residuals[static_cast<std::size_t>(i)] = ri;
      out.k_used[static_cast<std::size_t>(i)] = true;
      ty.push_back(p.tau);
      tr.push_back(ri);
    }
    out.k_r_squared = r_squared(ty, tr);
    double ss = 0;
    for (double v : tr) ss += v * v;
    out.k_rms_residual = std::sqrt(ss / static_cast<double>(tr.size()));
    janosi_sequences.assign(static_cast<std::size_t>(m), {});
    for (int i : index) {   // the readings are in file order, within a test by displacement (the reader checks it)
      const auto& p = d.points[static_cast<std::size_t>(i)];
      janosi_sequences[static_cast<std::size_t>(curve_of[p.test])].push_back(out.k_residuals[static_cast<std::size_t>(i)]);
      janosi_fitted.push_back(p.tau - out.k_residuals[static_cast<std::size_t>(i)]);
    }
    out.k_aic = aic(ss, static_cast<int>(tr.size()), m + 1);
    janosi_residuals = std::move(tr);
  } catch (const std::invalid_argument&) {
    // A humped curve can leave Janosi-Hanamoto without a K (the fit runs off to K -> 0); with a hump asked for
    // or allowed, the hump fit answers instead.
    if (model == ShearModel::janosi) throw;
    janosi_ok = false;
  }
  if (model != ShearModel::janosi) {
    out.hump = fit_hump(d, out.curves);
    out.chosen = !janosi_ok || model == ShearModel::hump || out.hump->aic < out.k_aic - kHumpAic ? ShearModel::hump
                                                                                                  : ShearModel::janosi;
  }
  if (!janosi_ok) {
    // The Janosi-Hanamoto K of the same initial stiffness, d tau/dj at j = 0 (the tier has no hump):
    // tau_p K_r (1 + a e) / K_w = tau_p / K, so K = K_w / (K_r (1 + a e)), a = 1/(K_r (1 - 1/e)) - 1.
    const HumpFit& h = *out.hump;
    const double a = 1 / (h.K_r.value * (1 - std::exp(-1.0))) - 1, f = h.K_r.value * (1 + a * std::exp(1.0));
    out.K = {h.K_w.value / f, h.K_w.se / f, h.K_w.ci95 / f};
    out.k_aic = std::numeric_limits<double>::infinity();
    out.warnings.push_back({"structured", "Janosi-Hanamoto cannot follow the shear curves (its fit has no K): the hump "
                                          "fit stands, and shear_deformation_modulus is the K of its initial stiffness"});
  }
  if (janosi_ok && out.chosen == ShearModel::janosi)
    diagnose_residuals(out.warnings, janosi_sequences, janosi_fitted, janosi_residuals, "shear-displacement", false);
  if (out.cohesion.value < 0)
    out.warnings.push_back({"pinned", fmt::format("the cohesion is fitted below zero ({:.4g} Pa): a substrate file writes 0",
                                                  out.cohesion.value)});
  return out;
}

}  // namespace screwprop
