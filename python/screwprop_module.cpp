// The Python module `screwprop` (docs/python.md): a thin pybind11 binding over the library. Every number
// comes from the library's functions; every dict from its JSON writers (report/json.hpp), so that the names
// and values are those of the CLI's --json.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "screwprop/config/errors.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/model/check.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/model/traction_curve.hpp"
#include "screwprop/optimize/constraint_report.hpp"
#include "screwprop/optimize/design_optimizer.hpp"
#include "screwprop/optimize/design_problem.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/simulate/replay.hpp"
#include "screwprop/simulate/verification.hpp"
#include "screwprop/study/design_points.hpp"
#include "screwprop/study/sweep.hpp"
#include "screwprop/version.hpp"

namespace py = pybind11;
using namespace screwprop;

namespace {

// ---------------------------------------------------------------------------------------------- errors

PyObject* config_error_type = nullptr;
PyObject* design_error_type = nullptr;
PyObject* integration_error_type = nullptr;

// Raises `type(message)` with attributes set on the instance.
void raise_with(PyObject* type, const std::string& message, const std::vector<std::pair<const char*, py::object>>& attrs) {
  py::object cls = py::reinterpret_borrow<py::object>(type);
  py::object instance = cls(message);
  for (const auto& [name, value] : attrs) instance.attr(name) = value;
  PyErr_SetObject(type, instance.ptr());
}

// ---------------------------------------------------------------------------------------- JSON -> Python

// nlohmann::json to plain Python objects. Non-finite numbers become None, as the CLI's dump writes them (null).
py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: {
      const double x = j.get<double>();
      return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none());
    }
    case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list out;
      for (const auto& e : j) out.append(to_python(e));
      return out;
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (auto it = j.begin(); it != j.end(); ++it) out[py::str(it.key())] = to_python(it.value());
      return out;
    }
    default: return py::none();
  }
}

// A JSON list of numbers (null: NaN) as a float64 array.
py::array_t<double> number_array(const nlohmann::json& list) {
  py::array_t<double> a(static_cast<py::ssize_t>(list.size()));
  auto m = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < list.size(); ++i)
    m(static_cast<py::ssize_t>(i)) = list[i].is_number() ? list[i].get<double>() : std::numeric_limits<double>::quiet_NaN();
  return a;
}

// --------------------------------------------------------------------------------------------- problem

// A loaded problem file and the overrides it was loaded with; immutable (with_ / set give a new one).
struct PyProblem {
  std::string path;
  std::vector<std::string> overrides;
  std::shared_ptr<const Problem> problem;
};

// Whether a key's quantity is an angle (a bare number is refused there: it could be deg or rad).
bool angle_key(const std::string& key) {
  if (const KeySpec* k = find_problem_key(key)) return k->dimension == dim::angle;
  if (key.rfind("substrate.", 0) == 0)
    for (const auto& k : substrate_keys())
      if (k.key == key.substr(10)) return k.dimension == dim::angle;
  return false;
}

// A value given from Python as the text a file or --set would hold: strings as they are ("12 mm"), numbers as
// SI with every digit (%.17g round-trips a double exactly), in rad for an angle.
std::string value_text(const std::string& key, const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::bool_>(value))
    throw py::type_error(key + ": a value must be a number (SI) or a string with units, not a bool");
  if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) || py::hasattr(value, "__float__"))
    return fmt::format("{:.17g}{}", value.cast<double>(), angle_key(key) ? " rad" : "");
  throw py::type_error(key + ": a value must be a number (SI) or a string with units");
}

PyProblem load(const std::string& path, std::vector<std::string> overrides) {
  auto p = std::make_shared<const Problem>(load_problem(path, overrides));
  return {path, std::move(overrides), std::move(p)};
}

std::vector<std::string> overrides_from(const py::object& obj) {
  std::vector<std::string> out;
  if (obj.is_none()) return out;
  if (py::isinstance<py::dict>(obj)) {
    for (const auto& [k, v] : obj.cast<py::dict>()) out.push_back(k.cast<std::string>() + "=" + value_text(k.cast<std::string>(), v));
    return out;
  }
  for (const auto& item : obj) out.push_back(item.cast<std::string>());
  return out;
}

PyProblem with_values(const PyProblem& p, const py::dict& values) {
  std::vector<std::string> o = p.overrides;
  for (const auto& [k, v] : values) o.push_back(k.cast<std::string>() + "=" + value_text(k.cast<std::string>(), v));
  return load(p.path, std::move(o));
}

// The one substrate named (ConfigError for an unknown name), or the problem's only one when `name` is None.
Substrate one_substrate(const Problem& p, const std::optional<std::string>& name) {
  if (!name) {
    if (p.substrates.size() != 1)
      throw ConfigError(p.path, "substrate", 0,
                        fmt::format("the problem lists {} substrates: name one", p.substrates.size()));
    return p.substrates.front();
  }
  return select_substrates(p, {*name}).front();
}

std::vector<Substrate> substrates_of(const Problem& p, const py::object& names) {
  if (names.is_none()) return select_substrates(p, {});
  if (py::isinstance<py::str>(names)) return select_substrates(p, {names.cast<std::string>()});
  return select_substrates(p, names.cast<std::vector<std::string>>());
}

// ------------------------------------------------------------------------------------- check, payload

struct NoExtra {
  template <class R>
  void operator()(nlohmann::json&, const Substrate&, const R&) const {}
};

template <class Result, class F, class Extra = NoExtra>
py::object per_substrate(const PyProblem& p, const py::object& substrate, F&& f, Extra&& extra = {}) {
  auto one = [&](const Substrate& s) {
    const Result r = f(s);
    nlohmann::json j = to_json(r);
    extra(j, s, r);
    j["substrate"] = s.name;
    return to_python(j);
  };
  if (py::isinstance<py::str>(substrate)) return one(one_substrate(*p.problem, substrate.cast<std::string>()));
  py::list out;
  for (const auto& s : substrates_of(*p.problem, substrate)) out.append(one(s));
  return out;
}

