//! What the viewer shows and edits, without a window: the opened file, the frame, the scene with
//! the panel's edits, the camera being navigated; and the edits written back as a scene file.
//!
//! Edits are made on the resolved scene (the panel changes a container's shading or a light in
//! place; the session takes the new values without a compile). A new frame of a sequence keeps
//! them; a file changed on disk replaces them. `Save` writes the scene file the input came from
//! with the edited shading, the lights as they are shown and the current view as its `[camera]`.

use anyhow::{Context, Result, bail};
use nimbus_io::scene::{FileLoader, Input, Overrides};
use nimbus_render::interactive::Watch;
use nimbus_scene::frames::FrameRange;
use nimbus_scene::light::Light;
use nimbus_scene::navigate::Orbit;
use nimbus_scene::scene::{LightSpec, Scene, SceneFile, view_distance, world_bounds};
use std::path::{Path, PathBuf};

/// The viewer's document.
pub struct Document {
    /// The file opened.
    pub path: PathBuf,
    input: Input,
    overrides: Overrides,
    loader: FileLoader,
    /// The sequence's frames (`--frames`), for the time slider; None for one frame.
    pub frames: Option<FrameRange>,
    /// The frame shown.
    pub frame: i32,
    /// The scene shown: the file's at `frame`, with the panel's edits (the camera is the
    /// orbit's: [`Document::render_scene`] puts the two together).
    pub scene: Scene,
    /// The camera as navigation moves it.
    pub orbit: Orbit,
    watch: Watch,
}

impl Document {
    /// Opens `path` (any input `nimbus render` takes) at `frame` (the file's own when None).
    pub fn open(
        path: &Path,
        overrides: Overrides,
        frames: Option<FrameRange>,
        frame: Option<i32>,
    ) -> Result<Self> {
        let input = nimbus_io::scene::open(path)?;
        let frame = frame
            .or(frames.map(|f| f.first))
            .unwrap_or_else(|| input.default_frame());
        let loader = FileLoader::default();
        let scene = resolve(&input, frame, &overrides, &loader)?;
        let orbit = orbit_for(&scene);
        Ok(Self {
            path: path.to_owned(),
            watch: Watch::new(path),
            input,
            overrides,
            loader,
            frames,
            frame,
            scene,
            orbit,
        })
    }

    /// What the user should know about the file (fluids that render empty, unread meshes).
    pub fn warnings(&self) -> Vec<String> {
        let mut all = self.input.warnings();
        all.extend(self.scene.warnings.iter().cloned());
        all
    }

    /// The scene to render: the edited scene through the navigated camera.
    pub fn render_scene(&self) -> Scene {
        let mut scene = self.scene.clone();
        scene.camera = self.orbit.camera.clone();
        scene
    }

    /// The aspect ratio of the image.
    pub fn aspect(&self) -> f64 {
        f64::from(self.scene.render.width) / f64::from(self.scene.render.height.max(1))
    }

    /// Frames everything (F): the containers' and meshes' bounds.
    pub fn frame_all(&mut self) {
        if let Some((lo, hi)) = world_bounds(&self.scene.containers, &self.scene.meshes) {
            let aspect = self.aspect();
            self.orbit.frame(lo, hi, aspect);
        }
    }

    /// Shows `frame` of the sequence, keeping the panel's edits (shading and lights, matched by
    /// position) and the camera.
    pub fn set_frame(&mut self, frame: i32) -> Result<()> {
        let mut scene = resolve(&self.input, frame, &self.overrides, &self.loader)?;
        for (new, old) in scene.containers.iter_mut().zip(&self.scene.containers) {
            new.shading = old.shading.clone();
        }
        if scene.lights.len() == self.scene.lights.len() {
            scene.lights = self.scene.lights.clone();
        }
        self.scene = scene;
        self.frame = frame;
        Ok(())
    }

    /// Reads the file again if it changed on disk since it was read (or saved): its scene
    /// replaces the edits; the camera stays where navigation put it. True where it reloaded.
    pub fn reload_if_changed(&mut self) -> Result<bool> {
        if !self.watch.changed() {
            return Ok(false);
        }
        let input = nimbus_io::scene::open(&self.path)?;
        self.scene = resolve(&input, self.frame, &self.overrides, &self.loader)?;
        self.input = input;
        Ok(true)
    }

    /// Where `Save` writes the scene when not told: a scene file over itself; a grid or mesh file
    /// as a scene file beside it (`smoke.vdb` → `smoke.toml`).
    pub fn default_scene_path(&self) -> PathBuf {
        self.path.with_extension("toml")
    }

