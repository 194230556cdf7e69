//! Fuzzes the nCache data file parser (`.mc` / `.mcx`, IFF FOR4 / FOR8) with arbitrary bytes, and
//! the fluid conversion of every fluid shape the parsed samples name. Any input must give `Ok` or
//! an error naming the file; a panic, an abort or a huge allocation is a bug.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use nimbus_io::ncache;

fuzz_target!(|bytes: &[u8]| {
    let path = Path::new("fuzz.mcx");
    let Ok(data) = ncache::parse_data(path, bytes) else {
        return;
    };
    for frame in data.frames {
        let shapes: Vec<String> = frame
            .channels
            .iter()
            .filter_map(|c| c.name.strip_suffix("_resolution").map(str::to_owned))
            .collect();
        for shape in shapes {
            if let Err(e) = frame.clone().into_fluid(path, &shape) {
                assert!(e.to_string().starts_with("fuzz.mcx: "));
            }
        }
    }
});
