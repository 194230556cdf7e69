//! [`SceneFile::resolve`]: a scene file made into a [`Scene`] — grid sources loaded, containers
//! and lights placed, the camera framed where the file does not place it.

use super::*;

impl SceneFile {
    /// Parses scene TOML; `path` names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Parse {
            path: path.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })
    }

    /// Reads and parses a scene file.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// The scene file as TOML text that parses back to this one (a viewer's `Save`): every
    /// key written, defaults included.
    pub fn to_toml(&self) -> Result<String, String> {
        toml::to_string(self).map_err(|e| format!("the scene does not write as TOML: {e}"))
    }

    /// Builds the scene at frame 1 (see [`SceneFile::resolve_frame`]).
    pub fn resolve(&self, path: &Path, loader: &dyn SourceLoader) -> Result<Scene, SceneError> {
        self.resolve_frame(path, loader, 1)
    }

    /// Builds the scene for `frame`: loads sources (relative paths against `path`'s folder), places
    /// everything, frames the camera if the file does not place it, adds the key light if there is
    /// no light.
    pub fn resolve_frame(
        &self,
        path: &Path,
        loader: &dyn SourceLoader,
        frame: i32,
    ) -> Result<Scene, SceneError> {
        let invalid = |message: String| SceneError::Invalid {
            path: path.to_owned(),
            message,
        };
        let [width, height] = self.render.resolution;
        if width == 0 || height == 0 || width > 32768 || height > 32768 {
            return Err(invalid(format!(
                "render.resolution {width}x{height} is outside 1..=32768"
            )));
        }
        if self.render.spp == 0 {
            return Err(invalid("render.spp must be at least 1".into()));
        }
        let base = path.parent().unwrap_or(Path::new("."));
        let mut containers = Vec::with_capacity(self.containers.len());
        for (index, spec) in self.containers.iter().enumerate() {
            containers.push(spec.resolve(index, base, path, loader, frame)?);
        }
        let render = RenderSettings {
            width,
            height,
            spp: self.render.spp,
            seed: self.render.seed,
            background: self.render.background,
            frame,
            ..RenderSettings::default()
        };
        let mut meshes = Vec::new();
        let mut warnings = Vec::new();
        for (index, spec) in self.meshes.iter().enumerate() {
            let (m, w) = spec.resolve(index, base, path, loader)?;
            meshes.extend(m);
            warnings.extend(w);
        }
        let camera = self
            .camera
            .resolve(&containers, &meshes, f64::from(width) / f64::from(height))
            .map_err(invalid)?;
        let mut lights = Vec::with_capacity(self.lights.len().max(1));
        for (index, spec) in self.lights.iter().enumerate() {
            lights.push(
                spec.resolve()
                    .map_err(|m| invalid(format!("light {}: {m}", index + 1)))?,
            );
        }
        if lights.is_empty() && self.render.default_light {
            lights.push(key_light(&camera));
        }
        link_lights(&self.lights, &mut containers, &mut meshes).map_err(invalid)?;
        Ok(Scene {
            containers,
            meshes,
            lights,
            camera,
            render,
            warnings,
        })
    }
}

/// Whether a light's link `link` names the container or mesh `name`: itself, or a part of a
/// `[[mesh]]` entry's (`link/part`).
fn links(link: &str, name: &str) -> bool {
    name.strip_prefix(link)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with('/'))
}

/// Light linking: what a light's `links` do not name, it does not light (the light's index in
/// its `unlit_by`); a link naming nothing is an error.
fn link_lights(
    specs: &[LightSpec],
    containers: &mut [Container],
    meshes: &mut [Mesh],
) -> Result<(), String> {
    for (j, spec) in specs.iter().enumerate() {
        let Some(names) = &spec.links else {
            continue;
        };
        let named = |name: &str| names.iter().any(|n| links(n, name));
        if let Some(n) = names.iter().find(|n| {
            !containers.iter().any(|c| links(n, &c.name))
                && !meshes.iter().any(|m| links(n, &m.name))
        }) {
            return Err(format!(
                "light {}: links `{n}`, which names no container or mesh",
                j + 1
            ));
        }
        for c in containers.iter_mut().filter(|c| !named(&c.name)) {
            c.unlit_by.push(j);
        }
        for m in meshes.iter_mut().filter(|m| !named(&m.name)) {
            m.unlit_by.push(j);
        }
    }
    Ok(())
}

