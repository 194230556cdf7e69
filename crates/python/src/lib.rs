//! nimbus as a Python module (`nimbus._nimbus`, re-exported by python/nimbus/__init__.py): scenes
//! from files (`load`) or built in code from numpy arrays and attributes named as the scene file
//! names them (or by their Maya names), renders into float32 (H, W, 4) arrays, a progressive
//! session, the VDB and nCache readers' grids as arrays. A scene built in code is a scene file
//! document and its grids in memory: it is checked, resolved and rendered by the same code as a
//! `.toml` (nimbus_scene::scene::SceneFile), so its attributes are checked the same way and its
//! errors read the same. Every error is a `nimbus.Error` (`FileError`, `SceneError`,
//! `RenderError`); the GIL is released while a render runs.

use nimbus_render::{Engine, RenderOptions, Renderer};
use nimbus_scene::grid::{Grids, ScalarGrid, VectorGrid};
use nimbus_scene::image::Image;
use nimbus_scene::scene::{LoadedSource, SceneFile, SourceLoader, SourceRequest};
use numpy::ndarray::{Array2, Array3, Array4, ArrayView3, ArrayView4};
use numpy::{IntoPyArray, PyArray3, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

pyo3::create_exception!(
    _nimbus,
    Error,
    PyException,
    "Anything nimbus refuses: the base of FileError, SceneError and RenderError."
);
pyo3::create_exception!(
    _nimbus,
    FileError,
    Error,
    "A file that cannot be read (missing, truncated, corrupt): the message names it."
);
pyo3::create_exception!(
    _nimbus,
    SceneError,
    Error,
    "An attribute, array or scene nimbus refuses, with the same message as a scene file's."
);
pyo3::create_exception!(
    _nimbus,
    RenderError,
    Error,
    "A render that failed: no GPU where one was asked for, a scene that does not fit it."
);

/// The file name a container built from arrays gets in its scene document (MemoryLoader).
const MEMORY: &str = "nimbus-memory-";

/// The name a scene built in code has in messages.
const BUILT: &str = "scene built in Python";

mod arrays;
mod files;
mod render;
mod scene;
mod values;

use arrays::*;
use render::{Session, render_scene};
use scene::Scene;
use values::*;

pub(crate) fn scene_error(e: impl std::fmt::Display) -> PyErr {
    SceneError::new_err(e.to_string())
}

pub(crate) fn file_error(e: impl std::fmt::Display) -> PyErr {
    FileError::new_err(e.to_string())
}

/// A resolve's failure: unreadable sources are FileErrors, the rest SceneErrors.
pub(crate) fn resolve_error(e: nimbus_scene::scene::SceneError) -> PyErr {
    match e {
        nimbus_scene::scene::SceneError::Source { .. } => file_error(e),
        other => scene_error(other),
    }
}

/// The module.
#[pymodule]
fn _nimbus(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("RenderError", py.get_type::<RenderError>())?;
    m.add_class::<Scene>()?;
    m.add_class::<Session>()?;
    m.add_function(wrap_pyfunction!(scene::load, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(files::write, m)?)?;
    m.add_function(wrap_pyfunction!(files::encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_image, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_vdb, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_ncache, m)?)?;
    m.add_function(wrap_pyfunction!(files::parse_frames, m)?)?;
    m.add_function(wrap_pyfunction!(files::frame_path, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
