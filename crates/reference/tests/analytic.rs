//! Analytic cases of DESIGN §4: the reference must reproduce closed-form answers.

use glam::{DMat4, DVec3, UVec3, Vec3};
use nimbus_reference::{Options, ShadowRays, render};
use nimbus_scene::camera::{Camera, FilmFit, look_at};
use nimbus_scene::fluid::{Container, FluidShading};
use nimbus_scene::grid::{Grids, ScalarGrid};
use nimbus_scene::image::Image;
use nimbus_scene::light::{Light, LightKind};
use nimbus_scene::ramp::Ramp;
use nimbus_scene::scene::{RenderSettings, Scene};
use nimbus_scene::shading::{Dropoff, Input};
use std::sync::Arc;

/// The tolerance for the slab transmittance.
const SLAB_TOLERANCE: f32 = 1e-3;

/// A uniform slab: constant opacity `alpha`, transparency `tau`, thickness `d` along z.
fn slab(alpha: f32, tau: f32, d: f64) -> Container {
    Container {
        name: "slab".into(),
        resolution: UVec3::ONE,
        grids: Arc::new(Grids::default()),
        dimensions: DVec3::new(1.0, 1.0, d),
        world_from_local: DMat4::IDENTITY,
        unlit_by: Vec::new(),
        shading: FluidShading {
            opacity_input: Input::Constant,
            opacity: Ramp::constant(alpha),
            transparency: [tau; 3],
            dropoff_shape: Dropoff::Off,
            color: Ramp::constant(Vec3::ZERO),
            incandescence: Ramp::constant(Vec3::ZERO),
            ..FluidShading::default()
        },
    }
}

/// An orthographic camera on +Z looking down −Z, seeing [−¼, ¼]² of the slab.
fn scene(containers: Vec<Container>, lights: Vec<Light>, background: [f32; 3]) -> Scene {
    let camera = Camera {
        orthographic: true,
        orthographic_width: 0.5,
        film_fit: FilmFit::Horizontal,
        world_from_view: look_at(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y),
        ..Camera::default()
    };
    let render = RenderSettings {
        width: 4,
        height: 4,
        spp: 1,
        jitter: false,
        background,
        ..RenderSettings::default()
    };
    Scene {
        containers,
        meshes: Vec::new(),
        lights,
        camera,
        render,
        warnings: Vec::new(),
    }
}

fn centre(image: &Image) -> [f32; 4] {
    image.pixel(image.width / 2, image.height / 2)
}

fn run(scene: &Scene) -> Image {
    render(scene, &Options::default(), &|_| {})
}

#[test]
fn homogeneous_slab_transmittance_is_exp_minus_sigma_d() {
    // α = 1, τ = ½ → σ = 1 per local unit; d = 0.5 → T = e^−0.5 ≈ 0.60653
    for (alpha, tau, d) in [(1.0, 0.5, 0.5), (0.3, 0.25, 2.0), (0.8, 0.1, 0.05)] {
        let sigma = alpha * (1.0 - tau) / tau;
        let expected = (-sigma * d as f32).exp();
        let image = run(&scene(vec![slab(alpha, tau, d)], vec![], [1.0; 3]));
        // absorption only: the white background is attenuated by T
        let p = centre(&image);
        assert!(
            (p[0] - expected).abs() < SLAB_TOLERANCE,
            "σ={sigma} d={d}: {} vs {expected}",
            p[0]
        );
        assert!((1.0 - p[3] - expected).abs() < SLAB_TOLERANCE);
    }
}

#[test]
fn default_transparency_gives_sigma_three_alpha() {
    // τ = 0.25 (Maya's default) → σ = 3α; α = 0.2, d = 1 → T = e^−0.6 ≈ 0.548812
    let mut c = slab(0.2, 0.25, 1.0);
    c.shading.transparency = FluidShading::default().transparency;
    let p = centre(&run(&scene(vec![c], vec![], [0.0; 3])));
    assert!(
        (1.0 - p[3] - (-0.6f32).exp()).abs() < SLAB_TOLERANCE,
        "{p:?}"
    );
}

