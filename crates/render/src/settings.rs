//! The effective settings of a render as TOML: what `--verbose` prints and what an EXR header
//! keeps, so an image says how it was made.

use crate::RenderOptions;
use nimbus_reference::ShadowRays;
use nimbus_scene::scene::Scene;

/// The effective settings, as TOML: printed by --verbose and stored in EXR headers.
pub fn settings_toml(scene: &Scene, options: &RenderOptions, renderer: crate::Renderer) -> String {
    let reference_options = &options.reference;
    use toml::{Table, Value};
    let floats = |v: &[f64]| Value::Array(v.iter().map(|&x| Value::Float(x)).collect());
    let r = &scene.render;
    let mut render = Table::new();
    render.insert("renderer".into(), Value::String(renderer.name().into()));
    render.insert("fluid_scale".into(), f64::from(options.fluid_scale).into());
    if options.fluid_scale < 1.0 && !scene.meshes.is_empty() {
        let way = match options.upsampling {
            nimbus_gpu::frame::Upsampling::DepthAware => "depth-aware",
            nimbus_gpu::frame::Upsampling::Bilinear => "bilinear",
        };
        render.insert("upsampling".into(), Value::String(way.into()));
    }
    render.insert(
        "resolution".into(),
        Value::Array(vec![i64::from(r.width).into(), i64::from(r.height).into()]),
    );
    render.insert("spp".into(), i64::from(r.spp).into());
    render.insert("seed".into(), i64::from(r.seed).into());
    render.insert("frame".into(), i64::from(r.frame).into());
    render.insert("jitter".into(), r.jitter.into());
    render.insert("background".into(), floats(&r.background.map(f64::from)));
    let mut reference = Table::new();
    reference.insert(
        "step_scale".into(),
        f64::from(reference_options.step_scale).into(),
    );
    let shadow_rays = match reference_options.shadow_rays {
        ShadowRays::All => Value::String("all".into()),
        ShadowRays::PerRay(n) => i64::from(n).into(),
    };
    reference.insert("shadow_rays".into(), shadow_rays);
    reference.insert(
        "filter".into(),
        Value::String(format!("{:?}", reference_options.filter).to_lowercase()),
    );
    let c = &scene.camera;
    let mut camera = Table::new();
    camera.insert("focal_length".into(), c.focal_length.into());
    camera.insert(
        "horizontal_film_aperture".into(),
        c.horizontal_film_aperture.into(),
    );
    camera.insert(
        "vertical_film_aperture".into(),
        c.vertical_film_aperture.into(),
    );
    camera.insert(
        "film_fit".into(),
        Value::String(format!("{:?}", c.film_fit).to_lowercase()),
    );
    camera.insert("near_clip".into(), c.near_clip.into());
    camera.insert("far_clip".into(), c.far_clip.into());
    camera.insert("orthographic".into(), c.orthographic.into());
    camera.insert("eye".into(), floats(&c.position().to_array()));
    let forward = c.world_from_view.transform_vector3(glam::DVec3::NEG_Z);
    camera.insert("forward".into(), floats(&forward.to_array()));
    let containers = scene
        .containers
        .iter()
        .map(|k| {
            let mut t = Table::new();
            t.insert("name".into(), Value::String(k.name.clone()));
            t.insert(
                "resolution".into(),
                Value::Array(
                    k.resolution
                        .to_array()
                        .map(|v| i64::from(v).into())
                        .to_vec(),
                ),
            );
            t.insert("dimensions".into(), floats(&k.dimensions.to_array()));
            t.insert("step_local".into(), k.step_local().into());
            Value::Table(t)
        })
        .collect();
    let mut top = Table::new();
    top.insert("render".into(), Value::Table(render));
    top.insert("reference".into(), Value::Table(reference));
    top.insert("camera".into(), Value::Table(camera));
    top.insert("container".into(), Value::Array(containers));
    top.insert(
        "lights".into(),
        i64::try_from(scene.lights.len()).unwrap_or(i64::MAX).into(),
    );
    toml::to_string(&top).unwrap_or_default()
}
