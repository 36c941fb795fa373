// `screwprop sweep`: a CSV grid of maximum payload per substrate.
#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <string>
#include <iostream>

#include "screwprop/cli/commands.hpp"
#include "screwprop/config/optimize_section.hpp"
#include "screwprop/model/keys.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/study/sweep.hpp"
#include "screwprop/io/atomic_file.hpp"

namespace screwprop::cli {

namespace {
// The sweep with three more columns: where a point fails empty, the first window of payloads on which every limit
// holds (docs/model.md §9.5), empty cells elsewhere. Each such point scans its payloads with the scalar model,
// so the rows go through SweepPoints rather than the kernel's column fast path.
SweepSummary stream_sweep_with_windows(const Problem& p, const Substrate& s, const SweepAxis& x, const SweepAxis& y,
                                       bool tier, int threads, AtomicFileWriter& csv) {
  std::string header = sweep_csv_header(x, y, tier);
  header.insert(header.size() - 1, ",window_min_payload_kg,window_max_payload_kg,limit_below");
  csv.append(header);
  std::optional<double> top;
  std::string rows;
  const SweepSummary sum = stream_sweep(
      p.vehicle, s, x, y,
      [&](const SweepPoint& pt) {
        if (rows.size() > (1u << 20)) csv.append(rows), rows.clear();
        append_sweep_csv_row(rows, x, y, pt, tier);
        rows.pop_back();  // the newline: the window's cells follow
        if (pt.status != SweepStatus::invalid && wants_window(pt.payload)) {
          Vehicle v = p.vehicle;
          set_value(v, x.key, pt.x);
          if (!y.key.empty()) set_value(v, y.key, pt.y);
          if (!top) top = window_scan_top(p);
          const auto w = payload_window(v, s, *top);
          if (w && w->found) {
            rows += fmt::format(",{:.17g},{:.17g},{}\n", w->lower, w->upper, limit_name(w->limit_below));
            return;
          }
        }
        rows += ",,,\n";
      },
      threads);
  csv.append(rows);
  return sum;
}
}  // namespace

int run_sweep(const CommonArgs& args, const SweepArgs& sweep) {
  const Problem p = load_problem(args.problem, args.sets);
  const auto subs = select_substrates(p, args.substrates);
  const SweepAxis x = parse_axis(sweep.x, p.vehicle, "--x");
  // Without --y the sweep is 1-D: a line of payloads over x (scripts/plot_sweep.py draws it as one).
  const SweepAxis y = sweep.y.empty() ? SweepAxis{} : parse_axis(sweep.y, p.vehicle, "--y");
  if (x.key == y.key) throw ConfigError("--y", y.key, 0, "sweeps the same key as --x");

  auto out = envelope("sweep", p, p.vehicle, args.sets);
  out["x"] = {{"key", x.key}, {"values_si", x.values}};
  out["y"] = y.key.empty() ? nlohmann::json() : nlohmann::json{{"key", y.key}, {"values_si", y.values}};
  const bool tier = tier_on(p.vehicle);
  std::vector<std::string> header{"substrate", "points", "ok", "infeasible", "unbounded", "invalid"};
  if (tier) header.insert(header.end(), {"buried", "immobile"});
  header.insert(header.end(), {"max payload [kg]", "csv"});
  Table t(header);
  for (const auto& s : subs) {
    const std::string file = (std::filesystem::path(sweep.out) / (s.name + ".csv")).string();
    // Rows go to the file as the chunks come (through a temporary file renamed at the end, io/atomic_file.hpp):
    // memory of a few chunks, whatever the grid.
    AtomicFileWriter csv(file);
    const SweepSummary sum = sweep.windows ? stream_sweep_with_windows(p, s, x, y, tier, sweep.threads, csv)
                                           : (csv.append(sweep_csv_header(x, y, tier)),
                                              stream_sweep_csv(p.vehicle, s, x, y, [&](std::string_view rows) { csv.append(rows); },
                                                               sweep.threads));
    csv.commit();
    out["results"].push_back({{"substrate", s.name}, {"csv", file}, {"points", sum.points}, {"ok", sum.ok},
                              {"infeasible", sum.infeasible}, {"unbounded", sum.unbounded}, {"invalid", sum.invalid},
                              {"best_max_payload_kg", sum.best_max_payload}});
    if (tier) {
      out["results"].back()["buried"] = sum.buried;
      out["results"].back()["immobile"] = sum.immobile;
    }
    std::vector<std::string> row{s.name, std::to_string(sum.points), std::to_string(sum.ok),
                                 std::to_string(sum.infeasible), std::to_string(sum.unbounded), std::to_string(sum.invalid)};
    if (tier) row.insert(row.end(), {std::to_string(sum.buried), std::to_string(sum.immobile)});
    row.insert(row.end(), {num(sum.best_max_payload), file});
    t.add(row);
  }
  write_file_atomic((std::filesystem::path(sweep.out) / "sweep.json").string(), out.dump(2) + "\n");
  if (args.json)
    std::cout << out.dump(2) << "\n";
  else
    std::cout << (y.key.empty() ? fmt::format("{}: sweep of {}\n", p.name, x.key)
                                : fmt::format("{}: sweep of {} x {}\n", p.name, x.key, y.key))
              << t.str();
  return kExitOk;
}

}  // namespace screwprop::cli
