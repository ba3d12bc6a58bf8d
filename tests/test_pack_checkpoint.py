"""A long packing checkpoints every increment: killed (SIGKILL) or stopped (Ctrl-C) and
rerun with the same checkpoint, it resumes and gives the uninterrupted run."""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import sys
import time

import pytest
from subprocesses import interrupted

import sesp
from sesp import _container

DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
ARGS = {"seed": 1, "frame_every": 0.1, "progress": False}


def same_run(a: sesp.PackingRun, b: sesp.PackingRun) -> None:
    """Equal bits, wall times aside."""
    assert a.table.drop("seconds").equals(b.table.drop("seconds"))
    assert (a.onset, a.rlp, a.rcp) == (b.onset, b.rlp, b.rcp)
    assert a.frames.keys() == b.frames.keys()
    for k in a.frames:
        assert (a.frames[k].poses == b.frames[k].poses).all(), k
        assert a.contacts.get(k, None) is None or a.contacts[k].equals(b.contacts[k]), k


@pytest.fixture(scope="module")
def small():
    return sesp.pack(DISKS, [16, 16], **ARGS)


def test_a_checkpointed_run_is_the_plain_run_and_a_rerun_reads_it(small, tmp_path):
    ck = tmp_path / "run.checkpoint"
    a = sesp.pack(DISKS, [16, 16], checkpoint=ck, **ARGS)
    same_run(a, small)
    assert a.resumed_at is None and ck.exists()
    b = sesp.pack(DISKS, [16, 16], checkpoint=ck, **ARGS)  # finished: nothing to redo
    assert b.resumed_at == len(small.table)
    same_run(b, small)
    assert not list(tmp_path.glob("*.tmp-*"))


def test_ctrl_c_then_a_rerun_continues(small, tmp_path):
    ck = tmp_path / "run.checkpoint"
    calls = []

    def stop_after_ten(done, total):
        calls.append(done)
        if len(calls) == 10:
            raise KeyboardInterrupt

    with pytest.raises(sesp.Interrupted, match="checkpoint") as e:
        sesp.pack(DISKS, [16, 16], checkpoint=ck, **(ARGS | {"progress": stop_after_ten}))
    assert len(e.value.partial.table) == 11  # the start and ten increments
    b = sesp.pack(DISKS, [16, 16], checkpoint=ck, **ARGS)
    assert b.resumed_at == 11
    same_run(b, small)


def test_ctrl_c_is_heard_inside_a_relaxation():
    # an increment that cannot reach its 1e-13 rest for minutes (300 half-shapes pushed
    # from φ = 0.1 to 0.6 in one step): Ctrl-C used to wait for it to end
    code = (
        "import math, sesp\n"
        "shape = sesp.Shape.sesp(2, math.pi, 0.1)\n"
        "print('start', flush=True)\n"
        "try:\n"
        "    sesp.pack(shape, 300, seed=1, phi_step=0.5, tolerance=1e-13, stall_window=0,\n"
        "              max_steps=10**9, rigidity=False, progress=False)\n"
        "except sesp.Interrupted as stop:\n"
        "    print(stop.partial.table.height, round(stop.partial.table['phi'][-1], 9))\n"
    )
    rc, out, seconds = interrupted(code, after=3.0)
    assert rc == 0 and out.split() == ["1", "0.1"], out  # the start row only
    assert seconds < 5.0, f"{seconds:.1f} s from Ctrl-C to the end"


@pytest.mark.slow
def test_a_killed_run_resumes_to_the_uninterrupted_run(tmp_path):
    # 256 disks take ~8 s here; killed once the checkpoint holds 10+ increments
    counts = [128, 128]
    ck = tmp_path / "run.checkpoint"
    code = (
        "import sys, sesp; d = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]; "
        "sesp.pack(d, [128, 128], seed=1, frame_every=0.1, progress=False, "
        "checkpoint=sys.argv[1])"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(ck)])
    rows, deadline = 0, time.monotonic() + 120
    while time.monotonic() < deadline and rows < 10:
        time.sleep(0.02)
        if ck.exists():
            rows = saved_rows(ck)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    killed_at = saved_rows(ck)  # the file is whole whenever the kill came
    full = sesp.pack(DISKS, counts, **ARGS)
    assert 10 <= killed_at < len(full.table), "the kill came too late to test"
    resumed = sesp.pack(DISKS, counts, checkpoint=ck, **ARGS)
    assert resumed.resumed_at == killed_at
    same_run(resumed, full)