impl MeshSpec {
    /// The meshes of this entry's file, placed by its transform, with its material overrides.
    fn resolve(
        &self,
        index: usize,
        base: &Path,
        path: &Path,
        loader: &dyn SourceLoader,
    ) -> Result<(Vec<Mesh>, Vec<String>), SceneError> {
        let name = format!("mesh {}", index + 1);
        let fail = |error: crate::scene::SourceError| SceneError::Source {
            path: path.to_owned(),
            container: name.clone(),
            error,
        };

        let transform = placement(self.translate, self.rotate, self.rotate_order, self.scale)
            .map_err(|m| fail(m.into()))?;
        check_finite(
            &[transform.translate, transform.rotate].concat(),
            "translate and rotate",
        )
        .map_err(|m| fail(m.into()))?;
        let m = &self.material;
        let colour = |v: Option<[f32; 3]>, what: &str| match v {
            Some(c) if c.iter().any(|x| !x.is_finite() || *x < 0.0) => Err(format!(
                "material.{what} {c:?} must be finite and not negative"
            )),
            other => Ok(other.map(Vec3::from)),
        };
        let color = colour(m.color, "color").map_err(|e| fail(e.into()))?;
        let specular = colour(m.specular, "specular").map_err(|e| fail(e.into()))?;
        let emission = colour(m.emission, "emission").map_err(|e| fail(e.into()))?;
        let (mut meshes, warnings) = match (&self.file, self.generator) {
            (Some(file), None) => loader.load_meshes(&base.join(file)).map_err(&fail)?,
            (None, Some(g)) => (vec![g.build(crate::mesh::Material::default())], Vec::new()),
            (Some(_), Some(_)) => {
                return Err(fail("give either `file` or `generator`, not both".into()));
            }
            (None, None) => {
                return Err(fail(
                    "needs a `file` (.gltf, .glb or .obj) or a `generator`".into(),
                ));
            }
        };
        if let Some(n) = &self.name {
            let several = meshes.len() > 1;
            for m in &mut meshes {
                m.name = if several {
                    format!("{n}/{}", m.name)
                } else {
                    n.clone()
                };
            }
        }
        let world = transform.matrix();
        let meshes = meshes
            .into_iter()
            .map(|mesh| {
                let mut mesh = mesh.transformed(world);
                if let Some(casts) = self.casts_shadows {
                    mesh.casts_shadows = casts;
                }
                if let Some(receives) = self.receive_shadows {
                    mesh.receives_shadows = receives;
                }
                let mat = &mut mesh.material;
                if let Some(c) = color {
                    mat.color = c;
                }
                if let Some(c) = specular {
                    mat.specular = c;
                }
                if let Some(c) = emission {
                    mat.emission = c;
                }
                if let Some(d) = m.diffuse {
                    mat.diffuse = d.max(0.0);
                }
                if let Some(s) = m.shininess {
                    mat.shininess = s.max(0.0);
                }
                mesh
            })
            .collect();
        Ok((meshes, warnings))
    }
}

/// A container's or mesh's transform from its keys (identity where absent); the scale must be
/// finite and non-zero.
fn placement(
    translate: Option<[f64; 3]>,
    rotate: Option<[f64; 3]>,
    rotate_order: Option<RotateOrder>,
    scale: Option<[f64; 3]>,
) -> Result<Transform, String> {
    let transform = Transform {
        translate: translate.unwrap_or([0.0; 3]),
        rotate: rotate.unwrap_or([0.0; 3]),
        rotate_order: rotate_order.unwrap_or_default(),
        scale: scale.unwrap_or([1.0; 3]),
    };
    if transform.scale.iter().any(|&v| v == 0.0 || !v.is_finite()) {
        return Err(format!(
            "scale {:?} must be finite and non-zero",
            transform.scale
        ));
    }
    Ok(transform)
}

pub(super) fn check_finite(values: &[f64], what: &str) -> Result<(), String> {
    match values.iter().all(|v| v.is_finite()) {
        true => Ok(()),
        false => Err(format!("{what} must be finite, found {values:?}")),
    }
}

