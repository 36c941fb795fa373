#!/usr/bin/python3
"""Run the DEM campaign: every bed, virtual bevameter test and screw run of a campaign file, two at a time,
resumable, with progress; then reduce the runs to tables, fit the substrates and write results/dem/REPORT.md.

    /usr/bin/python3 scripts/dem/run_campaign.py                      # the whole campaign (hours)
    /usr/bin/python3 scripts/dem/run_campaign.py --list               # the plan, with what is finished
    /usr/bin/python3 scripts/dem/run_campaign.py --only 'plate-*'     # a subset (their beds run first)
    /usr/bin/python3 scripts/dem/run_campaign.py --task 7             # one run of the plan (a Slurm array task)

A finished run is never run again while its deck, meshes and engine are unchanged; a killed run restarts
from its bed. Exit status: 0 done, 1 a run failed (the others go on), 2 a bad campaign file, 130 stopped.
docs/dem.md explains the rig."""
from __future__ import annotations

import argparse
import fnmatch
import json
import signal
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path

import campaign as campaign_file
import engine

ROOT = Path(__file__).resolve().parents[2]


def _arguments(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("campaign", nargs="?", default=str(ROOT / "problems/dem/campaign.yaml"))
    p.add_argument("--results", default=str(ROOT / "results/dem"), help="where finished runs go (committed)")
    p.add_argument("--work", default=str(ROOT / ".dem-work"), help="scratch: restart files, dumps, logs")
    p.add_argument("-j", "--jobs", type=int, help="runs side by side (default: the file's engine.parallel_runs)")
    p.add_argument("--only", action="append", help="run ids matching this glob (and the beds they need)")
    p.add_argument("--first", action="append", help="run ids matching this glob go first (after their beds)")
    p.add_argument("--list", action="store_true", help="print the plan and what is finished, run nothing")
    p.add_argument("--task", type=int, help="run number TASK (0-based) of the plan, or of --stage's runs")
    p.add_argument("--stage", choices=["beds", "tests"],
                   help="with --task or --count: number only the beds, or only the runs that are not beds "
                        "(a Slurm array per stage: scripts/slurm/dem-array.sbatch)")
    p.add_argument("--count", action="store_true", help="print how many runs --stage (or the plan) has")
    p.add_argument("--no-report", action="store_true", help="do not reduce the runs and write the report")
    p.add_argument("--screwprop", default=str(ROOT / "build/release/bin/screwprop"),
                   help="the screwprop executable whose fit-substrate fits the virtual bevameter")
    return p.parse_args(argv)


def _estimate_cost(camp, run, paths, rate: float) -> float:
    """CPU seconds a run should take: grains x steps over the measured particle-steps per CPU second."""
    try:
        _, _, info = engine.prepare(camp, run, paths)
        steps = info.get("steps", 0)
    except (FileNotFoundError, KeyError):
        steps = 0
    size = None
    if run.kind == "bed":
        size = run.spec["size"]
    else:
        bed = camp.run(run.needs[0])
        size = bed.spec["size"]
        if engine.is_finished(paths, bed):
            with open(paths.out(bed.id) / "meta.json") as f:
                grains = json.load(f)["grains"]
            return grains * max(steps, 1) / rate
    m = run.spec["material"]
    grains = 0.6 * size["length"] * size["width"] * size["depth"] / (3.14159 / 6 * m.d_mean ** 3)
    if not steps:
        steps = 40000
    return grains * steps / rate


def _selected(camp, patterns):
    if not patterns:
        return list(camp.runs)
    chosen = {r.id for r in camp.runs if any(fnmatch.fnmatch(r.id, p) for p in patterns)}
    for r in camp.runs:
        if r.id in chosen:
            chosen.update(r.needs)
    return [r for r in camp.runs if r.id in chosen]


def main(argv=None) -> int:
    args = _arguments(argv)
    try:
        camp = campaign_file.load(args.campaign)
    except campaign_file.CampaignError as e:
        print(f"run_campaign: {e}", file=sys.stderr)
        return 2
    version = engine.engine_version(camp.raw["engine"]["executable"])
    paths = engine.Paths(Path(args.results), Path(args.work))
    runs = _selected(camp, args.only)
    staged = [r for r in camp.runs if args.stage is None or (r.kind == "bed") == (args.stage == "beds")]
    if args.count:
        print(len(staged))
        return 0
    if args.task is not None:
        if not 0 <= args.task < len(staged):
            print(f"run_campaign: --task {args.task}: there are runs 0 to {len(staged) - 1}", file=sys.stderr)
            return 2
        runs = [staged[args.task]]

    def finished(run) -> bool:
        if not engine.is_finished(paths, run):
            return False
        if run.kind != "bed" and not engine.is_finished(paths, camp.run(run.needs[0])):
            return False
        deck, files, _ = engine.prepare(camp, run, paths)
        return engine.is_finished(paths, run, engine.input_hash(deck, files, version))

    done = {r.id for r in camp.runs if finished(r)}
    if args.list:
        for k, r in enumerate(camp.runs):
            flag = "done" if r.id in done else "todo"
            print(f"{k:3d} {flag} {r.kind:9s} {r.group:11s} {'held-out ' if r.held_out else ''}{r.id}")
        print(f"{len(done)} of {len(camp.runs)} runs finished ({camp.path}, sha256 {camp.sha256[:16]})")
        return 0

    todo = [r for r in runs if r.id not in done]
    # A bed whose restart file is gone (a new machine) is poured again when an unfinished run needs it.
    needed_beds = {n for r in todo for n in r.needs}
    for bid in needed_beds:
        if bid in done and not engine.bed_restart_ready(paths, bid):
            done.discard(bid)
            todo.insert(0, camp.run(bid))
    todo = list({r.id: r for r in todo}.values())
    jobs = args.jobs or int(camp.raw["engine"]["parallel_runs"])
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    rate, work_done, cpu_done = 2.0e6, 0.0, 0.0
    failures: list[str] = []
    started = time.time()
    total = len(todo)
    print(f"run_campaign: {total} runs to do of {len(camp.runs)} ({len(done)} finished), {jobs} at a time, "
          f"LIGGGHTS {version}", flush=True)
    finished_count = 0
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        running = {}
        # the main runs first (their beds before them: they unblock the rest), then the seed and convergence
        # groups; within each, the plan's order
        first = lambda r: any(fnmatch.fnmatch(r.id, pat) for pat in (args.first or []))
        wanted_beds = {n for r in todo if first(r) for n in r.needs}
        pending = sorted(todo, key=lambda r: (not (first(r) or r.id in wanted_beds), r.group != "main",
                                              r.kind != "bed"))
        while pending or running:
            if stop.is_set():
                break
            for r in list(pending):
                if len(running) >= jobs:
                    break
                if all(n in done for n in r.needs) and all(engine.bed_restart_ready(paths, n) for n in r.needs
                                                           if camp.run(n).kind == "bed"):
                    pending.remove(r)
                    if finished(r) and (r.kind != "bed" or engine.bed_restart_ready(paths, r.id)):
                        # another runner (a Slurm task, a second command) finished it meanwhile
                        done.add(r.id)
                        continue
                    running[pool.submit(engine.execute, camp, r, paths, version, stop)] = r
            if not running:
                blocked = ", ".join(r.id for r in pending[:3])
                print(f"run_campaign: nothing can start: {blocked} need runs that failed", file=sys.stderr)
                break
            finished_now, _ = wait(list(running), timeout=1.0, return_when=FIRST_COMPLETED)
            for fut in finished_now:
                r = running.pop(fut)
                try:
                    meta = fut.result()
                except KeyboardInterrupt:
                    continue
                except Exception as e:                     # a failed run is reported; the others go on
                    failures.append(f"{r.id}: {e}")
                    print(f"run_campaign: FAILED {e}", file=sys.stderr, flush=True)
                    continue
                done.add(r.id)
                finished_count += 1
                if meta.get("grains", 0) >= 10000 and meta.get("cpu_seconds"):
                    work_done += meta["grains"] * meta["steps_run"]
                    cpu_done += meta["cpu_seconds"]
                    rate = work_done / cpu_done      # particle-steps per CPU second of the large runs so far
                left = sum(_estimate_cost(camp, p, paths, rate) for p in pending) / jobs
                left += sum(_estimate_cost(camp, p, paths, rate) for p in running.values()) / jobs / 2
                elapsed = time.time() - started
                print(f"[{finished_count}/{total}] {r.id}: {meta['wall_seconds']:.0f} s, {meta['grains']} grains, "
                      f"{meta['steps_run']} steps; elapsed {elapsed / 60:.1f} min, about {left / 60:.0f} min left",
                      flush=True)
        if stop.is_set():
            for fut in running:
                fut.cancel()
    if stop.is_set():
        print(f"run_campaign: stopped; {finished_count} runs finished this time. The same command resumes.",
              file=sys.stderr)
        return 130
    if not args.no_report and args.task is None:
        import analyse
        analyse.main([args.campaign, "--results", args.results, "--screwprop", args.screwprop])
    if failures:
        print(f"run_campaign: {len(failures)} runs failed:\n  " + "\n  ".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
