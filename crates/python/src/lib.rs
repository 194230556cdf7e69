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

/// Where a Python scene comes from.
#[derive(Clone)]
enum Source {
    /// A file: a scene file, a grid file, a Maya scene or a mesh file.
    File(Box<nimbus_io::scene::Input>, PathBuf),
    /// Built in code: a scene file document and the grids its containers name.
    Built(toml::Table, Vec<Grids>),
}

/// A scene: `nimbus.load(path)` or `nimbus.Scene()` and its `add_*` methods.
#[pyclass(module = "nimbus")]
struct Scene {
    source: Source,
    /// The last resolution (frame, resolution override) and what it gave: a file is read once
    /// for `load`'s check and the renders after it. Samples and seed are applied after.
    resolved: Mutex<Option<(Key, nimbus_scene::scene::Scene)>>,
}

/// What a resolved scene depends on beyond its source.
type Key = (Option<i32>, Option<[u32; 2]>);

impl Clone for Scene {
    fn clone(&self) -> Self {
        Scene {
            source: self.source.clone(),
            resolved: Mutex::new(None),
        }
    }
}

/// The built scene's grids to its containers: `nimbus-memory-N.vdb` is grid set N; other files
/// are read as a scene file reads them.
struct MemoryLoader<'a> {
    grids: &'a [Grids],
}

impl SourceLoader for MemoryLoader<'_> {
    fn load(
        &self,
        request: &SourceRequest<'_>,
    ) -> Result<LoadedSource, nimbus_scene::scene::SourceError> {
        let name = request
            .path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let Some(index) = name
            .strip_prefix(MEMORY)
            .and_then(|n| n.strip_suffix(".vdb"))
            .and_then(|n| n.parse::<usize>().ok())
        else {
            return nimbus_io::scene::FileLoader::default().load(request);
        };
        let grids = self
            .grids
            .get(index)
            .ok_or_else(|| format!("no grids {index}"))?
            .clone();
        let res = grids.resolution().unwrap_or(glam::UVec3::ONE).as_dvec3();
        Ok(LoadedSource {
            grids,
            // a voxel 1/(the longest side) across: the unit cube around the longest axis
            dimensions: res / res.max_element(),
            world_from_local: glam::DMat4::IDENTITY,
        })
    }

    fn load_meshes(
        &self,
        path: &Path,
    ) -> Result<(Vec<nimbus_scene::mesh::Mesh>, Vec<String>), nimbus_scene::scene::SourceError>
    {
        nimbus_io::scene::FileLoader::default().load_meshes(path)
    }
}

fn scene_error(e: impl std::fmt::Display) -> PyErr {
    SceneError::new_err(e.to_string())
}

fn file_error(e: impl std::fmt::Display) -> PyErr {
    FileError::new_err(e.to_string())
}

/// A resolve's failure: unreadable sources are FileErrors, the rest SceneErrors.
fn resolve_error(e: nimbus_scene::scene::SceneError) -> PyErr {
    match e {
        nimbus_scene::scene::SceneError::Source { .. } => file_error(e),
        other => scene_error(other),
    }
}

impl Scene {
    /// The scene at `frame` with the overrides, resolved: what a render draws (from the last
    /// resolution where the frame and size are the same).
    fn resolve(
        &self,
        frame: Option<i32>,
        overrides: &nimbus_io::scene::Overrides,
    ) -> PyResult<nimbus_scene::scene::Scene> {
        let key = (frame, overrides.resolution);
        let mut cache = self.resolved.lock().unwrap_or_else(|e| e.into_inner());
        let mut scene = match cache.as_ref().filter(|(k, _)| *k == key) {
            Some((_, scene)) => scene.clone(),
            None => {
                let sized = nimbus_io::scene::Overrides {
                    resolution: overrides.resolution,
                    ..Default::default()
                };
                let scene = self.resolve_anew(frame, &sized)?;
                *cache = Some((key, scene.clone()));
                scene
            }
        };
        if let Some(spp) = overrides.spp {
            scene.render.spp = spp;
        }
        if let Some(seed) = overrides.seed {
            scene.render.seed = seed;
        }
        Ok(scene)
    }