impl ContainerSpec {
    fn resolve(
        &self,
        index: usize,
        base: &Path,
        path: &Path,
        loader: &dyn SourceLoader,
        frame: i32,
    ) -> Result<Container, SceneError> {
        let name = self
            .name
            .clone()
            .unwrap_or_else(|| format!("container {}", index + 1));
        let failed = |error: crate::scene::SourceError| SceneError::Source {
            path: path.to_owned(),
            container: name.clone(),
            error,
        };
        let fail = |message: String| failed(message.into());
        let source = match (&self.file, &self.generator) {
            (Some(_), Some(_)) => {
                return Err(fail("give either `file` or `generator`, not both".into()));
            }
            (None, None) => return Err(fail("needs a `file` or a `generator`".into())),
            (Some(file), None) => {
                let cache_frame = match &self.frame {
                    Some(expr) => expr
                        .eval(f64::from(frame))
                        .map_err(|e| fail(format!("frame: {e}")))?,
                    None => f64::from(frame),
                };
                let file = substitute_frame(&file.to_string_lossy(), cache_frame.round() as i32);
                let file = base.join(file);
                let request = SourceRequest {
                    path: &file,
                    names: &self.grids,
                    frame: cache_frame,
                    shape: self.shape.as_deref(),
                };
                loader.load(&request).map_err(failed)?
            }
            (None, Some(g)) => {
                let default = if g.kind == GeneratorKind::S1Smoke {
                    128
                } else {
                    64
                };
                let resolution = g.resolution.unwrap_or(default);
                if !(2..=1024).contains(&resolution) {
                    return Err(fail(format!(
                        "generator.resolution {resolution} is outside 2..=1024"
                    )));
                }
                let made = generate(g.kind, resolution, g.seed).map_err(|e| fail(e.to_string()))?;
                LoadedSource {
                    grids: made.grids,
                    dimensions: made.dimensions,
                    world_from_local: DMat4::IDENTITY,
                }
            }
        };
        let dimensions = self
            .dimensions
            .map(DVec3::from)
            .unwrap_or(source.dimensions);
        let s = &self.shading;
        let checks = [
            check_finite(&dimensions.to_array(), "dimensions"),
            (dimensions.min_element() > 0.0)
                .then_some(())
                .ok_or(format!("dimensions must be positive, found {dimensions}")),
            (s.quality > 0.0 && s.quality <= 64.0)
                .then_some(())
                .ok_or(format!("shading.quality {} is outside (0, 64]", s.quality)),
            s.transparency
                .iter()
                .all(|t| (0.0..=1.0).contains(t))
                .then_some(())
                .ok_or(format!(
                    "shading.transparency {:?} must lie in [0, 1]",
                    s.transparency
                )),
            (0.0..=1.0)
                .contains(&s.edge_dropoff)
                .then_some(())
                .ok_or(format!(
                    "shading.edge_dropoff {} must lie in [0, 1]",
                    s.edge_dropoff
                )),
        ];
        for check in checks {
            check.map_err(&fail)?;
        }
        let transform =
            placement(self.translate, self.rotate, self.rotate_order, self.scale).map_err(&fail)?;
        let mut shading = self.shading.clone();
        shading.texture.resolve_time(frame).map_err(&fail)?;
        Ok(Container {
            name: name.clone(),
            resolution: source.grids.resolution().unwrap_or(glam::UVec3::ONE),
            grids: Arc::new(source.grids),
            dimensions,
            world_from_local: transform.matrix() * source.world_from_local,
            shading,
            unlit_by: Vec::new(),
        })
    }
}

impl CameraSpec {
    fn resolve(
        &self,
        containers: &[Container],
        meshes: &[Mesh],
        aspect: f64,
    ) -> Result<Camera, String> {
        let mut camera = Camera {
            focal_length: self.focal_length,
            horizontal_film_aperture: self.horizontal_film_aperture,
            vertical_film_aperture: self.vertical_film_aperture,
            film_fit: self.film_fit,
            horizontal_film_offset: self.horizontal_film_offset,
            vertical_film_offset: self.vertical_film_offset,
            near_clip: self.near_clip,
            far_clip: self.far_clip,
            orthographic: self.orthographic,
            orthographic_width: self.orthographic_width,
            world_from_view: DMat4::IDENTITY,
        };
        let positive = [
            ("focal_length", self.focal_length),
            ("horizontal_film_aperture", self.horizontal_film_aperture),
            ("vertical_film_aperture", self.vertical_film_aperture),
            ("near_clip", self.near_clip),
            ("orthographic_width", self.orthographic_width),
        ];
        for (key, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("camera.{key} must be positive, found {v}"));
            }
        }
        if self.far_clip.is_nan() || self.far_clip <= self.near_clip {
            return Err(format!(
                "camera.far_clip {} must exceed near_clip {}",
                self.far_clip, self.near_clip
            ));
        }
        camera.world_from_view = match (self.eye, self.translate) {
            (Some(_), Some(_)) => return Err("camera: give `eye` or `translate`, not both".into()),
            (Some(eye), None) => {
                let target = self.target.unwrap_or([0.0; 3]);
                let (eye, target, up) =
                    (DVec3::from(eye), DVec3::from(target), DVec3::from(self.up));
                let forward = target - eye;
                if forward.length() == 0.0
                    || forward.cross(up).length() < 1e-9 * forward.length() * up.length()
                {
                    return Err("camera: eye, target and up must not be collinear".into());
                }
                look_at(eye, target, up)
            }
            (None, Some(t)) => Transform {
                translate: t,
                rotate: self.rotate,
                rotate_order: self.rotate_order,
                scale: [1.0; 3],
            }
            .matrix(),
            (None, None) => frame_containers(&mut camera, containers, meshes, aspect),
        };
        Ok(camera)
    }
}

