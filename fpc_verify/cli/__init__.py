"""Entry points: ``fpc-verify <sub-command>`` and ``certify-gains``.

Each sub-command lives in its own module under :mod:`fpc_verify.cli` and exposes
``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``. Modules are found by
name, so adding a command is adding a file. Every command shares the same contract for bad
input: an :class:`~fpc_verify.errors.InputError` becomes one line on stderr and exit status 2;
any other exception is one line ``error: internal: ...`` and exit status 3 (the traceback only
with the global ``--debug``); Ctrl-C is one line and exit status 130.
"""

from __future__ import annotations

import time

#: When the command line started (the ``imports`` stage of ``certify-gains --json``'s timings)
T0 = time.perf_counter()

import argparse  # noqa: E402
import importlib  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import pkgutil  # noqa: E402
import sys  # noqa: E402
import traceback  # noqa: E402
import warnings  # noqa: E402
from collections.abc import Callable, Sequence  # noqa: E402
from pathlib import Path  # noqa: E402

from fpc_verify import __version__  # noqa: E402
from fpc_verify.errors import InputError  # noqa: E402
from fpc_verify.limits import clip, exceeded, limit  # noqa: E402


def _command_modules(argv: Sequence[str] = ()):
    """Every module of this package that defines NAME is a sub-command; helpers (no NAME) are
    not. When ``argv`` names a sub-command, only its module is imported (commands import heavy
    libraries; a bad input to ``model`` should not wait for scipy)."""
    names = sorted(i.name for i in pkgutil.iter_modules(__path__) if not i.name.startswith("_"))
    first = next((a for a in argv if not a.startswith("-")), None)
    if first is not None and first.replace("-", "_") in names:
        mod = importlib.import_module(f"{__name__}.{first.replace('-', '_')}")
        if getattr(mod, "NAME", None) == first:
            yield mod
            return
    for name in names:
        mod = importlib.import_module(f"{__name__}.{name}")
        if hasattr(mod, "NAME"):
            yield mod


class _Parser(argparse.ArgumentParser):
    """argparse, but usage errors follow the project's one-line, exit-2 rule."""

    def error(self, message: str):  # noqa: D102 - argparse API
        sys.stderr.write(f"error: command line: {_one_line(message, 300)}\n")
        raise SystemExit(2)


#: exit status of an unexpected exception (a bug, or a resource the limits did not foresee)
INTERNAL = 3
#: exit status after Ctrl-C (128 + SIGINT, the shell's convention)
INTERRUPTED = 130
#: integer options every command bounds the same way (name in docs/file-format.md)
_COUNTS = {"samples": "max_samples", "certify_samples": "max_samples"}
#: options that name a file the command writes: removed if a failed run created it
_OUTPUTS = ("out", "output", "plot", "report")


def _one_line(text: object, width: int = 1000) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= width else text[: width - 3] + "..."


def _flag(dest: str) -> str:
    return "--" + dest.replace("_", "-")


def _check_common(args: argparse.Namespace) -> None:
    """Options shared by several commands, checked before any work: counts, floats, and the
    directory of every output file (a run must not compute for minutes and then fail to save).
    """
    for dest, value in vars(args).items():
        if dest.startswith("_"):
            continue
        if dest in _OUTPUTS and isinstance(value, str | Path) and str(value):
            out = Path(value)
            if out.is_dir():
                raise InputError("command line", _flag(dest), f"{clip(value)!r} is a directory")
            if not out.parent.is_dir():
                raise InputError(
                    "command line",
                    _flag(dest),
                    f"directory {clip(str(out.parent))!r} does not exist",
                )
        if dest in _COUNTS and value is not None:
            from fpc_verify.model.scenario_input import check_count

            check_count(value, "command line", _flag(dest), _COUNTS[dest])
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError("command line", _flag(dest), f"must be finite, got {value}")
        if isinstance(value, float) and abs(value) > limit("max_magnitude"):
            raise exceeded("command line", _flag(dest), f"{value:g} is too large", "max_magnitude")


def _reblame(exc: InputError, args: argparse.Namespace) -> InputError:
    """A workspace problem found late (e.g. a singular box) belongs to where the box came
    from: ``--workspace`` if given, else the scenario file, not the robot file."""
    if exc.field != "workspace" or exc.source == "command line":
        return exc
    if getattr(args, "workspace", None):
        return InputError("command line", "--workspace", exc.problem)
    scenario = getattr(args, "scenario", None)
    if isinstance(scenario, str):
        return InputError(scenario, "workspace", exc.problem)
    return exc


def _new_outputs(args: argparse.Namespace) -> list[Path]:
    """Output paths named on the command line that do not exist yet."""
    paths = []
    for dest in _OUTPUTS:
        value = getattr(args, dest, None)
        if isinstance(value, str | Path) and str(value) and not os.path.lexists(value):
            paths.append(Path(value))
    return paths


def _guarded(
    run: Callable[[argparse.Namespace], int], args: argparse.Namespace, debug: bool = False
) -> int:
    """Run a command under the one guard: every way it can end is one line and a fixed status.

    0/1 are the command's own verdicts, 2 bad input (:class:`InputError`), 3 an internal
    error (any other exception, MemoryError and RecursionError included), 130 Ctrl-C. Only
    ``--debug`` shows a traceback and the warnings (numpy's RuntimeWarnings among them).
    """
    fresh = _new_outputs(args)
    code = INTERNAL
    try:
        with warnings.catch_warnings():
            if not debug:
                warnings.simplefilter("ignore")
            _check_common(args)
            code = int(run(args))
            return code
    except InputError as exc:
        code = 2
        exc = _reblame(exc, args)
        sys.stderr.write(_one_line(exc.line(), 400) + "\n")
    except BrokenPipeError:  # e.g. piped into `head`
        code = 0
        _quiet_stdout()
    except KeyboardInterrupt:
        code = INTERRUPTED
        sys.stderr.write("error: interrupted\n")
    except SystemExit:
        raise
    except BaseException as exc:  # noqa: BLE001 - the one place that turns a crash into a line
        code = INTERNAL
        _internal(exc, debug)
    finally:
        if code not in (0, 1):
            for p in fresh:  # a failed run leaves nothing behind
                try:
                    if p.is_file():
                        p.unlink()
                except OSError:
                    pass
    return code


