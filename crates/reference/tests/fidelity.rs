//! Fidelity against another renderer and against the benchmark's own file (../shared/bench).
//! Both need NIMBUS_SHARED_DATA (the bench folder sits beside it) and skip with a message without.

use nimbus_reference::{Options, render};
use nimbus_scene::generate::{GeneratorKind, generate};
use nimbus_scene::scene::{NoFiles, SceneFile};
use std::path::{Path, PathBuf};

/// The bound: Mitsuba's own image carries ≈ 0.008 RMSE of noise, so this is near the floor.
const S1B_RMSE_MAX: f64 = 0.009;

fn bench_dir(test: &str) -> Option<PathBuf> {
    match std::env::var_os("NIMBUS_SHARED_DATA") {
        Some(dir) => Some(Path::new(&dir).join("../bench")),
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

fn output_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output");
    std::fs::create_dir_all(&dir).expect("create target/test-output");
    dir
}

/// S1b as the example scene describes it, at its own 4 spp, against Mitsuba 3's 256-spp image.
#[test]
fn s1b_matches_mitsuba_within_rmse_0_009() {
    let Some(dir) = bench_dir("s1b_matches_mitsuba_within_rmse_0_009") else {
        return;
    };
    let mitsuba =
        nimbus_io::image::read(&dir.join("s1b_mitsuba_256spp.exr")).expect("the Mitsuba image");
    let path = Path::new("examples/s1-smoke/scene.toml");
    let text = include_str!("../../../examples/s1-smoke/scene.toml");
    let scene = SceneFile::parse(text, path)
        .unwrap()
        .resolve(path, &NoFiles)
        .unwrap();
    let image = render(&scene, &Options::default(), &|_| {});
    let d = image.difference(&mitsuba).expect("same size");
    if d.rmse > S1B_RMSE_MAX {
        let out = output_dir();
        nimbus_io::image::write(&out.join("s1b-reference.exr"), &image, [0.0; 3], None).unwrap();
        nimbus_io::image::write(&out.join("s1b-mitsuba.exr"), &mitsuba, [0.0; 3], None).unwrap();
        let heat = image.heat_map(&mitsuba, 0.05).unwrap();
        nimbus_io::image::write(&out.join("s1b-diff.png"), &heat, [0.0; 3], None).unwrap();
        panic!(
            "S1b RMSE {:.5} > {S1B_RMSE_MAX}; images in {}",
            d.rmse,
            out.display()
        );
    }
    eprintln!(
        "S1b: RMSE {:.5} against Mitsuba (PSNR {:.2} dB)",
        d.rmse, d.psnr
    );
}

/// The built-in S1 generator reproduces the benchmark's VDB voxel for voxel, in the same place.
#[test]
fn s1_generator_reproduces_the_bench_vdb_exactly() {
    let Some(dir) = bench_dir("s1_generator_reproduces_the_bench_vdb_exactly") else {
        return;
    };
    let file = dir.join("s1_smoke_128.vdb");
    let volume = nimbus_io::vdb::load_volume(&file, &Default::default()).expect("the S1 file");
    let from_file = volume.grids.density.expect("a density grid");
    let made = generate(GeneratorKind::S1Smoke, 128, 1).unwrap();
    let generated = made.grids.density.unwrap();
    // the file's active box is the non-zero voxels; place it inside the full 128³ generated grid
    let r = from_file.resolution();
    let offset = volume.index_min;
    let mut mismatches = 0;
    for k in 0..r.z {
        for j in 0..r.y {
            for i in 0..r.x {
                let a = from_file.voxel(i as i32, j as i32, k as i32);
                let b = generated.voxel(
                    i as i32 + offset.x,
                    j as i32 + offset.y,
                    k as i32 + offset.z,
                );
                mismatches += usize::from(a != b);
            }
        }
    }
    assert_eq!(
        mismatches,
        0,
        "voxels differ between the generator and {}",
        file.display()
    );
    // and everything the file leaves out is zero in the generator
    let nonzero = generated.data().iter().filter(|&&v| v != 0.0).count();
    assert_eq!(
        nonzero, 335_904,
        "the bench README's count of non-zero voxels"
    );
    // voxel (0,0,0) of the file's index space sits at world −0.49609375
    let origin = volume.index_to_world.transform_point3(glam::DVec3::ZERO);
    assert!(
        (origin - glam::DVec3::splat(-0.49609375)).length() < 1e-9,
        "{origin}"
    );
}
