// `screwprop fit-substrate`: Bekker and Janosi-Hanamoto parameters from plate-sinkage and shear tests
// (docs/model.md §9.8, docs/config.md "Fitting a substrate"), printed and written as a substrate file.
// `screwprop substrates`: every substrate file of a folder with its values.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>

#include "screwprop/cli/commands.hpp"
#include "screwprop/config/errors.hpp"
#include "screwprop/config/manifest_file.hpp"
#include "screwprop/config/measurement_csv.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/io/atomic_file.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/study/substrate_fit.hpp"

namespace screwprop::cli {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kDeg = 180 / std::numbers::pi;

json num_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
json est_json(const Estimate& e) { return {{"value", e.value}, {"se", num_or_null(e.se)}, {"ci95", num_or_null(e.ci95)}}; }
json hump_json(const HumpFit& h) {
  json peaks = json::array();
  for (const auto& p : h.peaks) peaks.push_back(est_json(p));
  return {{"peak_displacement_m", est_json(h.K_w)}, {"residual_ratio", est_json(h.K_r)}, {"peaks_pa", peaks},
          {"r_squared", num_or_null(h.r_squared)}, {"rms_residual_pa", h.rms_residual}, {"aic", h.aic},
          {"points", h.points}, {"dof", h.dof}};
}

json warnings_json(const std::vector<FitWarning>& w) {
  json out = json::array();
  for (const auto& x : w) out.push_back({{"kind", x.kind}, {"message", x.message}});
  return out;
}

json dropped_json(const std::vector<DroppedPoint>& d) {
  json out = json::array();
  for (const auto& p : d) out.push_back({{"row", p.row}, {"standardised_residual", p.standardised_residual}});
  return out;
}

std::string file_hash(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return fmt::format("{:016x}", fnv1a(s.str()));
}

json matrix_json(const Eigen::MatrixXd& m) {
  json out = json::array();
  for (int i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(num_or_null(m(i, j)));
    out.push_back(row);
  }
  return out;
}

std::string weighting_name(PressureWeighting w) {
  switch (w) {
    case PressureWeighting::uniform: return "uniform";
    case PressureWeighting::relative: return "relative";
    case PressureWeighting::estimated: return "estimated";
  }
  return "?";
}

json sinkage_json(const SinkageData& d, const BekkerFit& f) {
  json pts = json::array();
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const auto& p = d.points[i];
    pts.push_back({{"test", p.test}, {"row", p.row}, {"plate_size_m", p.b}, {"sinkage_m", p.z}, {"pressure_pa", p.p},
                   {"used", static_cast<bool>(f.used[i])}, {"residual_pa", f.residuals[i]}});
  }
  return {{"file", d.file},
          {"fnv1a", file_hash(d.file)},
          {"plate", d.circular ? "radius" : "width"},
          {"weighting", weighting_name(f.weighting)},
          {"covariance_estimator", f.covariance_estimator == Covariance::sandwich ? "sandwich (HC3)" : "classical"},
          {"noise_model", f.weighting == PressureWeighting::estimated
                              ? json{{"floor_sd_pa", f.noise_floor_sd}, {"relative_sd", f.noise_relative_sd}}
                              : json()},
          {"bekker_n", est_json(f.n)},
          {"bekker_k_c", est_json(f.k_c)},
          {"bekker_k_phi", est_json(f.k_phi)},
          {"covariance", matrix_json(f.covariance)},
          {"covariance_order", {"bekker_n", "bekker_k_c", "bekker_k_phi"}},
          {"r_squared", num_or_null(f.r_squared)},
          {"rms_residual_pa", f.rms_residual},
          {"points_used", f.points},
          {"dof", f.dof},
          {"iterations", f.iterations},
          {"outlier_rule", fmt::format("|standardised residual| > {:g}: dropped, refit once", kOutlierLimit)},
          {"dropped", dropped_json(f.dropped)},
          {"warnings", warnings_json(f.warnings)},
          {"points", pts}};
}