#[test]
fn alpha_grows_with_thickness_as_one_minus_exp() {
    for d in [0.1, 0.25, 0.5, 1.0, 2.0, 4.0] {
        // σ = 1 → alpha = 1 − e^−d
        let p = centre(&run(&scene(vec![slab(1.0, 0.5, d)], vec![], [0.0; 3])));
        let expected = 1.0 - (-d as f32).exp();
        assert!(
            (p[3] - expected).abs() < SLAB_TOLERANCE,
            "d={d}: {} vs {expected}",
            p[3]
        );
    }
}

#[test]
fn emission_only_integral() {
    // constant emission E with σ = 0.02, d = 0.5: C = E·(1 − e^−0.01) ≈ E·0.00995017
    let mut c = slab(0.02, 0.5, 0.5);
    let e = Vec3::new(2.0, 1.0, 0.5);
    c.shading.incandescence_input = Input::Constant;
    c.shading.incandescence = Ramp::constant(e);
    let p = centre(&run(&scene(vec![c], vec![], [0.0; 3])));
    let k = 1.0 - (-0.01f32).exp();
    for ch in 0..3 {
        assert!((p[ch] - e[ch] * k).abs() < 1e-6, "{p:?}");
    }
}

#[test]
fn absorption_of_a_coloured_transparency() {
    // τ = (0.5, 0.25, 0.1), α = 1, d = 0.3 → σ = (1, 3, 9), T = e^(−0.3σ)
    let mut c = slab(1.0, 0.5, 0.3);
    c.shading.transparency = [0.5, 0.25, 0.1];
    let p = centre(&run(&scene(vec![c], vec![], [1.0; 3])));
    for (ch, sigma) in [1.0f32, 3.0, 9.0].into_iter().enumerate() {
        assert!(
            (p[ch] - (-0.3 * sigma).exp()).abs() < SLAB_TOLERANCE,
            "{p:?}"
        );
    }
}

#[test]
fn self_shadowed_slab_lit_from_the_camera() {
    // Light travels along the view ray: at depth s the sample is shadowed by the same depth s, so
    // C = ∫₀ᵈ σ e^(−σs) e^(−σs) ds = (1 − e^(−2σd))/2; σ = 1, d = 1 → 0.432332.
    let c = lit_slab();
    let light = Light {
        kind: LightKind::Directional,
        direction: Vec3::NEG_Z,
        ..Light::default()
    };
    let s = scene(vec![c], vec![light], [0.0; 3]);
    let expected = (1.0 - (-2.0f32).exp()) / 2.0;
    let exact = render(
        &s,
        &Options {
            step_scale: 1.0,
            shadow_rays: ShadowRays::All,
            ..Options::default()
        },
        &|_| {},
    );
    assert!(
        (centre(&exact)[0] - expected).abs() < 2e-3,
        "{:?} vs {expected}",
        centre(&exact)
    );
    // the stochastic shadow estimate converges to the same value
    let mut jittered = s.clone();
    jittered.render.jitter = true;
    jittered.render.spp = 256;
    let est = render(
        &jittered,
        &Options {
            step_scale: 1.0,
            shadow_rays: ShadowRays::PerRay(2),
            ..Options::default()
        },
        &|_| {},
    );
    let mean = est.pixels.iter().map(|p| p[0]).sum::<f32>() / est.pixels.len() as f32;
    assert!((mean - expected).abs() < 3e-3, "{mean} vs {expected}");
}

#[test]
fn a_scale_in_the_transform_does_not_change_the_look() {
    // the same slab, scaled ×3 in z by its transform: T stays e^−0.5
    let mut c = slab(1.0, 0.5, 0.5);
    c.world_from_local = DMat4::from_scale(DVec3::new(1.0, 1.0, 3.0));
    let p = centre(&run(&scene(vec![c], vec![], [1.0; 3])));
    assert!((p[0] - (-0.5f32).exp()).abs() < SLAB_TOLERANCE, "{p:?}");
    // while doubling the dimensions doubles the optical depth: e^−1
    let p = centre(&run(&scene(vec![slab(1.0, 0.5, 1.0)], vec![], [1.0; 3])));
    assert!((p[0] - (-1.0f32).exp()).abs() < SLAB_TOLERANCE, "{p:?}");
}

