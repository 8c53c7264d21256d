"""Write a saved certificate (``certify-gains --out``): the document and its atomic save.

Kept apart from :mod:`fpc_verify.recheck`, which only reads certificates, so that the code a
recheck loads (its trusted base) holds no writer.
"""

from __future__ import annotations

import datetime
import hashlib
import json
import os
import tempfile
from pathlib import Path

from fpc_verify import __version__
from fpc_verify.recheck import FORMAT, digest, jsonable, scenario_data


def sha256_file(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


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