json shear_json(const ShearData& d, const ShearFit& f) {
  json pts = json::array();
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    const auto& p = d.points[i];
    pts.push_back({{"test", p.test}, {"row", p.row}, {"normal_pressure_pa", p.sigma}, {"displacement_m", p.j},
                   {"shear_stress_pa", p.tau}, {"used", static_cast<bool>(f.k_used[i])}, {"residual_pa", f.k_residuals[i]}});
  }
  json curves = json::array();
  for (const auto& c : f.curves)
    curves.push_back({{"test", c.test}, {"normal_pressure_pa", c.sigma}, {"strength_pa", c.strength}, {"strength_row", c.strength_row},
                      {"tau_max_pa", est_json(c.tau_max)}});
  return {{"file", d.file},
          {"fnv1a", file_hash(d.file)},
          {"strength", f.strength == ShearStrength::peak ? "peak" : "residual"},
          {"cohesion_pa", est_json(f.cohesion)},
          {"friction_angle_rad", est_json(f.friction_angle)},
          {"covariance_c_tanphi", matrix_json(f.covariance)},
          {"mohr_coulomb_r_squared", num_or_null(f.mc_r_squared)},
          {"mohr_coulomb_dof", f.mc_dof},
          {"shear_deformation_modulus_m", est_json(f.K)},
          {"janosi_r_squared", num_or_null(f.k_r_squared)},
          {"janosi_rms_residual_pa", f.k_rms_residual},
          {"janosi_points_used", f.k_points},
          {"janosi_dof", f.k_dof},
          {"outlier_rule", fmt::format("|standardised residual| > {:g}: dropped, refit once (Janosi-Hanamoto points)", kOutlierLimit)},
          {"dropped", dropped_json(f.k_dropped)},
          {"warnings", warnings_json(f.warnings)},
          {"janosi_aic", f.k_aic},
          {"shape", f.chosen == ShearModel::hump ? "hump" : "janosi"},
          {"hump", f.hump ? hump_json(*f.hump) : json()},
          {"curves", curves},
          {"points", pts}};
}

std::string pm(const Estimate& e, double scale, int digits = 4) {
  return std::isfinite(e.se) ? fmt::format("{:.{}g} ± {:.2g}", e.value * scale, digits, e.se * scale) : fmt::format("{:.{}g} (no se)", e.value * scale, digits);
}

std::string rows_text(const std::vector<DroppedPoint>& d) {
  if (d.empty()) return "none";
  std::string out;
  for (const auto& p : d) out += fmt::format("{}row {} ({:+.1f} s)", out.empty() ? "" : ", ", p.row, p.standardised_residual);
  return out;
}

