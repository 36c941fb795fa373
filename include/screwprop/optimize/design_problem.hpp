#pragma once
// The rover design NLP (docs/optimize.md): maximise the payload over drive geometry subject to the substrate
// failure check on every substrate of the set, with eq 50-51 as equality constraints on N and tau.
#include <optional>
#include <string>
#include <vector>

#include "screwprop/model/parameters.hpp"
#include "screwprop/optimize/nlp.hpp"

namespace screwprop {

/// Geometry keys an optimiser may vary.
inline const std::vector<std::string> kDesignVariableKeys{"drive.ballast_diameter", "drive.blade_height",
                                                          "drive.pitch_angle",      "drive.pitch_length",
                                                          "drive.length",           "drive.sinkage"};

/// How eq 50-51 enter: `simultaneous` makes N and tau decision variables with the two equations as equality
/// constraints; `reduced` eliminates them with the closed forms (for solvers without equality constraints).
enum class Formulation { simultaneous, reduced };

struct DesignVariable {
  std::string key;  ///< one of kDesignVariableKeys
  double lower = 0, upper = 0;  ///< SI
};

/// The `optimize:` section of a problem file.
struct OptimizeSpec {
  std::vector<DesignVariable> variables;
  double payload_lower = 0;      ///< [kg]
  double payload_upper = 1000;   ///< [kg]
  double safety_factor = 1;      ///< SF >= 1: U <= 1/SF on every substrate
  Formulation formulation = Formulation::simultaneous;
  std::optional<double> motor_torque_max;  ///< per drive [N m]
  std::optional<double> motor_power_max;   ///< per drive at target_speed [W]
  double target_speed = 0;                 ///< [m/s], for the power limit
  std::optional<double> flotation_reserve;  ///< k in 2 rho_w pi R_b^2 L >= k m
  double water_density = 1000;              ///< rho_w [kg/m^3]
  std::optional<double> envelope_max;       ///< D + 2h <= this [m]
};

/// The parameters a sensitivity can be taken with respect to, in a fixed order.
struct SensitivityParameter {
  std::string name;  ///< e.g. "dry_sand.cohesion", "contact.mu_drive", "optimize.safety_factor"
  std::string unit;  ///< SI unit of the value
  double value;
};

class DesignProblem : public NlpProblem {
 public:
  /// Throws DesignError naming the optimize key at fault (e.g. "optimize.variables") when the spec is
  /// malformed or its bounds leave the model's domain; the config layer adds the file and line.
  DesignProblem(const Vehicle& base, std::vector<Substrate> substrates, OptimizeSpec spec);

  int num_variables() const override { return static_cast<int>(scale_.size()); }
  int num_constraints() const override { return static_cast<int>(constraint_names_.size()); }
  void bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const override;
  void constraint_bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const override;
  Eigen::VectorXd start() const override { return start_; }
  double objective(const Eigen::VectorXd& z) const override;
  Eigen::VectorXd objective_gradient(const Eigen::VectorXd& z) const override;
  Eigen::VectorXd constraints(const Eigen::VectorXd& z) const override;
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& z) const override;
  std::vector<std::pair<int, int>> jacobian_structure() const override;
  bool has_exact_hessian() const override { return true; }
  /// By forward-over-forward AutoDiff and second-order eigenvalue perturbation (the objective is linear).
  Eigen::MatrixXd lagrangian_hessian(const Eigen::VectorXd& z, double sigma, const Eigen::VectorXd& lambda) const override;
  std::string variable_name(int i) const override { return variable_names_[i]; }
  std::string constraint_name(int j) const override { return constraint_names_[j]; }

  /// The vehicle at a point of the (scaled) variables.
  Vehicle vehicle_at(const Eigen::VectorXd& z) const;
  double payload_at(const Eigen::VectorXd& z) const;
  /// N and tau at z (decision variables or closed forms, by formulation) [N], [N m].
  std::pair<double, double> forces_at(const Eigen::VectorXd& z) const;

  std::vector<SensitivityParameter> parameters() const;
  /// d g / d p at z: rows constraints, columns parameters().
  Eigen::MatrixXd constraint_parameter_jacobian(const Eigen::VectorXd& z) const;

  const std::vector<Substrate>& substrates() const { return substrates_; }
  const OptimizeSpec& spec() const { return spec_; }
  /// Scale of the payload variable: payload [kg] = z[payload_index()] * payload_scale().
  int payload_index() const { return payload_index_; }
  double payload_scale() const { return scale_[payload_index_]; }
  /// Index of the first substrate constraint; they are in substrates() order.
  int substrate_constraint(int k) const { return k; }

  template <class T>
  Eigen::Matrix<T, Eigen::Dynamic, 1> evaluate(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z,
                                               const std::vector<T>& params) const;

 private:
  Eigen::MatrixXd constraint_derivatives(const Eigen::VectorXd& z, bool wrt_parameters) const;

  Vehicle base_;
  std::vector<Substrate> substrates_;
  OptimizeSpec spec_;
  std::vector<int> variable_of_key_;  // per kDesignVariableKeys entry: variable index or -1
  int payload_index_ = 0, normal_index_ = -1, torque_index_ = -1;
  Eigen::VectorXd scale_, lower_, upper_, start_;
  std::vector<std::string> variable_names_, constraint_names_;
  Eigen::VectorXd constraint_lower_, constraint_upper_, constraint_scale_;
};

}  // namespace screwprop