#[test]
fn overlapping_containers_add_their_extinction() {
    // two coincident slabs of σ = 1 and σ = 2, d = 0.5 → T = e^(−1.5)
    let image = run(&scene(
        vec![slab(1.0, 0.5, 0.5), slab(2.0, 0.5, 0.5)],
        vec![],
        [1.0; 3],
    ));
    assert!((centre(&image)[0] - (-1.5f32).exp()).abs() < SLAB_TOLERANCE);
}

#[test]
fn images_are_identical_on_any_thread_count() {
    let mut s = scene(vec![slab(0.5, 0.3, 1.0)], vec![Light::default()], [0.1; 3]);
    s.render.jitter = true;
    s.render.spp = 3;
    s.containers[0].shading.color = Ramp::constant(Vec3::ONE);
    s.containers[0].shading.self_shadowing = true;
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run(&s));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| run(&s));
    assert_eq!(one, two);
}

/// A uniform, self-shadowed slab of σ = 1, d = 1, lit along the view direction: the lit integral is
/// (1 − e^(−2σd))/2 (see `self_shadowed_slab_lit_from_the_camera`).
fn lit_slab() -> Container {
    let n = 256;
    let grid = ScalarGrid::new(UVec3::new(1, 1, n), vec![1.0; n as usize]).unwrap();
    let mut c = slab(1.0, 0.5, 1.0);
    c.resolution = UVec3::new(1, 1, n);
    c.grids = Arc::new(Grids {
        density: Some(grid),
        ..Grids::default()
    });
    c.shading.opacity_input = Input::Density;
    c.shading.density_scale = 1.0;
    c.shading.opacity = Ramp::linear(&[(0.0, 0.0), (1.0, 1.0)]);
    c.shading.color = Ramp::constant(Vec3::ONE);
    c.shading.self_shadowing = true;
    c
}

fn exact(scene: &Scene) -> Image {
    render(
        scene,
        &Options {
            shadow_rays: ShadowRays::All,
            ..Options::default()
        },
        &|_| {},
    )
}

#[test]
fn real_lights_off_uses_the_built_in_light_only() {
    // the built-in light shines from +Z (towards the camera side), brightness 2; the scene's own
    // light would add light from the side and must be ignored
    let mut c = lit_slab();
    c.shading.real_lights = false;
    c.shading.directional_light = [0.0, 0.0, 3.0];
    c.shading.light_brightness = 2.0;
    let side = Light {
        kind: LightKind::Directional,
        direction: Vec3::X,
        intensity: 5.0,
        ..Light::default()
    };
    let p = centre(&exact(&scene(vec![c], vec![side], [0.0; 3])));
    // 2 · (1 − e^−2)/2 = 0.864665
    let expected = 1.0 - (-2.0f32).exp();
    assert!((p[0] - expected).abs() < 4e-3, "{p:?} vs {expected}");
}

#[test]
fn point_light_decays_with_distance() {
    // a thin, unshadowed slab (σ = 0.01, d = 0.1) at distance 4 from a point light of intensity 32
    // with quadratic decay: L = 32/4² = 2, so C = 2·(1 − e^−0.001)
    let mut c = slab(0.01, 0.5, 0.1);
    c.shading.color = Ramp::constant(Vec3::ONE);
    let light = Light {
        kind: LightKind::Point,
        position: Vec3::new(0.0, 0.0, 4.0),
        intensity: 32.0,
        decay: nimbus_scene::shading::Decay::Quadratic,
        ..Light::default()
    };
    let p = centre(&exact(&scene(vec![c], vec![light], [0.0; 3])));
    let expected = 2.0 * (1.0 - (-0.001f32).exp());
    // the pixel centre is a little off axis and the slab has depth: within 1 %
    assert!((p[0] / expected - 1.0).abs() < 0.01, "{p:?} vs {expected}");
}

