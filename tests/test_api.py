"""dem2d as a library (dem2d/api.py): every public call against an independent
reference (tests/api_check.py) in this process and on 2 MPI ranks, and the
same script through the API and through the ``dem2d`` program giving
byte-identical dumps on 1 and 2 ranks."""

import os
import subprocess
import sys

import api_check
import pytest
from lammps_ref import mpirun_path
from scenes import ROOT, run_dem2d

SAME = api_check.SCENE + "run 150\n"          # dumps ${out}.dump, ${out}.gsd


def _same_dumps(work):
    for ext in ("dump", "gsd"):
        cli = (work / f"cli.{ext}").read_bytes()
        assert len(cli) > 1000
        assert (work / f"api.{ext}").read_bytes() == cli, ext
        assert (work / f"list.{ext}").read_bytes() == cli, ext


def test_every_call_in_process_and_same_dumps_as_cli(tmp_path, monkeypatch):
    from mpi4py import MPI
    monkeypatch.chdir(tmp_path)
    (tmp_path / "in.same").write_text(SAME)
    api_check.check_all(str(tmp_path), MPI.COMM_WORLD)
    run_dem2d(SAME, str(tmp_path), args=["-var", "out", "cli"], input_name="in.same")
    _same_dumps(tmp_path)


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_every_call_on_2_ranks_and_same_dumps_as_cli(tmp_path):
    (tmp_path / "in.same").write_text(SAME)
    proc = subprocess.run([mpirun_path(), "-np", "2", sys.executable,
                           f"{ROOT}/tests/api_check.py", str(tmp_path)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=900,
                          check=False)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "API OK ranks=2" in proc.stdout
    run_dem2d(SAME, str(tmp_path), nprocs=2, args=["-var", "out", "cli"],
              input_name="in.same")
    _same_dumps(tmp_path)


def test_package_exports_the_library_lazily():
    import dem2d
    from dem2d import Dem2D, lammps
    assert lammps is Dem2D and Dem2D.__module__ == "dem2d.api"
    with pytest.raises(AttributeError):
        dem2d.no_such_name       # noqa: B018


@pytest.mark.skipif(mpirun_path() is None, reason="no mpirun")
def test_example_script_runs_alike_on_1_and_2_ranks(tmp_path):
    """inputs/example_api.py under python and under mpirun -np 2 python -m mpi4py:
    the same S(t) (printed to 4 decimals), falling from the aligned start."""
    out = {}
    for n in (1, 2):
        cmd = [sys.executable, "-m", "mpi4py", f"{ROOT}/inputs/example_api.py", "3"]
        if n > 1:
            cmd = [mpirun_path(), "-np", "2"] + cmd
        work = tmp_path / f"np{n}"
        work.mkdir()
        proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True,
                              timeout=600, check=False,
                              env=dict(os.environ, PYTHONPATH=ROOT))
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
        out[n] = [ln for ln in proc.stdout.splitlines() if ln.startswith("t =")]
        assert (work / "rods.gsd").exists()
    assert out[1] == out[2] and len(out[1]) == 3
    s = [float(ln.split("S =")[1]) for ln in out[1]]
    assert 1.0 > s[0] > s[1] > s[2] > 0.9
