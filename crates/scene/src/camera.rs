//! Maya's camera model (docs/shading.md §camera).
//!
//! Focal length in millimetres, film aperture in inches, a film fit that decides how the render's
//! aspect ratio meets the film's, film offset in inches, near/far clip, and orthographic cameras with
//! an orthographic width. The camera looks down its local −Z with +Y up. Everything is computed in
//! f64 and handed to the renderers as `clip_from_world` / `world_from_clip` (wgpu depth 0..1).

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3};

/// Millimetres per inch.
pub const MM_PER_INCH: f64 = 25.4;

/// How the film gate meets the render's aspect ratio (Maya `filmFit`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FilmFit {
    /// The resolution gate fits inside the film gate (Maya's default).
    #[default]
    Fill,
    /// The film's horizontal aperture spans the image width.
    Horizontal,
    /// The film's vertical aperture spans the image height.
    Vertical,
    /// The film gate fits inside the resolution gate.
    Overscan,
}

impl FilmFit {
    /// Maya's enum index (0 Fill, 1 Horizontal, 2 Vertical, 3 Overscan).
    pub fn from_maya(index: i64) -> Option<Self> {
        Some(match index {
            0 => Self::Fill,
            1 => Self::Horizontal,
            2 => Self::Vertical,
            3 => Self::Overscan,
            _ => return None,
        })
    }
}

/// A Maya camera and where it stands.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Maya `focalLength`, millimetres (35).
    pub focal_length: f64,
    /// Maya `horizontalFilmAperture`, inches (1.417).
    pub horizontal_film_aperture: f64,
    /// Maya `verticalFilmAperture`, inches (0.945).
    pub vertical_film_aperture: f64,
    /// Maya `filmFit` (fill).
    pub film_fit: FilmFit,
    /// Maya `horizontalFilmOffset`, inches (0): positive looks to the right.
    pub horizontal_film_offset: f64,
    /// Maya `verticalFilmOffset`, inches (0): positive looks up.
    pub vertical_film_offset: f64,
    /// Maya `nearClipPlane` (0.1).
    pub near_clip: f64,
    /// Maya `farClipPlane` (10000).
    pub far_clip: f64,
    /// Maya `orthographic` (false).
    pub orthographic: bool,
    /// Maya `orthographicWidth`, world units across the horizontal film aperture (30).
    pub orthographic_width: f64,
    /// The camera's world transform (its local −Z is the view direction).
    pub world_from_view: DMat4,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            focal_length: 35.0,
            horizontal_film_aperture: 1.417,
            vertical_film_aperture: 0.945,
            film_fit: FilmFit::Fill,
            horizontal_film_offset: 0.0,
            vertical_film_offset: 0.0,
            near_clip: 0.1,
            far_clip: 10000.0,
            orthographic: false,
            orthographic_width: 30.0,
            world_from_view: DMat4::IDENTITY,
        }
    }
}

/// A ray in world space: `origin + t·direction`, `direction` of unit length, `t` in [t_near, t_far].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts (on the near plane).
    pub origin: Vec3,
    /// Unit direction.
    pub direction: Vec3,
    /// Distance along the ray to the far clip plane.
    pub t_far: f32,
}

/// The transform of an object at `eye` looking at `target` with `up` roughly up (local −Z forward).
pub fn look_at(eye: DVec3, target: DVec3, up: DVec3) -> DMat4 {
    DMat4::look_at_rh(eye, target, up).inverse()
}

impl Camera {
    /// The film gate actually used at image aspect `aspect` = width/height, in inches (w, h),
    /// after the film fit.
    pub fn fitted_film(&self, aspect: f64) -> (f64, f64) {
        let (hfa, vfa) = (self.horizontal_film_aperture, self.vertical_film_aperture);
        let film_aspect = hfa / vfa;
        let horizontal = match self.film_fit {
            FilmFit::Horizontal => true,
            FilmFit::Vertical => false,
            FilmFit::Fill => aspect >= film_aspect,
            FilmFit::Overscan => aspect < film_aspect,
        };
        if horizontal {
            (hfa, hfa / aspect)
        } else {
            (vfa * aspect, vfa)
        }
    }

