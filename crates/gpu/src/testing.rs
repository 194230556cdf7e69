//! What GPU tests share: the device, or a loud skip where there is none (a failure with `CI` set).

use crate::device::Gpu;

/// The test device; `None` (after printing `NO GPU ADAPTER: skipped <test>`) where no adapter
/// exists. With the `CI` environment variable set, a missing adapter panics: CI installs lavapipe,
/// so a missing adapter there is a broken setup, not a reason to skip.
pub fn device(test: &str) -> Option<Gpu> {
    match Gpu::new() {
        Ok(gpu) => {
            eprintln!("{test}: {}", gpu.describe());
            Some(gpu)
        }
        Err(e) if std::env::var_os("CI").is_some() => panic!("{test}: CI is set but {e}"),
        Err(e) => {
            {
                // straight to the terminal: the test harness captures eprintln!, and a skip must show
                use std::io::Write as _;
                let _ = writeln!(std::io::stderr(), "NO GPU ADAPTER: skipped {test} ({e})");
            }
            None
        }
    }
}

/// What the agreement kernel (shaders/test/eval_shading.wgsl) composes samples with: a
/// container's record and its three ramps, each one linear segment, as Rust values (what
/// `nimbus_scene::sample::compose` is called with) and as the WGSL constants `KP` and `KR`.
pub struct Composition {
    /// The record (the kernel sets its biases per point).
    pub params: nimbus_scene::params::ContainerParams,
    /// The colour ramp.
    pub color: nimbus_scene::ramp::Ramp<glam::Vec3>,
    /// The incandescence ramp.
    pub incandescence: nimbus_scene::ramp::Ramp<glam::Vec3>,
    /// The opacity ramp.
    pub opacity: nimbus_scene::ramp::Ramp<f32>,
}

impl Default for Composition {
    fn default() -> Self {
        use glam::Vec3;
        use nimbus_scene::ramp::Ramp;
        let mut params: nimbus_scene::params::ContainerParams = bytemuck::Zeroable::zeroed();
        params.sigma_per_alpha = Vec3::new(30.0, 12.0, 3.0);
        Self {
            params,
            color: Ramp::linear(&[
                (0.2, Vec3::new(0.1, 0.2, 0.3)),
                (0.8, Vec3::new(0.9, 0.5, 0.1)),
            ]),
            incandescence: Ramp::linear(&[(0.0, Vec3::ZERO), (1.0, Vec3::new(2.0, 1.0, 0.5))]),
            opacity: Ramp::linear(&[(0.1, 0.0), (0.9, 1.0)]),
        }
    }
}

impl Composition {
    /// `const KP: ContainerParams = …;` and `const KR: Ramps = …;`.
    pub fn wgsl(&self) -> String {
        use crate::shaders::RampForm;
        use nimbus_scene::record::literal;
        let rgb = |r: &nimbus_scene::ramp::Ramp<glam::Vec3>| {
            r.segment()
                .map(|(p0, v0, p1, v1)| (p0, v0.extend(1.0), p1, v1.extend(1.0)))
        };
        let grey = |v: f32| glam::Vec4::new(v, 0.0, 0.0, 1.0);
        let opacity = self
            .opacity
            .segment()
            .map(|(p0, v0, p1, v1)| (p0, grey(v0), p1, grey(v1)));
        format!(
            "const KP: ContainerParams = {};\nconst KR: Ramps = Ramps({}, {}, {});\n",
            literal(&self.params),
            literal(&RampForm::new(rgb(&self.color))),
            literal(&RampForm::new(rgb(&self.incandescence))),
            literal(&RampForm::new(opacity)),
        )
    }

    /// The agreement kernel's whole source.
    pub fn kernel(&self) -> String {
        use crate::shaders;
        [
            shaders::prelude().as_str(),
            shaders::SHADING,
            shaders::SAMPLE,
            &self.wgsl(),
            shaders::EVAL_SHADING,
        ]
        .concat()
    }
}

/// Every record that crosses to WGSL.
pub fn mirrored_records() -> Vec<crate::shaders::MirroredRecord> {
    use nimbus_scene::params::{ContainerParams, FrameParams, LightParams};
    use std::mem::size_of;
    let zeroed = <ContainerParams as bytemuck::Zeroable>::zeroed;
    let prelude = crate::shaders::prelude();
    let mut all = vec![
        crate::shaders::mirrored(
            &zeroed(),
            prelude.clone(),
            Some(size_of::<ContainerParams>()),
        ),
        crate::shaders::mirrored(
            &<LightParams as bytemuck::Zeroable>::zeroed(),
            prelude.clone(),
            Some(size_of::<LightParams>()),
        ),
        crate::shaders::mirrored(
            &<FrameParams as bytemuck::Zeroable>::zeroed(),
            prelude.clone(),
            Some(size_of::<FrameParams>()),
        ),
        crate::shaders::mirrored(
            &nimbus_scene::texture::TextureParams::default(),
            prelude.clone(),
            None,
        ),
        crate::shaders::mirrored(&crate::shaders::RampForm::default(), prelude, None),
    ];
    all.extend(crate::light_cache::mirrored_records());
    all.extend(crate::shadow::mirrored_records());
    all.push(crate::upsample::mirrored_record());
    all
}
