"""The ``railvib`` command line.

For now ``railvib run`` describes the built-in default ground (paper Table 2): its layers,
wave speeds, surface compliance and the dispersion curves of its Rayleigh-type modes. The full train prediction replaces it as the later
parts of the model land.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from . import presets
from .dispersion import dispersion_curves


def _describe_ground(name: str) -> str:
    ground = presets.ground(name)
    lines = [f"ground preset {name!r}"]
    lines.append(f"{'':10s}{'h [m]':>8s}{'E [MPa]':>10s}{'nu':>7s}{'rho':>8s}{'eta':>6s}"
                 f"{'c_P':>9s}{'c_S':>8s}{'c_R':>8s}  [m/s]")
    rows = [(f"layer {i}", layer.thickness, layer) for i, layer in enumerate(ground.layers, start=1)]
    if ground.halfspace is not None:
        rows.append(("halfspace", float("inf"), ground.halfspace))
    for label, thickness, m in rows:
        lines.append(f"{label:10s}{thickness:8.2f}{m.young_modulus / 1e6:10.1f}{m.poisson_ratio:7.3f}"
                     f"{m.density:8.0f}{m.loss_factor:6.2f}{m.p_wave_speed:9.1f}{m.s_wave_speed:8.1f}"
                     f"{m.rayleigh_wave_speed:8.1f}")
    kappa = np.array([0.1, 0.3, 1.0, 3.0, 10.0])
    frequency = np.array([1.0, 5.0, 10.0, 16.0, 25.0, 50.0, 100.0])
    G = ground.surface_compliance(kappa[None, :], frequency[:, None])
    lines.append("")
    lines.append("surface compliance |G(kappa, f)| [m^3/N] (vertical point load, wavenumber domain)")
    lines.append(f"{'f [Hz]':>8s}" + "".join(f"{'k=' + format(k, 'g'):>12s}" for k in kappa))
    for f, row in zip(frequency, np.abs(G)):
        lines.append(f"{f:8.1f}" + "".join(f"{v:12.4e}" for v in row))
    lines.append("")
    lines.extend(_dispersion_table(ground))
    return "\n".join(lines)


def _dispersion_table(ground, n_modes: int = 3) -> list:
    """Phase velocities of the Rayleigh-type modes of the undamped ground, and their cut-ons."""
    frequency = np.array([2.0, 5.0, 10.0, 13.0, 16.0, 20.0, 30.0, 50.0, 100.0])
    curves = dispersion_curves(ground, frequency, n_modes)
    lines = ["dispersion curves of the undamped ground: phase velocity [m/s] of the Rayleigh-type modes"
             " ('-': not present)"]
    lines.append(f"{'f [Hz]':>8s}" + "".join(f"{'mode ' + str(n):>10s}" for n in range(n_modes))
                 + f"{'modes':>8s}")
    for f, row, count in zip(frequency, curves.phase_velocity, curves.mode_count):
        lines.append(f"{f:8.1f}" + "".join(f"{'-':>10s}" if np.isnan(c) else f"{c:10.2f}" for c in row)
                     + f"{count:8d}")
    lines.append(f"{'cut-on':>8s}" + "".join(f"{'> 100 Hz':>10s}" if np.isnan(fc) else f"{fc:10.2f}"
                                             for fc in curves.cut_on_frequency) + "  [Hz]")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="railvib", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the built-in default case")
    run.add_argument("--ground", default="sheng2004", help="ground preset (default: sheng2004)")
    args = parser.parse_args(argv)
    try:
        if args.command == "run":
            print(_describe_ground(args.ground))
        return 0
    except ValueError as error:
        print(f"railvib: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
