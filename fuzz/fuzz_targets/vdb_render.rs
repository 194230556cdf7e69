//! Fuzzes an OpenVDB file all the way to an image: the bytes as a `.vdb`, opened and resolved as
//! `nimbus render` does (framed camera, default shading and key light), then rendered by the
//! reference at 8×6. Run with libFuzzer's `-timeout` so a render that runs away is reported as a
//! crash; any error must name the file.

#![no_main]

use libfuzzer_sys::fuzz_target;
use nimbus_io::scene::{FileLoader, Overrides};

fuzz_target!(|bytes: &[u8]| {
    let dir = std::env::temp_dir().join(format!("nimbus-fuzz-{}", std::process::id()));
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    let path = dir.join("fuzz.vdb");
    if std::fs::write(&path, bytes).is_err() {
        return;
    }
    let input = nimbus_io::scene::open(&path).expect("a .vdb path opens as a grid file");
    let overrides = Overrides {
        resolution: Some([8, 6]),
        spp: Some(1),
        ..Overrides::default()
    };
    let loader = FileLoader {
        max_dense_voxels: 1 << 24,
    };
    match input.resolve(1, &overrides, &loader) {
        Ok(scene) => {
            let image =
                nimbus_reference::render(&scene, &nimbus_reference::Options::default(), &|_| {});
            assert_eq!(image.pixels.len(), 48);
        }
        Err(e) => assert!(e.to_string().contains("fuzz.vdb"), "{e}"),
    }
});