    /// `clip_from_view` for an image of aspect `aspect` (right-handed view, depth 0 at near, 1 at far).
    pub fn clip_from_view(&self, aspect: f64) -> DMat4 {
        let (fw, fh) = self.fitted_film(aspect);
        let (n, f) = (self.near_clip, self.far_clip);
        if self.orthographic {
            // world units per inch of film
            let s = self.orthographic_width / self.horizontal_film_aperture;
            let (hw, hh) = (0.5 * fw * s, 0.5 * fh * s);
            let (ox, oy) = (
                self.horizontal_film_offset * s,
                self.vertical_film_offset * s,
            );
            DMat4::from_cols(
                DVec4::new(1.0 / hw, 0.0, 0.0, 0.0),
                DVec4::new(0.0, 1.0 / hh, 0.0, 0.0),
                DVec4::new(0.0, 0.0, 1.0 / (n - f), 0.0),
                DVec4::new(-ox / hw, -oy / hh, n / (n - f), 1.0),
            )
        } else {
            // half extents and offsets of the film at unit distance from the lens
            let per_mm = 1.0 / self.focal_length;
            let (hw, hh) = (
                0.5 * fw * MM_PER_INCH * per_mm,
                0.5 * fh * MM_PER_INCH * per_mm,
            );
            let ox = self.horizontal_film_offset * MM_PER_INCH * per_mm;
            let oy = self.vertical_film_offset * MM_PER_INCH * per_mm;
            // x_ndc = (x/−z − ox)/hw, depth = f(z + n)/(z(n − f))
            DMat4::from_cols(
                DVec4::new(1.0 / hw, 0.0, 0.0, 0.0),
                DVec4::new(0.0, 1.0 / hh, 0.0, 0.0),
                DVec4::new(ox / hw, oy / hh, f / (n - f), -1.0),
                DVec4::new(0.0, 0.0, n * f / (n - f), 0.0),
            )
        }
    }

    /// `clip_from_world` for an image of aspect `aspect`.
    pub fn clip_from_world(&self, aspect: f64) -> DMat4 {
        self.clip_from_view(aspect) * self.world_from_view.inverse()
    }

    /// The camera's position in world space.
    pub fn position(&self) -> DVec3 {
        self.world_from_view.w_axis.truncate()
    }

    /// The direction the camera looks, in world space (its −Z), unit length.
    pub fn forward(&self) -> DVec3 {
        self.world_from_view
            .transform_vector3(DVec3::NEG_Z)
            .normalize()
    }

    /// Where a world point lands: normalised device coordinates (x, y in [−1, 1] across the image,
    /// y up; depth in [0, 1]); `None` behind the camera.
    pub fn project(&self, aspect: f64, world: DVec3) -> Option<DVec3> {
        let clip = self.clip_from_world(aspect) * world.extend(1.0);
        (clip.w > 0.0).then(|| clip.truncate() / clip.w)
    }
}

/// How a stereo pair's eyes look (Maya's stereoRigCamera `stereo`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StereoMode {
    /// Parallel eyes whose film is offset so that their frusta meet at the zero-parallax
    /// distance: no vertical parallax (Maya's Off-Axis, the default).
    #[default]
    OffAxis,
    /// Eyes turned in to meet at the zero-parallax distance ("toe-in").
    Converged,
    /// Parallel eyes, no offset: zero parallax at infinity.
    Parallel,
}

/// A stereo pair around a camera: Maya's `interaxialSeparation` (world units between the eyes)
/// and `zeroParallax` (the distance in front of the camera where the eyes agree).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stereo {
    /// How the eyes look.
    pub mode: StereoMode,
    /// The distance between the eyes, world units.
    pub interaxial: f64,
    /// Where the eyes' images agree (zero parallax), world units in front of the camera.
    pub zero_parallax: f64,
}

