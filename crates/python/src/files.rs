//! Files: images written and read, the VDB and nCache readers' grids as arrays.

use super::*;

/// Writes an (H, W, 4) float32 image to `path`: .png (8-bit sRGB, straight alpha) or .exr
/// (linear float), whole or not at all.
#[pyfunction]
pub(crate) fn write(image: &Bound<'_, PyAny>, path: PathBuf) -> PyResult<()> {
    let image = array_image(image)?;
    nimbus_io::image::write(&path, &image, [0.0; 3], None).map_err(file_error)
}

/// Reads a PNG or EXR image as an (H, W, 4) float32 array (linear, straight alpha).
#[pyfunction]
pub(crate) fn read_image<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let image = nimbus_io::image::read(&path).map_err(file_error)?;
    Ok(image_array(py, &image))
}

/// The PNG bytes of an (H, W, 4) float32 image (Jupyter's `_repr_png_`).
#[pyfunction]
pub(crate) fn encode_png<'py>(
    py: Python<'py>,
    image: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let image = array_image(image)?;
    png_bytes(py, &image, [0.0; 3])
}

/// The grids of an OpenVDB file as numpy arrays indexed [x, y, z] (velocity [x, y, z, 3]), with
/// `index_to_world` and `texture_to_world` (4 × 4, numpy's rows), `index_min` and `sources`
/// (the file's grid behind each role).
#[pyfunction]
pub(crate) fn read_vdb<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let volume = py
        .detach(|| nimbus_io::vdb::load_volume(&path, &nimbus_io::vdb::LoadOptions::default()))
        .map_err(file_error)?;
    let d = grids_dict(py, &volume.grids)?;
    d.set_item("index_to_world", matrix(py, volume.index_to_world))?;
    d.set_item("texture_to_world", matrix(py, volume.texture_to_world()))?;
    d.set_item("index_min", volume.index_min.to_array())?;
    let sources = PyDict::new(py);
    for (role, name) in &volume.sources {
        sources.set_item(format!("{role:?}").to_lowercase(), name)?;
    }
    d.set_item("sources", sources)?;
    Ok(d)
}

/// One frame of a Maya nCache fluid as numpy arrays indexed [x, y, z], with its `resolution`,
/// `offset` (auto-resize, local units) and `shape`; `shape` picks a fluid of several.
#[pyfunction]
#[pyo3(signature = (path, frame=1.0, shape=None))]
pub(crate) fn read_ncache<'py>(
    py: Python<'py>,
    path: PathBuf,
    frame: f64,
    shape: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let description = nimbus_io::ncache::read_description(&path).map_err(file_error)?;
    let shapes = description.fluid_shapes();
    let shape = match shape {
        Some(s) => s,
        None => shapes.first().cloned().ok_or_else(|| {
            FileError::new_err(format!("{}: the cache holds no fluid", path.display()))
        })?,
    };
    let fluid = py
        .detach(|| description.read_fluid(&shape, frame))
        .map_err(file_error)?;
    let d = grids_dict(py, &fluid.grids)?;
    d.set_item("resolution", fluid.resolution.to_array())?;
    d.set_item("offset", fluid.offset.to_array())?;
    d.set_item("shape", shape)?;
    Ok(d)
}

/// The frames `text` names (`N`, `A-B`, `A-BxSTEP`), read as `nimbus render --frames` reads them.
#[pyfunction]
pub(crate) fn parse_frames(text: &str) -> PyResult<Vec<i32>> {
    nimbus_scene::frames::FrameRange::parse(text)
        .map(|r| r.frames().collect())
        .map_err(PyValueError::new_err)
}

/// `pattern` with its last run of `#` replaced by `frame`, zero-padded to the run's length: the
/// name `nimbus render -o PATTERN` gives that frame.
#[pyfunction]
pub(crate) fn frame_path(pattern: &str, frame: i32) -> PyResult<String> {
    if !nimbus_scene::frames::has_frame_pattern(pattern) {
        return Err(PyValueError::new_err(format!(
            "{pattern}: the output name needs a run of # for the frame number"
        )));
    }
    Ok(nimbus_scene::frames::substitute_frame(pattern, frame))
}
