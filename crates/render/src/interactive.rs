//! What an interactive front end (issue 13's viewer) asks of the render loop, without a window:
//! while the camera moves, the fluid scale that keeps frames near a target time; when it stops,
//! accumulation at full size ([`Pace`]); and whether the scene file changed on disk ([`Watch`]).

use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The smallest fluid scale a moving frame drops to.
pub const MIN_SCALE: f32 = 0.1;

/// The fluid scale of each frame: reduced while the camera moves so a frame takes about
/// `target` seconds (a frame's cost grows with the marched pixels, the scale squared), full once
/// it stops, where samples accumulate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pace {
    /// Seconds a frame may take while moving (1/15 for 15 fps).
    pub target: f64,
    /// The scale of the next moving frame.
    scale: f32,
}

impl Pace {
    /// A pace of `fps` frames a second while moving, starting at full scale.
    pub fn new(fps: f64) -> Self {
        Self {
            target: 1.0 / fps.max(1e-3),
            scale: 1.0,
        }
    }

    /// The scale for the next frame while the camera moves.
    pub fn moving_scale(&self) -> f32 {
        self.scale
    }

    /// Learns from a moving frame that took `seconds` at [`Pace::moving_scale`]. Between two
    /// thirds of the target and the target the scale stays (a new scale rebuilds the passes, and a camera
    /// that keeps moving at one scale costs only its march); otherwise the next scale is the
    /// one that would have taken the target (pixels ∝ scale²), moved halfway there so one slow
    /// frame does not swing it (straight there from a frame over four times the target), in
    /// steps of 1/20 away from the current one, within [MIN_SCALE, 1].
    pub fn moved(&mut self, seconds: f64) {
        if !(seconds.is_finite() && seconds > 0.0) {
            return;
        }
        let ratio = self.target / seconds;
        if (1.0..=1.5).contains(&ratio) {
            return;
        }
        let scale = f64::from(self.scale);
        let ideal = scale * ratio.sqrt();
        // far too slow (a first moving frame at full scale of a heavy scene): straight there
        let next = if ratio < 0.25 {
            ideal
        } else {
            0.5 * (scale + ideal)
        };
        let stepped = if next > scale {
            (next * 20.0).ceil()
        } else {
            (next * 20.0).floor()
        } / 20.0;
        self.scale = (stepped as f32).clamp(MIN_SCALE, 1.0);
    }

    /// The scale once the camera is still: full, accumulating samples.
    pub fn still_scale(&self) -> f32 {
        1.0
    }
}

/// Whether a file changed on disk since it was last read (its modification time and size).
#[derive(Clone, Debug)]
pub struct Watch {
    path: PathBuf,
    seen: Option<(SystemTime, u64)>,
}

impl Watch {
    /// Watches `path`, as it is now.
    pub fn new(path: &Path) -> Self {
        Self {
            path: path.to_owned(),
            seen: stamp(path),
        }
    }

    /// True once for each change since the last call (or since it was made); a file that
    /// disappears is a change, and so is one that appears.
    pub fn changed(&mut self) -> bool {
        let now = stamp(&self.path);
        let changed = now != self.seen;
        self.seen = now;
        changed
    }
}

fn stamp(path: &Path) -> Option<(SystemTime, u64)> {
    let m = std::fs::metadata(path).ok()?;
    Some((m.modified().ok()?, m.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pace_settles_on_the_scale_that_meets_the_target() {
        // a frame costs 0.4 s at full scale, quadratic in the scale; 15 fps wanted
        let cost = |s: f32| 0.4 * f64::from(s * s);
        let mut pace = Pace::new(15.0);
        for _ in 0..40 {
            let s = pace.moving_scale();
            pace.moved(cost(s));
        }
        let s = pace.moving_scale();
        let ratio = (1.0 / 15.0) / cost(s);
        assert!((1.0..=1.5).contains(&ratio), "{s}: {}", cost(s));
        // and stays there
        pace.moved(cost(s));
        assert_eq!(pace.moving_scale(), s);
        assert_eq!(pace.still_scale(), 1.0);
        // a cheap scene stays at full scale; an impossible one stops at the floor
        let mut cheap = Pace::new(15.0);
        cheap.moved(0.001);
        assert_eq!(cheap.moving_scale(), 1.0);
        let mut heavy = Pace::new(15.0);
        for _ in 0..40 {
            heavy.moved(100.0);
        }
        assert_eq!(heavy.moving_scale(), MIN_SCALE);
        // nonsense times change nothing
        let before = heavy;
        heavy.moved(f64::NAN);
        heavy.moved(0.0);
        assert_eq!(heavy, before);
    }

    #[test]
    fn a_watch_sees_each_change_once() {
        let dir = std::env::temp_dir().join(format!("nimbus-watch-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("scene.toml");
        std::fs::write(&file, "a").unwrap();
        let mut w = Watch::new(&file);
        assert!(!w.changed());
        // a different size is a change even within the clock's resolution
        std::fs::write(&file, "abc").unwrap();
        assert!(w.changed());
        assert!(!w.changed());
        std::fs::remove_file(&file).unwrap();
        assert!(w.changed());
        std::fs::write(&file, "abcd").unwrap();
        assert!(w.changed());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