// ------------------------------------------------------------------------------------- vectorised payload

// One input axis of payload_grid / payload_points: a problem key (set on the vehicle, as sweeps do) or
// substrate.KEY (set on the substrate).
BatchKey input_key(const std::string& key, const Vehicle& base, const std::string& origin) {
  std::optional<BatchKey> k = batch_key(key);
  if (!k && key.rfind("substrate.", 0) == 0) {
    std::vector<std::string> names;
    for (const auto& f : substrate_fields()) names.emplace_back(f.spec.key);
    throw ConfigError(origin, key, 0, unknown_message("unknown substrate key", key.substr(10), names, "substrate."));
  }
  if (!k) {
    parse_value(key, "0", origin);  // throws the unknown-key message with a did-you-mean
    throw ConfigError(origin, key, 0, "is not a numeric key: it cannot take an array of values");
  }
  if ((key == "drive.pitch_length" && base.options.pitch_mode == PitchMode::fixed_angle) ||
      (key == "drive.pitch_angle" && base.options.pitch_mode == PitchMode::fixed_length))
    throw ConfigError(origin, key, 0,
                      fmt::format("does not hold under model.pitch_mode = {}; set the other pitch mode",
                                  option_name(base.options.pitch_mode)));
  return *k;
}

// The maximum payload at n points, point i taking values[k][i] for key k; `threads` workers (0: hardware),
// through the library's batch evaluation (study/design_points.hpp). Called without the GIL.
std::vector<PayloadPoint> payload_at_points(const Vehicle& base, const Substrate& sub, const std::vector<BatchKey>& keys,
                                            const std::vector<const double*>& values, std::size_t n, int threads) {
  const DesignBatch batch{&base, &sub, keys, values, n};
  return payload_points(batch, threads);
}

// A field of a payload's JSON by dotted path ("at_max.sinkage_m" style paths through nested objects).
const nlohmann::json* json_field(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* at = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!at->is_object() || !at->contains(part)) return nullptr;
    at = &(*at)[part];
    if (dot == std::string::npos) return at;
    start = dot + 1;
  }
}

// The arrays of a vectorised call, shaped `shape`.
py::dict point_arrays(const std::vector<PayloadPoint>& r, const std::vector<py::ssize_t>& shape,
                      const std::vector<std::string>& fields) {
  const std::size_t n = r.size();
  py::array_t<double> payload(shape), utilization(shape);
  py::array_t<std::int8_t> status(shape);
  double* pm = payload.mutable_data();
  double* um = utilization.mutable_data();
  std::int8_t* sm = status.mutable_data();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const SweepStatus st = point_status(r[i]);
    const bool ok = st == SweepStatus::ok;
    pm[i] = ok ? r[i].payload.max_payload : nan;
    um[i] = ok ? r[i].payload.utilization_at_max : nan;
    sm[i] = static_cast<std::int8_t>(st);
  }
  py::dict out;
  out["max_payload_kg"] = payload;
  out["status"] = status;
  out["utilization_at_max"] = utilization;
  for (const auto& f : fields) {
    if (f == "message") {
      py::list msgs;
      for (const auto& p : r) msgs.append(p.message.empty() ? p.payload.reason : p.message);
      out["message"] = py::array(msgs).reshape(shape);
      continue;
    }
    std::vector<nlohmann::json> values(n);
    bool numeric = true, found = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (r[i].invalid) continue;
      const nlohmann::json j = to_json(r[i].payload);
      if (const nlohmann::json* v = json_field(j, f)) {
        found = true;
        values[i] = *v;
        numeric = numeric && (v->is_number() || v->is_null());
      }
    }
    if (!found && n > 0)
      throw ConfigError("fields", f, 0, "is not a field of any point's payload answer (see screwprop.payload)");
    if (numeric) {
      py::array_t<double> a(shape);
      double* am = a.mutable_data();
      for (std::size_t i = 0; i < n; ++i) am[i] = values[i].is_number() ? values[i].get<double>() : nan;
      out[py::str(f)] = a;
    } else {
      py::list l;
      for (const auto& v : values) l.append(to_python(v));
      out[py::str(f)] = py::array(l).reshape(shape);
    }
  }
  return out;
}

// The arrays of a vectorised call straight from the batch's column answers (design_batch.hpp's PayloadColumns),
// without a PayloadPoint per point: the kernel writes max_payload_kg and utilization_at_max in place, the
// states become STATUS_NAMES codes in place. For calls without the terramechanics tier (whose answers carry
// reasons and tier fields) asking for no field but 'message' (invalid points' messages, '' elsewhere: without
// the tier no payload answer has a reason). The same values as point_arrays (tests/python/test_api.py).
bool column_arrays_cover(const Vehicle& v, const std::vector<std::string>& fields) {
  return !tier_on(v) && std::all_of(fields.begin(), fields.end(), [](const std::string& f) { return f == "message"; });
}

py::dict column_arrays(const DesignBatch& batch, int threads, const std::vector<py::ssize_t>& shape, bool messages) {
  const std::size_t n = batch.size;
  py::array_t<double> payload(shape), utilization(shape);
  py::array_t<std::int8_t> status(shape);
  double* pm = payload.mutable_data();
  double* um = utilization.mutable_data();
  std::int8_t* sm = status.mutable_data();
  BatchMessages invalid;
  {
    py::gil_scoped_release release;
    payload_columns(batch, threads, {reinterpret_cast<unsigned char*>(sm), pm, um, nullptr, &invalid});
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned char state = static_cast<unsigned char>(sm[i]);
      const SweepStatus st = state == kInvalidState ? SweepStatus::invalid : sweep_status(PayloadStatus(state));
      if (st != SweepStatus::ok) pm[i] = um[i] = nan;
      sm[i] = static_cast<std::int8_t>(st);
    }
  }
  py::dict out;
  out["max_payload_kg"] = payload;
  out["status"] = status;
  out["utilization_at_max"] = utilization;
  if (messages) {
    py::list msgs;
    const py::str empty("");
    std::size_t next = 0;
    for (std::size_t i = 0; i < n; ++i)
      msgs.append(next < invalid.size() && invalid[next].first == i ? py::str(invalid[next++].second) : empty);
    out["message"] = py::array(msgs).reshape(shape);
  }
  return out;
}