def saved_rows(ck) -> int:
    """The rows a checkpoint holds (it is read and checked whole)."""
    head, _ = _container.read(ck, "packing checkpoint", "checkpoint")
    return head["rows"]


def test_a_checkpoint_of_another_run_is_refused(small, tmp_path):
    ck = tmp_path / "run.checkpoint"
    sesp.pack(DISKS, [16, 16], checkpoint=ck, **ARGS)
    with pytest.raises(sesp.ParameterError, match=r"differs in \['phi_step', 'seed'\]"):
        sesp.pack(DISKS, [16, 16], checkpoint=ck, **(ARGS | {"seed": 2, "phi_step": 0.01}))
    with pytest.raises(sesp.ParameterError, match="shapes"):
        sesp.pack(DISKS[::-1], [16, 16], checkpoint=ck, **ARGS)
    junk = tmp_path / "junk"
    junk.write_bytes(b"\x00 not a checkpoint")
    with pytest.raises(sesp.ParameterError, match="not a readable sesp packing checkpoint"):
        sesp.pack(DISKS, [16, 16], checkpoint=junk, **ARGS)
    # the right header around damaged native bytes (hashes recomputed, as a tool that
    # rewrote the file would): refused by the core, not run
    head, members = _container.read(ck, "packing checkpoint", "checkpoint")
    members["state"] = members["state"][: len(members["state"]) // 2]
    _container.write(ck, "packing checkpoint", head, members)
    with pytest.raises(sesp.ParameterError, match="checkpoint"):
        sesp.pack(DISKS, [16, 16], checkpoint=ck, **ARGS)


class _Exploit:
    def __init__(self, target):
        self.target = target

    def __reduce__(self):
        return (open, (self.target, "w"))


def test_a_crafted_pickle_is_never_run(tmp_path):
    # issue #31: the checkpoint was unpickled, so this wrote a file before sesp said "not
    # a sesp packing checkpoint"; now a checkpoint is data (zip of JSON and bytes)
    ck, witness = tmp_path / "run.checkpoint", tmp_path / "ran"
    ck.write_bytes(pickle.dumps({"kind": "sesp packing checkpoint", "x": _Exploit(str(witness))}))
    with pytest.raises(sesp.ParameterError, match="not a readable sesp packing checkpoint"):
        sesp.pack(DISKS, [16, 16], checkpoint=ck, **ARGS)
    assert not witness.exists()


def test_a_state_spliced_onto_another_header_is_refused(tmp_path):
    # issue #31: seed 0's header on seed 1's state gave the seed-1 packing labelled seed 0
    a, b = tmp_path / "a.ckpt", tmp_path / "b.ckpt"
    sesp.pack(DISKS, [16, 16], checkpoint=a, **(ARGS | {"seed": 0, "phi_max": 0.3}))
    sesp.pack(DISKS, [16, 16], checkpoint=b, **(ARGS | {"seed": 1, "phi_max": 0.3}))
    import zipfile

    spliced = tmp_path / "spliced.ckpt"
    with zipfile.ZipFile(a) as za, zipfile.ZipFile(b) as zb:
        with zipfile.ZipFile(spliced, "w") as out:
            for info in za.infolist():
                src = zb if info.filename == "data/state" else za
                out.writestr(info, src.read(info.filename))
    with pytest.raises(sesp.ParameterError, match="does not match its (checksum|manifest)"):
        sesp.pack(DISKS, [16, 16], checkpoint=spliced, **(ARGS | {"seed": 0, "phi_max": 0.3}))


def test_a_damaged_checkpoint_is_refused_whatever_bit_flips(small, tmp_path):
    from damage import flip_bits

    ck = tmp_path / "run.checkpoint"
    sesp.pack(DISKS, [16, 16], checkpoint=ck, **(ARGS | {"phi_max": 0.2}))
    data = ck.read_bytes()
    parameters = None

    def read(path):
        from sesp.packing import _read_checkpoint

        return _read_checkpoint(path, parameters, DISKS)

    head, members = _container.read(ck, "packing checkpoint", "checkpoint")
    parameters = head["parameters"]
    counts = flip_bits(
        data,
        tmp_path / "flip.ckpt",
        read,
        lambda saved: saved["state"] == members["state"] and saved["rows"] == head["rows"],
        flips=100,
    )
    assert counts["refused"] >= 90, counts
