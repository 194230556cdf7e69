//! The Python package's tests, run by `cargo test`: builds the wheel with maturin (release, the
//! `extension-module` feature), installs it without dependencies into a private folder under
//! target/, builds the nimbus binary the farm tests run, and runs pytest on crates/python/tests.
//! numpy, pytest, dask[distributed], openjd-cli and maturin must be installed (.ci/run installs
//! them); without them this says so loudly and passes, and with `CI` set it fails. pytest
//! collecting no test is a failure, never a silent pass.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Why the Python tests cannot run here, if they cannot.
fn missing() -> Option<String> {
    let probe = Command::new("python3")
        .args(["-c", "import numpy, pytest, distributed, openjd, maturin"])
        .output();
    match probe {
        Err(e) => Some(format!("python3 is not runnable: {e}")),
        Ok(o) if !o.status.success() => Some(format!(
            "python3 lacks what the tests need (pip install numpy pytest 'dask[distributed]' openjd-cli maturin): {}",
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or_default()
        )),
        Ok(_) => None,
    }
}

fn run(cmd: &mut Command, what: &str) {
    let o = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot run: {e}"));
    assert!(
        o.status.success(),
        "{what} failed ({}):\n{}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn the_python_package_passes_its_tests() {
    if let Some(why) = missing() {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but {why}");
        }
        // straight to stderr: the test harness captures eprintln!
        let _ = writeln!(std::io::stderr(), "PYTHON TESTS SKIPPED: {why}");
        return;
    }
    let repo = repo();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo.join("target"));
    let wheels = target.join("python-wheels");
    let site = target.join("python-site");
    let _ = std::fs::remove_dir_all(&wheels);
    let _ = std::fs::remove_dir_all(&site);
    run(
        Command::new("python3")
            .args(["-m", "maturin", "build", "--release", "--quiet", "-o"])
            .arg(&wheels)
            .current_dir(repo.join("crates/python")),
        "maturin build",
    );
    let wheel = std::fs::read_dir(&wheels)
        .expect("maturin wrote no wheel folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "whl"))
        .expect("maturin wrote no wheel");
    run(
        Command::new("python3")
            .args(["-m", "pip", "install", "--quiet", "--no-deps", "--target"])
            .arg(&site)
            .arg(&wheel),
        "pip install of the wheel",
    );
    run(
        Command::new(env!("CARGO"))
            .args([
                "build",
                "--release",
                "--quiet",
                "-p",
                "nimbus",
                "--bin",
                "nimbus",
            ])
            .current_dir(&repo),
        "cargo build of the nimbus binary",
    );
    let nimbus = target.join("release/nimbus");
    let o = Command::new("python3")
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(repo.join("crates/python/tests"))
        .env("PYTHONPATH", &site)
        .env("NIMBUS", &nimbus)
        .output()
        .expect("running pytest");
    let out = String::from_utf8_lossy(&o.stdout);
    eprintln!("{out}{}", String::from_utf8_lossy(&o.stderr));
    // 5: pytest collected nothing, which must not pass
    assert_ne!(o.status.code(), Some(5), "pytest collected no tests");
    assert!(o.status.success(), "pytest failed ({})", o.status);
    assert!(out.contains(" passed"), "pytest reported no passed tests");
}