    /// The scene at `frame` with the overrides, read and resolved.
    fn resolve_anew(
        &self,
        frame: Option<i32>,
        overrides: &nimbus_io::scene::Overrides,
    ) -> PyResult<nimbus_scene::scene::Scene> {
        match &self.source {
            Source::File(input, _) => {
                let frame = frame.unwrap_or_else(|| input.default_frame());
                input
                    .resolve(frame, overrides, &nimbus_io::scene::FileLoader::default())
                    .map_err(resolve_error)
            }
            Source::Built(doc, grids) => {
                let path = Path::new(BUILT);
                let mut file = SceneFile::parse(&doc.to_string(), path).map_err(scene_error)?;
                overrides.apply(&mut file.render);
                file.resolve_frame(path, &MemoryLoader { grids }, frame.unwrap_or(1))
                    .map_err(resolve_error)
            }
        }
    }

    /// The built scene's document, or an error for a scene read from a file (an edit: the
    /// last resolution no longer holds).
    fn document(&mut self) -> PyResult<(&mut toml::Table, &mut Vec<Grids>)> {
        *self.resolved.get_mut().unwrap_or_else(|e| e.into_inner()) = None;
        match &mut self.source {
            Source::Built(doc, grids) => Ok((doc, grids)),
            Source::File(_, path) => Err(SceneError::new_err(format!(
                "{}: a scene read from a file is not edited here; build one with nimbus.Scene()",
                path.display()
            ))),
        }
    }

    /// Appends `table` to the document's array `key` (`container`, `light`, `mesh`), checking
    /// the whole scene: a bad attribute is refused here, with the scene file's message.
    fn append(&mut self, key: &str, table: toml::Table) -> PyResult<()> {
        let before = self.clone();
        let (doc, _) = self.document()?;
        let list = doc
            .entry(key)
            .or_insert_with(|| toml::Value::Array(Vec::new()));
        if let toml::Value::Array(items) = list {
            items.push(toml::Value::Table(table));
        }
        self.check().inspect_err(|_| *self = before.clone())
    }

    /// Sets the document's table `key` (`camera`, `render`) to `table`, checked.
    fn set(&mut self, key: &str, table: toml::Table) -> PyResult<()> {
        let before = self.clone();
        let (doc, _) = self.document()?;
        doc.insert(key.to_owned(), toml::Value::Table(table));
        self.check().inspect_err(|_| *self = before.clone())
    }

    /// Whether the built scene parses and resolves (its grids in memory, its files read).
    fn check(&self) -> PyResult<()> {
        self.resolve(None, &Default::default()).map(|_| ())
    }
}

/// `densityScale` → `density_scale`: Maya's attribute names to the scene file's keys.
fn snake(key: &str) -> String {
    let mut out = String::new();
    for c in key.chars() {
        if c.is_ascii_uppercase() {
            if !out.is_empty() {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// A Python value as a scene file value: bools, numbers, strings, lists, tuples, dicts (keys
/// in either naming), numpy scalars and arrays; a ramp's points may be tuples
/// `(position, value[, interp])`.
fn to_toml(value: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    if let Ok(b) = value.cast::<pyo3::types::PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if let Ok(i) = value.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = value.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    if let Ok(s) = value.extract::<String>() {
        return Ok(toml::Value::String(s));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_table(d, what)?));
    }
    // numpy arrays become lists
    let value = if value.hasattr("tolist")? && !value.is_instance_of::<PyList>() {
        value.call_method0("tolist")?
    } else {
        value.clone()
    };
    if let Ok(items) = value.try_iter() {
        let items: Vec<Bound<'_, PyAny>> = items.collect::<PyResult<_>>()?;
        let is_point = |p: &Bound<'_, PyAny>| {
            p.is_instance_of::<PyTuple>()
                && p.len().is_ok_and(|n| (2..=3).contains(&n))
                && p.get_item(0).is_ok_and(|x| x.extract::<f64>().is_ok())
        };
        let points = !items.is_empty() && items.iter().all(is_point);
        let mut out = Vec::new();
        for item in &items {
            if points {
                let mut t = toml::Table::new();
                t.insert("position".into(), to_toml(&item.get_item(0)?, what)?);
                t.insert("value".into(), to_toml(&item.get_item(1)?, what)?);
                if item.len()? == 3 {
                    t.insert("interp".into(), to_toml(&item.get_item(2)?, what)?);
                }
                out.push(toml::Value::Table(t));
            } else {
                out.push(to_toml(item, what)?);
            }
        }
        return Ok(toml::Value::Array(out));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: a {} is not a value a scene holds (numbers, strings, lists, dicts)",
        value.get_type().name()?
    )))
}

