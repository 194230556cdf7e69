//! The resolved parameter records both renderers read (STYLE §2): plain `#[repr(C)]` structs in
//! 16-byte rows, each described once for WGSL by [`record!`](crate::record!) (the GPU's struct
//! text and its buffers' bytes come from that).
//!
//! Every default, unit conversion and derived value is computed here once, so the CPU reference and
//! the GPU never derive a value in two different ways.

use crate::camera::{Camera, RayGenerator};
use crate::fluid::Container;
use crate::grid::Interpolation;
use crate::light::{Light, LightKind};
use crate::shading::{self, Dropoff};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, UVec3, UVec4, Vec3, Vec4};

/// Flag bits of [`ContainerParams::flags`].
pub mod flags {
    /// Tricubic B-spline interpolation instead of trilinear.
    pub const SMOOTH: u32 = 1 << 0;
    /// The container shadows itself.
    pub const SELF_SHADOWING: u32 = 1 << 1;
    /// The container shadows other containers.
    pub const CASTS_SHADOWS: u32 = 1 << 2;
    /// Other containers shadow this one.
    pub const RECEIVES_SHADOWS: u32 = 1 << 3;
    /// Lit by the built-in light instead of the scene's lights (`real_lights` off).
    pub const BUILTIN_LIGHT: u32 = 1 << 4;
}

/// One fluid container, resolved for rendering.
///
/// ```text
///   0  texture_from_world   mat4
///  64  local_per_texture    vec3 (= dimensions)   76 step_local
///  80  sigma_per_alpha      vec3                  92 shadow_scale
///  96  resolution           uvec3                108 flags
/// 112  inputs   (color, incandescence, opacity, dropoff shape)  uvec4
/// 128  biases   (color, incandescence, opacity, edge dropoff)   vec4
/// 144  scales   (density, temperature, fuel, pressure)          vec4
/// 160  velocity_scale       vec3                 172 ramp_row
/// 176  builtin_light_dir    vec3 (to the light)  188 shadow_step_local
/// 192  builtin_light        vec3 (colour·brightness) 204 shadow_diffusion
/// 208  ambient              vec3 (colour·brightness) 220 _pad2
/// 224
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ContainerParams {
    /// Texture space (the unit cube) from world space.
    pub texture_from_world: Mat4,
    /// The container's dimensions: local units per texture unit along each axis.
    pub local_per_texture: Vec3,
    /// Δ in local units.
    pub step_local: f32,
    /// (1 − τ)/τ per channel.
    pub sigma_per_alpha: Vec3,
    /// Extinction scale on shadow rays ([`shading::shadow_scale`] of shadow_opacity).
    pub shadow_scale: f32,
    /// Voxels per axis.
    pub resolution: UVec3,
    /// [`flags`] bits.
    pub flags: u32,
    /// Inputs of the colour, incandescence and opacity ramps, and the dropoff shape (enum indices).
    pub inputs: UVec4,
    /// Input biases of colour, incandescence, opacity; and edge_dropoff.
    pub biases: Vec4,
    /// density_scale, temperature_scale, fuel_scale, pressure_scale.
    pub scales: Vec4,
    /// velocity_scale.
    pub velocity_scale: Vec3,
    /// First row of this container's three ramps in the ramp atlas (colour, incandescence, opacity).
    pub ramp_row: u32,
    /// Unit world direction towards the built-in light.
    pub builtin_light_dir: Vec3,
    /// Shadow rays' Δ in local units (`Container::shadow_step_local`).
    pub shadow_step_local: f32,
    /// Colour · brightness of the built-in light.
    pub builtin_light: Vec3,
    /// Padding.
    /// `shadow_diffusion` in [0, 1]: how far the light cache blurs its shadows.
    pub shadow_diffusion: f32,
    /// Colour · brightness of the built-in ambient light.
    pub ambient: Vec3,
    /// Padding.
    pub _pad2: f32,
}

