"""The generated files in real renderers: pdflatex compiles the .tex, headless Chromium draws
the HTML (sections, MathML, SVG plots, the verdict banner on top)."""

from __future__ import annotations

import re
import shutil
import struct
import subprocess
import zlib

import numpy as np
import pytest

from fpc_verify.model.scenario import load_scenario
from fpc_verify.report import gather, render_html, render_latex
from fpc_verify.report.latex import compile_pdf
from tests.test_report_support import (
    SCENARIOS,
    certificate_dict,
    chromium,
    chromium_run,
    proofs_dict,
    simulation_results,
)


def _data(name: str, verdict: str = "not certified") -> dict:
    sc = load_scenario(SCENARIOS[name])
    return gather(
        sc,
        certificate_dict(verdict, [s.name for s in sc.robot.q]),
        proofs_dict(sc.name),
        simulation_results(sc),
        output="r.html",
    )


def read_png(path) -> np.ndarray:
    """The screenshot as an (h, w, 3) array: Pillow if installed, else a small decoder of the
    8-bit RGB/RGBA non-interlaced PNGs Chromium writes (slow, but no dependency)."""
    try:
        from PIL import Image
    except ImportError:
        return _decode_png(path)
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB")).astype(np.int32)


def _decode_png(path) -> np.ndarray:
    raw = path.read_bytes()
    assert raw[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w = 8, b"", None
    while pos < len(raw):
        (length,), kind = struct.unpack(">I", raw[pos : pos + 4]), raw[pos + 4 : pos + 8]
        body = raw[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0
            ch = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    data = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 1 + w * ch)
    out = np.zeros((h, w * ch), dtype=np.int32)
    prev = np.zeros(w * ch, dtype=np.int32)
    for y in range(h):
        f, line = data[y, 0], data[y, 1:].astype(np.int32)
        cur = np.zeros_like(line)
        if f in (0, 2):
            cur = (line + (prev if f == 2 else 0)) % 256
        else:  # Sub, Average, Paeth depend on the left pixel: go byte by byte
            for i in range(len(line)):
                a = cur[i - ch] if i >= ch else 0
                b, c = prev[i], prev[i - ch] if i >= ch else 0
                if f == 1:
                    pred = a
                elif f == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[i] = (line[i] + pred) % 256
        out[y], prev = cur, cur
    return out.reshape(h, w, ch)[:, :, :3]


def _near(img: np.ndarray, rgb, tol: int = 40) -> np.ndarray:
    return np.all(np.abs(img - np.array(rgb)) <= tol, axis=2)


needs_pdflatex = pytest.mark.skipif(
    shutil.which("pdflatex") is None, reason="pdflatex not installed (CI installs texlive)"
)
needs_chromium = pytest.mark.skipif(
    chromium() is None, reason="chromium not installed (CI installs it)"
)


@needs_pdflatex
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_latex_compiles_with_pdflatex(name, tmp_path):
    pdf = compile_pdf(render_latex(_data(name)))
    assert pdf.startswith(b"%PDF-") and pdf.rstrip().endswith(b"%%EOF")
    if shutil.which("pdftotext"):  # poppler-utils: read the PDF back
        (tmp_path / "r.pdf").write_bytes(pdf)
        text = subprocess.run(
            ["pdftotext", "-layout", str(tmp_path / "r.pdf"), "-"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        assert text.count("\f") >= 4  # pages
        assert text.index("NOT CERTIFIED") < text.index("Scenario")
        for title in (
            "Robot model",
            "Proof check",
            "Certificate",
            "Simulation",
            "Provenance",
            "Figure 5",
        ):
            assert title in text


@needs_pdflatex
def test_pdflatex_errors_are_reported():
    with pytest.raises(RuntimeError, match="pdflatex failed"):
        compile_pdf("\\documentclass{article}\\begin{document}\\undefinedmacro\\end{document}")


@needs_chromium
def test_chromium_renders_the_html(tmp_path):
    page = tmp_path / "r.html"
    page.write_text(render_html(_data("anthropomorphic")), encoding="utf-8")
    dom = chromium_run(page.as_uri(), "--dump-dom")
    assert dom.returncode == 0, dom.stderr[-2000:]
    html = dom.stdout
    for sid in (
        "summary",
        "scenario",
        "model",
        "proofs",
        "certificate",
        "simulation",
        "provenance",
    ):
        assert f'id="{sid}"' in html
    assert html.count("<math") >= 10 and html.count("<polyline") >= 5 * 3
    assert len(re.findall(r'<figure class="plot"', html)) == 5

    shot = tmp_path / "shot.png"
    res = chromium_run(
        page.as_uri(), f"--screenshot={shot}", "--window-size=1200,12000", "--hide-scrollbars"
    )
    assert res.returncode == 0 and shot.exists(), res.stderr[-2000:]
    img = read_png(shot)
    top = img[:200]
    assert _near(top, (0xB4, 0x23, 0x18), 10).sum() > 20000  # the red NOT CERTIFIED banner
    # the plots are drawn: many pixels of the first two series colours (used nowhere else)
    assert _near(img, (0, 114, 178)).sum() > 2000 and _near(img, (213, 94, 0)).sum() > 2000
    rows_with_ink = np.any(img.sum(axis=2) < 300, axis=1).sum()
    assert rows_with_ink > 1000  # text all the way down, not a blank page
