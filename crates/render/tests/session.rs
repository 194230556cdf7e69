//! The render library as a front end uses it: options checked in one place, progressive sessions
//! that add up to the one-shot render, the fallback from the GPU to the reference.

use nimbus_render::{Engine, Error, RenderOptions, Renderer, Session, render};
use nimbus_scene::scene::{NoFiles, Scene, SceneFile};
use std::io::Write;
use std::path::Path;

/// A small self-shadowed smoke, jittered, `containers` copies side by side.
fn smoke(containers: usize) -> Scene {
    let mut text = String::from("[render]\nresolution = [24, 16]\nspp = 4\n");
    for i in 0..containers {
        text.push_str(&format!(
            "[[container]]\ngenerator = {{ kind = \"s1_smoke\", resolution = 12 }}\n\
             translate = [{}, 0, 0]\n[container.shading]\nself_shadowing = true\n",
            i as f64 * 0.3
        ));
    }
    text.push_str("[[light]]\ntype = \"directional\"\ndirection = [-1, -1, -0.5]\n");
    let path = Path::new("smoke.toml");
    SceneFile::parse(&text, path)
        .unwrap()
        .resolve(path, &NoFiles)
        .unwrap()
}

fn max_difference(a: &nimbus_scene::image::Image, b: &nimbus_scene::image::Image) -> f32 {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .flat_map(|(p, q)| (0..4).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0, f32::max)
}

#[test]
fn options_are_checked_in_one_place() {
    assert!(RenderOptions::default().validate().is_ok());
    let bad = [
        RenderOptions {
            fluid_scale: 0.01,
            ..Default::default()
        },
        RenderOptions {
            fluid_scale: f32::NAN,
            ..Default::default()
        },
        RenderOptions {
            reference: nimbus_reference::Options {
                step_scale: 0.0,
                ..Default::default()
            },
            ..Default::default()
        },
    ];
    for options in bad {
        let e = options.validate().unwrap_err();
        assert!(matches!(e, Error::Options(_)), "{e}");
        // a session refuses them too, before preparing anything
        let engine = Engine::Reference;
        assert!(Session::new(&engine, smoke(1), &options).is_err());
    }
}

#[test]
fn a_progressive_reference_session_adds_up_to_the_one_shot_render() {
    let engine = Engine::Reference;
    let scene = smoke(1);
    let options = RenderOptions::default();
    let whole = render(&engine, &scene, &options).unwrap();
    assert_eq!(whole.renderer, Renderer::Reference);
    let mut session = Session::new(&engine, scene.clone(), &options).unwrap();
    assert!(matches!(session.image(), Err(Error::NoSamples)));
    session.add_samples(1, &|_| {}).unwrap();
    let first = session.image().unwrap();
    session.add_samples(3, &|_| {}).unwrap();
    assert_eq!(session.samples(), 4);
    let four = session.image().unwrap();
    assert!(max_difference(&four, &whole.image) < 1e-5);
    assert!(
        max_difference(&first, &whole.image) > 1e-3,
        "samples differ"
    );
    // an edited scene starts again
    let mut edited = scene;
    edited.render.background = [1.0, 0.0, 0.0];
    session.set_scene(edited).unwrap();
    assert_eq!(session.samples(), 0);
    session.add_samples(1, &|_| {}).unwrap();
    assert!(max_difference(&session.image().unwrap(), &first) > 0.1);
}

#[test]
fn a_progressive_gpu_session_adds_up_and_auto_falls_back_where_the_gpu_refuses() {
    let (engine, notice) = match Engine::new(Renderer::Auto) {
        Ok((engine, notice)) if engine.gpu().is_some() => (engine, notice),
        _ if std::env::var_os("CI").is_some() => panic!("CI is set but there is no GPU adapter"),
        _ => {
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "NO GPU ADAPTER: skipped the GPU session test"
            );
            return;
        }
    };
    assert!(notice.is_none());
    let options = RenderOptions::default();
    let scene = smoke(1);
    let whole = render(&engine, &scene, &options).unwrap();
    assert_eq!(whole.renderer, Renderer::Gpu);
    let mut session = Session::new(&engine, scene, &options).unwrap();
    assert!(session.gpu_timings().is_some());
    session.add_samples(2, &|_| {}).unwrap();
    session.add_samples(2, &|_| {}).unwrap();
    assert_eq!(max_difference(&session.image().unwrap(), &whole.image), 0.0);

    // nine containers: more than the GPU's march takes; auto says so and the reference draws
    let crowded = smoke(9);
    let fallback = render(&engine, &crowded, &options).unwrap();
    assert_eq!(fallback.renderer, Renderer::Reference);
    let notice = fallback.notice.unwrap();
    assert!(
        notice.contains("rendering with the CPU reference"),
        "{notice}"
    );
    // asked for the GPU, the same scene is an error
    let (gpu_only, _) = Engine::new(Renderer::Gpu).unwrap();
    assert!(matches!(
        render(&gpu_only, &crowded, &options),
        Err(Error::Gpu(_))
    ));
}