fn to_table(d: &Bound<'_, PyDict>, what: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key = snake(&k.extract::<String>()?);
        if v.is_none() {
            continue;
        }
        let value = to_toml(&v, &format!("{what}.{key}"))?;
        t.insert(key, value);
    }
    Ok(t)
}

/// A scalar grid from a 3-D float32 or float16 array indexed [x, y, z] (any order or strides).
fn scalar_grid(name: &str, array: &Bound<'_, PyAny>) -> PyResult<ScalarGrid> {
    let values: Vec<f32>;
    let shape: [usize; 3];
    if let Ok(a) = array.extract::<PyReadonlyArray3<'_, f32>>() {
        let v = a.as_array();
        shape = [v.shape()[0], v.shape()[1], v.shape()[2]];
        values = x_fastest(&v);
    } else if let Ok(a) = array.extract::<PyReadonlyArray3<'_, half::f16>>() {
        let v = a.as_array().mapv(f32::from);
        shape = [v.shape()[0], v.shape()[1], v.shape()[2]];
        values = x_fastest(&v.view());
    } else {
        return Err(wrong_array(
            name,
            array,
            "a 3-D float32 or float16 array (x, y, z)",
        ));
    }
    if let Some(bad) = values.iter().position(|v| !v.is_finite()) {
        return Err(SceneError::new_err(format!(
            "{name}: voxel {bad} is not finite"
        )));
    }
    let res = glam::UVec3::new(shape[0] as u32, shape[1] as u32, shape[2] as u32);
    ScalarGrid::new(res, values).map_err(|e| SceneError::new_err(format!("{name}: {e}")))
}

/// A velocity grid from a 4-D float32 or float16 array indexed [x, y, z, component].
fn vector_grid(name: &str, array: &Bound<'_, PyAny>) -> PyResult<VectorGrid> {
    let view: Array4<f32> = if let Ok(a) = array.extract::<numpy::PyReadonlyArray4<'_, f32>>() {
        a.as_array().to_owned()
    } else if let Ok(a) = array.extract::<numpy::PyReadonlyArray4<'_, half::f16>>() {
        a.as_array().mapv(f32::from)
    } else {
        return Err(wrong_array(
            name,
            array,
            "a 4-D float32 or float16 array (x, y, z, 3)",
        ));
    };
    let s = view.shape();
    if s[3] != 3 {
        return Err(SceneError::new_err(format!(
            "{name}: its last axis holds {} components, not 3",
            s[3]
        )));
    }
    let v: ArrayView4<'_, f32> = view.view();
    let mut values = Vec::with_capacity(s[0] * s[1] * s[2]);
    for k in 0..s[2] {
        for j in 0..s[1] {
            for i in 0..s[0] {
                let c = [v[[i, j, k, 0]], v[[i, j, k, 1]], v[[i, j, k, 2]]];
                if !c.iter().all(|x| x.is_finite()) {
                    return Err(SceneError::new_err(format!(
                        "{name}: voxel ({i}, {j}, {k}) is not finite"
                    )));
                }
                values.push(c);
            }
        }
    }
    let res = glam::UVec3::new(s[0] as u32, s[1] as u32, s[2] as u32);
    VectorGrid::new(res, values).map_err(|e| SceneError::new_err(format!("{name}: {e}")))
}

