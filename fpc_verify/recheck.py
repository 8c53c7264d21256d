"""Saved certificates: write them (``certify-gains --out``) and re-verify them (``recheck``).

A saved certificate holds the scenario and robot file hashes (sha256 of the bytes), the
command-line inputs (``--set``, ``--workspace``), every workspace constant with its witness
(``Bound.to_dict()``), every derived quantity, every condition, the verdict, and a digest of all
of it. :func:`recheck` trusts no label, name or cached value in it; it uses exact or ball
arithmetic only (the trusted kernel, :mod:`fpc_verify.kernel`), no solver and no sampling:

0. the file is read with limits (a regular file of at most 16 MiB, UTF-8 JSON, finite numbers,
   bounded nesting) and validated against ``certificate.schema.json`` before any field is read;
1. the scenario and robot files are read and hashed, and the model used below is the one the
   scenario file actually loads: its robot file must be the hashed one (same resolved path,
   same bytes before and after loading); the scenario must reload to the stored gains,
   environment, targets, torque limits and workspace;
2. every constant is re-verified from its witness against the constant its *dictionary key*
   names (the entry's own ``name`` and ``side`` must agree, the witness must prove that claim on
   the workspace), with :func:`fpc_verify.kernel.witness.recheck_bound`; the certificate must
   hold exactly the constants the robot has; a constant that fails is used below as unproved;
3. the whole certificate is recomputed from those re-checked bounds and the reloaded scenario
   by :func:`fpc_verify.paper.certificate.certify` in ``given`` mode (the saved eps and alpha are
   re-checked by Sylvester's criterion in arb, the equilibrium by sign changes and the Krawczyk
   test; nothing else is taken from the file), and every field is compared with the stored one;
4. each listed correction is an entry of :mod:`fpc_verify.paper.correction_table`, at most
   once, tagged with its steps and the statuses they must have; those proof steps are NOT re-run
   (that needs the proof engine; ``fpc-verify check-proofs`` re-runs them), and the output says so;
5. the digest matches (an accident check only: it is an unkeyed sha256).

Any difference is reported with the field's path (``quantities.eps_3.lower``, ``gains.B[0]``).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

from fpc_verify.errors import InputError
from fpc_verify.model.files import read_bytes_limited, read_json_limited  # issue 14's limits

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
    "corrections",  # from the certifying run's proof steps; checked against the table only
)


def jsonable(obj):
    """Plain JSON types: tuples -> lists, numpy scalars -> Python numbers, objects -> their
    ``to_dict()``, non-finite floats -> None (a JSON round trip)."""
    text = json.dumps(obj, default=lambda o: o.to_dict() if hasattr(o, "to_dict") else o.item())
    return json.loads(text, parse_constant=lambda _: None)  # NaN, Infinity, -Infinity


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
            "frame": getattr(scenario, "frame", "world"),  # issue 11: gains per wall axis
        }
    )


@dataclass
class RecheckReport:
    """Outcome of :func:`recheck`: ``ok`` only if every check passed."""

    ok: bool
    checks: list[str]
    failures: list[str]

    def to_dict(self) -> dict:
        return asdict(self)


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
    numbers = isinstance(stored, int | float) and isinstance(fresh, int | float)
    if stored != fresh or (type(stored) is not type(fresh) and not numbers):
        return [f"{path}: stored {stored!r}, recomputed {fresh!r}"]
    return out


#: Deepest JSON nesting recheck accepts (the file itself is read with the limits of
#: :mod:`fpc_verify.model.files`: size, regular file, UTF-8, digits).
MAX_DEPTH = 40
SCHEMA_FILE = Path(__file__).with_name("certificate.schema.json")


def _check_values(src: str, doc) -> None:
    """Depth and finiteness, iteratively (no recursion on hostile input)."""
    stack = [(doc, (), 0)]
    while stack:
        v, path, depth = stack.pop()
        if depth > MAX_DEPTH or (isinstance(v, float) and not math.isfinite(v)):
            from fpc_verify.recheck_errors import field_path  # only for a rejected file

            deep = depth > MAX_DEPTH
            why = f"nested deeper than {MAX_DEPTH} levels" if deep else "expected a finite number"
            raise InputError(src, field_path(path), why)
        if isinstance(v, dict):
            stack += [(x, (*path, k), depth + 1) for k, x in v.items()]
        elif isinstance(v, list):
            stack += [(x, (*path, i), depth + 1) for i, x in enumerate(v)]


def load(path: str | Path) -> dict:
    """Read and validate a certificate (limits, JSON, schema); every problem is an InputError."""
    import jsonschema

    src = str(path)
    # NaN/Infinity are read here so that _check_values can name their field
    doc = read_json_limited(path, "max_certificate_bytes", nan=True)
    _check_values(src, doc)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(src, "format", f"not a fpc-verify certificate (expected {FORMAT!r})")
    schema = json.loads(SCHEMA_FILE.read_text())
    err = jsonschema.exceptions.best_match(jsonschema.Draft202012Validator(schema).iter_errors(doc))
    if err is not None:
        from fpc_verify.recheck_errors import schema_problem  # only for a rejected file

        raise InputError(src, *schema_problem(err))
    return doc


def _files(src: str, doc: dict, checks: list, fails: list) -> dict[str, bytes]:
    """Read and hash both files (the digest of the bytes actually read)."""
    out = {}
    for kind in ("scenario", "robot"):
        entry = doc["files"][kind]
        p = entry["path"]
        if not Path(p).is_file():
            raise InputError(src, f"files.{kind}.path", f"file not found: {p!r}")
        out[kind] = read_bytes_limited(p, "max_toml_bytes", f"files.{kind}.path")
        if hashlib.sha256(out[kind]).hexdigest() != entry["sha256"]:
            fails.append(f"files.{kind}.sha256: {p} changed since the certificate was saved")
        else:
            checks.append(f"{kind} file unchanged (sha256 {entry['sha256'][:12]}...)")
    return out


def _same_robot(src: str, doc: dict, scenario, read: dict[str, bytes]) -> list[str]:
    """The robot the scenario loaded is the certified, hashed file (path and bytes)."""
    used = Path(scenario.robot.source).resolve()
    named = Path(doc["files"]["robot"]["path"]).resolve()
    if used != named:
        return [f"files.robot.path: the scenario file loads the robot {used}, not {named}"]
    if Path(scenario.source).resolve() != Path(doc["files"]["scenario"]["path"]).resolve():
        return ["files.scenario.path: the scenario was loaded from another file"]
    now = read_bytes_limited(used, "max_toml_bytes", "files.robot.path")
    if now != read["robot"]:
        return ["files.robot.sha256: the robot file changed while it was being read"]
    return []


def recheck(path: str | Path) -> RecheckReport:
    """Re-verify a saved certificate; see the module docstring for the steps."""
    from fpc_verify.kernel.functions import constant_names
    from fpc_verify.kernel.witness import recheck_bound
    from fpc_verify.model.scenario import load_scenario
    from fpc_verify.paper.certificate import certify

    src = str(path)
    doc = load(path)
    checks, fails = [], []
    read = _files(src, doc, checks, fails)
    inputs = doc["inputs"]
    scenario = load_scenario(
        doc["files"]["scenario"]["path"], inputs["overrides"], inputs["workspace"]
    )
    same = _same_robot(src, doc, scenario, read)
    fails += same
    if not same:
        checks.append("the model is derived from the hashed robot file the scenario loads")
    d = diff(doc["scenario_data"], scenario_data(scenario), "scenario_data")
    fails += d
    if not d:
        checks.append("scenario reloads to the certified gains, environment, targets, workspace")
    names = constant_names(scenario.robot.n)
    stored = doc["constants"]
    fails += [f"constants.{k}: missing" for k in names if k not in stored]
    fails += [f"constants.{k}: not a constant of this robot" for k in stored if k not in names]
    box = tuple(tuple(b) for b in scenario.workspace)
    used = {}
    for name in [k for k in names if k in stored]:
        b = stored[name]
        try:
            ok, msg = recheck_bound(scenario.robot, b, box, key=name)
        except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError) as exc:
            ok, msg = False, f"malformed bound: {exc}"
        (checks if ok else fails).append(f"constants.{name}: {msg}")
        # a bound that fails its re-check enters the recomputation as unproved
        used[name] = b if ok else {**b, "status": "not refuted", "witness": {}}
    try:
        given = {"sdp": doc["sdp"], "equilibrium": doc["equilibrium"]}  # re-verified, not trusted
        cert = certify(scenario, used, sound=doc["sound"], given=given)
        if doc.get("statements") is not None:  # issue 11: 1', 1'', local, in given mode
            from fpc_verify.paper.statements import attach_statements

            checks += attach_statements(cert, scenario, given=doc["statements"])
        fresh = jsonable(cert.to_dict())
    except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError) as exc:
        fails.append(f"recomputation failed on the stored data: {type(exc).__name__}: {exc}")
        return RecheckReport(False, checks, fails)
    old = {k: v for k, v in doc.items() if k not in NOT_RECOMPUTED}
    fresh = {k: v for k, v in fresh.items() if k not in NOT_RECOMPUTED}
    if old.get("statements") is not None:  # obstructions (search output) are not compared
        from fpc_verify.paper.statements import comparable

        redone = {e.get("id") for e in fresh.get("statements") or []}
        old["statements"] = comparable(old["statements"], skip_local="local" not in redone)
        fresh["statements"] = comparable(fresh.get("statements"))
    d = diff(old, fresh)
    fails += d
    if not d:
        checks.append(
            "every quantity, condition and the verdict recomputed identically "
            "(ball arithmetic, no solver, no sampling)"
        )
    fails += _corrections_listed(doc, checks)
    if digest(doc) != doc["digest"]:
        fails.append("digest: the file's content was edited after it was saved")
    else:
        checks.append("digest matches")
    return RecheckReport(not fails, checks, fails)


def _corrections_listed(doc: dict, checks: list) -> list[str]:
    """Each listed correction is an entry of the table, at most once, tagged with exactly its
    steps and the statuses they must have (printed ones ``refuted``, corrected ones ``proved``
    or ``cited``). The steps themselves are not re-run here (that needs the proof engine;
    ``fpc-verify check-proofs`` re-runs them), and the check line says so."""
    import re

    from fpc_verify.paper.correction_table import CORRECTION_TABLE

    def form(text, refuted, corrected):  # the one string certify lists for this entry
        tags = [re.escape(i) + " refuted" for i in refuted]
        tags += [re.escape(i) + " (?:proved|cited)" for i in corrected]
        return re.compile(re.escape(text) + r" \[proof steps: " + ", ".join(tags) + r"\]")

    forms = [(e[0], form(*e)) for e in CORRECTION_TABLE]
    out, seen = [], set()
    for c in doc.get("corrections", []):
        text = next((t for t, f in forms if isinstance(c, str) and f.fullmatch(c)), None)
        if text is None or text in seen:
            out.append(f"corrections: {str(c)[:60]!r} is not a correction of the table (or twice)")
        seen.add(text)
    if not out:
        n = len(doc.get("corrections", []))
        checks.append(
            f"corrections: {n} listed, each a table entry with the step statuses it needs "
            "(the proof steps are not re-run here; fpc-verify check-proofs re-runs them)"
        )
    return out


from fpc_verify._callable import callable_module  # noqa: E402 - the module is also the API call

callable_module(__name__)
