//! Fuzzes the Maya ASCII (`.ma`) parser with arbitrary bytes read as lossy UTF-8, and the grid
//! building of every fluid it finds. Any input must give a scene or an error naming the file; a
//! panic, an abort or a huge allocation is a bug.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use nimbus_io::maya_ascii;

fuzz_target!(|bytes: &[u8]| {
    let path = Path::new("fuzz.ma");
    let text = String::from_utf8_lossy(bytes);
    match maya_ascii::parse(path, &text) {
        Ok(scene) => {
            let _ = scene.report_text();
            // grids up to 64³ (the reader allows 512³, too slow and large for fuzzing)
            for fluid in &scene.fluids {
                let voxels =
                    (fluid.resolution.iter()).fold(1u64, |n, &r| n.saturating_mul(u64::from(r)));
                if voxels <= 64 * 64 * 64 {
                    let _ = maya_ascii::contents_grids(fluid);
                }
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.ma:")),
    }
});
