"""Shared fixtures: paths of the bundled files and a helper to write variants of them."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = ROOT / "robots"


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    """The constants cache of fpc_verify.cache goes to a fresh directory, not ~/.cache."""
    import os

    old = os.environ.get("FPC_VERIFY_CACHE")
    os.environ["FPC_VERIFY_CACHE"] = str(tmp_path_factory.mktemp("fpc-verify-cache"))
    yield
    if old is None:
        os.environ.pop("FPC_VERIFY_CACHE", None)
    else:
        os.environ["FPC_VERIFY_CACHE"] = old


@pytest.fixture
def robots_dir() -> Path:
    return ROBOTS


@pytest.fixture
def variant(tmp_path):
    """Copy a bundled file with text replacements: ``variant("scara.toml", old, new)``."""

    def make(name: str, *pairs: str, filename: str | None = None) -> Path:
        text = (ROBOTS / name).read_text()
        for old, new in zip(pairs[::2], pairs[1::2], strict=True):
            assert old in text, f"fixture bug: {old!r} not in {name}"
            text = text.replace(old, new, 1)
        out = tmp_path / (filename or name)
        out.write_text(text)
        for dep in ROBOTS.glob("*.toml"):  # scenario files refer to robots by relative path
            if not (tmp_path / dep.name).exists():
                (tmp_path / dep.name).write_text(dep.read_text())
        return out

    return make
