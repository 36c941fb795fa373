#include "screwprop/config/optimize_section.hpp"

#include "screwprop/model/payload.hpp"

#include <limits>

#include "screwprop/config/choices.hpp"
#include "screwprop/model/check.hpp"

#include "yaml_reading.hpp"

namespace screwprop {
using namespace config_detail;

namespace {
constexpr std::uint64_t kMaxStarts = 100000;  // a cap on the multi-start loop
constexpr std::uint64_t kMaxReliabilitySamples = 100000;  // draws of a reliability block's fixed sample

// Every key of the section (the order of `screwprop keys`), for the unknown-key check.
const std::vector<std::string>& optimize_key_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> k;
    for (const auto& d : optimize_section_keys()) k.emplace_back(d.key);
    return k;
  }();
  return names;
}

std::pair<double, double> read_interval(const YAML::Node& n, const Dimension& d, const Origin& o, const std::string& key) {
  if (!n.IsSequence() || n.size() != 2) o.fail(key, n, "must be a pair [lower, upper]");
  const KeySpec spec{key, d, "", true, Range::non_negative};
  const double lo = read_quantity(spec, n[0], o, key), hi = read_quantity(spec, n[1], o, key);
  if (!(lo <= hi)) o.fail(key, n, fmt::format("lower bound {} exceeds upper bound {}", lo, hi));
  return {lo, hi};
}

std::optional<double> read_optional(const YAML::Node& sec, const std::string& leaf, const Dimension& d, Range range,
                                    const Origin& o) {
  const YAML::Node n = sec[leaf];
  if (!n) return std::nullopt;
  const std::string key = "optimize." + leaf;
  return read_quantity(KeySpec{key, d, "", false, range}, n, o, key);
}

void read_variables(const YAML::Node& sec, OptimizeSpec& s, const Origin& o) {
  const YAML::Node vars = sec["variables"];
  if (!vars || !vars.IsMap() || vars.size() == 0)
    o.fail("optimize.variables", vars ? vars : sec, "must map design keys to [lower, upper], e.g. drive.blade_height: [4 mm, 30 mm]");
  for (const auto& kv : vars) {
    const std::string key = read_text(kv.first, o, "optimize.variables");
    if (std::find(kDesignVariableKeys.begin(), kDesignVariableKeys.end(), key) == kDesignVariableKeys.end())
      o.fail("optimize.variables." + key, kv.first, unknown_message("not a design variable", key, kDesignVariableKeys));
    const auto [lo, hi] = read_interval(kv.second, find_problem_key(key)->dimension, o, "optimize.variables." + key);
    if (!(lo > 0)) o.fail("optimize.variables." + key, kv.second, "the lower bound must be positive");
    s.variables.push_back({key, lo, hi});
  }
}

// Payload bounds, safety factor, formulation and the motor, flotation and envelope limits.
void read_limits(const YAML::Node& sec, OptimizeSpec& s, const Origin& o) {
  if (const YAML::Node n = sec["payload"]) std::tie(s.payload_lower, s.payload_upper) = read_interval(n, dim::mass, o, "optimize.payload");
  if (!(s.payload_upper > s.payload_lower)) o.fail("optimize.payload", sec["payload"], "needs lower < upper");
  if (auto v = read_optional(sec, "safety_factor", dim::none, Range::positive, o)) {
    if (*v < 1) o.fail("optimize.safety_factor", sec["safety_factor"], fmt::format("must be at least 1 (got {})", *v));
    s.safety_factor = *v;
  }
  s.formulation = read_enum_or_default<Formulation>(sec["formulation"], o, "optimize.formulation");
  s.motor_torque_max = read_optional(sec, "motor_torque_max", dim::torque, Range::positive, o);
  s.motor_power_max = read_optional(sec, "motor_power_max", dim::power, Range::positive, o);
  if (auto v = read_optional(sec, "target_speed", dim::speed, Range::positive, o)) s.target_speed = *v;
  if (s.motor_power_max && !(s.target_speed > 0))
    o.fail("optimize.target_speed", sec, "missing key: optimize.motor_power_max needs the speed it holds at");
  s.flotation_reserve = read_optional(sec, "flotation_reserve", dim::none, Range::positive, o);
  if (auto v = read_optional(sec, "water_density", dim::density, Range::positive, o)) s.water_density = *v;
  s.envelope_max = read_optional(sec, "envelope_max", dim::length, Range::positive, o);
  s.cost_of_transport_max = read_optional(sec, "cost_of_transport_max", dim::none, Range::positive, o);
  s.drive_mass_max = read_optional(sec, "drive_mass_max", dim::mass, Range::positive, o);
}

