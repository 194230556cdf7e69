//! `nimbus view` under a real X server (Xvfb) with real input events (xdotool): a tumble drag, a
//! ramp point dragged in the panel, key presses; the image the viewer saves afterwards against
//! `nimbus render` of the scene file it saved. Without Xvfb and xdotool the test says so loudly
//! and passes; with `CI` set it fails (.ci/run installs them).

mod common;

use common::{nimbus, stderr};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Kills the process when dropped.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// An X server on a free display number.
fn xvfb() -> (Killed, String) {
    for n in 90..140 {
        if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
            || Path::new(&format!("/tmp/.X{n}-lock")).exists()
        {
            continue;
        }
        let display = format!(":{n}");
        let child = Command::new("Xvfb")
            .args([&display, "-screen", "0", "1280x800x24", "-nolisten", "tcp"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start Xvfb");
        let server = Killed(child);
        let socket = format!("/tmp/.X11-unix/X{n}");
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(10) {
            if Path::new(&socket).exists() {
                return (server, display);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
    panic!("no X display could be started (tried :90 to :139)");
}

fn xdotool(display: &str, args: &[&str]) -> String {
    let out = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .output()
        .expect("run xdotool");
    assert!(
        out.status.success(),
        "xdotool {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The viewer's report (`--report`), once `ready` holds for it.
fn wait_for(
    report: &Path,
    viewer: &mut Killed,
    what: &str,
    ready: impl Fn(&toml::Table) -> bool,
) -> toml::Table {
    let start = Instant::now();
    let mut last = String::new();
    while start.elapsed() < Duration::from_secs(120) {
        if let Ok(Some(status)) = viewer.0.try_wait() {
            let mut err = String::new();
            if let Some(mut e) = viewer.0.stderr.take() {
                let _ = std::io::Read::read_to_string(&mut e, &mut err);
            }
            panic!("the viewer exited ({status}) waiting for {what}: {err}");
        }
        if let Ok(text) = std::fs::read_to_string(report) {
            if let Ok(table) = text.parse::<toml::Table>()
                && ready(&table)
            {
                return table;
            }
            last = text;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    panic!("timed out waiting for {what}; the last report:\n{last}");
}

fn int(t: &toml::Table, key: &str) -> i64 {
    t[key]
        .as_integer()
        .unwrap_or_else(|| panic!("{key} in the report"))
}

fn converged(t: &toml::Table) -> bool {
    !t["busy"].as_bool().unwrap_or(true) && int(t, "samples") == int(t, "target")
}

fn point(value: &toml::Value) -> (i64, i64) {
    let a = value.as_array().expect("[x, y]");
    let f = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap();
    (f(&a[0]).round() as i64, f(&a[1]).round() as i64)
}

const SCENE: &str = r#"
[render]
resolution = [200, 150]
spp = 6
seed = 3

[camera]
eye = [0.0, 0.4, 3.2]
target = [0.0, 0.0, 0.0]

[[container]]
name = "puff"
generator = { kind = "s1_smoke", resolution = 32, seed = 2 }
dimensions = [1.5, 1.5, 1.5]

[container.shading]
opacity_input = "density"
opacity = [{ position = 0.0, value = 0.0 }, { position = 1.0, value = 1.0 }]
transparency = [0.1, 0.1, 0.1]
self_shadowing = true
"#;

#[test]
fn the_viewer_takes_real_input_and_saves_what_nimbus_render_renders() {
    if !(have("Xvfb") && have("xdotool")) {
        let message = "Xvfb and xdotool are not installed: the viewer's window test did not run (apt-get install xvfb xdotool)";
        if std::env::var_os("CI").is_some() {
            panic!("CI is set: {message}");
        }
        // straight to stderr: the test harness captures eprintln!
        let _ = writeln!(std::io::stderr(), "\n*** SKIPPED: {message} ***\n");
        return;
    }
    let dir = std::env::temp_dir().join(format!("nimbus-view-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let (report, saved_scene, saved_image): (PathBuf, PathBuf, PathBuf) = (
        dir.join("report.toml"),
        dir.join("saved.toml"),
        dir.join("view.exr"),
    );
    let (_server, display) = xvfb();
    let child = Command::new(env!("CARGO_BIN_EXE_nimbus"))
        .args(["view", scene.to_str().unwrap(), "--fps", "1000"])
        .arg("--report")
        .arg(&report)
        .arg("--save-scene")
        .arg(&saved_scene)
        .arg("--save-image")
        .arg(&saved_image)
        .env("DISPLAY", &display)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start nimbus view");
    let mut viewer = Killed(child);
    let first = wait_for(&report, &mut viewer, "the first converged image", converged);
    let window = xdotool(&display, &["search", "--sync", "--name", "nimbus view"]);
    let window = window
        .lines()
        .next()
        .expect("the viewer's window")
        .to_owned();
    xdotool(&display, &["windowfocus", "--sync", &window]);
    let drag = |from: (i64, i64), steps: &[(i64, i64)], alt: bool| {
        let at = |p: (i64, i64)| {
            [
                "mousemove",
                "--window",
                &window,
                &p.0.to_string(),
                &p.1.to_string(),
            ]
            .map(str::to_owned)
        };
        xdotool(&display, &at(from).each_ref().map(String::as_str));
        if alt {
            xdotool(&display, &["keydown", "alt"]);
        }
        xdotool(&display, &["mousedown", "1"]);
        let mut p = from;
        for (dx, dy) in steps {
            p = (p.0 + dx, p.1 + dy);
            std::thread::sleep(Duration::from_millis(60));
            xdotool(&display, &at(p).each_ref().map(String::as_str));
        }
        std::thread::sleep(Duration::from_millis(60));
        xdotool(&display, &["mouseup", "1"]);
        if alt {
            xdotool(&display, &["keyup", "alt"]);
        }
    };
    // 1. tumble: Alt + left drag across the image
    let rect = first["image_rect"].as_array().unwrap().clone();
    let f = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap();
    let centre = (
        ((f(&rect[0]) + f(&rect[2])) / 2.0) as i64,
        ((f(&rect[1]) + f(&rect[3])) / 2.0) as i64,
    );
    drag(centre, &[(8, 2); 8], true);
    let tumbled = wait_for(&report, &mut viewer, "the tumbled image", converged);
    // 2. the opacity ramp's last point dragged left in the panel
    let handle = point(&tumbled["handles"]["0.opacity.1"]);
    let before_edit = int(&tumbled, "compiles");
    drag(handle, &[(-12, 0); 5], false);
    let edited = wait_for(&report, &mut viewer, "the edited image", |t| {
        converged(t) && point(&t["handles"]["0.opacity.1"]).0 < handle.0 - 30
    });
    assert_eq!(
        int(&edited, "compiles"),
        before_edit,
        "dragging a ramp point created shader modules or pipelines"
    );
    // 3. keys: F frames everything, Ctrl+S saves the scene, Ctrl+Shift+S the image
    xdotool(&display, &["key", "--delay", "80", "f"]);
    std::thread::sleep(Duration::from_millis(300));
    wait_for(&report, &mut viewer, "the framed image", converged);
    xdotool(&display, &["key", "--delay", "80", "ctrl+s"]);
    wait_for(&report, &mut viewer, "the saved scene", |t| {
        int(t, "saved_scenes") == 1
    });
    xdotool(&display, &["key", "--delay", "80", "ctrl+shift+s"]);
    wait_for(&report, &mut viewer, "the saved image", |t| {
        int(t, "saved_images") == 1
    });
    drop(viewer);

    // the saved scene holds the edit and the new view
    let text = std::fs::read_to_string(&saved_scene).unwrap();
    let file: toml::Table = text.parse().unwrap();
    let opacity = file["container"][0]["shading"]["opacity"]
        .as_array()
        .unwrap();
    let last = opacity[1]["position"].as_float().unwrap();
    assert!(last < 0.9, "the dragged point is at {last}: {text}");
    let eye = file["camera"]["eye"].as_array().unwrap();
    assert!(
        (eye[0].as_float().unwrap()).abs() > 0.1,
        "the tumble did not move the camera: {eye:?}"
    );
    // and renders to the image the viewer saved
    let rendered = dir.join("render.exr");
    let out = nimbus(&[
        "render",
        saved_scene.to_str().unwrap(),
        "-o",
        rendered.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = nimbus(&[
        "compare",
        saved_image.to_str().unwrap(),
        rendered.to_str().unwrap(),
    ]);
    let said = String::from_utf8_lossy(&out.stdout).into_owned();
    let psnr: f64 = said
        .lines()
        .find_map(|l| l.strip_prefix("psnr"))
        .map(|v| v.trim().trim_end_matches("dB").trim().parse().unwrap())
        .unwrap_or_else(|| panic!("no PSNR in `nimbus compare`: {said}"));
    // measured: ∞ on lavapipe (the viewer's converged image is the batch render, sample for
    // sample)
    assert!(psnr >= 35.0, "viewer vs nimbus render: {psnr} dB\n{said}");
    // a scene the GPU cannot take: a message naming the file and the problem, exit 1 (with
    // the reference, which draws any size reduced, there is nothing to refuse)
    if int(&first, "compiles") > 0 {
        let out = Command::new(env!("CARGO_BIN_EXE_nimbus"))
            .args(["view", scene.to_str().unwrap(), "--res", "16384x16384"])
            .env("DISPLAY", &display)
            .output()
            .unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains("scene.toml") && err.contains("16384x16384"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn without_a_display_the_viewer_says_so_and_exits_1() {
    let dir = std::env::temp_dir().join(format!("nimbus-view-nodisplay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_nimbus"))
        .args(["view", scene.to_str().unwrap(), "--renderer", "reference"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("no display"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // a file that is not there is named before any window is asked for
    let out = nimbus(&["view", "/nonexistent/smoke.vdb"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("/nonexistent/smoke.vdb"),
        "{}",
        stderr(&out)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
