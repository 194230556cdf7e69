// The resolved parameter records, mirroring nimbus_scene::params (ContainerParams, LightParams,
// FrameParams) field for field; crates/gpu/tests/layout.rs holds the layouts together.
// No entry points.

struct ContainerParams {
    texture_from_world: mat4x4<f32>,
    local_per_texture: vec3<f32>,
    step_local: f32,
    sigma_per_alpha: vec3<f32>,
    shadow_scale: f32,
    resolution: vec3<u32>,
    flags: u32,
    inputs: vec4<u32>,
    biases: vec4<f32>,
    scales: vec4<f32>,
    velocity_scale: vec3<f32>,
    ramp_row: u32,
    builtin_light_dir: vec3<f32>,
    shadow_step_local: f32,
    builtin_light: vec3<f32>,
    _pad1: f32,
    ambient: vec3<f32>,
    _pad2: f32,
}

struct LightParams {
    color: vec3<f32>,
    kind: u32,
    position: vec3<f32>,
    decay: u32,
    direction: vec3<f32>,
    shadows: u32,
    cone_angle: f32,
    penumbra_angle: f32,
    dropoff: f32,
    _pad0: f32,
}

struct FrameParams {
    world_from_clip: mat4x4<f32>,
    resolution_frame_sample: vec4<u32>,
    background: vec3<f32>,
    sample: u32,
}
