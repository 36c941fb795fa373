// `screwprop replay`: the transient planar model replays a design and verifies it against the steady state.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "screwprop/cli/commands.hpp"
#include "screwprop/report/json.hpp"
#include "screwprop/report/table.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/io/atomic_file.hpp"
#include "screwprop/version.hpp"

namespace screwprop::cli {

int run_replay(const ReplayArgs& args) {
  const ReplayFile rf = load_replay(args.file, args.sets);
  const ReplayResult r = run_replay(rf.input);
  // The same command on both drives: a straight-line run, where docs/model.md §3 applies.
  const Verification v = verify(r, rf.expect, rf.input.motors[0] == rf.input.motors[1]);
  const nlohmann::json out = replay_json(rf, args.sets, r, v);
  if (!args.out.empty()) {
    const std::filesystem::path dir(args.out);
    write_file_atomic((dir / (rf.name + ".csv")).string(), replay_csv(r));
    write_file_atomic((dir / (rf.name + ".json")).string(), out.dump(2) + "\n");
  }
  if (args.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{}: {} on {}, payload {:.6g} kg ({}), {} s\n", rf.name, rf.problem.name,
                             rf.input.substrate.name, rf.input.vehicle.rover.payload, rf.payload_source,
                             rf.input.settings.duration);
    Table t({"check", "value", "spec / limit"});
    auto o = [](const std::optional<double>& x, int d = 8) { return x ? num(*x, d) : std::string("-"); };
    t.add({"steady blade force N [N]", o(v.normal_force), o(v.normal_force_closed)});
    t.add({"steady motor torque [N m]", o(v.torque), o(v.torque_closed)});
    if (v.slip) {  // the smooth slip law (model.traction = janosi, docs/model.md §9.6)
      t.add({"steady slip i", o(v.slip), o(v.slip_closed)});
      t.add({"speed (1 - i0) P omega / 2 pi [m/s]", o(v.speed), o(v.speed_closed)});
    } else {
      t.add({"speed [m/s]", o(v.speed), o(v.speed_no_slip)});
    }
    t.add({"max |x - P theta/2pi| while sticking [m]", o(v.max_drift, 3), ""});
    t.add({"final slip ratio", num(v.final_slip, 4), ""});
    t.add({"peak utilisation U", num(v.peak_utilization, 6), fmt::format("at t = {:.4g} s", v.peak_time)});
    t.add({"blade-force capacity N_fail [N]", num(r.parameters.blade_capacity, 8), ""});
    t.add({"energy balance residual", num(v.energy_residual, 3), fmt::format("<= {:.0e}", kVerificationTolerance)});
    t.add({"stick/slip events", std::to_string(r.events.size()), ""});
    std::cout << t.str();
    for (std::size_t k = 0; k < r.events.size() && k < 6; ++k)
      std::cout << fmt::format("  t = {:.6f} s: {} drive {} -> {}: {}\n", r.events[k].t, r.events[k].drive ? "right" : "left",
                               regime_name(r.events[k].from), regime_name(r.events[k].to), r.events[k].reason);
    if (r.events.size() > 6) std::cout << fmt::format("  ... {} more events\n", r.events.size() - 6);
    const MotionReport m = motion_report(r, rf.input.motors);
    std::string motion = fmt::format("{:.4g} m/s at the end, {:.4g} m covered", m.final_speed, m.distance);
    if (m.commanded_speed)
      motion = m.reached ? fmt::format("reached {:.4g} m/s at t = {:.4g} s; ", *m.commanded_speed, *m.time_to_speed) + motion
                         : fmt::format("did NOT reach the commanded {:.4g} m/s; ", *m.commanded_speed) + motion;
    if (m.torque_limit)
      motion += fmt::format("; motor at its {:.4g} N m limit {:.0f} % of the time", *m.torque_limit, 100 * m.torque_limited_fraction);
    std::cout << "motion: " << motion << "\n";
    std::cout << (v.passed ? "model verified: PASSED\n" : "model verified: NOT PASSED:\n");
    for (const auto& why : v.reasons) std::cout << "  - " << why << "\n";
  }
  return v.passed ? kExitOk : kExitNotConverged;
}

}  // namespace screwprop::cli
