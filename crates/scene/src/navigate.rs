//! Maya's camera navigation, as a viewer drives it (issue 13's `nimbus view`), without a window:
//! tumble (Alt+LMB) turns the camera around its centre of interest with world +Y kept up,
//! track (Alt+MMB) slides camera and centre of interest so the point under the cursor follows it,
//! dolly (Alt+RMB, the wheel) moves toward the centre of interest (an orthographic camera's width
//! shrinks instead), frame (F) fits bounds in view; and the view saved back as a scene file's
//! `[camera]`.

use crate::camera::{Camera, MM_PER_INCH, look_at};
use crate::scene::CameraSpec;
use glam::{DMat4, DVec3};

/// Degrees a tumble turns per pixel dragged (Maya's default feel).
pub const TUMBLE_DEGREES_PER_PIXEL: f64 = 0.25;
/// How much one wheel notch dollies (the viewer counts 40 pixels of Alt+RMB drag as a notch): the
/// distance to the centre of interest shrinks by this factor.
pub const DOLLY_PER_NOTCH: f64 = 0.85;

/// A camera and the point it turns around.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    /// The camera (its transform is what navigation changes).
    pub camera: Camera,
    /// Maya's centre of interest: what tumbling turns around and dollying moves toward.
    pub centre_of_interest: DVec3,
}

impl Orbit {
    /// `camera`, turning around the point `distance` in front of it.
    pub fn new(camera: Camera, distance: f64) -> Self {
        let forward = camera.forward();
        let centre_of_interest = camera.position() + forward * distance.max(1e-6);
        Self {
            camera,
            centre_of_interest,
        }
    }

    /// The distance from the camera to its centre of interest.
    pub fn distance(&self) -> f64 {
        (self.centre_of_interest - self.camera.position()).length()
    }

    /// Puts the camera at `eye` looking at the centre of interest, world +Y up (straight up or
    /// down it keeps its last right axis).
    fn place(&mut self, eye: DVec3) {
        let forward = (self.centre_of_interest - eye).normalize();
        let up = if forward.cross(DVec3::Y).length() < 1e-9 {
            self.camera
                .world_from_view
                .transform_vector3(DVec3::X)
                .cross(forward)
        } else {
            DVec3::Y
        };
        self.camera.world_from_view = look_at(eye, self.centre_of_interest, up);
    }

    /// Tumbles by a drag of (`dx`, `dy`) pixels: around world +Y by −dx, and up or down by −dy,
    /// short of the poles.
    pub fn tumble(&mut self, dx: f64, dy: f64) {
        let offset = self.camera.position() - self.centre_of_interest;
        let r = offset.length();
        let yaw = offset.x.atan2(offset.z) - (dx * TUMBLE_DEGREES_PER_PIXEL).to_radians();
        let limit = 89.9f64.to_radians();
        let pitch = ((offset.y / r).clamp(-1.0, 1.0).asin()
            + (dy * TUMBLE_DEGREES_PER_PIXEL).to_radians())
        .clamp(-limit, limit);
        let dir = DVec3::new(
            pitch.cos() * yaw.sin(),
            pitch.sin(),
            pitch.cos() * yaw.cos(),
        );
        self.place(self.centre_of_interest + dir * r);
    }

    /// World units one pixel spans at the centre of interest, for an image `height` pixels tall
    /// at aspect `aspect`.
    pub fn units_per_pixel(&self, aspect: f64, height: u32) -> f64 {
        let (_, film_h) = self.camera.fitted_film(aspect);
        let across = if self.camera.orthographic {
            film_h * self.camera.orthographic_width / self.camera.horizontal_film_aperture
        } else {
            film_h * MM_PER_INCH / self.camera.focal_length * self.distance()
        };
        across / f64::from(height.max(1))
    }

    /// Tracks by a drag of (`dx`, `dy`) pixels (right, down): the camera and its centre of
    /// interest slide in the view plane so that what was under the cursor stays under it.
    pub fn track(&mut self, dx: f64, dy: f64, aspect: f64, height: u32) {
        let k = self.units_per_pixel(aspect, height);
        let m = self.camera.world_from_view;
        let slide = m.transform_vector3(DVec3::new(-dx * k, dy * k, 0.0));
        self.camera.world_from_view = DMat4::from_translation(slide) * m;
        self.centre_of_interest += slide;
    }

