"""Study tasks: one scene replica each, kept in out/tasks/, resumed, run on Dask; the
tables are the same bits however the tasks ran or were interrupted."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import polars as pl
import pytest

import sesp
from sesp.study import read_task, task_key

TINY = {
    "n": (2.0,),
    "psi": (math.pi,),
    "thickness": 0.2,
    "replicas": 2,
    "preset": "fast",
    "pair_samples": 40_000,
    "dispersion_box": 8.0,
    "dispersion_failures": 2_000,
    "phi_cap": 0.3,
    "rcp_overlap": 0.5,
}


def same_tables(a: dict, b: dict) -> None:
    """Equal bits, timing columns aside."""
    assert set(a) == set(b)
    for name in a:
        keep = [c for c in a[name].columns if "seconds" not in c]
        assert a[name].select(keep).equals(b[name].select(keep)), name


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference")
    return out, sesp.study(out, grid=TINY, progress=False)


def test_every_replica_is_a_task_kept_on_disk(reference):
    out, r = reference
    # pairwise and dispersion run once, the packing once per replica
    assert r["meta"]["tasks"] == 2 + TINY["replicas"] and r["meta"]["tasks_reused"] == 0
    assert r["meta"]["executor"] == "in-process" and not r["meta"]["interrupted"]
    files = sorted((out / "tasks").glob("*.task"))
    assert len(files) == r["meta"]["tasks"]
    assert not list((out / "tasks").glob("*.tmp-*"))


def test_a_rerun_reuses_every_task_and_fresh_redoes_them(reference, tmp_path):
    out, r = reference
    again = sesp.study(out, grid=TINY, progress=False)
    assert again["meta"]["tasks_reused"] == again["meta"]["tasks"]
    same_tables(r["tables"], again["tables"])
    fresh = sesp.study(tmp_path, grid=TINY, progress=False, resume=False)
    assert fresh["meta"]["tasks_reused"] == 0
    same_tables(r["tables"], fresh["tables"])


def test_task_keys_follow_the_scene():
    from sesp.study import scenes

    ((_, (pair, _, _)),) = scenes(TINY, seed=0)
    ((_, (pair1, _, _)),) = scenes(TINY, seed=1)
    assert task_key(pair, 0) == task_key(pair, 0) != task_key(pair, 1)
    assert task_key(pair, 0) != task_key(pair1, 0)


@pytest.mark.slow
def test_a_local_dask_cluster_gives_the_same_bits(reference, tmp_path):
    r = sesp.study(tmp_path, grid=TINY, progress=False, workers=2)
    assert r["meta"]["executor"].startswith("LocalCluster(2 workers")
    same_tables(reference[1]["tables"], r["tables"])


@pytest.mark.slow
def test_a_killed_study_resumes_to_the_same_tables(reference, tmp_path):
    code = (
        "import json, sys, sesp; "
        "sesp.study(sys.argv[1], grid=json.loads(sys.argv[2]), progress=False)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(tmp_path), json.dumps(TINY)])
    tasks = tmp_path / "tasks"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(tasks.glob("*.task"))) < 2:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = list(tasks.glob("*.task"))
    assert 2 <= len(finished) < 2 + TINY["replicas"], "the kill came too late to test"
    assert not list(tmp_path.glob("*.parquet"))  # tables are written only at the end
    for f in finished:  # whatever is there is whole
        read_task(f)
    r = sesp.study(tmp_path, grid=TINY, progress=False)
    assert r["meta"]["tasks_reused"] == len(finished)
    same_tables(reference[1]["tables"], r["tables"])
    for name in r["tables"]:
        pl.read_parquet(tmp_path / f"{name}.parquet")


def test_bad_executor_arguments():
    with pytest.raises(sesp.ParameterError, match="workers"):
        sesp.study("x", grid=TINY, workers=0)
    with pytest.raises(sesp.ParameterError, match="not both"):
        sesp.study("x", grid=TINY, workers=2, scheduler="tcp://localhost:1")


@pytest.mark.parametrize(
    ("grid", "needle"),
    [
        # ignored before (issue #31)
        ({"replica": 2}, r"grid keys \['replica'\] are unknown"),
        # failed after running 6 tasks
        ({"replicas": 0}, r"grid\['replicas'\] = 0 must be a positive integer"),
        ({"replicas": True}, "replicas"),
        ({"n": 2.0}, r"grid\['n'\] = 2.0 must be a list"),
        ({"psi": []}, "is empty"),
        ({"preset": "slow"}, "preset"),
        ({"phi_cap": 1.5}, "phi_cap"),
    ],
)
def test_a_bad_grid_is_refused_before_any_task(grid, needle, tmp_path):
    with pytest.raises(sesp.ParameterError, match=needle):
        sesp.study(tmp_path / "out", grid=TINY | grid, progress=False)
    assert not (tmp_path / "out").exists()


def test_an_output_that_is_a_file_is_refused(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(sesp.ParameterError, match="is a file, not a folder"):
        sesp.study(f, grid=TINY, progress=False)


def test_a_task_file_is_data_checked_on_read(reference, tmp_path):
    # task files were pickles (issue #31): now containers whose every bit is checked
    from damage import flip_bits

    out, _ = reference
    task = sorted((out / "tasks").glob("*.task"))[0]
    data = task.read_bytes()
    plain = read_task(task)
    counts = flip_bits(
        data,
        tmp_path / "flip.task",
        read_task,
        lambda r: r.values == plain.values and r.tables.keys() == plain.tables.keys(),
        flips=60,
    )
    assert counts["refused"] >= 50, counts
    assert not list(out.glob("*.pkl"))


def test_the_index_of_a_resumed_study_counts_every_task(reference, tmp_path):
    # the index reported only the resumed part's time (issue #31)
    out, r = reference
    again = sesp.study(out, grid=TINY, progress=False)
    assert again["meta"]["tasks_run"] == 0
    assert again["meta"]["task_seconds"] == pytest.approx(r["meta"]["task_seconds"])
    text = (out / "index.md").read_text()
    assert f"{again['meta']['task_seconds']:.0f} s of task time in all" in text
    assert f"{again['meta']['tasks']} of {again['meta']['tasks']} tasks reused" in text


@pytest.mark.slow
def test_a_killed_dask_worker_loses_nothing(reference, tmp_path):
    # a study on an existing scheduler; one worker process is killed with SIGKILL while
    # tasks run: Dask reruns its task elsewhere (its nanny restarts it), the results are
    # the same bits
    import threading

    from dask import distributed

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        box: dict = {}
        t = threading.Thread(
            target=lambda: box.update(
                r=sesp.study(
                    tmp_path, grid=TINY, progress=False, scheduler=cluster.scheduler_address
                )
            )
        )
        t.start()
        tasks = tmp_path / "tasks"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not list(tasks.glob("*.task")):
            time.sleep(0.05)
        victim = next(iter(cluster.workers.values()))
        os.kill(victim.process.pid, signal.SIGKILL)
        t.join(timeout=300)
    assert "r" in box, "the study did not finish after a worker was killed"
    assert box["r"]["meta"]["executor"].startswith("scheduler tcp://")
    same_tables(reference[1]["tables"], box["r"]["tables"])


def test_a_packing_task_resumes_from_its_checkpoint(tmp_path):
    # a task stopped mid-packing leaves its checkpoint beside the result it did not
    # write; the rerun continues from it and gives the uninterrupted task's tables
    from sesp.scene import run_replica
    from sesp.study import run_task, scenes

    ((_, (_, _, packing)),) = scenes(TINY, seed=0)
    plain = run_replica(packing, 0)
    path = tmp_path / "x.task"
    ck = path.with_suffix(".checkpoint")
    calls = []

    def stop(done, total):
        calls.append(done)
        if len(calls) == 3:
            raise KeyboardInterrupt

    with pytest.raises(sesp.Interrupted):
        run_replica(packing, 0, progress=stop, checkpoint=ck)
    assert ck.exists() and not path.exists()
    run_task(packing, 0, str(path))
    assert path.exists() and not ck.exists()  # the checkpoint goes with the result
    resumed = read_task(path)
    assert resumed.runs[0].resumed_at == 4
    resumed._build_tables()
    same_tables(plain.tables, resumed.tables)


@pytest.mark.slow
def test_ctrl_c_on_sesp_study_exits_130_and_says_how_to_resume(tmp_path):
    # it exited 0 and printed "18 tasks run" after 2 had finished (issue #31)
    grid = json.dumps(TINY)
    code = (
        "import json, sys\n"
        "import sesp.study as st\n"
        "from sesp.cli import main\n"
        f"st.QUICK = json.loads({grid!r})\n"
        "print('start', flush=True)\n"
        "sys.exit(main(['study', '--quick', '--quiet', '--out', sys.argv[1]]))\n"
    )
    p = subprocess.Popen(
        [sys.executable, "-c", code, str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert p.stdout.readline().strip() == "start"
    tasks = tmp_path / "tasks"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(tasks.glob("*.task")):
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, (out, err)
    assert "tasks finished" in err and "Rerun the same command to resume" in err, err
    assert "tasks run" not in out
    assert "interrupted: partial" in (tmp_path / "index.md").read_text()
