"""``fpc-verify simulate SCENARIO --replay counterexample.json``: re-run a saved counterexample.

The run is repeated with the same scenario (file and overrides), run settings, initial state,
parameters and seed; every accumulated output of the simulator (and, for a Lyapunov
counterexample, every recorded sample of V) is compared bit for bit (``float.hex``) with the
saved ones.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from fpc_verify.errors import InputError
from fpc_verify.scale.falsify import Counterexample, lyap_settings
from fpc_verify.scale.runs import Runs, RunSettings, full_batch, record_batch


@dataclass
class Replay:
    counterexample: Counterexample
    reproduced: bool
    compared: int
    mismatches: list[str] = field(default_factory=list)
    status: str = ""

    def to_dict(self) -> dict:
        return {
            "reproduced": self.reproduced,
            "compared": self.compared,
            "mismatches": list(self.mismatches),
            "status": self.status,
            "kind": self.counterexample.kind,
            "detail": self.counterexample.detail,
            "value": self.counterexample.value,
        }


def load(path: str | Path) -> Counterexample:
    p = Path(path)
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(str(path), "", "no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(str(path), "", f"not a counterexample JSON file: {exc}") from None
    if not isinstance(d, dict):
        raise InputError(str(path), "", "not a counterexample JSON object")
    return Counterexample.from_dict(d, str(path))


def replay(scenario: str | Path, path: str | Path) -> Replay:
    """Re-run the counterexample saved at ``path`` on ``scenario``; compare bit for bit."""
    from fpc_verify.model.scenario import load_scenario

    cx = load(path)
    sc = load_scenario(scenario, cx.overrides)
    try:
        settings = RunSettings(**cx.settings)
        one = Runs.from_dict(cx.run)
    except (TypeError, KeyError, ValueError) as exc:
        raise InputError(str(path), "run", f"malformed run: {exc}") from None
    res = full_batch(sc, one, settings)
    got = {
        "out_hex": [float(v).hex() for v in res.out[0]],
        "final_hex": [float(v).hex() for v in res.final[0]],
        "status": res.results[0].status,
    }
    if "V_hex" in cx.outputs:
        _, _, V, _, _ = record_batch(sc, one, lyap_settings(sc, settings.eps))
        got["V_hex"] = [float(v).hex() for v in V[0]]
    bad, n = [], 0
    for key, want in cx.outputs.items():
        have = got.get(key)
        if isinstance(want, list):
            n += len(want)
            if have is None or len(have) != len(want):
                bad.append(f"{key}: length {None if have is None else len(have)} != {len(want)}")
                continue
            diff = [i for i, (a, b) in enumerate(zip(have, want, strict=True)) if a != b]
            if diff:
                bad.append(
                    f"{key}[{diff[0]}]: {have[diff[0]]} != {want[diff[0]]} ({len(diff)} differ)"
                )
        else:
            n += 1
            if have != want:
                bad.append(f"{key}: {have!r} != {want!r}")
    return Replay(cx, not bad, n, bad, got["status"])
