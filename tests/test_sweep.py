"""fpc-verify sweep: designs, overrides, the streamed table, resume, error rows, the map, and
the same verdicts on a local cluster and on a scheduler with two `dask worker` processes."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from fpc_verify.cli import main
from fpc_verify.errors import InputError
from fpc_verify.scale.grid import design, overrides, parse_axis
from fpc_verify.scale.table import journal_path, read_table

ROOT = Path(__file__).resolve().parents[1]
SPRING = ROOT / "robots" / "scara_spring.toml"
FAST = ["--samples", "300"]


# ----------------------------------------------------------------------------- designs


def test_specs_linear_log_and_list():
    a = parse_axis("gains.K_D=1:100:3:log")
    assert a.values == pytest.approx((1.0, 10.0, 100.0))
    assert parse_axis("gains.M_E=11:13:3").values == (11.0, 12.0, 13.0)
    assert parse_axis("gains.M_E[1]=[12, 13]").values == (12, 13)
    assert parse_axis("gains.M_E[1]=[12, 13]").index == 1
    pts = design([parse_axis("gains.K_D=1:2:2"), parse_axis("gains.M_E=[12,13,14]")])
    assert len(pts) == 6 and pts[0] == {"gains.K_D": 1.0, "gains.M_E": 12}
    rnd = design([parse_axis("gains.K_D=1:100:3:log")], random=50, seed=3)
    assert len(rnd) == 50 and all(1 <= p["gains.K_D"] <= 100 for p in rnd)
    assert rnd == design([parse_axis("gains.K_D=1:100:3:log")], random=50, seed=3)


@pytest.mark.parametrize(
    "spec",
    [
        "gains.K_D",
        "K_D=1:2:3",
        "gains.K_D=2:1:3",
        "gains.K_D=1:2:0",
        "gains.K_D=0:1:3:log",
        "gains.K_D=1:2",
        "gains.K_D=[]",
        "gains.K_D=a:b:3",
    ],
)
def test_bad_specs_are_input_errors(spec):
    with pytest.raises(InputError):
        parse_axis(spec)


def test_overrides_resolve_indexed_and_scalar_fields():
    o = overrides(str(SPRING), {"gains.M_E[1]": 12.5, "gains.K_D": 3.0})
    assert o == ["gains.M_E=[11.5, 12.5]", "gains.K_D=[3.0, 3.0]"]
    with pytest.raises(InputError):
        overrides(str(SPRING), {"gains.M_E[5]": 1.0})


# ----------------------------------------------------------------------------- the CLI, locally


def _sweep(tmp_path, *extra, out="t.csv"):
    return main(
        [
            "sweep",
            str(SPRING),
            "--grid",
            "gains.K_D=0.5:40:2:log",
            "--grid",
            "gains.M_E=[10.5, 11.5]",
            *FAST,
            "--workers",
            "1",
            "--out",
            str(tmp_path / out),
            *extra,
        ]
    )


def test_sweep_rows_errors_resume_and_map(tmp_path, capsys):
    code = _sweep(tmp_path, "--plot", str(tmp_path / "map.html"), "--json")
    d = json.loads(capsys.readouterr().out)
    assert code == 1  # M_E = 10.5 < L_E = 11 is invalid: an error row, never a lost row
    df = pd.read_csv(tmp_path / "t.csv")
    assert len(df) == d["points"] == 4 and sorted(df["point"]) == [0, 1, 2, 3]
    err = df[df["gains.M_E"] == 10.5]
    assert (err["status"] == "error").all() and err["error"].str.contains("L_E").all()
    ok = df[df["gains.M_E"] == 11.5].set_index("gains.K_D")
    assert ok.loc[0.5, "verdict"] == "certified" and ok.loc[40.0, "verdict"] == "not certified"
    assert ok.loc[40.0, "min_margin"] < 0 < ok.loc[0.5, "min_margin"]
    assert {"margin (25)", "margin (41)", "eps_M", "u_M", "tightest", "time_s"} <= set(df.columns)
    assert not journal_path(tmp_path / "t.csv").exists()
    html = (tmp_path / "map.html").read_text()
    assert "<svg" in html and "certified" in html
    # --resume: the ok rows are kept, nothing recomputed for them
    before = ok["time_s"].to_dict()
    _sweep(tmp_path, "--resume")
    again = pd.read_csv(tmp_path / "t.csv")
    assert len(again) == 4
    kept = again[again["status"] == "ok"].set_index("gains.K_D")["time_s"].to_dict()
    assert kept == before


def test_resume_reads_an_interrupted_journal(tmp_path):
    out = tmp_path / "t.parquet"
    row = {"point": 0, "gains.K_D": 0.5, "status": "ok", "verdict": "certified"}
    journal_path(out).write_text(json.dumps(row) + "\n" + '{"point": 1, "gains.K_D"')
    rows = read_table(out)
    assert rows == [row]


def test_bad_command_lines(tmp_path, capsys):
    for argv in (
        ["--grid", "gains.K_D=1:2:3", "--out", str(tmp_path / "t.txt")],
        ["--grid", "gains.K_D=1:2:3", "--plot", str(tmp_path / "m.gif")],
        ["--grid", "gains.K_D=1:2:3", "--plot", str(tmp_path / "m.png")],  # one field only
        ["--grid", "gains.K_D=1:2:3", "--resume"],
        ["--grid", "gains.K_D=x"],
        ["--grid", "gains.K_X=1:2:3"],
    ):
        assert main(["sweep", str(SPRING), *argv]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: command line: ") and err.count("\n") == 1
    assert main(["sweep", str(tmp_path / "none.toml"), "--grid", "gains.K_D=1:2:3"]) == 2
    assert capsys.readouterr().err.startswith(f"error: {tmp_path / 'none.toml'}: ")


# ----------------------------------------------------------------------------- on a scheduler


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def scheduler():
    """A `dask scheduler` and two `dask worker` processes on 127.0.0.1 (stopped afterwards)."""
    from distributed import Client

    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                str(port),
                "--no-dashboard",
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "distributed.cli.dask_worker",
                        addr,
                        "--nthreads",
                        "1",
                        "--host",
                        "127.0.0.1",
                        "--no-dashboard",
                    ],
                    env=env,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        deadline = time.monotonic() + 60
        while True:
            try:
                with Client(addr, timeout="5s") as c:
                    c.wait_for_workers(2, timeout=60)
                    break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield addr, procs
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def _grid(n: int) -> list[str]:
    return ["--grid", f"gains.K_D=0.5:40:{n}:log", "--grid", f"gains.M_E=11.2:13:{n}"]


def _same_verdicts(tmp_path, n, scheduler, workers):
    local, remote = tmp_path / "local.parquet", tmp_path / "remote.parquet"
    base = ["sweep", str(SPRING), *_grid(n), *FAST, "--plot", str(tmp_path / "map.png")]
    assert main([*base, "--workers", str(workers), "--out", str(local)]) == 0
    assert main([*base, "--scheduler", scheduler, "--out", str(remote)]) == 0
    a, b = pd.read_parquet(local), pd.read_parquet(remote)
    assert len(a) == len(b) == n * n
    assert (a["status"] == "ok").all()
    cols = ["point", "gains.K_D", "gains.M_E", "verdict", "tightest"]
    pd.testing.assert_frame_equal(a[cols], b[cols])
    assert a["verdict"].nunique() == 2  # the map has both certified and uncertified points
    assert (tmp_path / "map.png").stat().st_size > 1000


def test_sweep_here_and_on_a_scheduler_agree(tmp_path, scheduler, capsys):
    _same_verdicts(tmp_path, 2, scheduler[0], workers=0)  # this process vs two dask workers
    # falsify on the same workers: the counterexample replays bit for bit in this process
    weak, cx = ROOT / "tests" / "data" / "falsify_scara_weak.toml", tmp_path / "cx.json"
    argv = [
        "falsify",
        str(weak),
        "--scheduler",
        scheduler[0],
        "--runs",
        "512",
        "--checks",
        "saturation",
        "--out",
        str(cx),
    ]
    assert main(argv) == 1
    assert main(["simulate", str(weak), "--replay", str(cx)]) == 0
    assert "reproduced bit for bit" in capsys.readouterr().out


@pytest.mark.slow
def test_sweep_10x10_local_and_on_a_scheduler_agree(tmp_path, scheduler):
    _same_verdicts(tmp_path, 10, scheduler[0], workers=2)  # a LocalCluster vs two dask workers


def test_sweep_falsify_marks_uncertified_points(tmp_path):
    from fpc_verify.scale import sweep

    weak = ROOT / "tests" / "data" / "falsify_scara_weak.toml"
    df = sweep(weak, ["gains.K_D=[1.0]"], samples=300, workers=0, falsify=256, falsify_budget=30)
    assert len(df) == 1 and (df["verdict"] == "not certified").all()
    assert df["falsified"].str.startswith("refuted (by simulation)").all()
    assert df["violation"].notna().all()


@pytest.mark.parametrize("random", [False, True])
def test_map_of_a_grid_and_of_a_random_design(tmp_path, random):
    from fpc_verify.scale.plot import write_map

    rng = __import__("numpy").random.default_rng(0)
    if random:
        kd, me = rng.uniform(1, 10, 30), rng.uniform(11, 13, 30)
    else:
        g = [(a, b) for a in (1.0, 2.0, 4.0, 8.0) for b in (11.0, 12.0, 13.0)]
        kd, me = [a for a, _ in g], [b for _, b in g]
    mm = [0.1 - 0.02 * a - 0.05 * (b - 11) for a, b in zip(kd, me, strict=True)]
    df = pd.DataFrame(
        {
            "point": range(len(kd)),
            "gains.K_D": kd,
            "gains.M_E": me,
            "status": ["error" if i == 3 else "ok" for i in range(len(kd))],
            "verdict": [
                "error" if i == 3 else ("certified" if m > 0 else "not certified")
                for i, m in enumerate(mm)
            ],
            "min_margin": [None if i == 3 else m for i, m in enumerate(mm)],
        }
    )
    for suffix in (".png", ".svg"):
        write_map(df, tmp_path / f"m{suffix}", "gains.K_D", "gains.M_E", "test")
        assert (tmp_path / f"m{suffix}").stat().st_size > 1000
    assert "certified" in (tmp_path / "m.svg").read_text()


@pytest.mark.slow
def test_a_worker_that_dies_loses_no_row(tmp_path, scheduler):
    """Kill one of the two workers after the first rows: its chunks are resubmitted."""
    from fpc_verify.scale import sweep

    addr, procs = scheduler
    killed = []

    def on_row(row, done, total):
        if done == 2 and not killed:
            procs[1].kill()
            killed.append(True)

    df = sweep(
        SPRING, _grid(4)[1::2], samples=300, scheduler=addr, on_row=on_row, out=tmp_path / "t.csv"
    )
    assert killed and len(df) == 16 and (df["status"] == "ok").all()
