"""Running sesp in a child Python: the same script on one and two threads, and a
script interrupted with Ctrl-C (SIGINT), for the determinism and interruption tests."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time


def outputs_by_threads(code: str, threads=("1", "2")) -> list[list[str]]:
    """The whitespace-split stdout of ``code`` run once per RAYON_NUM_THREADS value."""
    out = []
    for n in threads:
        res = subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env=dict(os.environ, RAYON_NUM_THREADS=n),
        )
        out.append(res.stdout.split())
    return out


def interrupted(code: str, after: float = 1.0) -> tuple[int, str, float]:
    """Runs ``code`` (which prints "start" when its long call begins), sends SIGINT
    ``after`` seconds later; returns (exit code, the rest of stdout, seconds from the
    signal to the exit)."""
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(after)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    rc = p.wait(timeout=30)
    return rc, p.stdout.read(), time.perf_counter() - t0
