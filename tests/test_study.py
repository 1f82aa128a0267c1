"""Studies on a real Dask cluster (railvib.study): a LocalCluster of two worker processes.

Small cases (bands 4-16 Hz, one receiver, coarse settings, the homogeneous preset ground):
the distributed run equals the serial one bit for bit, an interrupted study resumes with only
the missing cases, a changed study file recomputes exactly the cases whose inputs changed,
and a worker killed mid-study has its cases rerun elsewhere, every case stored once.
"""

from __future__ import annotations

import copy
import os
import signal

import numpy as np
import pytest

pytest.importorskip("dask.distributed")

from dask.distributed import Client, LocalCluster  # noqa: E402

from railvib.study import parse_study, run_study  # noqa: E402
from railvib.study.cases import CaseStore  # noqa: E402

STUDY = {
    "title": "test study",
    "scenario": {"speeds": [20.0], "receivers": {"distances": [10.0]}, "outputs": {"bands": [4.0, 16.0]},
                 "ground": {"preset": "sheng2004_halfspace"}},
    "settings": {"quadrature_points": 8, "frequencies_per_band": 1, "force_points_per_decade": 10},
    "monte_carlo": {"samples": 2, "seed": 3, "halfspace": {"s_wave_speed": 0.1, "loss_factor": 0.2}},
    "mitigation": {"reference": "heavier", "options": [
        {"name": "heavier", "track": "sheng2004_heavier"},
        {"name": "lighter", "track": "sheng2004_lighter"},
        {"name": "slab", "track": "sheng2004_slab"}]},
}
VARIABLES = ("level_total", "level_quasistatic", "level_dynamic", "exposure_total", "overall_total",
             "insertion_loss", "overall_insertion_loss", "passby_time")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """Two single-threaded worker processes with a k_G cache of their own (not the test
    process's), so the distributed run builds its tables independently of the serial one."""
    cache = tmp_path_factory.mktemp("cluster-kG-cache")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      env={"RAILVIB_CACHE_DIR": str(cache)}) as local:
        yield local


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    folder = tmp_path_factory.mktemp("serial")
    return run_study(parse_study(copy.deepcopy(STUDY)), folder=folder, serial=True, write=False)


def _same(a, b) -> None:
    for name in VARIABLES:
        assert np.array_equal(a[name].values, b[name].values), name


def test_distributed_equals_serial_bit_for_bit(cluster, serial, tmp_path):
    result = run_study(parse_study(copy.deepcopy(STUDY)), folder=tmp_path, scheduler=cluster.scheduler_address)
    assert result.stats["computed"] == 6 and result.stats["reused"] == 0
    _same(result.dataset, serial.dataset)
    assert dict(result.dataset.sizes) == {"option": 3, "sample": 2, "speed": 1, "distance": 1, "band": 7,
                                          "material": 1}
    assert not np.isnan(result.dataset["level_total"].values).any()
    # the reference option's insertion loss is zero; the summary has the statistics per band
    assert np.all(result.dataset["insertion_loss"].sel(option="heavier").values == 0.0)
    assert list(result.summary["statistic"].values) == ["mean", "std", "p5", "p50", "p95"]
    names = {p.name for p in result.written}
    assert {"study.nc", "study.zarr", "summary.nc", "summary.csv", "levels.png", "insertion_loss.png"} <= names
    import xarray
    with xarray.open_dataset(tmp_path / "study.nc") as stored:
        _same(stored, serial.dataset)
    _same(xarray.open_zarr(tmp_path / "study.zarr").load(), serial.dataset)


def test_an_interrupted_study_resumes_with_the_missing_cases_only(cluster, serial, tmp_path):
    def stop_after_two(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(parse_study(copy.deepcopy(STUDY)), folder=tmp_path, scheduler=cluster.scheduler_address,
                  callback=stop_after_two, write=False)
    assert len(list((tmp_path / "cases").glob("*.npz"))) == 2
    again = run_study(parse_study(copy.deepcopy(STUDY)), folder=tmp_path, scheduler=cluster.scheduler_address,
                      write=False)
    assert (again.stats["reused"], again.stats["computed"]) == (2, 4)
    _same(again.dataset, serial.dataset)

    # A changed option: its two cases (one per sample) have new inputs and are computed; the
    # others are reused; the old results of that option are not mixed in.
    changed = copy.deepcopy(STUDY)
    changed["mitigation"]["options"][1]["track"] = {"preset": "sheng2004_lighter", "pad_stiffness": 2e8}
    third = run_study(parse_study(changed), folder=tmp_path, serial=True, write=False)
    assert (third.stats["reused"], third.stats["computed"]) == (4, 2)
    lighter = third.dataset["level_total"].sel(option="lighter").values
    assert not np.array_equal(lighter, serial.dataset["level_total"].sel(option="lighter").values)
    assert np.array_equal(third.dataset["level_total"].sel(option="slab").values,
                          serial.dataset["level_total"].sel(option="slab").values)


def test_a_worker_killed_mid_study_has_its_cases_rerun_and_the_study_completes(cluster, serial, tmp_path):
    study = copy.deepcopy(STUDY)
    study["mitigation"]["options"] += [{"name": f"pads {k:g}", "track": {"preset": "sheng2004_heavier",
                                                                         "pad_stiffness": k}}
                                       for k in (1e8, 2e8, 5e8)]
    killed = []
    with Client(cluster.scheduler_address, set_as_default=False) as client:
        def kill_a_busy_worker(done, total):
            if killed:
                return
            busy = [w for w, keys in client.processing().items() if keys] or list(client.processing())
            pids = client.run(os.getpid, workers=busy[:1])
            for pid in pids.values():
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)

        result = run_study(parse_study(study), folder=tmp_path, scheduler=cluster.scheduler_address,
                           callback=kill_a_busy_worker, write=False)
        client.wait_for_workers(2, timeout=60)
    assert killed
    digests = [r["digest"] for r in result.stats["records"]]
    assert len(digests) == len(set(digests)) == 12            # each case stored once
    assert len(list((tmp_path / "cases").glob("*.npz"))) == 12
    assert not list((tmp_path / "cases").glob(".*.tmp"))      # no half-written file left
    assert not np.isnan(result.dataset["level_total"].values).any()
    _same(result.dataset.sel(option=["heavier", "lighter", "slab"]), serial.dataset)