// A 1-D float64 array of the values: the caller's own array when it is one (no copy), else a converted one.
py::array_t<double, py::array::c_style | py::array::forcecast> as_array(const py::handle& obj) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw py::type_error("values must be numbers (SI), as a sequence or a NumPy array");
  if (a.ndim() > 1) throw py::value_error("values must be one-dimensional");
  return a;
}

std::vector<double> as_vector(const py::handle& obj) {
  const auto a = as_array(obj);
  return std::vector<double>(a.data(), a.data() + a.size());
}

py::dict payload_grid(const PyProblem& p, const std::optional<std::string>& substrate, const py::dict& axes, int threads,
                      const std::vector<std::string>& fields) {
  if (axes.size() != 2) throw py::value_error("payload_grid takes two axes: {key_x: values, key_y: values}");
  const Problem& pr = *p.problem;
  const Substrate sub = one_substrate(pr, substrate);
  std::vector<BatchKey> keys;
  std::vector<std::vector<double>> axis_values;
  for (const auto& [k, v] : axes) {
    keys.push_back(input_key(k.cast<std::string>(), pr.vehicle, "payload_grid"));
    axis_values.push_back(as_vector(v));
  }
  if (keys[0].key == keys[1].key) throw ConfigError("payload_grid", keys[1].key, 0, "sweeps the same key as the first axis");
  const std::size_t nx = axis_values[0].size(), ny = axis_values[1].size(), n = nx * ny;
  std::vector<double> xs(n), ys(n);
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) xs[j * nx + i] = axis_values[0][i], ys[j * nx + i] = axis_values[1][j];
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(ny), static_cast<py::ssize_t>(nx)};
  py::dict out;
  if (column_arrays_cover(pr.vehicle, fields)) {
    const double* values[] = {xs.data(), ys.data()};
    out = column_arrays(DesignBatch{&pr.vehicle, &sub, keys, values, n}, threads, shape, !fields.empty());
  } else {
    std::vector<PayloadPoint> r;
    {
      py::gil_scoped_release release;
      r = payload_at_points(pr.vehicle, sub, keys, {xs.data(), ys.data()}, n, threads);
    }
    out = point_arrays(r, shape, fields);
  }
  out[py::str(keys[0].key)] = py::array_t<double>(static_cast<py::ssize_t>(nx), axis_values[0].data());
  out[py::str(keys[1].key)] = py::array_t<double>(static_cast<py::ssize_t>(ny), axis_values[1].data());
  return out;
}

py::dict payload_points_py(const PyProblem& p, const std::optional<std::string>& substrate, const py::dict& inputs,
                        int threads, const std::vector<std::string>& fields) {
  const Problem& pr = *p.problem;
  const Substrate sub = one_substrate(pr, substrate);
  std::vector<BatchKey> keys;
  std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>> values;  // held through the call
  for (const auto& [k, v] : inputs) {
    keys.push_back(input_key(k.cast<std::string>(), pr.vehicle, "payload_points"));
    values.push_back(as_array(v));
  }
  if (keys.empty()) throw py::value_error("payload_points takes at least one key: {key: values, ...}");
  const auto n = static_cast<std::size_t>(values[0].size());
  for (std::size_t k = 0; k < keys.size(); ++k)
    if (static_cast<std::size_t>(values[k].size()) != n)
      throw ConfigError("payload_points", keys[k].key, 0,
                        fmt::format("has {} values where {} has {}", values[k].size(), keys[0].key, n));
  std::vector<const double*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.data());
  if (column_arrays_cover(pr.vehicle, fields))
    return column_arrays(DesignBatch{&pr.vehicle, &sub, keys, ptrs, n}, threads, {static_cast<py::ssize_t>(n)},
                         !fields.empty());
  std::vector<PayloadPoint> r;
  {
    py::gil_scoped_release release;
    r = payload_at_points(pr.vehicle, sub, keys, ptrs, n, threads);
  }
  return point_arrays(r, {static_cast<py::ssize_t>(n)}, fields);
}

// --------------------------------------------------------------------------------- exact payload gradient

