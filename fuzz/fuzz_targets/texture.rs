//! Fuzzes the texture decoder (PNG and JPEG by their signatures) with arbitrary bytes: any input
//! must give a texture of width × height texels or an error; a panic, an abort or a huge
//! allocation is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    if let Ok(t) = nimbus_io::texture::decode("fuzz", bytes) {
        assert_eq!(t.texels.len() as u64, u64::from(t.width) * u64::from(t.height));
        assert!(u64::from(t.width) * u64::from(t.height) <= nimbus_io::texture::MAX_TEXELS);
    }
});
