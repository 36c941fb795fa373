#pragma once
// The rover design NLP (docs/optimize.md): maximise the payload over drive geometry subject to the substrate
// failure check on every substrate of the set, with eq 50-51 as equality constraints on N and tau.
// What the solvers see is named: a table of variable columns, a table of constraint rows (Drake's typed
// bindings) and a table of sensitivity parameters; all three drive bounds, sparsity, reports and tests.
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "screwprop/model/geometry.hpp"
#include "screwprop/model/parameters.hpp"
#include "screwprop/model/terramechanics.hpp"
#include "screwprop/optimize/nlp.hpp"

namespace screwprop {

/// Geometry keys an optimiser may vary.
inline const std::vector<std::string> kDesignVariableKeys{"drive.ballast_diameter", "drive.blade_height",
                                                          "drive.pitch_angle",      "drive.pitch_length",
                                                          "drive.length",           "drive.sinkage"};

/// How eq 50-51 enter: `simultaneous` makes N and tau decision variables with the two equations as equality
/// constraints; `reduced` eliminates them with the closed forms (for solvers without equality constraints).
enum class Formulation { simultaneous, reduced };

/// What the NLP optimises: the payload (maximised, the default), or a second objective of a Pareto front
/// (minimised; docs/optimize.md#pareto-fronts): the cost of transport, the largest over the substrates'
/// rows, or the drive mass m_HD of one drive.
enum class DesignObjective { payload, cost_of_transport, drive_mass };

/// The cost of transport: the power of both motors over m g v, with v = (1 - i0) P omega / 2 pi, so that
/// 2 tau omega / (m g v) = 4 pi tau / (m g (1 - i0) P) [-]: tau per drive [N m], m the rover's total mass
/// (eq 12) [kg], P the pitch [m], i0 the slip (0 without the terramechanics tier).
template <class T>
T cost_of_transport(const T& motor_torque, const T& mass, const T& pitch_length, const T& slip) {
  return 4.0 * std::numbers::pi * motor_torque / (mass * kGravity * (1.0 - slip) * pitch_length);
}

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
  std::optional<double> cost_of_transport_max;  ///< epsilon of a Pareto front: cost of transport <= this [-]
  std::optional<double> drive_mass_max;         ///< epsilon of a Pareto front: m_HD <= this [kg]
  DesignObjective objective = DesignObjective::payload;
};

/// What one column of the NLP is. With the terramechanics tier (docs/model.md §9.6) the state columns
/// (normal_force, motor_torque, and sinkage z and slip i0 when the tier solves for them) are per substrate.
enum class VariableKind { geometry, payload, normal_force, motor_torque, sinkage, slip };

/// One decision variable as the solvers see it: z = value / scale, lower <= z <= upper.
struct VariableColumn {
  VariableKind kind;
  std::string name;     ///< the problem key ("drive.blade_height", "rover.payload"), or normal_force, motor_torque
  ShapeField field = ShapeField::ballast_diameter;  ///< the drive shape entry it sets (geometry columns)
  double scale = 1;     ///< value [SI] = z * scale
  double lower = 0;     ///< bound on z [-]
  double upper = 0;     ///< bound on z [-] (kNoBound: none)
  double start = 0;     ///< z of the file's design [-]
  int substrate = -1;   ///< the substrate of a tier state column (index into substrates()), -1 otherwise
};

/// What one constraint row is.
/// The tier's kinds (docs/model.md §9.6), one row per substrate: bekker_balance (W - W_Bekker(z) = 0, §9.1),
/// janosi_balance (F(i0) - T = 0, §9.4), bearing (SF U_b - 1 <= 0, §9.2), max_slip (i0 - max_slip <= 0) and
/// buried (z - 2R <= 0, §9.1).
enum class ConstraintKind {
  substrate, thrust_balance, torque_balance, motor_torque_max, motor_power_max, flotation, envelope_max,
  bekker_balance, janosi_balance, bearing, max_slip, buried, cost_of_transport_max, drive_mass_max
};

/// One constraint as the solvers see it: g = residual / scale, with g = 0 for the eq 50-51 balances and g <= 0
/// for every other kind (the one convention lb <= g <= ub).
struct ConstraintRow {
  ConstraintKind kind;
  int substrate = -1;  ///< index into DesignProblem::substrates() for substrate rows, -1 otherwise
  std::string name;    ///< "substrate.snow", "eq51_thrust_balance", "flotation", ...
  double scale = 1;    ///< the residual's typical size, in its unit (Pa, N, N m, W, kg, m)
  bool equality() const {
    return kind == ConstraintKind::thrust_balance || kind == ConstraintKind::torque_balance ||
           kind == ConstraintKind::bekker_balance || kind == ConstraintKind::janosi_balance;
  }
};

