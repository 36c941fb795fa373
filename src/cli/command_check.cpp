// `screwprop check` and `screwprop payload`: one evaluation per substrate at the file's design.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <numbers>

#include "screwprop/cli/commands.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/model/units.hpp"

namespace screwprop::cli {

void add_common_options(CLI::App& cmd, CommonArgs& args) {
  cmd.add_option("problem", args.problem, "problem file (YAML)")->required();
  cmd.add_option("--substrate", args.substrates, "substrate to run on (repeatable; default: every one the file lists)");
  cmd.add_option("--set", args.sets, "override a key, e.g. --set drive.blade_height=12mm (repeatable)");
  cmd.add_flag("--json", args.json, "print one JSON object instead of a table");
}

namespace {
template <class E>
void option_rows(Table& t) {
  for (const auto& c : EnumTable<E>::choices)
    t.add({std::string(EnumTable<E>::key), std::string(c.name) + (c.value == EnumTable<E>::fallback ? " (default)" : ""),
           std::string(c.meaning)});
}
std::string unit_hint(const Dimension& d) { return d == dim::none ? "-" : si_unit_name(d); }
// A key's range as an interval (keys.hpp's in_range decides it).
std::string range_interval(KeySpec::Range r) {
  switch (r) {
    case KeySpec::Range::positive: return "> 0";
    case KeySpec::Range::non_negative: return ">= 0";
    case KeySpec::Range::angle_open_90: return "(0, 90) deg";
    case KeySpec::Range::fraction: return "(0, 1]";
    case KeySpec::Range::exponent_0_2: return "(0, 2]";
  }
  return "?";
}

// The --json answer of check and payload: the envelope with one object per substrate.
template <class Result>
nlohmann::json per_substrate_json(const std::string& command, const Problem& p, const std::vector<std::string>& overrides,
                                  const std::vector<Substrate>& subs, const std::vector<Result>& results) {
  auto out = envelope(command, p, p.vehicle, overrides);
  for (std::size_t i = 0; i < subs.size(); ++i) {
    auto j = to_json(results[i]);
    j["substrate"] = subs[i].name;
    out["results"].push_back(j);
  }
  return out;
}
}  // namespace

int run_keys(bool markdown) {
  // Numeric keys: unit, range (what the readers accept), whether a file must give it, meaning.
  auto key_rows = [](Table& t, const std::vector<KeySpec>& keys) {
    for (const auto& k : keys)
      t.add({std::string(k.key), unit_hint(k.dimension), range_interval(k.range), k.required ? "required" : "optional",
             std::string(k.meaning)});
  };
  Table t({"problem key", "unit", "range", "file", "meaning"}, Table::Align::text);
  key_rows(t, problem_keys());
  Table o({"option", "value", "meaning"}, Table::Align::text);
  for_each_option_enum([&]<class E>(E) { option_rows<E>(o); });
  Table s({"substrate key", "unit", "range", "file", "meaning"}, Table::Align::text);
  key_rows(s, substrate_keys());
  Table q({"optimize key", "unit", "default", "meaning"}, Table::Align::text);
  for (const auto& k : optimize_section_keys()) q.add({k.key, k.unit, k.default_value, k.meaning});
  if (markdown) {  // the tables of docs/config.md (tests/docs check that they are this output)
    std::cout << "### Problem keys\n\n" << t.markdown() << "\n### Options\n\n" << o.markdown()
              << "\n### Substrate keys\n\n" << s.markdown() << "\n### The optimize: section\n\n" << q.markdown();
    return kExitOk;
  }
  std::cout << t.str() << "\n" << o.str() << "\n" << s.str() << "\n" << q.str()
            << "\nOne pitch key is required: drive.pitch_angle or drive.pitch_length (both if they agree).\n"
               "--set KEY=VALUE changes a problem key; --set substrate.KEY=VALUE a substrate key on every substrate of\n"
               "the run, --set NAME.KEY=VALUE on substrate NAME only; VALUE may be a factor of the file's value (0.7x).\n"
               "A substrate file may also carry distributions: {cohesion | friction_angle | density: {dist: ..., cv: C | sd: SD}}\n"
               "(the uncertainty study's scatter; screwprop fit-substrate writes it).\n";
  return kExitOk;
}

int run_check(const CommonArgs& args) {
  const Problem p = load_problem(args.problem, args.sets);
  const auto subs = select_substrates(p, args.substrates);
  std::vector<CheckResult> results;
  for (const auto& s : subs) results.push_back(check_design(p.vehicle, s));

  if (args.json) {
    auto out = per_substrate_json("check", p, args.sets, subs, results);
    out["payload_kg"] = p.vehicle.rover.payload;
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  std::vector<std::string> header{"quantity", "unit"};
  for (const auto& s : subs) header.push_back(s.name);
  Table t(header);
  const bool tier = tier_on(p.vehicle);
  auto evaluated = [](const CheckResult& r) { return !r.tier || r.tier->status == TierStatus::ok; };
  auto row = [&](const std::string& name, const std::string& unit, auto get) {
    std::vector<std::string> r{name, unit};
    for (const auto& res : results) r.push_back(evaluated(res) ? get(res) : std::string("-"));
    t.add(r);
  };
  if (tier) {
    std::vector<std::string> status{"status", ""};
    for (const auto& res : results) status.emplace_back(status_name(res.tier->status));
    t.add(status);
    row("sinkage z", "m", [](const CheckResult& r) { return num(r.tier->sinkage); });
    row("contact width b", "m", [](const CheckResult& r) { return num(r.tier->contact_width); });
    row("bearing capacity q_ult", "Pa", [](const CheckResult& r) { return num(r.tier->bearing.ultimate); });
    row("bearing utilisation U_b", "-", [](const CheckResult& r) { return num(r.tier->bearing.utilization); });
    row("compaction resistance R_c", "N", [](const CheckResult& r) { return num(r.tier->compaction_resistance); });
    row("required thrust T", "N", [](const CheckResult& r) { return num(r.tier->required_thrust); });
    row("gross thrust max F_max", "N", [](const CheckResult& r) { return num(r.tier->gross_thrust_max); });
    row("slip i0", "-", [](const CheckResult& r) { return num(r.tier->slip); });
    row("advance per revolution", "m", [](const CheckResult& r) { return num(r.tier->speed_per_rev); });
  }
  constexpr double deg = kDegreesPerRadian;
  row("pitch length P", "m", [](const CheckResult& r) { return num(r.geometry.pitch_length); });
  row("helix angle phi", "deg", [&](const CheckResult& r) { return num(r.geometry.pitch_angle * deg); });
  row("effective radius r", "m", [](const CheckResult& r) { return num(r.geometry.effective_radius); });
  row("elements per drive", "-", [](const CheckResult& r) { return num(r.geometry.elements); });
  row("A_blade", "m^2", [](const CheckResult& r) { return num(r.geometry.area_blade); });
  row("A_ballast", "m^2", [](const CheckResult& r) { return num(r.geometry.area_ballast); });
  row("A_wall", "m^2", [](const CheckResult& r) { return num(r.geometry.area_wall); });
  row("element mass m_sub", "kg", [](const CheckResult& r) { return num(r.element.element_mass); });
  row("drive load W", "N", [](const CheckResult& r) { return num(r.steady.drive_load); });
  row("blade force N", "N", [](const CheckResult& r) { return num(r.steady.normal_force); });
  row("ballast friction F1", "N", [](const CheckResult& r) { return num(r.steady.friction_ballast); });
  row("blade friction F2", "N", [](const CheckResult& r) { return num(r.steady.friction_blade); });
  row("motor torque tau", "N m", [](const CheckResult& r) { return num(r.steady.motor_torque); });
  row("cost of transport", "-", [](const CheckResult& r) { return num(r.steady.cost_of_transport); });
  for (int i = 0; i < 3; ++i)
    row(fmt::format("principal stress {}", i + 1), "Pa", [i](const CheckResult& r) { return num(r.principal.values[i]); });
  row("tau_max", "Pa", [](const CheckResult& r) { return num(r.tau_max); });
  row("sigma at max shear", "Pa", [](const CheckResult& r) { return num(r.sigma_at_max_shear); });
  row("strength", "Pa", [](const CheckResult& r) { return num(r.strength); });
  row("utilisation U", "-", [](const CheckResult& r) { return num(r.utilization); });
  row("fails", "", [](const CheckResult& r) { return std::string(r.fails ? "yes" : "no"); });
  if (tier) row("every limit holds", "", [](const CheckResult& r) { return std::string(r.limits_hold() ? "yes" : "no"); });
  std::cout << fmt::format("{} at payload {} kg\n", p.name, num(p.vehicle.rover.payload)) << t.str();
  for (std::size_t i = 0; i < subs.size(); ++i)
    if (!evaluated(results[i])) std::cout << fmt::format("{}: {}: {}\n", subs[i].name, status_name(results[i].tier->status), results[i].tier->reason);
  return kExitOk;
}

namespace {
// "a - b" for a payload window, "none" when the scan found none, "-" when there is none to look for.
std::string window_cell(const PayloadResult& r) {
  if (!r.window) return "-";
  if (!r.window->found) return "none";
  return fmt::format("{} - {}{}", num(r.window->lower, 8), num(r.window->upper, 8), r.window->open_above ? "+" : "");
}

std::string window_note(const std::string& substrate, const PayloadWindow& w) {
  const std::string scan = fmt::format("scan to {} kg in steps of {} kg", num(w.scan_top), num(w.resolution));
  if (!w.found) return fmt::format("{}: no payload up to {} kg holds every limit ({})", substrate, num(w.scan_top), scan);
  return fmt::format("{}: every limit holds from {} kg to {} kg{} (below it: {} fails; {}{}; {})", substrate,
                     num(w.lower, 8), num(w.upper, 8), w.open_above ? ", the end of the scan" : "",
                     limit_name(w.limit_below), w.open_above ? "" : fmt::format("above it: {} fails; ", limit_name(w.limit_above)),
                     w.more_windows ? "more windows follow" : "no other window", scan);
}
}  // namespace

int run_payload(const CommonArgs& args) {
  const Problem p = load_problem(args.problem, args.sets);
  const auto subs = select_substrates(p, args.substrates);
  std::vector<PayloadResult> results;
  for (const auto& s : subs) {
    results.push_back(max_payload(p.vehicle, s));
    add_payload_window(results.back(), p, s);
  }
  std::vector<std::optional<double>> torque;
  for (std::size_t i = 0; i < subs.size(); ++i) torque.push_back(motor_torque_at_max(p.vehicle, subs[i], results[i]));
  if (args.json) {
    auto out = per_substrate_json("payload", p, args.sets, subs, results);
    for (std::size_t i = 0; i < subs.size(); ++i)
      out["results"][i]["motor_torque_at_max_nm"] = torque[i] ? nlohmann::json(*torque[i]) : nlohmann::json();
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  const bool windows = std::any_of(results.begin(), results.end(), [](const PayloadResult& r) { return r.window.has_value(); });
  if (tier_on(p.vehicle)) {
    std::vector<std::string> head{"substrate", "status", "max payload [kg]", "limit", "U at max", "U_b at max", "slip at max",
                                  "sinkage [m]", "tau at max [N m]"};
    if (windows) head.emplace_back("payload window [kg]");
    Table t(head);
    std::vector<std::string> notes;
    for (std::size_t i = 0; i < subs.size(); ++i) {
      const auto& r = results[i];
      const bool ok = r.status == PayloadStatus::ok && r.at_max;
      std::vector<std::string> row{subs[i].name, std::string(status_name(r.status)), ok ? num(r.max_payload, 8) : "-",
                                   r.status == PayloadStatus::unbounded ? "-" : std::string(limit_name(r.limit)),
                                   ok ? num(r.utilization_at_max, 10) : "-", ok ? num(r.at_max->tier->bearing.utilization) : "-",
                                   ok ? num(r.at_max->tier->slip) : "-", ok ? num(r.at_max->tier->sinkage) : "-",
                                   torque[i] ? num(*torque[i]) : "-"};
      if (windows) row.push_back(window_cell(r));
      t.add(row);
      if (!r.reason.empty()) notes.push_back(fmt::format("{}: {}", subs[i].name, r.reason));
      if (r.window) notes.push_back(window_note(subs[i].name, *r.window));
    }
    std::cout << fmt::format("{}: maximum central-console payload (terramechanics tier)\n", p.name) << t.str();
    for (const auto& n : notes) std::cout << n << "\n";
    return kExitOk;
  }
  std::vector<std::string> head{"substrate", "status", "max payload [kg]", "U at max", "tau at max [N m]"};
  if (windows) head.emplace_back("payload window [kg]");
  Table t(head);
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < subs.size(); ++i) {
    const auto& r = results[i];
    const bool ok = r.status == PayloadStatus::ok;
    std::vector<std::string> row{subs[i].name, std::string(status_name(r.status)), ok ? num(r.max_payload, 8) : "-",
                                 ok ? num(r.utilization_at_max, 10) : "-", torque[i] ? num(*torque[i]) : "-"};
    if (windows) row.push_back(window_cell(r));
    t.add(row);
    if (!r.reason.empty()) notes.push_back(fmt::format("{}: {}", subs[i].name, r.reason));
    if (r.window) notes.push_back(window_note(subs[i].name, *r.window));
  }
  std::cout << fmt::format("{}: maximum central-console payload\n", p.name) << t.str();
  for (const auto& n : notes) std::cout << n << "\n";
  return kExitOk;
}

}  // namespace screwprop::cli
