//! The `nimbus` binary as a user runs it: exit status, messages on stderr, files left behind.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{nimbus, stderr};

/// A fresh folder under target/test-output for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../target/test-output/cli")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn shared(test: &str) -> Option<PathBuf> {
    match std::env::var_os("NIMBUS_SHARED_DATA") {
        Some(d) => Some(PathBuf::from(d)),
        None => {
            {
                // straight to the terminal: the test harness captures eprintln!, and a skip must show
                use std::io::Write as _;
                let _ = writeln!(
                    std::io::stderr(),
                    "NIMBUS_SHARED_DATA unset: skipped {test}"
                );
            }
            None
        }
    }
}

/// A failed command: status 1, an error naming `needle`, no panic, and nothing left in `dir`
/// but the inputs.
fn assert_fails(o: &Output, needles: &[&str], dir: &Path, inputs: usize) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "status; stderr: {err}");
    assert!(
        err.starts_with("error: ") || err.starts_with("error:"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    for needle in needles {
        assert!(err.contains(needle), "stderr lacks `{needle}`: {err}");
    }
    let left = std::fs::read_dir(dir).unwrap().count();
    assert_eq!(
        left,
        inputs,
        "a failed render left files in {}",
        dir.display()
    );
}

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
        .join("scene.toml")
        .to_string_lossy()
        .into_owned()
}

