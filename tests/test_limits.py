"""Requests too large for the machine: under a 4 GB address-space limit (``ulimit -v``)
none may abort the interpreter (a failed Rust allocation is SIGABRT; in Jupyter it
kills the kernel). Each is refused with a ParameterError that gives the estimate, runs
in constant memory, or finishes (issue #31)."""

from __future__ import annotations

import resource
import subprocess
import sys

import pytest

LIMIT = 4 * 2**30

REQUESTS = r"""
import math, sys, warnings
import numpy as np
import sesp

warnings.simplefilter("ignore")
arc = sesp.Shape.sesp(2, math.pi)
disk = sesp.Shape.disk(0.5)


def stop(done, total):
    raise KeyboardInterrupt


def attempt(name, f):
    try:
        f()
        print(name, "finished", flush=True)
    except sesp.ParameterError as e:
        assert "out of range" in str(e), e
        print(name, "refused", flush=True)
    except KeyboardInterrupt:
        print(name, "streamed", flush=True)


toml = (
    'protocol = "pairwise"\nobservables = ["{}"]\n[accuracy]\nsamples = 1e15\n'
    '[[shapes]]\nkind = "disk"\nthickness = 1.0\n'
)
attempt("pairwise_none", lambda: sesp.pairwise(arc, 1e15, keep="none", progress=stop))
attempt("pairwise_all", lambda: sesp.pairwise(arc, 4e7, keep="all", progress=False))
attempt("pairwise_huge", lambda: sesp.pairwise(arc, 1e15, keep="all"))
attempt("outline", lambda: arc.outline(1e-9))
attempt("toml_table", lambda: sesp.run(toml.format("soda")))
attempt("toml_none", lambda: sesp.run(toml.format("excluded_area"), progress=stop))
attempt("pack_count", lambda: sesp.pack(disk, 10**12))
attempt("pack_step", lambda: sesp.pack(disk, 64, phi_step=1e-12))
attempt("disperse_box", lambda: sesp.disperse(arc, 1e5))
attempt("pebbles", lambda: sesp.rigidity.pebble_game(2**32 - 6, [[0, 1]]))
print("alive", flush=True)
"""


def _cap():
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))


@pytest.mark.slow
def test_no_request_aborts_a_memory_capped_interpreter():
    res = subprocess.run(
        [sys.executable, "-c", REQUESTS],
        capture_output=True,
        text=True,
        preexec_fn=_cap,
        timeout=600,
    )
    assert res.returncode == 0, (res.returncode, res.stdout, res.stderr[-2000:])
    got = dict(line.split() for line in res.stdout.splitlines() if line != "alive")
    assert res.stdout.splitlines()[-1] == "alive"
    assert got["pairwise_none"] == "streamed" and got["toml_none"] == "streamed"
    # 4e7 samples kept are 1 GB and their table another: it fits or is refused
    assert got["pairwise_all"] in ("finished", "refused")
    for name in ("pairwise_huge", "outline", "toml_table", "pack_count", "pack_step"):
        assert got[name] == "refused", name
    assert got["disperse_box"] == "refused" and got["pebbles"] == "refused"