    /// The edited scene as a scene file: the input's own file with each container's shading
    /// from the edits, the lights as shown, the current view as the camera and the view's
    /// samples per pixel.
    pub fn scene_file(&self) -> Result<SceneFile> {
        let Input::Scene { file, .. } = &self.input else {
            bail!(
                "{}: a Maya scene is not written back; `Save image` keeps the picture, and a \
                 scene file (.toml) or grid file opened in the viewer saves as a .toml",
                self.path.display()
            );
        };
        let mut file = file.clone();
        if file.containers.len() != self.scene.containers.len() {
            bail!(
                "{}: {} containers in the file and {} shown; the edits cannot be matched",
                self.path.display(),
                file.containers.len(),
                self.scene.containers.len()
            );
        }
        for (spec, container) in file.containers.iter_mut().zip(&self.scene.containers) {
            spec.shading = container.shading.clone();
        }
        // lights the file named keep what the viewer does not edit (depth maps, links); the
        // default key light becomes a light of the file
        let specs = if file.lights.len() == self.scene.lights.len() {
            file.lights.clone()
        } else {
            vec![LightSpec::default(); self.scene.lights.len()]
        };
        file.lights = specs
            .into_iter()
            .zip(&self.scene.lights)
            .map(|(spec, light)| light_spec(spec, light))
            .collect();
        file.camera = self.orbit.camera_spec();
        // the samples the view accumulates to
        file.render.spp = self.scene.render.spp;
        Ok(file)
    }

    /// Writes [`Document::scene_file`] to `to` (through a temporary file and a rename). Relative
    /// paths inside it are made absolute where `to` is in another folder than the input. Saving
    /// over the input is not a change on disk to reload.
    pub fn save_scene(&mut self, to: &Path) -> Result<()> {
        let mut file = self.scene_file()?;
        let from = folder(&self.path);
        if folder(to) != from {
            let absolute = |p: &mut Option<PathBuf>| {
                if let Some(p) = p.as_mut().filter(|p| p.is_relative()) {
                    *p = std::path::absolute(from.join(&*p)).unwrap_or_else(|_| from.join(&*p));
                }
            };
            file.containers
                .iter_mut()
                .for_each(|c| absolute(&mut c.file));
            file.meshes.iter_mut().for_each(|m| absolute(&mut m.file));
        }
        let text = file
            .to_toml()
            .map_err(|e| anyhow::anyhow!("{}: {e}", to.display()))?;
        let tmp = to.with_extension(format!("toml.{}.tmp", std::process::id()));
        std::fs::write(&tmp, text)
            .and_then(|()| std::fs::rename(&tmp, to))
            .inspect_err(|_| {
                let _ = std::fs::remove_file(&tmp);
            })
            .with_context(|| format!("writing {}", to.display()))?;
        if to == self.path {
            self.watch = Watch::new(&self.path);
        }
        Ok(())
    }
}

/// The samples a still view accumulates to at least, where `--spp` does not say.
pub const VIEW_SPP: u32 = 16;

/// The scene of `input` at `frame`, jittered (a viewer accumulates samples as `nimbus render`
/// does), with at least [`VIEW_SPP`] samples unless the overrides name them.
fn resolve(input: &Input, frame: i32, overrides: &Overrides, loader: &FileLoader) -> Result<Scene> {
    let mut scene = input
        .resolve(frame, overrides, loader)
        .with_context(|| format!("frame {frame}"))?;
    scene.render.jitter = true;
    if overrides.spp.is_none() {
        scene.render.spp = scene.render.spp.max(VIEW_SPP);
    }
    Ok(scene)
}

fn folder(path: &Path) -> PathBuf {
    let parent = path.parent().unwrap_or(Path::new(""));
    std::path::absolute(parent).unwrap_or_else(|_| parent.to_owned())
}

/// The camera of `scene` turning around the middle of what it sees
/// (nimbus_scene::scene::view_distance).
fn orbit_for(scene: &Scene) -> Orbit {
    Orbit::new(scene.camera.clone(), view_distance(scene))
}

