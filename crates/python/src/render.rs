//! Rendering: one engine a renderer a process, `nimbus.render` and the progressive
//! `nimbus.Session`, the GIL released while they draw.

use super::*;

/// An engine made, with its notice, or why it could not be.
pub(crate) type Made = Result<(Engine, Option<String>), String>;

/// The engine for `choice`, made once per process (a GPU keeps its device and compiled
/// programs from one render to the next).
pub(crate) fn engine(choice: Renderer) -> Result<&'static (Engine, Option<String>), String> {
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

pub(crate) fn renderer(name: &str) -> PyResult<Renderer> {
    match name {
        "auto" => Ok(Renderer::Auto),
        "gpu" => Ok(Renderer::Gpu),
        "reference" => Ok(Renderer::Reference),
        other => Err(PyValueError::new_err(format!(
            "renderer `{other}`: auto, gpu or reference"
        ))),
    }
}

pub(crate) fn render_scene(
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

/// Renders `scene` into a float32 (H, W, 4) array: linear colour, straight alpha, as the EXR
/// holds it. `res` = (width, height), `spp`, `frame`, `seed` override the scene's; `renderer`
/// is `auto` (the GPU where there is one and the scene fits it), `gpu` or `reference`.
#[pyfunction]
#[pyo3(signature = (scene, res=None, spp=None, renderer="auto", frame=None, seed=None, fluid_scale=1.0))]
#[expect(clippy::too_many_arguments, reason = "Python keywords")]
pub(crate) fn render<'py>(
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

/// A progressive render: samples added a few at a time, the image so far read at any time (a
/// notebook's live preview).
#[pyclass(module = "nimbus")]
pub(crate) struct Session {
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
