//! CPU-only: every shader parses and validates with naga, and every WGSL mirror of a Rust
//! `#[repr(C)]` record agrees with it in size and in each field's name and offset. A WGSL error or
//! a layout drift fails here without an adapter.

use nimbus_gpu::shaders;
use nimbus_scene::params::{ContainerParams, FrameParams, LightParams};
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
    for (name, source) in shaders::all() {
        module(name, &source);
    }
}

#[test]
fn mirrored_records_match_their_rust_layout() {
    let all = shaders::all();
    let m = module(all[0].0, &all[0].1);
    assert_layout::<ContainerParams>(
        &m,
        "ContainerParams",
        &fields!(ContainerParams {
            texture_from_world,
            local_per_texture,
            step_local,
            sigma_per_alpha,
            shadow_scale,
            resolution,
            flags,
            inputs,
            biases,
            scales,
            velocity_scale,
            ramp_row,
            builtin_light_dir,
            _pad0,
            builtin_light,
            _pad1,
            ambient,
            _pad2
        }),
    );
    assert_layout::<LightParams>(
        &m,
        "LightParams",
        &fields!(LightParams {
            color,
            kind,
            position,
            decay,
            direction,
            shadows,
            cone_angle,
            penumbra_angle,
            dropoff,
            _pad0
        }),
    );
    assert_layout::<FrameParams>(
        &m,
        "FrameParams",
        &fields!(FrameParams {
            world_from_clip,
            resolution_frame_sample,
            background,
            accumulate
        }),
    );
}