impl ContainerParams {
    /// Resolves `container`; its ramps go to atlas rows `ramp_row..ramp_row + 3`.
    pub fn new(container: &Container, ramp_row: u32) -> Self {
        let s = &container.shading;
        let mut bits = 0;
        if s.render_interpolator == Interpolation::Smooth {
            bits |= flags::SMOOTH;
        }
        if s.self_shadowing {
            bits |= flags::SELF_SHADOWING;
        }
        if s.casts_shadows {
            bits |= flags::CASTS_SHADOWS;
        }
        if s.receive_shadows {
            bits |= flags::RECEIVES_SHADOWS;
        }
        if !s.real_lights {
            bits |= flags::BUILTIN_LIGHT;
        }
        let dir = Vec3::from(s.directional_light);
        Self {
            texture_from_world: container.world_from_texture().inverse().as_mat4(),
            local_per_texture: container.dimensions.as_vec3(),
            step_local: container.step_local() as f32,
            sigma_per_alpha: shading::sigma_per_alpha(Vec3::from(s.transparency)),
            shadow_scale: shading::shadow_scale(s.shadow_opacity),
            resolution: container.resolution,
            flags: bits,
            inputs: UVec4::new(
                s.color_input as u32,
                s.incandescence_input as u32,
                s.opacity_input as u32,
                s.dropoff_shape as u32,
            ),
            biases: Vec4::new(
                s.color_input_bias,
                s.incandescence_input_bias,
                s.opacity_input_bias,
                s.edge_dropoff,
            ),
            scales: Vec4::new(
                s.density_scale,
                s.temperature_scale,
                s.fuel_scale,
                s.pressure_scale,
            ),
            velocity_scale: Vec3::from(s.velocity_scale),
            ramp_row,
            builtin_light_dir: if dir.length_squared() > 0.0 {
                dir.normalize()
            } else {
                Vec3::Y
            },
            shadow_step_local: container.shadow_step_local() as f32,
            builtin_light: Vec3::from(s.light_color) * s.light_brightness,
            shadow_diffusion: s.shadow_diffusion.clamp(0.0, 1.0),
            ambient: Vec3::from(s.ambient_color) * s.ambient_brightness,
            _pad2: 0.0,
        }
    }

    /// Whether `bit` of [`flags`] is set.
    pub fn has(&self, bit: u32) -> bool {
        self.flags & bit != 0
    }

    /// The dropoff shape.
    pub fn dropoff(&self) -> Dropoff {
        Dropoff::from_maya(i64::from(self.inputs.w)).unwrap_or(Dropoff::Off)
    }

    /// Local units travelled per world unit along world direction `dir` (unit length): path lengths
    /// for extinction are local, so a scale in the transform does not change the look.
    pub fn local_per_world(&self, dir: Vec3) -> f32 {
        (self.local_per_texture * self.texture_from_world.transform_vector3(dir)).length()
    }
}

/// Whether container `caster` shadows container `receiver` from a light (`None`: the receiver's
/// built-in light; otherwise whether that light's `shadows` flag is on): a fluid shadows itself
/// when self_shadowing is on, whatever the light (Maya's self-shadowing needs no shadow flag on
/// the light); other fluids only from a real light whose flag is on, when the caster casts and
/// the receiver receives (docs/shading.md §shadows). Both renderers ask this one function.
pub fn shadows(
    containers: &[ContainerParams],
    caster: usize,
    receiver: usize,
    light_shadows: Option<bool>,
) -> bool {
    if caster == receiver {
        return containers[receiver].has(flags::SELF_SHADOWING);
    }
    light_shadows == Some(true)
        && containers[caster].has(flags::CASTS_SHADOWS)
        && containers[receiver].has(flags::RECEIVES_SHADOWS)
}

/// Whether the meshes that cast shadows shadow container `receiver` from a light (its `shadows`
/// flag; `None`: the built-in light, which meshes do not block **[choice]**): when the flag is on
/// and the receiver receives shadows. Both renderers ask this one function.
pub fn meshes_shadow(
    containers: &[ContainerParams],
    receiver: usize,
    light_shadows: Option<bool>,
) -> bool {
    light_shadows == Some(true) && containers[receiver].has(flags::RECEIVES_SHADOWS)
}