/// A textured, lit smoke with a three-entry colour ramp (a ramp the atlas holds) and an opacity
/// ramp of one segment (one the shader evaluates from its values).
fn textured_smoke() -> Scene {
    const TEXT: &str = r#"
[render]
resolution = [24, 16]
spp = 2
[[container]]
generator = { kind = "s1_smoke", resolution = 12 }
[container.shading]
self_shadowing = true
color_input = "y_gradient"
color = [{ position = 0.0, value = [0.2, 0.4, 1.0] }, { position = 0.5, value = [1.0, 0.6, 0.3] }, { position = 1.0, value = [1.0, 1.0, 1.0] }]
opacity = [{ position = 0.1, value = 0.0 }, { position = 0.9, value = 1.0 }]
opacity_input_bias = 0.2
[container.shading.texture]
texture_type = "perlin"
opacity_texture = true
opacity_tex_gain = 0.5
[[light]]
type = "directional"
direction = [-1, -1, -0.5]
[[light]]
type = "point"
position = [0.6, 0.8, 0.4]
"#;
    let path = Path::new("textured.toml");
    SceneFile::parse(TEXT, path)
        .unwrap()
        .resolve(path, &NoFiles)
        .unwrap()
}

/// The GPU engine, or None with a loud note where there is no adapter (a failure with CI set).
fn gpu_engine(test: &str) -> Option<Engine> {
    match Engine::new(Renderer::Gpu) {
        Ok((engine, _)) => Some(engine),
        Err(_) if std::env::var_os("CI").is_some() => {
            panic!("CI is set but there is no GPU adapter")
        }
        Err(_) => {
            // straight to stderr: the test harness captures eprintln!
            let _ = writeln!(std::io::stderr(), "NO GPU ADAPTER: skipped {test}");
            None
        }
    }
}

