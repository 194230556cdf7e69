//! Every real file of the shared data set that nimbus renders is an image-agreement case: the GPU
//! path against the reference, run as a user runs them (`nimbus render --renderer gpu` and
//! `--renderer reference`, then `nimbus compare`). A file either renders on both or is refused by
//! both with the same message. Each measured file has its own floor a few dB under its PSNR
//! (docs/fidelity.md has the table and why each case is compared as it is); a file that is not
//! listed yet is held to 40 dB, so a new file in the folder is a new case, not a failure.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{nimbus, stderr};

/// Straight to the terminal: the harness captures eprintln!, and a skip must show.
fn say(message: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{message}");
}

/// How a file's two images are compared.
#[derive(Clone, Copy, Debug)]
enum Mode {
    /// Pixel centres and fixed march offsets: the same quadrature sample for sample.
    NoJitter,
    /// Jittered, this many samples per pixel on both sides: for optically dense media, where the
    /// unjittered quadrature itself is unstable (a 0.1 % change of the step changes the
    /// reference's own image by ~39 dB), so the converged images are what agree.
    Jittered(u32),
}

/// Files measured so far: (path under the data folder, floor in dB, mode).
const CASES: &[(&str, f64, Mode)] = &[
    ("vdb/blender_fluid_data_0001.vdb", 45.0, Mode::NoJitter),
    ("vdb/tinyvdbio_sphere-div1.vdb", 60.0, Mode::NoJitter),
    ("vdb/vpt_box.vdb", 52.0, Mode::NoJitter),
    (
        "vdb/vpt_wdas_cloud_sixteenth.vdb",
        40.0,
        Mode::Jittered(256),
    ),
    ("maya_ascii/Blast.ma", 48.0, Mode::NoJitter),
    ("maya_ascii/BillowyClouds.ma", 42.0, Mode::NoJitter),
    ("maya_ascii/Flame.ma", 60.0, Mode::NoJitter),
    ("maya_ascii/Swirl.ma", 60.0, Mode::NoJitter),
    ("maya_ascii/ocean_Destroyer.ma", 60.0, Mode::NoJitter),
    // eight cubes, no fluid: the surfaces, whose silhouettes f32 hit tests on each side may put
    // a pixel centre on either side of (53.1 dB)
    (
        "maya_ascii/mayausd_UsdExportDisplayColorTest.ma",
        50.0,
        Mode::NoJitter,
    ),
    // meshes alone: one unjittered sample puts a few edge pixels on either side of a triangle
    // edge in f32 (cornell_box 33.7 dB, TransmissionTest 31.6 dB, its 2048² checker minified with
    // no mipmaps flipping texels too), so the antialiased images are compared
    ("mesh/gltf/Box.glb", 60.0, Mode::NoJitter),
    (
        "mesh/gltf/BoxTextured/BoxTextured.gltf",
        80.0,
        Mode::NoJitter,
    ),
    (
        "mesh/gltf/AlphaBlendModeTest.glb",
        45.0,
        Mode::Jittered(256),
    ),
    ("mesh/gltf/TransmissionTest.glb", 42.0, Mode::Jittered(256)),
    ("mesh/obj/cornell_box.obj", 43.0, Mode::Jittered(256)),
    // one pixel on the key light's terminator, where a shadow ray grazing the next triangle is
    // blocked in f32 on one side and not on the other (73.2 dB; 107.8 dB before the key light
    // was turned onto the voxel lattice)
    ("mesh/obj/spot.obj", 70.0, Mode::NoJitter),
];

/// The floor for a file not measured yet.
const DEFAULT_FLOOR: f64 = 40.0;

