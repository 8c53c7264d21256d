"""Entry points: ``fpc-verify <sub-command>`` and ``certify-gains``.

Each sub-command lives in its own module under :mod:`fpc_verify.cli` and exposes
``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``. Modules are found by
name, so adding a command is adding a file. Every command shares the same contract for bad
input: an :class:`~fpc_verify.errors.InputError` becomes one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Callable, Sequence

from fpc_verify import __version__
from fpc_verify.errors import InputError


def _command_modules(only: str | None = None):
    # Every module of this package that defines NAME is a sub-command; helpers (no NAME) are not.
    # ``only``: import just that command's module (recheck must not load the solvers' code).
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if not info.name.startswith("_") and only in (None, info.name):
            mod = importlib.import_module(f"{__name__}.{info.name}")
            if hasattr(mod, "NAME"):
                yield mod


class _Parser(argparse.ArgumentParser):
    """argparse, but usage errors follow the project's one-line, exit-2 rule."""

    def error(self, message: str):  # noqa: D102 - argparse API
        sys.stderr.write(f"error: command line: {message}\n")
        raise SystemExit(2)


def _guarded(run: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    try:
        return int(run(args))
    except InputError as exc:
        sys.stderr.write(exc.line() + "\n")
        return 2
    except BrokenPipeError:  # e.g. piped into `head`
        return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``fpc-verify``: dispatch to a sub-command."""
    parser = _Parser(
        prog="fpc-verify",
        description="Check the force/position controller of the paper for a robot and gain set.",
    )
    parser.add_argument("--version", action="version", version=f"fpc-verify {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    argv = list(sys.argv[1:] if argv is None else argv)
    first = argv[0].replace("-", "_") if argv and not argv[0].startswith("-") else None
    known = {i.name for i in pkgutil.iter_modules(__path__)}
    for mod in _command_modules(first if first in known else None):
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    args = parser.parse_args(argv)
    return _guarded(args._run, args)


def certify_gains(argv: Sequence[str] | None = None) -> int:
    """``certify-gains``: the same as ``fpc-verify certify``."""
    mod = importlib.import_module(f"{__name__}.certify")
    parser = _Parser(prog="certify-gains", description=mod.HELP)
    mod.add_arguments(parser)
    args = parser.parse_args(argv)
    return _guarded(mod.run, args)


def _entry(fn: Callable[[Sequence[str] | None], int]) -> Callable[[], None]:
    return lambda: sys.exit(fn(None))


run_main = _entry(main)
run_certify_gains = _entry(certify_gains)