    /// Dollies by `notches` wheel notches (positive: in): the distance to the centre of interest
    /// shrinks by DOLLY_PER_NOTCH a notch; an orthographic camera's width does.
    pub fn dolly(&mut self, notches: f64) {
        let factor = DOLLY_PER_NOTCH.powf(notches);
        if self.camera.orthographic {
            self.camera.orthographic_width = (self.camera.orthographic_width * factor).max(1e-6);
            return;
        }
        let offset = self.camera.position() - self.centre_of_interest;
        let eye = self.centre_of_interest + offset * factor.max(1e-9);
        let m = self.camera.world_from_view;
        self.camera.world_from_view = DMat4::from_translation(eye - self.camera.position()) * m;
    }

    /// Frames the box `lo`–`hi` (F): the centre of interest at its middle, the camera along its
    /// current view as far back as the box's bounding sphere needs to fit the narrower field of
    /// view (an orthographic camera's width fits the sphere).
    pub fn frame(&mut self, lo: DVec3, hi: DVec3, aspect: f64) {
        let centre = 0.5 * (lo + hi);
        let radius = (0.5 * (hi - lo).length()).max(1e-6);
        let forward = self.camera.forward();
        let (fw, fh) = self.camera.fitted_film(aspect);
        if self.camera.orthographic {
            // the sphere's diameter across the narrower side of the film
            let narrow = fw.min(fh) / self.camera.horizontal_film_aperture;
            self.camera.orthographic_width = 2.0 * radius / narrow;
            self.centre_of_interest = centre;
            self.place(centre - forward * (radius + self.camera.near_clip + 1.0));
            return;
        }
        let half = (0.5 * fw.min(fh) * MM_PER_INCH / self.camera.focal_length).atan();
        let distance = radius / half.sin();
        self.centre_of_interest = centre;
        self.place(centre - forward * distance);
    }

    /// The view as a scene file's `[camera]`: the camera's lens and film, `eye` at its position,
    /// `target` at the centre of interest, `up` its up axis.
    pub fn camera_spec(&self) -> CameraSpec {
        let c = &self.camera;
        let up = c.world_from_view.transform_vector3(DVec3::Y).normalize();
        CameraSpec {
            focal_length: c.focal_length,
            horizontal_film_aperture: c.horizontal_film_aperture,
            vertical_film_aperture: c.vertical_film_aperture,
            film_fit: c.film_fit,
            horizontal_film_offset: c.horizontal_film_offset,
            vertical_film_offset: c.vertical_film_offset,
            near_clip: c.near_clip,
            far_clip: c.far_clip,
            orthographic: c.orthographic,
            orthographic_width: c.orthographic_width,
            eye: Some(c.position().to_array()),
            target: Some(self.centre_of_interest.to_array()),
            up: up.to_array(),
            ..CameraSpec::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orbit() -> Orbit {
        let camera = Camera {
            world_from_view: look_at(
                DVec3::new(3.0, 2.0, 6.0),
                DVec3::new(0.0, 0.5, 0.0),
                DVec3::Y,
            ),
            ..Camera::default()
        };
        let d = (DVec3::new(3.0, 2.0, 6.0) - DVec3::new(0.0, 0.5, 0.0)).length();
        Orbit::new(camera, d)
    }

    fn centred(o: &Orbit) -> bool {
        let ndc = o.camera.project(4.0 / 3.0, o.centre_of_interest).unwrap();
        ndc.x.abs() < 1e-9 && ndc.y.abs() < 1e-9
    }

    #[test]
    fn tumbling_turns_around_the_centre_of_interest_without_roll() {
        let mut o = orbit();
        let r = o.distance();
        assert!((o.centre_of_interest - DVec3::new(0.0, 0.5, 0.0)).length() < 1e-9);
        let start = o.camera.position();
        for (dx, dy) in [(40.0, 0.0), (0.0, -25.0), (-13.0, 60.0), (500.0, 900.0)] {
            o.tumble(dx, dy);
            assert!((o.distance() - r).abs() < 1e-9);
            assert!(centred(&o));
            // the right axis stays level: no roll
            let right = o.camera.world_from_view.transform_vector3(DVec3::X);
            assert!(right.y.abs() < 1e-9, "{right}");
        }
        // a full turn around +Y (1440 px at 0.25°) comes back where it started
        let mut o = orbit();
        o.tumble(1440.0, 0.0);
        assert!((o.camera.position() - start).length() < 1e-9);
        // dragging right moves the camera to its left around the centre (the scene turns right
        // under the cursor, as in Maya)
        let mut o = orbit();
        let right = o.camera.world_from_view.transform_vector3(DVec3::X);
        o.tumble(10.0, 0.0);
        assert!((o.camera.position() - start).dot(right) < 0.0);
    }

    #[test]
    fn tracking_keeps_the_point_under_the_cursor() {
        let mut o = orbit();
        let (aspect, height) = (4.0 / 3.0, 600);
        let coi = o.centre_of_interest;
        o.track(120.0, -45.0, aspect, height);
        // the old centre of interest moved 120 px right and 45 px up on screen
        let ndc = o.camera.project(aspect, coi).unwrap();
        let px = ndc.x * 0.5 * f64::from(height) * aspect;
        let py = -ndc.y * 0.5 * f64::from(height);
        assert!(
            (px - 120.0).abs() < 1e-6 && (py + 45.0).abs() < 1e-6,
            "{px} {py}"
        );
        assert!(centred(&o));
    }

    #[test]
    fn dollying_moves_toward_the_centre_and_framing_fits_the_bounds() {
        let mut o = orbit();
        let r = o.distance();
        o.dolly(2.0);
        assert!((o.distance() - r * DOLLY_PER_NOTCH * DOLLY_PER_NOTCH).abs() < 1e-9);
        assert!(centred(&o));
        o.dolly(-2.0);
        assert!((o.distance() - r).abs() < 1e-9);
        let (lo, hi) = (DVec3::new(-2.0, 0.0, -1.0), DVec3::new(4.0, 3.0, 1.0));
        for aspect in [4.0 / 3.0, 0.5, 2.5] {
            let mut o = orbit();
            o.frame(lo, hi, aspect);
            assert!(centred(&o) && (o.centre_of_interest - 0.5 * (lo + hi)).length() < 1e-9);
            let mut widest: f64 = 0.0;
            for i in 0..8 {
                let p = DVec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                let ndc = o.camera.project(aspect, p).unwrap();
                assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0, "{aspect}: {ndc}");
                widest = widest.max(ndc.x.abs()).max(ndc.y.abs());
            }
            // tight: the bounding sphere touches the narrower side; a box's corners come close
            assert!(widest > 0.6, "{aspect}: {widest}");
        }
    }

    #[test]
    fn the_saved_camera_resolves_to_the_same_view() {
        let mut o = orbit();
        o.tumble(37.0, -12.0);
        o.track(10.0, 5.0, 1.5, 400);
        o.dolly(1.0);
        let spec = o.camera_spec();
        let text = format!("[camera]\n{}", toml::to_string(&spec).unwrap());
        let path = std::path::Path::new("view.toml");
        let file = crate::scene::SceneFile::parse(&text, path).unwrap();
        let scene = file.resolve(path, &crate::scene::NoFiles).unwrap();
        let (a, b) = (scene.camera.world_from_view, o.camera.world_from_view);
        assert!(a.abs_diff_eq(b, 1e-9), "{a} vs {b}");
    }
}

#[cfg(test)]
mod save_tests {
    use crate::scene::{NoFiles, SceneFile};
    use std::path::Path;

