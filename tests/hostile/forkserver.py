"""A fork server for the hostile-input suite: import the CLI once, run each case in a child.

Started once per test session as its own process (``python tests/hostile/forkserver.py``). It
imports every sub-command, then reads one JSON request per line on stdin::

    {"argv": [...], "entry": "fpc-verify" | "certify-gains", "cwd": DIR,
     "stdout": FILE, "stderr": FILE, "timeout": SECONDS, "memory": BYTES}

and for each forks a child that sets ``RLIMIT_AS`` to ``memory``, changes to ``cwd``, sends
fds 0/1/2 to /dev/null and the two files, runs the entry point as the console script would
and exits with its status. The server answers ``{"rc": N, "elapsed": S, "timeout": bool}``
(rc -9 after a kill at the time limit). ``"interrupt_after": S`` sends SIGINT (Ctrl-C) after S
seconds. A child is a fresh process with the imports done:
each case costs milliseconds instead of seconds of imports.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import sys
import time

sys.path.insert(0, os.getcwd())

from fpc_verify import cli  # noqa: E402

for _mod in cli._command_modules():  # import every command now, once
    pass


def _child(req: dict) -> None:
    try:
        mem = int(req.get("memory", 4 << 30))
        resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
        signal.signal(signal.SIGINT, signal.default_int_handler)
        os.chdir(req["cwd"])
        fd0 = os.open(os.devnull, os.O_RDONLY)
        fd1 = os.open(req["stdout"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        fd2 = os.open(req["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        for src, dst in ((fd0, 0), (fd1, 1), (fd2, 2)):
            os.dup2(src, dst)
        sys.stdin = open(0, closefd=False)  # noqa: SIM115
        sys.stdout = open(1, "w", closefd=False)  # noqa: SIM115
        sys.stderr = open(2, "w", closefd=False)  # noqa: SIM115
        fn = cli.certify_gains if req.get("entry") == "certify-gains" else cli.main
        try:
            code = fn(req["argv"])
        except SystemExit as exc:  # argparse: --help, usage errors
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        sys.stdout.flush()
        sys.stderr.flush()
    except BaseException as exc:  # noqa: BLE001 - report, never fall back into the server loop
        try:
            os.write(2, f"forkserver: child failed: {exc!r}\n".encode())
        finally:
            os._exit(99)
    os._exit(int(code) & 0xFF)


def main() -> None:
    out = sys.stdout
    print(json.dumps({"ready": True}), file=out, flush=True)
    for line in sys.stdin:
        req = json.loads(line)
        t0 = time.monotonic()
        pid = os.fork()
        if pid == 0:
            _child(req)
        deadline = t0 + float(req.get("timeout", 60))
        interrupt = req.get("interrupt_after")
        timed_out = False
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                break
            if interrupt is not None and time.monotonic() > t0 + float(interrupt):
                os.kill(pid, signal.SIGINT)  # Ctrl-C
                interrupt = None
            if time.monotonic() > deadline:
                os.kill(pid, signal.SIGKILL)
                _, status = os.waitpid(pid, 0)
                timed_out = True
                break
            time.sleep(0.005)
        rc = os.waitstatus_to_exitcode(status)
        reply = {"rc": rc, "elapsed": time.monotonic() - t0, "timeout": timed_out}
        print(json.dumps(reply), file=out, flush=True)


if __name__ == "__main__":
    main()