#[test]
fn spot_light_lights_only_inside_its_cone() {
    let mut c = slab(0.01, 0.5, 0.1);
    c.shading.color = Ramp::constant(Vec3::ONE);
    let inside = Light {
        kind: LightKind::Spot,
        position: Vec3::new(0.0, 0.0, 4.0),
        direction: Vec3::NEG_Z,
        ..Light::default()
    };
    // aimed 30° away: the slab is outside the 20° half angle
    let away = Light {
        direction: Vec3::new(0.5, 0.0, -(0.75f32).sqrt()),
        ..inside
    };
    let lit = centre(&exact(&scene(vec![c.clone()], vec![inside], [0.0; 3])))[0];
    let dark = centre(&exact(&scene(vec![c], vec![away], [0.0; 3])))[0];
    assert!((lit - (1.0 - (-0.001f32).exp())).abs() < 1e-5, "{lit}");
    assert_eq!(dark, 0.0);
}

#[test]
fn ambient_light_is_unshadowed() {
    // ambient intensity 0.5 on a self-shadowed slab: C = 0.5·(1 − e^−1) whatever the shadows
    let light = Light {
        kind: LightKind::Ambient,
        intensity: 0.5,
        ..Light::default()
    };
    let p = centre(&exact(&scene(vec![lit_slab()], vec![light], [0.0; 3])));
    let expected = 0.5 * (1.0 - (-1.0f32).exp());
    assert!((p[0] - expected).abs() < 1e-3, "{p:?} vs {expected}");
}

#[test]
fn camera_inside_a_container_sees_only_what_is_in_front() {
    // the camera at z = 0 inside a slab spanning z ∈ [−1, 1], looking down −Z: d = 1 → T = e^−1
    let mut s = scene(vec![slab(1.0, 0.5, 2.0)], vec![], [1.0; 3]);
    s.camera.world_from_view = nimbus_scene::camera::look_at(DVec3::ZERO, DVec3::NEG_Z, DVec3::Y);
    s.camera.near_clip = 1e-4;
    let p = centre(&run(&s));
    assert!((p[0] - (-1.0f32).exp()).abs() < SLAB_TOLERANCE, "{p:?}");
}

#[test]
fn another_container_casts_a_shadow_unless_told_not_to() {
    // a receiver slab behind a caster slab of σ = 1, d = 0.5, both crossed by a light along −Z: the
    // receiver (thin, σ = 0.01) sees L·e^−0.5 through the caster
    let mut caster = slab(1.0, 0.5, 0.5);
    caster.world_from_local = DMat4::from_translation(DVec3::new(0.0, 0.0, 1.0));
    let mut receiver = slab(0.01, 0.5, 0.1);
    receiver.shading.color = Ramp::constant(Vec3::ONE);
    let light = Light {
        kind: LightKind::Directional,
        direction: Vec3::NEG_Z,
        ..Light::default()
    };
    let s = scene(
        vec![caster.clone(), receiver.clone()],
        vec![light],
        [0.0; 3],
    );
    // seen through the caster too: C = e^−0.5 (camera) · e^−0.5 (light) · (1 − e^−0.001)
    let expected = (-1.0f32).exp() * (1.0 - (-0.001f32).exp());
    let p = centre(&exact(&s));
    assert!((p[0] / expected - 1.0).abs() < 0.01, "{p:?} vs {expected}");
    caster.shading.casts_shadows = false;
    let p = centre(&exact(&scene(
        vec![caster, receiver],
        vec![light],
        [0.0; 3],
    )));
    assert!(
        (p[0] / (expected * 0.5f32.exp()) - 1.0).abs() < 0.01,
        "{p:?}"
    );
}

