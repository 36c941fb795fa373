#pragma once
// Substrate parameters from bevameter measurements (docs/model.md §9.8): the Bekker pressure-sinkage law
// p = (k_c/b + k_phi) z^n over all plate sizes at once, the Mohr-Coulomb line tau = c + sigma tan(phi) through
// each normal pressure's maximum (or residual) shear stress, and the Janosi-Hanamoto modulus K of
// tau = tau_max (1 - exp(-j/K)). Weighted least squares with Eigen's Levenberg-Marquardt (analytic Jacobians);
// standard errors from s^2 (J^T W J)^-1.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "screwprop/config/measurement_csv.hpp"

namespace screwprop {

/// A fitted value with its standard error and its two-sided 95 % confidence half-width (t quantile x se).
struct Estimate {
  double value = 0;
  double se = 0;    ///< NaN when the fit has no residual degrees of freedom
  double ci95 = 0;  ///< NaN likewise
};

/// A point left out of a fit by the outlier rule: its file row and its standardised residual.
struct DroppedPoint {
  int row = 0;
  double standardised_residual = 0;
};

/// The outlier rule of every point-wise fit: |residual / s| > kOutlierLimit is dropped, and the fit is run once
/// more without those points (once only: the rule is not applied to the refit).
inline constexpr double kOutlierLimit = 4.0;

/// How the standard errors of a fit are estimated (docs/model.md §9.8).
enum class Covariance {
  sandwich,   ///< heteroscedasticity-consistent (HC3): right whatever the readings' spread does (default)
  classical,  ///< s^2 (J^T W J)^-1: right only when the weights match the readings' spread
};

enum class PressureWeighting {
  uniform,    ///< every pressure reading has the same standard deviation (default)
  relative,   ///< a reading's standard deviation is proportional to the reading (weights 1/p^2)
  estimated,  ///< the spread estimated from a uniform fit's residuals, sd^2 = a + b p^2, and weighted by it
};

/// What a fit's residuals and covariance say against it (docs/model.md §9.8, "Diagnostics"): each a sentence
/// with the statistic that raised it; none when the fit has nothing to warn of.
struct FitWarning {
  std::string kind;     ///< structured | fanning | inseparable | pinned
  std::string message;
};

/// The Wald-Wolfowitz runs test pooled over sequences (each a plate's or a shear test's residuals in the order
/// of sinkage or displacement): z = (runs - E) / sd; far below 0 means long runs of one sign, a model that
/// misses the curve's shape. NaN for too few readings.
double runs_test_z(const std::vector<std::vector<double>>& sequences);

/// Spearman's rank correlation of |residual| with the fitted value: near +1, a spread that grows with the reading.
double spread_trend(const std::vector<double>& fitted, const std::vector<double>& residuals);

struct BekkerFit {
  Estimate n, k_c, k_phi;    ///< k_c [N/m^(n+1)], k_phi [N/m^(n+2)]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of (n, k_c, k_phi), SI
  double r_squared = 0;      ///< 1 - SS_res / SS_tot of the pressures (unweighted)
  double rms_residual = 0;   ///< [Pa], unweighted
  double s = 0;              ///< residual standard deviation of the weighted residuals
  int points = 0, dof = 0, iterations = 0;
  PressureWeighting weighting = PressureWeighting::uniform;
  double noise_floor_sd = 0, noise_relative_sd = 0;  ///< the spread model of `estimated` weighting [Pa], [-]
  Covariance covariance_estimator = Covariance::sandwich;
  std::vector<double> residuals;  ///< measured - fitted [Pa], per point of the data used (-0 for dropped points)
  std::vector<bool> used;         ///< per point of the input: false when dropped (or z = 0 / p = 0)
  std::vector<DroppedPoint> dropped;
  std::vector<FitWarning> warnings;
};

/// Throws std::invalid_argument when fewer than two plate sizes or fewer than four usable points (z > 0, p > 0).
BekkerFit fit_bekker(const SinkageData& d, PressureWeighting weighting = PressureWeighting::estimated,
                     Covariance covariance = Covariance::sandwich);

enum class ShearStrength {
  peak,      ///< the largest shear stress of each test (default)
  residual,  ///< the last reading of each test
};

struct ShearCurve {
  std::string test;
  double sigma = 0;       ///< normal pressure [Pa]
  double strength = 0;    ///< the test's peak or residual shear stress [Pa], the point of the Mohr-Coulomb fit
  Estimate tau_max;       ///< the test's own asymptote, fitted with K
  int strength_row = 0;
};

/// Wong's type B shear curve, a peak and a fall to a residual (Wong, Theory of Ground Vehicles, §2.4):
/// tau = tau_p K_r {1 + [1/(K_r (1 - 1/e)) - 1] e^(1 - j/K_w)} (1 - e^(-j/K_w)), tau = tau_p at j = K_w and
/// tau -> K_r tau_p far on; one K_w and one K_r for every test, one peak tau_p per test.
struct HumpFit {
  Estimate K_w;            ///< displacement at the peak [m]
  Estimate K_r;            ///< residual over peak [-]
  std::vector<Estimate> peaks;  ///< tau_p per test, in the order of ShearFit::curves [Pa]
  double r_squared = 0, rms_residual = 0, aic = 0;
  int points = 0, dof = 0;
};

/// How the shear curves' shape is chosen: Janosi-Hanamoto (default), Wong's hump, or the one with the lower
/// Akaike information criterion by more than kHumpAic (auto).
enum class ShearModel { janosi, hump, auto_select };
inline constexpr double kHumpAic = 10.0;  ///< AIC difference that counts as decisive (Burnham & Anderson)

/// Fits Wong's hump curve to every test at once; throws std::invalid_argument when it cannot.
HumpFit fit_hump(const ShearData& d, const std::vector<ShearCurve>& curves);

struct ShearFit {
  ShearStrength strength = ShearStrength::peak;
  Estimate cohesion;        ///< c [Pa]
  Estimate friction_angle;  ///< phi [rad]; se by the delta method from tan(phi)
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  ///< of (c, tan phi)
  double mc_r_squared = 0;
  int mc_dof = 0;
  std::vector<ShearCurve> curves;
  Estimate K;               ///< Janosi-Hanamoto shear deformation modulus [m]; se by the delta method from ln K
  double k_r_squared = 0, k_rms_residual = 0, k_s = 0;
  int k_points = 0, k_dof = 0, k_iterations = 0;
  std::vector<double> k_residuals;  ///< measured - fitted [Pa], per input point (0 for dropped)
  std::vector<bool> k_used;
  std::vector<DroppedPoint> k_dropped;
  std::vector<FitWarning> warnings;
  double k_aic = 0;                ///< the Janosi-Hanamoto fit's AIC, N ln(RSS/N) + 2 p
  std::optional<HumpFit> hump;     ///< with ShearModel hump or auto
  ShearModel chosen = ShearModel::janosi;  ///< the shape the data are said to follow
};

/// Throws std::invalid_argument for fewer than two normal pressures or a test without a positive shear stress.
ShearFit fit_shear(const ShearData& d, ShearStrength strength = ShearStrength::peak,
                   Covariance covariance = Covariance::sandwich, ShearModel model = ShearModel::janosi);

/// The Bekker pressure at sinkage z under a plate of size b.
double bekker_pressure(double n, double k_c, double k_phi, double b, double z);

}  // namespace screwprop
