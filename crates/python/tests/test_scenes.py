"""nimbus's Python bindings: scenes from files and arrays, renders, errors, the GIL."""

import subprocess
import threading
import time

import numpy as np
import pytest

import nimbus
from conftest import REPO, blob


def built(density, **shading):
    s = nimbus.Scene()
    s.add_container(density=density, **shading)
    s.add_light(type="directional", direction=[-1, -1, -1])
    s.set_camera(eye=[0.0, 0.0, 3.0], target=[0.0, 0.0, 0.0])
    return s


def test_a_grid_goes_in_and_the_same_voxels_come_out():
    d = blob(10)
    d[1, 2, 3] = 0.75  # one voxel that says which axis is which
    s = built(d)
    out = s.grids(0)["density"]
    assert out.shape == d.shape and out.dtype == np.float32
    assert np.array_equal(out, d)
    assert out[1, 2, 3] == np.float32(0.75)


@pytest.mark.parametrize(
    "variant",
    ["float16", "fortran", "strided", "transposed-copy"],
)
def test_float16_fortran_and_non_contiguous_arrays_are_read_as_the_same_voxels(variant):
    d = blob(10)
    if variant == "float16":
        a = d.astype(np.float16)
        expected = a.astype(np.float32)
    elif variant == "fortran":
        a, expected = np.asfortranarray(d), d
    elif variant == "strided":
        big = np.zeros((20, 10, 10), np.float32)
        big[::2] = d
        a, expected = big[::2], d
        assert not a.flags["C_CONTIGUOUS"]
    else:
        a = np.ascontiguousarray(d.transpose(2, 1, 0)).transpose(2, 1, 0)
        expected = d
    out = built(a).grids(0)["density"]
    assert np.array_equal(out, expected)


@pytest.mark.parametrize(
    "array, says",
    [
        (np.zeros((4, 4, 4), np.float64), "float32 or float16"),
        (np.zeros((4, 4, 4), np.int32), "float32 or float16"),
        (np.zeros((4, 4), np.float32), "3-D"),
        ([[[0.0]]], "float32 or float16"),
    ],
)
def test_wrong_dtypes_and_shapes_are_refused(array, says):
    s = nimbus.Scene()
    with pytest.raises(TypeError, match=says):
        s.add_container(density=array)


def test_velocity_needs_three_components_and_finite_values():
    s = nimbus.Scene()
    with pytest.raises(nimbus.SceneError, match="3"):
        s.add_container(density=blob(4), velocity=np.zeros((4, 4, 4, 2), np.float32))
    bad = blob(4)
    bad[0, 0, 0] = np.nan
    with pytest.raises(nimbus.SceneError, match="not finite"):
        s.add_container(density=bad)


def test_attributes_are_checked_as_the_scene_file_checks_them():
    s = nimbus.Scene()
    with pytest.raises(nimbus.SceneError, match="densty_scale"):
        s.add_container(density=blob(4), densty_scale=2.0)
    with pytest.raises(nimbus.SceneError, match="opacity_input"):
        s.add_container(density=blob(4), opacity_input="colour")
    with pytest.raises(nimbus.SceneError, match="shadow_color"):
        s.add_light(type="spot", shadow_color=[-1.0, 0.0, 0.0])
    with pytest.raises(nimbus.SceneError, match="dmap_resolution"):
        s.add_light(type="spot", use_depth_map_shadows=True, dmap_resolution=0)
    # a refused addition leaves the scene as it was
    assert s.containers == []
    # Maya's names work as well as the scene file's, ramps as (position, value[, interp])
    s.add_container(
        density=blob(4),
        densityScale=2.0,
        opacityInput="density",
        opacity=[(0.0, 0.0), (1.0, 1.0, "smooth")],
        color=[(0.0, [1.0, 0.5, 0.2])],
    )
    text = s.to_toml()
    assert "density_scale = 2.0" in text and 'interp = "smooth"' in text


