//! The fluidShape builder: every attribute set on a fluid, read into its shading, grids and texture.

use super::*;

/// Grid values written in the file.
pub(super) struct GridValues {
    pub(super) channel: Channel,
    pub(super) values: Vec<f64>,
    pub(super) report_index: usize,
}

pub(super) struct FluidBuilder {
    pub(super) base: FluidShading,
    pub(super) resolution: [u32; 3],
    pub(super) dimensions: [f64; 3],
    pub(super) is_2d: bool,
    pub(super) visible: bool,
    pub(super) dynamic_offset: [f64; 3],
    pub(super) transparency: [f64; 3],
    pub(super) directional_light: [f64; 3],
    pub(super) light_color: [f64; 3],
    pub(super) ambient_color: [f64; 3],
    pub(super) velocity_scale: [f64; 3],
    /// densityMethod etc. (0–3) for density, temperature, fuel, velocity.
    pub(super) methods: [i64; 4],
    pub(super) gradients: [Gradient; 4],
    pub(super) color: RampBuilder,
    pub(super) incandescence: RampBuilder,
    pub(super) opacity: RampBuilder,
    pub(super) grids: Vec<GridValues>,
    pub(super) texture: MayaTexture,
}

impl Default for FluidBuilder {
    fn default() -> Self {
        let base = FluidShading::default();
        let wide = |v: [f32; 3]| v.map(f64::from);
        Self {
            resolution: [10; 3],
            dimensions: [3.0; 3],
            is_2d: false,
            visible: true,
            dynamic_offset: [0.0; 3],
            transparency: wide(base.transparency),
            directional_light: wide(base.directional_light),
            light_color: wide(base.light_color),
            ambient_color: wide(base.ambient_color),
            velocity_scale: wide(base.velocity_scale),
            methods: [2, 0, 0, 2],
            gradients: [Gradient::Constant; 4],
            color: RampBuilder::default(),
            incandescence: RampBuilder::default(),
            opacity: RampBuilder::default(),
            grids: Vec::new(),
            texture: MayaTexture::default(),
            base,
        }
    }
}

pub(super) fn f32_of(v: f64) -> f32 {
    v as f32
}

