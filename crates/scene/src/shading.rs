//! The shading model shared by both renderers, as small pure functions (docs/shading.md).
//!
//! The CPU reference calls these directly; `crates/gpu/shaders/lib/shading.inc.wgsl` mirrors each
//! one under the same name, and the agreement tests hold the two together.

use glam::Vec3;

/// Transmittance below which a ray stops (docs/shading.md §integration).
pub const T_MIN: f32 = 1e-3;
/// Smallest transparency per channel: τ = 0 would mean infinite extinction.
pub const TRANSPARENCY_FLOOR: f32 = 1e-4;
/// Largest input bias magnitude: b = ±1 would make the exponent 0 or ∞.
pub const BIAS_LIMIT: f32 = 0.99;
/// Largest shadow extinction scale, reached at shadow_opacity → 1 ("black").
pub const SHADOW_SCALE_MAX: f32 = 1e4;

/// What a ramp is indexed by (Maya `colorInput`, `incandescenceInput`, `opacityInput`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u32)]
pub enum Input {
    /// 1 everywhere.
    Constant = 0,
    /// 1 − u.x.
    XGradient = 1,
    /// 1 − u.y.
    YGradient = 2,
    /// 1 − u.z.
    ZGradient = 3,
    /// 1 − √2·|u − ½|.
    CenterGradient = 4,
    /// density · density_scale.
    Density = 5,
    /// temperature · temperature_scale.
    Temperature = 6,
    /// fuel · fuel_scale.
    Fuel = 7,
    /// pressure · pressure_scale.
    Pressure = 8,
    /// 1 − 1/(1 + |velocity ⊙ velocity_scale|).
    Speed = 9,
    /// density · density_scale + fuel · fuel_scale.
    DensityAndFuel = 10,
}

impl Input {
    /// Maya's enum index.
    pub fn from_maya(index: i64) -> Option<Self> {
        use Input::*;
        const ALL: [Input; 11] = [
            Constant,
            XGradient,
            YGradient,
            ZGradient,
            CenterGradient,
            Density,
            Temperature,
            Fuel,
            Pressure,
            Speed,
            DensityAndFuel,
        ];
        usize::try_from(index)
            .ok()
            .and_then(|i| ALL.get(i).copied())
    }
}

/// Grid values at one sample, already multiplied by their scales.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GridValues {
    /// density · density_scale.
    pub density: f32,
    /// temperature · temperature_scale.
    pub temperature: f32,
    /// fuel · fuel_scale.
    pub fuel: f32,
    /// pressure · pressure_scale.
    pub pressure: f32,
    /// |velocity ⊙ velocity_scale|.
    pub speed: f32,
}

/// The value of `input` at texture position `u` (docs/shading.md §inputs).
pub fn input_value(input: Input, u: Vec3, g: &GridValues) -> f32 {
    match input {
        Input::Constant => 1.0,
        Input::XGradient => 1.0 - u.x,
        Input::YGradient => 1.0 - u.y,
        Input::ZGradient => 1.0 - u.z,
        Input::CenterGradient => 1.0 - std::f32::consts::SQRT_2 * (u - 0.5).length(),
        Input::Density => g.density,
        Input::Temperature => g.temperature,
        Input::Fuel => g.fuel,
        Input::Pressure => g.pressure,
        Input::Speed => 1.0 - 1.0 / (1.0 + g.speed),
        Input::DensityAndFuel => g.density + g.fuel,
    }
}

/// Maya's input bias: x' = max(x, 0)^((1 − b)/(1 + b)), b clamped to ±[`BIAS_LIMIT`]
/// (b = 0 is the identity; 0 and 1 stay where they are; b > 0 lifts ½).
pub fn input_bias(x: f32, bias: f32) -> f32 {
    let b = bias.clamp(-BIAS_LIMIT, BIAS_LIMIT);
    if b == 0.0 {
        return x.max(0.0);
    }
    x.max(0.0).powf((1.0 - b) / (1.0 + b))
}