/// The world-space bounds of all containers and meshes.
pub fn world_bounds(containers: &[Container], meshes: &[Mesh]) -> Option<(DVec3, DVec3)> {
    let mut bounds: Option<(DVec3, DVec3)> = None;
    for (lo, hi) in meshes.iter().filter_map(Mesh::bounds) {
        let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
        bounds = Some(bounds.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
    }
    for c in containers {
        let m = c.world_from_texture();
        for corner in 0..8 {
            let u = DVec3::new(
                (corner & 1) as f64,
                ((corner >> 1) & 1) as f64,
                (corner >> 2) as f64,
            );
            let p = m.transform_point3(u);
            bounds = Some(bounds.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))));
        }
    }
    bounds
}

/// Places `camera` to see every container and mesh, from Maya's default perspective direction
/// (1, 0.75, 1).
pub fn frame_containers(
    camera: &mut Camera,
    containers: &[Container],
    meshes: &[Mesh],
    aspect: f64,
) -> DMat4 {
    let (lo, hi) = world_bounds(containers, meshes).unwrap_or((DVec3::splat(-1.0), DVec3::ONE));
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-6);
    let (fw, fh) = camera.fitted_film(aspect);
    let half_angle = (0.5 * fw.min(fh) * crate::camera::MM_PER_INCH / camera.focal_length).atan();
    let distance = 1.05 * radius / half_angle.sin();
    camera.near_clip = camera.near_clip.min(0.01 * distance);
    camera.far_clip = camera.far_clip.max(4.0 * (distance + radius));
    if camera.orthographic {
        camera.orthographic_width = 2.1 * radius * camera.horizontal_film_aperture / fw.min(fh);
    }
    look_at(
        centre + DVec3::new(1.0, 0.75, 1.0).normalize() * distance,
        centre,
        DVec3::Y,
    )
}

/// How far in front of `scene`'s camera the middle of the scene's bounds lies, along the view (10
/// units where that is behind the camera or there is nothing): what a viewer turns around and
/// where a stereo rig's eyes agree by default.
pub fn view_distance(scene: &Scene) -> f64 {
    let camera = &scene.camera;
    let forward = camera.forward();
    world_bounds(&scene.containers, &scene.meshes)
        .map(|(lo, hi)| (0.5 * (lo + hi) - camera.position()).dot(forward))
        .filter(|d| *d > 1e-6)
        .unwrap_or(10.0)
}

/// The stereo rig a viewer or `nimbus render --stereo` starts from around `scene`'s camera: zero
/// parallax at [`view_distance`], the interaxial 1/30 of it.
pub fn default_stereo(scene: &Scene, mode: crate::camera::StereoMode) -> crate::camera::Stereo {
    let zero_parallax = view_distance(scene);
    crate::camera::Stereo {
        mode,
        interaxial: zero_parallax / 30.0,
        zero_parallax,
    }
}

/// The default key light's lattice: its steps across the world axes are multiples of
/// 1/`KEY_LIGHT_STEPS` of its largest one ([`key_light`]).
pub const KEY_LIGHT_STEPS: u32 = 4;

/// The default key light: directional, from above left of the camera, turned (by at most 10.2°:
/// each step rounds by at most half a quarter of the largest, which does not round) to
/// the nearest direction whose steps across the world axes are multiples of a quarter
/// ([`KEY_LIGHT_STEPS`]) of its largest one: the light cache of a container with cubic voxels
/// along the world axes then follows its rays from vertex to vertex exactly
/// (nimbus_gpu::light_cache `Fill::Chains`).
pub fn key_light(camera: &Camera) -> Light {
    let direction = camera
        .world_from_view
        .transform_vector3(DVec3::new(0.45, -0.65, -0.6))
        .normalize();
    let steps = f64::from(KEY_LIGHT_STEPS);
    let quarters = (direction * (steps / direction.abs().max_element())).round();
    Light {
        kind: LightKind::Directional,
        direction: quarters.normalize_or(direction).as_vec3(),
        ..Light::default()
    }
}

