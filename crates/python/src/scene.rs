//! `nimbus.Scene`: a scene read from a file, or built in code as a scene file document with
//! its grids in memory (MemoryLoader), resolved by the same code as a `.toml`; and `nimbus.load`.

use super::*;

/// Where a Python scene comes from.
#[derive(Clone)]
pub(crate) enum Source {
    /// A file: a scene file, a grid file, a Maya scene or a mesh file.
    File(Box<nimbus_io::scene::Input>, PathBuf),
    /// Built in code: a scene file document and the grids its containers name.
    Built(toml::Table, Vec<Grids>),
}

/// A scene: `nimbus.load(path)` or `nimbus.Scene()` and its `add_*` methods.
#[pyclass(module = "nimbus")]
pub(crate) struct Scene {
    source: Source,
    /// The last resolution (frame, resolution override) and what it gave: a file is read once
    /// for `load`'s check and the renders after it. Samples and seed are applied after.
    resolved: Mutex<Option<(Key, nimbus_scene::scene::Scene)>>,
}

/// What a resolved scene depends on beyond its source.
pub(crate) type Key = (Option<i32>, Option<[u32; 2]>);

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
pub(crate) struct MemoryLoader<'a> {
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

impl Scene {
    /// The scene at `frame` with the overrides, resolved: what a render draws (from the last
    /// resolution where the frame and size are the same).
    pub(crate) fn resolve(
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
    pub(crate) fn check(&self) -> PyResult<()> {
        self.resolve(None, &Default::default()).map(|_| ())
    }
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
        let attrs = keywords(attrs, "container")?;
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
        let table = keywords(attrs, "light")?;
        self.append("light", table)
    }

    /// Adds meshes: the `[[mesh]]` keys (`file` or `generator`, placement, `material`).
    #[pyo3(signature = (**attrs))]
    fn add_mesh(&mut self, attrs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let table = keywords(attrs, "mesh")?;
        self.append("mesh", table)
    }

    /// Sets the camera: the `[camera]` keys (`eye`, `target`, `focal_length`, …).
    #[pyo3(signature = (**attrs))]
    fn set_camera(&mut self, attrs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let table = keywords(attrs, "camera")?;
        self.set("camera", table)
    }

    /// Sets the render defaults: the `[render]` keys (`resolution`, `spp`, `seed`, …).
    #[pyo3(signature = (**attrs))]
    fn set_render(&mut self, attrs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let table = keywords(attrs, "render")?;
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

/// Reads a scene file (.toml), an OpenVDB file (.vdb), a Maya nCache (.xml), a Maya ASCII
/// scene (.ma) or a mesh (.gltf, .glb, .obj) as a Scene.
#[pyfunction]
pub(crate) fn load(path: PathBuf) -> PyResult<Scene> {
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
