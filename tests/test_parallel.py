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