fn x_fastest(v: &ArrayView3<'_, f32>) -> Vec<f32> {
    let s = v.shape();
    let mut out = Vec::with_capacity(v.len());
    for k in 0..s[2] {
        for j in 0..s[1] {
            for i in 0..s[0] {
                out.push(v[[i, j, k]]);
            }
        }
    }
    out
}

fn wrong_array(name: &str, array: &Bound<'_, PyAny>, wanted: &str) -> PyErr {
    let described = match array.cast::<numpy::PyUntypedArray>() {
        Ok(a) => format!(
            "a {}-D {} array of shape {:?}",
            a.ndim(),
            a.dtype(),
            a.shape()
        ),
        Err(_) => format!(
            "a {}",
            array
                .get_type()
                .name()
                .map_or("?".into(), |n| n.to_string())
        ),
    };
    PyTypeError::new_err(format!("{name} must be {wanted}; got {described}"))
}

/// A grid (x fastest) as a numpy array indexed [x, y, z].
fn grid_array<'py>(py: Python<'py>, g: &ScalarGrid) -> PyResult<Bound<'py, PyAny>> {
    let r = g.resolution();
    let a = Array3::from_shape_vec(
        (r.z as usize, r.y as usize, r.x as usize),
        g.data().to_vec(),
    )
    .map_err(|e| SceneError::new_err(e.to_string()))?;
    Ok(a.reversed_axes().into_pyarray(py).into_any())
}

fn vector_array<'py>(py: Python<'py>, g: &VectorGrid) -> PyResult<Bound<'py, PyAny>> {
    let r = g.resolution();
    let data: Vec<f32> = g.data().iter().flatten().copied().collect();
    let a = Array4::from_shape_vec((r.z as usize, r.y as usize, r.x as usize, 3), data)
        .map_err(|e| SceneError::new_err(e.to_string()))?;
    // [z, y, x, c] → [x, y, z, c]
    Ok(a.permuted_axes([2, 1, 0, 3]).into_pyarray(py).into_any())
}

fn matrix<'py>(py: Python<'py>, m: glam::DMat4) -> Bound<'py, PyAny> {
    // rows of the matrix (numpy's [row, column])
    let cols = m.to_cols_array_2d();
    let a = Array2::from_shape_fn((4, 4), |(r, c)| cols[c][r]);
    a.into_pyarray(py).into_any()
}

fn grids_dict<'py>(py: Python<'py>, grids: &Grids) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, grid) in [
        ("density", &grids.density),
        ("temperature", &grids.temperature),
        ("fuel", &grids.fuel),
        ("pressure", &grids.pressure),
        ("falloff", &grids.falloff),
    ] {
        if let Some(g) = grid {
            d.set_item(name, grid_array(py, g)?)?;
        }
    }
    if let Some(v) = &grids.velocity {
        d.set_item("velocity", vector_array(py, v)?)?;
    }
    Ok(d)
}

#[pymethods]
impl Scene {
    /// An empty scene to build: add containers, lights and meshes, set the camera and render.
    #[new]
    fn new() -> Self {
        Scene {
            source: Source::Built(toml::Table::new(), Vec::new()),
            resolved: Mutex::new(None),
        }
    }

