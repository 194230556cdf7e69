//! CPU-only: every shader parses and validates with naga, and every record that crosses to WGSL
//! (its struct generated from its description, nimbus_scene::record) has the layout its
//! description packs, in WGSL and, where it is uploaded as its own bytes, in Rust. A WGSL error or
//! a layout drift fails here without an adapter.

use wgpu::naga;

fn module(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    module
}

#[test]
fn every_shader_validates() {
    for (name, source) in nimbus_gpu::all_shaders() {
        module(name, &source);
    }
}

/// Every record that crosses to WGSL: naga reads its generated struct with the offsets and size
/// its description packs to, and a record uploaded as its own Rust bytes has them in Rust too.
#[test]
fn mirrored_records_match_their_rust_layout() {
    let all = nimbus_gpu::testing::mirrored_records();
    assert!(all.len() >= 10, "{}", all.len());
    for r in all {
        let module = naga::front::wgsl::parse_str(&r.shader)
            .unwrap_or_else(|e| panic!("{}: {}", r.name, e.emit_to_string(&r.shader)));
        let ty = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(r.name))
            .unwrap_or_else(|| panic!("WGSL has no struct {}", r.name))
            .1;
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{}: not a struct", r.name)
        };
        let wgsl: Vec<_> = members
            .iter()
            .map(|m| (m.name.as_deref().unwrap_or("?"), m.offset as usize))
            .collect();
        assert_eq!(
            (wgsl, *span as usize),
            r.offsets,
            "{}: the description and WGSL differ",
            r.name
        );
        if let Some(rust) = r.rust {
            assert_eq!(rust, r.offsets, "{}: Rust and WGSL differ", r.name);
        }
    }
}

/// The march and map-build shaders are generated per scene: validate them for a scene that
/// exercises every branch the generator emits (two containers, each light type, shadows, the
/// built-in light, smooth interpolation, constant, gradient and grid inputs).
#[test]
fn specialised_shaders_validate() {
    use nimbus_scene::scene::{NoFiles, SceneFile};
    const SCENE: &str = r#"
[[container]]
generator = { kind = "s1_smoke", resolution = 12 }
[container.shading]
self_shadowing = true
render_interpolator = "smooth"
color_input = "y_gradient"
color = [{ position = 0.0, value = [0.2, 0.4, 1.0] }, { position = 0.5, value = [1.0, 1.0, 0.8], interp = "smooth" }, { position = 1.0, value = [1.0, 1.0, 1.0] }]
dropoff_shape = "sphere"
[[container]]
generator = { kind = "fire_ball", resolution = 10 }
translate = [0.5, 0.0, 0.0]
[container.shading]
real_lights = false
self_shadowing = true
incandescence_input = "temperature"
opacity_input = "speed"
dropoff_shape = "use_falloff_grid"
[[light]]
type = "directional"
direction = [0.0, -1.0, 0.0]
[[light]]
type = "point"
position = [0.2, 0.1, 0.0]
[[light]]
type = "spot"
position = [2.0, 2.0, 2.0]
target = [0.0, 0.0, 0.0]
[[light]]
type = "ambient"
intensity = 0.2
"#;
    let path = std::path::Path::new("specialised.toml");
    let scene = SceneFile::parse(SCENE, path)
        .unwrap()
        .resolve(path, &NoFiles)
        .unwrap();
    for (name, source) in nimbus_gpu::march::sources(&scene) {
        module(&name, &source);
    }
    // and with a mesh: the march traces surfaces
    let mut with_mesh = scene;
    with_mesh.meshes.push(
        nimbus_scene::mesh::Mesh::new(
            "tri".into(),
            vec![glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y],
            None,
            vec![[0, 1, 2]],
            Default::default(),
        )
        .unwrap(),
    );
    for (name, source) in nimbus_gpu::march::sources(&with_mesh) {
        module(&name, &source);
    }
}
