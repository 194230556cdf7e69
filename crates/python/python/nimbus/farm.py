"""Rendering a sequence's frames on a Dask cluster.

``render_frames(scene, frames, out, client=...)`` splits the frames into contiguous chunks and
runs each chunk as one task: ``nimbus render SCENE --frames A-B -o OUT --skip-existing`` (the
same command the Open Job Description template ``farm/nimbus-render.yaml`` runs), so a re-run
renders only the frames whose files are missing, and every worker writes the bytes a serial run
writes. The binary is ``executable`` (default: ``nimbus`` on the PATH, or ``$NIMBUS``).
"""

import os
import subprocess

from ._nimbus import frame_path as _frame_path, parse_frames as _parse_frames


def parse_frames(frames):
    """``"1-24"``, ``"1-24x2"``, ``range(1, 25)`` or a list of ints → a sorted list of frames
    (a string read as ``nimbus render --frames`` reads it)."""
    if isinstance(frames, str):
        return _parse_frames(frames)
    return sorted(int(f) for f in frames)


def chunks(frames, chunk_size):
    """Contiguous runs of at most ``chunk_size`` frames (a gap or the size ends a run)."""
    if chunk_size < 1:
        raise ValueError("chunk_size must be at least 1")
    out, run = [], []
    for f in frames:
        if run and (f != run[-1] + 1 or len(run) == chunk_size):
            out.append(run)
            run = []
        run.append(f)
    if run:
        out.append(run)
    return out


def render_chunk(scene, first, last, out, executable=None, extra=()):
    """Renders frames ``first``..``last`` of ``scene`` to ``out`` (a name with a run of ``#``),
    skipping frames already written; returns the frames' output paths."""
    exe = executable or os.environ.get("NIMBUS", "nimbus")
    cmd = [exe, "render", os.fspath(scene), "--frames", f"{first}-{last}", "-o", os.fspath(out),
           "--skip-existing", *extra]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr}")
    return [frame_path(out, f) for f in range(first, last + 1)]


def frame_path(out, frame):
    """``out`` with its last run of ``#`` replaced by ``frame``, zero-padded to the run's length:
    the name ``nimbus render -o OUT`` writes that frame to."""
    return _frame_path(os.fspath(out), frame)


def render_frames(scene, frames, out, client=None, chunk_size=4, executable=None, extra=()):
    """Renders ``frames`` of ``scene`` (a scene file, .vdb, .xml or .ma path) to ``out``
    (e.g. ``"out/frame.####.exr"``) in chunks of ``chunk_size`` contiguous frames, one Dask task
    a chunk on ``client`` (a ``dask.distributed.Client``; ``None`` runs them here, one after
    another). Returns the output paths, in frame order."""
    frames = parse_frames(frames)
    runs = chunks(frames, chunk_size)
    os.makedirs(os.path.dirname(os.fspath(out)) or ".", exist_ok=True)
    if client is None:
        paths = [render_chunk(scene, r[0], r[-1], out, executable, extra) for r in runs]
    else:
        futures = [
            client.submit(render_chunk, scene, r[0], r[-1], out, executable, tuple(extra),
                          pure=False)
            for r in runs
        ]
        paths = client.gather(futures)
    return [p for chunk in paths for p in chunk]