impl FluidBuilder {
    pub(super) fn apply(
        &mut self,
        path: &[Segment<'_>],
        set: &SetAttr,
        report_index: usize,
    ) -> Applied {
        let Some(first) = path.first() else {
            return Err("empty attribute".into());
        };
        if let Some(kind) = RampKind::of(first.name) {
            let ramp = match kind {
                RampKind::Color => &mut self.color,
                RampKind::Incandescence => &mut self.incandescence,
                RampKind::Opacity => &mut self.opacity,
            };
            return ramp.apply(kind, first.index, path.get(1..).unwrap_or_default(), set);
        }
        if let Some(reason) = fluid_ignored(first.name) {
            return ignored(reason);
        }
        let Ok(name) = simple(path) else {
            return ignored(UNKNOWN);
        };
        if let Some((k, component)) = vec3_name(name, &FLUID_VEC3) {
            return self.vec3(k, component, set);
        }
        if let Some((k, component)) = vec3_name(name, &TEXTURE_VEC3) {
            let target = match k {
                0 => &mut self.texture.texture_scale,
                1 => &mut self.texture.texture_origin,
                2 => &mut self.texture.texture_rotate,
                _ => &mut self.texture.implode_center,
            };
            attr::set_vec3(target, component, set)?;
            return Ok(Outcome::Read(TEXTURE.into()));
        }
        if let Some(channel) = grid_channel(name) {
            let values = attr::numbers(set)?;
            self.grids.retain(|g| g.channel != channel);
            self.grids.push(GridValues {
                channel,
                values,
                report_index,
            });
            return Ok(Outcome::Read(
                "grid values (checked against the resolution)".into(),
            ));
        }
        if let Some(result) = self.texture_attr(name, set) {
            result?;
            if matches!(name, "tty" | "textureType")
                && nimbus_scene::texture::TextureType::from_maya(self.texture.texture_type)
                    .is_none()
            {
                return ignored(&format!(
                    "textureType {} (Mandelbrot or newer) is not one nimbus renders: the fluid renders untextured",
                    self.texture.texture_type
                ));
            }
            return Ok(Outcome::Read(TEXTURE.into()));
        }
        let s = &mut self.base;
        let scalar = |set: &SetAttr| attr::scalar(set).map(f32_of);
        match name {
            "dsc" | "densityScale" => s.density_scale = scalar(set)?,
            "tmsc" | "temperatureScale" => s.temperature_scale = scalar(set)?,
            "fesc" | "fuelScale" => s.fuel_scale = scalar(set)?,
            "pressureScale" => s.pressure_scale = scalar(set)?,
            "cib" | "colorInputBias" => s.color_input_bias = scalar(set)?,
            "iib" | "incandescenceInputBias" => s.incandescence_input_bias = scalar(set)?,
            "oib" | "opacityInputBias" => s.opacity_input_bias = scalar(set)?,
            "edr" | "edgeDropoff" => s.edge_dropoff = scalar(set)?,
            "qua" | "quality" => s.quality = scalar(set)?,
            "shp" | "shadowOpacity" => s.shadow_opacity = scalar(set)?,
            "shadowDiffusion" => s.shadow_diffusion = scalar(set)?,
            "lbrt" | "lightBrightness" => s.light_brightness = scalar(set)?,
            "abrt" | "ambientBrightness" => s.ambient_brightness = scalar(set)?,
            "ss" | "selfShadowing" => s.self_shadowing = attr::boolean(set)?,
            "rl" | "realLights" => s.real_lights = attr::boolean(set)?,
            "csh" | "castsShadows" => s.casts_shadows = attr::boolean(set)?,
            "rcsh" | "receiveShadows" => s.receive_shadows = attr::boolean(set)?,
            "is2" | "is2d" => self.is_2d = attr::boolean(set)?,
            "v" | "visibility" => self.visible = attr::boolean(set)?,
            "coi" | "colorInput" => {
                s.color_input = enum_value(set, "colorInput", "0–10", Input::from_maya)?;
            }
            "ili" | "incandescenceInput" => {
                s.incandescence_input =
                    enum_value(set, "incandescenceInput", "0–10", Input::from_maya)?;
            }
            "opi" | "opacityInput" => {
                s.opacity_input = enum_value(set, "opacityInput", "0–10", Input::from_maya)?;
            }
            "dos" | "dropoffShape" => {
                s.dropoff_shape = enum_value(set, "dropoffShape", "0–11", Dropoff::from_maya)?;
            }
            "rin" | "renderInterpolator" => {
                let i = attr::integer(set)?;
                if i < 0 {
                    return Err(format!(
                        "{i} is not a renderInterpolator (0 linear, ≥ 1 smooth)"
                    ));
                }
                s.render_interpolator = if i == 0 {
                    Interpolation::Linear
                } else {
                    Interpolation::Smooth
                };
                if i > 0 {
                    return Ok(Outcome::Read(format!(
                        "{i} read as smooth (presets store 3 for smooth; every value ≥ 1 is \
                         read as smooth) [unsure of Maya's index table]"
                    )));
                }
            }
            "dmt" | "densityMethod" => self.method(0, set)?,
            "tmet" | "temperatureMethod" => self.method(1, set)?,
            "fmet" | "fuelMethod" => self.method(2, set)?,
            "vmt" | "velocityMethod" => self.method(3, set)?,
            "dgr" | "densityGradient" => self.gradient(0, set)?,
            "tgr" | "temperatureGradient" => self.gradient(1, set)?,
            "fgr" | "fuelGradient" => self.gradient(2, set)?,
            "vgr" | "velocityGradient" => {
                self.gradient(3, set)?;
                return ignored("velocity gradients are not built (speed input sees zero)");
            }
            "cmt" | "colorMethod" => {
                return match attr::integer(set)? {
                    0 => read(),
                    1 | 2 => ignored("colour grids are not supported: the color ramp is used"),
                    i => Err(format!("{i} is not a colorMethod (0–2)")),
                };
            }
            "fmt" | "falloffMethod" => {
                return ignored("the falloff grid is not read (use_falloff_grid sees 1)");
            }
            _ => return ignored(UNKNOWN),
        }
        read()
    }

    pub(super) fn vec3(&mut self, k: usize, component: Option<usize>, set: &SetAttr) -> Applied {
        match k {
            5 => {
                let mut v = self.resolution.map(f64::from);
                attr::set_vec3(&mut v, component, set)?;
                if v.iter()
                    .any(|r| r.fract() != 0.0 || *r < 1.0 || *r > f64::from(u32::MAX))
                {
                    return Err(format!("resolution {v:?} must be whole numbers ≥ 1"));
                }
                self.resolution = v.map(|r| r as u32);
            }
            6 => {
                let mut v = self.dimensions;
                attr::set_vec3(&mut v, component, set)?;
                if v.iter().any(|d| *d <= 0.0) {
                    return Err(format!("dimensions {v:?} must be > 0"));
                }
                self.dimensions = v;
            }
            _ => {
                let target = match k {
                    0 => &mut self.transparency,
                    1 => &mut self.directional_light,
                    2 => &mut self.light_color,
                    3 => &mut self.ambient_color,
                    4 => &mut self.velocity_scale,
                    _ => &mut self.dynamic_offset,
                };
                attr::set_vec3(target, component, set)?;
            }
        }
        read()
    }

    pub(super) fn method(&mut self, channel: usize, set: &SetAttr) -> Result<(), String> {
        let i = attr::integer(set)?;
        if !(0..=3).contains(&i) {
            return Err(format!(
                "{i} is not a contents method (0 off, 1 static, 2 dynamic, 3 gradient)"
            ));
        }
        if let Some(m) = self.methods.get_mut(channel) {
            *m = i;
        }
        Ok(())
    }

    pub(super) fn gradient(&mut self, channel: usize, set: &SetAttr) -> Result<(), String> {
        let g = enum_value(set, "contents gradient", "0–7", Gradient::from_maya)?;
        if let Some(slot) = self.gradients.get_mut(channel) {
            *slot = g;
        }
        Ok(())
    }

    pub(super) fn texture_attr(&mut self, name: &str, set: &SetAttr) -> Option<Result<(), String>> {
        let t = &mut self.texture;
        let f = |target: &mut f64| attr::scalar(set).map(|v| *target = v);
        let b = |target: &mut bool| attr::boolean(set).map(|v| *target = v);
        let i = |target: &mut i64| attr::integer(set).map(|v| *target = v);
        Some(match name {
            "tty" | "textureType" => i(&mut t.texture_type),
            "ctx" | "colorTexture" => b(&mut t.color_texture),
            "ctxg" | "colorTexGain" => f(&mut t.color_tex_gain),
            "itx" | "incandTexture" => b(&mut t.incand_texture),
            "itxg" | "incandTexGain" => f(&mut t.incand_tex_gain),
            "otx" | "opacityTexture" => b(&mut t.opacity_texture),
            "otxg" | "opacityTexGain" => f(&mut t.opacity_tex_gain),
            "ivt" | "invertTexture" => b(&mut t.invert_texture),
            "a" | "amplitude" => f(&mut t.amplitude),
            "ra" | "ratio" => f(&mut t.ratio),
            "th" | "threshold" => f(&mut t.threshold),
            "fq" | "frequency" => f(&mut t.frequency),
            "fr" | "frequencyRatio" => f(&mut t.frequency_ratio),
            "dm" | "depthMax" => i(&mut t.depth_max),
            "in" | "inflection" => b(&mut t.inflection),
            "tti" | "textureTime" => f(&mut t.texture_time),
            "zfc" | "zoomFactor" => f(&mut t.zoom_factor),
            "imp" | "implode" => f(&mut t.implode),
            "bd" | "billowDensity" => f(&mut t.billow_density),
            "sp" | "spottyness" => f(&mut t.spottyness),
            "sr" | "sizeRand" => f(&mut t.size_rand),
            "rnd" | "randomness" => f(&mut t.randomness),
            "falo" | "falloff" => i(&mut t.falloff),
            "nw" | "numWaves" => i(&mut t.num_waves),
            "cmet" | "coordinateMethod" => i(&mut t.coordinate_method),
            "csd" | "coordinateSpeed" => f(&mut t.coordinate_speed),
            _ => return None,
        })
    }

    pub(super) fn texture_on(&self) -> bool {
        let t = &self.texture;
        t.color_texture || t.incand_texture || t.opacity_texture
    }

    pub(super) fn shading(&self) -> FluidShading {
        let narrow = |v: [f64; 3]| v.map(f32_of);
        let mut s = self.base.clone();
        s.transparency = narrow(self.transparency);
        s.directional_light = narrow(self.directional_light);
        s.light_color = narrow(self.light_color);
        s.ambient_color = narrow(self.ambient_color);
        s.velocity_scale = narrow(self.velocity_scale);
        if self.color.is_set() {
            s.color = self.color.color();
        }
        if self.incandescence.is_set() {
            s.incandescence = self.incandescence.color();
        }
        if self.opacity.is_set() {
            s.opacity = self.opacity.scalar();
        }
        if self.texture_on() {
            s.texture = self.texture.texture().unwrap_or_default();
            if self.texture.texture().is_none() {
                s.texture.color_texture = false;
                s.texture.incand_texture = false;
                s.texture.opacity_texture = false;
            }
        }
        s
    }

    /// The contents, the methods, and notes for the report.
    pub(super) fn contents(
        &self,
        cache: Option<CacheRef>,
        name: &str,
    ) -> (Contents, ContentMethods, ContentNotes) {
        let method = |k: usize| {
            let gradient = self.gradients.get(k).copied().unwrap_or(Gradient::Constant);
            Method::from_maya(self.methods.get(k).copied().unwrap_or(0), gradient)
                .unwrap_or(Method::Off)
        };
        let methods = ContentMethods {
            density: method(0),
            temperature: method(1),
            fuel: method(2),
            velocity: method(3),
        };
        let mut notes = ContentNotes::default();
        let [nx, ny, nz] = self.resolution;
        let resolution = UVec3::new(nx, ny, nz);
        let voxels = u64::from(nx)
            .saturating_mul(u64::from(ny))
            .saturating_mul(u64::from(nz));
        // the file's grid values, checked
        let mut grids = Grids::default();
        for g in &self.grids {
            match grid_from_values(g, resolution, voxels) {
                Ok(GridOut::Scalar(grid)) => {
                    let slot = match g.channel {
                        Channel::Density => &mut grids.density,
                        Channel::Temperature => &mut grids.temperature,
                        Channel::Fuel => &mut grids.fuel,
                        Channel::Pressure => &mut grids.pressure,
                        Channel::Velocity => continue,
                    };
                    *slot = Some(grid);
                }
                Ok(GridOut::Vector(grid)) => grids.velocity = Some(grid),
                Err(e) => notes.grid_errors.push((g.report_index, e)),
            }
        }
        if let Some(cache) = cache {
            return (Contents::Cache(cache), methods, notes);
        }
        let mut gradients = Vec::new();
        let mut missing = Vec::new();
        for (channel, m) in [
            (Channel::Density, methods.density),
            (Channel::Temperature, methods.temperature),
            (Channel::Fuel, methods.fuel),
            (Channel::Velocity, methods.velocity),
        ] {
            let present = match channel {
                Channel::Density => grids.density.is_some(),
                Channel::Temperature => grids.temperature.is_some(),
                Channel::Fuel => grids.fuel.is_some(),
                _ => grids.velocity.is_some(),
            };
            match m {
                Method::Off => {
                    if present {
                        notes.missing.push(format!(
                            "{} values present but its method is off: dropped",
                            channel.maya_name()
                        ));
                        match channel {
                            Channel::Density => grids.density = None,
                            Channel::Temperature => grids.temperature = None,
                            Channel::Fuel => grids.fuel = None,
                            _ => grids.velocity = None,
                        }
                    }
                }
                Method::StaticGrid | Method::DynamicGrid if !present => missing.push((channel, m)),
                Method::StaticGrid | Method::DynamicGrid => {}
                Method::Gradient(g) => {
                    if channel == Channel::Velocity {
                        notes.missing.push("velocity gradient not built".into());
                    } else if voxels > crate::maya_ascii::MAX_GRID_VOXELS {
                        notes.missing.push(format!(
                            "{} gradient not built: {voxels} voxels is over the limit of {}",
                            channel.maya_name(),
                            crate::maya_ascii::MAX_GRID_VOXELS
                        ));
                    } else {
                        gradients.push((channel, g));
                    }
                }
            }
        }
        let describe = |list: &[(Channel, Method)]| {
            list.iter()
                .map(|(c, m)| {
                    format!(
                        "{} ({})",
                        c.maya_name(),
                        if *m == Method::StaticGrid {
                            "static grid"
                        } else {
                            "dynamic grid"
                        }
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        let has_values = grids.density.is_some()
            || grids.temperature.is_some()
            || grids.fuel.is_some()
            || grids.velocity.is_some()
            || grids.pressure.is_some();
        let shaded_missing: Vec<(Channel, Method)> = missing
            .iter()
            .copied()
            .filter(|(c, _)| *c != Channel::Velocity)
            .collect();
        if !has_values && gradients.is_empty() && !shaded_missing.is_empty() {
            let reason = format!(
                "no grids to render: {} {} neither a cache nor values in the file (Maya \
                 simulates {name}; cache it to render it)",
                describe(&missing),
                if missing.len() == 1 { "has" } else { "have" }
            );
            return (Contents::Empty { reason }, methods, notes);
        }
        for (c, m) in &missing {
            notes.missing.push(format!(
                "{} has no values ({}): zero",
                c.maya_name(),
                if *m == Method::StaticGrid {
                    "static grid"
                } else {
                    "dynamic grid, no cache"
                }
            ));
        }
        (Contents::Static { grids, gradients }, methods, notes)
    }
}