/// One eye of a stereo pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Eye {
    /// Half the interaxial to the camera's left (−X).
    Left,
    /// Half the interaxial to its right (+X).
    Right,
}

impl Camera {
    /// The camera of `eye` of a stereo pair: moved half the interaxial along the camera's X,
    /// and for off-axis its film offset by (interaxial/2)·focal/zero_parallax toward the
    /// centre (Maya's rig: the frusta meet at the zero-parallax plane), for converged turned
    /// by atan((interaxial/2)/zero_parallax) toward it, for parallel left as it is. An
    /// orthographic camera's eyes are only moved (parallel).
    pub fn eye(&self, stereo: &Stereo, eye: Eye) -> Camera {
        let side = match eye {
            Eye::Left => -1.0,
            Eye::Right => 1.0,
        };
        let half = 0.5 * stereo.interaxial;
        let mut c = self.clone();
        let shift = DMat4::from_translation(DVec3::new(side * half, 0.0, 0.0));
        c.world_from_view = self.world_from_view * shift;
        if self.orthographic || stereo.zero_parallax <= 0.0 {
            return c;
        }
        match stereo.mode {
            StereoMode::Parallel => {}
            StereoMode::OffAxis => {
                // the film shifts toward the centre: a point on the axis at the zero-parallax
                // distance lands where it lands for the centre camera
                let offset_mm = -side * half * self.focal_length / stereo.zero_parallax;
                c.horizontal_film_offset += offset_mm / MM_PER_INCH;
            }
            StereoMode::Converged => {
                let angle = (half / stereo.zero_parallax).atan();
                // the left eye turns right (toward +X), the right eye left
                c.world_from_view *= DMat4::from_rotation_y(side * angle);
            }
        }
        c
    }
}

/// Generates the primary rays of one image: the inverse view-projection, as the GPU does it.
#[derive(Clone, Copy, Debug)]
pub struct RayGenerator {
    clip_from_world: DMat4,
    world_from_clip: DMat4,
    width: u32,
    height: u32,
}