#[test]
fn every_example_renders() {
    let dir = scratch("every_example_renders");
    // every folder of examples/ with a scene.toml, whatever it holds
    let root = std::path::Path::new(&example("fire"))
        .parent()
        .and_then(|p| p.parent())
        .unwrap()
        .to_owned();
    let mut names: Vec<String> = std::fs::read_dir(&root)
        .unwrap()
        .flatten()
        .filter(|e| e.path().join("scene.toml").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() >= 5, "{names:?}");
    for name in &names {
        let out = dir.join(format!("{name}.png"));
        let o = nimbus(&[
            "render",
            &example(name),
            "-o",
            out.to_str().unwrap(),
            "--res",
            "64x48",
            "--spp",
            "1",
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(out.is_file());
        // stderr holds nimbus's own lines only (Mesa's device-select layer is kept quiet)
        assert!(!stderr(&o).contains("XDG_RUNTIME_DIR"), "{}", stderr(&o));
    }
}

#[test]
fn exr_output_carries_what_verbose_prints() {
    let dir = scratch("exr_output_carries_what_verbose_prints");
    let out = dir.join("f.exr");
    let o = nimbus(&[
        "render",
        &example("fire"),
        "-o",
        out.to_str().unwrap(),
        "--res",
        "40x30",
        "--spp",
        "2",
        "--verbose",
        "--seed",
        "9",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let printed = String::from_utf8(o.stdout).unwrap();
    let settings: toml::Table = toml::from_str(&printed).expect("--verbose prints TOML");
    assert_eq!(settings["render"]["spp"].as_integer(), Some(2));
    assert_eq!(settings["render"]["seed"].as_integer(), Some(9));
    assert_eq!(
        settings["render"]["resolution"].as_array().unwrap().len(),
        2
    );
    let image = nimbus_io::image::read(&out).unwrap();
    assert_eq!((image.width, image.height), (40, 30));
}

#[test]
fn compare_prints_metrics_and_writes_a_difference_image() {
    let dir = scratch("compare_prints_metrics");
    let (a, b, d) = (dir.join("a.exr"), dir.join("b.exr"), dir.join("d.png"));
    for (path, seed) in [(&a, "1"), (&b, "2")] {
        let o = nimbus(&[
            "render",
            &example("s1a-emission"),
            "-o",
            path.to_str().unwrap(),
            "--res",
            "32x24",
            "--seed",
            seed,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = nimbus(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--diff",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    for key in ["psnr", "rmse", "mean abs", "max abs"] {
        assert!(text.contains(key), "{text}");
    }
    assert!(d.is_file());
    // different sizes are an error naming both files
    let small = dir.join("small.exr");
    let o = nimbus(&[
        "render",
        &example("s1a-emission"),
        "-o",
        small.to_str().unwrap(),
        "--res",
        "8x8",
    ]);
    assert!(o.status.success());
    let o = nimbus(&["compare", a.to_str().unwrap(), small.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("small.exr"));
}

#[test]
fn broken_scene_files_name_the_file_and_the_problem() {
    let dir = scratch("broken_scene_files");
    let cases = [
        (
            "unknown-key.toml",
            "[[container]]\ngenerator = { kind = \"s1_smoke\", resolution = 8 }\n[container.shading]\nopacity_inptu = \"density\"\n",
            "opacity_inptu",
        ),
        ("syntax.toml", "[render\nspp = 2\n", "syntax.toml"),
        (
            "bad-enum.toml",
            "[[container]]\ngenerator = { kind = \"s1_smoke\" }\n[container.shading]\ndropoff_shape = \"star\"\n",
            "star",
        ),
        (
            "missing-file.toml",
            "[[container]]\nname = \"smoke\"\nfile = \"nowhere.vdb\"\n",
            "nowhere.vdb",
        ),
        (
            "bad-value.toml",
            "[render]\nresolution = [0, 5]\n",
            "resolution",
        ),
        (
            "no-source.toml",
            "[[container]]\nname = \"empty\"\n",
            "needs a `file` or a `generator`",
        ),
        ("wrong-type.toml", "[render]\nspp = \"many\"\n", "spp"),
    ];
    for (name, text, _) in cases {
        std::fs::write(dir.join(name), text).unwrap();
    }
    for (name, _, needle) in cases {
        let scene = dir.join(name);
        let out = dir.join("out.png");
        let o = nimbus(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_fails(&o, &[name, needle], &dir, cases.len());
    }
    // a missing scene file and an output format nimbus does not write
    let o = nimbus(&[
        "render",
        dir.join("absent.toml").to_str().unwrap(),
        "-o",
        dir.join("o.png").to_str().unwrap(),
    ]);
    assert_fails(&o, &["absent.toml"], &dir, cases.len());
    let o = nimbus(&[
        "render",
        &example("fire"),
        "-o",
        dir.join("o.jpg").to_str().unwrap(),
    ]);
    assert_fails(&o, &["o.jpg", ".png or .exr"], &dir, cases.len());
}

#[test]
fn every_shared_vdb_renders_or_is_refused_with_a_reason() {
    let Some(data) = shared("every_shared_vdb_renders_or_is_refused_with_a_reason") else {
        return;
    };
    let dir = scratch("every_shared_vdb_renders");
    let mut files: Vec<_> = std::fs::read_dir(data.join("vdb"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vdb"))
        .collect();
    files.sort();
    assert!(files.len() >= 5);
    for file in files {
        let out = dir.join(file.with_extension("png").file_name().unwrap());
        let o = nimbus(&[
            "render",
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--res",
            "80x60",
        ]);
        let info = nimbus(&["info", file.to_str().unwrap()]);
        assert!(
            info.status.success(),
            "info {}: {}",
            file.display(),
            stderr(&info)
        );
        let listing = String::from_utf8(info.stdout).unwrap();
        assert!(
            listing.contains("grid `") && listing.contains("voxel size"),
            "{listing}"
        );
        let classes: Vec<&str> = listing
            .lines()
            .filter_map(|l| l.trim().strip_prefix("class"))
            .map(str::trim)
            .collect();
        if classes.iter().all(|c| c.starts_with("level set")) {
            assert_eq!(o.status.code(), Some(1));
            assert!(stderr(&o).contains("is a level set"), "{}", stderr(&o));
            assert!(!out.exists());
        } else {
            assert!(o.status.success(), "{}: {}", file.display(), stderr(&o));
            assert!(out.is_file());
        }
    }
}

#[test]
fn damaged_vdb_files_fail_cleanly() {
    let Some(data) = shared("damaged_vdb_files_fail_cleanly") else {
        return;
    };
    let dir = scratch("damaged_vdb_files");
    let original = std::fs::read(data.join("vdb/vpt_box.vdb")).unwrap();
    let mut flipped = original.clone();
    for i in (200..flipped.len()).step_by(97) {
        flipped[i] ^= 0x5a;
    }
    let mut absurd = original.clone();
    // just past the header (magic, file and library versions, offsets flag, uuid): the file
    // metadata's first count or length becomes 2³¹ − 1
    absurd[8 + 4 + 4 + 4 + 1 + 36 + 4..][..4].copy_from_slice(&[0xff, 0xff, 0xff, 0x7f]);
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated.vdb", original[..original.len() / 2].to_vec()),
        ("header-only.vdb", original[..40].to_vec()),
        ("zeros.vdb", vec![0; original.len()]),
        ("flipped.vdb", flipped),
        ("absurd.vdb", absurd),
        ("empty.vdb", Vec::new()),
    ];
    for (name, bytes) in &cases {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    for (name, _) in &cases {
        let input = dir.join(name);
        let out = dir.join("out.png");
        let o = nimbus(&[
            "render",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--res",
            "40x30",
        ]);
        // a bit flip may land in voxel values and still give a valid file: then it renders
        if o.status.success() && *name == "flipped.vdb" {
            std::fs::remove_file(&out).unwrap();
            continue;
        }
        assert_fails(&o, &[name], &dir, cases.len());
        // the file and its reason said once (the scene's error and its source said both twice)
        let err = stderr(&o);
        assert_eq!(err.matches(*name).count(), 1, "{err}");
        let info = nimbus(&["info", input.to_str().unwrap()]);
        if !info.status.success() {
            assert_fails(&info, &[name], &dir, cases.len());
        }
    }
}

#[test]
fn a_huge_resolution_is_refused_before_rendering() {
    let dir = scratch("huge_resolution");
    let o = nimbus(&[
        "render",
        &example("fire"),
        "-o",
        dir.join("o.png").to_str().unwrap(),
        "--res",
        "100000x2",
    ]);
    assert_fails(&o, &["--res", "32768"], &dir, 0);
}

#[test]
fn sequences_number_their_frames_and_resume() {
    let dir = scratch("sequences");
    let pattern = dir.join("f.####.png");
    let args = |extra: &[&str]| {
        let mut a = vec!["render", "--res", "24x16"];
        a.push(Box::leak(example("s1a-emission").into_boxed_str()));
        a.extend_from_slice(&["-o", pattern.to_str().unwrap(), "--frames", "1-5x2"]);
        a.extend_from_slice(extra);
        nimbus(&a)
    };
    let o = args(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["f.0001.png", "f.0003.png", "f.0005.png"]);
    // resume: an existing frame is kept as it is, a missing one is rendered again
    std::fs::write(dir.join("f.0003.png"), b"kept").unwrap();
    std::fs::remove_file(dir.join("f.0005.png")).unwrap();
    let o = args(&["--skip-existing"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.join("f.0003.png")).unwrap(), b"kept");
    assert!(dir.join("f.0005.png").is_file());
    // a sequence into one file name is refused before rendering
    let o = nimbus(&[
        "render",
        &example("s1a-emission"),
        "-o",
        dir.join("one.png").to_str().unwrap(),
        "--frames",
        "1-2",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("needs `#`"), "{}", stderr(&o));
}

/// Writes a three-frame fire cache (frames 1–3) and returns its description.
fn fire_cache(
    dir: &Path,
    kind: nimbus_io::ncache::CacheKind,
    format: nimbus_io::ncache::Format,
) -> PathBuf {
    use nimbus_scene::generate::{GeneratorKind, generate};
    let frames: Vec<_> = (1..=3)
        .map(|seed| generate(GeneratorKind::FireBall, 10, seed).unwrap().grids)
        .collect();
    let refs: Vec<(i32, &nimbus_scene::grid::Grids)> = frames
        .iter()
        .enumerate()
        .map(|(i, g)| (i as i32 + 1, g))
        .collect();
    nimbus_io::ncache::write_fluid(
        dir,
        "fire",
        "fireShape",
        kind,
        format,
        250,
        &refs,
        [2.0, 2.0, 2.0],
    )
    .unwrap()
}

#[test]
fn ncache_sequences_render_and_report() {
    use nimbus_io::ncache::{CacheKind, Format};
    let dir = scratch("ncache_sequences");
    let xml = fire_cache(&dir, CacheKind::OneFilePerFrame, Format::Mcc);
    let info = nimbus(&["info", xml.to_str().unwrap()]);
    assert!(info.status.success(), "{}", stderr(&info));
    let text = String::from_utf8(info.stdout).unwrap();
    assert!(
        text.contains("fireShape_density")
            && text.contains("3 with data")
            && text.contains("10x10x10"),
        "{text}"
    );
    // the output folder does not exist: the render makes it
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    let pattern = out.join("f.####.png");
    let o = nimbus(&[
        "render",
        xml.to_str().unwrap(),
        "--frames",
        "1-3",
        "-o",
        pattern.to_str().unwrap(),
        "--res",
        "32x24",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 3);
    // the frames differ: each reads its own cache frame
    let a = nimbus_io::image::read(&out.join("f.0001.png")).unwrap();
    let b = nimbus_io::image::read(&out.join("f.0002.png")).unwrap();
    assert!(a.difference(&b).unwrap().max_abs > 0.01);
    // a scene file pointing at the cache with a frame expression
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, "[[container]]\nfile = \"fire.xml\"\nframe = \"frame + 1\"\n[container.shading]\nincandescence_input = \"temperature\"\n").unwrap();
    let o = nimbus(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.join("s.png").to_str().unwrap(),
        "--res",
        "32x24",
        "--frame",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // frame 3 + 1 is not in the cache: the error names the frames there are
    let o = nimbus(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.join("t.png").to_str().unwrap(),
        "--frame",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("fire.xml") && stderr(&o).contains("frame 4"),
        "{}",
        stderr(&o)
    );
    // a missing data file names the path expected
    std::fs::remove_file(dir.join("fireFrame2.mc")).unwrap();
    let o = nimbus(&[
        "render",
        xml.to_str().unwrap(),
        "--frame",
        "2",
        "-o",
        dir.join("m.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("fireFrame2.mc"), "{}", stderr(&o));
}

#[test]
fn maya_scenes_render_their_cached_fluids_through_their_camera() {
    use nimbus_io::ncache::{CacheKind, Format};
    let dir = scratch("maya_scenes");
    std::fs::create_dir_all(dir.join("caches")).unwrap();
    fire_cache(&dir.join("caches"), CacheKind::OneFile, Format::Mcx);
    let ma = dir.join("shot.ma");
    std::fs::write(
        &ma,
        "//Maya ASCII 2016 scene\n\
         requires maya \"2016\";\n\
         currentUnit -l centimeter -a degree -t film;\n\
         createNode transform -n \"fire1\";\n\
         \tsetAttr \".t\" -type \"double3\" 0 0.5 0 ;\n\
         createNode fluidShape -n \"fireShape\" -p \"fire1\";\n\
         \tsetAttr \".rw\" 10;\n\tsetAttr \".rh\" 10;\n\tsetAttr \".rd\" 10;\n\
         \tsetAttr \".dw\" 2;\n\tsetAttr \".dh\" 2;\n\tsetAttr \".dd\" 2;\n\
         \tsetAttr \".ss\" yes;\n\
         \tsetAttr \".dsc\" 2;\n\
         createNode cacheFile -n \"cacheFile1\";\n\
         \tsetAttr \".cp\" -type \"string\" \"caches\";\n\
         \tsetAttr \".cn\" -type \"string\" \"fire\";\n\
         connectAttr \"cacheFile1.ocd\" \"fireShape.inCache\";\n\
         createNode transform -n \"shotCam\";\n\
         \tsetAttr \".t\" -type \"double3\" 0 0.5 6 ;\n\
         createNode camera -n \"shotCamShape\" -p \"shotCam\";\n\
         \tsetAttr \".fl\" 50;\n\
         createNode transform -n \"sideCam\";\n\
         \tsetAttr \".t\" -type \"double3\" 6 0.5 0 ;\n\
         \tsetAttr \".r\" -type \"double3\" 0 90 0 ;\n\
         createNode camera -n \"sideCamShape\" -p \"sideCam\";\n\
         \tsetAttr \".rnd\" no;\n",
    )
    .unwrap();
    let info = nimbus(&["info", ma.to_str().unwrap()]);
    assert!(info.status.success(), "{}", stderr(&info));
    let text = String::from_utf8(info.stdout).unwrap();
    assert!(
        text.contains("fireShape")
            && text.contains("fire.xml")
            && text.contains("shotCam")
            && text.contains("read"),
        "{text}"
    );
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    let o = nimbus(&[
        "render",
        ma.to_str().unwrap(),
        "-o",
        a.to_str().unwrap(),
        "--res",
        "40x30",
        "--frame",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let front = nimbus_io::image::read(&a).unwrap();
    assert!(
        front.pixels.iter().any(|p| p[3] > 0.1),
        "the fire is in view"
    );
    let o = nimbus(&[
        "render",
        ma.to_str().unwrap(),
        "-o",
        b.to_str().unwrap(),
        "--res",
        "40x30",
        "--frame",
        "2",
        "--camera",
        "sideCam",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let side = nimbus_io::image::read(&b).unwrap();
    assert!(
        front.difference(&side).unwrap().max_abs > 0.01,
        "another camera sees another view"
    );
    let o = nimbus(&[
        "render",
        ma.to_str().unwrap(),
        "-o",
        b.to_str().unwrap(),
        "--camera",
        "nope",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("no camera `nope`") && stderr(&o).contains("shotCam"),
        "{}",
        stderr(&o)
    );
    // the cache gone: the error names the path expected
    std::fs::remove_dir_all(dir.join("caches")).unwrap();
    let o = nimbus(&[
        "render",
        ma.to_str().unwrap(),
        "-o",
        dir.join("c.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("caches/fire.xml"), "{}", stderr(&o));
}

/// Every mesh file of the shared data renders on its own, framed, and `nimbus info` lists its
/// meshes; a transparent material says it is drawn opaque.
#[test]
fn every_shared_mesh_file_renders_on_its_own() {
    let Some(data) = shared("every_shared_mesh_file_renders_on_its_own") else {
        return;
    };
    let dir = scratch("shared_meshes");
    let mut files = Vec::new();
    let mut dirs = vec![data.join("mesh")];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                dirs.push(path);
            } else if nimbus_io::mesh::is_mesh_file(&path) {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(!files.is_empty(), "no mesh files under {}", data.display());
    for file in files {
        let info = nimbus(&["info", file.to_str().unwrap()]);
        assert!(
            info.status.success(),
            "{}: {}",
            file.display(),
            stderr(&info)
        );
        let text = String::from_utf8(info.stdout).unwrap();
        assert!(text.contains("\nmesh `"), "{}: {text}", file.display());
        let out = dir.join(file.with_extension("png").file_name().unwrap());
        let o = nimbus(&[
            "render",
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--res",
            "64x48",
        ]);
        assert!(o.status.success(), "{}: {}", file.display(), stderr(&o));
        let image = nimbus_io::image::read(&out).unwrap();
        // framed: the middle pixel is on the model, opaque
        let middle = image.pixel(32, 24);
        assert!(middle[3] > 0.99, "{}: {middle:?}", file.display());
        if text.contains("transparent: drawn opaque") {
            assert!(stderr(&o).contains("drawn opaque"), "{}", stderr(&o));
        }
    }
}

#[test]
fn every_shared_maya_scene_loads_and_renders_or_warns() {
    let Some(data) = shared("every_shared_maya_scene_loads_and_renders_or_warns") else {
        return;
    };
    let dir = scratch("shared_maya_scenes");
    // every .ma in the folders that hold Maya scenes is a case, whatever it holds
    let mut files: Vec<_> = ["maya_ascii", "hair"]
        .iter()
        .filter_map(|d| std::fs::read_dir(data.join(d)).ok())
        .flatten()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ma"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .ma files under {}", data.display());
    for file in files {
        let info = nimbus(&["info", file.to_str().unwrap()]);
        assert!(
            info.status.success(),
            "{}: {}",
            file.display(),
            stderr(&info)
        );
        let text = String::from_utf8(info.stdout).unwrap();
        let out = dir.join(file.with_extension("png").file_name().unwrap());
        let o = nimbus(&[
            "render",
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--res",
            "48x36",
        ]);
        assert!(o.status.success(), "{}: {}", file.display(), stderr(&o));
        if !text.contains("\nfluid ") && !text.contains("\nmesh ") {
            // a scene without fluids or meshes renders its background, and says so, naming the
            // file
            assert!(
                stderr(&o).contains("warning:")
                    && stderr(&o).contains(file.file_name().unwrap().to_str().unwrap())
                    && stderr(&o).contains("no visible fluid"),
                "{}: {}",
                file.display(),
                stderr(&o)
            );
            continue;
        }
        if !text.contains("\nfluid ") {
            // meshes alone: drawn, opaque where they are
            let image = nimbus_io::image::read(&out).unwrap();
            assert!(
                image.pixels.iter().any(|p| p[3] > 0.99),
                "{}",
                file.display()
            );
            continue;
        }
        let empty = text.contains("renders empty");
        assert_eq!(
            stderr(&o).contains("warning:") && stderr(&o).contains("renders empty"),
            empty,
            "{}",
            stderr(&o)
        );
    }
}

/// A gradient-shaded Maya fluid `puffShape` (8³ voxels, 2 units; no grids needed) after the
/// file's header: the Maya tests add what they test to it.
const PUFF_MA: &str = "//Maya ASCII 2016 scene\n\
    requires maya \"2016\";\n\
    createNode transform -n \"puff\";\n\
    createNode fluidShape -n \"puffShape\" -p \"puff\";\n\
    \tsetAttr \".rw\" 8;\n\tsetAttr \".rh\" 8;\n\tsetAttr \".rd\" 8;\n\
    \tsetAttr \".dw\" 2;\n\tsetAttr \".dh\" 2;\n\tsetAttr \".dd\" 2;\n\
    \tsetAttr \".dmt\" 0;\n\tsetAttr \".vmt\" 0;\n\
    \tsetAttr \".opi\" 4;\n\tsetAttr \".dos\" 1;\n";

#[test]
fn maya_sequences_follow_animation_curves() {
    let dir = scratch("maya_animation");
    let ma = dir.join("anim.ma");
    // a gradient-shaded fluid (no grids needed) moving along +X from frame 1 to frame 10
    std::fs::write(
        &ma,
        format!(
            "{PUFF_MA}\
         createNode animCurveTL -n \"puff_translateX\";\n\
         \tsetAttr -s 2 \".ktv[0:1]\"  1 -2 10 2;\n\
         connectAttr \"puff_translateX.o\" \"puff.tx\";\n\
         createNode transform -n \"cam\";\n\
         \tsetAttr \".t\" -type \"double3\" 0 0 12 ;\n\
         createNode camera -n \"camShape\" -p \"cam\";\n\
         select -ne :time1;\n\
         \tsetAttr \".o\" 1;\n"
        ),
    )
    .unwrap();
    let render = |frame: Option<&str>, out: &Path| {
        let mut args = vec![
            "render",
            ma.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--res",
            "48x24",
        ];
        if let Some(f) = frame {
            args.extend_from_slice(&["--frame", f]);
        }
        let o = nimbus(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        nimbus_io::image::read(out).unwrap()
    };
    let saved = render(None, &dir.join("saved.exr"));
    let first = render(Some("1"), &dir.join("f1.exr"));
    let last = render(Some("10"), &dir.join("f10.exr"));
    // without --frame the file's current time (1) renders
    assert_eq!(saved.difference(&first).unwrap().max_abs, 0.0);
    // the puff moved from the left half to the right half
    let half = |image: &nimbus_scene::image::Image, right: bool| -> f32 {
        image
            .pixels
            .iter()
            .enumerate()
            .filter(|(i, _)| ((*i as u32 % image.width) >= image.width / 2) == right)
            .map(|(_, p)| p[3])
            .sum()
    };
    assert!(
        half(&first, false) > 2.0 * half(&first, true),
        "frame 1: the puff is on the left"
    );
    assert!(
        half(&last, true) > 2.0 * half(&last, false),
        "frame 10: the puff is on the right"
    );
}

/// Light linking from a `.ma`, end to end: a point light that Maya's lightLinker does not link to
/// the fluid leaves it dark (both renderers); linked through `defaultLightSet`, it lights it;
/// `nimbus info` says which it does not light.
#[test]
fn maya_light_links_leave_an_unlinked_fluid_dark() {
    let dir = scratch("maya_light_links");
    let scene = |linked: bool| {
        let membership = if linked {
            "connectAttr \"lampShape.iog\" \":defaultLightSet.dsm\" -na;\n"
        } else {
            ""
        };
        format!(
            "{PUFF_MA}\
             createNode shadingEngine -n \"puffSG\";\n\
             connectAttr \"puffShape.iog\" \"puffSG.dsm\" -na;\n\
             createNode transform -n \"lamp\";\n\
             \tsetAttr \".t\" -type \"double3\" 0 3 3 ;\n\
             createNode pointLight -n \"lampShape\" -p \"lamp\";\n\
             \tsetAttr \".in\" 4;\n\
             createNode lightLinker -s -n \"lightLinker1\";\n\
             {membership}\
             relationship \"link\" \":lightLinker1\" \"puffSG.message\" \":defaultLightSet.message\";\n\
             createNode transform -n \"cam\";\n\
             \tsetAttr \".t\" -type \"double3\" 0 0 12 ;\n\
             createNode camera -n \"camShape\" -p \"cam\";\n"
        )
    };
    for renderer in ["reference", "auto"] {
        let mut lit = Vec::new();
        for linked in [false, true] {
            let ma = dir.join(format!("links-{linked}.ma"));
            std::fs::write(&ma, scene(linked)).unwrap();
            let out = dir.join(format!("{renderer}-{linked}.exr"));
            let o = nimbus(&[
                "render",
                ma.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--res",
                "32x24",
                "--renderer",
                renderer,
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            let image = nimbus_io::image::read(&out).unwrap();
            let alpha: f32 = image.pixels.iter().map(|p| p[3]).sum();
            let colour: f32 = image.pixels.iter().map(|p| p[0] + p[1] + p[2]).sum();
            assert!(alpha > 10.0, "{renderer}: the fluid is not in the picture");
            lit.push(colour);
        }
        assert!(
            lit[0] < 1e-6 && lit[1] > 1.0,
            "{renderer}: unlinked {} vs linked {}",
            lit[0],
            lit[1]
        );
    }
    let o = nimbus(&["info", dir.join("links-false.ma").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("lampShape (Point), intensity 4, no shadows, does not light puffShape"),
        "{text}"
    );
}

/// `nimbus render --stereo`: a pair of images, the same side by side, and a red-cyan anaglyph
/// from them; the eyes see the scene from two places.
#[test]
fn stereo_renders_a_pair_side_by_side_and_as_an_anaglyph() {
    let dir = scratch("stereo");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/fire/scene.toml");
    let render = |how: &str, out: &Path| {
        let o = nimbus(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--res",
            "40x30",
            "--spp",
            "1",
            "--no-jitter",
            "--renderer",
            "reference",
            "--stereo",
            how,
            "--interaxial",
            "0.2",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    render("pair", &dir.join("eyes.exr"));
    let left = nimbus_io::image::read(&dir.join("eyes_left.exr")).unwrap();
    let right = nimbus_io::image::read(&dir.join("eyes_right.exr")).unwrap();
    assert_eq!((left.width, left.height), (40, 30));
    let d = left.difference(&right).unwrap();
    assert!(d.max_abs > 0.01, "the eyes see the same image");
    render("side-by-side", &dir.join("both.exr"));
    let both = nimbus_io::image::read(&dir.join("both.exr")).unwrap();
    assert_eq!((both.width, both.height), (80, 30));
    for y in 0..30 {
        for x in 0..40 {
            assert_eq!(both.pixels[y * 80 + x], left.pixels[y * 40 + x]);
            assert_eq!(both.pixels[y * 80 + 40 + x], right.pixels[y * 40 + x]);
        }
    }
    render("anaglyph", &dir.join("red-cyan.exr"));
    let red_cyan = nimbus_io::image::read(&dir.join("red-cyan.exr")).unwrap();
    for (i, p) in red_cyan.pixels.iter().enumerate() {
        assert_eq!(
            [p[0], p[1], p[2]],
            [left.pixels[i][0], right.pixels[i][1], right.pixels[i][2]]
        );
    }
    // a zero-parallax distance behind the camera is refused
    let o = nimbus(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.join("bad.exr").to_str().unwrap(),
        "--stereo",
        "pair",
        "--zero-parallax=-1",
    ]);
    assert!(!o.status.success() && stderr(&o).contains("--zero-parallax"));
}
