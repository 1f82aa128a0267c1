"""Ctrl-C and progress: every long computation stops on SIGINT, and shows its progress on a
terminal only (railvib.progress; the engine's hook: cpp/include/railvib/interrupt.hpp,
bindings/interruptible.hpp).

The SIGINT tests start a computation that takes well over 5 s (a fresh k_G table, the disk
cache off), interrupt it 3 s after it has begun computing - by then it is inside the engine,
building table blocks on every core - and require it to end within STOP_BOUND. That bound is a correctness bound,
not a timing assertion: the engine checks for the interrupt at least every ~50 ms of work
(one table block per thread, one refinement of a wavenumber rule), so a working hook ends
the process in well under a second plus the interpreter's exit; a broken one (the signal
seen only when the engine returns) runs on for the rest of the computation, tens of seconds
to minutes, and the generous bound leaves room for a loaded test machine.
"""

from __future__ import annotations

import fcntl
import os
import pty
import select
import signal
import struct
import subprocess
import sys
import termios
import textwrap
import time

import numpy as np
import pytest

import railvib as rv
from quick_scenarios import DAMPED_GROUND
from railvib import progress

#: How long an interrupted run may take to end [s] (the module docstring says why).
STOP_BOUND = 10.0
#: When the interrupt is sent [s] after the computation began: the engine is busy by then.
SEND_AFTER = 3.0

#: Predictions that outlast SEND_AFTER several times over on an idle machine: a fresh k_G table
#: (the cache is off), the bands to 250 Hz and three speeds (one speed to 250 Hz takes ~7 s on
#: an idle machine; one to 80 Hz, since the engine's speed-ups, could end in under 3 s).
PREDICT = textwrap.dedent("""
    import sys, railvib as rv
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    print("started", flush=True)
    try:
        for speed in (40.0, 60.0, 80.0):
            model.predict(speed=speed, distances=[5.0, 10.0, 20.0], roughness=rv.roughness.preset("combined_default"),
                          bands=(1, 250))
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(7)
    print("finished", flush=True)
""")


def _environment(**extra):
    env = dict(os.environ, RAILVIB_CACHE_DIR="off", **extra)
    env.pop("RAILVIB_PROGRESS", None)
    return env