/// Extinction per unit opacity, per channel: (1 − τ)/τ with τ floored at [`TRANSPARENCY_FLOOR`]
/// (Maya default τ = 0.25 → 3; τ = 0.5 → 1).
pub fn sigma_per_alpha(transparency: Vec3) -> Vec3 {
    let tau = transparency.clamp(Vec3::splat(TRANSPARENCY_FLOOR), Vec3::ONE);
    (Vec3::ONE - tau) / tau
}

/// Extinction per local unit length: σ = α · (1 − τ)/τ per channel.
pub fn sigma_from_transparency(alpha: f32, transparency: Vec3) -> Vec3 {
    alpha * sigma_per_alpha(transparency)
}

/// How shadow rays scale extinction (Maya `shadowOpacity`): s/(1 − s), so 0 casts no shadow,
/// 0.5 attenuates exactly by the fluid's own transparency and 1 is black (Autodesk's description).
pub fn shadow_scale(shadow_opacity: f32) -> f32 {
    let s = shadow_opacity.clamp(0.0, 1.0);
    if s >= 1.0 {
        return SHADOW_SCALE_MAX;
    }
    (s / (1.0 - s)).min(SHADOW_SCALE_MAX)
}

/// Maya `dropoffShape`: how opacity fades towards the container's edges.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u32)]
pub enum Dropoff {
    /// No dropoff.
    Off = 0,
    /// Fades with the distance from the centre.
    Sphere = 1,
    /// Fades towards each face (Maya's default).
    #[default]
    Cube = 2,
    /// A cone along Z, apex at the −Z face.
    Cone = 3,
    /// Two cones along Z meeting at the centre.
    DoubleCone = 4,
    /// Fades towards the +X face.
    XGradient = 5,
    /// Fades towards the +Y face.
    YGradient = 6,
    /// Fades towards the +Z face.
    ZGradient = 7,
    /// Fades towards the −X face.
    NegXGradient = 8,
    /// Fades towards the −Y face.
    NegYGradient = 9,
    /// Fades towards the −Z face.
    NegZGradient = 10,
    /// The falloff grid, raised to edge/(1 − edge).
    UseFalloffGrid = 11,
}

impl Dropoff {
    /// Maya's enum index.
    pub fn from_maya(index: i64) -> Option<Self> {
        use Dropoff::*;
        const ALL: [Dropoff; 12] = [
            Off,
            Sphere,
            Cube,
            Cone,
            DoubleCone,
            XGradient,
            YGradient,
            ZGradient,
            NegXGradient,
            NegYGradient,
            NegZGradient,
            UseFalloffGrid,
        ];
        usize::try_from(index)
            .ok()
            .and_then(|i| ALL.get(i).copied())
    }
}

/// The soft edge: 0 at d ≤ 0, 1 at d ≥ edge, a half sine wave between (a step when edge = 0).
pub fn soft_edge(d: f32, edge: f32) -> f32 {
    if edge <= 0.0 {
        return if d > 0.0 { 1.0 } else { 0.0 };
    }
    let t = (d / edge).clamp(0.0, 1.0);
    0.5 * (std::f32::consts::PI * (t - 0.5)).sin() + 0.5
}

/// A linear edge for the gradient dropoffs: 0 at d ≤ 0, 1 at d ≥ edge.
fn linear_edge(d: f32, edge: f32) -> f32 {
    if edge <= 0.0 {
        return if d > 0.0 { 1.0 } else { 0.0 };
    }
    (d / edge).clamp(0.0, 1.0)
}

