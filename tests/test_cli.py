"""The sesp command on bad paths and arguments: a one-line error naming the argument,
exit code 2, before any computation (issue #31: raw tracebacks, some after the work)."""

from __future__ import annotations

import subprocess
import sys

import pytest


def sesp_cli(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sesp.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
    )


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        # raised after the computation before
        (["pair", "--n", "2", "--psi", "pi", "--out", "{tmp}/no/such/p.parquet"], "--out"),
        (["disperse", "--n", "2", "--psi", "pi", "--box", "8", "--out", "{tmp}/no/x"], "--out"),
        (
            ["disperse", "--n", "2", "--psi", "pi", "--box", "8", "--plot", "{tmp}/no/x.png"],
            "--plot",
        ),
        (["pack", "--disks", "--count", "16", "--out", "{tmp}/no/x.parquet"], "--out"),
        (["run", "{tmp}/missing.toml"], "no such TOML file"),
        (["run", "{tmp}/scene.toml", "--out", "{tmp}/file"], "is a file, not a folder"),
        (["study", "--quick", "--out", "{tmp}/file"], "is a file, not a folder"),
        (["study", "--quick", "--replicas", "0", "--out", "{tmp}/s"], "replicas"),
        (["demo", "--pairs", "-1", "--out", "{tmp}/d"], "--pairs = -1 must be"),
        (["pack", "--disks", "--count", "many"], "--count = 'many'"),
        (["pair", "--n", "2", "--psi", "pi/0"], "psi = 'pi/0' is not an angle"),
        (["lammps", "{tmp}/scene.toml", "--out", "{tmp}/file"], "is a file"),
    ],
)
def test_bad_paths_and_arguments_are_one_line_errors(args, needle, tmp_path):
    (tmp_path / "file").write_text("x")
    (tmp_path / "scene.toml").write_text(
        'protocol = "packing"\ncounts = [32]\nobservables = ["onset"]\n'
        '[[shapes]]\nkind = "disk"\nthickness = 1.0\n'
    )
    res = sesp_cli(*(a.format(tmp=tmp_path) for a in args))
    assert res.returncode == 2, (res.stdout, res.stderr)
    assert res.stderr.startswith("sesp: error:") and needle in res.stderr, res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "s").exists() and not (tmp_path / "d").exists()


def test_counts_like_samples_take_1e3(tmp_path):
    # --count 1e3 was refused while --samples 1e6 was accepted
    out = tmp_path / "p.parquet"
    res = sesp_cli(
        "pack", "--disks", "--count", "2e1", "--until", "onset", "--quiet", "--out", str(out)
    )
    assert res.returncode == 0, res.stderr
    assert out.exists()