/// One light, resolved.
///
/// ```text
///  0 color (colour·intensity) vec3   12 kind
/// 16 position                 vec3   28 decay exponent
/// 32 direction (travel)       vec3   44 casts_shadows (0/1)
/// 48 cone_angle, penumbra_angle, dropoff, size
/// 64 shadow_color             vec3   76 _pad1
/// 80
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LightParams {
    /// Colour · intensity.
    pub color: Vec3,
    /// [`LightKind`] as u32.
    pub kind: u32,
    /// World position.
    pub position: Vec3,
    /// Decay exponent n (intensity / dⁿ).
    pub decay: u32,
    /// Unit direction the light travels.
    pub direction: Vec3,
    /// 1 if fluids block this light.
    pub shadows: u32,
    /// Full cone angle, radians.
    pub cone_angle: f32,
    /// Penumbra angle, radians.
    pub penumbra_angle: f32,
    /// Spot dropoff exponent.
    pub dropoff: f32,
    /// The source's size (Light::size).
    pub size: f32,
    /// Maya `shadowColor`: what a shadow lets through.
    pub shadow_color: Vec3,
    /// Padding.
    pub _pad1: f32,
}

impl LightParams {
    /// Resolves `light`.
    pub fn new(light: &Light) -> Self {
        Self {
            color: light.color * light.intensity,
            kind: light.kind as u32,
            position: light.position,
            decay: light.decay as u32,
            direction: light.direction,
            shadows: u32::from(light.shadows),
            cone_angle: light.cone_angle,
            penumbra_angle: light.penumbra_angle,
            dropoff: light.dropoff,
            size: light.size,
            shadow_color: light.shadow_color,
            _pad1: 0.0,
        }
    }

    /// Back to the model type, for the CPU's exact evaluation (no depth map, one shadow ray:
    /// those are not values).
    pub fn light(&self) -> Light {
        use crate::shading::Decay;
        Light {
            kind: match self.kind {
                0 => LightKind::Directional,
                1 => LightKind::Point,
                2 => LightKind::Spot,
                _ => LightKind::Ambient,
            },
            color: self.color,
            intensity: 1.0,
            position: self.position,
            direction: self.direction,
            decay: [Decay::None, Decay::Linear, Decay::Quadratic, Decay::Cubic]
                [self.decay.min(3) as usize],
            cone_angle: self.cone_angle,
            penumbra_angle: self.penumbra_angle,
            dropoff: self.dropoff,
            shadows: self.shadows != 0,
            shadow_color: self.shadow_color,
            size: self.size,
            ..Light::default()
        }
    }
}

/// The camera and image of one frame.
///
/// ```text
///  0 world_from_clip  mat4
/// 64 resolution (w, h) uvec2, jitter key, jitter on
/// 80 background  vec3            92 sample
/// 96 output (w, h), split regions uvec4
/// 112
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct FrameParams {
    /// World from clip space: unprojecting (x, y, 0) and (x, y, 1) gives each pixel's ray.
    pub world_from_clip: Mat4,
    /// Its inverse: where a world point lands (the visibility pass draws the meshes with it).
    pub clip_from_world: Mat4,
    /// Image width and height, the jitter key (frame and seed) and 1 to jitter, 0 not to.
    pub resolution_frame_sample: UVec4,
    /// Background colour (linear).
    pub background: Vec3,
    /// The sample's index: sample 0 writes the accumulation buffer, later ones add to it.
    pub sample: u32,
    /// The output image's width and height (the march may run smaller), and where a split march
    /// keeps its full-size sums and its mask in the accumulation buffer (elements).
    pub output: UVec4,
}

impl FrameParams {
    /// Resolves the camera for a `width`×`height` image.
    pub fn new(camera: &Camera, width: u32, height: u32, background: Vec3) -> Self {
        let rays = RayGenerator::new(camera, width, height);
        Self {
            world_from_clip: rays.world_from_clip(),
            clip_from_world: rays.clip_from_world(),
            resolution_frame_sample: UVec4::new(width, height, 0, 0),
            background,
            sample: 0,
            output: UVec4::new(width, height, 0, 0),
        }
    }
}

crate::record!(ContainerParams {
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
    shadow_step_local,
    builtin_light,
    shadow_diffusion,
    ambient,
});
crate::record!(LightParams {
    color,
    kind,
    position,
    decay,
    direction,
    shadows,
    cone_angle,
    penumbra_angle,
    dropoff,
    size,
    shadow_color,
});
crate::record!(FrameParams {
    world_from_clip,
    clip_from_world,
    resolution_frame_sample,
    background,
    sample,
    output,
});