// d m* / d key at the problem's design on one substrate, exact: at m* the element's margin g(m, k) = 0 binds,
// so dm*/dk = -(dg/dk) / (dg/dm), with g's derivatives by the model's AutoDiff through the design problem of
// the optimiser (DesignProblem: the geometry keys as its variables pinned to the design, the soil and contact
// values and the sinkage as its sensitivity parameters; reduced form, N and tau from eq 50-51).
py::dict payload_gradient(const PyProblem& p, const std::optional<std::string>& substrate, const std::vector<std::string>& keys) {
  const Problem& pr = *p.problem;
  const Vehicle& v = pr.vehicle;
  const Substrate sub = one_substrate(pr, substrate);
  if (tier_on(v))
    throw DesignError("model", "payload_gradient covers the paper's element limit only; the terramechanics tier's "
                               "search (docs/model.md §9.5) has no exact derivative here");
  const PayloadResult r = max_payload(v, sub);
  if (r.status != PayloadStatus::ok)
    throw DesignError("rover.payload", fmt::format("the maximum payload is {}: it has no derivative", status_name(r.status)));

  const std::string angle_key = v.options.pitch_mode == PitchMode::fixed_angle ? "drive.pitch_angle" : "drive.pitch_length";
  const std::vector<std::string> geometry{"drive.ballast_diameter", "drive.blade_height", angle_key, "drive.length"};
  auto parameter_name = [&](const std::string& key) -> std::string {
    if (key == "substrate.cohesion") return sub.name + ".cohesion";
    if (key == "substrate.friction_angle") return sub.name + ".friction_angle";
    if (key == "substrate.density") return sub.name + ".density";
    if (key == "contact.mu_drive" || key == "contact.mu_substrate" || key == "drive.sinkage") return key;
    return "";
  };
  for (const auto& k : keys)
    if (std::find(geometry.begin(), geometry.end(), k) == geometry.end() && parameter_name(k).empty()) {
      std::vector<std::string> allowed = geometry;
      for (const char* s : {"drive.sinkage", "contact.mu_drive", "contact.mu_substrate", "substrate.cohesion",
                            "substrate.friction_angle", "substrate.density"})
        allowed.emplace_back(s);
      throw ConfigError("payload_gradient", k, 0,
                        unknown_message("has no exact derivative (one of: " + fmt::format("{}", fmt::join(allowed, ", ")) + ")",
                                        k, allowed));
    }

  OptimizeSpec spec;
  for (const auto& k : geometry) {
    const double x = get_value(v, k);
    spec.variables.push_back({k, x, x});  // pinned: z = 1 is the design itself
  }
  spec.payload_lower = 0;
  spec.payload_upper = std::max(1000.0, 4 * r.max_payload);
  spec.safety_factor = 1;
  spec.formulation = Formulation::reduced;
  const DesignProblem problem(v, {sub}, spec);
  Eigen::VectorXd z = problem.start();
  for (int i = 0; i < problem.num_variables(); ++i)
    if (problem.columns()[i].kind == VariableKind::geometry) z[i] = 1.0;
  z[problem.payload_index()] = r.max_payload / problem.payload_scale();
  const int row = problem.row(ConstraintKind::substrate, 0);
  const Eigen::MatrixXd J = problem.jacobian(z);
  const Eigen::MatrixXd Jp = problem.constraint_parameter_jacobian(z);
  const double dg_dm = J(row, problem.payload_index()) / problem.payload_scale();
  if (!(std::isfinite(dg_dm) && dg_dm != 0))
    throw DesignError("rover.payload", "the margin does not change with the payload at m*: no derivative");
  py::dict out;
  for (const auto& k : keys) {
    double dg = 0;
    const int c = problem.column(k);
    if (c >= 0) {
      dg = J(row, c) / problem.columns()[c].scale;
    } else {
      const std::string name = parameter_name(k);
      const auto& params = problem.parameters();
      for (std::size_t q = 0; q < params.size(); ++q)
        if (params[q].name == name) dg = Jp(row, static_cast<Eigen::Index>(q));
    }
    out[py::str(k)] = -dg / dg_dm;
  }
  return out;
}

// ------------------------------------------------------------------------------------------- optimize

py::object optimize(const PyProblem& p, const std::optional<std::string>& solver_name, const py::object& substrates,
                    bool all_terrain, std::optional<int> starts, std::optional<long long> seed,
                    const std::optional<std::string>& hessian) {
  const Problem& pr = *p.problem;
  const OptimizeSection section = read_optimize_section(pr);
  SolverKind solver = section.solver.value_or(kDefaultSolver);
  if (solver_name) {
    const auto k = parse_solver(*solver_name);
    if (!k) throw ConfigError("solver", "solver", 0, fmt::format("'{}' is not one of {}", *solver_name, solver_names()));
    solver = *k;
  }
  SolveOptions so;
  if (starts && (*starts < 1 || *starts > 100000)) throw ConfigError("starts", "starts", 0, "must be from 1 to 100000");
  if (seed && (*seed < 0 || *seed > 4294967295LL)) throw ConfigError("seed", "seed", 0, "must be from 0 to 4294967295");
  so.starts = starts ? *starts : section.starts.value_or(1);
  so.seed = seed ? static_cast<unsigned>(*seed) : section.seed.value_or(1u);
  if (hessian && *hessian != "exact" && *hessian != "lbfgs")
    throw ConfigError("hessian", "hessian", 0, fmt::format("'{}' is not one of exact | lbfgs", *hessian));
  so.exact_hessian = hessian ? *hessian == "exact" : section.exact_hessian.value_or(true);
  const auto subs = substrates_of(pr, substrates);

  std::vector<std::pair<std::string, DesignResult>> results;
  {
    py::gil_scoped_release release;
    if (all_terrain) {
      results.emplace_back("all_terrain", optimize_design(pr.vehicle, subs, section.spec, solver, so));
    } else {
      for (const auto& s : subs) results.emplace_back(s.name, optimize_design(pr.vehicle, {s}, section.spec, solver, so));
    }
  }
  auto out = envelope("optimize", pr, pr.vehicle, p.overrides);
  put_optimize_setup(out, section.spec, all_terrain);
  for (const auto& [label, r] : results) out["results"].push_back(to_json(r, label));
  return to_python(out);
}

// ------------------------------------------------------------------------------- constraint values
// The optimiser's inequality rows at a design in physical units, and the largest payload they allow together
// (optimize/constraint_report.hpp): what binds where, for scripts/plot_optimum.py.

ConstraintReport constraint_report(const Problem& pr, const py::object& substrates) {
  return ConstraintReport(pr.vehicle, substrates_of(pr, substrates), read_optimize_section(pr).spec);
}

DesignValues design_values(const py::object& design) {
  DesignValues d;
  if (design.is_none()) return d;
  for (const auto& [k, v] : design.cast<py::dict>()) d.emplace_back(k.cast<std::string>(), v.cast<double>());
  return d;
}