    /// Adds a container of these grids (3-D float32 or float16 arrays indexed [x, y, z];
    /// velocity [x, y, z, 3]) with `attrs`: `name`, `dimensions`, `translate`, `rotate`,
    /// `rotate_order`, `scale`, and every `[container.shading]` key (or its Maya name:
    /// `densityScale`, `opacityInput`, ramps as lists of `(position, value[, interp])`;
    /// `texture` a dict). Checked as a scene file is.
    #[pyo3(signature = (density=None, temperature=None, fuel=None, pressure=None, velocity=None, falloff=None, **attrs))]
    #[expect(
        clippy::too_many_arguments,
        reason = "one keyword a grid, as Python calls it"
    )]
    fn add_container(
        &mut self,
        density: Option<&Bound<'_, PyAny>>,
        temperature: Option<&Bound<'_, PyAny>>,
        fuel: Option<&Bound<'_, PyAny>>,
        pressure: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        falloff: Option<&Bound<'_, PyAny>>,
        attrs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        let scalar =
            |name: &str, a: Option<&Bound<'_, PyAny>>| a.map(|a| scalar_grid(name, a)).transpose();
        let grids = Grids {
            density: scalar("density", density)?,
            temperature: scalar("temperature", temperature)?,
            fuel: scalar("fuel", fuel)?,
            pressure: scalar("pressure", pressure)?,
            falloff: scalar("falloff", falloff)?,
            velocity: velocity.map(|v| vector_grid("velocity", v)).transpose()?,
        };
        if grids.resolution().is_none() {
            return Err(SceneError::new_err(
                "add_container needs at least one grid (density, temperature, fuel, pressure, velocity or falloff)",
            ));
        }
        let attrs = match attrs {
            Some(a) => to_table(a, "container")?,
            None => toml::Table::new(),
        };
        const PLACEMENT: [&str; 6] = [
            "name",
            "dimensions",
            "translate",
            "rotate",
            "rotate_order",
            "scale",
        ];
        let mut table = toml::Table::new();
        let mut shading = toml::Table::new();
        for (k, v) in attrs {
            if PLACEMENT.contains(&k.as_str()) {
                table.insert(k, v);
            } else {
                shading.insert(k, v);
            }
        }
        let (_, stored) = self.document()?;
        let index = stored.len();
        stored.push(grids);
        table.insert(
            "file".into(),
            toml::Value::String(format!("{MEMORY}{index}.vdb")),
        );
        table.insert("shading".into(), toml::Value::Table(shading));
        let result = self.append("container", table);
        if result.is_err()
            && let Source::Built(_, grids) = &mut self.source
        {
            grids.truncate(index);
        }
        result
    }

    /// Adds a light: the `[[light]]` keys (`type`, `color`, `intensity`, `position`,
    /// `direction` or `target`, `cone_angle`, …) or their Maya names.
    #[pyo3(signature = (**attrs))]
    fn add_light(&mut self, attrs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let table = attrs
            .map(|a| to_table(a, "light"))
            .transpose()?
            .unwrap_or_default();
        self.append("light", table)
    }

    /// Adds meshes: the `[[mesh]]` keys (`file` or `generator`, placement, `material`).
    #[pyo3(signature = (**attrs))]
    fn add_mesh(&mut self, attrs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let table = attrs
            .map(|a| to_table(a, "mesh"))
            .transpose()?
            .unwrap_or_default();
        self.append("mesh", table)
    }

    /// Sets the camera: the `[camera]` keys (`eye`, `target`, `focal_length`, …).
    #[pyo3(signature = (**attrs))]
    fn set_camera(&mut self, attrs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let table = attrs
            .map(|a| to_table(a, "camera"))
            .transpose()?
            .unwrap_or_default();
        self.set("camera", table)
    }

    /// Sets the render defaults: the `[render]` keys (`resolution`, `spp`, `seed`, …).
    #[pyo3(signature = (**attrs))]
    fn set_render(&mut self, attrs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let table = attrs
            .map(|a| to_table(a, "render"))
            .transpose()?
            .unwrap_or_default();
        self.set("render", table)
    }

    /// The scene file a built scene is (its containers' grids named `nimbus-memory-N.vdb`).
    fn to_toml(&self) -> PyResult<String> {
        match &self.source {
            Source::Built(doc, _) => Ok(doc.to_string()),
            Source::File(_, path) => Err(SceneError::new_err(format!(
                "{}: read from a file; its text is the file's",
                path.display()
            ))),
        }
    }

    /// Container `index`'s grids as numpy arrays indexed [x, y, z] (velocity [x, y, z, 3]), with
    /// its `world_from_texture` (4 × 4): what the renderers read.
    #[pyo3(signature = (index=0, frame=None))]
    fn grids<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        frame: Option<i32>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let scene = self.resolve(frame, &Default::default())?;
        let c = scene.containers.get(index).ok_or_else(|| {
            SceneError::new_err(format!(
                "container {index}: the scene has {}",
                scene.containers.len()
            ))
        })?;
        let d = grids_dict(py, &c.grids)?;
        d.set_item("world_from_texture", matrix(py, c.world_from_texture()))?;
        d.set_item("name", c.name.clone())?;
        Ok(d)
    }

    /// The containers' names.
    #[getter]
    fn containers(&self) -> PyResult<Vec<String>> {
        let scene = self.resolve(None, &Default::default())?;
        Ok(scene.containers.iter().map(|c| c.name.clone()).collect())
    }

    fn __repr__(&self) -> String {
        match self.resolve(None, &Default::default()) {
            Ok(s) => format!(
                "<nimbus.Scene: {} container(s), {} mesh(es), {} light(s), {}x{} at {} spp>",
                s.containers.len(),
                s.meshes.len(),
                s.lights.len(),
                s.render.width,
                s.render.height,
                s.render.spp
            ),
            Err(e) => format!("<nimbus.Scene: {e}>"),
        }
    }

    /// Jupyter's inline picture: a quick 1-spp render at 320 pixels across.
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let full = self.resolve(None, &Default::default())?;
        let width = 320u32;
        let height = (width * full.render.height / full.render.width.max(1)).max(1);
        let overrides = nimbus_io::scene::Overrides {
            resolution: Some([width, height]),
            spp: Some(1),
            ..Default::default()
        };
        let scene = self.resolve(None, &overrides)?;
        let image = py
            .detach(|| render_scene(&scene, Renderer::Auto, 1.0))
            .map_err(RenderError::new_err)?;
        png_bytes(py, &image, scene.render.background)
    }
}

