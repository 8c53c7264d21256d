"""Issue 10.5: the committed proof documents in proofs/ are what the steps generate now."""

from __future__ import annotations

from fpc_verify.cli import main

from .conftest import ROOT

DOCS = ROOT / "proofs"


def test_proof_documents_are_not_stale(tmp_path, capsys):
    """Regenerate with ``check-proofs --markdown`` into a temp dir and compare byte for byte.
    On failure run ``fpc-verify check-proofs --markdown proofs/`` and commit the result."""
    assert main(["check-proofs", "--markdown", str(tmp_path)]) == 0
    capsys.readouterr()
    fresh = {p.name: p.read_text() for p in tmp_path.glob("*.md")}
    committed = {p.name: p.read_text() for p in DOCS.glob("*.md")}
    assert sorted(fresh) == sorted(committed), "documents added or removed: regenerate proofs/"
    stale = [name for name in fresh if fresh[name] != committed[name]]
    assert not stale, (
        f"stale proof documents {stale}: run fpc-verify check-proofs --markdown proofs/"
    )


def test_proof_documents_are_readable_and_deterministic():
    texts = {p.name: p.read_text() for p in DOCS.glob("*.md")}
    assert {"proposition1.md", "section4.md", "definition1.md", "property7.md"} <= set(texts)
    for name, text in texts.items():
        assert str(ROOT) not in text and "/tmp/" not in text, name  # no absolute paths
        assert "seconds" not in text, name  # no timings
    p1 = texts["proposition1.md"]
    # the paper's notation: equation numbers, each step's claim, status, method and evidence
    assert "### P1.33 (33): refuted" in p1 and "### P1.33c (33): proved (added)" in p1
    assert "- method: " in p1 and "- evidence: " in p1 and "```text" in p1
    assert "machine-proved" in p1 and "cited: Lyapunov's direct method" in p1
    assert "### item1: refuted" in texts["definition1.md"]