/// The files of the folders whose formats nimbus renders (OpenVDB, Maya ASCII, glTF and OBJ
/// meshes), every level down, sorted.
fn renderable(data: &Path) -> Vec<PathBuf> {
    fn walk(dir: &Path, extensions: &[&str], out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for path in entries.map(|e| e.unwrap().path()) {
            if path.is_dir() {
                walk(&path, extensions, out);
            } else if path
                .extension()
                .is_some_and(|e| extensions.iter().any(|x| e == *x))
            {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    walk(&data.join("vdb"), &["vdb"], &mut files);
    walk(&data.join("maya_ascii"), &["ma"], &mut files);
    walk(&data.join("mesh"), &["gltf", "glb", "obj"], &mut files);
    files.sort();
    files
}

fn psnr(compare: &Output) -> f64 {
    let text = String::from_utf8_lossy(&compare.stdout);
    let line = text
        .lines()
        .find(|l| l.starts_with("psnr"))
        .unwrap_or_else(|| panic!("no psnr in `{text}`"));
    let value = line.split_whitespace().nth(1).unwrap();
    if value == "inf" {
        f64::INFINITY
    } else {
        value.parse().unwrap()
    }
}

#[test]
fn every_shared_file_renders_alike_on_gpu_and_reference() {
    let Some(data) = std::env::var_os("NIMBUS_SHARED_DATA").map(PathBuf::from) else {
        say(
            "NIMBUS_SHARED_DATA unset: skipped every_shared_file_renders_alike_on_gpu_and_reference",
        );
        return;
    };
    let gpu = nimbus(&["info", "--gpu"]);
    if !gpu.status.success() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but there is no GPU adapter: {}",
            stderr(&gpu)
        );
        say("NO GPU ADAPTER: skipped every_shared_file_renders_alike_on_gpu_and_reference");
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output/real_files");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut table = vec![
        "| file | mode | PSNR | floor |".to_owned(),
        "|---|---|---|---|".into(),
    ];
    let mut failures = Vec::new();
    for file in renderable(&data) {
        let name = file
            .strip_prefix(&data)
            .unwrap()
            .to_str()
            .unwrap()
            .to_owned();
        let (floor, mode) = CASES
            .iter()
            .find(|(f, _, _)| *f == name)
            .map_or((DEFAULT_FLOOR, Mode::NoJitter), |&(_, floor, mode)| {
                (floor, mode)
            });
        let stem = name.replace('/', "_");
        let render = |renderer: &str| {
            let out = dir.join(format!("{stem}.{renderer}.exr"));
            let mut args = vec![
                "render".to_owned(),
                file.to_str().unwrap().to_owned(),
                "--renderer".into(),
                renderer.into(),
                "--res".into(),
                "160x120".into(),
                "-o".into(),
                out.to_str().unwrap().to_owned(),
            ];
            match mode {
                Mode::NoJitter => args.extend(["--no-jitter".into(), "--spp".into(), "1".into()]),
                Mode::Jittered(spp) => args.extend(["--spp".into(), spp.to_string()]),
            }
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            (nimbus(&args), out)
        };
        let (reference, ref_out) = render("reference");
        let (gpu, gpu_out) = render("gpu");
        if !reference.status.success() {
            // refused (a level set, ...): the GPU path refuses it for the same reason
            let why = stderr(&reference);
            assert!(
                !gpu.status.success(),
                "{name}: the GPU rendered what the reference refused: {why}"
            );
            let first = |s: &str| s.lines().last().unwrap_or("").to_owned();
            assert_eq!(first(&why), first(&stderr(&gpu)), "{name}");
            table.push(format!("| {name} | refused | — | — |"));
            continue;
        }
        assert!(gpu.status.success(), "{name}: {}", stderr(&gpu));
        let diff = dir.join(format!("{stem}.diff.png"));
        let compare = nimbus(&[
            "compare",
            gpu_out.to_str().unwrap(),
            ref_out.to_str().unwrap(),
            "--diff",
            diff.to_str().unwrap(),
        ]);
        assert!(compare.status.success(), "{name}: {}", stderr(&compare));
        let p = psnr(&compare);
        table.push(format!("| {name} | {mode:?} | {p:.1} dB | {floor} dB |"));
        if p < floor {
            failures.push(format!(
                "{name}: {p:.2} dB < {floor} dB (images in {})",
                dir.display()
            ));
        }
    }
    say(&table.join("\n"));
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A damaged tree whose root child has moved far away (what a few overwritten bytes early in a
/// file can do, while the header and `nimbus info` look the same) declares a huge, almost empty
/// box. Within the dense limit it renders: the GPU refuses a texture that wide, auto falls back to
/// the reference, and the reference skips the empty bricks on every ray. Past the limit it is
/// refused with the file's name. Never a hang, a panic or an out-of-memory kill.
#[test]
fn a_root_child_moved_far_away_renders_or_is_refused() {
    let Some(data) = std::env::var_os("NIMBUS_SHARED_DATA").map(PathBuf::from) else {
        say("NIMBUS_SHARED_DATA unset: skipped a_root_child_moved_far_away_renders_or_is_refused");
        return;
    };
    let bytes = std::fs::read(data.join("vdb/vpt_box.vdb")).unwrap();
    // the box's voxels span [-10, 10]: its root children sit at the octants around 0, one of
    // them at (-4096, -4096, -4096), a pattern the file holds once
    let at = |x: i32, y: i32, z: i32| [x, y, z].iter().flat_map(|v| v.to_le_bytes()).collect();
    let child: Vec<u8> = at(-4096, -4096, -4096);
    let found: Vec<usize> = (0..bytes.len() - 12)
        .filter(|&i| bytes[i..i + 12] == child[..])
        .collect();
    assert_eq!(found.len(), 1, "the root child origin is not where it was");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output/far_child");
    std::fs::create_dir_all(&dir).unwrap();
    let moved = |name: &str, x: i32| {
        let mut damaged = bytes.clone();
        damaged[found[0]..found[0] + 12].copy_from_slice(&at(x, -4096, -4096));
        let path = dir.join(name);
        std::fs::write(&path, damaged).unwrap();
        path
    };
    // 64 root nodes away: a 266,261 × 21 × 21 box, 117 M voxels, 3 filled corners of it
    let near = moved("near.vdb", -4096 - (64 << 12));
    let out = dir.join("near.png");
    for renderer in ["auto", "reference"] {
        let o = nimbus(&[
            "render",
            near.to_str().unwrap(),
            "--renderer",
            renderer,
            "--res",
            "32x24",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{renderer}: {}", stderr(&o));
    }
    // 4096 root nodes away: a 16.8 M × 21 × 21 box, past the dense limit (2^30 values)
    let far = moved("far.vdb", -4096 - (4096 << 12));
    let o = nimbus(&["render", far.to_str().unwrap(), "--res", "32x24"]);
    let message = stderr(&o);
    assert!(!o.status.success(), "{message}");
    assert!(
        message.contains(far.to_str().unwrap()) && message.contains("1073741824"),
        "{message}"
    );
}

/// A textured glTF model of the shared data in smoke (issue 11's "textured glTF model in
/// smoke"), GPU against the reference, unjittered: the smoke composited over the colour-mapped
/// box; the smoke shadows the box (exactly on both) and the box shadows the smoke (through the
/// light cache on the GPU: 38.9 dB, 50.1 before meshes shadowed fluids).
#[test]
fn a_textured_gltf_model_in_smoke_renders_alike() {
    let Some(data) = std::env::var_os("NIMBUS_SHARED_DATA").map(PathBuf::from) else {
        say("NIMBUS_SHARED_DATA unset: skipped a_textured_gltf_model_in_smoke_renders_alike");
        return;
    };
    if !nimbus(&["info", "--gpu"]).status.success() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but there is no GPU adapter"
        );
        say("NO GPU ADAPTER: skipped a_textured_gltf_model_in_smoke_renders_alike");
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output/textured_smoke");
    std::fs::create_dir_all(&dir).unwrap();
    let model = data.join("mesh/gltf/BoxTextured/BoxTextured.gltf");
    let scene = format!(
        r#"[render]
resolution = [160, 120]
background = [0.05, 0.05, 0.08]
[camera]
eye = [1.3, 0.5, 1.8]
target = [0, -0.1, 0]
[[container]]
generator = {{ kind = "smoke_plume", resolution = 40 }}
[container.shading]
density_scale = 4.0
self_shadowing = true
[[mesh]]
file = "{}"
scale = [0.3, 0.3, 0.3]
translate = [0.0, -0.2, 0.05]
[[light]]
type = "spot"
position = [-1.0, 1.5, 1.0]
target = [0, 0, 0]
cone_angle = 50
intensity = 2.5
[[light]]
type = "ambient"
intensity = 0.15
"#,
        model.display()
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let render = |renderer: &str| {
        let out = dir.join(format!("{renderer}.exr"));
        let r = nimbus(&[
            "render",
            path.to_str().unwrap(),
            "--renderer",
            renderer,
            "--no-jitter",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{renderer}: {}", stderr(&r));
        out
    };
    let (gpu, reference) = (render("gpu"), render("reference"));
    let compare = nimbus(&[
        "compare",
        gpu.to_str().unwrap(),
        reference.to_str().unwrap(),
    ]);
    let p = psnr(&compare);
    say(&format!(
        "textured glTF model in smoke: {p:.1} dB (floor 35)"
    ));
    assert!(p >= 35.0, "{p} dB < 35 dB (images in {})", dir.display());
}
