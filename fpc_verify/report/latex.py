"""LaTeX view of the report data, and its PDF through ``pdflatex``.

Markup lives in ``templates/report.tex.j2`` (delimiters ``<< >>``, ``<% %>``, ``<# #>`` so
TeX braces need no escaping). Every value printed is LaTeX-escaped by default (the template's
``finalize``); only sympy's LaTeX and the template's own macros are marked :class:`Tex`.
Plots are drawn with PDF path operators (``\\pdfliteral``): no picture package is needed and
the ``.tex`` stays one self-contained file. Packages used are all in Debian's
texlive-latex-base / texlive-latex-recommended.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import unicodedata
from pathlib import Path

import jinja2

from fpc_verify.errors import InputError
from fpc_verify.report.plots import geometry
from fpc_verify.report.templating import loader, num

PLOT_W, PLOT_H = 440.0, 175.0
PDFLATEX_HELP = (
    "writing a PDF needs pdflatex, which is not installed here; install it "
    "(Debian/Ubuntu: apt-get install texlive-latex-base texlive-latex-recommended) "
    "or write a .tex report and compile it with pdflatex elsewhere"
)


class Tex(str):
    """A string that is already LaTeX: printed verbatim."""


_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "|": r"\textbar{}",
    '"': "''",
    "\n": " ",
    "\r": " ",
    "\t": " ",
}
_MATH = {
    "≈": r"\approx",
    "≤": r"\leq",
    "≥": r"\geq",
    "−": "-",
    "±": r"\pm",
    "×": r"\times",
    "·": r"\cdot",
    "∈": r"\in",
    "→": r"\to",
    "←": r"\leftarrow",
    "≠": r"\neq",
    "∞": r"\infty",
    "‖": r"\|",
    "°": r"^\circ",
    "√": r"\surd",
    "∑": r"\sum",
    "∫": r"\int",
    "∂": r"\partial",
    "⊂": r"\subset",
    "⊆": r"\subseteq",
    "∀": r"\forall",
    "∃": r"\exists",
    "⇒": r"\Rightarrow",
    "⟹": r"\Longrightarrow",
    "⇔": r"\Leftrightarrow",
    "≡": r"\equiv",
    "∝": r"\propto",
    "α": r"\alpha",
    "β": r"\beta",
    "γ": r"\gamma",
    "δ": r"\delta",
    "ε": r"\varepsilon",
    "ϵ": r"\epsilon",
    "ζ": r"\zeta",
    "η": r"\eta",
    "θ": r"\theta",
    "ϑ": r"\vartheta",
    "κ": r"\kappa",
    "λ": r"\lambda",
    "μ": r"\mu",
    "ν": r"\nu",
    "ξ": r"\xi",
    "π": r"\pi",
    "ρ": r"\rho",
    "ϱ": r"\varrho",
    "σ": r"\sigma",
    "ς": r"\varsigma",
    "τ": r"\tau",
    "φ": r"\phi",
    "ϕ": r"\phi",
    "χ": r"\chi",
    "ψ": r"\psi",
    "ω": r"\omega",
    "Γ": r"\Gamma",
    "Δ": r"\Delta",
    "Θ": r"\Theta",
    "Λ": r"\Lambda",
    "Σ": r"\Sigma",
    "Φ": r"\Phi",
    "Ψ": r"\Psi",
    "Ω": r"\Omega",
    **{chr(0x2080 + k): f"_{{{k}}}" for k in range(10)},
    "²": "^{2}",
    "³": "^{3}",
    "¹": "^{1}",
    "⁻": "^{-}",
    "ᵀ": "^{T}",
}
_TEXT = {
    "—": "---",
    "–": "--",
    "‘": "`",
    "’": "'",
    "“": "``",
    "”": "''",
    "…": r"\dots{}",
    "\u00a0": "~",
    "✓": "yes",
    "✗": "no",
}
_COMBINING = {"\u0307": r"\dot", "\u0304": r"\bar", "\u0302": r"\hat", "\u0303": r"\tilde"}


def escape_tex(value) -> str:
    """Plain text -> LaTeX text: specials escaped, known Unicode as math, others named."""
    s = unicodedata.normalize("NFC", str(value))
    out = []
    i = 0
    while i < len(s):
        ch = s[i]
        nxt = s[i + 1] if i + 1 < len(s) else ""
        if nxt in _COMBINING and ch.isalpha():  # q + combining dot -> $\dot{q}$
            out.append(f"${_COMBINING[nxt]}{{{_MATH.get(ch, ch)}}}$")
            i += 2
            continue
        decomposed = unicodedata.normalize("NFD", ch)
        if ch in _SPECIAL:
            out.append(_SPECIAL[ch])
        elif ch in _MATH:
            out.append(f"${_MATH[ch]}$")
        elif ch in _TEXT:
            out.append(_TEXT[ch])
        elif ord(ch) < 128:
            out.append(ch)
        elif len(decomposed) == 2 and decomposed[1] in _COMBINING and ord(decomposed[0]) < 128:
            out.append(f"${_COMBINING[decomposed[1]]}{{{decomposed[0]}}}$")
        elif len(decomposed) > 1 and ord(decomposed[0]) < 128:  # accented letter: drop accent
            out.append(decomposed[0])
        else:
            out.append(f"[U+{ord(ch):04X}]")
        i += 1
    return "".join(out)


_GREEK = {
    "mu": r"\mu",
    "beta": r"\beta",
    "kappa": r"\kappa",
    "eps": r"\epsilon",
    "alpha": r"\alpha",
    "sigma": r"\sigma",
    "theta": r"\theta",
    "tau": r"\tau",
}
_SYMBOL = re.compile(r"([A-Za-z]+)(?:_([A-Za-z0-9]+))?")


def symbol_tex(name) -> Tex:
    """``K_P`` -> ``$K_{P}$``, ``sigma_s`` -> ``$\\sigma_{s}$``; anything else escaped text."""
    m = _SYMBOL.fullmatch(str(name))
    if not m:
        return Tex(escape_tex(name))
    base, sub = m.group(1), m.group(2)
    base = _GREEK.get(base, base if len(base) == 1 else rf"\mathrm{{{base}}}")
    return Tex(f"${base}_{{{sub}}}$" if sub else f"${base}$")


def path_tex(value) -> Tex:
    """A path or identifier that may break after ``/``, ``_``, ``.`` and ``,`` in a narrow cell."""
    text = escape_tex(value)
    for mark in ("/", "\\_", ",", "."):
        text = text.replace(mark, mark + "\\allowbreak{}")
    return Tex(text)


def _finalize(value):
    if isinstance(value, Tex):
        return value
    if value is None:
        return ""
    return escape_tex(value)


def _raw(value) -> Tex:
    return Tex("" if value is None else str(value))


def _blend(rgb, opacity: float) -> list[float]:
    """Colour ``rgb`` at ``opacity`` over white (PDF without transparency groups)."""
    return [round(1 - opacity * (1 - c), 3) for c in rgb]


def pdf_plot(spec: dict, width: float = PLOT_W, height: float = PLOT_H) -> dict:
    """PDF-coordinate geometry of a plot spec (origin bottom-left, units bp)."""
    g = geometry(spec, width, height, left=46, right=6, top=6, bottom=26, flip=False)
    for s in g["series"]:
        blended = _blend(s["rgb"], s["opacity"])
        s["rgb_pdf"] = " ".join(f"{c:g}" for c in blended)
        s["rgb_csv"] = ",".join(f"{c:g}" for c in blended)
        s["path"] = [f"{x:g} {y:g}" for x, y in s["points"]]
    for h in g["hlines"]:
        h["rgb_pdf"] = " ".join(f"{c:g}" for c in h["rgb"])
    return g


def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=loader(),
        autoescape=False,
        undefined=jinja2.StrictUndefined,
        block_start_string="<%",
        block_end_string="%>",
        variable_start_string="<<",
        variable_end_string=">>",
        comment_start_string="<#",
        comment_end_string="#>",
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        finalize=_finalize,
    )
    env.filters["num"] = num
    env.filters["raw"] = _raw
    env.filters["tex"] = escape_tex
    env.filters["sym"] = symbol_tex
    env.filters["path"] = path_tex
    env.globals["pdf_geometry"] = pdf_plot
    return env


def render_latex(data: dict) -> str:
    """The report as a LaTeX document (a str)."""
    return environment().get_template("report.tex.j2").render(**data)


# ----------------------------------------------------------------------------- PDF


def pdflatex_path() -> str | None:
    return shutil.which("pdflatex")


def require_pdflatex() -> str:
    """The pdflatex executable, or an :class:`InputError` saying how to get it."""
    exe = pdflatex_path()
    if exe is None:
        raise InputError("command line", "--report", PDFLATEX_HELP)
    return exe


def compile_pdf(tex: str, timeout: float = 180.0) -> bytes:
    """Run pdflatex twice (cross references, longtable widths) on ``tex``; the PDF's bytes.

    Raises ``RuntimeError`` with the end of the log when pdflatex fails: the template must
    never produce invalid LaTeX, so this is a bug, not bad input.
    """
    exe = require_pdflatex()
    with tempfile.TemporaryDirectory(prefix="fpc-report-") as tmp:
        src = Path(tmp) / "report.tex"
        src.write_text(tex, encoding="utf-8")
        env = {**os.environ, "TEXINPUTS": "", "openout_any": "p"}
        for _ in range(2):
            proc = subprocess.run(
                [
                    exe,
                    "-interaction=nonstopmode",
                    "-halt-on-error",
                    "-no-shell-escape",
                    "report.tex",
                ],
                cwd=tmp,
                capture_output=True,
                text=True,
                timeout=timeout,
                env=env,
                check=False,
            )
            if proc.returncode != 0:
                log = Path(tmp) / "report.log"
                tail = log.read_text(errors="replace")[-2500:] if log.exists() else proc.stdout
                raise RuntimeError(f"pdflatex failed (exit {proc.returncode}):\n{tail}")
        return (Path(tmp) / "report.pdf").read_bytes()