// The substrate file: the fitted values, their standard errors in comments, and the distributions block.
std::string substrate_yaml(const FitSubstrateArgs& a, const SinkageData* sd, const BekkerFit* bf, const ShearData& hd,
                           const ShearFit& sf) {
  std::string y = fmt::format("# Fitted by screwprop fit-substrate from bevameter tests (docs/config.md, \"Fitting a substrate\").\n"
                              "# Hashes are FNV-1a 64 of the files' bytes. Standard errors (se): {} (docs/model.md 9.8).\n",
                              a.covariance == "classical" ? "s^2 (J^T W J)^-1" : "HC3 sandwich for Bekker and Janosi-Hanamoto, "
                                                                                 "s^2 (A^T A)^-1 for the Mohr-Coulomb line");
  y += fmt::format("name: {}\n", a.name);
  std::string src = fmt::format("shear {} (fnv1a {})", hd.file, file_hash(hd.file));
  if (sd) src = fmt::format("plate sinkage {} (fnv1a {}); ", sd->file, file_hash(sd->file)) + src;
  y += fmt::format("source: \"fit-substrate: {}\"\n", src);
  const double c = sf.cohesion.value;
  y += fmt::format("# Mohr-Coulomb through the {} shear stress of {} tests: c = {} kPa, phi = {} deg, R^2 = {:.4f}\n",
                   sf.strength == ShearStrength::peak ? "peak" : "residual", sf.curves.size(), pm(sf.cohesion, 1e-3),
                   pm(sf.friction_angle, kDeg), sf.mc_r_squared);
  if (c < 0) y += fmt::format("# The fitted cohesion {:.4g} kPa is below zero; written as 0 (the key's range).\n", c * 1e-3);
  y += fmt::format("cohesion: {:.6g} kPa\n", std::max(c, 0.0) * 1e-3);
  y += fmt::format("friction_angle: {:.6g} deg\n", sf.friction_angle.value * kDeg);
  y += fmt::format("# density is not fitted: given with --density\ndensity: {:.6g} kg/m^3\n", a.density);
  if (bf) {
    y += fmt::format("# Bekker p = (k_c/b + k_phi) z^n over {} plate sizes ({} b, {} points, {} weights): R^2 = {:.5f}, rms residual {:.3g} kPa; "
                     "dropped: {}\n",
                     sd->plate_sizes, sd->circular ? "radius" : "width", bf->points,
                     weighting_name(bf->weighting), bf->r_squared, bf->rms_residual * 1e-3,
                     rows_text(bf->dropped));
    y += fmt::format("bekker_n: {:.6g}         # se {:.3g}\n", bf->n.value, bf->n.se);
    if (bf->k_c.value < 0)
      y += fmt::format("# The fitted k_c {:.6g} is below zero; written as 0 (the key's range k_c >= 0).\n", bf->k_c.value);
    y += fmt::format("bekker_k_c: {:.6g}       # se {:.3g} N/m^(n+1)\n", std::max(bf->k_c.value, 0.0), bf->k_c.se);
    y += fmt::format("bekker_k_phi: {:.6g}     # se {:.3g} N/m^(n+2); corr(k_c, k_phi) = {:.3f}\n", bf->k_phi.value, bf->k_phi.se,
                     bf->covariance(1, 2) / std::sqrt(bf->covariance(1, 1) * bf->covariance(2, 2)));
  }
  y += fmt::format("# Janosi-Hanamoto tau = tau_max (1 - exp(-j/K)), one tau_max per test: K = {} mm, R^2 = {:.5f}; dropped: {}\n",
                   pm(sf.K, 1e3), sf.k_r_squared, rows_text(sf.k_dropped));
  if (sf.hump)
    y += fmt::format("# Wong's hump (type B): K_w = {} mm, K_r = {}, R^2 = {:.5f}, AIC {:.1f} against Janosi-Hanamoto's {:.1f}: "
                     "the curves {}. The tier has no hump: shear_deformation_modulus is Janosi-Hanamoto's K.\n",
                     pm(sf.hump->K_w, 1e3), pm(sf.hump->K_r, 1), sf.hump->r_squared, sf.hump->aic, sf.k_aic,
                     sf.chosen == ShearModel::hump ? "have a hump" : "follow Janosi-Hanamoto");
  for (const auto* w : {bf ? &bf->warnings : nullptr, &sf.warnings})   // what the fits' residuals say against them
    if (w)
      for (const auto& x : *w) y += fmt::format("# warning: {}\n", x.message);
  y += fmt::format("shear_deformation_modulus: {:.6g} mm\n", sf.K.value * 1e3);
  if (std::isfinite(sf.cohesion.se) && sf.cohesion.se > 0 && sf.friction_angle.se > 0) {
    y += "# The measured scatter, for the uncertainty study (it draws cohesion, friction_angle, density); the\n"
         "# standard errors of the Bekker values and K are in the comments above.\n";
    y += fmt::format("distributions:\n  cohesion: {{dist: normal, sd: {:.6g} kPa}}\n  friction_angle: {{dist: normal, sd: {:.6g} deg}}\n",
                     sf.cohesion.se * 1e-3, sf.friction_angle.se * kDeg);
  } else {
    y += "# No distributions block: with two normal pressures the Mohr-Coulomb fit has no residual degrees of freedom.\n";
  }
  return y;
}

}  // namespace