/// An engine made, with its notice, or why it could not be.
type Made = Result<(Engine, Option<String>), String>;

/// The engine for `choice`, made once per process (a GPU keeps its device and compiled
/// programs from one render to the next).
fn engine(choice: Renderer) -> Result<&'static (Engine, Option<String>), String> {
    static ENGINES: [OnceLock<Made>; 3] = [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let slot = match choice {
        Renderer::Auto => &ENGINES[0],
        Renderer::Gpu => &ENGINES[1],
        Renderer::Reference => &ENGINES[2],
    };
    slot.get_or_init(|| Engine::new(choice).map_err(|e| e.to_string()))
        .as_ref()
        .map_err(Clone::clone)
}

fn renderer(name: &str) -> PyResult<Renderer> {
    match name {
        "auto" => Ok(Renderer::Auto),
        "gpu" => Ok(Renderer::Gpu),
        "reference" => Ok(Renderer::Reference),
        other => Err(PyValueError::new_err(format!(
            "renderer `{other}`: auto, gpu or reference"
        ))),
    }
}

fn render_scene(
    scene: &nimbus_scene::scene::Scene,
    choice: Renderer,
    fluid_scale: f32,
) -> Result<Image, String> {
    let (engine, _) = engine(choice)?;
    let options = RenderOptions {
        renderer: choice,
        fluid_scale,
        ..Default::default()
    };
    options.validate().map_err(|e| e.to_string())?;
    nimbus_render::render(engine, scene, &options)
        .map(|r| r.image)
        .map_err(|e| e.to_string())
}

