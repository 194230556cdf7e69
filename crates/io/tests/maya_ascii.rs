//! Tests of the Maya ASCII reader: the real example scenes in `$NIMBUS_SHARED_DATA/maya_ascii`
//! (without the variable those tests print a note and pass), scenes written here that set every
//! shading attribute by short and by long name, the file forms (ramps, ranges, continuations,
//! namespaces, units), and damaged input.

#![allow(
    clippy::excessive_precision,
    reason = "values are written with the digits the .ma files use"
)]

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use glam::{DMat4, DVec3, Vec3};
use nimbus_io::maya_ascii::{self, Channel, Contents, Error, Gradient, MayaScene, Method, Status};
use nimbus_scene::camera::{Camera, FilmFit};
use nimbus_scene::fluid::FluidShading;
use nimbus_scene::grid::Interpolation;
use nimbus_scene::light::{Light, LightKind};
use nimbus_scene::ramp::{Ramp, RampEntry, RampInterp};
use nimbus_scene::shading::{Decay, Dropoff, Input};
use nimbus_scene::transform::{RotateOrder, Transform};

mod common;

use common::LARGEST_ALLOCATION;

/// No test here legitimately allocates anything near this in one piece.
const ABSURD_ALLOCATION: usize = 64 << 20;

use common::shared;

const PATH: &str = "/scenes/test.ma";

fn parse(text: &str) -> MayaScene {
    match maya_ascii::parse(Path::new(PATH), text) {
        Ok(scene) => scene,
        Err(e) => panic!("{e}"),
    }
}

fn parse_err(text: &str) -> Error {
    match maya_ascii::parse(Path::new(PATH), text) {
        Ok(_) => panic!("parsed:\n{text}"),
        Err(e) => e,
    }
}

fn close(a: DMat4, b: DMat4) -> bool {
    a.abs_diff_eq(b, 1e-9)
}

fn entry3(position: f32, value: [f32; 3], interp: RampInterp) -> RampEntry<Vec3> {
    RampEntry {
        position,
        value: Vec3::from(value),
        interp,
    }
}

fn entry1(position: f32, value: f32, interp: RampInterp) -> RampEntry<f32> {
    RampEntry {
        position,
        value,
        interp,
    }
}