int run_fit_substrate(const FitSubstrateArgs& a) {
  if (a.sinkage.empty() && a.shear.empty()) throw ConfigError("fit-substrate", "--sinkage/--shear", 0, "give at least one data file");
  if (!a.out.empty() && a.shear.empty())
    throw ConfigError("fit-substrate", "--shear", 0, "a substrate file needs cohesion and friction_angle: give the shear tests");
  if (!a.out.empty() && !(a.density > 0))
    throw ConfigError("fit-substrate", "--density", 0, "a substrate file needs the bulk density (not fitted): give --density in kg/m^3");
  const auto weighting = a.weights == "relative"  ? PressureWeighting::relative
                         : a.weights == "uniform" ? PressureWeighting::uniform
                                                  : PressureWeighting::estimated;
  const auto covariance = a.covariance == "classical" ? Covariance::classical : Covariance::sandwich;
  const auto strength = a.strength == "residual" ? ShearStrength::residual : ShearStrength::peak;
  std::optional<SinkageData> sd;
  std::optional<BekkerFit> bf;
  std::optional<ShearData> hd;
  std::optional<ShearFit> sf;
  if (!a.sinkage.empty()) {
    sd = read_sinkage_csv(a.sinkage);
    try {
      bf = fit_bekker(*sd, weighting, covariance);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(a.sinkage, "", 0, e.what());
    }
  }
  if (!a.shear.empty()) {
    hd = read_shear_csv(a.shear);
    try {
      sf = fit_shear(*hd, strength, covariance,
                     a.shear_model == "hump" ? ShearModel::hump : a.shear_model == "auto" ? ShearModel::auto_select
                                                                                          : ShearModel::janosi);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(a.shear, "", 0, e.what());
    }
  }
  json j{{"command", "fit-substrate"}, {"name", a.name}};
  if (bf) j["sinkage"] = sinkage_json(*sd, *bf);
  if (sf) j["shear"] = shear_json(*hd, *sf);
  if (!a.out.empty()) {
    write_file_atomic(a.out, substrate_yaml(a, sd ? &*sd : nullptr, bf ? &*bf : nullptr, *hd, *sf), false);
    j["substrate_file"] = a.out;
  }
  if (!a.json_out.empty()) write_file_atomic(a.json_out, j.dump(2) + "\n", false);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  Table t({"parameter", "value ± se", "95% CI half-width", "unit"}, Table::Align::text);
  if (bf) {
    t.add({"bekker_n", pm(bf->n, 1), num(bf->n.ci95, 3), "-"});
    t.add({"bekker_k_c", pm(bf->k_c, 1), num(bf->k_c.ci95, 3), "N/m^(n+1)"});
    t.add({"bekker_k_phi", pm(bf->k_phi, 1), num(bf->k_phi.ci95, 3), "N/m^(n+2)"});
  }
  if (sf) {
    t.add({"cohesion", pm(sf->cohesion, 1e-3), num(sf->cohesion.ci95 * 1e-3, 3), "kPa"});
    t.add({"friction_angle", pm(sf->friction_angle, kDeg), num(sf->friction_angle.ci95 * kDeg, 3), "deg"});
    t.add({"shear_deformation_modulus", pm(sf->K, 1e3), num(sf->K.ci95 * 1e3, 3), "mm"});
  }
  std::cout << t.str();
  if (bf)
    std::cout << fmt::format("Bekker fit: {} points over {} plate sizes, {} weights, R^2 = {:.5f}, rms residual {:.3g} kPa, dropped: {}\n",
                             bf->points, sd->plate_sizes, a.weights, bf->r_squared, bf->rms_residual * 1e-3, rows_text(bf->dropped));
  if (sf)
    std::cout << fmt::format("Mohr-Coulomb: {} tests ({} shear stress), R^2 = {:.5f}; Janosi-Hanamoto: {} points, R^2 = {:.5f}, "
                             "rms residual {:.3g} kPa, dropped: {}\n",
                             sf->curves.size(), a.strength, sf->mc_r_squared, sf->k_points, sf->k_r_squared, sf->k_rms_residual * 1e-3,
                             rows_text(sf->k_dropped));
  if (sf && sf->hump)
    std::cout << fmt::format("Wong's hump: K_w = {} mm, K_r = {}, R^2 = {:.5f}; AIC {:.1f} (Janosi-Hanamoto {:.1f}): {}\n",
                             pm(sf->hump->K_w, 1e3), pm(sf->hump->K_r, 1), sf->hump->r_squared, sf->hump->aic, sf->k_aic,
                             sf->chosen == ShearModel::hump ? "the curves have a hump" : "Janosi-Hanamoto holds");
  std::cout << fmt::format("Outlier rule: |standardised residual| > {:g} is dropped and the fit run once more.\n", kOutlierLimit);
  for (const auto* w : {bf ? &bf->warnings : nullptr, sf ? &sf->warnings : nullptr})
    if (w)
      for (const auto& x : *w) std::cout << "warning: " << x.message << "\n";
  if (!a.out.empty()) std::cout << "Wrote " << a.out << "\n";
  return kExitOk;
}

