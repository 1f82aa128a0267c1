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

``python bench/bench_study.py [--quick]`` (``--quick``: coarser settings, 6 Monte Carlo samples).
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    settings = ({"quadrature_points": 16, "frequencies_per_band": 2, "force_points_per_decade": 20} if args.quick
                else {})
    samples = 6 if args.quick else 10
    root = tempfile.mkdtemp(prefix="railvib-bench-study-")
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
    groups = {}
    for record in result_two.stats["records"]:
        groups.setdefault(record["group"], set()).add(record["pid"])
    print(f"   cases per worker (2 workers): {sorted(np.unique([r['pid'] for r in result_two.stats['records']], return_counts=True)[1].tolist())}")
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
    print(f"\nat the end: {_uptime()}")


if __name__ == "__main__":
    sys.exit(main())