py::list constraints_py(const PyProblem& p, const py::object& design, std::optional<double> payload, const py::object& substrates) {
  const Problem& pr = *p.problem;
  const ConstraintReport report = constraint_report(pr, substrates);
  const auto& subs = report.problem().substrates();
  py::list out;
  for (const auto& c : report.at(design_values(design), payload.value_or(pr.vehicle.rover.payload))) {
    py::dict d;
    d["name"] = c.name;
    d["substrate"] = c.substrate >= 0 ? py::object(py::str(subs[c.substrate].name)) : py::object(py::none());
    d["value"] = c.value;
    d["limit"] = c.limit;
    d["unit"] = c.unit;
    d["residual"] = c.residual;
    d["holds"] = c.holds;
    out.append(d);
  }
  return out;
}

py::dict constraint_grid(const PyProblem& p, const py::dict& axes, const py::object& design, std::optional<double> payload,
                         const py::object& substrates, int threads) {
  if (axes.size() != 2) throw py::value_error("constraint_grid takes two axes: {key_x: values, key_y: values}");
  const Problem& pr = *p.problem;
  const ConstraintReport report = constraint_report(pr, substrates);
  const DesignValues base = design_values(design);
  std::vector<std::string> keys;
  std::vector<std::vector<double>> axis;
  for (const auto& [k, v] : axes) keys.push_back(k.cast<std::string>()), axis.push_back(as_vector(v));
  if (keys[0] == keys[1]) throw ConfigError("constraint_grid", keys[1], 0, "is the same key as the first axis");
  const std::size_t nx = axis[0].size(), ny = axis[1].size(), n = nx * ny, nr = report.rows().size();
  auto design_at = [&](std::size_t idx) {
    DesignValues d;
    for (const auto& kv : base)
      if (kv.first != keys[0] && kv.first != keys[1]) d.push_back(kv);
    d.emplace_back(keys[0], axis[0][idx % nx]);
    d.emplace_back(keys[1], axis[1][idx / nx]);
    return d;
  };
  if (n) report.at(design_at(0), 0.0);  // a key that is no variable raises here, with the GIL held
  const double m = payload.value_or(std::numeric_limits<double>::quiet_NaN());
  std::vector<double> value(nr * n), limit(nr * n), residual(nr * n), best(n);
  std::vector<int> binding(n);
  std::exception_ptr failure;
  {
    py::gil_scoped_release release;
    const unsigned workers = threads > 0 ? static_cast<unsigned>(threads) : std::max(1u, std::thread::hardware_concurrency());
    std::atomic<std::size_t> next{0};
    std::mutex lock;
    auto work = [&] {
      try {
        for (std::size_t i; (i = next++) < n;) {
          const DesignValues d = design_at(i);
          const auto lim = report.max_payload(d);
          best[i] = lim.payload, binding[i] = lim.binding;
          if (!payload) continue;
          const auto rows = report.at(d, m);
          for (std::size_t r = 0; r < nr; ++r)
            value[r * n + i] = rows[r].value, limit[r * n + i] = rows[r].limit, residual[r * n + i] = rows[r].residual;
        }
      } catch (...) {
        std::lock_guard<std::mutex> g(lock);
        if (!failure) failure = std::current_exception();
        next = n;
      }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < std::min<std::size_t>(workers, std::max<std::size_t>(n, 1)); ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
  const auto sy = static_cast<py::ssize_t>(ny), sx = static_cast<py::ssize_t>(nx), sr = static_cast<py::ssize_t>(nr);
  py::dict out;
  py::list names, units;
  for (const auto& row : report.rows()) names.append(row.name);
  out["names"] = names;
  out["max_payload_kg"] = py::array_t<double>({sy, sx}, best.data());
  out["binding"] = py::array_t<int>({sy, sx}, binding.data());
  if (payload) {
    const auto rows = report.at(design_at(0), m);
    for (const auto& c : rows) units.append(c.unit);
    out["units"] = units;
    out["value"] = py::array_t<double>({sr, sy, sx}, value.data());
    out["limit"] = py::array_t<double>({sr, sy, sx}, limit.data());
    out["residual"] = py::array_t<double>({sr, sy, sx}, residual.data());
  }
  out[py::str(keys[0])] = py::array_t<double>(sx, axis[0].data());
  out[py::str(keys[1])] = py::array_t<double>(sy, axis[1].data());
  return out;
}

// ------------------------------------------------------------------------------------------- traction

py::object traction(const PyProblem& p, const py::object& substrate, int points) {
  if (points < 2 || points > 100000) throw ConfigError("points", "points", 0, "must be from 2 to 100000");
  const Problem& pr = *p.problem;
  auto one = [&](const Substrate& s) {
    const TractionCurve c = traction_curve(pr.vehicle, s, points);
    py::dict d = to_python(to_json(c, s.name)).cast<py::dict>();
    if (d.contains("curve")) {
      const nlohmann::json j = to_json(c, s.name);
      py::dict curve;
      for (auto it = j["curve"].begin(); it != j["curve"].end(); ++it) curve[py::str(it.key())] = number_array(it.value());
      d["curve"] = curve;
    }
    return d;
  };
  if (py::isinstance<py::str>(substrate)) return one(one_substrate(pr, substrate.cast<std::string>()));
  py::list out;
  for (const auto& s : substrates_of(pr, substrate)) out.append(one(s));
  return out;
}

// --------------------------------------------------------------------------------------------- replay

// A replay given as a dict (the content of a replay file): written as JSON (a YAML flow document, so the
// library's reader and its checks apply unchanged) into a fresh temporary folder, read, and removed. Its two
// paths, `problem` and `design.from_optimize`, are taken relative to `base_dir` (the replay file's folder plays
// that part for a file). Errors name "<replay dict>" instead of the temporary file.
ReplayFile load_replay_dict(const py::dict& content, const std::string& base_dir, const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  const fs::path base = fs::absolute(base_dir.empty() ? fs::current_path() : fs::path(base_dir));
  auto absolute = [&](const py::handle& v) -> py::object {
    if (!py::isinstance<py::str>(v)) return py::reinterpret_borrow<py::object>(v);  // the reader says what is wrong
    const fs::path p(v.cast<std::string>());
    return py::str(p.is_absolute() ? p.string() : (base / p).lexically_normal().string());
  };
  // Shallow copies (py::dict(d) would be the same object): the caller's dicts are not changed.
  py::dict doc = content.attr("copy")();
  if (doc.contains("problem")) doc["problem"] = absolute(doc["problem"]);
  if (doc.contains("design") && py::isinstance<py::dict>(doc["design"])) {
    py::dict design = doc["design"].attr("copy")();
    if (design.contains("from_optimize")) design["from_optimize"] = absolute(design["from_optimize"]);
    doc["design"] = design;
  }
  const std::string text = py::module_::import("json").attr("dumps")(doc, py::arg("indent") = 1).cast<std::string>();

  const fs::path dir(py::module_::import("tempfile").attr("mkdtemp")(py::arg("prefix") = "screwprop-replay-").cast<std::string>());
  struct Remove {
    fs::path dir;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } remove{dir};
  const std::string file = (dir / "replay.yaml").string();  // the stem is the replay's name unless it has `name`
  {
    std::ofstream out(file);
    out << text << "\n";
    if (!out) throw std::runtime_error("replay: cannot write the temporary file " + file);
  }
  try {
    return load_replay(file, overrides);
  } catch (const ConfigError& e) {
    if (e.file() != file) throw;
    // The message without the "file:line: key: " prefix the constructor puts in front of it.
    const std::string prefix = ConfigError(file, e.key(), e.line(), "").what();
    std::string message = e.what();
    if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
    throw ConfigError("<replay dict>", e.key(), e.line(), message);
  }
}

py::dict replay(const py::object& source, const std::string& base_dir, const std::vector<std::string>& overrides,
                bool dataframe) {
  const bool from_dict = py::isinstance<py::dict>(source);
  if (!from_dict && !py::isinstance<py::str>(source) && !py::hasattr(source, "__fspath__"))
    throw py::type_error("replay: give a replay file's path or a dict with its content");
  const ReplayFile rf = from_dict ? load_replay_dict(source.cast<py::dict>(), base_dir, overrides)
                                  : load_replay(py::str(py::module_::import("os").attr("fspath")(source)).cast<std::string>(), overrides);
  ReplayResult r;
  Verification v;
  {
    py::gil_scoped_release release;
    r = run_replay(rf.input);
    v = verify(r, rf.expect, rf.input.motors[0] == rf.input.motors[1]);
  }
  py::dict out = to_python(replay_json(rf, overrides, r, v)).cast<py::dict>();
  if (from_dict) out["replay"] = py::none();  // no file: the temporary one is gone

  // The time series, one array per column of the replay CSV (replay_csv), at full precision.
  const auto n = static_cast<py::ssize_t>(r.samples.size());
  const bool smooth = r.parameters.smooth_slip;
  std::vector<std::string> names{"t_s",          "x_m",          "y_m",           "beta_rad",       "theta_l_rad",
                                 "theta_r_rad",  "xd_m_s",       "yd_m_s",        "betad_rad_s",    "thetad_l_rad_s",
                                 "thetad_r_rad_s", "N_L_n",      "N_R_n",         "U_L",            "U_R",
                                 "tau_L_nm",     "tau_R_nm",     "slip_L",        "slip_R",         "motor_work_j",
                                 "friction_j",   "blade_slip_j", "kinetic_j"};
  if (smooth) names.insert(names.end(), {"soil_slip_j", "resistance_j"});
  std::vector<py::array_t<double>> cols;
  for (std::size_t c = 0; c < names.size(); ++c) cols.emplace_back(n);
  py::list regime_l, regime_r;
  for (py::ssize_t i = 0; i < n; ++i) {
    const ReplaySample& s = r.samples[static_cast<std::size_t>(i)];
    std::vector<double> row{s.t};
    for (int k = 0; k < 10; ++k) row.push_back(s.state[k]);
    row.insert(row.end(), {s.normal[0], s.normal[1], s.utilization[0], s.utilization[1], s.torque[0], s.torque[1], s.slip[0],
                           s.slip[1], s.motor_work, s.friction_work, s.blade_work, s.kinetic});
    if (smooth) row.insert(row.end(), {s.slip_work, s.resistance_work});
    for (std::size_t c = 0; c < names.size(); ++c) cols[c].mutable_data()[i] = row[c];
    regime_l.append(std::string(regime_name(s.regime[0])));
    regime_r.append(std::string(regime_name(s.regime[1])));
  }
  py::dict series;
  for (std::size_t c = 0; c < names.size(); ++c) {
    series[py::str(names[c])] = cols[c];
    if (names[c] == "slip_R") {
      series["regime_L"] = py::array(regime_l);
      series["regime_R"] = py::array(regime_r);
    }
  }
  py::object table = series;
  if (dataframe) {
    try {
      table = py::module_::import("pandas").attr("DataFrame")(series);
    } catch (const py::error_already_set& e) {
      if (!e.matches(PyExc_ImportError)) throw;
    }
  }
  out["series"] = table;
  py::list events;
  for (const auto& e : r.events) {
    py::dict d;
    d["t_s"] = e.t;
    d["drive"] = e.drive ? "right" : "left";
    d["from"] = std::string(regime_name(e.from));
    d["to"] = std::string(regime_name(e.to));
    d["reason"] = e.reason;
    events.append(d);
  }
  out["events"] = events;
  out["warning"] = r.warning;
  return out;
}

}  // namespace

PYBIND11_MODULE(screwprop, m) {
  m.doc() = "screwprop: payload, substrate failure and design optimisation for screw-propelled rovers "
            "(docs/python.md). Quantities are SI unless a name says otherwise; dict keys are those of the "
            "CLI's --json.";
  m.attr("__version__") = std::string(kVersion);
  m.attr("git_revision") = std::string(kGitRevision);
  {
    py::list names;
    for (auto s : {SweepStatus::ok, SweepStatus::infeasible, SweepStatus::unbounded, SweepStatus::invalid,
                   SweepStatus::buried, SweepStatus::immobile})
      names.append(std::string(sweep_status_name(s)));
    m.attr("STATUS_NAMES") = py::tuple(names);
  }

  // Errors: ValueError subclasses with the key (and the file and line) at fault.
  config_error_type = PyErr_NewExceptionWithDoc(
      "screwprop.ConfigError", "Bad input: .file, .key and .line (0 when the value came from code) name it.",
      PyExc_ValueError, nullptr);
  design_error_type = PyErr_NewExceptionWithDoc(
      "screwprop.DesignError", "A design outside the model's domain: .key names the key at fault ('' when none).",
      PyExc_ValueError, nullptr);
  integration_error_type = PyErr_NewExceptionWithDoc(
      "screwprop.IntegrationError", "The replay's integrator (CVODE) gave up.", PyExc_RuntimeError, nullptr);
  m.attr("ConfigError") = py::handle(config_error_type);
  m.attr("DesignError") = py::handle(design_error_type);
  m.attr("IntegrationError") = py::handle(integration_error_type);
  py::register_exception_translator([](std::exception_ptr e) {
    try {
      if (e) std::rethrow_exception(e);
    } catch (const ConfigError& x) {
      raise_with(config_error_type, x.what(), {{"file", py::str(x.file())}, {"key", py::str(x.key())}, {"line", py::int_(x.line())}});
    } catch (const DesignError& x) {
      raise_with(design_error_type, x.what(), {{"key", py::str(x.key())}, {"detail", py::str(x.detail())}});
    } catch (const IntegrationError& x) {
      raise_with(integration_error_type, x.what(), {});
    }
  });

  py::class_<PyProblem>(m, "Problem", "A loaded problem file (immutable: with_() and set() return a new one).")
      .def_property_readonly("path", [](const PyProblem& p) { return p.path; }, "the file as given")
      .def_property_readonly("name", [](const PyProblem& p) { return p.problem->name; })
      .def_property_readonly("description", [](const PyProblem& p) { return p.problem->description; })
      .def_property_readonly("overrides", [](const PyProblem& p) { return p.overrides; },
                             "the 'key=value' overrides it was loaded with (as --set)")
      .def_property_readonly("substrates",
                             [](const PyProblem& p) {
                               std::vector<std::string> names;
                               for (const auto& s : p.problem->substrates) names.push_back(s.name);
                               return names;
                             },
                             "the substrate names, in the file's order")
      .def_property_readonly("sources", [](const PyProblem& p) { return p.problem->sources; }, "every file read")
      .def_property_readonly("options", [](const PyProblem& p) { return to_python(options_json(p.problem->vehicle.options)); },
                             "the model options, as the --json envelope gives them")
      .def(
          "substrate",
          [](const PyProblem& p, const std::string& name) {
            const Substrate s = one_substrate(*p.problem, name);
            py::dict d;
            d["name"] = s.name;
            d["source"] = s.source;
            d["substrate.cohesion"] = s.cohesion;
            d["substrate.friction_angle"] = s.friction_angle;
            d["substrate.density"] = s.density;
            auto opt = [&](const char* key, const std::optional<double>& x) { d[key] = x ? py::object(py::float_(*x)) : py::none(); };
            opt("substrate.bekker_n", s.bekker_n);
            opt("substrate.bekker_k_c", s.bekker_k_c);
            opt("substrate.bekker_k_phi", s.bekker_k_phi);
            opt("substrate.shear_deformation_modulus", s.shear_deformation_modulus);
            return d;
          },
          py::arg("name"), "A substrate's values in SI (rad for the friction angle), keyed as --set names them.")
      .def(
          "get",
          [](const PyProblem& p, const std::string& key) {
            if (!find_problem_key(key)) {
              parse_value(key, "0", p.path);  // unknown keys: ConfigError with a did-you-mean
              throw ConfigError(p.path, key, 0, "is not a numeric key (see .options for the model options)");
            }
            return get_value(p.problem->vehicle, key);
          },
          py::arg("key"), "The SI value of a numeric problem key, e.g. get('drive.blade_height') -> 0.009 [m].")
      .def("with_", [](const PyProblem& p, py::kwargs kw) { return with_values(p, kw); },
           "A new problem with keys overridden: p.with_(**{'drive.blade_height': '12 mm'}); numbers are SI.")
      .def(
          "set", [](const PyProblem& p, const std::string& key, const py::object& value) {
            py::dict d;
            d[py::str(key)] = value;
            return with_values(p, d);
          },
          py::arg("key"), py::arg("value"), "A new problem with one key overridden (number: SI; string: with units).")
      .def("__repr__", [](const PyProblem& p) {
        return fmt::format("<screwprop.Problem '{}' from {} ({} overrides)>", p.problem->name, p.path, p.overrides.size());
      });

  m.def("load", [](const std::string& path, const py::object& overrides) { return load(path, overrides_from(overrides)); },
        py::arg("path"), py::arg("overrides") = py::none(),
        "Loads a problem file. overrides: {key: value} or ['key=value', ...], as --set (numbers SI, strings with units).");

  m.def(
      "check",
      [](const PyProblem& p, const py::object& substrate) {
        return per_substrate<CheckResult>(p, substrate, [&](const Substrate& s) { return check_design(p.problem->vehicle, s); });
      },
      py::arg("p"), py::arg("substrate") = py::none(),
      "Steady state, stresses and failure check at the file's payload: the dict of `screwprop check --json` for "
      "one substrate (a name), or the list for several (None: all, or a list of names).");
  m.def(
      "payload",
      [](const PyProblem& p, const py::object& substrate) {
        return per_substrate<PayloadResult>(
            p, substrate,
            [&](const Substrate& s) {
              PayloadResult r = max_payload(p.problem->vehicle, s);
              add_payload_window(r, *p.problem, s);  // as `payload`
              return r;
            },
            [&](nlohmann::json& j, const Substrate& s, const PayloadResult& r) {  // as `payload --json`
              const auto tau = motor_torque_at_max(p.problem->vehicle, s, r);
              j["motor_torque_at_max_nm"] = tau ? nlohmann::json(*tau) : nlohmann::json();
            });
      },
      py::arg("p"), py::arg("substrate") = py::none(),
      "Maximum payload: the dict of `screwprop payload --json` for one substrate (a name), or the list for several.");

  m.def("payload_grid", &payload_grid, py::arg("p"), py::arg("substrate"), py::arg("axes"), py::arg("threads") = 0,
        py::arg("fields") = std::vector<std::string>{},
        "Maximum payload on the grid of two keys, {key_x: values, key_y: values} (SI), x varying fastest: arrays "
        "of shape (len(y), len(x)): max_payload_kg (NaN unless ok), status (STATUS_NAMES codes), "
        "utilization_at_max, the axes, and each of `fields` (a payload --json field, or 'message'). "
        "One C++ call without the GIL on `threads` threads (0: every core).");
  m.def("payload_points", &payload_points_py, py::arg("p"), py::arg("substrate"), py::arg("inputs"), py::arg("threads") = 0,
        py::arg("fields") = std::vector<std::string>{},
        "Maximum payload at points {key: values, ...} (SI, equal lengths): 1-D arrays as payload_grid's.");
  m.def("payload_gradient", &payload_gradient, py::arg("p"), py::arg("substrate"), py::arg("keys"),
        "Exact d(max payload)/d(key) [kg per SI unit] at the problem's design (implicit function theorem on the "
        "binding element margin, AutoDiff): {key: derivative}. Keys: the drive geometry, drive.sinkage, "
        "contact.mu_drive, contact.mu_substrate, substrate.cohesion, substrate.friction_angle, substrate.density.");
  m.def("optimize", &optimize, py::arg("p"), py::arg("solver") = py::none(), py::arg("substrates") = py::none(),
        py::arg("all_terrain") = false, py::arg("starts") = py::none(), py::arg("seed") = py::none(),
        py::arg("hessian") = py::none(),
        "Maximum payload over the drive geometry (the problem's optimize: section): the dict of "
        "`screwprop optimize --json` (design, active constraints, multipliers, sensitivities, verification).");
  m.def("traction", &traction, py::arg("p"), py::arg("substrate") = py::none(), py::arg("points") = kDefaultTractionPoints,
        "Drawbar-pull curve over slip (needs model.traction = janosi): the dict of `screwprop traction --json` "
        "per substrate, its 'curve' as NumPy arrays.");
  m.def(
      "replay", [](const py::object& source, const py::object& overrides, bool dataframe, const std::string& base_dir) {
        return replay(source, base_dir, overrides_from(overrides), dataframe);
      },
      py::arg("source"), py::arg("overrides") = py::none(), py::arg("dataframe") = true, py::arg("base_dir") = "",
      "Runs a replay: a replay file's path, or a dict with a replay file's content (its `problem` and "
      "`design.from_optimize` paths relative to base_dir, default the working directory). Returns the dict of "
      "`screwprop replay --json` plus 'series' (the time series: a pandas DataFrame when pandas imports and "
      "dataframe=True, else a dict of NumPy arrays), 'events' and 'warning'.");
  m.def(
      "axis",
      [](const PyProblem& p, const std::string& text) {
        const SweepAxis a = parse_axis(text, p.problem->vehicle, "axis");
        return py::make_tuple(a.key, py::array_t<double>(static_cast<py::ssize_t>(a.values.size()), a.values.data()));
      },
      py::arg("p"), py::arg("text"),
      "A sweep axis 'KEY=LO:HI:N' (units, or factors of the file's value: 0.5x) as (key, SI values), as `sweep --x`.");
  m.def(
      "keys",
      [] {
        py::list out;
        for (const auto& k : problem_keys()) {
          py::dict d;
          d["key"] = std::string(k.key);
          d["meaning"] = std::string(k.meaning);
          d["required"] = k.required;
          out.append(d);
        }
        return out;
      },
      "Every numeric problem key with its meaning (as `screwprop keys`).");
  // Constraint values (the block "constraint values" above).
  m.def("constraints", &constraints_py, py::arg("p"), py::arg("design") = py::none(), py::arg("payload") = py::none(),
        py::arg("substrates") = py::none(),
        "Every inequality constraint of the optimiser at a design {variable key: SI value} (others: the problem's "
        "values) carrying `payload` kg (default the file's): a list of dicts name, substrate, value, limit, unit, "
        "residual (the optimiser's, <= 0 holds), holds. substrates: one name (a per-substrate run) or a list / None "
        "(all: the all-terrain run).");
  m.def("constraint_grid", &constraint_grid, py::arg("p"), py::arg("axes"), py::arg("design") = py::none(),
        py::arg("payload") = py::none(), py::arg("substrates") = py::none(), py::arg("threads") = 0,
        "The constraints on the grid of two design variables {key_x: xs, key_y: ys}, the rest at `design`: "
        "max_payload_kg and binding (index into names, -1 the payload bound) of the largest payload every "
        "constraint allows, shape (len(ys), len(xs)); with `payload`, value, limit and residual of every row "
        "there, shape (len(names), len(ys), len(xs)), and units.");
}
