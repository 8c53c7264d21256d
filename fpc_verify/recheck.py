"""Saved certificates: write them (``certify-gains --out``) and re-verify them (``recheck``).

A saved certificate holds the scenario and robot file hashes (sha256 of the bytes), the
command-line inputs (``--set``, ``--workspace``), every workspace constant with its witness
(``Bound.to_dict()``), every derived quantity, every condition, the verdict, and a digest of all
of it. :func:`recheck` uses exact or ball arithmetic only, no solver and no sampling:

1. the files still hash to the stored values, and the scenario reloads to the stored gains,
   environment, targets, torque limits and workspace;
2. every bound is re-verified from its witness with :func:`fpc_verify.search.recheck_bound`;
3. the whole certificate is recomputed from the stored bounds by
   :func:`fpc_verify.certify.certify` in ``given`` mode (the SDP's eps and alpha are re-checked
   by Sylvester's criterion in arb, the equilibrium by sign changes and the Krawczyk test), and
   every field is compared with the stored one;
4. the digest matches.

Any difference is reported with the field's path (``quantities.eps_3.lower``, ``gains.B[0]``).
"""

from __future__ import annotations

import datetime
import hashlib
import json
import math
import os
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

from fpc_verify import __version__
from fpc_verify.errors import InputError

FORMAT = "fpc-verify certificate 1"
#: Not recomputed by recheck (advice, or what recheck reads as input, or paths as typed, which
#: ``files`` holds resolved and hashed); covered by the digest.
NOT_RECOMPUTED = (
    "repairs",
    "files",
    "inputs",
    "digest",
    "format",
    "meta",
    "scenario_data",
    "source",
    "robot",
    "corrections",  # from the proof steps of the certifying run (certify.apply_corrections)
)


def jsonable(obj):
    """Plain JSON types: tuples -> lists, numpy scalars -> float, non-finite floats -> None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, str | int):
        return obj
    if hasattr(obj, "item") and not isinstance(obj, dict):  # numpy scalar
        obj = obj.item()
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if hasattr(obj, "to_dict"):
        return jsonable(obj.to_dict())
    return obj


def sha256_file(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def digest(doc: dict) -> str:
    body = {k: v for k, v in doc.items() if k != "digest"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def scenario_data(scenario) -> dict:
    """What the certificate is about, for comparison with a reload of the scenario file."""
    return jsonable(
        {
            "gains": asdict(scenario.gains),
            "environment": asdict(scenario.environment),
            "targets": asdict(scenario.targets),
            "workspace": scenario.workspace,
            "T": [float(t) for t in scenario.robot.T],
            "n": scenario.robot.n,
            "m": scenario.robot.m,
        }
    )


def document(cert, scenario, overrides=(), workspace_arg: str | None = None) -> dict:
    doc = jsonable(cert.to_dict())
    doc["format"] = FORMAT
    doc["files"] = {
        "scenario": {
            "path": str(Path(scenario.source).resolve()),
            "sha256": sha256_file(scenario.source),
        },
        "robot": {
            "path": str(Path(scenario.robot.source).resolve()),
            "sha256": sha256_file(scenario.robot.source),
        },
    }
    doc["inputs"] = {"overrides": list(overrides), "workspace": workspace_arg}
    doc["scenario_data"] = scenario_data(scenario)
    doc["meta"] = {
        "fpc_verify": __version__,
        "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }
    doc["digest"] = digest(doc)
    return doc


def save(doc: dict, path: str | Path) -> None:
    """Write atomically: a failure leaves no partial file behind."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=".cert-", suffix=".json", dir=path.parent or ".")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(doc, fh, indent=1, allow_nan=False)
            fh.write("\n")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@dataclass
class RecheckReport:
    """Outcome of :func:`recheck`: ``ok`` only if every check passed."""

    ok: bool
    checks: list[str]
    failures: list[str]

    def to_dict(self) -> dict:
        return {"ok": self.ok, "checks": self.checks, "failures": self.failures}


