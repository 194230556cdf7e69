//! Fuzzes the mesh readers (glTF 2.0 JSON and GLB, Wavefront OBJ) with arbitrary bytes: the
//! first byte picks the format, the rest is the file. Any input must give meshes or an error
//! naming the file; a panic, an abort or a huge allocation is a bug.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use nimbus_io::mesh;

fuzz_target!(|bytes: &[u8]| {
    let Some((&kind, rest)) = bytes.split_first() else {
        return;
    };
    let name = ["fuzz.glb", "fuzz.gltf", "fuzz.obj"][usize::from(kind % 3)];
    match mesh::parse(Path::new(name), rest) {
        Ok(loaded) => {
            for m in &loaded.meshes {
                let _ = m.bounds();
            }
        }
        Err(e) => assert!(e.to_string().starts_with(name)),
    }
});