    /// A viewer's Save: every example, edited as the panel and the camera edit it, written as TOML
    /// and read back, resolves to the same scene.
    #[test]
    fn an_edited_scene_saves_and_reads_back_the_same() {
        let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
        let mut seen = 0;
        for entry in std::fs::read_dir(&examples).unwrap() {
            let path = entry.unwrap().path().join("scene.toml");
            if !path.exists() {
                continue;
            }
            let mut file = SceneFile::read(&path).unwrap();
            // examples with mesh files read them; those without resolve with no loader
            let has_files = !file.meshes.iter().all(|m| m.file.is_none());
            // edits: a ramp point moved and one added, a bias, a light's colour, the camera
            if let Some(c) = file.containers.first_mut() {
                let mut points = Vec::from(c.shading.color.clone());
                points[0].position = 0.05;
                let mut extra = points[0];
                extra.position = 0.9;
                points.push(extra);
                c.shading.color = crate::ramp::Ramp::new(points);
                c.shading.opacity_input_bias = 0.25;
            }
            if let Some(l) = file.lights.first_mut() {
                l.color = [0.9, 0.8, 0.7];
            }
            file.camera.eye = Some([1.0, 2.0, 3.0]);
            file.camera.target = Some([0.0, 0.1, 0.0]);
            let text = file.to_toml().unwrap();
            let back = SceneFile::parse(&text, &path).unwrap();
            assert_eq!(back, file, "{}", path.display());
            if !has_files {
                let (a, b) = (
                    file.resolve(&path, &NoFiles).unwrap(),
                    back.resolve(&path, &NoFiles).unwrap(),
                );
                assert_eq!(a.camera, b.camera);
                assert_eq!(a.lights, b.lights);
                for (x, y) in a.containers.iter().zip(&b.containers) {
                    assert_eq!(x.shading, y.shading);
                }
            }
            seen += 1;
        }
        assert!(seen >= 8, "{seen} examples");
    }
}
