"""``python -m fpc_verify`` is ``fpc-verify``."""

from .cli import run_main

run_main()