// optimize.reliability: the chance constraint's target, sample and distributions (docs/optimize.md
// "Reliability-based design"); the substrate files' own distributions stand in for the keys it leaves out.
void read_reliability(const YAML::Node& sec, const Problem& p, OptimizeSpec& s, const Origin& o) {
  const YAML::Node n = sec["reliability"];
  if (!n) return;
  const std::string where = "optimize.reliability";
  if (!n.IsMap()) o.fail(where, n, "must be a map: target, samples, seed, sampling, verification_samples, distributions");
  ReliabilitySpec r;
  if (!n["target"]) o.fail(where + ".target", n, "missing key: the reliability to reach, in (0, 1), e.g. 0.95");
  r.target = read_value(dim::none, n["target"], o, where + ".target");
  if (!(r.target > 0 && r.target < 1)) o.fail(where + ".target", n["target"], fmt::format("must lie in (0, 1) (got {})", r.target));
  if (const YAML::Node m = n["samples"]) r.samples = static_cast<int>(read_unsigned(m, o, where + ".samples", 10, kMaxReliabilitySamples));
  if (const YAML::Node m = n["seed"]) r.seed = read_unsigned(m, o, where + ".seed", 0, UINT64_MAX);
  r.sampling = read_enum_or_default<Sampling>(n["sampling"], o, where + ".sampling");
  if (const YAML::Node m = n["verification_samples"])
    r.verification_samples = static_cast<int>(read_unsigned(m, o, where + ".verification_samples", 100, kMaxReliabilitySamples * 100));
  if (!n["distributions"]) o.fail(where + ".distributions", n, "missing key: the uncertain properties and their distributions");
  r.distributions = read_distribution_block(n["distributions"], where + ".distributions", o);
  for (const auto& [name, d] : p.substrate_distributions) r.substrate_distributions[name] = d;
  s.reliability = std::move(r);
}

// The file's defaults of the command-line options: solver, starts, seed, hessian.
void read_solver_defaults(const YAML::Node& sec, OptimizeSection& out, const Origin& o) {
  if (const YAML::Node n = sec["solver"]) {
    const std::string name = read_text(n, o, "optimize.solver");
    out.solver = parse_solver(name);
    if (!out.solver) o.fail("optimize.solver", n, fmt::format("'{}' is not one of {}", name, solver_names()));
  } else {
    out.solver = kDefaultSolver;
  }
  if (const YAML::Node n = sec["starts"]) out.starts = static_cast<int>(read_unsigned(n, o, "optimize.starts", 1, kMaxStarts));
  if (const YAML::Node n = sec["seed"])
    out.seed = static_cast<unsigned>(read_unsigned(n, o, "optimize.seed", 0, std::numeric_limits<unsigned>::max()));
  if (const YAML::Node n = sec["hessian"]) out.exact_hessian = read_enum<HessianChoice>(n, o, "optimize.hessian") == HessianChoice::exact;
}

// The optimiser's own checks of the spec (bounds inside the model's domain at every corner of the box, ...)
// run here once, so that their DesignError gets the file and the line of the key at fault.
void check_spec(const Problem& p, const YAML::Node& sec, const OptimizeSpec& s, const Origin& o) {
  try {
    DesignProblem(p.vehicle, p.substrates, s);
  } catch (const DesignError& e) {
    YAML::Node at = sec;
    if (e.key().rfind("optimize.", 0) == 0) {
      const std::string leaf = e.key().substr(9, e.key().find('.', 9) - 9);
      if (sec[leaf]) at = sec[leaf];
    }
    o.fail(e.key(), at, e.detail());
  }
}
}  // namespace

bool has_optimize_section(const Problem& p) { return static_cast<bool>(p.document->root["optimize"]); }

double window_scan_top(const Problem& p) {
  // Only the payload bound: the rest of the section (bounds checked at the box's corners, reliability) is
  // the optimiser's business, and `payload` must not fail on it.
  const YAML::Node sec = has_optimize_section(p) ? p.document->root["optimize"] : YAML::Node();
  if (!sec || !sec.IsMap() || !sec["payload"]) return default_window_scan_top(p.vehicle);
  return guard_yaml(p.path, [&] {
    const Origin o{p.path, {}};
    const auto [lower, upper] = read_interval(sec["payload"], dim::mass, o, "optimize.payload");
    if (!(upper > lower)) o.fail("optimize.payload", sec["payload"], "needs lower < upper");
    return upper;
  });
}

void add_payload_window(PayloadResult& r, const Problem& p, const Substrate& sub) {
  if (wants_window(r)) add_payload_window(r, p.vehicle, sub, window_scan_top(p));
}