fn image_array<'py>(py: Python<'py>, image: &Image) -> Bound<'py, PyArray3<f32>> {
    let data: Vec<f32> = image.pixels.iter().flatten().copied().collect();
    let a = Array3::from_shape_vec((image.height as usize, image.width as usize, 4), data)
        .unwrap_or_else(|_| Array3::zeros((image.height as usize, image.width as usize, 4)));
    a.into_pyarray(py)
}

/// An (H, W, 4) float32 array (or anything numpy makes one of) as an image.
fn array_image(array: &Bound<'_, PyAny>) -> PyResult<Image> {
    let Ok(a) = array.extract::<PyReadonlyArray3<'_, f32>>() else {
        return Err(wrong_array("image", array, "an (H, W, 4) float32 array"));
    };
    let v = a.as_array();
    let s = v.shape();
    if s[2] != 4 {
        return Err(wrong_array("image", array, "an (H, W, 4) float32 array"));
    }
    let pixels = (0..s[0])
        .flat_map(|y| (0..s[1]).map(move |x| (y, x)))
        .map(|(y, x)| [v[[y, x, 0]], v[[y, x, 1]], v[[y, x, 2]], v[[y, x, 3]]])
        .collect();
    Ok(Image {
        width: s[1] as u32,
        height: s[0] as u32,
        pixels,
    })
}

fn png_bytes<'py>(
    py: Python<'py>,
    image: &Image,
    background: [f32; 3],
) -> PyResult<Bound<'py, PyBytes>> {
    let dir = std::env::temp_dir().join(format!("nimbus-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(file_error)?;
    let path = dir.join(format!("{:p}.png", image));
    nimbus_io::image::write(&path, image, background, None).map_err(file_error)?;
    let bytes = std::fs::read(&path).map_err(file_error)?;
    let _ = std::fs::remove_file(&path);
    Ok(PyBytes::new(py, &bytes))
}

/// Reads a scene file (.toml), an OpenVDB file (.vdb), a Maya nCache (.xml), a Maya ASCII
/// scene (.ma) or a mesh (.gltf, .glb, .obj) as a Scene.
#[pyfunction]
fn load(path: PathBuf) -> PyResult<Scene> {
    if !path.exists() {
        return Err(FileError::new_err(format!(
            "{}: no such file",
            path.display()
        )));
    }
    let input = nimbus_io::scene::open(&path).map_err(file_error)?;
    let scene = Scene {
        source: Source::File(Box::new(input), path),
        resolved: Mutex::new(None),
    };
    // read it now: a corrupt file fails here, naming itself
    scene.check()?;
    Ok(scene)
}

/// Renders `scene` into a float32 (H, W, 4) array: linear colour, straight alpha, as the EXR
/// holds it. `res` = (width, height), `spp`, `frame`, `seed` override the scene's; `renderer`
/// is `auto` (the GPU where there is one and the scene fits it), `gpu` or `reference`.
#[pyfunction]
#[pyo3(signature = (scene, res=None, spp=None, renderer="auto", frame=None, seed=None, fluid_scale=1.0))]
#[expect(clippy::too_many_arguments, reason = "Python keywords")]
fn render<'py>(
    py: Python<'py>,
    scene: &Scene,
    res: Option<(u32, u32)>,
    spp: Option<u32>,
    renderer: &str,
    frame: Option<i32>,
    seed: Option<u32>,
    fluid_scale: f32,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let choice = self::renderer(renderer)?;
    let overrides = nimbus_io::scene::Overrides {
        resolution: res.map(|(w, h)| [w, h]),
        spp,
        seed,
        camera: None,
    };
    let resolved = scene.resolve(frame, &overrides)?;
    let image = py
        .detach(|| render_scene(&resolved, choice, fluid_scale))
        .map_err(RenderError::new_err)?;
    Ok(image_array(py, &image))
}

