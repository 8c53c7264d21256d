"""The one-line error of a certificate that recheck rejects: field paths and schema problems.

Imported only when a certificate is rejected, so it is not part of what an accepted recheck
loads.
"""

from __future__ import annotations


def field_path(path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def schema_problem(err) -> tuple[str, str]:
    """(field, problem) of a jsonschema error, in the words of the one-line error."""
    path = list(err.absolute_path)
    v, val = err.validator, err.validator_value
    if v == "type":
        kinds = [val] if isinstance(val, str) else list(val)
        kinds = [k for k in kinds if k != "null"] or kinds  # null marks "none"; name the type
        words = {"number": "a number", "integer": "an integer", "string": "a string",
                 "boolean": "true or false", "array": "a list", "object": "a table (JSON object)",
                 "null": "null"}  # fmt: skip
        return field_path(path), "expected " + " or ".join(words.get(k, k) for k in kinds)
    if v == "required":
        missing = next((k for k in val if k not in err.instance), "?")
        return field_path([*path, missing]), "missing"
    if v == "additionalProperties":
        known = set(err.schema.get("properties", {}))
        extra = next((k for k in err.instance if k not in known), "?")
        return field_path([*path, extra]), "unknown field"
    if v in ("enum", "const"):
        opts = val if v == "enum" else [val]
        return field_path(path), "expected " + " or ".join(repr(o) for o in opts)
    if v == "pattern":
        return field_path(path), "malformed (expected a sha256 hex digest)"
    return field_path(path), err.message[:120]
