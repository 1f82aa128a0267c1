"""Running a study: its cases as Dask tasks (or in a loop), every result kept as it arrives.

How the cases reach the workers:

- **One task per case**, named by the digest of its inputs; ``compute_case`` rebuilds the
  model from those inputs alone and predicts on the worker's threads. The worker process is
  the unit of parallelism (a ``LocalCluster`` with one single-threaded worker process per
  core), and the numbers are identical whatever runs them (bit for bit, tested).
- **Affinity by ground** (:func:`plan`). The cases that read the same k_G table (same
  ground, same contact width) form a group, and its cases of one speed (which read the same
  blocks of the table) a chain. A chain goes to one worker (a loose worker restriction: an
  idle worker may still steal it, and a dead worker's cases run elsewhere); a group stays on
  one worker while the balance allows. The group's first case (its leader) runs first, and every
  other case of the group takes that case's result as an (ignored) argument, so they start
  after it and load the table it saved from the disk cache (``railvib.ground.table_cache``,
  shared by the processes of one machine) instead of building it alongside. A table is
  built once per ground (plus the blocks only other speeds need), not once per case; while
  other workers wait for a leader, it runs on their threads too. A leader with followers on
  other workers also saves its rows' kappa-tables, which those need to extend the rows
  (:func:`sharing_leaders`).
- **Nothing lost.** The client writes each result to ``<folder>/cases/<digest>.npz`` the
  moment it arrives (:class:`~railvib.study.cases.CaseStore`, atomic). A study run again
  computes only the cases without a file; a case whose inputs changed has a new digest, so
  an old result is never mixed in. A worker that dies has its tasks rerun elsewhere by the
  scheduler (leaders included: their result is held by the client's futures); a case that
  kills three workers in turn fails the study with Dask's ``KilledWorker``.
"""

from __future__ import annotations

import sys
from typing import Callable, Optional

from ..cores import available_cores
from .cases import RECORD, CaseStore, compute_case
from .spec import Study, StudyError

#: Seconds to wait for a scheduler given by address before giving up with a clear error.
CONNECT_TIMEOUT = 10.0


def _progress_bar(total: int, enabled: Optional[bool]):
    """A tqdm bar over cases on stderr (a terminal by default), or None."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled or total == 0:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc="cases", unit="case", file=sys.stderr, leave=False)


def pending_cases(study: Study, store: CaseStore) -> list:
    """The cases to compute: one per distinct digest without a stored result, in study order."""
    seen, todo = set(), []
    for case in study.cases:
        if case.digest in seen:
            continue
        seen.add(case.digest)
        if store.load(case.digest) is None:
            todo.append(case)
    return todo


def run_cases(study: Study, folder, scheduler: Optional[str] = None, workers: Optional[int] = None,
              serial: bool = False, progress: Optional[bool] = None,
              callback: Optional[Callable[[int, int], None]] = None, timeout: float = CONNECT_TIMEOUT) -> dict:
    """Compute the study's unfinished cases and store each as it finishes.

    scheduler: the address of a running Dask scheduler (used as it is); else a LocalCluster
    of ``workers`` single-threaded processes (all cores by default) is started and closed;
    serial: compute in this process, in a loop (no Dask). callback(done, total) runs after
    each stored case; timeout [s]: how long to wait for the scheduler at ``scheduler``.
    Returns counts (cases, distinct, computed, reused), the worker process ids and one record
    per computed case (index, digest, group, pid, seconds).
    """
    store = CaseStore(folder)
    todo = pending_cases(study, store)
    distinct = len({c.digest for c in study.cases})
    stats = {"cases": len(study.cases), "distinct": distinct, "computed": 0, "reused": distinct - len(todo),
             "pids": set(), "seconds": 0.0, "records": []}
    bar = _progress_bar(len(todo), progress)

    def finished(case, result):
        store.save(case.digest, result)
        stats["computed"] += 1
        stats["pids"].add(int(result["pid"]))
        stats["seconds"] += float(result["seconds"])
        stats["records"].append({"index": case.index, "digest": case.digest, "group": case.group,
                                 **{name: (int if name == "pid" else float)(result[name]) for name in RECORD
                                    if name in result}})
        if bar is not None:
            bar.update(1)
        if callback is not None:
            callback(stats["computed"], len(todo))

    try:
        if not todo:
            return stats
        if serial:
            for case in todo:
                finished(case, compute_case(case.inputs))
        else:
            _run_on_dask(todo, finished, scheduler, workers, timeout)
    finally:
        if bar is not None:
            bar.close()
    return stats


def _client(scheduler: Optional[str], workers: Optional[int], timeout: float):
    """(client, cluster or None): a new LocalCluster, or a connection to ``scheduler``."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as missing:
        raise ImportError(f"railvib study needs Dask: pip install 'railvib[study]' ({missing})") from None
    if scheduler is not None:
        try:
            return Client(scheduler, timeout=timeout, set_as_default=False), None
        except (OSError, TimeoutError, ValueError) as problem:
            raise StudyError([f"scheduler: no Dask scheduler answered at {scheduler!r} within "
                              f"{timeout:g} s ({type(problem).__name__}: {problem})"]) from None
    count = available_cores() if workers is None else int(workers)
    if count < 1:
        raise StudyError([f"workers: must be an integer >= 1, got {workers!r}"])
    import logging
    cluster = LocalCluster(n_workers=count, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster, set_as_default=False), cluster


