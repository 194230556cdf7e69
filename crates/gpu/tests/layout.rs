//! CPU-only: every shader parses and validates with naga, and every WGSL mirror of a Rust
//! `#[repr(C)]` record agrees with it in size and in each field's name and offset. A WGSL error or
//! a layout drift fails here without an adapter.

use nimbus_scene::params::{ContainerParams, FrameParams, LightParams};
use nimbus_scene::record::{self, Record};
use nimbus_scene::texture::TextureParams;
use std::mem::{offset_of, size_of};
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

fn assert_layout<T>(module: &naga::Module, name: &str, rust: &[(&str, usize)]) {
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("WGSL has no struct {name}"))
        .1;
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name}: not a struct")
    };
    let wgsl: Vec<_> = members
        .iter()
        .map(|m| (m.name.as_deref().unwrap_or("?"), m.offset as usize))
        .collect();
    assert_eq!(
        (wgsl.as_slice(), *span as usize),
        (rust, size_of::<T>()),
        "{name}: Rust and WGSL differ"
    );
}

/// `fields!(T { a, b })` → `[("a", offset_of!(T, a)), ("b", offset_of!(T, b))]`.
macro_rules! fields {
    ($t:ty { $($f:ident),* $(,)? }) => { [$((stringify!($f), offset_of!($t, $f))),*] };
}

#[test]
fn every_shader_validates() {
    for (name, source) in nimbus_gpu::all_shaders() {
        module(name, &source);
    }
}

/// A record's WGSL struct, generated from its description, has the offsets and size the
/// description packs to.
fn assert_record<R: Record>(module: &naga::Module, r: &R) {
    let (at, size) = record::offsets(r);
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(R::NAME))
        .unwrap_or_else(|| panic!("WGSL has no struct {}", R::NAME))
        .1;
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{}: not a struct", R::NAME)
    };
    let wgsl: Vec<_> = members
        .iter()
        .map(|m| (m.name.as_deref().unwrap_or("?"), m.offset as usize))
        .collect();
    assert_eq!(
        (wgsl.as_slice(), *span as usize),
        (at.as_slice(), size),
        "{}: the description and WGSL differ",
        R::NAME
    );
}

/// A `#[repr(C)]` record uploaded as its own bytes: its Rust layout is its WGSL layout.
fn assert_pod_record<R: Record + bytemuck::Pod>(module: &naga::Module) {
    let r: R = bytemuck::Zeroable::zeroed();
    assert_record(module, &r);
    let (at, size) = record::offsets(&r);
    assert_eq!(
        (R::rust_offsets(), size_of::<R>()),
        (at, size),
        "{}: Rust and WGSL differ",
        R::NAME
    );
}

#[test]
fn mirrored_records_match_their_rust_layout() {
    let all = nimbus_gpu::all_shaders();
    let m = module(all[0].0, &all[0].1);
    assert_pod_record::<ContainerParams>(&m);
    assert_pod_record::<LightParams>(&m);
    assert_pod_record::<FrameParams>(&m);
    assert_record(&m, &TextureParams::default());
    assert_record(&m, &nimbus_gpu::shaders::RampForm::default());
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
        let m = module(&name, &source);
        if name == "light cache" {
            use nimbus_gpu::light_cache::CacheLayer;
            assert_layout::<CacheLayer>(
                &m,
                "CacheLayer",
                &fields!(CacheLayer {
                    world_from_texture,
                    resolution,
                    origin_z,
                    jump,
                    axis,
                    to_light,
                    ring,
                    segment,
                    samples,
                    _pad0,
                    _pad1
                }),
            );
        }
    }
}
