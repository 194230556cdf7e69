//! Fuzzes the OpenVDB reader with arbitrary bytes: parsing, the per-grid summaries and dense
//! loading. Any input must give a result or an error naming the file; a panic, an abort or a huge
//! allocation is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use nimbus_io::vdb;
use std::path::Path;

fuzz_target!(|bytes: &[u8]| {
    let path = Path::new("fuzz.vdb");
    match vdb::parse(path, bytes.to_vec()) {
        Ok(file) => {
            let _ = file.info();
            let options = vdb::LoadOptions { max_dense_voxels: 1 << 22, ..vdb::LoadOptions::default() };
            if let Err(e) = file.load_volume(&options) {
                assert!(e.to_string().starts_with("fuzz.vdb:"), "{e}");
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.vdb:"), "{e}"),
    }
});
