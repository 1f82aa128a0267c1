"""The speed targets, measured side by side: this checkout against another (``--before``).

Usage: python bench/bench_speed.py [--before OTHER_PYTHON] [--rounds 3] [--skip-long]

OTHER_PYTHON is the interpreter of another railvib installation (for example the main
branch's virtual environment, ``<main checkout>/.venv/bin/python``). Every measurement runs
in a fresh process pinned to one core (``os.sched_setaffinity``: the k_G table's node
builder, which starts a thread per core, then shares that one core too), alternately for the
two installations, ``--rounds`` times; the best time of each is reported (the machine is
shared: the best is the least disturbed) with the load average at the start and the end.

The cases (a Mk 3 coach on the heavier track over the Table 2 ground, the combined default
roughness, receivers at 5, 10 and 20 m, bands 1-100 Hz, the default discretisation):

- in memory: 60 m/s, the k_G table in memory (an untimed prediction first), one core;
- new ground: the same on a ground never seen before (a fresh, empty k_G cache folder), one
  core, the whole first prediction;
- train length: 10 and 30 coaches against one, in memory, one core (each train's table
  blocks built by an untimed prediction first);
- G(kappa, omega) on the Table 2 ground: evaluations per second, 200k (kappa, omega) pairs in
  kappa-tables of 1000 points at one frequency (how the strip integrals use it), one core;
- the profile of the in-memory prediction (this checkout): the timing dict of
  ``predict(..., return_timing=True)`` and the cProfile lines that cost most.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

CASE = r'''
import json, os, sys, tempfile, time, warnings
os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
os.environ["OPENBLAS_NUM_THREADS"] = os.environ["OMP_NUM_THREADS"] = "1"  # one BLAS thread: one core
what = sys.argv[1]
cache = tempfile.mkdtemp(prefix="railvib-bench-")
os.environ["RAILVIB_CACHE_DIR"] = cache
import numpy as np
import railvib as rv
warnings.simplefilter("ignore")


def model(coaches=1, ground=None):
    return rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")] * coaches),
                         rv.TrackGround(rv.presets.track("sheng2004_heavier"), ground or rv.presets.ground("sheng2004")))


def predict(m, speed=60.0, **options):
    return m.predict(speed=speed, distances=[5.0, 10.0, 20.0], roughness=rv.roughness.preset("combined_default"),
                     bands=rv.ThirdOctaveBands(1.0, 100.0), threads=1, **options)


def timed(fn):
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


out = {}
if what == "memory":
    m = model()
    predict(m)
    out["seconds"], (p, timing) = timed(lambda: predict(m, return_timing=True))
    out["timing"] = {k: v for k, v in timing.items() if isinstance(v, float)}
elif what == "new_ground":
    # a ground no cache holds: the Table 2 ground with the top layer 1 % stiffer
    ground = rv.LayeredGround([rv.Layer(thickness=2.0, young_modulus=30.3e6, poisson_ratio=0.47, density=1550.0,
                                        loss_factor=0.1)],
                              rv.HalfSpace(young_modulus=360e6, poisson_ratio=0.49, density=2000.0, loss_factor=0.1))
    out["seconds"], _ = timed(lambda: predict(model(1, ground)))
elif what.startswith("coaches"):
    m = model(int(what[7:]))
    predict(m)
    out["seconds"], _ = timed(lambda: predict(m))
elif what == "compliance":
    rng = np.random.default_rng(1)
    n = 200_000
    kappa = 10 ** rng.uniform(-2, 2, n)
    omega = 2 * np.pi * np.repeat(rng.uniform(0.5, 200.0, n // 1000), 1000)
    engine = rv.presets.ground("sheng2004")._engine
    engine.surface_compliance(kappa[:1000], omega[:1000])
    best = min(timed(lambda: engine.surface_compliance(kappa, omega))[0] for _ in range(5))
    out["seconds"] = best
    out["rate"] = n / best
elif what == "profile":
    import cProfile, io, pstats
    m = model()
    predict(m)
    profiler = cProfile.Profile()
    profiler.enable()
    p, timing = predict(m, return_timing=True)
    profiler.disable()
    text = io.StringIO()
    pstats.Stats(profiler, stream=text).sort_stats("tottime").print_stats(12)
    out["timing"] = {k: v for k, v in timing.items() if isinstance(v, float)}
    out["profile"] = text.getvalue()
print("RESULT " + json.dumps(out))
'''


def run(python: str, what: str) -> dict:
    done = subprocess.run([python, "-c", CASE, what], capture_output=True, text=True, check=True)
    line = [x for x in done.stdout.splitlines() if x.startswith("RESULT ")][-1]
    return json.loads(line[7:])


def load() -> str:
    return open("/proc/loadavg").read().split()[0] if os.path.exists("/proc/loadavg") else "?"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--before", help="python of the other installation (measured side by side)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--skip-long", action="store_true", help="leave out the 30-coach train")
    args = parser.parse_args()
    pythons = {"this": sys.executable}
    if args.before:
        pythons = {"before": args.before, "this": sys.executable}
    cases = ["memory", "new_ground", "coaches1", "coaches10"] + ([] if args.skip_long else ["coaches30"]) + ["compliance"]
    print(f"load average (1 min) at start: {load()}")
    best: dict = {}
    for _ in range(args.rounds):
        for case in cases:
            for name, python in pythons.items():
                result = run(python, case)
                key = (name, case)
                if key not in best or result["seconds"] < best[key]["seconds"]:
                    best[key] = result
    print(f"load average (1 min) at end: {load()}\n")
    names = list(pythons)
    header = f"{'case (one core)':38s}" + "".join(f"{n:>12s}" for n in names) + ("   before/this" if len(names) > 1 else "")
    print(header)

    def row(label, values, unit, ratio=None):
        text = f"{label:38s}" + "".join(f"{v:>10.3g} {unit}" for v in values)
        if ratio is not None:
            text += f"   {ratio:6.2f}x"
        print(text)

    for case, label in (("memory", "Mk 3, 60 m/s, table in memory [s]"), ("new_ground", "the same, new ground [s]")):
        values = [best[(n, case)]["seconds"] for n in names]
        row(label, values, "s", values[0] / values[-1] if len(names) > 1 else None)
    for coaches in (1, 10, 30):
        if (names[-1], f"coaches{coaches}") not in best:
            continue
        seconds = [best[(n, f"coaches{coaches}")]["seconds"] for n in names]
        row(f"{coaches} coach{'es' if coaches > 1 else ''} [s]", seconds, "s",
            seconds[0] / seconds[-1] if len(names) > 1 else None)
        if coaches > 1:
            values = [s / best[(n, "coaches1")]["seconds"] for s, n in zip(seconds, names)]
            row(f"{coaches} coaches / 1 coach", values, "x")
    values = [best[(n, "compliance")]["rate"] / 1e6 for n in names]
    row("G(kappa, omega), Table 2 ground [M/s]", values, "M", values[-1] / values[0] if len(names) > 1 else None)
    for n in names:
        timing = best[(n, "memory")]["timing"]
        print(f"\n{n}: in-memory steps [s]: " + ", ".join(f"{k} {v:.3f}" for k, v in timing.items()))
    profile = run(sys.executable, "profile")
    print("\nprofile of the in-memory prediction (this checkout), timing [s]: "
          + ", ".join(f"{k} {v:.3f}" for k, v in profile["timing"].items()))
    print("\n".join(line for line in profile["profile"].splitlines() if line.strip())[:4000])


if __name__ == "__main__":
    main()