/// Writes an (H, W, 4) float32 image to `path`: .png (8-bit sRGB, straight alpha) or .exr
/// (linear float), whole or not at all.
#[pyfunction]
fn write(image: &Bound<'_, PyAny>, path: PathBuf) -> PyResult<()> {
    let image = array_image(image)?;
    nimbus_io::image::write(&path, &image, [0.0; 3], None).map_err(file_error)
}

/// Reads a PNG or EXR image as an (H, W, 4) float32 array (linear, straight alpha).
#[pyfunction]
fn read_image<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let image = nimbus_io::image::read(&path).map_err(file_error)?;
    Ok(image_array(py, &image))
}

/// The PNG bytes of an (H, W, 4) float32 image (Jupyter's `_repr_png_`).
#[pyfunction]
fn encode_png<'py>(py: Python<'py>, image: &Bound<'_, PyAny>) -> PyResult<Bound<'py, PyBytes>> {
    let image = array_image(image)?;
    png_bytes(py, &image, [0.0; 3])
}

/// The grids of an OpenVDB file as numpy arrays indexed [x, y, z] (velocity [x, y, z, 3]), with
/// `index_to_world` and `texture_to_world` (4 × 4, numpy's rows), `index_min` and `sources`
/// (the file's grid behind each role).
#[pyfunction]
fn read_vdb<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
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
fn read_ncache<'py>(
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

/// A progressive render: samples added a few at a time, the image so far read at any time (a
/// notebook's live preview).
#[pyclass(module = "nimbus")]
struct Session {
    inner: Mutex<nimbus_render::Session<'static>>,
}

#[pymethods]
impl Session {
    #[new]
    #[pyo3(signature = (scene, res=None, renderer="auto", frame=None, seed=None, fluid_scale=1.0))]
    fn new(
        py: Python<'_>,
        scene: &Scene,
        res: Option<(u32, u32)>,
        renderer: &str,
        frame: Option<i32>,
        seed: Option<u32>,
        fluid_scale: f32,
    ) -> PyResult<Self> {
        let choice = self::renderer(renderer)?;
        let overrides = nimbus_io::scene::Overrides {
            resolution: res.map(|(w, h)| [w, h]),
            seed,
            ..Default::default()
        };
        let resolved = scene.resolve(frame, &overrides)?;
        let (engine, _) = engine(choice).map_err(RenderError::new_err)?;
        let options = RenderOptions {
            renderer: choice,
            fluid_scale,
            ..Default::default()
        };
        options
            .validate()
            .map_err(|e| RenderError::new_err(e.to_string()))?;
        let session = py
            .detach(|| nimbus_render::Session::new(engine, resolved, &options))
            .map_err(|e| RenderError::new_err(e.to_string()))?;
        Ok(Session {
            inner: Mutex::new(session),
        })
    }

    /// Renders `n` more samples (the GIL released meanwhile).
    fn add_samples(&self, py: Python<'_>, n: u32) -> PyResult<()> {
        py.detach(|| {
            let mut s = self.inner.lock().unwrap_or_else(|e| e.into_inner());
            s.add_samples(n, &|_| {})
        })
        .map_err(|e| RenderError::new_err(e.to_string()))
    }

    /// The samples so far.
    #[getter]
    fn samples(&self) -> u32 {
        self.inner
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .samples()
    }

    /// Which renderer draws: `gpu` or `reference`.
    #[getter]
    fn renderer(&self) -> &'static str {
        self.inner
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .renderer()
            .name()
    }

    /// The average of the samples so far, (H, W, 4) float32.
    fn image<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let image = self
            .inner
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .image()
            .map_err(|e| RenderError::new_err(e.to_string()))?;
        Ok(image_array(py, &image))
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
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(write, m)?)?;
    m.add_function(wrap_pyfunction!(encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(read_image, m)?)?;
    m.add_function(wrap_pyfunction!(read_vdb, m)?)?;
    m.add_function(wrap_pyfunction!(read_ncache, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
