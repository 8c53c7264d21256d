"""fpc_verify.parallel: forked jobs give the serial answers (check-proofs, workspace constants)."""

from __future__ import annotations

from fpc_verify.parallel import run_jobs, workers_for


def _strip(d):
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if k != "seconds"}
    if isinstance(d, list):
        return [_strip(x) for x in d]
    return d


def test_run_jobs_keeps_order_and_values():
    jobs = {f"j{i}": (lambda i=i: i * i) for i in range(5)}
    assert run_jobs(jobs, 2) == run_jobs(jobs, 1) == {f"j{i}": i * i for i in range(5)}
    assert list(run_jobs(jobs, 2)) == list(jobs)


def test_workers_from_the_environment(monkeypatch):
    monkeypatch.setenv("FPC_VERIFY_WORKERS", "1")
    assert workers_for(None) == 1
    monkeypatch.setenv("FPC_VERIFY_WORKERS", "junk")
    assert workers_for(None) >= 1


def test_check_all_in_two_processes_is_the_serial_report(robots_dir):
    from fpc_verify.model.robot import load_robot
    from fpc_verify.paper import proof
    from fpc_verify.paper.proofs import appendix_b, epsilon

    mods = [appendix_b, epsilon]
    robot = load_robot(robots_dir / "scara.toml")
    key = tuple((m.__name__, id(m)) for m in mods)
    saved = proof._RESULTS.pop(key, None)
    try:
        two = proof.check_all([robot], modules=mods, workers=2).to_dict()
        proof._RESULTS.pop(key)
        one = proof.check_all([robot], modules=mods, workers=1).to_dict()
    finally:  # leave the process's step results as they were
        proof._RESULTS.pop(key, None)
        if saved is not None:
            proof._RESULTS[key] = saved
    assert _strip(two) == _strip(one)
    assert all("seconds" in s for s in two["steps"])
    assert all("seconds" in c for c in two["robot_checks"][robot.source])


def test_jobs_really_run_in_other_processes():
    import os

    pids = run_jobs({i: os.getpid for i in range(4)}, 2)
    assert os.getpid() not in pids.values()
    assert set(run_jobs({i: os.getpid for i in range(2)}, 1).values()) == {os.getpid()}


def test_an_input_error_in_a_worker_reaches_the_caller():
    import pytest

    from fpc_verify.errors import InputError

    def bad():
        raise InputError("f.toml", "workspace", "singular")

    with pytest.raises(InputError, match="f.toml: workspace: singular"):
        run_jobs({"a": bad, "b": lambda: 1}, 2)


def test_background_runs_in_a_child_without_a_thread_here(monkeypatch):
    import os
    import threading

    from fpc_verify.parallel import Background

    monkeypatch.setenv("FPC_VERIFY_WORKERS", "2")
    bg = Background(os.getpid)
    assert bg.forked and threading.active_count() == 1  # run_jobs may still fork meanwhile
    assert run_jobs({i: os.getpid for i in range(2)}, 2)  # side by side with the child
    pid = bg.result()
    assert pid != os.getpid() and bg.result() == pid  # memoised


def test_background_error_and_one_process(monkeypatch):
    import os

    import pytest

    from fpc_verify.parallel import Background

    def bad():
        raise ValueError("broken step")

    monkeypatch.setenv("FPC_VERIFY_WORKERS", "2")
    with pytest.raises(RuntimeError, match="ValueError: broken step"):
        Background(bad).result()
    monkeypatch.setenv("FPC_VERIFY_WORKERS", "1")
    bg = Background(os.getpid)
    assert not bg.forked and bg.result() == os.getpid()
    with pytest.raises(RuntimeError, match="broken step"):
        Background(bad).result()


def test_background_cancel_ends_the_child(monkeypatch):
    import time

    from fpc_verify.parallel import Background

    monkeypatch.setenv("FPC_VERIFY_WORKERS", "2")
    bg = Background(lambda: time.sleep(30))
    t = time.perf_counter()
    bg.cancel()
    assert time.perf_counter() - t < 10 and not bg._proc.is_alive()


def test_timings_are_exclusive_per_stage():
    import time

    from fpc_verify import progress

    with progress.recording() as t:
        assert progress.ACTIVE is t
        with progress.stage("outer"):
            time.sleep(0.05)
            with progress.stage("inner"):
                time.sleep(0.1)
        with progress.recording() as again:  # an enclosing record is reused
            assert again is t
    assert progress.ACTIVE is None
    d = t.to_dict()
    assert 0.09 < d["stages"]["inner"] < 0.5
    assert 0.04 < d["stages"]["outer"] < d["stages"]["inner"]  # the inner 0.1 s not counted
    assert d["wall"] >= sum(d["stages"].values())
    with progress.stage("nothing active"):  # a no-op outside a record
        pass


def test_a_scenario_on_a_listed_robot_reuses_its_identities(robots_dir):
    from fpc_verify.model.robot import load_robot
    from fpc_verify.model.scenario import load_scenario
    from fpc_verify.paper import proof
    from fpc_verify.paper.proofs import epsilon
    from fpc_verify.paper.robot_checks import check_robot

    robot = load_robot(robots_dir / "scara.toml")
    sc = load_scenario(robots_dir / "scara_experiment.toml")
    rep = proof.check_all([robot], [sc], modules=[epsilon], workers=1)
    merged = rep.robot_checks[f"{sc.robot.source} on {sc.source}"]
    alone = check_robot(sc.robot, sc.workspace)  # the whole check on the box
    assert _strip([c.to_dict() for c in merged]) == _strip([c.to_dict() for c in alone])
    only = {c.id for c in check_robot(sc.robot, sc.workspace, workspace_only=True)}
    assert only == {"H.pd", "detJ.nonzero"}
    assert set(rep.job_seconds) >= {"robot 0", "scenario 0"}


def test_merged_checks_name_the_scenario_robot_and_the_hash_sees_C_given(robots_dir, tmp_path):
    import dataclasses
    import shutil

    import sympy as sp

    from fpc_verify.cache import robot_hash
    from fpc_verify.model.robot import load_robot
    from fpc_verify.model.scenario import load_scenario
    from fpc_verify.paper import proof
    from fpc_verify.paper.proofs import epsilon

    copy = tmp_path / "scara.toml"
    shutil.copy(robots_dir / "scara.toml", copy)  # the same bytes under another name
    robot = load_robot(copy)
    sc = load_scenario(robots_dir / "scara_experiment.toml")
    rep = proof.check_all([robot], [sc], modules=[epsilon], workers=1)
    merged = rep.robot_checks[f"{sc.robot.source} on {sc.source}"]
    assert {c.robot for c in merged} == {sc.robot.source}
    other = dataclasses.replace(robot, C_given=sp.zeros(robot.n, robot.n))
    assert robot_hash(other) != robot_hash(robot)
