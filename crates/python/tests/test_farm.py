"""The render farm: the Open Job Description template and the Dask helper."""

import os
import shutil
import subprocess

import pytest

from conftest import REPO

import nimbus.farm as farm

TEMPLATE = REPO / "farm" / "nimbus-render.yaml"


def frames_in(folder):
    return sorted(p.name for p in folder.iterdir() if p.suffix == ".exr")


def test_frames_and_chunks():
    assert farm.parse_frames("1-6") == [1, 2, 3, 4, 5, 6]
    assert farm.parse_frames("2-10x4") == [2, 6, 10]
    assert farm.chunks([1, 2, 3, 4, 5, 6], 2) == [[1, 2], [3, 4], [5, 6]]
    assert farm.chunks([1, 2, 4, 5, 6], 4) == [[1, 2], [4, 5, 6]]
    assert farm.frame_path("out/f.####.exr", 7) == "out/f.0007.exr"
    with pytest.raises(ValueError):
        farm.parse_frames("6-1")
    # as the renderer names and reads them: the last run of #, negative frames, an upper-case X
    assert farm.frame_path("v##/f.####.exr", 7) == "v##/f.0007.exr"
    assert farm.frame_path("f.####.exr", -7) == "f.-007.exr"
    assert farm.parse_frames("-3--1") == [-3, -2, -1]
    assert farm.parse_frames("1-5X2") == [1, 3, 5]
    with pytest.raises(ValueError):
        farm.frame_path("out/f.exr", 1)


def openjd(*args):
    exe = shutil.which("openjd")
    if exe is None:
        pytest.fail("openjd (PyPI openjd-cli) is not installed: .ci/run installs it")
    return subprocess.run([exe, *args], capture_output=True, text=True)


def test_the_job_template_validates():
    done = openjd("check", str(TEMPLATE))
    assert done.returncode == 0, done.stdout + done.stderr


def test_openjd_runs_six_frames_in_three_chunks_and_resumes(nimbus_exe, animated, tmp_path):
    out = tmp_path / "out"
    params = ["-p", f"Scene={animated}", "-p", "Frames=1-6", "-p", "ChunkSize=2",
              "-p", f"OutDir={out}", "-p", f"Nimbus={nimbus_exe}"]
    done = openjd("run", str(TEMPLATE), *params)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Chunks run: 3" in done.stdout, done.stdout
    assert frames_in(out) == [f"frame.{f:04}.exr" for f in range(1, 7)]
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    os.remove(out / "frame.0004.exr")
    done = openjd("run", str(TEMPLATE), *params)
    assert done.returncode == 0, done.stdout + done.stderr
    after = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert sorted(after) == sorted(before)
    # only the deleted frame was rendered again
    changed = [n for n in after if n == "frame.0004.exr" or after[n] != before[n]]
    assert changed == ["frame.0004.exr"], changed


def test_dask_renders_the_frames_as_the_serial_run_does(nimbus_exe, animated, tmp_path):
    from dask.distributed import Client, LocalCluster

    serial = farm.render_frames(animated, "1-6", tmp_path / "serial" / "frame.####.exr",
                                chunk_size=2, executable=nimbus_exe)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        spread = farm.render_frames(animated, "1-6", tmp_path / "dask" / "frame.####.exr",
                                    client=client, chunk_size=2, executable=nimbus_exe)
    assert len(serial) == len(spread) == 6
    for a, b in zip(serial, spread):
        with open(a, "rb") as fa, open(b, "rb") as fb:
            assert fa.read() == fb.read(), f"{a} and {b} differ"
    # a re-run with a frame missing renders only that frame
    os.remove(spread[2])
    before = {p: os.stat(p).st_mtime_ns for p in spread if os.path.exists(p)}
    farm.render_frames(animated, "1-6", tmp_path / "dask" / "frame.####.exr",
                       chunk_size=2, executable=nimbus_exe)
    assert os.path.exists(spread[2])
    assert all(os.stat(p).st_mtime_ns == t for p, t in before.items())