int run_substrates(const SubstratesArgs& a) {
  std::error_code ec;
  if (!fs::is_directory(a.dir, ec)) throw ConfigError(a.dir, "", 0, "not a folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(a.dir, ec))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  json list = json::array();
  Table t({"name", "c [kPa]", "phi [deg]", "rho [kg/m^3]", "n", "k_c [N/m^(n+1)]", "k_phi [N/m^(n+2)]", "K [mm]", "distributions", "file"});
  for (const auto& f : files) {
    const SubstrateFile sf = load_substrate_file(f.string());
    const Substrate& s = sf.substrate;
    auto opt = [](const std::optional<double>& v, double scale) { return v ? num(*v * scale, 6) : std::string("-"); };
    std::string dists;
    for (const auto& [k, d] : sf.distributions) dists += (dists.empty() ? "" : ",") + k;
    t.add({s.name, num(s.cohesion * 1e-3), num(s.friction_angle * kDeg), num(s.density), opt(s.bekker_n, 1), opt(s.bekker_k_c, 1),
           opt(s.bekker_k_phi, 1), opt(s.shear_deformation_modulus, 1e3), dists.empty() ? "-" : dists, f.filename().string()});
    auto jopt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
    json dj = json::object();
    for (const auto& [k, d] : sf.distributions)
      dj[k] = {{"dist", std::string(enum_name(d.shape))}, {"cv", d.cv}, {"sd", d.sd}};
    list.push_back({{"name", s.name}, {"file", f.string()}, {"source", s.source}, {"cohesion_pa", s.cohesion},
                    {"friction_angle_rad", s.friction_angle}, {"density_kg_m3", s.density}, {"bekker_n", jopt(s.bekker_n)},
                    {"bekker_k_c", jopt(s.bekker_k_c)}, {"bekker_k_phi", jopt(s.bekker_k_phi)},
                    {"shear_deformation_modulus_m", jopt(s.shear_deformation_modulus)}, {"distributions", dj}});
  }
  if (a.json) {
    const json out{{"command", "substrates"}, {"dir", a.dir}, {"substrates", list}};
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << t.str();
  for (const auto& f : files) std::cout << fmt::format("{}: {}\n", f.filename().string(), load_substrate(f.string()).source);
  return kExitOk;
}

}  // namespace screwprop::cli