impl RayGenerator {
    /// Rays of `camera` for a `width`×`height` image.
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let aspect = width as f64 / height as f64;
        let clip_from_world = camera.clip_from_world(aspect);
        Self {
            clip_from_world,
            world_from_clip: clip_from_world.inverse(),
            width,
            height,
        }
    }

    /// The `world_from_clip` matrix in f32, for the GPU records.
    pub fn world_from_clip(&self) -> Mat4 {
        self.world_from_clip.as_mat4()
    }

    /// The `clip_from_world` matrix in f32 (the GPU's visibility pass draws with it).
    pub fn clip_from_world(&self) -> Mat4 {
        self.clip_from_world.as_mat4()
    }

    /// The ray through image position (`px`, `py`) in pixels, (0, 0) the top-left corner of the
    /// image and (width, height) the bottom-right.
    pub fn ray(&self, px: f64, py: f64) -> Ray {
        let x = 2.0 * px / self.width as f64 - 1.0;
        let y = 1.0 - 2.0 * py / self.height as f64;
        let unproject = |depth: f64| {
            let p = self.world_from_clip * DVec4::new(x, y, depth, 1.0);
            p.truncate() / p.w
        };
        let (near, far) = (unproject(0.0), unproject(1.0));
        let span = far - near;
        let length = span.length();
        Ray {
            origin: near.as_vec3(),
            direction: (span / length).as_vec3(),
            t_far: length as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stereo_eyes_agree_at_the_zero_parallax_distance() {
        let centre = Camera {
            world_from_view: look_at(
                DVec3::new(1.0, 2.0, 9.0),
                DVec3::new(0.0, 0.5, 0.0),
                DVec3::Y,
            ),
            ..Camera::default()
        };
        let aspect = 4.0 / 3.0;
        let stereo = Stereo {
            mode: StereoMode::OffAxis,
            interaxial: 0.4,
            zero_parallax: 6.0,
        };
        let (left, right) = (
            centre.eye(&stereo, Eye::Left),
            centre.eye(&stereo, Eye::Right),
        );
        // the eyes stand the interaxial apart along the camera's X
        let x_axis = centre.world_from_view.x_axis.truncate();
        assert!((right.position() - left.position() - 0.4 * x_axis).length() < 1e-12);
        // the off-axis formula: each eye's ray through p meets the plane z = −ZP (centre view
        // space) inside the centre camera's window there, which both eyes share
        let (fw, fh) = centre.fitted_film(aspect);
        let w = 0.5 * fw * MM_PER_INCH / centre.focal_length * stereo.zero_parallax;
        let h = 0.5 * fh * MM_PER_INCH / centre.focal_length * stereo.zero_parallax;
        let view_from_world = centre.world_from_view.inverse();
        for p in [
            DVec3::new(0.3, 0.2, -1.0),
            DVec3::new(-1.0, 0.5, 2.0),
            DVec3::new(2.0, -1.0, -5.0),
        ] {
            let q = view_from_world.transform_point3(p);
            for (cam, ex) in [(&left, -0.2), (&right, 0.2)] {
                let t = stereo.zero_parallax / -q.z;
                let x = ex + (q.x - ex) * t;
                let y = q.y * t;
                let ndc = cam.project(aspect, p).unwrap();
                assert!((ndc.x - x / w).abs() < 1e-9, "{p}: {} vs {}", ndc.x, x / w);
                assert!((ndc.y - y / h).abs() < 1e-9);
            }
        }
        // zero parallax on the zero-parallax plane, behind it positive, in front negative
        let at = |d: f64, x: f64| {
            centre
                .world_from_view
                .transform_point3(DVec3::new(x, 0.3, -d))
        };
        let parallax =
            |p: DVec3| right.project(aspect, p).unwrap().x - left.project(aspect, p).unwrap().x;
        for x in [-1.0, 0.0, 1.5] {
            assert!(parallax(at(6.0, x)).abs() < 1e-12);
            assert!(parallax(at(12.0, x)) > 0.01 && parallax(at(3.0, x)) < -0.01);
        }
        // converged eyes meet on the axis at the zero-parallax distance; parallel ones at infinity
        let toe = Stereo {
            mode: StereoMode::Converged,
            ..stereo
        };
        let (l, r) = (centre.eye(&toe, Eye::Left), centre.eye(&toe, Eye::Right));
        let p = at(6.0, 0.0) - centre.world_from_view.y_axis.truncate() * 0.3;
        assert!(l.project(aspect, p).unwrap().x.abs() < 1e-9);
        assert!(r.project(aspect, p).unwrap().x.abs() < 1e-9);
        let flat = Stereo {
            mode: StereoMode::Parallel,
            ..stereo
        };
        let (l, r) = (centre.eye(&flat, Eye::Left), centre.eye(&flat, Eye::Right));
        let far = at(1e9, 0.5);
        let d = r.project(aspect, far).unwrap().x - l.project(aspect, far).unwrap().x;
        assert!(d.abs() < 1e-6, "{d}");
    }

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).abs().max_element() < 1e-9
    }

    /// A 49.45 mm lens on 1.417 in film, horizontal fit: 36 mm / 2 / 49.45 = tan(20.0°).
    #[test]
    fn horizontal_fit_projects_the_field_of_view_edge_to_the_image_edge() {
        let cam = Camera {
            focal_length: 18.0 / 20f64.to_radians().tan(),
            horizontal_film_aperture: 36.0 / MM_PER_INCH,
            film_fit: FilmFit::Horizontal,
            ..Camera::default()
        };
        // a point at 20° to the right of the axis, 5 units away → x_ndc = 1
        let p = DVec3::new(5.0 * 20f64.to_radians().tan(), 0.0, -5.0);
        let ndc = cam.project(4.0 / 3.0, p).unwrap();
        assert!((ndc.x - 1.0).abs() < 1e-9 && ndc.y.abs() < 1e-12, "{ndc}");
        // the same height above the axis lands at y = 4/3 (off the 4:3 image)
        let ndc = cam.project(4.0 / 3.0, DVec3::new(0.0, p.x, -5.0)).unwrap();
        assert!((ndc.y - 4.0 / 3.0).abs() < 1e-9);
    }

    #[test]
    fn each_film_fit_chooses_the_right_axis() {
        let cam = |film_fit| Camera {
            film_fit,
            ..Camera::default()
        };
        // film aspect 1.417/0.945 ≈ 1.4995
        let wide = 2.0; // wider than the film
        let tall = 1.0;
        assert_eq!(cam(FilmFit::Horizontal).fitted_film(tall), (1.417, 1.417));
        assert_eq!(cam(FilmFit::Vertical).fitted_film(wide), (1.89, 0.945));
        // fill: the image lies inside the film gate
        assert_eq!(cam(FilmFit::Fill).fitted_film(wide), (1.417, 0.7085));
        assert_eq!(cam(FilmFit::Fill).fitted_film(tall), (0.945, 0.945));
        // overscan: the film gate lies inside the image
        assert_eq!(cam(FilmFit::Overscan).fitted_film(wide), (1.89, 0.945));
        assert_eq!(cam(FilmFit::Overscan).fitted_film(tall), (1.417, 1.417));
    }

    #[test]
    fn film_offset_shifts_the_image() {
        let cam = Camera {
            horizontal_film_offset: 0.1,
            film_fit: FilmFit::Horizontal,
            ..Camera::default()
        };
        // the optical axis moves left by offset/(half aperture) = 0.1/0.7085 in ndc
        let ndc = cam.project(1.5, DVec3::new(0.0, 0.0, -3.0)).unwrap();
        assert!((ndc.x + 0.1 / 0.7085).abs() < 1e-9, "{ndc}");
    }

    #[test]
    fn depth_is_zero_at_near_and_one_at_far() {
        let cam = Camera::default();
        assert!(
            cam.project(1.5, DVec3::new(0.0, 0.0, -0.1))
                .unwrap()
                .z
                .abs()
                < 1e-9
        );
        assert!((cam.project(1.5, DVec3::new(0.0, 0.0, -10000.0)).unwrap().z - 1.0).abs() < 1e-9);
        assert!(cam.project(1.5, DVec3::new(0.0, 0.0, 1.0)).is_none());
    }

    #[test]
    fn orthographic_width_spans_the_horizontal_aperture() {
        let cam = Camera {
            orthographic: true,
            orthographic_width: 10.0,
            film_fit: FilmFit::Horizontal,
            ..Camera::default()
        };
        let ndc = cam.project(2.0, DVec3::new(5.0, 2.5, -50.0)).unwrap();
        assert!(
            close(DVec3::new(ndc.x, ndc.y, 0.0), DVec3::new(1.0, 1.0, 0.0)),
            "{ndc}"
        );
        let rays = RayGenerator::new(&cam, 200, 100);
        let r = rays.ray(0.0, 0.0);
        assert!((r.direction - Vec3::NEG_Z).length() < 1e-6);
        assert!((r.origin.x + 5.0).abs() < 1e-4 && (r.origin.y - 2.5).abs() < 1e-4);
    }

    #[test]
    fn look_at_rays_point_at_the_target() {
        let cam = Camera {
            world_from_view: look_at(DVec3::new(0.0, 0.0, 2.0), DVec3::ZERO, DVec3::Y),
            ..Camera::default()
        };
        let r = RayGenerator::new(&cam, 800, 600).ray(400.0, 300.0);
        assert!((r.direction - Vec3::NEG_Z).length() < 1e-6);
        assert!((r.origin - Vec3::new(0.0, 0.0, 1.9)).length() < 1e-5);
        assert!(close(cam.position(), DVec3::new(0.0, 0.0, 2.0)));
        // the top-left pixel corner looks up and to the left
        let c = RayGenerator::new(&cam, 800, 600).ray(0.0, 0.0).direction;
        assert!(c.x < 0.0 && c.y > 0.0);
    }
}