def _internal(exc: BaseException, debug: bool) -> None:
    if debug:
        traceback.print_exception(exc)
    what = {MemoryError: "out of memory", RecursionError: "recursion too deep"}.get(
        type(exc), _one_line(exc, 200) or "no message"
    )
    hint = "" if debug else " (run with --debug for the traceback)"
    sys.stderr.write(f"error: internal: {type(exc).__name__}: {what}{hint}\n")


def _quiet_stdout() -> None:
    # Python flushes stdout at exit; after a broken pipe that flush would print a second error.
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _split_debug(argv: Sequence[str]) -> tuple[list[str], bool]:
    """Remove the global ``--debug`` (before or after the sub-command; not after ``--``)."""
    argv = list(argv)
    end = argv.index("--") if "--" in argv else len(argv)
    debug = "--debug" in argv[:end]
    return [a for i, a in enumerate(argv) if not (i < end and a == "--debug")], debug


def join_negative_values(parser: argparse.ArgumentParser, argv: Sequence[str]) -> list[str]:
    """``--q -10,110,-75`` -> ``--q=-10,110,-75``: a value after an option that takes one.

    argparse reads any token starting with ``-`` that is not a plain negative number as an
    option, so ``--q -10,110,-75`` or ``--M -2.5e3`` would be "expected one argument". A token
    after an option that takes exactly one value, which starts with ``-`` but is not an option
    of that (sub-)parser, is its value.
    """
    subs = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            subs = action.choices
    out, cur, i, argv = [], parser, 0, list(argv)
    while i < len(argv):
        tok = argv[i]
        if tok == "--":
            out.extend(argv[i:])
            break
        if cur is parser and tok in subs:
            cur = subs[tok]
        action = cur._option_string_actions.get(tok) if tok.startswith("-") else None
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        if (
            action is not None
            and action.nargs is None
            and nxt is not None
            and nxt.startswith("-")
            and nxt != "--"
            and not nxt.startswith("--")
            and nxt not in cur._option_string_actions
        ):
            out.append(f"{tok}={nxt}" if tok.startswith("--") else f"{tok}{nxt}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


def _parse(parser: argparse.ArgumentParser, argv: Sequence[str]) -> argparse.Namespace:
    _check_lengths(argv)
    return parser.parse_args(join_negative_values(parser, argv))


def _check_lengths(argv: Sequence[str]) -> None:
    """No command-line value longer than ``max_option_chars`` (before argparse copies it)."""
    n = limit("max_option_chars")
    for i, tok in enumerate(argv):
        if len(tok) > n:
            if tok.startswith("--") and "=" in tok:
                name = tok.split("=", 1)[0]
            elif i > 0 and argv[i - 1].startswith("-"):
                name = argv[i - 1]
            else:
                name = f"argument {i + 1}"
            line = exceeded("command line", name, f"{len(tok)} characters", "max_option_chars")
            sys.stderr.write(line.line() + "\n")
            raise SystemExit(2)


def _main(argv: Sequence[str] | None) -> int:
    parser = _Parser(
        prog="fpc-verify",
        description="Check the force/position controller of the paper for a robot and gain set.",
    )
    parser.add_argument("--version", action="version", version=f"fpc-verify {__version__}")
    parser.add_argument(
        "--debug",
        action="store_true",
        help="on an internal error, print the traceback (also accepted after the sub-command)",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    argv, debug = _split_debug(sys.argv[1:] if argv is None else argv)
    for mod in _command_modules(argv):
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    args = _parse(parser, argv)
    return _guarded(args._run, args, debug)


def _certify_gains(argv: Sequence[str] | None) -> int:
    mod = importlib.import_module(f"{__name__}.certify")
    parser = _Parser(prog="certify-gains", description=mod.HELP)
    mod.add_arguments(parser)
    parser.add_argument(
        "--debug", action="store_true", help="on an internal error, print the traceback"
    )
    argv, debug = _split_debug(sys.argv[1:] if argv is None else argv)
    args = _parse(parser, argv)
    return _guarded(mod.run, args, debug)


def _outer(fn: Callable[[Sequence[str] | None], int], argv: Sequence[str] | None) -> int:
    """The guard around parsing and imports too (a crash there is still one line, exit 3)."""
    debug = "--debug" in (sys.argv[1:] if argv is None else argv)
    try:
        return fn(argv)
    except SystemExit:
        raise
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted\n")
        return INTERRUPTED
    except BaseException as exc:  # noqa: BLE001
        _internal(exc, debug)
        return INTERNAL


def main(argv: Sequence[str] | None = None) -> int:
    """``fpc-verify``: dispatch to a sub-command."""
    return _outer(_main, argv)


def certify_gains(argv: Sequence[str] | None = None) -> int:
    """``certify-gains``: the same as ``fpc-verify certify``."""
    return _outer(_certify_gains, argv)


def _entry(fn: Callable[[Sequence[str] | None], int]) -> Callable[[], None]:
    return lambda: sys.exit(fn(None))


run_main = _entry(main)
run_certify_gains = _entry(certify_gains)