#[test]
fn a_gpu_edit_of_values_compiles_nothing_and_renders_as_a_fresh_session() {
    let Some(engine) = gpu_engine("the GPU edit test") else {
        return;
    };
    let gpu = engine.gpu().unwrap();
    let options = RenderOptions::default();
    let scene = textured_smoke();
    let mut session = Session::new(&engine, scene.clone(), &options).unwrap();
    session.add_samples(2, &|_| {}).unwrap();
    let before = session.image().unwrap();
    let compiles = gpu.compiles();

    // edits of values only: a ramp entry, a light's intensity, a texture amplitude, a bias (off
    // zero: a bias of 0 is structure), the ambient light, a transparency, the camera
    type Edit = fn(&mut Scene);
    let edits: [(&str, Edit); 7] = [
        ("colour ramp", |s| {
            let c = &mut s.containers[0].shading.color;
            *c = nimbus_scene::ramp::Ramp::new(
                Vec::from(c.clone())
                    .into_iter()
                    .map(|mut e| {
                        e.value *= glam::Vec3::new(1.0, 0.5, 0.2);
                        e
                    })
                    .collect(),
            );
        }),
        ("light intensity", |s| s.lights[1].intensity = 3.0),
        ("texture amplitude", |s| {
            s.containers[0].shading.texture.amplitude = 0.3
        }),
        ("opacity bias", |s| {
            s.containers[0].shading.opacity_input_bias = 0.4
        }),
        ("ambient", |s| {
            s.containers[0].shading.ambient_brightness = 0.5
        }),
        ("transparency", |s| {
            s.containers[0].shading.transparency = [0.3, 0.5, 0.7]
        }),
        ("camera", |s| {
            s.camera.world_from_view =
                glam::DMat4::from_translation(glam::DVec3::new(0.2, 0.1, 0.0))
                    * s.camera.world_from_view
        }),
    ];
    let mut edited = scene;
    let mut last = before;
    for (what, edit) in edits {
        edit(&mut edited);
        session.set_scene(edited.clone()).unwrap();
        assert_eq!(session.samples(), 0, "{what}");
        session.add_samples(2, &|_| {}).unwrap();
        let image = session.image().unwrap();
        assert_eq!(gpu.compiles(), compiles, "{what} compiled something");
        assert!(
            max_difference(&image, &last) > 1e-3,
            "{what} changed nothing"
        );
        // what a session prepared afresh draws
        let fresh = render(&engine, &edited, &options).unwrap();
        assert!(
            max_difference(&image, &fresh.image) < 1e-6,
            "{what}: the edited session and a fresh one differ"
        );
        last = image;
    }

    // with a mesh: its material and its place are values too
    let sphere = |colour: glam::Vec3, x: f32| {
        nimbus_scene::mesh::uv_sphere(
            glam::Vec3::new(x, -0.1, 0.1),
            0.2,
            12,
            24,
            nimbus_scene::mesh::Material {
                color: colour,
                ..Default::default()
            },
        )
    };
    edited.meshes = vec![sphere(glam::Vec3::new(0.8, 0.2, 0.1), 0.2)];
    session.set_scene(edited.clone()).unwrap();
    session.add_samples(2, &|_| {}).unwrap();
    let with_mesh = gpu.compiles();
    for (colour, x) in [
        (glam::Vec3::new(0.1, 0.3, 0.9), 0.2),
        (glam::Vec3::ONE, -0.1),
    ] {
        edited.meshes = vec![sphere(colour, x)];
        session.set_scene(edited.clone()).unwrap();
        session.add_samples(2, &|_| {}).unwrap();
        assert_eq!(gpu.compiles(), with_mesh, "a mesh edit compiled something");
        let fresh = render(&engine, &edited, &options).unwrap();
        assert!(max_difference(&session.image().unwrap(), &fresh.image) < 1e-6);
    }
    // the split march (the fluid at half size, the surfaces at full size): the same
    let half = RenderOptions {
        fluid_scale: 0.5,
        ..options
    };
    let mut split = Session::new(&engine, edited.clone(), &half).unwrap();
    split.add_samples(2, &|_| {}).unwrap();
    let split_compiles = gpu.compiles();
    edited.meshes = vec![sphere(glam::Vec3::new(0.9, 0.9, 0.2), 0.05)];
    split.set_scene(edited.clone()).unwrap();
    split.add_samples(2, &|_| {}).unwrap();
    assert_eq!(gpu.compiles(), split_compiles, "a split mesh edit compiled");
    let fresh = render(&engine, &edited, &half).unwrap();
    assert!(max_difference(&split.image().unwrap(), &fresh.image) < 1e-6);

    // depth-map shadows: a camera edit moves the cascades and a mesh edit redraws the maps,
    // compiling nothing, and each renders as a fresh session does
    for l in &mut edited.lights {
        if l.kind != nimbus_scene::light::LightKind::Ambient {
            l.depth_map = Some(nimbus_scene::light::DepthMap::default());
        }
    }
    let mut mapped = Session::new(&engine, edited.clone(), &options).unwrap();
    mapped.add_samples(2, &|_| {}).unwrap();
    let map_compiles = gpu.compiles();
    edited.meshes = vec![sphere(glam::Vec3::new(0.9, 0.9, 0.2), 0.25)];
    edited.camera.world_from_view =
        glam::DMat4::from_translation(glam::DVec3::new(0.05, 0.02, 0.0))
            * edited.camera.world_from_view;
    mapped.set_scene(edited.clone()).unwrap();
    mapped.add_samples(2, &|_| {}).unwrap();
    assert_eq!(gpu.compiles(), map_compiles, "a depth-map edit compiled");
    let fresh = render(&engine, &edited, &options).unwrap();
    assert!(max_difference(&mapped.image().unwrap(), &fresh.image) < 1e-6);
    for l in &mut edited.lights {
        l.depth_map = None;
    }
    edited.meshes.clear();

    // a structural edit (another input for the colour ramp) compiles, and still draws right
    edited.containers[0].shading.color_input = nimbus_scene::shading::Input::Density;
    session.set_scene(edited.clone()).unwrap();
    session.add_samples(2, &|_| {}).unwrap();
    assert!(gpu.compiles() > compiles, "a new input compiled nothing");
    let fresh = render(&engine, &edited, &options).unwrap();
    assert!(max_difference(&session.image().unwrap(), &fresh.image) < 1e-6);
}