def test_the_case_store_ignores_a_file_of_other_inputs(tmp_path):
    store = CaseStore(tmp_path)
    store.save("a" * 32, {"level_total": np.ones((1, 2))})
    (tmp_path / "cases" / f"{'b' * 32}.npz").write_bytes((tmp_path / "cases" / f"{'a' * 32}.npz").read_bytes())
    assert store.load("a" * 32) is not None
    assert store.load("b" * 32) is None                      # its content names other inputs
    (tmp_path / "cases" / f"{'c' * 32}.npz").write_bytes(b"half a file")
    assert store.load("c" * 32) is None


def _cases(groups_and_speeds):
    from railvib.study.spec import Case
    return [Case(index=(i,), inputs={"scenario": {"speeds": [speed]}}, digest=f"{i:032d}", group=group)
            for i, (group, speed) in enumerate(groups_and_speeds)]


def test_the_plan_holds_every_case_of_a_ground_until_its_table_is_built_and_lends_the_waiting_threads():
    from railvib.study.runner import plan
    # one ground, four speeds on two single-threaded workers of one host: the leader runs
    # alone, on both threads; every other case (its own worker's too, which an idle worker
    # could otherwise steal and build the table a second time) waits for it
    cases = _cases([("g", s) for s in (20.0, 25.0, 30.0, 35.0)])
    planned = plan(cases, {"a": 1, "b": 1}, {"a": "host", "b": "host"})
    leader = planned[0][0]
    assert planned[0][2] is None and planned[0][3] == 2
    assert all(entry[2] is leader and entry[3] == 1 for entry in planned[1:])
    assert {entry[1] for entry in planned} == {"a", "b"}
    # on another host the waiting worker's threads are not the leader's to use
    assert plan(cases, {"a": 1, "b": 1}, {"a": "one", "b": "two"})[0][3] == 1
    # a new ground per case (a soil Monte Carlo): nobody waits, nobody lends
    planned = plan(_cases([(f"g{i}", 20.0) for i in range(4)]), {"a": 1, "b": 1}, {"a": "host", "b": "host"})
    assert all(entry[2] is None and entry[3] == 1 for entry in planned)


def test_a_leader_with_followers_on_other_workers_shares_its_kappa_tables():
    from railvib.study.runner import plan, sharing_leaders
    cases = _cases([("g", s) for s in (20.0, 25.0, 30.0, 35.0)])
    assert sharing_leaders(plan(cases, {"a": 1, "b": 1})) == {cases[0].digest}
    assert sharing_leaders(plan(cases, {"a": 1})) == set()          # its followers are in its process
    monte_carlo = _cases([(f"g{i}", 20.0) for i in range(4)])        # no followers at all
    assert sharing_leaders(plan(monte_carlo, {"a": 1, "b": 1})) == set()


def test_the_plan_evens_out_the_cases_per_thread():
    from railvib.study.runner import plan
    # five speeds of four cases (whole chains would put 12 cases on one worker and 8 on the other)
    cases = _cases([("g", s) for s in (20.0, 25.0, 30.0, 35.0, 40.0) for _ in range(4)])
    planned = plan(cases, {"a": 1, "b": 1}, {"a": "host", "b": "host"})
    assert sorted(e[0].digest for e in planned) == sorted(c.digest for c in cases)   # each case once
    assert planned[0][2] is None and all(e[2] is planned[0][0] for e in planned[1:])  # one leader, first
    # 19 cases after the leader, which runs on both workers' threads: the odd one on its worker
    leading = planned[0][1]
    other = "b" if leading == "a" else "a"
    counts = {a: sum(e[1] == a for e in planned) for a in ("a", "b")}
    assert counts[leading] == 1 + 10 and counts[other] == 9, counts
    # weighted by threads: a worker of two threads takes about twice the cases of a one-thread
    # worker (after the leader, on all three threads, 8 on two threads against 3 on one)
    planned = plan(_cases([("g", s) for s in (20.0, 25.0, 30.0) for _ in range(4)]), {"a": 2, "b": 1})
    counts = {a: sum(e[1] == a for e in planned) for a in ("a", "b")}
    assert counts == {"a": 9, "b": 3}, counts
    # the odd case stays where it is when the workers do not wait for the leader (another host)
    planned = plan(cases, {"a": 1, "b": 1}, {"a": "one", "b": "two"})
    assert sorted(sum(e[1] == a for e in planned) for a in ("a", "b")) == [10, 10]
    # a Monte Carlo (every case its own leader) is balanced by whole groups, nothing moved
    planned = plan(_cases([(f"g{i}", 20.0) for i in range(5)]), {"a": 1, "b": 1})
    assert sorted(sum(e[1] == a for e in planned) for a in ("a", "b")) == [2, 3]


def test_a_case_on_more_threads_gives_the_same_numbers_bit_for_bit():
    from railvib.study.cases import LEVELS, compute_case
    case = parse_study(copy.deepcopy(STUDY)).cases[0]
    one, two = compute_case(case.inputs, threads=1), compute_case(case.inputs, threads=2)
    for name in LEVELS:
        assert np.array_equal(one[name], two[name]), name
