"""nimbus: fluid volumes (smoke, fire, clouds) rendered with Maya's fluid shading.

Scenes come from files (``nimbus.load``: .toml, .vdb, .xml nCache, .ma, .gltf/.glb/.obj) or are
built in code from numpy arrays (``nimbus.Scene`` and its ``add_container``, ``add_light``,
``add_mesh``, ``set_camera``, ``set_render``), with attributes named as the scene file names them
or by their Maya names, checked the same way. ``nimbus.render`` returns a float32 (H, W, 4)
array (linear colour, straight alpha, as the EXR holds it) that Jupyter shows inline;
``nimbus.write`` saves one as PNG or EXR. ``nimbus.farm`` renders a sequence's frames over a
Dask cluster; ``farm/nimbus-render.yaml`` in the repository is the Open Job Description job.
"""

import numpy as _np

from ._nimbus import (  # noqa: F401
    Error,
    FileError,
    RenderError,
    Scene,
    SceneError,
    Session as _Session,
    __version__,
    encode_png as _encode_png,
    load,
    read_image as _read_image,
    read_ncache,
    read_vdb,
    render as _render,
    write,
)

__all__ = [
    "Error",
    "FileError",
    "Image",
    "RenderError",
    "Scene",
    "SceneError",
    "Session",
    "load",
    "read_image",
    "read_ncache",
    "read_vdb",
    "render",
    "write",
]


class Image(_np.ndarray):
    """A rendered image: a float32 (H, W, 4) numpy array that Jupyter draws inline."""

    def __new__(cls, array):
        return _np.asarray(array, dtype=_np.float32).view(cls)

    def _repr_png_(self):
        return _encode_png(_np.ascontiguousarray(self, dtype=_np.float32))


def render(scene, res=None, spp=None, renderer="auto", frame=None, seed=None, fluid_scale=1.0):
    """Renders ``scene`` into a float32 (H, W, 4) ``Image``.

    ``res`` is (width, height); ``spp``, ``frame`` and ``seed`` override the scene's;
    ``renderer`` is ``"auto"`` (the GPU where there is one and the scene fits it, else the CPU
    reference), ``"gpu"`` or ``"reference"``. The GIL is released while it renders.
    """
    return Image(
        _render(
            scene,
            res=res,
            spp=spp,
            renderer=renderer,
            frame=frame,
            seed=seed,
            fluid_scale=fluid_scale,
        )
    )


def read_image(path):
    """Reads a PNG or EXR file as a float32 (H, W, 4) ``Image`` (linear, straight alpha)."""
    return Image(_read_image(path))


class Session:
    """A progressive render: ``add_samples(n)`` a few at a time, ``image()`` at any time."""

    def __init__(self, scene, res=None, renderer="auto", frame=None, seed=None, fluid_scale=1.0):
        self._inner = _Session(
            scene, res=res, renderer=renderer, frame=frame, seed=seed, fluid_scale=fluid_scale
        )

    def add_samples(self, n=1):
        """Renders ``n`` more samples (the GIL released meanwhile)."""
        self._inner.add_samples(n)

    @property
    def samples(self):
        """The samples so far."""
        return self._inner.samples

    @property
    def renderer(self):
        """``"gpu"`` or ``"reference"``: which renderer draws."""
        return self._inner.renderer

    def image(self):
        """The average of the samples so far, an ``Image``."""
        return Image(self._inner.image())

    def _repr_png_(self):
        return self.image()._repr_png_()
