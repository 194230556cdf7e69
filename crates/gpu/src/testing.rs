//! What GPU tests share: the device, or a loud skip where there is none (a failure with `CI` set).

use crate::device::Gpu;

/// The test device; `None` (after printing `NO GPU ADAPTER: skipped <test>`) where no adapter
/// exists. With the `CI` environment variable set, a missing adapter panics: CI installs lavapipe,
/// so a missing adapter there is a broken setup, not a reason to skip.
pub fn device(test: &str) -> Option<Gpu> {
    match Gpu::new() {
        Ok(gpu) => {
            eprintln!("{test}: {}", gpu.describe());
            Some(gpu)
        }
        Err(e) if std::env::var_os("CI").is_some() => panic!("{test}: CI is set but {e}"),
        Err(e) => {
            {
                // straight to the terminal: the test harness captures eprintln!, and a skip must show
                use std::io::Write as _;
                let _ = writeln!(std::io::stderr(), "NO GPU ADAPTER: skipped {test} ({e})");
            }
            None
        }
    }
}
