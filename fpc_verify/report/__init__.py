"""Reports of a certification, the proof check and a simulation: HTML, LaTeX, PDF.

``write_report(path, scenario, ...)`` is the one entry point the CLIs use; the extension of
``path`` picks the view (``.html``, ``.tex``, ``.pdf``). Whatever result is not passed in is
computed here (certificate by issue 5, proofs by issue 4, simulations by issue 6), so a report
always has every section; a section whose API is missing says so.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from fpc_verify.errors import InputError
from fpc_verify.report.compute import compute_all
from fpc_verify.report.data import SECTIONS, Unavailable, gather
from fpc_verify.report.html import render_html
from fpc_verify.report.latex import compile_pdf, render_latex, require_pdflatex

FORMATS = {".html": "html", ".htm": "html", ".tex": "tex", ".pdf": "pdf"}


def report_format(path: str | os.PathLike, flag: str = "--report") -> str:
    """``"html"``, ``"tex"`` or ``"pdf"`` from the extension; InputError for anything else,
    a missing directory, or a PDF without pdflatex (with how to install it)."""
    p = Path(path)
    fmt = FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise InputError(
            "command line", flag, f"expected a .html, .tex or .pdf file name, got {str(path)!r}"
        )
    if not (p.parent if str(p.parent) else Path(".")).is_dir():
        raise InputError("command line", flag, f"directory {str(p.parent)!r} does not exist")
    if fmt == "pdf":
        require_pdflatex()
    return fmt


def report_path(text: str) -> str:
    """An argparse ``type=`` for a report file: checks it before any computation."""
    try:
        report_format(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(exc.problem) from None
    return text


def command_line(
    prog: str | Sequence[str], args: argparse.Namespace, positionals: Sequence[str] = ("scenario",)
) -> list[str]:
    """The command that reproduces a parsed command line: ``prog`` (e.g. ``"certify-gains"``
    or ``("fpc-verify", "report")``), the positionals, then every option that has a value
    (flags that are set, each ``--set`` item, ...), with the values as the user typed them."""
    words = [prog] if isinstance(prog, str) else list(prog)
    opts = vars(args)
    words += [str(opts[p]) for p in positionals if opts.get(p) is not None]
    for key, val in opts.items():
        if key in positionals or key.startswith("_") or key == "command":
            continue
        flag = "--" + key.replace("_", "-")
        if val is None or val is False:
            continue
        if val is True:
            words.append(flag)
        elif isinstance(val, list | tuple):
            for item in val:
                words += [flag, str(item)]
        else:
            words += [flag, str(val)]
    return words


def build_report(
    scenario,
    certificate=None,
    proofs=None,
    simulation=None,
    *,
    output: str | None = None,
    argv: Sequence[str] | None = None,
    samples: int | None = None,
    say: Callable[[str], None] | None = None,
    summary: bool = False,
) -> dict:
    """The report data (see :func:`fpc_verify.report.data.gather`), computing what is missing."""
    from fpc_verify.progress import stage

    cert, pr, sim = compute_all(scenario, certificate, proofs, simulation, samples=samples, say=say)
    with stage("gather"):
        return gather(scenario, cert, pr, sim, output=output, argv=argv, summary=summary)


def render(data: dict, fmt: str) -> bytes:
    if fmt == "html":
        return render_html(data).encode("utf-8")
    tex = render_latex(data)
    return tex.encode("utf-8") if fmt == "tex" else compile_pdf(tex)


def atomic_write(path: Path, payload: bytes) -> None:
    """Write through a temporary file beside ``path``: never a partial report."""
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".fpc-report-", suffix=path.suffix)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(payload)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a report is an ordinary file
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_report(
    path,
    scenario,
    certificate=None,
    proofs=None,
    simulation=None,
    argv=None,
    *,
    samples: int | None = None,
    say: Callable[[str], None] | None = None,
    summary: bool = False,
) -> None:
    """Write the report of ``scenario`` to ``path`` (.html, .tex or .pdf).

    Parameters
    ----------
    certificate, proofs, simulation
        Results already computed (objects or ``to_dict()``); None: computed here.
        ``simulation=False`` leaves the simulation out (the report says so).
    argv
        The command line that produced the report, program name first (see
        :func:`command_line`); it is the "reproduce with" line of the provenance.
    samples
        Passed to ``certify_scenario`` when the certificate is computed here.
    summary
        The short form: verdict, statements, conditions, one plot, the refuted steps only
        (at most 4 PDF pages).
    """
    fmt = report_format(path)
    data = build_report(
        scenario,
        certificate,
        proofs,
        simulation,
        output=str(path),
        argv=argv,
        samples=samples,
        say=say,
        summary=summary,
    )
    atomic_write(Path(path), render(data, fmt))


__all__ = [
    "SECTIONS",
    "Unavailable",
    "build_report",
    "command_line",
    "gather",
    "render",
    "render_html",
    "render_latex",
    "report_format",
    "report_path",
    "write_report",
]


from fpc_verify._callable import callable_module  # noqa: E402 - the module is also the API call

callable_module(__name__)