/// The dropoff factor at texture position `u` (docs/shading.md §dropoff); `falloff` is the falloff
/// grid's value there (1 where the container has none). With c = 2u − 1 ∈ [−1, 1]³.
pub fn dropoff(u: Vec3, shape: Dropoff, edge: f32, falloff: f32) -> f32 {
    let c = 2.0 * u - 1.0;
    let radial = (c.x * c.x + c.y * c.y).sqrt();
    match shape {
        Dropoff::Off => 1.0,
        Dropoff::Sphere => soft_edge(1.0 - c.length(), edge),
        Dropoff::Cube => {
            soft_edge(1.0 - c.x.abs(), edge)
                * soft_edge(1.0 - c.y.abs(), edge)
                * soft_edge(1.0 - c.z.abs(), edge)
        }
        Dropoff::Cone => soft_edge((c.z + 1.0).abs() - 2.0 * radial, edge),
        Dropoff::DoubleCone => soft_edge(c.z.abs() - 2.0 * radial, edge),
        Dropoff::XGradient => linear_edge(1.0 - u.x, edge),
        Dropoff::YGradient => linear_edge(1.0 - u.y, edge),
        Dropoff::ZGradient => linear_edge(1.0 - u.z, edge),
        Dropoff::NegXGradient => linear_edge(u.x, edge),
        Dropoff::NegYGradient => linear_edge(u.y, edge),
        Dropoff::NegZGradient => linear_edge(u.z, edge),
        Dropoff::UseFalloffGrid => {
            let e = edge.clamp(0.0, 0.999);
            falloff.max(0.0).powf(e / (1.0 - e))
        }
    }
}

/// Maya's light decay rate: intensity ÷ distanceⁿ.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u32)]
pub enum Decay {
    /// n = 0.
    #[default]
    None = 0,
    /// n = 1.
    Linear = 1,
    /// n = 2 (physical).
    Quadratic = 2,
    /// n = 3.
    Cubic = 3,
}

/// Distances below this count as this (a light inside a voxel would otherwise be infinite).
pub const DECAY_MIN_DISTANCE: f32 = 1e-3;

/// The decay factor 1/dⁿ at distance `d` for decay exponent `n`.
pub fn decay_factor(d: f32, n: u32) -> f32 {
    1.0 / d.max(DECAY_MIN_DISTANCE).powi(n as i32)
}

/// A spot light's cone factor for a point at angle θ from its axis, given cos θ:
/// 1 inside the inner angle, 0 outside the outer, linear in θ between, times cos(θ)^dropoff
/// (Maya `coneAngle` is the full angle; `penumbraAngle` widens (> 0) or narrows (< 0) the edge).
pub fn spot_factor(cos_theta: f32, cone_angle: f32, penumbra_angle: f32, dropoff: f32) -> f32 {
    if cos_theta <= 0.0 {
        return 0.0;
    }
    let theta = cos_theta.min(1.0).acos();
    let half = 0.5 * cone_angle;
    let (inner, outer) = (
        half + penumbra_angle.min(0.0),
        half + penumbra_angle.max(0.0),
    );
    let edge = if theta <= inner {
        1.0
    } else if theta >= outer {
        0.0
    } else {
        (outer - theta) / (outer - inner)
    };
    edge * cos_theta.powf(dropoff.max(0.0))
}

