//! `nimbus render` on an adapter that cannot take a scene: an error naming the file and the
//! problem (never a panic), and in `auto` the CPU reference instead.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{nimbus, stderr};

/// `nimbus render` with the Vulkan drivers hidden: wgpu then takes GL where the machine has it
/// (Mesa's llvmpipe through EGL), else finds no adapter.
fn render_without_vulkan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_nimbus"))
        .arg("render")
        .args(args)
        .env("VK_ICD_FILENAMES", "/nonexistent")
        .env("VK_DRIVER_FILES", "/nonexistent")
        .output()
        .expect("run nimbus")
}

/// A fresh output folder for test `name` and the path of example `example`'s scene.
fn setup(name: &str, example: &str) -> (PathBuf, String) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = root.join("target/test-output/cli").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = root.join("examples").join(example).join("scene.toml");
    (dir, scene.to_string_lossy().into_owned())
}

/// On GL, WGSL's `textureLoad` from a depth texture does not translate, so the march of a scene
/// with depth-map shadows cannot be built: found on a machine whose only adapter was GL, where
/// the render panicked inside wgpu (an internal error, which no error scope caught).
#[test]
fn a_scene_the_adapter_cannot_build_is_an_error_and_auto_falls_back() {
    let (dir, scene) = setup("adapters", "percolator");
    let out = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let size = ["--res", "32x24", "--spp", "1"];

    let gpu = render_without_vulkan(
        &[
            &[scene.as_str(), "--renderer", "gpu", "-o", &out("gpu.png")],
            &size[..],
        ]
        .concat(),
    );
    let err = stderr(&gpu);
    assert!(!err.contains("panicked"), "{err}");
    match gpu.status.code() {
        // GL took it, or will once wgpu translates the lookup
        Some(0) => assert!(dir.join("gpu.png").exists()),
        // no GL either: nothing to try the scene on
        Some(1) if err.contains("no GPU adapter") => {
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "no adapter once Vulkan is hidden (no GL): the GL refusal went untried"
            );
        }
        // refused: the file and the problem named, nothing written
        Some(1) => {
            assert!(
                err.starts_with("error: ") && err.contains("percolator"),
                "{err}"
            );
            assert!(!dir.join("gpu.png").exists());
        }
        code => panic!("status {code:?}: {err}"),
    }

    // the scene itself is fine: the reference renders it
    let first = nimbus(
        &[
            &[
                "render",
                scene.as_str(),
                "--renderer",
                "reference",
                "-o",
                &out("first.png"),
            ],
            &size[..],
        ]
        .concat(),
    );
    assert_eq!(first.status.code(), Some(0), "{}", stderr(&first));

    let auto = render_without_vulkan(
        &[
            &[scene.as_str(), "--renderer", "auto", "-o", &out("auto.png")],
            &size[..],
        ]
        .concat(),
    );
    let err = stderr(&auto);
    assert_eq!(auto.status.code(), Some(0), "{err}");
    assert!(dir.join("auto.png").exists(), "{err}");
    if gpu.status.code() == Some(1) && !stderr(&gpu).contains("no GPU adapter") {
        assert!(err.contains("rendering with the CPU reference"), "{err}");
    }
}

/// Self-shadowed smoke on GL agrees with the reference as on Vulkan: wgpu's GL backend binds
/// only the first z slice of a 3D storage texture, so a light cache written into one came out
/// unshadowed beyond it (S1 smoke 12.9 dB against the reference; now written through a buffer,
/// 64.5 dB).
#[test]
fn self_shadowed_smoke_agrees_with_the_reference_without_vulkan() {
    let (dir, scene) = setup("adapters-smoke", "s1-smoke");
    let out = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let size = ["--res", "80x60", "--spp", "1", "--no-jitter"];
    let gpu = render_without_vulkan(
        &[
            &[scene.as_str(), "--renderer", "gpu", "-o", &out("gl.exr")],
            &size[..],
        ]
        .concat(),
    );
    if gpu.status.code() != Some(0) && stderr(&gpu).contains("no GPU adapter") {
        use std::io::Write as _;
        let _ = writeln!(
            std::io::stderr(),
            "no adapter once Vulkan is hidden (no GL): skipped the GL light cache check"
        );
        return;
    }
    assert_eq!(gpu.status.code(), Some(0), "{}", stderr(&gpu));
    let reference = nimbus(
        &[
            &[
                "render",
                scene.as_str(),
                "--renderer",
                "reference",
                "-o",
                &out("reference.exr"),
            ],
            &size[..],
        ]
        .concat(),
    );
    assert_eq!(reference.status.code(), Some(0), "{}", stderr(&reference));
    let compare = nimbus(&["compare", &out("gl.exr"), &out("reference.exr")]);
    let text = String::from_utf8_lossy(&compare.stdout);
    let psnr: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("psnr"))
        .and_then(|v| v.trim().trim_end_matches("dB").trim().parse().ok())
        .unwrap_or_else(|| panic!("no psnr in {text}"));
    assert!(psnr >= 55.0, "GL against the reference: {psnr} dB < 55 dB");
}
