"""One error type for bad input: it always names the file and the field.

The CLIs catch :class:`InputError`, print its one line, and exit with status 2; any other
exception is an internal error (exit status 3, see :mod:`fpc_verify.cli`).
"""

from __future__ import annotations


class InputError(Exception):
    """Malformed or inconsistent user input.

    Parameters
    ----------
    source
        The file (or ``"command line"``) the bad value came from.
    field
        The dotted key of the offending field, e.g. ``"dynamics.H[0][1]"``.
    problem
        What is wrong, in a few words.
    """

    def __init__(self, source: str, field: str, problem: str):
        self.source = str(source)
        self.field = field
        self.problem = problem
        super().__init__(self.line())

    def line(self) -> str:
        """``error: SOURCE: FIELD: PROBLEM`` on one line (newlines in any part become spaces)."""
        where = f"{self.source}: {self.field}" if self.field else self.source
        return " ".join(f"error: {where}: {self.problem}".split())
