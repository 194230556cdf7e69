//! The Python package's tests, run by `cargo test`: lays out the package as maturin's wheel does
//! (pyproject.toml's `python-source` files, the extension as `<module-name>.abi3.so`) in a private
//! folder under target/, from the extension module and the nimbus binary this same `cargo test`
//! built (so CI compiles wgpu once, not again for a wheel and a release binary: a maturin build of
//! the package alone resolves other features of the shared crates and rebuilt all of them, ~9 of
//! CI's 30 minutes), and runs pytest on crates/python/tests. The module is an extension module
//! (no libpython linked) by `PYO3_BUILD_EXTENSION_MODULE` in .cargo/config.toml, as maturin builds
//! it. numpy, pytest, dask[distributed] and openjd-cli must be installed (.ci/run installs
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
        .args(["-c", "import numpy, pytest, distributed, openjd"])
        .output();
    match probe {
        Err(e) => Some(format!("python3 is not runnable: {e}")),
        Ok(o) if !o.status.success() => Some(format!(
            "python3 lacks what the tests need (pip install numpy pytest 'dask[distributed]' openjd-cli): {}",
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
    // what this cargo test built (fresh under `cargo test --workspace`, built here otherwise), with
    // the workspace's features so that nothing is compiled twice
    run(
        Command::new(env!("CARGO"))
            .args(["build", "--quiet", "--workspace", "--profile", "test"])
            .args(["--lib", "--bin", "nimbus"])
            .current_dir(&repo),
        "cargo build of the extension module and the nimbus binary",
    );
    let built = target.join("debug"); // the test profile's folder is dev's
    let site = target.join("python-site");
    let _ = std::fs::remove_dir_all(&site);
    lay_out(
        &repo.join("crates/python"),
        &built.join("lib_nimbus.so"),
        &site,
    );
    let nimbus = built.join("nimbus");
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

/// The package under `site` as the wheel installs it: pyproject.toml's `python-source` tree and the
/// extension module at its `module-name` (`nimbus._nimbus` → nimbus/_nimbus.abi3.so, abi3 since
/// the crate builds pyo3's `abi3-py39`).
fn lay_out(crate_dir: &Path, module: &Path, site: &Path) {
    let pyproject: toml::Table = std::fs::read_to_string(crate_dir.join("pyproject.toml"))
        .expect("reading pyproject.toml")
        .parse()
        .expect("pyproject.toml is TOML");
    let maturin = &pyproject["tool"]["maturin"];
    let source = crate_dir.join(maturin["python-source"].as_str().expect("python-source"));
    let name = maturin["module-name"].as_str().expect("module-name");
    copy_tree(&source, site);
    let (package, leaf) = name.rsplit_once('.').unwrap_or(("", name));
    let to = site
        .join(package.replace('.', "/"))
        .join(format!("{leaf}.abi3.so"));
    std::fs::copy(module, &to).unwrap_or_else(|e| {
        panic!(
            "copying the extension module {} to {}: {e}",
            module.display(),
            to.display()
        )
    });
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("creating the package folder");
    for entry in std::fs::read_dir(from).expect("reading the python sources") {
        let path = entry.expect("reading the python sources").path();
        let name = path.file_name().expect("a file name");
        if path.is_dir() {
            if name != "__pycache__" {
                copy_tree(&path, &to.join(name));
            }
        } else if path.extension().is_some_and(|e| e == "py") {
            std::fs::copy(&path, to.join(name)).expect("copying a python source");
        }
    }
}