def test_a_render_is_an_image_like_the_cli_renders():
    scene = REPO / "examples" / "s1-smoke" / "scene.toml"
    image = nimbus.render(nimbus.load(scene), res=(48, 36), spp=2, renderer="reference")
    assert isinstance(image, np.ndarray) and isinstance(image, nimbus.Image)
    assert image.shape == (36, 48, 4) and image.dtype == np.float32
    assert image[..., 3].max() > 0.5


def test_the_image_equals_the_cli_render_of_the_same_scene(nimbus_exe, tmp_path):
    scene = REPO / "examples" / "s1-smoke" / "scene.toml"
    out = tmp_path / "cli.exr"
    subprocess.run(
        [nimbus_exe, "render", str(scene), "-o", str(out), "--res", "48x36", "--spp", "2",
         "--renderer", "reference"],
        check=True,
        capture_output=True,
    )
    cli = nimbus.read_image(out)
    ours = nimbus.render(nimbus.load(scene), res=(48, 36), spp=2, renderer="reference")
    assert np.abs(cli - ours).max() <= 1e-6
    # and written by the bindings, read back the same
    nimbus.write(ours, tmp_path / "py.exr")
    assert np.abs(nimbus.read_image(tmp_path / "py.exr") - ours).max() <= 1e-6


def test_every_kind_of_file_loads(animated):
    assert nimbus.load(REPO / "examples" / "fire" / "scene.toml").containers == ["fire"]
    s = nimbus.load(animated)
    assert s.containers == ["puffShape"]
    first = nimbus.render(s, res=(32, 16), frame=1, renderer="reference")
    last = nimbus.render(s, res=(32, 16), frame=6, renderer="reference")
    # the puff moved from the left half to the right half
    assert first[:, :16, 3].sum() > 2 * first[:, 16:, 3].sum()
    assert last[:, 16:, 3].sum() > 2 * last[:, :16, 3].sum()


def test_a_corrupt_vdb_raises_a_file_error_naming_it(tmp_path):
    bad = tmp_path / "broken.vdb"
    bad.write_bytes(b"\x20\x42\x44\x56" + bytes(range(200)))
    with pytest.raises(nimbus.FileError, match="broken.vdb") as e:
        nimbus.read_vdb(bad)
    assert isinstance(e.value, nimbus.Error)
    with pytest.raises(nimbus.Error, match="broken.vdb"):
        nimbus.load(bad)
    with pytest.raises(nimbus.FileError, match="missing.vdb"):
        nimbus.load(tmp_path / "missing.vdb")


def test_renderer_names_and_options_are_checked():
    s = built(blob(6))
    with pytest.raises(ValueError, match="renderer"):
        nimbus.render(s, renderer="cycles")
    with pytest.raises(nimbus.RenderError, match="fluid scale"):
        nimbus.render(s, res=(8, 8), fluid_scale=2.0)


def test_a_session_adds_samples_and_equals_the_one_shot_render():
    s = built(blob(8))
    session = nimbus.Session(s, res=(24, 16), renderer="reference")
    session.add_samples(2)
    session.add_samples(2)
    assert session.samples == 4 and session.renderer == "reference"
    once = nimbus.render(s, res=(24, 16), spp=4, renderer="reference")
    assert np.abs(session.image() - once).max() <= 1e-6


def test_jupyter_draws_scenes_and_images_inline():
    s = built(blob(6))
    assert s._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"
    image = nimbus.render(s, res=(16, 12), renderer="reference")
    assert image._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_gil_is_released_while_rendering():
    s = built(blob(24))
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    nimbus.render(s, res=(200, 150), spp=8, renderer="reference")
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # a thread that could not run would tick at most at the edges
    assert end - start > 0.05, "the render was too quick to tell"
    assert len(during) > 10, f"{len(during)} ticks in {end - start:.2f} s"