def plan(todo: list, workers: dict, hosts: Optional[dict] = None) -> list:
    """(case, worker address, leader case or None, threads) in submission order.

    workers: threads per worker address; hosts: the host of each address (all one host by
    default, as in a LocalCluster).

    The cases of one ground and contact width (a group) read one k_G table, and within it the
    cases of one speed read the same blocks of it: such a chain goes to one worker. Chains are
    placed on the least loaded worker (load: cases per thread), on one already holding the
    group while that costs at most one chain of balance; then single cases move until the
    cases per thread differ by at most one (:func:`_balance`), the odd one to a leader's
    worker when the others wait for it (:func:`_odd_case_to_the_leader`). The group's first
    case (its leader) runs first and builds the table; every other case of the group takes the
    leader's result as an argument, so that none starts before the table is on disk, not even
    one an idle worker steals from the leader's own queue (which built the whole table a second
    time alongside: a 20-case sweep on two workers built 370k nodes instead of 207k).

    A worker whose first case waits for a leader has nothing to do until the leader is done:
    the leader then runs with its own threads plus those of the waiting workers on its host
    (the prediction spreads its frequencies, and so the table's blocks, over threads; the
    numbers do not depend on the thread count). With one group per worker or more (a soil
    Monte Carlo: every sample a new ground) no worker waits and every case runs on its
    worker's threads.
    """
    hosts = hosts or {}
    chains: dict = {}
    for case in todo:
        speed = case.inputs["scenario"]["speeds"][0]
        chains.setdefault((case.group, speed), []).append(case)
    load = {address: 0.0 for address in workers}
    holders: dict = {}
    placed = []
    for (group, _), cases in chains.items():
        weight = len(cases)
        least = min(load, key=lambda a: (load[a] / workers[a], a))
        own = [a for a in holders.get(group, ()) if (load[a] + weight) / workers[a]
               <= (load[least] + weight) / workers[least] + weight / workers[a]]
        address = min(own, key=lambda a: load[a] / workers[a]) if own else least
        load[address] += weight
        holders.setdefault(group, []).append(address)
        placed.append((group, address, cases))
    leaders, out = {}, []
    for group, address, cases in placed:
        for case in cases:
            if group not in leaders:
                leaders[group] = (case, address)
                out.append([case, address, None, workers[address]])
            else:
                out.append([case, address, leaders[group][0], workers[address]])
    _balance(out, workers)
    first: dict = {}
    for entry in out:
        first.setdefault(entry[1], entry)
    heads = {id(entry[0]): entry for entry in first.values() if entry[2] is None}
    lenders: dict = {}
    for address, entry in first.items():
        leader = entry[2]
        if leader is None or id(leader) not in heads:
            continue
        head = heads[id(leader)]
        if hosts.get(address) == hosts.get(head[1]):
            head[3] += workers[address]                 # this worker waits for the leader: lend its threads
            lenders.setdefault(head[1], []).append(address)
    for address, lending in lenders.items():
        _odd_case_to_the_leader(out, workers, address, lending)
    return [tuple(entry) for entry in out]


def _move(out: list, index: int, address: str, workers: dict, count: dict) -> None:
    """Planned case ``out[index]`` to the worker at ``address`` (with that worker's threads),
    to the end of the plan; ``count`` (cases per worker) follows."""
    entry = out.pop(index)
    count[entry[1]] -= 1
    entry[1], entry[3] = address, workers[address]
    out.append(entry)
    count[address] += 1