/// The statuses of `node`'s report lines whose attribute is `attr`.
fn status(scene: &MayaScene, node: &str, attr: &str) -> Vec<(Status, String)> {
    scene
        .report_for(node)
        .filter(|r| r.attribute == attr)
        .map(|r| (r.status, r.reason.clone()))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Real files.

/// The fluid names and attribute lists the README gives for each `.ma` file.
fn readme_fluids(root: &Path) -> Vec<(String, String, Vec<String>)> {
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let mut out = Vec::new();
    let mut file = None;
    for line in readme.lines() {
        if let Some(name) = line
            .strip_prefix("### `maya_ascii/")
            .and_then(|l| l.strip_suffix('`'))
        {
            file = Some(name.to_owned());
            continue;
        }
        if line.starts_with("### ") {
            file = None;
        }
        let Some(f) = &file else { continue };
        // "  - BillowyCloudsShape: 38 attrs: v rt vf ..."
        if let Some(rest) = line.trim_start().strip_prefix("- ")
            && let Some((name, attrs)) = rest.split_once(": ")
            && let Some((_, list)) = attrs.split_once("attrs: ")
        {
            out.push((
                f.clone(),
                name.to_owned(),
                list.split_whitespace().map(str::to_owned).collect(),
            ));
        }
    }
    out
}

/// Every `.ma` file in the folder is a case: it loads, every fluid in it has a report without
/// unparsed lines, and where the README lists a file's fluids with their attributes, those are the
/// fluids read and every listed attribute is accounted for. New files become cases, not failures.
#[test]
fn every_real_file_loads_with_the_readme_fluids() {
    let Some(root) = shared("every_real_file_loads_with_the_readme_fluids") else {
        return;
    };
    let expected = readme_fluids(&root);
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("maya_ascii"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ma"))
        .collect();
    files.sort();
    for (file, name, _) in &expected {
        assert!(
            files
                .iter()
                .any(|f| f.file_name().unwrap() == file.as_str()),
            "the README lists {name} in {file}, which is not in the folder"
        );
    }
    for path in &files {
        let scene = maya_ascii::read(path).unwrap_or_else(|e| panic!("{e}"));
        let file = path.file_name().unwrap().to_str().unwrap();
        for fluid in &scene.fluids {
            assert!(
                !scene
                    .report_for(&fluid.name)
                    .any(|r| r.status == Status::NotParsed),
                "{file}: {}",
                scene.report_text()
            );
            assert!(
                scene.report_for(&fluid.name).count() > 0,
                "{file}: {} has no report",
                fluid.name
            );
        }
        let wanted: Vec<&(String, String, Vec<String>)> =
            expected.iter().filter(|(f, _, _)| f == file).collect();
        if wanted.is_empty() {
            continue;
        }
        let names: Vec<&str> = scene.fluids.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names.len(), wanted.len(), "{file}: {names:?}");
        for (_, name, attrs) in wanted {
            let fluid = scene
                .fluid(name)
                .unwrap_or_else(|| panic!("{file}: no {name}"));
            // every attribute the README lists has a report line saying what happened to it
            for a in attrs {
                assert!(
                    scene
                        .report_for(name)
                        .any(|r| { r.attribute.split(['.', '[']).next() == Some(a.as_str()) }),
                    "{file}: {name}.{a} not in the report"
                );
            }
            let read = scene
                .report_for(name)
                .filter(|r| r.status == Status::Read)
                .count();
            let ignored = scene
                .report_for(name)
                .filter(|r| r.status == Status::Ignored)
                .count();
            assert!(
                read > 10 && ignored > 3,
                "{file}: {read} read, {ignored} ignored"
            );
            assert!(fluid.visible);
        }
        assert_eq!(scene.linear_unit, "cm");
        assert_eq!(scene.angle_unit, "deg");
        assert!(scene.render_camera.is_some(), "{file}");
        // unused nodes are listed
        assert!(
            scene.skipped.iter().any(|s| s.what.contains("lightLinker")),
            "{file}"
        );
    }
}

fn real(root: &Path, name: &str) -> MayaScene {
    maya_ascii::read(&root.join("maya_ascii").join(name)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn real_resolutions_dimensions_and_contents() {
    let Some(root) = shared("real_resolutions_dimensions_and_contents") else {
        return;
    };
    let clouds = real(&root, "BillowyClouds.ma");
    let f = clouds.fluid("BillowyCloudsShape").unwrap();
    assert_eq!(f.resolution, [50, 5, 60]);
    assert_eq!(f.dimensions, [50.0, 5.0, 60.0]);
    assert!(!f.is_2d);
    assert_eq!(f.transform, "BillowyClouds");
    assert_eq!(f.methods.density, Method::Gradient(Gradient::Constant));
    assert!(matches!(&f.contents, Contents::Static { gradients, .. }
        if gradients == &[(Channel::Density, Gradient::Constant)]));
    let grids = maya_ascii::contents_grids(f).unwrap();
    let density = grids.density.unwrap();
    assert_eq!(density.resolution().to_array(), [50, 5, 60]);
    assert_eq!(density.range(), (1.0, 1.0));
    // its texture is recorded
    let t = f.texture.as_ref().unwrap();
    assert!(t.opacity_texture && t.inflection);
    assert_eq!((t.texture_type, t.depth_max), (1, 4));
    assert_eq!(t.texture_scale, [2.0, 1.0, 1.0]);
    // the transform: t = (0, 0.767, 0), r = (−170.4, 0, 0)
    let expected = Transform {
        translate: [0.0, 0.76692186306582211, 0.0],
        rotate: [-170.40022407469863, 0.0, 0.0],
        ..Transform::default()
    }
    .matrix();
    assert!(
        close(f.world_from_local, expected),
        "{}",
        f.world_from_local
    );
    // the camera's up vector is the file's cameraView `.u`
    let cam = clouds.camera().unwrap();
    assert_eq!(cam.name, "BillowyCloudsCamShape");
    let up = cam.camera.world_from_view.transform_vector3(DVec3::Y);
    let file_up = DVec3::new(
        -0.19079275615011823,
        0.9003187714021933,
        -0.39118312088008944,
    );
    assert!((up - file_up).length() < 1e-9, "{up}");
    let eye = cam.camera.position();
    assert!(
        (eye - DVec3::new(21.649233874650122, 7.8447639776631766, 30.360146480621427)).length()
            < 1e-9
    );

    let flame = real(&root, "Flame.ma");
    let f = flame.fluid("flameShape").unwrap();
    assert_eq!((f.resolution, f.dimensions), ([30; 3], [10.0; 3]));
    assert_eq!(f.shading.render_interpolator, Interpolation::Smooth);
    assert_eq!(f.shading.quality, 5.0);
    assert!(matches!(f.contents, Contents::Empty { .. }));
    assert!(maya_ascii::contents_grids(f).is_none());
    assert!(
        status(&flame, "flameShape", "rin")
            .iter()
            .any(|(s, why)| *s == Status::Read && why.contains("smooth"))
    );

    let swirl = real(&root, "Swirl.ma");
    let f = swirl.fluid("fluidShape1").unwrap();
    assert!(f.is_2d);
    assert_eq!(
        (f.resolution, f.dimensions),
        ([60, 60, 1], [10.0, 10.0, 1.0])
    );
    // the only camera is not renderable and there is no persp: it is still the camera
    assert_eq!(swirl.camera().unwrap().name, "SwirlCamShape");
    assert!(!swirl.camera().unwrap().renderable);

    let blast = real(&root, "Blast.ma");
    let f = blast.fluid("BlastShape").unwrap();
    assert_eq!((f.resolution, f.dimensions), ([40; 3], [10.0; 3]));
    assert!(!f.shading.real_lights);
    assert_eq!(f.shading.directional_light, [0.5, 2.0, 0.5]);
    assert_eq!(f.shading.opacity_input, Input::CenterGradient);
    // every method off: renderable from its centre-gradient inputs, with no grid
    assert!(matches!(&f.contents, Contents::Static { gradients, .. } if gradients.is_empty()));
    // `Blast.sx` etc. come from animation curves, evaluated at time1.o = 10:
    // keys (3, 0.9) and (45, 1.1) → 0.9 + 0.2·7/42
    assert_eq!(blast.current_time, 10.0);
    let s = 0.9 + 0.2 * 7.0 / 42.0;
    assert!(close(
        f.world_from_local,
        DMat4::from_scale(DVec3::splat(s))
    ));
    // animated colorInputBias: keys (8, −0.477) → −0.477 after frame 8
    assert!((f.shading.color_input_bias - -0.477).abs() < 1e-6);
    let glow = status(&blast, "BlastShape", "gi");
    assert!(glow[0].1.contains("glow is a post-process"), "{glow:?}");
    // the camera is animated too: translateX keys (1, −6.033) and (60, −4.135)
    let cam = blast.camera().unwrap();
    let tx = -6.0334313048162835 + (-4.134529850498244 + 6.0334313048162835) * 9.0 / 59.0;
    assert!((cam.camera.position().x - tx).abs() < 1e-9);
    assert_eq!(cam.camera.near_clip, 0.01);
    assert_eq!(cam.camera.horizontal_film_aperture, 1.41732);
}

/// Blast's colour ramp, as the file's lines write it: `.cl[9..13]` out of order.
#[test]
fn real_ramp_matches_the_file_lines() {
    let Some(root) = shared("real_ramp_matches_the_file_lines") else {
        return;
    };
    let path = root.join("maya_ascii/Blast.ma");
    let text = std::fs::read_to_string(&path).unwrap();
    // collect `setAttr ".cl[N].clX" ...` lines by hand
    let mut entries: std::collections::BTreeMap<u32, (f32, [f32; 3], i64)> = Default::default();
    for line in text.lines() {
        let Some(rest) = line.trim().strip_prefix("setAttr \".cl[") else {
            continue;
        };
        let (index, rest) = rest.split_once(']').unwrap();
        let index: u32 = index.parse().unwrap();
        let words: Vec<&str> = rest.trim_end_matches(';').split_whitespace().collect();
        let e = entries.entry(index).or_default();
        match words[0] {
            ".clp\"" => e.0 = words[1].parse().unwrap(),
            ".clc\"" => {
                e.1 = [3, 4, 5].map(|k| words[k].parse().unwrap());
            }
            ".cli\"" => e.2 = words[1].parse().unwrap(),
            other => panic!("{other}"),
        }
    }
    assert_eq!(entries.len(), 5);
    assert_eq!(
        entries.keys().copied().collect::<Vec<_>>(),
        [9, 10, 11, 12, 13]
    );
    let mut expected: Vec<RampEntry<Vec3>> = entries
        .values()
        .map(|&(p, c, i)| entry3(p, c, RampInterp::from_maya(i).unwrap()))
        .collect();
    expected.sort_by(|a, b| a.position.total_cmp(&b.position));
    let scene = maya_ascii::read(&path).unwrap();
    let f = scene.fluid("BlastShape").unwrap();
    assert_eq!(f.shading.color.entries(), expected.as_slice());
    // the first entry by position is `.cl[13]` (0, black); the last `.cl[10]` (0.99286, white)
    assert_eq!(expected[0].position, 0.0);
    assert_eq!(expected[4].value, Vec3::ONE);

    // the packed opacity ramp of BillowyClouds: `.opa[1:3]` 1 1 1 0.19285715 0 1 0.26428571 0.48 1
    let clouds = real(&root, "BillowyClouds.ma");
    let f = clouds.fluid("BillowyCloudsShape").unwrap();
    assert_eq!(
        f.shading.opacity.entries(),
        [
            entry1(0.19285715, 0.0, RampInterp::Linear),
            entry1(0.26428571, 0.47999999, RampInterp::Linear),
            entry1(1.0, 1.0, RampInterp::Linear),
        ]
    );
    // Flame's incandescence: `.i[0]` and `.i[2]` only
    let flame = real(&root, "Flame.ma");
    let f = flame.fluid("flameShape").unwrap();
    assert_eq!(
        f.shading.incandescence.entries(),
        [
            entry3(
                0.65714287757873535,
                [15.0, 5.8312502, 2.7750001],
                RampInterp::Smooth
            ),
            entry3(1.0, [0.0; 3], RampInterp::Linear),
        ]
    );
}

// ---------------------------------------------------------------------------------------------
// Attribute mapping.

/// Every shading attribute with a non-default value: (short name, long name, setAttr tail).
/// An empty short name: Maya's short name is not known here, the long name serves both.
const SHADING: &[(&str, &str, &str)] = &[
    ("dsc", "densityScale", "0.9"),
    ("tmsc", "temperatureScale", "1.5"),
    ("fesc", "fuelScale", "2.5"),
    ("", "pressureScale", "0.7"),
    ("vsc", "velocityScale", "-type \"float3\" 2 3 4"),
    ("coi", "colorInput", "6"),
    ("cib", "colorInputBias", "0.25"),
    ("ili", "incandescenceInput", "7"),
    ("iib", "incandescenceInputBias", "-0.3"),
    ("opi", "opacityInput", "9"),
    ("oib", "opacityInputBias", "0.4"),
    ("t", "transparency", "-type \"float3\" 0.1 0.2 0.3"),
    ("dos", "dropoffShape", "4"),
    ("edr", "edgeDropoff", "0.2"),
    ("qua", "quality", "3"),
    ("rin", "renderInterpolator", "1"),
    ("ss", "selfShadowing", "yes"),
    ("shp", "shadowOpacity", "0.8"),
    ("", "shadowDiffusion", "0.3"),
    ("rl", "realLights", "no"),
    ("dl", "directionalLight", "-type \"float3\" 1 0 0"),
    ("lbrt", "lightBrightness", "2"),
    ("lco", "lightColor", "-type \"float3\" 1 0.5 0.25"),
    ("abrt", "ambientBrightness", "0.4"),
    ("ambc", "ambientColor", "-type \"float3\" 0.1 0.2 0.3"),
    ("csh", "castsShadows", "no"),
    ("rcsh", "receiveShadows", "off"),
    ("tty", "textureType", "3"),
    ("otx", "opacityTexture", "yes"),
    ("otxg", "opacityTexGain", "0.6"),
    ("ctx", "colorTexture", "on"),
    ("a", "amplitude", "0.8"),
    ("ra", "ratio", "0.5"),
    ("th", "threshold", "0.1"),
    ("fq", "frequency", "3"),
    ("fr", "frequencyRatio", "2.5"),
    ("dm", "depthMax", "4"),
    ("in", "inflection", "yes"),
    ("ivt", "invertTexture", "yes"),
    ("tti", "textureTime", "2.5"),
    ("zfc", "zoomFactor", "1.5"),
    ("txsc", "textureScale", "-type \"double3\" 1 2 3"),
    ("tor", "textureOrigin", "-type \"double3\" 0.5 0 -0.5"),
    ("imp", "implode", "0.3"),
    ("bd", "billowDensity", "0.7"),
    ("sp", "spottyness", "0.2"),
    ("sr", "sizeRand", "0.4"),
    ("rnd", "randomness", "0.9"),
    ("falo", "falloff", "3"),
    ("nw", "numWaves", "9"),
    ("cmet", "coordinateMethod", "1"),
    ("csd", "coordinateSpeed", "0.5"),
];

fn expected_shading() -> FluidShading {
    FluidShading {
        density_scale: 0.9,
        temperature_scale: 1.5,
        fuel_scale: 2.5,
        pressure_scale: 0.7,
        velocity_scale: [2.0, 3.0, 4.0],
        color: Ramp::new(vec![
            entry3(0.2, [1.0, 0.0, 0.0], RampInterp::Smooth),
            entry3(0.1, [0.0, 1.0, 0.0], RampInterp::None),
        ]),
        color_input: Input::Temperature,
        color_input_bias: 0.25,
        incandescence: Ramp::new(vec![entry3(0.5, [2.0, 1.0, 0.5], RampInterp::Spline)]),
        incandescence_input: Input::Fuel,
        incandescence_input_bias: -0.3,
        opacity: Ramp::new(vec![
            entry1(0.9, 0.1, RampInterp::Linear),
            entry1(0.1, 0.8, RampInterp::Smooth),
        ]),
        opacity_input: Input::Speed,
        opacity_input_bias: 0.4,
        transparency: [0.1, 0.2, 0.3],
        dropoff_shape: Dropoff::DoubleCone,
        edge_dropoff: 0.2,
        quality: 3.0,
        render_interpolator: Interpolation::Smooth,
        self_shadowing: true,
        shadow_opacity: 0.8,
        shadow_diffusion: 0.3,
        real_lights: false,
        directional_light: [1.0, 0.0, 0.0],
        light_brightness: 2.0,
        light_color: [1.0, 0.5, 0.25],
        ambient_brightness: 0.4,
        ambient_color: [0.1, 0.2, 0.3],
        casts_shadows: false,
        receive_shadows: false,
        texture: nimbus_scene::texture::Texture {
            texture_type: nimbus_scene::texture::TextureType::Wispy,
            opacity_texture: true,
            opacity_tex_gain: 0.6,
            color_texture: true,
            amplitude: 0.8,
            ratio: 0.5,
            threshold: 0.1,
            frequency: 3.0,
            frequency_ratio: 2.5,
            depth_max: 4,
            inflection: true,
            invert_texture: true,
            texture_time: nimbus_scene::frames::FrameExpr::Number(2.5),
            zoom_factor: 1.5,
            texture_scale: [1.0, 2.0, 3.0],
            texture_origin: [0.5, 0.0, -0.5],
            implode: 0.3,
            billow_density: 0.7,
            spottyness: 0.2,
            size_rand: 0.4,
            randomness: 0.9,
            falloff: nimbus_scene::texture::BillowFalloff::Bubble,
            num_waves: 9,
            coordinate_method: nimbus_scene::texture::CoordinateMethod::Grid,
            coordinate_speed: 0.5,
            ..Default::default()
        },
    }
}

fn mapping_scene() -> String {
    let mut ma = String::from(
        "//Maya ASCII 2016 scene\n\
         requires maya \"2016\";\n\
         currentUnit -l centimeter -a degree -t film;\n\
         createNode transform -s -n \"persp\";\n\
         createNode camera -s -n \"perspShape\" -p \"persp\";\n\
         createNode transform -n \"root\";\n\
         \tsetAttr \".t\" -type \"double3\" 1 2 3 ;\n\
         \tsetAttr \".r\" -type \"double3\" 0 90 0 ;\n\
         \tsetAttr \".s\" -type \"double3\" 2 2 2 ;\n\
         createNode transform -n \"child\" -p \"root\";\n\
         \tsetAttr \".t\" -type \"double3\" 0 0 5 ;\n\
         \tsetAttr \".r\" -type \"double3\" 30 45 60 ;\n\
         \tsetAttr \".ro\" 5;\n\
         createNode fluidShape -n \"shortShape\" -p \"child\";\n\
         \tsetAttr \".rw\" 20;\n\tsetAttr \".rh\" 30;\n\tsetAttr \".rd\" 40;\n\
         \tsetAttr \".dw\" 5;\n\tsetAttr \".dh\" 6;\n\tsetAttr \".dd\" 7;\n\
         \tsetAttr \".cl[0].clp\" 0.2;\n\
         \tsetAttr \".cl[0].clc\" -type \"float3\" 1 0 0 ;\n\
         \tsetAttr \".cl[0].cli\" 2;\n\
         \tsetAttr \".cl[3].clp\" 0.1;\n\
         \tsetAttr \".cl[3].clc\" -type \"float3\" 0 1 0 ;\n\
         \tsetAttr \".cl[3].cli\" 0;\n\
         \tsetAttr \".i[1].ip\" 0.5;\n\
         \tsetAttr \".i[1].ic\" -type \"float3\" 2 1 0.5 ;\n\
         \tsetAttr \".i[1].ii\" 3;\n\
         \tsetAttr -s 2 \".opa[0:1]\"  0.9 0.1 1 0.1 0.8 2;\n",
    );
    for (short, long, value) in SHADING {
        let name = if short.is_empty() { long } else { short };
        ma.push_str(&format!("\tsetAttr \".{name}\" {value};\n"));
    }
    ma.push_str(
        "createNode transform -n \"other\";\n\
         createNode fluidShape -n \"longShape\" -p \"other\";\n\
         \tsetAttr \".resolution\" -type \"long3\" 20 30 40 ;\n\
         \tsetAttr \".dimensions\" -type \"double3\" 5 6 7 ;\n\
         \tsetAttr \".color[3].color_Position\" 0.1;\n\
         \tsetAttr \".color[3].color_Color\" -type \"float3\" 0 1 0 ;\n\
         \tsetAttr \".color[3].color_Interp\" 0;\n\
         \tsetAttr \".color[0]\" 0.2 1 0 0 2;\n\
         \tsetAttr \".incandescence[1].incandescence_Position\" 0.5;\n\
         \tsetAttr \".incandescence[1].incandescence_ColorR\" 2;\n\
         \tsetAttr \".incandescence[1].incandescence_ColorG\" 1;\n\
         \tsetAttr \".incandescence[1].incandescence_ColorB\" 0.5;\n\
         \tsetAttr \".incandescence[1].incandescence_Interp\" 3;\n\
         \tsetAttr \".opacity[1].opacity_Position\" 0.1;\n\
         \tsetAttr \".opacity[1].opacity_FloatValue\" 0.8;\n\
         \tsetAttr \".opacity[1].opacity_Interp\" 2;\n\
         \tsetAttr \".opacity[0]\" 0.9 0.1 1;\n",
    );
    for (_, long, value) in SHADING {
        // compounds by their children here, to read those too
        let children = match *long {
            "velocityScale" => Some(["velocityScaleX", "velocityScaleY", "velocityScaleZ"]),
            "transparency" => Some(["transparencyR", "transparencyG", "transparencyB"]),
            "directionalLight" => Some([
                "directionalLightX",
                "directionalLightY",
                "directionalLightZ",
            ]),
            "lightColor" => Some(["lightColorR", "lightColorG", "lightColorB"]),
            "ambientColor" => Some(["ambientColorR", "ambientColorG", "ambientColorB"]),
            _ => None,
        };
        match children {
            Some(names) => {
                let values: Vec<&str> = value.split_whitespace().skip(2).collect();
                for (n, v) in names.iter().zip(values) {
                    ma.push_str(&format!("\tsetAttr \".{n}\" {v};\n"));
                }
            }
            None => ma.push_str(&format!("\tsetAttr \".{long}\" {value};\n")),
        }
    }
    ma.push_str(
        "createNode transform -n \"spot\";\n\
         \tsetAttr \".t\" -type \"double3\" 0 10 0 ;\n\
         \tsetAttr \".r\" -type \"double3\" -90 0 0 ;\n\
         createNode spotLight -n \"spotShape\" -p \"spot\";\n\
         \tsetAttr \".cl\" -type \"float3\" 1 0.5 0.25 ;\n\
         \tsetAttr \".in\" 3;\n\
         \tsetAttr \".de\" 2;\n\
         \tsetAttr \".ca\" 50;\n\
         \tsetAttr \".pa\" -5;\n\
         \tsetAttr \".dro\" 2;\n\
         \tsetAttr \".urs\" yes;\n\
         \tsetAttr \".dms\" yes;\n\
         \tsetAttr \".lr\" 0.25;\n\
         \tsetAttr \".shr\" 4;\n\
         \tsetAttr \".sc\" -type \"float3\" 0.2 0.1 0.3 ;\n\
         createNode transform -n \"cam\";\n\
         \tsetAttr \".t\" -type \"double3\" 0 0 20 ;\n\
         createNode camera -n \"camShape\" -p \"cam\";\n\
         \tsetAttr \".fl\" 50;\n\
         \tsetAttr \".hfa\" 1.5;\n\
         \tsetAttr \".vfa\" 1;\n\
         \tsetAttr \".ff\" 1;\n\
         \tsetAttr \".hfo\" 0.1;\n\
         \tsetAttr \".vfo\" -0.2;\n\
         \tsetAttr \".ncp\" 0.5;\n\
         \tsetAttr \".fcp\" 500;\n\
         \tsetAttr \".o\" yes;\n\
         \tsetAttr \".ow\" 12;\n",
    );
    ma
}

#[test]
fn every_shading_attribute_by_short_and_long_name() {
    let scene = parse(&mapping_scene());
    assert_eq!(scene.maya_version.as_deref(), Some("2016"));
    let expected = expected_shading();
    for name in ["shortShape", "longShape"] {
        let f = scene.fluid(name).unwrap();
        assert_eq!(f.shading, expected, "{name}");
        assert_eq!(f.resolution, [20, 30, 40], "{name}");
        assert_eq!(f.dimensions, [5.0, 6.0, 7.0], "{name}");
        let bad: Vec<String> = scene
            .report_for(name)
            .filter(|r| r.status != Status::Read && r.attribute != "(contents)")
            .map(|r| r.to_string())
            .collect();
        assert!(bad.is_empty(), "{bad:#?}");
    }
    assert_eq!(scene.fluid("longShape").unwrap().transform, "other");
}

#[test]
fn transform_with_rotate_order_and_parent() {
    let scene = parse(&mapping_scene());
    let root = Transform {
        translate: [1.0, 2.0, 3.0],
        rotate: [0.0, 90.0, 0.0],
        scale: [2.0; 3],
        ..Transform::default()
    };
    let child = Transform {
        translate: [0.0, 0.0, 5.0],
        rotate: [30.0, 45.0, 60.0],
        rotate_order: RotateOrder::Zyx,
        ..Transform::default()
    };
    let expected = root.matrix() * child.matrix();
    let f = scene.fluid("shortShape").unwrap();
    assert_eq!(f.transform, "child");
    assert!(
        close(f.world_from_local, expected),
        "{}",
        f.world_from_local
    );
    let t = scene.transforms.iter().find(|t| t.name == "child").unwrap();
    assert_eq!(t.parent.as_deref(), Some("root"));
    assert_eq!(t.rotate_order, RotateOrder::Zyx);
    assert!(close(t.world_from_local, expected));
    // the child's origin lands at root's T + R·S·(0, 0, 5): (1 + 10, 2, 3)
    let origin = f.world_from_local.transform_point3(DVec3::ZERO);
    assert!(
        (origin - DVec3::new(11.0, 2.0, 3.0)).length() < 1e-9,
        "{origin}"
    );
}

#[test]
fn spot_light_and_camera() {
    let scene = parse(&mapping_scene());
    assert_eq!(scene.lights.len(), 1);
    let l = &scene.lights[0];
    assert_eq!(
        (l.name.as_str(), l.transform.as_str()),
        ("spotShape", "spot")
    );
    let expected = Light {
        kind: LightKind::Spot,
        color: Vec3::new(1.0, 0.5, 0.25),
        intensity: 3.0,
        position: Vec3::new(0.0, 10.0, 0.0),
        direction: Vec3::NEG_Y,
        decay: Decay::Quadratic,
        cone_angle: 50f32.to_radians(),
        penumbra_angle: (-5f32).to_radians(),
        dropoff: 2.0,
        shadows: true,
        shadow_color: Vec3::new(0.2, 0.1, 0.3),
        // ray-traced shadows win over the depth map
        depth_map: None,
        size: 0.25,
        shadow_rays: 4,
    };
    assert!((l.light.direction - expected.direction).length() < 1e-6);
    assert!((l.light.shadow_color - expected.shadow_color).length() < 1e-6);
    assert!((l.light.position - expected.position).length() < 1e-6);
    assert!((l.light.cone_angle - expected.cone_angle).abs() < 1e-6);
    assert!((l.light.penumbra_angle - expected.penumbra_angle).abs() < 1e-6);
    assert_eq!(
        Light {
            direction: expected.direction,
            position: expected.position,
            cone_angle: expected.cone_angle,
            penumbra_angle: expected.penumbra_angle,
            ..l.light
        },
        expected
    );
    assert!(l.ray_trace_shadows && l.depth_map_shadows && l.visible);

    // persp is a default camera: camShape renders
    assert_eq!(scene.cameras.len(), 2);
    assert!(scene.cameras[0].default_camera);
    let cam = scene.camera().unwrap();
    assert_eq!(cam.name, "camShape");
    assert_eq!(
        cam.camera,
        Camera {
            focal_length: 50.0,
            horizontal_film_aperture: 1.5,
            vertical_film_aperture: 1.0,
            film_fit: FilmFit::Horizontal,
            horizontal_film_offset: 0.1,
            vertical_film_offset: -0.2,
            near_clip: 0.5,
            far_clip: 500.0,
            orthographic: true,
            orthographic_width: 12.0,
            world_from_view: DMat4::from_translation(DVec3::new(0.0, 0.0, 20.0)),
        }
    );
}

#[test]
fn render_camera_falls_back_to_persp() {
    let ma = "createNode transform -s -n \"persp\";\n\
              createNode camera -s -n \"perspShape\" -p \"persp\";\n\
              createNode transform -s -n \"top\";\n\
              createNode camera -s -n \"topShape\" -p \"top\";\n\
              \tsetAttr \".rnd\" no;\n\
              createNode transform -n \"shot\";\n\
              createNode camera -n \"shotShape\" -p \"shot\";\n\
              \tsetAttr \".rnd\" no;\n";
    let scene = parse(ma);
    assert_eq!(scene.camera().unwrap().name, "perspShape");
    assert_eq!(parse("requires maya \"2016\";").render_camera, None);
}

// ---------------------------------------------------------------------------------------------
// File forms.

#[test]
fn both_ramp_forms_and_multi_element_ranges() {
    let ma = "createNode fluidShape -n \"a\";\n\
              \tsetAttr -s 3 \".cl[0:2]\" 0 1 0 0 1 0.5 0 1 0 2 1 0 0 1 3;\n\
              \tsetAttr \".i[4].ip\" 0.25;\n\
              \tsetAttr \".i[4].ic\" -type \"float3\" 1 2 3;\n\
              \tsetAttr \".i[4].icg\" 5;\n\
              \tsetAttr -s 2 \".opa[7:8]\" 1 0 1 0 1 0;\n\
              createNode fluidShape -n \"b\";\n\
              \tsetAttr \".cl[0].clp\" 0;\n\
              \tsetAttr \".cl[0].clc\" -type \"float3\" 1 0 0;\n\
              \tsetAttr \".cl[0].cli\" 1;\n\
              \tsetAttr \".cl[1].clp\" 0.5;\n\
              \tsetAttr \".cl[1].clc\" -type \"float3\" 0 1 0;\n\
              \tsetAttr \".cl[1].cli\" 2;\n\
              \tsetAttr \".cl[2].clp\" 1;\n\
              \tsetAttr \".cl[2].clc\" -type \"float3\" 0 0 1;\n\
              \tsetAttr \".cl[2].cli\" 3;\n";
    let scene = parse(ma);
    let (a, b) = (scene.fluid("a").unwrap(), scene.fluid("b").unwrap());
    assert_eq!(a.shading.color, b.shading.color);
    assert_eq!(
        a.shading.color.entries(),
        [
            entry3(0.0, [1.0, 0.0, 0.0], RampInterp::Linear),
            entry3(0.5, [0.0, 1.0, 0.0], RampInterp::Smooth),
            entry3(1.0, [0.0, 0.0, 1.0], RampInterp::Spline),
        ]
    );
    assert_eq!(
        a.shading.incandescence.entries(),
        [entry3(0.25, [1.0, 5.0, 3.0], RampInterp::Linear)]
    );
    assert_eq!(
        a.shading.opacity.entries(),
        [
            entry1(0.0, 1.0, RampInterp::None),
            entry1(1.0, 0.0, RampInterp::Linear),
        ]
    );
    // b's ramps it does not set keep Maya's defaults
    assert_eq!(b.shading.opacity, FluidShading::default().opacity);
    // a range whose values do not fill it is not parsed, and changes nothing
    let scene = parse(
        "createNode fluidShape -n \"c\";\n\
         \tsetAttr -s 3 \".opa[0:2]\" 0 0 1 1 1;\n\
         \tsetAttr \".opa[0].opai\" 7;\n",
    );
    let c = scene.fluid("c").unwrap();
    assert_eq!(c.shading.opacity, FluidShading::default().opacity);
    let statuses: Vec<Status> = scene
        .report_for("c")
        .filter(|r| r.attribute.starts_with("opa"))
        .map(|r| r.status)
        .collect();
    assert_eq!(statuses, [Status::NotParsed, Status::NotParsed]);
}

#[test]
fn line_continuations_comments_and_strings() {
    let ma = "// comment; with a semicolon\n\
              /* block\n comment; */ createNode transform -n \"t\";\n\
              \tsetAttr \".t\" -type \"double3\" 1 \\\n 2 \\\r\n 3 ;\n\
              \tsetAttr \".notes\" -type \"string\" (\"a;b\\\"c\" \n + \"d\\\ne\");\n\
              createNode fluidShape -n \"f\" -p \"t\"; setAttr \".dsc\"\n\n 0.75;\n\
              fileInfo \"application\" \"maya\";\n";
    let scene = parse(ma);
    let t = &scene.transforms[0];
    assert_eq!(t.translate, [1.0, 2.0, 3.0]);
    let f = scene.fluid("f").unwrap();
    assert_eq!(f.shading.density_scale, 0.75);
    assert_eq!(f.line, 10);
    let line = scene
        .report_for("f")
        .find(|r| r.attribute == "dsc")
        .unwrap()
        .line;
    assert_eq!(line, 10);
    let notes = scene
        .report_for("t")
        .find(|r| r.attribute == "notes")
        .unwrap();
    assert_eq!((notes.line, notes.status), (7, Status::Ignored));
    assert_eq!(
        scene.file_info,
        [("application".to_owned(), "maya".to_owned())]
    );
}

/// The preamble and bookkeeping of a file written by a recent Maya.
#[test]
fn maya_2016_style_bookkeeping() {
    let ma = "//Maya ASCII 2016 scene\n\
              //Codeset: UTF-8\n\
              requires maya \"2016\";\n\
              requires -nodeType \"mentalrayFramebuffer\" -nodeType \"mentalrayOptions\" \"Mayatomr\" \"2016.0 - 3.13.1.2 \";\n\
              currentUnit -l centimeter -a degree -t film;\n\
              fileInfo \"osv\" \"Linux 3.10.0 x86_64\";\n\
              createNode transform -s -n \"persp\";\n\
              \trename -uid \"6A5A1B4F-4D2C-11E6-8B4C-9C5C8E8A1B2C\";\n\
              \tsetAttr \".v\" no;\n\
              \tsetAttr \".t\" -type \"double3\" 28 21 28 ;\n\
              createNode camera -s -n \"perspShape\" -p \"persp\";\n\
              \tsetAttr -k off \".v\" no;\n\
              \tsetAttr \".fl\" 34.999999999999993;\n\
              \tsetAttr \".hc\" -type \"string\" \"viewSet -p %camera\";\n\
              createNode transform -s -n \"top\";\n\
              createNode camera -s -n \"topShape\" -p \"top\";\n\
              \tsetAttr \".rnd\" no;\n\
              \tsetAttr \".o\" yes;\n\
              createNode transform -n \"fluid1\";\n\
              createNode fluidShape -n \"fluidShape1\" -p \"fluid1\";\n\
              \trename -uid \"11111111-2222-3333-4444-555555555555\";\n\
              \tsetAttr -k off \".v\";\n\
              \tsetAttr \".aal\" -type \"attributeAlias\" {\"detonate\",\"borderConnections[0]\"} ;\n\
              \tsetAttr \".dmt\" 3;\n\
              createNode script -n \"uiConfigurationScriptNode\";\n\
              \tsetAttr \".b\" -type \"string\" (\n\
              \t\t\"// Maya Mel UI Configuration File.\\n//\\nglobal string $gMainPane;\\nif (`paneLayout -exists $gMainPane`) {\\n\\t\\\"x\\\";\\n}\\n\"\n\
              \t\t+ \"setFocus `paneLayout -q -p1 $gMainPane`;\\n\");\n\
              \tsetAttr \".st\" 3;\n\
              select -ne :time1;\n\
              \tsetAttr \".o\" 1;\n\
              \tsetAttr \".unw\" 1;\n\
              select -ne :hardwareRenderingGlobals;\n\
              \tsetAttr \".otfna\" -type \"stringArray\" 2 \"NURBS Curves\" \"NURBS Surfaces\"  ;\n\
              \tsetAttr \".otfva\" -type \"Int32Array\" 2 0 1 ;\n\
              select -ne :renderPartition;\n\
              \tsetAttr -s 2 \".st\";\n\
              connectAttr \":time1.o\" \"fluidShape1.cti\";\n\
              relationship \"link\" \":lightLinker1\" \":initialShadingGroup.message\" \":defaultLightSet.message\";\n\
              connectAttr \"fluidShape1.iog\" \":initialShadingGroup.dsm\" -na;\n\
              dataStructure -fmt \"raw\" -as \"name=externalContentTable:string=node:string=key\";\n\
              // End of x.ma\n";
    let scene = parse(ma);
    assert_eq!(
        scene.plugins,
        [("Mayatomr".to_owned(), "2016.0 - 3.13.1.2 ".to_owned())]
    );
    let f = scene.fluid("fluidShape1").unwrap();
    assert_eq!(f.methods.density, Method::Gradient(Gradient::Constant));
    // persp is hidden and a default camera, top is not renderable: persp renders
    assert_eq!(scene.camera().unwrap().name, "perspShape");
    assert!(
        !scene.report.iter().any(|r| r.status == Status::NotParsed),
        "{}",
        scene.report_text()
    );
    // only the script node is reported as skipped: the commands are Maya's bookkeeping
    let skipped: Vec<String> = scene.skipped.iter().map(|s| s.to_string()).collect();
    assert_eq!(skipped.len(), 1, "{skipped:#?}");
    assert!(skipped[0].contains("uiConfigurationScriptNode") && skipped[0].contains("not run"));
}

#[test]
fn namespaces_and_plugs_with_node_names() {
    let ma = "createNode transform -n \"FireSmoke:Flame\";\n\
              \tsetAttr \".t\" -type \"double3\" 0 1 0;\n\
              createNode fluidShape -n \"FireSmoke:FlameShape\" -p \"FireSmoke:Flame\";\n\
              createNode transform -n \"elsewhere\";\n\
              setAttr \"FireSmoke:FlameShape.dsc\" 2;\n\
              setAttr \":FireSmoke:FlameShape.rw\" 12;\n\
              createNode animCurveTU -n \"FireSmoke:bias\";\n\
              \tsetAttr -s 2 \".ktv[0:1]\" 1 0 11 1;\n\
              connectAttr \"FireSmoke:bias.o\" \"FireSmoke:FlameShape.oib\";\n\
              select -ne :time1;\n\tsetAttr \".o\" 6;\n";
    let scene = parse(ma);
    let f = scene.fluid("FireSmoke:FlameShape").unwrap();
    assert_eq!(f.transform, "FireSmoke:Flame");
    assert_eq!(f.shading.density_scale, 2.0);
    assert_eq!(f.resolution, [12, 10, 10]);
    // frame 6, halfway between (1, 0) and (11, 1)
    assert_eq!(scene.current_time, 6.0);
    assert_eq!(f.shading.opacity_input_bias, 0.5);
    assert!(close(f.world_from_local, DMat4::from_translation(DVec3::Y)));
    assert_eq!(scene.connections.len(), 1);
    assert_eq!(scene.connections[0].source, "FireSmoke:bias");
    assert_eq!(scene.connections[0].destination_attr, "oib");
}

#[test]
fn current_unit_millimetres_and_radians() {
    let ma = "currentUnit -l millimeter -a radian -t film;\n\
              createNode transform -n \"t\";\n\
              \tsetAttr \".t\" -type \"double3\" 10 0 0;\n\
              \tsetAttr \".r\" -type \"double3\" 0 1.5707963267948966 0;\n\
              createNode spotLight -n \"s\" -p \"t\";\n\
              \tsetAttr \".ca\" 0.5;\n\
              \tsetAttr \".pa\" 0.1;\n";
    let scene = parse(ma);
    assert_eq!(
        (scene.linear_unit.as_str(), scene.angle_unit.as_str()),
        ("mm", "rad")
    );
    assert_eq!(scene.time_unit, "film");
    assert_eq!(scene.centimetres_per_unit(), 0.1);
    let t = &scene.transforms[0];
    assert!((t.rotate[1] - 90.0).abs() < 1e-12);
    // lengths stay in millimetres
    assert_eq!(t.translate, [10.0, 0.0, 0.0]);
    let l = &scene.lights[0].light;
    assert_eq!((l.cone_angle, l.penumbra_angle), (0.5, 0.1));
    // the light looks down its local −Z, turned 90° about Y: −X
    assert!(
        (l.direction - Vec3::NEG_X).length() < 1e-6,
        "{}",
        l.direction
    );
    // degrees by default
    let scene = parse("createNode spotLight -n \"s\";\n\tsetAttr \".ca\" 90;\n");
    assert!((scene.lights[0].light.cone_angle - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    assert_eq!(
        (scene.linear_unit.as_str(), scene.centimetres_per_unit()),
        ("cm", 1.0)
    );
}

#[test]
fn pivots_parent_command_and_inherits_transform() {
    let ma = "createNode transform -n \"a\";\n\
              \tsetAttr \".r\" -type \"double3\" 0 0 90;\n\
              \tsetAttr \".rp\" -type \"double3\" 1 0 0;\n\
              \tsetAttr \".sp\" -type \"double3\" 1 0 0;\n\
              \tsetAttr \".s\" -type \"double3\" 3 3 3;\n\
              createNode transform -n \"b\";\n\
              \tsetAttr \".tx\" 5;\n\
              createNode fluidShape -n \"fs\" -p \"b\";\n\
              parent -s -nc -r \"b\" \"a\";\n\
              createNode transform -n \"c\" -p \"a\";\n\
              \tsetAttr \".it\" no;\n\
              \tsetAttr \".ty\" 2;\n\
              createNode pointLight -n \"p\" -p \"c\";\n";
    let scene = parse(ma);
    let a = &scene.transforms[0];
    // the pivot stays where it is
    let pivot = a.local_matrix().transform_point3(DVec3::X);
    assert!((pivot - DVec3::X).length() < 1e-12, "{pivot}");
    let f = scene.fluid("fs").unwrap();
    assert_eq!(f.transform, "b");
    let b = scene.transforms.iter().find(|t| t.name == "b").unwrap();
    assert_eq!(b.parent.as_deref(), Some("a"));
    assert!(close(
        f.world_from_local,
        a.local_matrix() * b.local_matrix()
    ));
    // c does not inherit a's transform
    assert_eq!(scene.lights[0].light.position, Vec3::new(0.0, 2.0, 0.0));
}

#[test]
fn contents_static_values_gradients_and_cache() {
    let ma = "createNode fluidShape -n \"s\";\n\
              \tsetAttr \".res\" -type \"long3\" 2 2 1;\n\
              \tsetAttr \".dmt\" 1;\n\
              \tsetAttr \".density\" -type \"floatArray\" 4 0 0.25 0.5 1;\n\
              \tsetAttr \".tmet\" 3;\n\
              \tsetAttr \".tgr\" 4;\n\
              \tsetAttr \".vmt\" 0;\n\
              createNode fluidShape -n \"bad\";\n\
              \tsetAttr \".dmt\" 1;\n\
              \tsetAttr \".density\" -type \"doubleArray\" 3 1 2 3;\n\
              createNode fluidShape -n \"cached\";\n\
              createNode cacheFile -n \"cacheFile1\";\n\
              \tsetAttr \".cp\" -type \"string\" \"caches/fire\";\n\
              \tsetAttr \".cn\" -type \"string\" \"fireShape\";\n\
              \tsetAttr -s 2 \".ch\";\n\
              \tsetAttr \".ch[0]\" -type \"string\" \"fireShape_density\";\n\
              \tsetAttr \".ch[1]\" -type \"string\" \"fireShape_resolution\";\n\
              createNode cacheBlend -n \"cacheBlend1\";\n\
              connectAttr \"cacheFile1.ocd\" \"cacheBlend1.ic[0].vec\";\n\
              connectAttr \"cacheBlend1.ocd\" \"cached.inCache\";\n";
    let scene = parse(ma);
    let s = scene.fluid("s").unwrap();
    assert_eq!(s.methods.density, Method::StaticGrid);
    assert_eq!(s.methods.temperature, Method::Gradient(Gradient::NegX));
    let grids = maya_ascii::contents_grids(s).unwrap();
    assert_eq!(
        grids.density.as_ref().unwrap().data(),
        [0.0, 0.25, 0.5, 1.0]
    );
    // −X gradient at the voxel centres u.x = ¼, ¾
    assert_eq!(
        grids.temperature.as_ref().unwrap().data(),
        [0.25, 0.75, 0.25, 0.75]
    );
    assert!(grids.velocity.is_none());
    // a count that does not match the resolution is not parsed
    let bad = scene.fluid("bad").unwrap();
    assert!(matches!(bad.contents, Contents::Empty { .. }));
    assert_eq!(
        status(&scene, "bad", "density")[0].0,
        Status::NotParsed,
        "{}",
        scene.report_text()
    );
    let cached = scene.fluid("cached").unwrap();
    match &cached.contents {
        Contents::Cache(c) => {
            assert_eq!(c.xml, Path::new("/scenes/caches/fire/fireShape.xml"));
            assert_eq!(c.channel_prefix, "fireShape");
            assert_eq!(c.node, "cacheFile1");
        }
        other => panic!("{other:?}"),
    }
    assert!(maya_ascii::contents_grids(cached).is_none());
    // an absolute cache path stays, and without channels the prefix is the fluid's name
    let scene = parse(
        "createNode fluidShape -n \"ns:f\";\n\
         createNode cacheFile -n \"c\";\n\
         \tsetAttr \".cachePath\" -type \"string\" \"/abs/dir\";\n\
         \tsetAttr \".cacheName\" -type \"string\" \"f.xml\";\n\
         connectAttr \"c.ocd\" \"ns:f.inCache\";\n",
    );
    match &scene.fluids[0].contents {
        Contents::Cache(c) => {
            assert_eq!(c.xml, Path::new("/abs/dir/f.xml"));
            assert_eq!(c.channel_prefix, "ns_f");
        }
        other => panic!("{other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Bad input.

fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(_) => panic!("panicked on {what}"),
    }
}

#[test]
fn unbalanced_quotes_name_the_file_and_line() {
    let e = parse_err("requires maya \"2016\";\ncreateNode transform -n \"a;\nsetAttr \".t\" 1;\n");
    let text = e.to_string();
    assert!(
        text.starts_with("/scenes/test.ma:2: unterminated string"),
        "{text}"
    );
    assert!(matches!(e, Error::Syntax { line: 2, .. }));
    let e = parse_err("createNode transform -n \"a\";\nsetAttr \".t\" 1 \"");
    assert!(e.to_string().starts_with("/scenes/test.ma:2:"), "{e}");
    let e = parse_err("setAttr \".nts\" -type \"string\" (\"a\" + \"b\";\n");
    assert!(e.to_string().contains("unbalanced `(`"), "{e}");
}

#[test]
fn unterminated_statement_names_the_line() {
    let e =
        parse_err("createNode transform -n \"a\";\n\n  setAttr \".t\" -type \"double3\" 1 2 3\n");
    assert_eq!(
        e.to_string(),
        "/scenes/test.ma:3: unterminated statement: no `;` before the end of the file"
    );
}

#[test]
fn unknown_node_types_and_commands_are_skipped_and_reported() {
    let scene = parse(
        "createNode fooBarShape -n \"x\";\n\
         \tsetAttr \".dsc\" 3;\n\
         frobnicate -all 1 2;\n\
         file -rdi 1 -ns \"fx\" -rfn \"fxRN\" \"/lib/fx.ma\";\n\
         createNode fluidShape -n \"f\";\n\
         \tsetAttr \".zzz\" 3;\n\
         \tsetAttr \".dsc\" \"text\";\n\
         \tsetAttr \".coi\" 11;\n\
         \tsetAttr \".opa[x]\" 1 2 3;\n\
         setAttr \".dsc\" 1;\n",
    );
    let skipped: Vec<String> = scene.skipped.iter().map(|s| s.to_string()).collect();
    assert!(
        skipped
            .iter()
            .any(|s| s.contains("fooBarShape") && s.starts_with("line 1:")),
        "{skipped:?}"
    );
    assert!(
        skipped
            .iter()
            .any(|s| s.contains("frobnicate") && s.contains("unknown command"))
    );
    assert!(
        skipped
            .iter()
            .any(|s| s.contains("/lib/fx.ma") && s.contains("not loaded"))
    );
    // the unknown node's attribute is not mistaken for a fluid's
    assert_eq!(scene.fluids.len(), 1);
    let f = &scene.fluids[0];
    // only the file's last `.dsc` (on f, the current node) counts
    assert_eq!(f.shading.density_scale, 1.0);
    assert_eq!(status(&scene, "f", "zzz")[0].0, Status::Ignored);
    assert_eq!(status(&scene, "f", "dsc")[0].0, Status::NotParsed);
    let coi = status(&scene, "f", "coi");
    assert_eq!(coi[0].0, Status::NotParsed);
    assert!(coi[0].1.contains("11 is not a colorInput"), "{coi:?}");
    assert_eq!(status(&scene, "f", "opa[x]")[0].0, Status::NotParsed);
    // the last setAttr has a current node (f) again: it applies
    assert_eq!(status(&scene, "f", "dsc").len(), 2);
}

/// A little deterministic byte generator.
fn noise(seed: u64, n: usize) -> Vec<u8> {
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect()
}

#[test]
fn garbage_bytes_never_panic() {
    let alphabet = b"createNode setAttr fluidShape \".-;[]:0123456789 \"\n\t(){}+\\/*e";
    for seed in 0..300u64 {
        let raw = noise(seed, 64 + (seed as usize * 37) % 2000);
        // half pure noise, half noise drawn from MEL's characters
        let bytes: Vec<u8> = if seed % 2 == 0 {
            raw
        } else {
            raw.iter()
                .map(|b| alphabet[*b as usize % alphabet.len()])
                .collect()
        };
        let text = String::from_utf8_lossy(&bytes);
        let result = no_panic(&format!("noise seed {seed}"), || {
            maya_ascii::parse(Path::new(PATH), &text).map(|s| {
                for f in &s.fluids {
                    let _ = maya_ascii::contents_grids(f);
                }
                s.report_text()
            })
        });
        if let Err(e) = result {
            assert!(e.to_string().starts_with("/scenes/test.ma:"), "{e}");
        }
    }
}

#[test]
fn truncated_real_files_at_many_lengths() {
    let Some(root) = shared("truncated_real_files_at_many_lengths") else {
        return;
    };
    for name in ["BillowyClouds.ma", "Flame.ma", "Blast.ma", "Swirl.ma"] {
        let path = root.join("maya_ascii").join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        let (mut ok, mut err) = (0, 0);
        let lengths = (0..text.len())
            .step_by(5)
            .chain(text.len().saturating_sub(64)..text.len());
        for cut in lengths {
            let Some(part) = text.get(..cut) else {
                continue;
            };
            let result = no_panic(&format!("{name} cut at {cut}"), || {
                maya_ascii::parse(&path, part).map(|s| s.fluids.len())
            });
            match result {
                Ok(_) => ok += 1,
                Err(e) => {
                    err += 1;
                    let msg = e.to_string();
                    assert!(msg.starts_with(&format!("{}:", path.display())), "{msg}");
                    assert!(matches!(e, Error::Syntax { line, .. } if line >= 1));
                }
            }
        }
        assert!(ok > 10 && err > 100, "{name}: {ok} ok, {err} errors");
    }
}

#[test]
fn mutated_real_files_never_panic() {
    let Some(root) = shared("mutated_real_files_never_panic") else {
        return;
    };
    let pieces: [&[u8]; 12] = [
        b"\"",
        b";",
        b"(",
        b")",
        b"[",
        b"]",
        b":",
        b".",
        b"-s 99999999999 ",
        b"\\\n",
        b"/*",
        b" 4294967295",
    ];
    for (n, name) in ["BillowyClouds.ma", "Flame.ma", "Blast.ma", "Swirl.ma"]
        .iter()
        .enumerate()
    {
        let path = root.join("maya_ascii").join(name);
        let original = std::fs::read(&path).unwrap();
        for round in 0..250u64 {
            let r = noise(round * 4 + n as u64, 8);
            let mut bytes = original.clone();
            let at = (usize::from(r[0]) << 8 | usize::from(r[1])) * bytes.len() / 65536;
            match r[2] % 4 {
                0 => bytes[at] = r[3],
                1 => {
                    let piece = pieces[usize::from(r[3]) % pieces.len()];
                    bytes.splice(at..at, piece.iter().copied());
                }
                2 => {
                    let end = (at + usize::from(r[3])).min(bytes.len());
                    bytes.drain(at..end);
                }
                _ => {
                    // duplicate a stretch (repeated attributes, nodes, connections)
                    let end = (at + 40 * usize::from(r[3])).min(bytes.len());
                    let copy = bytes[at..end].to_vec();
                    bytes.splice(at..at, copy);
                }
            }
            let text = String::from_utf8_lossy(&bytes);
            let result = no_panic(&format!("{name} mutation {round}"), || {
                maya_ascii::parse(&path, &text).map(|s| {
                    for f in &s.fluids {
                        let _ = maya_ascii::contents_grids(f);
                    }
                    s.report_text().len()
                })
            });
            if let Err(e) = result {
                assert!(
                    e.to_string().starts_with(&format!("{}:", path.display())),
                    "{e}"
                );
            }
        }
    }
}

#[test]
fn absurd_size_hints_are_not_allocated() {
    let ma = "createNode fluidShape -n \"f\";\n\
              \tsetAttr -s 99999999999 \".opa\";\n\
              \tsetAttr -s 99999999999 \".opa[0:99999999998]\" 0 0 1;\n\
              \tsetAttr -s 4000000000 \".cl[0:3999999999]\" 0 1 1 1 1;\n\
              \tsetAttr \".density\" -type \"doubleArray\" 99999999999 1 2;\n\
              \tsetAttr \".velocity\" -type \"vectorArray\" 4000000000 1 2 3;\n\
              \tsetAttr -s 99999999999 -type \"float3\" \".t\" 0.5 0.5 0.5;\n\
              \tsetAttr -ch 99999999999 \".i[4294967295].ip\" 1;\n\
              \tsetAttr \".res\" -type \"long3\" 4000000000 4000000000 4000000000;\n\
              \tsetAttr \".dmt\" 3;\n\
              \tsetAttr \".tmet\" 1;\n\
              createNode fluidShape -n \"g\";\n\
              \tsetAttr \".res\" -type \"long3\" 4000000000 4000000000 4000000000;\n\
              \tsetAttr \".dmt\" 1;\n\
              \tsetAttr \".density\" -type \"floatArray\" 2 1 2;\n\
              \tsetAttr \".vmt\" 1;\n\
              \tsetAttr \".velocity\" -type \"floatArray\" 3 1 2 3;\n";
    let scene = no_panic("absurd sizes", || parse(ma));
    let f = scene.fluid("f").unwrap();
    assert_eq!(f.resolution, [4_000_000_000; 3]);
    assert_eq!(f.shading.transparency, [0.5; 3]);
    assert_eq!(f.shading.opacity, FluidShading::default().opacity);
    // one huge index is fine: it is a key, not a size
    assert_eq!(f.shading.incandescence.entries()[0].position, 1.0);
    for attr in [
        "opa[0:99999999998]",
        "cl[0:3999999999]",
        "density",
        "velocity",
    ] {
        assert_eq!(
            status(&scene, "f", attr)[0].0,
            Status::NotParsed,
            "{attr}: {}",
            scene.report_text()
        );
    }
    // the gradient is not built: too many voxels
    assert!(no_panic("huge gradient", || maya_ascii::contents_grids(f)).is_none());
    let g = scene.fluid("g").unwrap();
    assert!(maya_ascii::contents_grids(g).is_none());
    let largest = LARGEST_ALLOCATION.load(Ordering::Relaxed);
    assert!(
        largest < ABSURD_ALLOCATION,
        "largest allocation {largest} bytes"
    );
}

#[test]
fn missing_files_are_io_errors_naming_the_file() {
    let e = maya_ascii::read(Path::new("/no/such/scene.ma")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
    assert!(
        e.to_string()
            .starts_with("/no/such/scene.ma: cannot read the file"),
        "{e}"
    );
}

#[test]
fn maya_texture_defaults_are_the_models() {
    // one set of defaults: the raw Maya record's default is the model's, back and forth
    let raw = nimbus_io::maya_ascii::MayaTexture::default();
    assert_eq!(
        raw.texture(),
        Some(nimbus_scene::texture::Texture::default())
    );
}

/// A unit cube as Maya writes it: eight vertices, twelve edges, six four-sided faces given by
/// their edges (a negative edge −(e + 1) walked backwards), under a moved transform, with a
/// blinn through a shading group.
const CUBE: &str = r#"//Maya ASCII 2020 scene
requires maya "2020";
currentUnit -l centimeter -a degree -t film;
createNode transform -n "box";
	setAttr ".t" -type "double3" 0 2 0 ;
createNode mesh -n "boxShape" -p "box";
	setAttr -s 8 ".vt[0:7]"  -0.5 -0.5 0.5 0.5 -0.5 0.5 -0.5 0.5 0.5 0.5 0.5 0.5 -0.5 0.5 -0.5 0.5 0.5 -0.5
		 -0.5 -0.5 -0.5 0.5 -0.5 -0.5;
	setAttr -s 12 ".ed[0:11]"  0 1 0 2 3 0 4 5 0 6 7 0 0 2 0 1 3 0 2 4 0
		 3 5 0 4 6 0 5 7 0 6 0 0 7 1 0;
	setAttr -s 6 -ch 24 ".fc[0:5]" -type "polyFaces" 
		f 4 0 5 -2 -5
		mu 0 4 0 1 3 2
		f 4 1 7 -3 -7
		mu 0 4 2 3 5 4
		f 4 2 9 -4 -9
		mu 0 4 4 5 7 6
		f 4 3 11 -1 -11
		mu 0 4 6 7 9 8
		f 4 -12 -10 -8 -6
		mu 0 4 1 10 11 3
		f 4 10 4 6 8
		mu 0 4 12 0 2 13;
createNode blinn -n "shiny";
	setAttr ".c" -type "float3" 0.2 0.4 0.6 ;
	setAttr ".sc" -type "float3" 0.3 0.3 0.3 ;
createNode shadingEngine -n "shinySG";
connectAttr "shiny.oc" "shinySG.ss";
connectAttr "boxShape.iog" "shinySG.dsm" -na;
"#;

#[test]
fn polygon_meshes_are_read_with_their_materials() {
    let scene = parse(CUBE);
    assert_eq!(scene.meshes.len(), 1);
    let m = &scene.meshes[0];
    assert!(m.visible);
    assert_eq!(m.parts[0].triangles.len(), 12);
    assert_eq!(m.parts[0].material.name, "shiny");
    assert!((m.parts[0].material.color - glam::Vec3::new(0.2, 0.4, 0.6)).length() < 1e-6);
    assert!((m.parts[0].material.specular - glam::Vec3::splat(0.3)).length() < 1e-6);
    // every edge hard: faceted, each face's normal its own; placed by its transform
    let (lo, hi) = m.parts[0].bounds().unwrap();
    assert!(
        (lo - glam::Vec3::new(-0.5, 1.5, -0.5)).length() < 1e-6,
        "{lo}"
    );
    assert!(
        (hi - glam::Vec3::new(0.5, 2.5, 0.5)).length() < 1e-6,
        "{hi}"
    );
    for (t, tri) in m.parts[0].triangles.iter().enumerate() {
        let face = m.parts[0].face_normal(t);
        for &v in tri {
            assert!((m.parts[0].normals[v as usize] - face).length() < 1e-5);
        }
        // outward: the normal points away from the cube's centre
        let centre = tri
            .iter()
            .map(|&v| m.parts[0].positions[v as usize])
            .sum::<glam::Vec3>()
            / 3.0;
        assert!(face.dot(centre - glam::Vec3::new(0.0, 2.0, 0.0)) > 0.0);
    }
    // and the scene draws it, framed
    let file = std::env::temp_dir().join(format!("nimbus-cube-{}.ma", std::process::id()));
    std::fs::write(&file, CUBE).unwrap();
    let input = nimbus_io::scene::open(&file).unwrap();
    let scene = input
        .resolve(1, &Default::default(), &Default::default())
        .unwrap();
    let _ = std::fs::remove_file(&file);
    assert_eq!(scene.meshes.len(), 1);
}

/// Hard and smooth edges as Maya draws them: the vertices split along hard edges only, each
/// smoothing group's normal the mean of its faces'.
#[test]
fn mesh_normals_follow_hard_and_smooth_edges() {
    let edges = [
        (0, 1),
        (2, 3),
        (4, 5),
        (6, 7),
        (0, 2),
        (1, 3),
        (2, 4),
        (3, 5),
        (4, 6),
        (5, 7),
        (6, 0),
        (7, 1),
    ];
    let with = |smooth: &dyn Fn(usize) -> bool| {
        let ed: Vec<String> = edges
            .iter()
            .enumerate()
            .map(|(i, (a, b))| format!("{a} {b} {}", u8::from(smooth(i))))
            .collect();
        let text = CUBE.replace(
            "0 1 0 2 3 0 4 5 0 6 7 0 0 2 0 1 3 0 2 4 0\n\t\t 3 5 0 4 6 0 5 7 0 6 0 0 7 1 0",
            &ed.join(" "),
        );
        assert_ne!(text, CUBE);
        parse(&text).meshes[0].parts[0].clone()
    };
    // every edge smooth: eight vertices, each normal along its corner's diagonal
    let smooth = with(&|_| true);
    assert_eq!(smooth.positions.len(), 8);
    for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
        let diagonal = (*p - glam::Vec3::new(0.0, 2.0, 0.0)).normalize();
        assert!((*n - diagonal).length() < 1e-5, "{p} {n}");
    }
    // every edge hard: each face its own four vertices
    assert_eq!(with(&|_| false).positions.len(), 24);
    // the ring around the top face (y = 0.5: vertices 2, 3, 4, 5; edges 1, 2, 6, 7) hard: the
    // top's four corners split from the sides'
    let top = with(&|i| ![1, 2, 6, 7].contains(&i));
    assert_eq!(top.positions.len(), 12);
    let up = top
        .normals
        .iter()
        .filter(|n| (**n - glam::Vec3::Y).length() < 1e-5)
        .count();
    assert_eq!(up, 4, "{:?}", top.normals);
}

/// Faces assigned per object group (`instObjGroups[0].objectGroups[k]` with its component list)
/// take their group's material; the rest the shape's; each material one mesh.
#[test]
fn per_face_materials_come_from_object_groups() {
    let text = CUBE
        .replace(
            r#"connectAttr "boxShape.iog" "shinySG.dsm" -na;"#,
            r#"createNode lambert -n "red";
	setAttr ".c" -type "float3" 1 0 0 ;
createNode shadingEngine -n "redSG";
connectAttr "red.oc" "redSG.ss";
connectAttr "boxShape.iog" "shinySG.dsm" -na;
connectAttr "boxShape.iog.og[0]" "redSG.dsm" -na;"#,
        )
        .replace(
            r#"createNode mesh -n "boxShape" -p "box";"#,
            r#"createNode mesh -n "boxShape" -p "box";
	setAttr -s 1 ".iog[0].og";
	setAttr ".iog[0].og[0].gcl" -type "componentList" 2 "f[0:1]" "f[5]";"#,
        );
    let scene = parse(&text);
    let parts = &scene.meshes[0].parts;
    assert_eq!(
        parts.len(),
        2,
        "{:?}",
        parts.iter().map(|p| &p.name).collect::<Vec<_>>()
    );
    let red = parts.iter().find(|p| p.material.name == "red").unwrap();
    let shiny = parts.iter().find(|p| p.material.name == "shiny").unwrap();
    assert_eq!(red.triangles.len(), 6, "faces 0, 1 and 5");
    assert_eq!(shiny.triangles.len(), 6);
    assert_eq!(red.name, "boxShape:red");
    // a face range that is not one is an error naming the line
    // castsShadows / receiveShadows off reach every part
    let quiet = text.replace(
        r#"setAttr -s 1 ".iog[0].og";"#,
        "setAttr -s 1 \".iog[0].og\";\n\tsetAttr \".csh\" no;\n\tsetAttr \".rcsh\" off;",
    );
    let scene = parse(&quiet);
    assert!(
        scene.meshes[0]
            .parts
            .iter()
            .all(|p| !p.casts_shadows && !p.receives_shadows)
    );
    assert!(parts.iter().all(|p| p.casts_shadows && p.receives_shadows));
    let bad = text.replace(r#""f[5]""#, r#""f[x]""#);
    let scene = parse(&bad);
    assert!(scene.meshes.is_empty());
    // the real file made for this: a cube with a material per face
    if let Some(root) = shared("per_face_materials_come_from_object_groups") {
        let path = root.join("maya_ascii/mayausd_UsdExportDisplayColorTest.ma");
        let scene = maya_ascii::read(&path).unwrap();
        let cube = scene
            .meshes
            .iter()
            .find(|m| m.name == "UniquePerFaceCubeShape")
            .unwrap();
        assert_eq!(cube.parts.len(), 6);
        assert!(cube.parts.iter().all(|p| p.triangles.len() == 2));
        let mut colours: Vec<String> = cube
            .parts
            .iter()
            .map(|p| format!("{:?}", p.material.color))
            .collect();
        colours.sort();
        colours.dedup();
        assert_eq!(colours.len(), 6, "{colours:?}");
    }
}

#[test]
fn broken_polygon_meshes_are_reported_not_read() {
    // a face naming an edge that is not there, and a vertex range far past its values
    let bad_edge = CUBE.replace("f 4 10 4 6 8", "f 4 10 4 6 80");
    let scene = parse(&bad_edge);
    assert!(scene.meshes.is_empty());
    let r = scene
        .report
        .iter()
        .find(|r| r.node == "boxShape")
        .expect("a report line for the mesh");
    assert!(r.reason.contains("edge 80"), "{}", r.reason);
    let huge = CUBE.replace(".vt[0:7]", ".vt[0:4000000000]");
    let scene = parse(&huge);
    assert!(scene.meshes.is_empty());
    let r = scene.report.iter().find(|r| r.node == "boxShape").unwrap();
    assert!(r.reason.contains("values for"), "{}", r.reason);
}

#[test]
fn the_render_cameras_background_colour_is_the_background() {
    let text = r#"//Maya ASCII 2020 scene
requires maya "2020";
createNode transform -n "shotCam";
	setAttr ".t" -type "double3" 0 0 10 ;
createNode camera -n "shotCamShape" -p "shotCam";
	setAttr ".col" -type "float3" 0.2 0.3 0.4 ;
createNode transform -n "otherCam";
createNode camera -n "otherCamShape" -p "otherCam";
	setAttr ".rnd" no;
"#;
    let scene = parse(text);
    let shot = scene
        .cameras
        .iter()
        .find(|c| c.name == "shotCamShape")
        .unwrap();
    assert_eq!(shot.background, [0.2, 0.3, 0.4]);
    let file = std::env::temp_dir().join(format!("nimbus-bg-{}.ma", std::process::id()));
    std::fs::write(&file, text).unwrap();
    let input = nimbus_io::scene::open(&file).unwrap();
    let resolved = input
        .resolve(1, &Default::default(), &Default::default())
        .unwrap();
    assert_eq!(resolved.render.background, [0.2, 0.3, 0.4]);
    // through the other camera, its own (default black) background
    let other = nimbus_io::scene::Overrides {
        camera: Some("otherCam".into()),
        ..Default::default()
    };
    let resolved = input.resolve(1, &other, &Default::default()).unwrap();
    let _ = std::fs::remove_file(&file);
    assert_eq!(resolved.render.background, [0.0; 3]);
}

#[test]
fn depth_map_shadow_attributes() {
    let ma = "createNode transform -n \"sun\";\n\
              createNode directionalLight -n \"sunShape\" -p \"sun\";\n\
              \tsetAttr \".dms\" yes;\n\
              \tsetAttr \".dr\" 2048;\n\
              \tsetAttr \".df\" 3;\n\
              \tsetAttr \".db\" 0.01;\n\
              \tsetAttr \".lang\" 2;\n";
    let scene = parse(ma);
    let l = &scene.lights[0].light;
    assert!(l.shadows);
    assert_eq!(
        l.depth_map,
        Some(nimbus_scene::light::DepthMap {
            resolution: 2048,
            filter_size: 3,
            bias: 0.01,
            ..Default::default()
        })
    );
    assert!((l.size - 2f32.to_radians()).abs() < 1e-7);
    // out of range: not parsed, the report says why, the default stays
    for (attr, value) in [("dr", "0"), ("df", "2.5"), ("db", "-1"), ("shr", "100000")] {
        let bad = format!(
            "createNode directionalLight -n \"sunShape\";\n\tsetAttr \".{attr}\" {value};\n"
        );
        let scene = parse(&bad);
        let s = status(&scene, "sunShape", attr);
        assert_eq!(s[0].0, Status::NotParsed, "{attr}");
        assert!(s[0].1.contains("must be"), "{attr}: {}", s[0].1);
        assert_eq!(scene.lights[0].light.shadow_rays, 1);
    }
}

/// Maya's light linking: the lightLinker's link and ignore entries (as connectAttr and as
/// `relationship`) decide which lights light the fluid and the mesh; the scene carries it as
/// each container's and mesh's unlit_by.
#[test]
fn light_linker_decides_what_each_light_lights() {
    let ma = format!(
        "{CUBE}\
createNode transform -n \"puff\";
createNode fluidShape -n \"puffShape\" -p \"puff\";
\tsetAttr \".rw\" 4;\n\tsetAttr \".rh\" 4;\n\tsetAttr \".rd\" 4;
\tsetAttr \".dmt\" 0;\n\tsetAttr \".vmt\" 0;
createNode shadingEngine -n \"puffSG\";
connectAttr \"puffShape.iog\" \"puffSG.dsm\" -na;
createNode transform -n \"key\";
createNode directionalLight -n \"keyShape\" -p \"key\";
createNode transform -n \"rim\";
createNode pointLight -n \"rimShape\" -p \"rim\";
createNode transform -n \"fill\";
createNode spotLight -n \"fillShape\" -p \"fill\";
createNode lightLinker -n \"lightLinker1\";
connectAttr \"key.iog\" \":defaultLightSet.dsm\" -na;
connectAttr \"fillShape.iog\" \":defaultLightSet.dsm\" -na;
connectAttr \":defaultLightSet.msg\" \"lightLinker1.lnk[0].llnk\";
connectAttr \":initialShadingGroup.msg\" \"lightLinker1.lnk[0].olnk\";
connectAttr \":defaultLightSet.msg\" \"lightLinker1.lnk[1].llnk\";
connectAttr \"puffSG.msg\" \"lightLinker1.lnk[1].olnk\";
connectAttr \":defaultLightSet.msg\" \"lightLinker1.lnk[2].llnk\";
connectAttr \"shinySG.msg\" \"lightLinker1.lnk[2].olnk\";
connectAttr \"rimShape.msg\" \"lightLinker1.lnk[3].llnk\";
connectAttr \"box.msg\" \"lightLinker1.lnk[3].olnk\";
relationship \"ignore\" \":lightLinker1\" \"puffShape.message\" \"fillShape.message\";
"
    );
    let scene = parse(&ma);
    let unlinked = |light: &str| {
        scene
            .lights
            .iter()
            .find(|l| l.name == light)
            .unwrap()
            .unlinked
            .clone()
    };
    // key: in the default set, lights both; rim: not in it, linked to the box alone; fill: in
    // the default set, its link to the puff ignored
    assert!(
        unlinked("keyShape").is_empty(),
        "{:?}",
        unlinked("keyShape")
    );
    assert_eq!(unlinked("rimShape"), ["puffShape"]);
    assert_eq!(unlinked("fillShape"), ["puffShape"]);
    // the scene: the lights' indices in each container's and mesh's unlit_by
    let file = std::env::temp_dir().join(format!("nimbus-links-{}.ma", std::process::id()));
    std::fs::write(&file, &ma).unwrap();
    let input = nimbus_io::scene::open(&file).unwrap();
    let resolved = input
        .resolve(1, &Default::default(), &Default::default())
        .unwrap();
    let _ = std::fs::remove_file(&file);
    assert_eq!(resolved.containers[0].unlit_by, [1, 2]);
    assert!(resolved.meshes[0].unlit_by.is_empty());
    // the same file without its linker lights everything
    let plain = parse(&ma.replace("createNode lightLinker", "createNode unknown"));
    assert!(plain.lights.iter().all(|l| l.unlinked.is_empty()));
}

/// Every shared Maya scene links its lights to everything (Maya's defaults): nothing unlinked.
#[test]
fn shared_maya_scenes_link_every_light_to_everything() {
    let Some(root) = shared("shared_maya_scenes_link_every_light_to_everything") else {
        return;
    };
    for entry in std::fs::read_dir(&root).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("ma") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let scene = maya_ascii::parse(&path, &text).unwrap();
        for l in &scene.lights {
            assert!(
                l.unlinked.is_empty(),
                "{}: {} does not light {:?}",
                path.display(),
                l.name,
                l.unlinked
            );
        }
    }
}