#[test]
fn a_mesh_over_the_gpus_texture_limit_falls_back_naming_its_triangles() {
    let (mut engine, _) = match Engine::new(Renderer::Auto) {
        Ok(e) if e.0.gpu().is_some() => e,
        _ => {
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "NO GPU ADAPTER: skipped the mesh limit test"
            );
            return;
        }
    };
    // an adapter whose 2D textures are 64 texels a side: the triangle table (96 bytes a
    // triangle, 64 rows of 64 texels of 16 bytes) holds 682 triangles
    if let Engine::Gpu { gpu, .. } = &mut engine {
        gpu.limits.max_texture_dimension_2d = 64;
    }
    let triangles = 64 * 64 * 16 / 96 + 1;
    let segments = 10u32;
    // two rings over (the poles' degenerate triangles may go)
    let rings = triangles / (2 * segments) + 2;
    let mut scene = smoke(1);
    scene.render.width = 8;
    scene.render.height = 6;
    scene.render.spp = 1;
    scene.meshes.push(nimbus_scene::mesh::uv_sphere(
        glam::Vec3::ZERO,
        0.3,
        rings,
        segments,
        Default::default(),
    ));
    let r = render(&engine, &scene, &RenderOptions::default()).unwrap();
    assert_eq!(r.renderer, Renderer::Reference);
    let notice = r.notice.unwrap();
    assert!(
        notice.contains("triangles of the scene's meshes"),
        "{notice}"
    );
    // within the limit the GPU renders it
    scene.meshes[0] = nimbus_scene::mesh::uv_sphere(
        glam::Vec3::ZERO,
        0.3,
        rings - 3,
        segments,
        Default::default(),
    );
    let r = render(&engine, &scene, &RenderOptions::default()).unwrap();
    assert_eq!(r.renderer, Renderer::Gpu, "{:?}", r.notice);
}

/// The splat preview (a billboard a voxel, unshadowed): an emission-only fire looks as the
/// march draws it, a lit smoke covers what the march covers (brighter: nothing shadows it), and
/// it draws in a fraction of the march's time.
#[test]
fn the_splat_preview_looks_like_the_march() {
    let Some(engine) = gpu_engine("the splat preview test") else {
        return;
    };
    let gpu = engine.gpu().unwrap();
    let example = |name: &str| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples")
            .join(name)
            .join("scene.toml");
        let mut file = SceneFile::read(&path).unwrap();
        file.render.resolution = [160, 120];
        file.render.spp = 1;
        let mut scene = file.resolve(&path, &NoFiles).unwrap();
        scene.render.jitter = false;
        scene
    };
    let options = RenderOptions {
        renderer: Renderer::Gpu,
        ..Default::default()
    };
    // the fire: emission only where it is bright
    let mut fire = example("fire");
    fire.lights.clear();
    for c in &mut fire.containers {
        c.shading.self_shadowing = false;
    }
    let marched = render(&engine, &fire, &options).unwrap().image;
    let splatted = nimbus_render::splat::preview(gpu, &fire).unwrap();
    let d = splatted.difference(&marched).unwrap();
    eprintln!("fire, splats vs the march: PSNR {:.2} dB", d.psnr);
    assert!(d.psnr > 29.0, "{:.2} dB", d.psnr);
    // the smoke: the same coverage
    let smoke = example("s1-smoke");
    let marched = render(&engine, &smoke, &options).unwrap().image;
    let splatted = nimbus_render::splat::preview(gpu, &smoke).unwrap();
    let coverage = |i: &nimbus_scene::image::Image| {
        i.pixels.iter().map(|p| f64::from(p[3])).sum::<f64>() / i.pixels.len() as f64
    };
    let (a, b) = (coverage(&splatted), coverage(&marched));
    eprintln!("smoke coverage: splats {a:.4}, march {b:.4}");
    assert!(b > 0.05 && (a - b).abs() < 0.05 * b, "{a} vs {b}");
    assert!(
        nimbus_render::splat::splats(&smoke).len() > 1000,
        "the smoke made few splats"
    );
}