impl LightSpec {
    fn resolve(&self) -> Result<Light, String> {
        let position = DVec3::from(self.position);
        let direction = match (self.direction, self.target, self.rotate) {
            (Some(d), None, None) => DVec3::from(d),
            (None, Some(t), None) => DVec3::from(t) - position,
            (None, None, Some(r)) => Transform {
                rotate: r,
                ..Transform::default()
            }
            .matrix()
            .transform_vector3(DVec3::NEG_Z),
            (None, None, None) => DVec3::NEG_Z,
            _ => return Err("give one of `direction`, `target` and `rotate`".into()),
        };
        check_finite(&direction.to_array(), "direction")?;
        check_finite(&self.position, "position")?;
        if direction.length() == 0.0 {
            return Err("direction has zero length".into());
        }
        if !(self.intensity.is_finite() && self.color.iter().all(|c| c.is_finite())) {
            return Err("color and intensity must be finite".into());
        }
        if !self.shadow_color.iter().all(|c| c.is_finite() && *c >= 0.0) {
            return Err(format!(
                "shadow_color {:?} must be finite and not negative",
                self.shadow_color
            ));
        }
        Ok(Light {
            kind: self.kind,
            color: Vec3::from(self.color),
            intensity: self.intensity,
            position: position.as_vec3(),
            direction: direction.normalize().as_vec3(),
            decay: self.decay_rate,
            cone_angle: self.cone_angle.to_radians(),
            penumbra_angle: self.penumbra_angle.to_radians(),
            dropoff: self.dropoff,
            shadows: self.shadows,
            shadow_color: Vec3::from(self.shadow_color),
            depth_map: self.depth_map()?,
            size: self.size()?,
            shadow_rays: self.shadow_rays,
        })
    }

    /// The depth map `use_depth_map_shadows` asks for (not where ray-traced shadows win).
    fn depth_map(&self) -> Result<Option<DepthMap>, String> {
        if !self.shadows && (self.use_depth_map_shadows || self.use_ray_trace_shadows) {
            return Err("shadows = false turns off the shadows use_*_shadows asks for".into());
        }
        if !(1..=MAX_DEPTH_MAP).contains(&self.dmap_resolution) {
            return Err(format!(
                "dmap_resolution {} must be in 1..={MAX_DEPTH_MAP}",
                self.dmap_resolution
            ));
        }
        if self.dmap_filter_size > MAX_FILTER {
            return Err(format!(
                "dmap_filter_size {} must be at most {MAX_FILTER}",
                self.dmap_filter_size
            ));
        }
        if !(self.dmap_bias.is_finite() && (0.0..1.0).contains(&self.dmap_bias)) {
            return Err(format!("dmap_bias {} must be in [0, 1)", self.dmap_bias));
        }
        if !(self.shadow_rays >= 1 && self.shadow_rays <= MAX_SHADOW_RAYS) {
            return Err(format!(
                "shadow_rays {} must be in 1..={MAX_SHADOW_RAYS}",
                self.shadow_rays
            ));
        }
        let depth_maps = self.use_depth_map_shadows
            && !self.use_ray_trace_shadows
            && self.kind != LightKind::Ambient;
        Ok(depth_maps.then_some(DepthMap {
            resolution: self.dmap_resolution,
            filter_size: self.dmap_filter_size,
            bias: self.dmap_bias,
            filter: self.shadow_filter,
            sampling: self.shadow_sampling,
        }))
    }

    /// The source's size: `light_radius` for point and spot lights, `light_angle` (radians)
    /// for directional ones.
    fn size(&self) -> Result<f32, String> {
        if !(self.light_radius.is_finite() && self.light_radius >= 0.0) {
            return Err(format!(
                "light_radius {} must be finite and not negative",
                self.light_radius
            ));
        }
        if !(self.light_angle.is_finite() && (0.0..180.0).contains(&self.light_angle)) {
            return Err(format!(
                "light_angle {} must be in [0, 180) degrees",
                self.light_angle
            ));
        }
        match self.kind {
            LightKind::Directional if self.light_radius > 0.0 => {
                Err("a directional light's size is light_angle, not light_radius".into())
            }
            LightKind::Point | LightKind::Spot if self.light_angle > 0.0 => {
                Err("a point or spot light's size is light_radius, not light_angle".into())
            }
            LightKind::Directional => Ok(self.light_angle.to_radians()),
            _ => Ok(self.light_radius),
        }
    }
}