/// `spec` with what the viewer shows of `light`: its kind, colour, intensity, position, direction
/// (written as `direction`, so the file renders what was shown), cone, penumbra, dropoff and
/// whether it casts shadows.
fn light_spec(spec: LightSpec, light: &Light) -> LightSpec {
    LightSpec {
        kind: light.kind,
        color: light.color.to_array(),
        intensity: light.intensity,
        position: light.position.as_dvec3().to_array(),
        direction: Some(light.direction.as_dvec3().to_array()),
        target: None,
        rotate: None,
        decay_rate: light.decay,
        cone_angle: light.cone_angle.to_degrees(),
        penumbra_angle: light.penumbra_angle.to_degrees(),
        dropoff: light.dropoff,
        shadows: light.shadows,
        ..spec
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nimbus_scene::ramp::{Ramp, RampEntry, RampInterp};

    fn scene_dir(text: &str) -> (PathBuf, PathBuf) {
        let dir = std::env::temp_dir().join(format!(
            "nimbus-viewer-doc-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("scene.toml");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    const SCENE: &str = r#"
[render]
resolution = [64, 48]
spp = 2

[[container]]
generator = { kind = "s1_smoke", resolution = 16, seed = 1 }
dimensions = [2.0, 2.0, 2.0]

[[light]]
type = "spot"
position = [4.0, 4.0, 4.0]
target = [0.0, 0.0, 0.0]
cone_angle = 50.0
"#;

    #[test]
    fn edits_and_the_view_save_back_and_resolve_to_the_same_scene() {
        let (dir, path) = scene_dir(SCENE);
        let mut doc = Document::open(&path, Overrides::default(), None, None).unwrap();
        // a ramp point moved, a bias, a light's colour and position, a tumble and a dolly
        let shading = &mut doc.scene.containers[0].shading;
        shading.opacity = Ramp::new(vec![
            RampEntry {
                position: 0.1,
                value: 0.0,
                interp: RampInterp::Smooth,
            },
            RampEntry {
                position: 0.7,
                value: 0.8,
                interp: RampInterp::Linear,
            },
        ]);
        shading.opacity_input_bias = 0.3;
        doc.scene.lights[0].color = glam::Vec3::new(1.0, 0.5, 0.25);
        doc.scene.lights[0].position = glam::Vec3::new(5.0, 3.0, 4.0);
        doc.orbit.tumble(40.0, -15.0);
        doc.orbit.dolly(2.0);
        let shown = doc.render_scene();
        let saved = dir.join("saved.toml");
        doc.save_scene(&saved).unwrap();
        let again = Document::open(&saved, Overrides::default(), None, None).unwrap();
        let back = again.render_scene();
        assert_eq!(back.containers[0].shading, shown.containers[0].shading);
        let (a, b) = (&back.lights[0], &shown.lights[0]);
        assert_eq!(a.color, b.color);
        assert!((a.position - b.position).length() < 1e-6);
        assert!((a.direction - b.direction).length() < 1e-6);
        assert!((a.cone_angle - b.cone_angle).abs() < 1e-6);
        let (ca, cb) = (back.camera.world_from_view, shown.camera.world_from_view);
        assert!(ca.abs_diff_eq(cb, 1e-9), "{ca:?} vs {cb:?}");
        assert_eq!(back.render.width, 64);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_new_frame_keeps_the_edits_and_a_file_changed_on_disk_replaces_them() {
        let (dir, path) = scene_dir(SCENE);
        let mut doc = Document::open(&path, Overrides::default(), None, None).unwrap();
        doc.scene.containers[0].shading.density_scale = 3.0;
        doc.set_frame(2).unwrap();
        assert_eq!(doc.frame, 2);
        assert_eq!(doc.scene.containers[0].shading.density_scale, 3.0);
        assert!(!doc.reload_if_changed().unwrap());
        // saving over the input is not a change to reload
        doc.save_scene(&path).unwrap();
        assert!(!doc.reload_if_changed().unwrap());
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(&path, SCENE.replace("spp = 2", "spp = 30")).unwrap();
        assert!(doc.reload_if_changed().unwrap());
        assert_eq!(doc.scene.render.spp, 30);
        assert_ne!(doc.scene.containers[0].shading.density_scale, 3.0);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_scene_saved_to_another_folder_finds_its_files() {
        let (dir, path) = scene_dir(SCENE);
        let doc = Document::open(&path, Overrides::default(), None, None).unwrap();
        let mut file = doc.scene_file().unwrap();
        assert!(file.camera.eye.is_some());
        // a grid file beside the scene, named relatively
        file.containers[0].generator = None;
        file.containers[0].file = Some(PathBuf::from("grid.vdb"));
        let text = file.to_toml().unwrap();
        let path = dir.join("relative.toml");
        std::fs::write(&path, text).unwrap();
        let input = nimbus_io::scene::open(&path).unwrap();
        let mut doc = Document {
            path: path.clone(),
            input,
            overrides: Overrides::default(),
            loader: FileLoader::default(),
            frames: None,
            frame: 1,
            scene: doc.scene.clone(),
            orbit: doc.orbit.clone(),
            watch: Watch::new(&path),
        };
        let elsewhere = dir.join("sub");
        std::fs::create_dir_all(&elsewhere).unwrap();
        doc.save_scene(&elsewhere.join("moved.toml")).unwrap();
        let written = SceneFile::read(&elsewhere.join("moved.toml")).unwrap();
        let file = written.containers[0].file.as_ref().unwrap();
        assert!(file.is_absolute() && file.ends_with("grid.vdb"), "{file:?}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
