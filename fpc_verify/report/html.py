"""HTML view of the report data: one self-contained file (inline CSS, inline SVG, MathML).

Markup lives in ``templates/report.html.j2``; this module only sets up Jinja2 (autoescaping
on) and hands the template the SVG geometry helper.
"""

from __future__ import annotations

import jinja2

from fpc_verify.report.svg import svg_plot
from fpc_verify.report.templating import loader, num


def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=loader(),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=False,
        lstrip_blocks=False,
        keep_trailing_newline=True,
    )
    env.filters["num"] = num
    env.globals["svg_geometry"] = svg_plot
    return env


def render_html(data: dict) -> str:
    """The report as an HTML document (a str)."""
    return environment().get_template("report.html.j2").render(**data)