#[test]
fn self_shadowing_needs_no_shadow_flag_on_the_light_but_other_fluids_do() {
    // Maya: a fluid shadows itself with self_shadowing on even when the light casts no shadows
    let light = Light {
        kind: LightKind::Directional,
        direction: Vec3::NEG_Z,
        shadows: false,
        ..Light::default()
    };
    let p = centre(&exact(&scene(vec![lit_slab()], vec![light], [0.0; 3])));
    let expected = (1.0 - (-2.0f32).exp()) / 2.0;
    assert!((p[0] - expected).abs() < 2e-3, "{p:?} vs {expected}");
    // while another fluid shadows this one only from a light with shadows on
    let mut caster = slab(1.0, 0.5, 0.5);
    caster.world_from_local = DMat4::from_translation(DVec3::new(0.0, 0.0, 1.0));
    let mut receiver = slab(0.01, 0.5, 0.1);
    receiver.shading.color = Ramp::constant(Vec3::ONE);
    let p = centre(&exact(&scene(
        vec![caster, receiver],
        vec![light],
        [0.0; 3],
    )));
    // camera through the caster e^−0.5, light unshadowed
    let expected = (-0.5f32).exp() * (1.0 - (-0.001f32).exp());
    assert!((p[0] / expected - 1.0).abs() < 0.01, "{p:?} vs {expected}");
}

/// A square of side 2 at depth z, facing +Z, in `material`.
fn plane(z: f32, material: nimbus_scene::mesh::Material) -> nimbus_scene::mesh::Mesh {
    let p = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| Vec3::new(x, y, z));
    nimbus_scene::mesh::Mesh::new(
        "plane".into(),
        p.to_vec(),
        None,
        vec![[0, 1, 2], [0, 2, 3]],
        material,
    )
    .unwrap()
}

#[test]
fn an_opaque_plane_behind_a_slab_is_seen_through_it() {
    // the slab: σ = 1 per unit over d = 0.5, emitting E; the plane behind it (z = −1), colour
    // 0.6, diffuse 1, lit head-on by a directional light of 2 that the slab does not shadow
    let mut c = slab(1.0, 0.5, 0.5);
    let e = Vec3::new(0.3, 0.2, 0.1);
    c.shading.incandescence_input = Input::Constant;
    c.shading.incandescence = Ramp::constant(e);
    let material = nimbus_scene::mesh::Material {
        color: Vec3::splat(0.6),
        diffuse: 1.0,
        ..Default::default()
    };
    let light = Light {
        kind: LightKind::Directional,
        direction: Vec3::NEG_Z,
        intensity: 2.0,
        shadows: false,
        ..Light::default()
    };
    let mut s = scene(vec![c], vec![light], [0.0; 3]);
    s.meshes.push(plane(-1.0, material));
    let p = centre(&exact(&s));
    let t = (-0.5f32).exp();
    for ch in 0..3 {
        let expected = e[ch] * (1.0 - t) + t * 0.6 * 2.0;
        assert!(
            (p[ch] - expected).abs() < SLAB_TOLERANCE,
            "{p:?} vs {expected}"
        );
    }
    // opaque: alpha 1, the background hidden
    assert_eq!(p[3], 1.0);
    // with the light's shadows on, the slab (which casts by default) dims the plane by e^−0.5
    let mut shadowed = s.clone();
    shadowed.lights[0].shadows = true;
    let p = centre(&exact(&shadowed));
    let expected = e[0] * (1.0 - t) + t * t * 0.6 * 2.0;
    assert!(
        (p[0] - expected).abs() < SLAB_TOLERANCE,
        "{p:?} vs {expected}"
    );
}

#[test]
fn a_surface_inside_a_fluid_cuts_the_march_at_the_surface() {
    // the plane at z = 0.1 inside a slab spanning z in [−0.25, 0.25]: only 0.15 of fluid lies in
    // front of it; the plane is black and emits nothing, so the pixel is the slab's emission over
    // the 0.15 in front (σ = 1): E·(1 − e^−0.15)
    let mut c = slab(1.0, 0.5, 0.5);
    let e = Vec3::new(0.3, 0.2, 0.1);
    c.shading.incandescence_input = Input::Constant;
    c.shading.incandescence = Ramp::constant(e);
    let black = nimbus_scene::mesh::Material {
        color: Vec3::ZERO,
        ..Default::default()
    };
    let mut s = scene(vec![c], vec![], [0.0; 3]);
    s.meshes.push(plane(0.1, black));
    let p = centre(&exact(&s));
    let expected = e[0] * (1.0 - (-0.15f32).exp());
    assert!(
        (p[0] - expected).abs() < SLAB_TOLERANCE,
        "{p:?} vs {expected}"
    );
}
