"""The disk cache of workspace constants (fpc_verify.cache) is untrusted.

A hit returns exactly what a fresh computation returns; a corrupted, tampered, foreign or
unreadable entry is never believed (the kernel re-check rejects it and the constants are
recomputed) and never crashes; writes leave no temporary file behind.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from fpc_verify import cache
from fpc_verify.model.robot import load_robot
from fpc_verify.search import workspace_constants

ROOT = Path(__file__).resolve().parents[1]
SCARA = ROOT / "robots" / "scara.toml"
BOX = ((0.6, 1.0), (-1.2, -0.8))
SAMPLES = 256


@pytest.fixture
def store(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv(cache.ENV, str(d))
    return d


@pytest.fixture(scope="module")
def scara():
    return load_robot(SCARA)


@pytest.fixture(scope="module")
def fresh(scara):
    return workspace_constants(scara, BOX, samples=SAMPLES, sos=False)


def _run(robot, box=BOX):
    calls = []

    def compute():
        calls.append(1)
        return workspace_constants(robot, box, samples=SAMPLES, sos=False)

    out, how = cache.cached_constants(
        robot, box, compute, samples=SAMPLES, exact_velocity=None, sos=False
    )
    return out, how, len(calls)


def _dicts(bounds):
    return {k: b.to_dict() for k, b in bounds.items()}


def _entry(store: Path) -> Path:
    (p,) = store.glob("constants-*.json")
    return p


def test_miss_then_hit_gives_the_same_bounds(store, scara, fresh):
    out, how, n = _run(scara)
    assert (how, n) == ("miss", 1)
    assert _dicts(out) == _dicts(fresh)
    assert not list(store.glob(".*tmp")), "atomic write left a temporary file"
    again, how, n = _run(scara)
    assert (how, n) == ("hit", 0)
    assert json.loads(json.dumps(_dicts(again))) == json.loads(json.dumps(_dicts(fresh)))


@pytest.mark.parametrize(
    "corrupt",
    [
        lambda text: text[: len(text) // 2],  # truncated
        lambda text: "\x00\xff garbage",
        lambda text: "[]",
        lambda text: text.replace('"proved"', '"not refuted"', 1),
    ],
)
def test_unreadable_entry_is_a_miss(store, scara, fresh, corrupt):
    _run(scara)
    p = _entry(store)
    p.write_text(corrupt(p.read_text()), errors="surrogateescape")
    out, how, n = _run(scara)
    assert n == 1 and how != "hit"
    assert _dicts(out) == _dicts(fresh)


def test_tampered_bound_is_rejected_by_the_kernel(store, scara, fresh):
    """A tighter (false) mu_m with a matching threshold: the witness tree no longer proves it."""
    _run(scara)
    p = _entry(store)
    doc = json.loads(p.read_text())
    mu = doc["constants"]["mu_m"]
    mu["lower"] = mu["witness"]["threshold"] = mu["upper"] * 1.5  # above the attained value
    for alt in mu["witness"].get("alternatives", []):
        alt["threshold"] = mu["lower"]
    p.write_text(json.dumps(doc))
    out, how, n = _run(scara)
    assert n == 1 and how.startswith("rejected: mu_m")
    assert _dicts(out) == _dicts(fresh)
    assert json.loads(p.read_text())["constants"]["mu_m"]["lower"] == fresh["mu_m"].lower


def test_entry_for_another_box_is_not_used(store, scara):
    _run(scara)
    p = _entry(store)
    other = ((0.6, 1.1), (-1.2, -0.8))
    key = cache.constants_key(scara, other, samples=SAMPLES, exact_velocity=None, sos=False)
    # An attacker copies the entry under the other box's key: the witness box differs.
    doc = json.loads(p.read_text())
    doc["key"] = key
    (store / f"constants-{key}.json").write_text(json.dumps(doc))
    _, how, n = _run(scara, other)
    assert n == 1 and how.startswith("rejected")


def test_key_depends_on_box_settings_and_source(scara, monkeypatch):
    k = cache.constants_key(scara, BOX, samples=1)
    assert k != cache.constants_key(scara, ((0.6, 1.0), (-1.2, -0.7)), samples=1)
    assert k != cache.constants_key(scara, BOX, samples=2)
    monkeypatch.setattr(cache, "source_hash", lambda: "0" * 64)
    assert k != cache.constants_key(scara, BOX, samples=1)


def test_unwritable_cache_directory_is_not_an_error(tmp_path, monkeypatch, scara, fresh):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv(cache.ENV, str(blocker / "cache"))
    out, how, n = _run(scara)
    assert (how, n) == ("miss", 1) and _dicts(out) == _dicts(fresh)


def test_workspace_constants_uses_the_cache_only_when_asked(store, scara, fresh):
    workspace_constants(scara, BOX, samples=SAMPLES, sos=False)
    assert not store.exists()
    msgs = []
    workspace_constants(scara, BOX, samples=SAMPLES, sos=False, cache=True)
    workspace_constants(
        scara, BOX, samples=SAMPLES, sos=False, cache=True, progress=lambda f, m: msgs.append(m)
    )
    assert msgs[-1] == "constants: cache hit"


def test_default_directory(monkeypatch):
    monkeypatch.delenv(cache.ENV, raising=False)
    assert cache.cache_dir() == Path(os.path.expanduser("~")) / ".cache" / "fpc-verify"


def test_certificate_is_the_same_from_a_tampered_cache(store):
    """End to end: a cached run, and a run from a tampered entry, give the fresh certificate."""
    import fpc_verify

    path = ROOT / "robots" / "scara_experiment.toml"
    cold = fpc_verify.certify(path, 512, repairs=False).to_dict()  # a miss: computed, stored
    p = _entry(store)
    doc = json.loads(p.read_text())
    for d in doc["constants"].values():  # every bound 10x tighter than proved
        if d["side"] == "upper":
            d["upper"] = d["witness"]["threshold"] = d["upper"] / 10
    p.write_text(json.dumps(doc))
    tampered = fpc_verify.certify(path, 512, repairs=False).to_dict()
    warm = fpc_verify.certify(path, 512, repairs=False).to_dict()
    for c in (tampered, warm):
        assert c["verdict"] == cold["verdict"]
        assert c["conditions"] == cold["conditions"]
        assert c["constants"] == cold["constants"]


def test_two_workers_give_the_same_bounds_and_witnesses(scara, fresh):
    two = workspace_constants(scara, BOX, samples=SAMPLES, sos=False, workers=2)
    one = workspace_constants(scara, BOX, samples=SAMPLES, sos=False, workers=1)
    assert _dicts(two) == _dicts(one) == _dicts(fresh)


def test_parallel_bisection_builds_the_serial_tree(scara, fresh):
    from fpc_verify.kernel.arbmodel import arb_model
    from fpc_verify.kernel.functions import domain, phi_for
    from fpc_verify.search.bisection import prove_positive, prove_positive_parallel

    phi = phi_for(arb_model(scara), "k_F", fresh["k_c"].upper * 1.01, 1)
    dom = domain("k_F", [list(b) for b in BOX], 0)
    one = prove_positive(phi, dom)
    two = prove_positive_parallel(phi, dom, workers=2, pieces=5)
    assert one.proved and two.proved and one.leaves > 5
    assert (two.tree, two.leaves, two.boxes) == (one.tree, one.leaves, one.boxes)


def test_sampled_value_outside_the_enclosure_is_rejected(store, scara, fresh):
    _run(scara)
    p = _entry(store)
    doc = json.loads(p.read_text())
    doc["constants"]["k_c"]["sampled"] = 1e6  # a shown value the enclosure contradicts
    p.write_text(json.dumps(doc))
    out, how, n = _run(scara)
    assert n == 1 and how.startswith("rejected: k_c")
    assert _dicts(out) == _dicts(fresh)


def test_only_some_constants_are_cached_under_their_own_key(store, scara, fresh):
    only = ("B_g1", "B_g2", "B_J1", "B_J2")
    a = workspace_constants(scara, BOX, samples=SAMPLES, sos=False, cache=True, only=only)
    assert list(a) == list(only)
    for k in only:  # the same bounds as in the full set
        assert a[k].to_dict() == fresh[k].to_dict()
    b = workspace_constants(scara, BOX, samples=SAMPLES, sos=False, cache=True, only=only)
    assert _dicts(a) == _dicts(b)
    full = workspace_constants(scara, BOX, samples=SAMPLES, sos=False, cache=True)
    assert sorted(full) == sorted(fresh)  # not the subset's entry
    assert len(list(store.glob("constants-*.json"))) == 2
    with pytest.raises(ValueError, match="only"):
        workspace_constants(scara, BOX, samples=SAMPLES, only=("k_c",))


def test_proposals_only_inside_the_block(store):
    key = cache.proposal_key("grown-box", (1.0, 2.0), "x")
    cache.write_proposal("grown-box", key, {"box": [[0, 1]]})  # not enabled: nothing stored
    assert not list(store.glob("grown-box-*.json"))
    with cache.proposals():
        assert cache.read_proposal("grown-box", key) is None
        cache.write_proposal("grown-box", key, {"box": [[0, 1]]})
        assert cache.read_proposal("grown-box", key) == {"box": [[0, 1]]}
        with cache.proposals(False):
            assert cache.read_proposal("grown-box", key) is None
    assert cache.read_proposal("grown-box", key) is None
    assert key != cache.proposal_key("grown-box", (1.0, 2.0000000000000004), "x")


@pytest.mark.parametrize(
    "value",
    [
        {"box": [["not a number", 1.0]]},
        {"box": [[0.0, 1.0]]},
        {"box": [[1.0, 0.0], [0.0, 1.0]]},
        {"box": 5},
        {"box": [[0.0, float("inf")], [0.0, 1.0]]},
        {"nobox": 1},
    ],
)
def test_a_malformed_grown_box_is_a_miss_not_a_crash(value):
    from fpc_verify.search.repairs_e2e import _cached_box

    assert _cached_box(value, 2) is False


def test_a_well_formed_grown_box_is_used():
    from fpc_verify.search.repairs_e2e import _cached_box

    assert _cached_box({"box": [[0, 1], [-2.5, 3]]}, 2) == [(0.0, 1.0), (-2.5, 3.0)]
    assert _cached_box({"box": None}, 2) is None  # nothing grew: a cached answer too


def test_a_corrupt_lyapunov_proposal_is_proposed_again(store, monkeypatch):
    from fpc_verify.search import local_lyapunov as ll

    M = [[-1.0, 0.5], [0.0, -2.0]]
    calls = []
    real = ll._propose
    monkeypatch.setattr(ll, "_propose", lambda *a: calls.append(a) or real(*a))
    with cache.proposals():
        P = ll.propose_lyapunov(M)
        assert P is not None and len(calls) == 1
        assert ll.propose_lyapunov(M) == P and len(calls) == 1  # a hit
        key = cache.proposal_key("lyapunov", M, 1e-3)
        for bad in (
            {"P": 5},
            {"P": [[1.0]]},
            {"P": [[1.0, 2.0], [0.0, 1.0]]},
            {"P": [[-1, 0], [0, -1]]},
        ):
            cache.write_proposal("lyapunov", key, bad)
            assert ll.propose_lyapunov(M) == P  # proposed again, not the entry
        assert len(calls) == 5
        assert ll.propose_lyapunov(M) == P and len(calls) == 5  # the entry was overwritten