OptimizeSection read_optimize_section(const Problem& p) {
  return guard_yaml(p.path, [&] {
    const Origin o{p.path, {}};
    const YAML::Node sec = p.document->root["optimize"];
    if (!sec) o.fail("optimize", p.document->root, "the problem file has no optimize: section");
    if (!sec.IsMap()) o.fail("optimize", sec, "must be a map of keys");
    reject_unknown(sec, "optimize", optimize_key_names(), o);
    OptimizeSection out;
    read_variables(sec, out.spec, o);
    read_limits(sec, out.spec, o);
    read_reliability(sec, p, out.spec, o);
    read_solver_defaults(sec, out, o);
    check_spec(p, sec, out.spec, o);
    return out;
  });
}

}  // namespace screwprop

namespace screwprop {

const std::vector<SectionKeyDoc>& optimize_section_keys() {
  static const std::vector<SectionKeyDoc> keys = [] {
    const OptimizeSpec d{};  // the defaults, as the reader leaves them
    const ReliabilitySpec r{};
    auto kg = [](double x) { return fmt::format("{:g} kg", x); };
    return std::vector<SectionKeyDoc>{
        {"optimize.variables", "per key", "(required)",
         "design keys to [lower, upper]: drive.ballast_diameter, blade_height, pitch_angle | pitch_length, length, sinkage"},
        {"optimize.payload", "kg", fmt::format("[{}, {}]", kg(d.payload_lower), kg(d.payload_upper)), "bounds of the payload variable"},
        {"optimize.safety_factor", "-", fmt::format("{:g}", d.safety_factor), "SF >= 1: U <= 1/SF on every substrate"},
        {"optimize.formulation", "choice", std::string(option_name(d.formulation)), "simultaneous | reduced (eq 50-51 as rows or eliminated)"},
        {"optimize.motor_torque_max", "N m", "none", "motor torque limit per drive"},
        {"optimize.motor_power_max", "W", "none", "motor power limit per drive at target_speed"},
        {"optimize.target_speed", "m/s", "none", "the speed of the power limit (required with motor_power_max)"},
        {"optimize.flotation_reserve", "-", "none", "k: the ballasts' displaced water 2 rho_w pi R_b^2 L >= k x the rover's mass"},
        {"optimize.water_density", "kg/m^3", fmt::format("{:g}", d.water_density), "rho_w of the flotation limit"},
        {"optimize.envelope_max", "m", "none", "outer diameter D + 2h <= this"},
        {"optimize.cost_of_transport_max", "-", "none", "cost of transport 4 pi tau / (m g (1 - i0) P) <= this (a Pareto front's epsilon)"},
        {"optimize.drive_mass_max", "kg", "none", "drive mass m_HD of one drive <= this (a Pareto front's epsilon)"},
        {"optimize.solver", "choice", std::string(solver_info(kDefaultSolver).name), std::string(solver_names())},
        {"optimize.starts", "count", "1", "multi-start: the file's design, then seeded points in the bounds"},
        {"optimize.seed", "count", "1", "seed of the multi-start points"},
        {"optimize.hessian", "choice", "exact", "Ipopt: exact (AutoDiff) | lbfgs"},
        {"optimize.reliability.target", "-", "(required)",
         "reliability-based design: P(SF U <= 1) >= this on every substrate, in (0, 1)"},
        {"optimize.reliability.samples", "count", fmt::format("{}", r.samples), "N of the fixed seeded sample, >= 10"},
        {"optimize.reliability.seed", "count", fmt::format("{}", r.seed), "seed of the fixed sample"},
        {"optimize.reliability.sampling", "choice", std::string(option_name(r.sampling)), "monte_carlo | lhs (Latin hypercube)"},
        {"optimize.reliability.verification_samples", "count", fmt::format("{}", r.verification_samples),
         "draws of the fresh independent Monte Carlo at the optimum, >= 100"},
        {"optimize.reliability.distributions", "per key", "(required)",
         "cohesion, friction_angle, density, mu_drive, mu_substrate: {dist, cv | sd}, as in an uncertainty study"}};
  }();
  return keys;
}

std::optional<Dimension> optimize_limit_dimension(const std::string& key) {
  // The numeric limits of read_limits, with the dimensions it reads them in.
  static const std::vector<std::pair<std::string, Dimension>> limits{
      {"optimize.safety_factor", dim::none},       {"optimize.motor_torque_max", dim::torque},
      {"optimize.motor_power_max", dim::power},    {"optimize.target_speed", dim::speed},
      {"optimize.flotation_reserve", dim::none},   {"optimize.water_density", dim::density},
      {"optimize.envelope_max", dim::length},      {"optimize.cost_of_transport_max", dim::none},
      {"optimize.drive_mass_max", dim::mass}};
  for (const auto& [k, d] : limits)
    if (k == key) return d;
  return std::nullopt;
}

}  // namespace screwprop