def diff(stored, fresh, path: str = "") -> list[str]:
    """Paths where two JSON values differ (floats compared exactly: recomputation is bitwise)."""
    out = []
    if isinstance(stored, dict) and isinstance(fresh, dict):
        for k in sorted(set(stored) | set(fresh)):
            p = f"{path}.{k}" if path else k
            if k not in stored:
                out.append(f"{p}: missing from the certificate")
            elif k not in fresh:
                out.append(f"{p}: not produced by the recomputation")
            else:
                out += diff(stored[k], fresh[k], p)
        return out
    if isinstance(stored, list) and isinstance(fresh, list):
        if len(stored) != len(fresh):
            return [f"{path}: {len(stored)} entries stored, {len(fresh)} recomputed"]
        for i, (a, b) in enumerate(zip(stored, fresh, strict=True)):
            key = a.get("id") if isinstance(a, dict) and "id" in a else i
            out += diff(a, b, f"{path}[{key}]")
        return out
    if type(stored) is not type(fresh) and not (
        isinstance(stored, int | float) and isinstance(fresh, int | float)
    ):
        return [f"{path}: stored {stored!r}, recomputed {fresh!r}"]
    if stored != fresh:
        return [f"{path}: stored {stored!r}, recomputed {fresh!r}"]
    return out


def load(path: str | Path) -> dict:
    src = str(path)
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise InputError(src, "", f"cannot read: {exc.strerror or exc}") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(src, "", f"malformed JSON: {exc.msg} at line {exc.lineno}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(src, "format", f"not a fpc-verify certificate (expected {FORMAT!r})")
    for key in ("files", "inputs", "constants", "conditions", "scenario_data", "digest"):
        if key not in doc:
            raise InputError(src, key, "missing")
    return doc


def recheck(path: str | Path) -> RecheckReport:
    """Re-verify a saved certificate; see the module docstring for the four steps."""
    from fpc_verify.certify import certify
    from fpc_verify.kernel.witness import recheck_bound
    from fpc_verify.model.scenario import load_scenario

    src = str(path)
    doc = load(path)
    checks, fails = [], []
    files = doc["files"]
    for kind in ("scenario", "robot"):
        entry = files.get(kind) or {}
        p = entry.get("path")
        if not p or not Path(p).is_file():
            raise InputError(src, f"files.{kind}.path", f"file not found: {p!r}")
        if sha256_file(p) != entry.get("sha256"):
            fails.append(f"files.{kind}.sha256: {p} changed since the certificate was saved")
        else:
            checks.append(f"{kind} file unchanged (sha256 {entry['sha256'][:12]}...)")
    inputs = doc["inputs"]
    scenario = load_scenario(
        files["scenario"]["path"], inputs.get("overrides") or [], inputs.get("workspace")
    )
    d = diff(doc["scenario_data"], scenario_data(scenario), "scenario_data")
    fails += d
    if not d:
        checks.append("scenario reloads to the certified gains, environment, targets, workspace")
    for name, b in doc["constants"].items():
        try:
            ok, msg = recheck_bound(scenario.robot, b, tuple(scenario.workspace))
        except InputError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            ok, msg = False, f"malformed bound: {exc}"
        (checks if ok else fails).append(f"constants.{name}: {msg}")
    fresh = jsonable(
        certify(
            scenario,
            doc["constants"],
            sound=doc.get("sound", True),
            given={"sdp": doc.get("sdp"), "equilibrium": doc.get("equilibrium")},
        ).to_dict()
    )
    stored = {k: v for k, v in doc.items() if k not in NOT_RECOMPUTED}
    fresh = {k: v for k, v in fresh.items() if k not in NOT_RECOMPUTED}
    d = diff(stored, fresh)
    fails += d
    if not d:
        checks.append(
            "every quantity, condition and the verdict recomputed identically "
            "(ball arithmetic, no solver, no sampling)"
        )
    if digest(doc) != doc["digest"]:
        fails.append("digest: the file's content was edited after it was saved")
    else:
        checks.append("digest matches")
    return RecheckReport(not fails, checks, fails)


from fpc_verify._callable import callable_module  # noqa: E402 - the module is also the API call

callable_module(__name__)