def _odd_case_to_the_leader(out: list, workers: dict, address: str, lenders: list) -> None:
    """The worker ``address`` of a leader that the workers ``lenders`` wait for (lending it
    their threads) takes the odd case once the cases are even (in place): they are all busy
    with the leader, so what counts is what each runs after it, and the leader's worker runs
    those cases cheapest (its followers of the leader's speed find their nodes built; the
    others load the table and extend its rows at new speeds). The 20-case sweep on two workers:
    10 cases after the leader against 9, not 9 against 10 (the second worker's 10 took 7.2 s,
    the first worker's 9, 6.1 s). A lender's last case that is not a leader moves to the end of
    the leader's worker's queue while the lender has more cases per thread after the leader and
    the move leaves the leader's worker no more than the lender had."""
    count = {a: sum(entry[1] == a for entry in out) for a in [address] + lenders}
    for lender in lenders:
        while (count[address] - 1) / workers[address] < count[lender] / workers[lender] \
                and count[address] / workers[address] <= count[lender] / workers[lender]:
            movable = [i for i, entry in enumerate(out) if entry[1] == lender and entry[2] is not None]
            if len(movable) < 2:   # its first case stays: it waits for the leader, lending its threads
                break
            _move(out, movable[-1], address, workers, count)


def sharing_leaders(planned: list) -> set:
    """The digests of the leaders (in a :func:`plan`) with followers on other workers: those
    extend the rows of the leader's k_G table in other processes, so the leader saves the rows'
    kappa-tables beside its nodes (``compute_case(..., share_table=True)``) and they load them
    instead of building each again (560 rows, ~0.44 ms each, for the second worker of a 20-case
    sweep)."""
    where = {case.digest: address for case, address, _, _ in planned}
    return {leader.digest for _, address, leader, _ in planned
            if leader is not None and address != where[leader.digest]}


def _balance(out: list, workers: dict) -> None:
    """Evens out the cases per thread of a plan (in place): whole chains can leave one worker
    a chain longer than another (five speeds of four cases on two workers: 12 cases against 8,
    and the second worker idle for the last 2.4 s of a 20 s sweep; Dask's work stealing did
    not move them). While moving one case from the most loaded worker to the least loaded
    makes the largest load smaller, the most loaded worker's last case that is not a leader
    goes to the end of the least loaded one's queue: it runs last there, long after its
    leader, and reads the table from disk (the nodes of its speed the other worker built
    meanwhile are built again: the sweep on two workers builds 5-14 thousand of its 222
    thousand nodes twice, ~0.1-0.2 s)."""
    count = {address: 0 for address in workers}
    for entry in out:
        count[entry[1]] += 1
    while True:
        most = max(count, key=lambda a: (count[a] / workers[a], a))
        least = min(count, key=lambda a: (count[a] / workers[a], a))
        if (count[least] + 1) / workers[least] >= count[most] / workers[most]:
            return
        movable = [i for i, entry in enumerate(out) if entry[1] == most and entry[2] is not None]
        if not movable:
            return
        _move(out, movable[-1], least, workers, count)


def _run_on_dask(todo: list, finished, scheduler: Optional[str], workers: Optional[int], timeout: float) -> None:
    from dask.distributed import as_completed

    client, cluster = _client(scheduler, workers, timeout)
    futures = {}
    try:
        client.wait_for_workers(1, timeout=max(timeout, 60.0))
        info = client.scheduler_info(n_workers=-1)["workers"]
        threads = {address: max(1, int(w.get("nthreads", 1))) for address, w in info.items()}
        hosts = {address: w.get("host") for address, w in info.items()}
        by_digest = {}
        planned = plan(todo, threads, hosts)
        sharing = sharing_leaders(planned)
        # Loose restrictions: a case prefers its worker, but an idle worker may steal it, and
        # it runs elsewhere if its worker dies. A worker runs what it holds in submission order.
        for case, address, leader, cores in planned:
            after = (by_digest[leader.digest],) if leader is not None else ()
            future = client.submit(compute_case, case.inputs, *after, threads=cores, key=f"railvib-case-{case.digest}",
                                   share_table=case.digest in sharing, pure=False, workers=[address],
                                   allow_other_workers=True)
            by_digest[case.digest] = future
            futures[future] = case
        for future in as_completed(list(futures), loop=client.loop):
            case = futures[future]
            if future.status == "error":
                error = future.exception()
                raise RuntimeError(f"study case {case.index} ({case.digest}) failed: {type(error).__name__}: "
                                   f"{error}") from error
            finished(case, future.result())
    finally:
        for future in futures:
            future.cancel()
        client.close()
        if cluster is not None:
            cluster.close()