/// One step of front-to-back integration (the paper's equations 5–6), the one both renderers
/// take (the WGSL twin is lib/shading.inc.wgsl `integration_step`, held to this by
/// crates/gpu/tests/agreement.rs): behind a transmittance `t_acc`, a segment of extinction
/// `sigma` and length `delta` gives its sources the weight T_acc ⊙ (1 − e^(−σΔ)) — the colour
/// gathered is weight ⊙ source — and leaves T_acc ⊙ e^(−σΔ) behind it.
#[inline]
pub fn integration_step(t_acc: Vec3, sigma: Vec3, delta: f32) -> (Vec3, Vec3) {
    let one_minus_t = Vec3::ONE - (-sigma * delta).exp();
    (t_acc * one_minus_t, t_acc * (Vec3::ONE - one_minus_t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bias_keeps_ends_and_moves_the_middle() {
        assert_eq!(input_bias(0.5, 0.0), 0.5);
        assert_eq!(input_bias(-0.3, 0.0), 0.0);
        // b = 1/3 → exponent (2/3)/(4/3) = ½ → √0.25 = 0.5
        assert!((input_bias(0.25, 1.0 / 3.0) - 0.5).abs() < 1e-6);
        // b = −1/3 → exponent 2 → 0.25² = 0.0625
        assert!((input_bias(0.25, -1.0 / 3.0) - 0.0625).abs() < 1e-6);
        for b in [-0.9, -0.2, 0.4, 0.95, 5.0] {
            assert_eq!(input_bias(1.0, b), 1.0);
            assert_eq!(input_bias(0.0, b), 0.0);
        }
    }

    #[test]
    fn inputs_at_known_points() {
        let g = GridValues {
            density: 0.7,
            temperature: 2.0,
            fuel: 0.1,
            pressure: -1.0,
            speed: 1.0,
        };
        let u = Vec3::new(0.25, 0.5, 1.0);
        assert_eq!(input_value(Input::Constant, u, &g), 1.0);
        assert_eq!(input_value(Input::XGradient, u, &g), 0.75);
        assert_eq!(input_value(Input::YGradient, u, &g), 0.5);
        assert_eq!(input_value(Input::ZGradient, u, &g), 0.0);
        // centre → 1; a corner → 1 − √2·√3/2 ≈ −0.2247
        assert!((input_value(Input::CenterGradient, Vec3::splat(0.5), &g) - 1.0).abs() < 1e-6);
        let corner = input_value(Input::CenterGradient, Vec3::ZERO, &g);
        assert!((corner - (1.0 - 2f32.sqrt() * 3f32.sqrt() / 2.0)).abs() < 1e-6);
        assert_eq!(input_value(Input::Density, u, &g), 0.7);
        assert_eq!(input_value(Input::Temperature, u, &g), 2.0);
        assert_eq!(input_value(Input::Fuel, u, &g), 0.1);
        assert_eq!(input_value(Input::Pressure, u, &g), -1.0);
        // speed 1 → 1 − 1/2
        assert_eq!(input_value(Input::Speed, u, &g), 0.5);
        assert!((input_value(Input::DensityAndFuel, u, &g) - 0.8).abs() < 1e-6);
        assert_eq!(Input::from_maya(5), Some(Input::Density));
        assert_eq!(Input::from_maya(11), None);
    }

    #[test]
    fn transparency_to_extinction() {
        // Maya default τ = 0.25 → σ = 3α; τ = 0.5 → σ = α
        assert!(
            (sigma_from_transparency(1.0, Vec3::splat(0.25)) - Vec3::splat(3.0))
                .abs()
                .max_element()
                < 1e-6
        );
        assert_eq!(
            sigma_from_transparency(0.4, Vec3::splat(0.5)),
            Vec3::splat(0.4)
        );
        assert_eq!(sigma_per_alpha(Vec3::ONE), Vec3::ZERO);
        assert!(sigma_per_alpha(Vec3::ZERO).x.is_finite());
    }

    #[test]
    fn shadow_opacity_half_is_exact() {
        assert_eq!(shadow_scale(0.0), 0.0);
        assert_eq!(shadow_scale(0.5), 1.0);
        assert_eq!(shadow_scale(1.0), SHADOW_SCALE_MAX);
        assert!((shadow_scale(0.75) - 3.0).abs() < 1e-6);
    }

    /// Each dropoff shape at its centre, at a face and on a known edge point.
    #[test]
    fn dropoff_shapes_at_known_points() {
        let centre = Vec3::splat(0.5);
        let edge = 0.2;
        for shape in (0..12).filter_map(Dropoff::from_maya) {
            let v = dropoff(centre, shape, edge, 1.0);
            let expected = match shape {
                // cone apex at −Z: at the centre d = 1 ≥ edge; double cone: d = 0 at the centre
                Dropoff::DoubleCone => 0.0,
                // gradients at u = ½: d = ½ ≥ edge
                _ => 1.0,
            };
            assert!((v - expected).abs() < 1e-6, "{shape:?} at centre: {v}");
        }
        // on the +X face every shape that fades there is 0
        let face = Vec3::new(1.0, 0.5, 0.5);
        for shape in [Dropoff::Sphere, Dropoff::Cube, Dropoff::XGradient] {
            assert_eq!(dropoff(face, shape, edge, 1.0), 0.0, "{shape:?}");
        }
        assert_eq!(dropoff(face, Dropoff::NegXGradient, edge, 1.0), 1.0);
        // half way into the soft edge: sphere d = 1 − |c| = 0.1, edge 0.2 → sin(0) → ½
        let p = Vec3::new(0.5 + 0.45, 0.5, 0.5);
        assert!((dropoff(p, Dropoff::Sphere, edge, 1.0) - 0.5).abs() < 1e-5);
        // linear gradient: d = 1 − 0.95 = 0.05 → 0.25
        assert!((dropoff(p, Dropoff::XGradient, edge, 1.0) - 0.25).abs() < 1e-5);
        // cone: on the axis at z = −1 (apex) → 0; at z = +1 → d = 2
        assert_eq!(
            dropoff(Vec3::new(0.5, 0.5, 0.0), Dropoff::Cone, edge, 1.0),
            0.0
        );
        assert_eq!(
            dropoff(Vec3::new(0.5, 0.5, 1.0), Dropoff::Cone, edge, 1.0),
            1.0
        );
        // falloff grid: 0.25^(0.5/0.5) = 0.25
        assert!((dropoff(centre, Dropoff::UseFalloffGrid, 0.5, 0.25) - 0.25).abs() < 1e-6);
        // edge 0: a hard step
        assert_eq!(
            dropoff(Vec3::new(0.99, 0.5, 0.5), Dropoff::Cube, 0.0, 1.0),
            1.0
        );
    }

    #[test]
    fn spot_cone_and_penumbra() {
        let cone = 40f32.to_radians();
        // on the axis → 1; at 19° inside → 1; at 21° outside → 0
        assert_eq!(spot_factor(1.0, cone, 0.0, 0.0), 1.0);
        assert_eq!(spot_factor(19f32.to_radians().cos(), cone, 0.0, 0.0), 1.0);
        assert_eq!(spot_factor(21f32.to_radians().cos(), cone, 0.0, 0.0), 0.0);
        // penumbra +10°: 25° is half way from 20° to 30° → ½
        let v = spot_factor(25f32.to_radians().cos(), cone, 10f32.to_radians(), 0.0);
        assert!((v - 0.5).abs() < 1e-4, "{v}");
        // dropoff 2 at 10°: cos² 10° ≈ 0.9698
        let v = spot_factor(10f32.to_radians().cos(), cone, 0.0, 2.0);
        assert!((v - 10f32.to_radians().cos().powi(2)).abs() < 1e-5);
    }

    #[test]
    fn decay_rates() {
        // d = 2: none 1, linear ½, quadratic ¼, cubic ⅛
        for (n, expected) in [(0, 1.0), (1, 0.5), (2, 0.25), (3, 0.125)] {
            assert_eq!(decay_factor(2.0, n), expected);
        }
    }

    #[test]
    fn an_integration_step_weighs_sources_by_what_the_segment_absorbs() {
        // an opaque segment takes everything in front of it
        let (w, t) = integration_step(Vec3::splat(0.5), Vec3::splat(1e4), 1.0);
        assert!((w - Vec3::splat(0.5)).abs().max_element() < 1e-6 && t.max_element() < 1e-6);
        // a clear one nothing; a channel at a time
        let (w, t) = integration_step(Vec3::ONE, Vec3::new(0.0, 1.0, 2.0), 0.5);
        assert_eq!(w.x, 0.0);
        assert!(
            (t.y - (-0.5f32).exp()).abs() < 1e-6 && (w.z - (1.0 - (-1.0f32).exp())).abs() < 1e-6
        );
        assert!(((w + t) - Vec3::ONE).abs().max_element() < 1e-6);
    }
}
