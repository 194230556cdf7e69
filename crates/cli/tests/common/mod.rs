//! What the CLI test binaries share: running `nimbus` and reading what it said.

use std::process::{Command, Output};

/// Runs the `nimbus` binary with `args`.
pub fn nimbus(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_nimbus"))
        .args(args)
        .output()
        .expect("run nimbus")
}

/// What a run printed on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
