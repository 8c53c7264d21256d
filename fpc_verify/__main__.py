"""``python -m fpc_verify`` is ``fpc-verify``."""

from fpc_verify.cli import run_main

run_main()