def _interrupt(command, started, **popen):
    """Start ``command``, wait until ``started(process)`` says the computation has begun (the
    imports done: on a loaded machine they alone can take seconds), then SEND_AFTER s more,
    and send SIGINT; (returncode, stdout, stderr, seconds from the signal to the end)."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)
    try:
        started(process)
        time.sleep(SEND_AFTER)
        assert process.poll() is None, "the computation ended before it could be interrupted"
        process.send_signal(signal.SIGINT)
        sent = time.monotonic()
        out, err = process.communicate(timeout=STOP_BOUND + 60.0)
        return process.returncode, out, err, time.monotonic() - sent
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()


def _printed_started(process):
    line = process.stdout.readline()
    assert line.strip() == "started", line


def _wrote_scenario(folder):
    """``railvib run`` opens its staging folder (".NAME.partial-*" beside the output folder, moved
    into place only when the run is complete) before it computes."""
    def started(process):
        deadline = time.monotonic() + 120.0
        while not any(folder.parent.glob(f".{folder.name}.partial-*")):
            assert process.poll() is None and time.monotonic() < deadline, "railvib run did not start"
            time.sleep(0.05)
    return started


def test_predict_raises_keyboard_interrupt_promptly(tmp_path):
    code, out, err, seconds = _interrupt([sys.executable, "-c", PREDICT], _printed_started, cwd=tmp_path,
                                         env=_environment())
    assert "finished" not in out, (out, err)
    assert code == 7 and "KeyboardInterrupt" in out, (code, out, err)
    assert seconds < STOP_BOUND, f"{seconds:.1f} s from SIGINT to the end"


#: A ``railvib run`` that outlasts SEND_AFTER many times over (19 s on an idle machine, where the
#: default case alone, ~3 s after its staging folder appears, could end before the signal).
LONG_RUN = """speeds = [40.0, 60.0, 80.0]
[outputs]
bands = [1.0, 250.0]
"""


def test_command_line_exits_130_without_traceback(tmp_path):
    (tmp_path / "long.toml").write_text(LONG_RUN, encoding="utf-8")
    code, out, err, seconds = _interrupt([sys.executable, "-m", "railvib", "run", "long.toml", "--out", "out"],
                                         _wrote_scenario(tmp_path / "out"), cwd=tmp_path, env=_environment())
    assert code == 130, (code, out, err)
    assert err.strip().splitlines()[-1] == "railvib: interrupted", err
    assert "Traceback" not in err
    # nothing half-written: no output folder, no staging folder left behind
    assert not (tmp_path / "out").exists() and not any(tmp_path.glob(".out.partial-*"))
    assert seconds < STOP_BOUND, f"{seconds:.1f} s from SIGINT to the end"


def test_engine_stop_flag_raises_keyboard_interrupt():
    """The flag the prediction sets for its worker threads stops a call on any thread."""
    ground = rv.presets.ground("sheng2004")
    rv._core.set_stop_all(True)
    try:
        with pytest.raises(KeyboardInterrupt):
            rv.strip_load_response(ground, np.linspace(0.1, 1.0, 50), [0.0], 10.0, half_width=1.35)
    finally:
        rv._core.set_stop_all(False)
    assert np.all(np.isfinite(rv.strip_load_response(ground, [0.5], [0.0], 10.0, half_width=1.35)))


# -- progress ------------------------------------------------------------------------------

QUICK = """speeds = [25.0, 30.0]
""" + DAMPED_GROUND + """[receivers]
distances = [10.0]
[outputs]
bands = [1.0, 2.0]
"""


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """One k_G cache for the progress runs: the table is built once."""
    return str(tmp_path_factory.mktemp("cache"))


def _run_quick(tmp_path, terminal: bool, cache: str):
    """``railvib run`` of a quick scenario; stderr as text, through a pseudo-terminal or a pipe."""
    scenario = tmp_path / "quick.toml"
    scenario.write_text(QUICK, encoding="utf-8")
    command = [sys.executable, "-m", "railvib", "run", str(scenario), "--out", str(tmp_path / "out")]
    environment = dict(_environment(), RAILVIB_CACHE_DIR=cache)
    if not terminal:
        result = subprocess.run(command, capture_output=True, text=True, env=environment, cwd=tmp_path, timeout=300)
        return result.returncode, result.stderr
    controller, terminal_end = pty.openpty()
    # a terminal of 100 x 30 characters: a fresh pseudo-terminal is 0 x 0, where tqdm draws
    # bars of no width
    fcntl.ioctl(terminal_end, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=terminal_end, stdin=subprocess.DEVNULL,
                               env=environment, cwd=tmp_path)
    os.close(terminal_end)
    chunks = []
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        ready, _, _ = select.select([controller], [], [], 0.5)
        if ready:
            try:
                data = os.read(controller, 65536)
            except OSError:  # the child closed the terminal
                break
            if not data:
                break
            chunks.append(data)
        elif process.poll() is not None:
            break
    process.wait(timeout=60)
    os.close(controller)
    return process.returncode, b"".join(chunks).decode("utf-8", "replace")


def test_progress_shown_on_a_terminal(tmp_path, cache):
    code, err = _run_quick(tmp_path, terminal=True, cache=cache)
    assert code == 0, err
    for label in ("speeds", "rail receptances", "observation frequencies"):
        assert label in err, err


def test_progress_plain_line_without_tqdm(tmp_path, monkeypatch):
    """Without tqdm the status line is rewritten in place with carriage returns."""
    stream = _Terminal()
    monkeypatch.setattr(sys, "stderr", stream)
    monkeypatch.setitem(sys.modules, "tqdm", None)  # import tqdm then fails
    monkeypatch.setattr(progress, "_DISPLAY", None)
    monkeypatch.delenv("RAILVIB_PROGRESS", raising=False)
    with progress.task("speeds", total=2) as outer:
        with progress.task("observation frequencies", total=3, unit="frequencies") as inner:
            inner.advance(3)
        outer.advance()
    text = stream.getvalue()
    assert "\r" in text and "railvib: speeds 0/2 | observation frequencies 0/3 frequencies" in text
    assert text.endswith("\r\x1b[K")  # the line cleared at the end


def test_no_progress_without_a_terminal(tmp_path, cache):
    code, err = _run_quick(tmp_path, terminal=False, cache=cache)
    assert code == 0, err
    for label in ("rail receptances", "observation frequencies", "\r"):
        assert label not in err, err


class _Terminal:
    """A stand-in stderr that says it is a terminal."""

    def __init__(self):
        self.parts = []

    def isatty(self):
        return True

    def write(self, text):
        self.parts.append(text)

    def flush(self):
        pass

    def getvalue(self):
        return "".join(self.parts)