/// What a sensitivity can be taken with respect to.
/// The tier adds the substrates' Bekker values and Janosi-Hanamoto K (when the tier uses them) and the drawbar
/// pull (whenever the tier is on).
enum class ParameterKind {
  cohesion, friction_angle, density, mu_drive, mu_substrate, sinkage, safety_factor,
  bekker_n, bekker_k_c, bekker_k_phi, shear_deformation_modulus, drawbar_pull
};

/// One entry of the parameter table.
struct SensitivityParameter {
  ParameterKind kind;
  int substrate = -1;  ///< index into DesignProblem::substrates() for the soil kinds, -1 otherwise
  std::string name;    ///< e.g. "dry_sand.cohesion", "contact.mu_drive", "optimize.safety_factor"
  std::string unit;    ///< SI unit of the value
  double value;
};

/// The inputs a DesignProblem holds fixed, on one scalar type: plain values, or AutoDiff seeded on them for
/// the parameter Jacobian. Named entries, not a positional vector; parameters() lists them.
/// The terramechanics values of one substrate on the scalar T (the files hold them as std::optional<double>;
/// a value the run does not use stays 0).
template <class T>
struct TierSoilT {
  BekkerSoilT<T> bekker{};       ///< n, k_c, k_phi (docs/model.md §9.1)
  T shear_deformation_modulus{};  ///< K [m] (docs/model.md §9.4)
};

template <class T>
struct DesignParametersT {
  std::vector<SubstrateT<T>> substrates;  ///< c, phi_F and rho of every substrate of the run
  std::vector<TierSoilT<T>> tier_soils;   ///< the tier's values of every substrate (same order)
  ContactT<T> contact;                    ///< mu1, mu2
  T sinkage{};                            ///< s [m] (overridden when drive.sinkage is a design variable)
  T safety_factor{};                      ///< SF [-]
  T drawbar_pull{};                       ///< DP [N], both drives (docs/model.md §9.3)
};

/// The entry of `p` that `which` names.
template <class T>
T& parameter_entry(DesignParametersT<T>& p, const SensitivityParameter& which) {
  switch (which.kind) {
    case ParameterKind::cohesion: return p.substrates.at(which.substrate).cohesion;
    case ParameterKind::friction_angle: return p.substrates.at(which.substrate).friction_angle;
    case ParameterKind::density: return p.substrates.at(which.substrate).density;
    case ParameterKind::mu_drive: return p.contact.mu_drive;
    case ParameterKind::mu_substrate: return p.contact.mu_substrate;
    case ParameterKind::sinkage: return p.sinkage;
    case ParameterKind::safety_factor: return p.safety_factor;
    case ParameterKind::bekker_n: return p.tier_soils.at(which.substrate).bekker.n;
    case ParameterKind::bekker_k_c: return p.tier_soils.at(which.substrate).bekker.k_c;
    case ParameterKind::bekker_k_phi: return p.tier_soils.at(which.substrate).bekker.k_phi;
    case ParameterKind::shear_deformation_modulus: return p.tier_soils.at(which.substrate).shear_deformation_modulus;
    case ParameterKind::drawbar_pull: return p.drawbar_pull;
  }
  return p.safety_factor;
}

class DesignProblem : public NlpProblem {
 public:
  /// Throws DesignError naming the optimize key at fault (e.g. "optimize.variables") when the spec is
  /// malformed or its bounds leave the model's domain; the config layer adds the file and line.
  DesignProblem(const Vehicle& base, std::vector<Substrate> substrates, OptimizeSpec spec);

