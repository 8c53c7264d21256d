"""The ``--replay`` view of ``fpc-verify simulate`` (kept here so cli/simulate.py stays small)."""

from __future__ import annotations

import json


def replay_main(args) -> int:
    """Print the replayed counterexample; 0 when reproduced bit for bit, else 1."""
    from fpc_verify.errors import InputError
    from fpc_verify.scale.replay import replay

    if args.set:
        raise InputError("command line", "--replay", "takes its overrides from the file, not --set")
    rep = replay(args.scenario, args.replay)
    cx = rep.counterexample
    if args.json:
        print(json.dumps(rep.to_dict(), allow_nan=False))
    else:
        print(f"replay of {args.replay} on {args.scenario}")
        print(f"  refuted (by simulation): {cx.kind}: {cx.detail}")
        print(f"  run status: {rep.status}")
        if rep.reproduced:
            print(f"  reproduced bit for bit ({rep.compared} saved outputs identical)")
        else:
            print("  NOT reproduced:")
            for m in rep.mismatches:
                print(f"    - {m}")
    return 0 if rep.reproduced else 1
