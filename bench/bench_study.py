"""Studies on Dask: scaling, per-case overhead, and the Monte Carlo's time split.

Prints, in one run and side by side (with the machine's load from ``uptime``, since the
figures are wall-clock times on a shared machine):

1. A 20-case sweep (five speeds x four track options, one ground) on a LocalCluster of one
   and of two single-threaded worker processes: wall time and speed-up. Each run starts from
   an empty k_G cache of its own, so both build the ground's table.
2. The per-case overhead of the distributed path: the same 20 cases with the table already
   on disk, as ``predict`` in a loop in this process against the two-worker study; the
   overhead per case is (study wall time x workers - the cases' own compute time) / cases.
3. A soil Monte Carlo of the default case (every sample a new ground, so a new k_G table):
   each sample's case timed cold (table built) and again warm (table in memory); the
   difference is the table build. Then the same samples as a study on one and on two
   workers. From these, what 1000 samples would cost on this machine.
4. The sweep's first case (the one that builds the table) on a cold table, in a fresh process
   each, on one and on two threads: whole case and rail receptances (the moving loads, whose
   threads build the table's blocks together), and, with ``--reference PYTHON`` (another
   build's interpreter, e.g. the main checkout's), the same runs of that build interleaved
   with these and whether the levels are identical.

``python bench/bench_study.py [--quick] [--first-case-only] [--reference PYTHON] [--rounds N]
[--idle-wait SECONDS]`` (``--quick``: coarser settings, 6 Monte Carlo samples;
``--first-case-only``: section 4 alone; ``--rounds``: runs of each in section 4, interleaved,
the fastest shown, default 2; ``--idle-wait``: before each round of section 4, wait up to that
long for two spinning processes to get 1.8 cores, the probe printed either way).
"""

from __future__ import annotations

import argparse
import copy
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from railvib.study import parse_study, run_study
from railvib.study.cases import compute_case


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return f"load average {os.getloadavg()}"


def _sweep(settings: dict) -> dict:
    return {"title": "bench sweep", "settings": settings,
            "scenario": {"receivers": {"distances": [10.0, 20.0]}, "outputs": {"bands": [4.0, 63.0]}},
            "axes": {"speeds": [20.0, 25.0, 30.0, 35.0, 40.0],
                     "tracks": ["sheng2004_heavier", "sheng2004_lighter", "sheng2004_slab",
                                {"name": "soft pads", "preset": "sheng2004_heavier", "pad_stiffness": 1e8}]}}


def _timed_study(document: dict, workers: int, cache: str) -> tuple:
    os.environ["RAILVIB_CACHE_DIR"] = cache     # the workers inherit it
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        result = run_study(parse_study(copy.deepcopy(document)), folder=out, workers=workers, write=False,
                           progress=False)
        return time.perf_counter() - start, result


# Section 4's child: the first case of the sweep (as compute_case does it, with the
# prediction's timing), on a cold table (a fresh cache folder), its levels saved to argv[3].
_FIRST_CASE = r'''
import json, os, sys, time
import numpy as np
from railvib.study import parse_study
from railvib.study.cases import LEVELS
from railvib.scenario import parse_scenario
from railvib.third_octave_bands import ThirdOctaveBands
from railvib.vehicle.train_model import TrainModel
from railvib.ground import table_cache
inputs = parse_study(json.loads(sys.argv[1])).cases[0].inputs
threads = int(sys.argv[2])
start, cpu, nodes = time.perf_counter(), time.process_time(), table_cache.nodes_built()
scenario = parse_scenario(inputs["scenario"], source="<study case>")
model = TrainModel(scenario.build_train(), scenario.build_track_ground())
speed = float(scenario.speeds[0])
prediction, timing = model.predict(
    speed=speed, distances=list(scenario.distances), roughness=scenario.build_roughness(),
    bands=ThirdOctaveBands(*scenario.outputs.bands), reference_velocity=scenario.outputs.reference_velocity,
    passby_time=scenario.passby_time(speed), threads=threads, return_timing=True, **inputs["settings"])
seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
np.savez(sys.argv[3], **{name: np.asarray(getattr(prediction, name), dtype=float) for name in LEVELS})
print(json.dumps({"seconds": seconds, "cpu_seconds": cpu, "rail_receptances": timing["rail_receptances"],
                  "table_nodes": table_cache.nodes_built() - nodes}))
'''


def _first_case(python: str, document: dict, threads: int, root: str, tag: str) -> tuple:
    """Section 4: one cold run of the first case in a fresh process of `python`."""
    import json
    cache = tempfile.mkdtemp(prefix="cache-", dir=root)
    levels = os.path.join(root, f"levels-{tag}.npz")
    done = subprocess.run([python, "-c", _FIRST_CASE, json.dumps(document), str(threads), levels],
                          capture_output=True, text=True, check=True, env={**os.environ, "RAILVIB_CACHE_DIR": cache})
    with np.load(levels) as data:
        return json.loads(done.stdout.strip().splitlines()[-1]), {name: data[name] for name in data.files}


