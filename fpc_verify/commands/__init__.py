"""One module per sub-command; see :mod:`fpc_verify.cli` for the contract."""
