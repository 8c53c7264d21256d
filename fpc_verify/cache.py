"""A disk cache of workspace constants: untrusted, so it can cost time but never a verdict.

``certify-gains`` spends most of a cold run proving the workspace constants of Properties 2-6
(:func:`fpc_verify.search.workspace_constants`); they depend on the robot, the joint box and the
search settings, not on the gains, so a second run on the same robot and box (another gain set, a
repair, a sweep) can reuse them. Entries live in ``$FPC_VERIFY_CACHE`` or else
``~/.cache/fpc-verify`` (files ``constants-<key>.json``), keyed by the sha256 of

* the robot file's bytes and a canonical print of the loaded model (x, H, g, F, T: covers files
  the robot file refers to, e.g. a URDF, and ``--set`` overrides);
* the workspace box (the floats, exactly), the samples and the other search settings;
* every source file of the package (:func:`source_hash`), so a code change invalidates them.

Nothing read from the cache is believed. A cached set of constants enters
:func:`fpc_verify.certify.certify` only if every entry is ``proved`` and passes
:func:`fpc_verify.kernel.witness.recheck_bound` against the robot and box of this run (the same
re-check ``fpc-verify recheck`` applies to a saved certificate: the witness's bisection tree is
re-proved leaf by leaf in ball arithmetic, the attained side re-derived at its stored point).
Anything else (an unreadable file, bad JSON, a wrong key, one failed re-check) makes the whole
entry a miss: the constants are recomputed and the entry rewritten. Writes are atomic (a
temporary file in the same directory, then ``os.replace``), so a crash never leaves half a file.

What is deliberately *not* cached: the compiled arb/Taylor models of the robot
(:mod:`fpc_verify.kernel.arbmodel`). They are the kernel's own evaluators, the thing every
re-check runs; loading them from a file anyone can write would make the re-check trust that
file. A warm run rebuilds them from the robot file (SCARA about 0.3 s, the 3-DOF arm several
seconds of sympy derivation), and likewise the saturation check, whose verdict has no witness.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from functools import lru_cache
from pathlib import Path

ENV = "FPC_VERIFY_CACHE"
FORMAT = "fpc-verify constants cache 1"
#: Largest cache file read (a constants entry with its witnesses is ~100 KiB).
MAX_BYTES = 32 * 2**20


def cache_dir() -> Path:
    """``$FPC_VERIFY_CACHE`` if set, else ``~/.cache/fpc-verify``."""
    env = os.environ.get(ENV)
    return Path(env) if env else Path.home() / ".cache" / "fpc-verify"


@lru_cache(maxsize=1)
def source_hash() -> str:
    """sha256 over every ``.py`` and ``.json`` file of the package (relative path and bytes)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        if p.suffix in (".py", ".json") and "__pycache__" not in p.parts and p.is_file():
            h.update(str(p.relative_to(root)).encode() + b"\0")
            h.update(hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()


def robot_hash(robot) -> str:
    """sha256 of the robot file's bytes (if it is a file) and of the loaded model's expressions."""
    import sympy as sp

    h = hashlib.sha256()
    src = getattr(robot, "source", "") or ""
    try:
        h.update(Path(src).read_bytes())
    except OSError:
        h.update(b"<no file>")
    for part in (robot.q, robot.x, robot.H, robot.g, robot.F, robot.T, robot.types):
        h.update(sp.srepr(part).encode() + b"\0")
    h.update(sp.srepr(robot.pitch_cos2).encode() + b"\0")
    h.update(sp.srepr(getattr(robot, "C_given", None)).encode())
    for p in robot.parameters:
        h.update(repr(p).encode() + b"\0")
    return h.hexdigest()


def constants_key(robot, box, **settings) -> str:
    """The cache key of ``workspace_constants(robot, box, **settings)``."""
    body = {
        "format": FORMAT,
        "robot": robot_hash(robot),
        "box": [[float(lo).hex(), float(hi).hex()] for lo, hi in box],
        "settings": {k: settings[k] for k in sorted(settings)},
        "source": source_hash(),
    }
    text = json.dumps(body, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _path(kind: str, key: str) -> Path:
    return cache_dir() / f"{kind}-{key}.json"


def read(kind: str, key: str) -> dict | None:
    """The stored JSON object, or None if absent, unreadable, too large or malformed."""
    p = _path(kind, key)
    try:
        if not p.is_file() or p.stat().st_size > MAX_BYTES:
            return None
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("key") != key:
        return None
    return doc


def write(kind: str, key: str, data: dict) -> bool:
    """Store ``data`` atomically; False (never an exception) when the directory is not writable."""
    d = cache_dir()
    tmp = None
    try:
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{kind}-", suffix=".tmp", dir=d)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump({"format": FORMAT, "key": key, **data}, fh, allow_nan=False)
        os.replace(tmp, _path(kind, key))
        return True
    except (OSError, ValueError, TypeError):
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        return False


def recheck_constants(robot, box, entries: dict, names=None) -> tuple[dict | None, str]:
    """Bounds rebuilt from cached ``Bound.to_dict()`` entries, each re-checked by the kernel.

    Returns ``(bounds, message)``; ``bounds`` is None unless every constant the robot has is
    present, ``proved``, has its attained side, and passes
    :func:`~fpc_verify.kernel.witness.recheck_bound` on ``box``. ``names``: the constants the
    entry must hold instead (``workspace_constants(..., only=names)``).
    """
    from fpc_verify.kernel.bound import Bound, constant_names
    from fpc_verify.kernel.witness import recheck_bound

    names = constant_names(robot.n) if names is None else list(names)
    if not isinstance(entries, dict) or sorted(entries) != sorted(names):
        return None, "cached entry does not hold exactly the constants asked for"
    out = {}
    for name in names:
        d = entries[name]
        if not isinstance(d, dict) or d.get("status") != "proved":
            return None, f"{name}: cached entry is not a proved bound"
        other = d.get("upper") if d.get("side") == "lower" else d.get("lower")
        if other is None:
            return None, f"{name}: cached entry has no attained side to re-derive"
        try:  # the shown sampled value lies in the enclosure, as workspace_constants makes it
            inside = float(d["lower"]) <= float(d["sampled"]) <= float(d["upper"])
        except (KeyError, TypeError, ValueError):
            inside = False
        if not inside:
            return None, f"{name}: cached sampled value is outside its enclosure"
        try:
            ok, msg = recheck_bound(robot, d, box, key=name)
            bound = Bound.from_dict(d) if ok else None
        except Exception as exc:  # noqa: BLE001 - a malformed entry is a miss, never a crash
            ok, msg = False, f"{name}: {type(exc).__name__}: {exc}"
        if not ok:
            return None, msg
        out[name] = bound
    return out, f"{len(out)} cached constants re-checked by the kernel"


def cached_constants(robot, box, compute, names=None, **settings):
    """``compute()`` (the workspace constants), or the cached ones once the kernel re-checks them.

    Returns ``(bounds, how)`` with ``how`` one of ``"hit"``, ``"miss"``, ``"rejected: ..."``.
    Only a result whose every constant is proved is stored (others cannot be re-checked).
    ``names``: the constants ``compute`` returns, if not all of the robot's (they must be in
    ``settings`` too, so that they are part of the key).
    """
    from fpc_verify.kernel.bound import Bound

    key = constants_key(robot, box, **settings)
    doc = read("constants", key)
    how = "miss"
    if doc is not None:
        from fpc_verify.progress import stage

        with stage("sound re-check"):
            bounds, msg = recheck_constants(robot, box, doc.get("constants"), names)
        if bounds is not None:
            return bounds, "hit"
        how = f"rejected: {msg}"
    bounds = compute()
    dicts = {k: (b.to_dict() if isinstance(b, Bound) else b) for k, b in bounds.items()}
    if all(d.get("status") == "proved" for d in dicts.values()):
        from fpc_verify.recheck import jsonable

        write("constants", key, {"constants": jsonable(dicts)})
    return bounds, how


# ----------------------------------------------------------------------------- proposals
#
# Search output (a repair's grown box, a Lyapunov matrix P proposed by the SDP) is untrusted:
# whatever is read here is checked again by the kernel in this run exactly as a freshly
# computed proposal would be (the box by the end-to-end re-certification, P by the local
# statement's check), so a stale or forged entry can cost a repair or a local verdict, never
# make one. Keys hash the inputs of the search and every source file of the package.

_PROPOSALS = [False]


def proposals(enabled: bool = True):
    """``with proposals(): ...``: the block may read and write cached search proposals."""
    from contextlib import contextmanager

    @contextmanager
    def _on():
        old = _PROPOSALS[0]
        _PROPOSALS[0] = bool(enabled)
        try:
            yield
        finally:
            _PROPOSALS[0] = old

    return _on()


def proposals_enabled() -> bool:
    return _PROPOSALS[0]


def proposal_key(kind: str, *parts) -> str:
    """sha256 of ``parts`` (their ``repr``: floats exactly), the kind and the source hash."""
    text = json.dumps([FORMAT, kind, source_hash(), [repr(p) for p in parts]])
    return hashlib.sha256(text.encode()).hexdigest()


def read_proposal(kind: str, key: str):
    """The stored ``value`` or None (also when proposals are not enabled)."""
    if not proposals_enabled():
        return None
    doc = read(kind, key)
    return None if doc is None else doc.get("value")


def write_proposal(kind: str, key: str, value) -> None:
    if proposals_enabled():
        write(kind, key, {"value": value})