  int num_variables() const override { return static_cast<int>(columns_.size()); }
  int num_constraints() const override { return static_cast<int>(rows_.size()); }
  void bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const override;
  void constraint_bounds(Eigen::VectorXd& lo, Eigen::VectorXd& hi) const override;
  Eigen::VectorXd start() const override { return start_; }
  double objective(const Eigen::VectorXd& z) const override;
  Eigen::VectorXd objective_gradient(const Eigen::VectorXd& z) const override;
  Eigen::VectorXd constraints(const Eigen::VectorXd& z) const override;
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& z) const override;
  std::vector<std::pair<int, int>> jacobian_structure() const override;
  /// Not with the terramechanics tier: bekker_shape has first derivatives only, and the tier's formulas are
  /// not written for nested AutoDiff (docs/optimize.md, "The terramechanics tier"); Ipopt then uses L-BFGS.
  bool has_exact_hessian() const override { return !tier(); }
  /// By forward-over-forward AutoDiff and second-order eigenvalue perturbation (the objective is linear).
  Eigen::MatrixXd lagrangian_hessian(const Eigen::VectorXd& z, double sigma, const Eigen::VectorXd& lambda) const override;
  std::string variable_name(int i) const override { return columns_.at(i).name; }
  std::string constraint_name(int j) const override { return rows_.at(j).name; }

  /// The variable columns, in z order.
  const std::vector<VariableColumn>& columns() const { return columns_; }
  /// The constraint rows, in g order.
  const std::vector<ConstraintRow>& rows() const { return rows_; }
  /// The first column of `kind`, or -1.
  int column(VariableKind kind) const;
  /// The column named `name` (a problem key, "normal_force", "motor_torque"), or -1.
  int column(const std::string& name) const;
  /// The row of `kind` (of substrate k for substrate rows), or -1.
  int row(ConstraintKind kind, int substrate = -1) const;
  /// The row named `name`, or -1.
  int row(const std::string& name) const;

  /// The vehicle at a point of the (scaled) variables.
  Vehicle vehicle_at(const Eigen::VectorXd& z) const;
  double payload_at(const Eigen::VectorXd& z) const;
  /// N and tau at z (decision variables or closed forms, by formulation) [N], [N m]. With the tier, those of
  /// the substrate that needs the most torque.
  std::pair<double, double> forces_at(const Eigen::VectorXd& z) const;

  /// True when any piece of the terramechanics tier is on (docs/model.md §9.6).
  bool tier() const { return tier_on(base_); }
  /// The state of the drive on substrate k at z: z, i0, N, tau (the tier's; without the tier z is the
  /// geometry's sinkage and i0 = 0). From the decision variables where they are ones, else closed forms.
  struct DriveState {
    double sinkage = 0, slip = 0, normal_force = 0, motor_torque = 0;
  };
  DriveState state_at(const Eigen::VectorXd& z, int substrate) const;

  /// The parameter table, in the column order of constraint_parameter_jacobian().
  const std::vector<SensitivityParameter>& parameters() const { return parameters_; }
  /// The parameters' values, by name.
  const DesignParametersT<double>& parameter_values() const { return values_; }
  /// d g / d p at z: rows constraints, columns parameters().
  Eigen::MatrixXd constraint_parameter_jacobian(const Eigen::VectorXd& z) const;

  const std::vector<Substrate>& substrates() const { return substrates_; }
  const OptimizeSpec& spec() const { return spec_; }
  /// Scale of the payload variable: payload [kg] = z[payload_index()] * payload_scale().
  int payload_index() const { return payload_index_; }
  double payload_scale() const { return columns_[payload_index_].scale; }

  /// Objective (entry 0) and constraints (entries 1..m) at scaled variables z for parameters p: the one
  /// formula set behind values, Jacobians, Hessians and sensitivities.
  template <class T>
  Eigen::Matrix<T, Eigen::Dynamic, 1> evaluate(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z,
                                               const DesignParametersT<T>& p) const;

 private:
  // The file's design with the start payload, and its steady state (N and tau from eq 50-51).
  struct StartDesign {
    Vehicle vehicle;
    Geometry geometry;
    double drive_mass = 0, drive_load = 0, normal_force = 0, motor_torque = 0;
  };
  // The construction, step by step.
  std::vector<SensitivityParameter> parameter_table() const;
  void add_geometry_columns();
  void check_domain() const;
  StartDesign add_payload_column();
  void add_force_columns(const StartDesign& s);
  void add_tier_columns(const StartDesign& s);
  // Sets the tier's state columns of z to the model's state (check_design) at z's geometry and payload;
  // false when the model has no state there (buried, immobile, out of its domain).
  bool set_tier_state(Eigen::VectorXd& z) const;
  void add_rows(const StartDesign& s);
  Eigen::VectorXd feasible_start(const StartDesign& s) const;

  template <class T, class Lift>
  DesignParametersT<T> lifted_parameters(Lift&& lift) const;
  template <class T>
  ShapeT<T> shape_at(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z, const DesignParametersT<T>& p) const;
  Eigen::MatrixXd constraint_derivatives(const Eigen::VectorXd& z, bool wrt_parameters) const;
  template <class T>
  Eigen::Matrix<T, Eigen::Dynamic, 1> evaluate_tier(const Eigen::Matrix<T, Eigen::Dynamic, 1>& z,
                                                    const DesignParametersT<T>& p) const;

  Vehicle base_;
  std::vector<Substrate> substrates_;
  OptimizeSpec spec_;
  std::vector<SensitivityParameter> parameters_;
  DesignParametersT<double> values_;
  std::vector<VariableColumn> columns_;
  std::vector<ConstraintRow> rows_;
  int payload_index_ = -1, normal_index_ = -1, torque_index_ = -1;
  // The tier's state columns per substrate (-1: not a column). Without the tier: unused.
  struct StateColumns {
    int sinkage = -1, slip = -1, normal = -1, torque = -1;
  };
  std::vector<StateColumns> state_;
  double payload_reference_ = 1;  // [kg] scale of the payload column and the flotation row
  double objective_reference_ = 1;  // the second objective's value at the start (its scale)
  Eigen::VectorXd start_;
};

}  // namespace screwprop
