"""Throughput of nimbus.farm.render_frames: a 24-frame sequence rendered serially, and on a Dask
LocalCluster of 1 and 2 workers, start to finish, on this machine; and the bindings' overhead:
S1b rendered through Python and by the CLI, each as a whole process.

    NIMBUS=target/release/nimbus PYTHONPATH=target/python-site python3 farm/bench.py
"""

import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import nimbus.farm as farm

REPO = pathlib.Path(__file__).resolve().parents[1]
NIMBUS = os.environ.get("NIMBUS", str(REPO / "target" / "release" / "nimbus"))

SEQUENCE = """
[render]
resolution = [320, 240]
spp = 4
[camera]
eye = [0.0, 0.2, 2.6]
[[container]]
generator = { kind = "smoke_plume", resolution = 48, seed = 5 }
[container.shading]
density_scale = 2.0
self_shadowing = true
[[light]]
type = "directional"
direction = [-1, -1, -0.5]
"""


def timed(f):
    start = time.perf_counter()
    f()
    return time.perf_counter() - start


def whole_process(cmd, runs=3):
    return statistics.median(timed(lambda: subprocess.run(cmd, check=True, capture_output=True))
                             for _ in range(runs))


def main():
    from dask.distributed import Client, LocalCluster

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        scene = tmp / "sequence.toml"
        scene.write_text(SEQUENCE)
        rows = []
        seconds = timed(lambda: farm.render_frames(scene, "1-24", tmp / "serial" / "f.####.exr",
                                                   chunk_size=4, executable=NIMBUS))
        rows.append(("serial (no Dask)", seconds))
        for workers in (1, 2):
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                out = tmp / f"dask{workers}" / "f.####.exr"
                seconds = timed(lambda: farm.render_frames(scene, "1-24", out, client=client,
                                                           chunk_size=4, executable=NIMBUS))
            rows.append((f"Dask, {workers} worker(s)", seconds))
        print(f"24 frames of {scene.name} (320x240, 4 spp), chunks of 4, {os.cpu_count()} cores")
        print("| run | seconds | frames / s |")
        print("|---|---|---|")
        for name, s in rows:
            print(f"| {name} | {s:.1f} | {24 / s:.2f} |")

        s1b = REPO / "examples" / "s1-smoke" / "scene.toml"
        for renderer in ("gpu", "reference"):
            cli = whole_process([NIMBUS, "render", str(s1b), "--spp", "1", "--renderer", renderer,
                                 "-o", str(tmp / "cli.exr")])
            py = whole_process([sys.executable, "-c",
                                "import nimbus, sys; nimbus.write(nimbus.render(nimbus.load(sys.argv[1]),"
                                f" spp=1, renderer='{renderer}'), sys.argv[2])",
                                str(s1b), str(tmp / "py.exr")])
            print(f"S1b 800x600 1 spp, {renderer}, whole process (median of 3): CLI {cli:.2f} s, "
                  f"Python {py:.2f} s ({py / cli:.2f}x)")


if __name__ == "__main__":
    main()