def _cores_free(seconds: float = 0.5) -> float:
    """How many cores two spinning processes get now (2 on an idle 2-core machine)."""
    import resource
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    spin = f"import time\nend = time.perf_counter() + {seconds}\nwhile time.perf_counter() < end: pass"
    start = time.perf_counter()
    for p in [subprocess.Popen([sys.executable, "-c", spin]) for _ in range(2)]:
        p.wait()
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime) / wall


def _wait_for_idle(limit: float) -> float:
    """Probes the free cores until two spinning processes get 1.8 of them or `limit` seconds
    have passed; returns the last probe."""
    end = time.perf_counter() + limit
    while True:
        free = _cores_free()
        if free >= 1.8 or time.perf_counter() >= end:
            return free
        time.sleep(2.0)


def _first_case_section(document: dict, reference: str, rounds: int, root: str, idle_wait: float = 0.0) -> None:
    builds = [("this build", sys.executable)] + ([("reference", reference)] if reference else [])
    print(f"\n4. the sweep's first case on a cold table, a fresh process each, {rounds} interleaved round(s), "
          f"the fastest shown")
    print(f"   at start: {_uptime()}")
    best, levels, free = {}, {}, []
    for r in range(rounds):
        free.append(_wait_for_idle(idle_wait))
        for threads in (1, 2):
            for label, python in builds:
                figures, levels[label, threads] = _first_case(python, document, threads, root, f"{r}-{threads}-{len(label)}")
                key = (label, threads)
                if key not in best or figures["seconds"] < best[key]["seconds"]:
                    best[key] = figures
    print(f"   cores two spinning processes got before each round (2 on an idle 2-core machine): "
          f"{', '.join(f'{x:.2f}' for x in free)}")
    print(f"   {'build':>12s}{'threads':>8s}{'case [s]':>10s}{'CPU [s]':>9s}{'rail receptances [s]':>22s}"
          f"{'k_G nodes':>11s}")
    for label, _ in builds:
        for threads in (1, 2):
            f = best[label, threads]
            print(f"   {label:>12s}{threads:8d}{f['seconds']:10.2f}{f['cpu_seconds']:9.2f}{f['rail_receptances']:22.3f}"
                  f"{f['table_nodes']:11.0f}")
        one, two = best[label, 1], best[label, 2]
        print(f"   {label:>12s}  1 -> 2 threads: case {one['seconds'] / two['seconds']:.2f}x, "
              f"rail receptances {one['rail_receptances'] / two['rail_receptances']:.2f}x")
    if reference:
        for threads in (1, 2):
            ours, theirs = best["this build", threads], best["reference", threads]
            same = all(np.array_equal(levels["this build", threads][n], levels["reference", threads][n])
                       for n in levels["this build", threads])
            print(f"   threads={threads}: this build / reference: case {ours['seconds'] / theirs['seconds']:.2f}, "
                  f"rail receptances {ours['rail_receptances'] / theirs['rail_receptances']:.2f}; levels identical: {same}")
    same = all(np.array_equal(levels["this build", 1][n], levels["this build", 2][n]) for n in levels["this build", 1])
    print(f"   this build, levels on 1 and 2 threads identical: {same}")
    print(f"   at the end: {_uptime()}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--first-case-only", action="store_true")
    parser.add_argument("--reference", default="", help="another build's Python for section 4")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--idle-wait", type=float, default=0.0,
                        help="section 4: wait up to this many seconds before each round for 1.8 free cores")
    args = parser.parse_args()
    settings = ({"quadrature_points": 16, "frequencies_per_band": 2, "force_points_per_decade": 20} if args.quick
                else {})
    samples = 6 if args.quick else 10
    root = tempfile.mkdtemp(prefix="railvib-bench-study-")
    if args.first_case_only:
        print(f"railvib study bench, section 4 ({'quick' if args.quick else 'default'} settings {settings or 'of predict'})")
        print(f"cores: {len(os.sched_getaffinity(0))}")
        _first_case_section(_sweep(settings), args.reference, args.rounds, root, args.idle_wait)
        return
    print(f"railvib study bench ({'quick' if args.quick else 'default'} settings {settings or 'of predict'})")
    print(f"cores: {len(os.sched_getaffinity(0))}; at start: {_uptime()}")

    # 1. scaling: one worker against two, each from an empty cache
    sweep = _sweep(settings)
    one, result_one = _timed_study(sweep, 1, os.path.join(root, "cache-1"))
    two, result_two = _timed_study(sweep, 2, os.path.join(root, "cache-2"))
    same = all(np.array_equal(result_one.dataset[n].values, result_two.dataset[n].values)
               for n in ("level_total", "level_dynamic", "exposure_total"))
    cases = result_two.stats["computed"]
    print(f"\n1. {cases}-case sweep (5 speeds x 4 tracks, one ground, receivers 10 and 20 m, bands 4-63 Hz)")
    print(f"   {'workers':>8s}{'wall [s]':>10s}{'sum of case times [s]':>24s}{'CPU [s]':>10s}{'k_G nodes built':>18s}")
    for workers, wall, result in ((1, one, result_one), (2, two, result_two)):
        records = result.stats["records"]
        print(f"   {workers:8d}{wall:10.1f}{result.stats['seconds']:24.1f}"
              f"{sum(r['cpu_seconds'] for r in records):10.1f}{sum(r['table_nodes'] for r in records):18.0f}")
    leader = min(result_two.stats["records"], key=lambda r: r["began"])
    print(f"   the table's first case (the others wait for it): {leader['seconds']:.1f} s on 2 workers' threads, "
          f"{min(result_one.stats['records'], key=lambda r: r['began'])['seconds']:.1f} s on one")
    print(f"   speed-up 2 workers / 1 worker: {one / two:.2f}x   (results identical: {same})")
    workers_of_two = {}
    for record in sorted(result_two.stats["records"], key=lambda r: r["began"]):
        workers_of_two.setdefault(record["pid"], []).append(record)
    for k, records in enumerate(workers_of_two.values(), start=1):
        print(f"   2 workers, worker {k}{' (the first case)' if k == 1 else ''}: {len(records)} cases, "
              f"{sum(r['seconds'] for r in records):.1f} s case time, {sum(r['cpu_seconds'] for r in records):.1f} s CPU, "
              f"{sum(r['table_nodes'] for r in records):.0f} k_G nodes built")
    print(f"   at this point: {_uptime()}")

    # 2. per-case overhead: the table on disk (cache-2 is warm), loop vs two-worker study
    os.environ["RAILVIB_CACHE_DIR"] = os.path.join(root, "cache-2")
    study = parse_study(copy.deepcopy(sweep))
    for case in study.cases[:1]:            # this process's table in memory, as the loop has it after case 1
        compute_case(case.inputs)
    start = time.perf_counter()
    loop_seconds = [compute_case(case.inputs)["seconds"] for case in study.cases]
    loop = time.perf_counter() - start
    warm_two, warm = _timed_study(sweep, 2, os.path.join(root, "cache-2"))
    overhead = (warm_two * 2 - warm.stats["seconds"]) / cases
    print(f"\n2. the same {cases} cases with the k_G table already built (on disk)")
    print(f"   predict in a loop (this process):  {loop:6.1f} s  ({loop / cases:.2f} s per case)")
    print(f"   study on 2 workers (incl. cluster start and stop): {warm_two:6.1f} s;"
          f" cases' own time {warm.stats['seconds']:.1f} s")
    print(f"   overhead per case of the distributed path: {overhead:.2f} s"
          f" (cluster start/stop, tasks, transfers, table loads per worker, the store)")
    print(f"   at this point: {_uptime()}")

    # 3. soil Monte Carlo of the default case: cold (new table) and warm, per sample
    os.environ["RAILVIB_CACHE_DIR"] = os.path.join(root, "cache-mc")
    mc_document = {"title": "bench Monte Carlo", "settings": settings,
                   "monte_carlo": {"samples": samples, "seed": 1, "correlation": 0.5,
                                   "layers": [{"s_wave_speed": 0.2, "thickness": 0.15}],
                                   "halfspace": {"s_wave_speed": 0.1}}}
    mc = parse_study(copy.deepcopy(mc_document))
    cold, warm_times = [], []
    for case in mc.cases:
        cold.append(compute_case(case.inputs)["seconds"])
        warm_times.append(compute_case(case.inputs)["seconds"])
    cold, warm_times = np.array(cold), np.array(warm_times)
    table = cold - warm_times
    print(f"\n3. soil Monte Carlo of the default case (Mk 3, 25 m/s, receivers 5, 10, 20 m, bands 1-80 Hz), "
          f"{samples} samples, one process")
    print(f"   per sample: {cold.mean():.1f} s (min {cold.min():.1f}, max {cold.max():.1f}) = k_G table build "
          f"{table.mean():.1f} s ({100 * table.sum() / cold.sum():.0f}%) + prediction {warm_times.mean():.1f} s "
          f"({100 * warm_times.sum() / cold.sum():.0f}%)")
    # the same samples as a study on one and on two workers (no leader: every sample its own ground)
    mc_walls = {workers: _timed_study(mc_document, workers, os.path.join(root, f"cache-mc-{workers}"))[0]
                for workers in (1, 2)}
    efficiency = min(1.0, mc_walls[1] / mc_walls[2] / 2.0)
    print(f"   as a study: {mc_walls[1]:.1f} s on 1 worker, {mc_walls[2]:.1f} s on 2 "
          f"({mc_walls[1] / mc_walls[2]:.2f}x, each run with its own empty cache)")
    per_sample = cold.mean()
    for workers in (1, 2):
        total = 1000 * per_sample / (workers * (efficiency if workers > 1 else 1.0))
        print(f"   1000 samples on {workers} worker(s): ~{total / 3600:.1f} h "
              f"(1000 x {per_sample:.1f} s{'' if workers == 1 else f' / 2 / {efficiency:.2f} (the scaling above)'})")
    print(f"   (extrapolated linearly: each sample is an independent new ground, so its time does not depend on "
          f"the study's size; at this machine's load, see uptime)")

    _first_case_section(sweep, args.reference, args.rounds, root, args.idle_wait)
    print(f"\nat the end: {_uptime()}")


if __name__ == "__main__":
    sys.exit(main())
