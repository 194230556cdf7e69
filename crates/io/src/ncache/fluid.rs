//! Fluid channels to nimbus grids (the writer is write.rs). The velocity layout and how it
//! round-trips are described at [`FluidFrame`].

use std::path::Path;

use glam::{UVec3, Vec3};
use nimbus_scene::grid::{Grids, ScalarGrid, VectorGrid};

use super::error::{Error, Result};
use super::{Channel, ChannelData, Description, Frame};

/// A fluid shape's grids at one time.
///
/// Velocity in a Maya fluid cache is face-centred: one `FloatArray` holding the x components on
/// the (nx+1)·ny·nz x-faces, then the y components on the nx·(ny+1)·nz y-faces, then the z
/// components on the nx·ny·(nz+1) z-faces, each block x fastest. Reading averages the two faces of
/// each voxel; a cell-centred velocity (3·nx·ny·nz floats, x y z per voxel, or nx·ny·nz vectors)
/// is accepted too. [`write_fluid`] interpolates the voxel-centre velocity to the faces (the mean
/// of the two voxels beside a face; the outer faces take the outermost voxel), so a written and
/// re-read velocity is the original smoothed by the ¼ ½ ¼ filter along each component's own axis:
/// exact inside for fields linear along that axis, and never further from the original than half
/// the largest step between neighbouring voxels (a quarter of it at the outer voxels).
#[derive(Clone, Debug)]
pub struct FluidFrame {
    /// Voxels per axis (`<shape>_resolution`).
    pub resolution: UVec3,
    /// The auto-resize offset (`<shape>_offset`; zero when absent), in the fluid's local units.
    pub offset: Vec3,
    /// Density, temperature, fuel, pressure, falloff and velocity (at voxel centres), as present.
    pub grids: Grids,
    /// Colour (`<shape>_color`), if cached.
    pub color: Option<VectorGrid>,
}

impl Description {
    /// Reads the grids of fluid `shape` at `frame`. The grid size is the `<shape>_resolution`
    /// channel (or, without one, the `<shape>.resolutionW/H/D` extra lines); every grid
    /// channel's element count must match it.
    pub fn read_fluid(&self, shape: &str, frame: f64) -> Result<FluidFrame> {
        let (path, frame) = self.read_frame_at(frame)?;
        let fallback = extra_resolution(&self.extra, shape);
        fluid(&path, shape, frame, fallback)
    }
}

impl Frame {
    /// The grids of fluid `shape` in this sample; `path` names the data file in errors.
    pub fn into_fluid(self, path: &Path, shape: &str) -> Result<FluidFrame> {
        fluid(path, shape, self, None)
    }
}

/// `shape.resolutionW=10` etc. from the description's extra lines.
fn extra_resolution(extra: &[String], shape: &str) -> Option<UVec3> {
    let axis = |name: &str| {
        let key = format!("{shape}.{name}=");
        extra
            .iter()
            .find_map(|e| e.trim().strip_prefix(&key))
            .and_then(|v| v.trim().parse::<u32>().ok())
            .filter(|&n| n > 0)
    };
    Some(UVec3::new(
        axis("resolutionW")?,
        axis("resolutionH")?,
        axis("resolutionD")?,
    ))
}

/// The values of a channel as `f64`, flattened.
fn flat(data: &ChannelData) -> Vec<f64> {
    match data {
        ChannelData::Float(v) => v.iter().map(|&x| f64::from(x)).collect(),
        ChannelData::Double(v) => v.clone(),
        ChannelData::Vector(v) => v.iter().flatten().map(|&x| f64::from(x)).collect(),
        ChannelData::DoubleVector(v) => v.iter().flatten().copied().collect(),
    }
}

/// Exactly three values of a small channel (`_resolution`, `_offset`).
fn three(path: &Path, c: &Channel) -> Result<[f64; 3]> {
    let v = flat(&c.data);
    match v.as_slice() {
        &[a, b, c] => Ok([a, b, c]),
        _ => Err(Error::Corrupt {
            path: path.to_path_buf(),
            message: format!(
                "channel `{}` holds {} values, expected 3 (x y z)",
                c.name,
                v.len()
            ),
        }),
    }
}

fn resolution_of(path: &Path, c: &Channel) -> Result<UVec3> {
    let v = three(path, c)?;
    let mut r = [0u32; 3];
    for (slot, x) in r.iter_mut().zip(v) {
        if !(x.is_finite() && x >= 1.0 && x <= f64::from(u32::MAX) && x.fract() == 0.0) {
            return Err(Error::Corrupt {
                path: path.to_path_buf(),
                message: format!(
                    "channel `{}` holds {v:?}, expected three positive whole voxel counts",
                    c.name
                ),
            });
        }
        *slot = x as u32;
    }
    Ok(UVec3::from_array(r))
}

/// Scalar values per component block and voxel counts, as u128 so nothing overflows.
pub(super) struct Counts {
    pub(super) voxels: u128,
    pub(super) faces: [u128; 3],
}

impl Counts {
    pub(super) fn new(r: UVec3) -> Self {
        let (x, y, z) = (u128::from(r.x), u128::from(r.y), u128::from(r.z));
        Self {
            voxels: x * y * z,
            faces: [(x + 1) * y * z, x * (y + 1) * z, x * y * (z + 1)],
        }
    }

    pub(super) fn face_total(&self) -> u128 {
        self.faces.iter().sum()
    }
}

fn mismatch(path: &Path, channel: &str, found: usize, r: UVec3, expected: String) -> Error {
    Error::ResolutionMismatch {
        path: path.to_path_buf(),
        channel: channel.to_owned(),
        found,
        resolution: r.to_array(),
        expected,
    }
}

fn grid_error(path: &Path, channel: &str, e: impl std::fmt::Display) -> Error {
    Error::Corrupt {
        path: path.to_path_buf(),
        message: format!("channel `{channel}`: {e}"),
    }
}

fn wrong_type(path: &Path, channel: &str, data: &ChannelData, expected: &str) -> Error {
    Error::ChannelType {
        path: path.to_path_buf(),
        channel: channel.to_owned(),
        found: data.kind().name().to_owned(),
        expected: expected.to_owned(),
    }
}

/// A one-value-per-voxel channel.
fn scalar_grid(path: &Path, c: Channel, r: UVec3) -> Result<ScalarGrid> {
    let Channel { name, data } = c;
    let voxels = Counts::new(r).voxels;
    let values = match data {
        ChannelData::Float(v) if v.len() as u128 == voxels => v,
        ChannelData::Double(v) if v.len() as u128 == voxels => {
            v.into_iter().map(|x| x as f32).collect()
        }
        ChannelData::Float(_) | ChannelData::Double(_) => {
            return Err(mismatch(path, &name, data.len(), r, voxels.to_string()));
        }
        other => {
            return Err(wrong_type(
                path,
                &name,
                &other,
                "FloatArray or DoubleArray (one value per voxel)",
            ));
        }
    };
    ScalarGrid::new(r, values).map_err(|e| grid_error(path, &name, e))
}

/// A per-voxel 3-vector channel: 3 values per voxel (x y z) or one vector per voxel; with
/// `faces_allowed` (velocity) also the face-centred layout.
fn vector_grid(path: &Path, c: Channel, r: UVec3, faces_allowed: bool) -> Result<VectorGrid> {
    let Channel { name, data } = c;
    let counts = Counts::new(r);
    let found = match &data {
        ChannelData::Vector(_) | ChannelData::DoubleVector(_) => data.len().saturating_mul(3),
        _ => data.len(),
    };
    let from_scalars = |s: &[f32]| -> Option<Vec<[f32; 3]>> {
        if s.len() as u128 == 3 * counts.voxels {
            Some(s.as_chunks::<3>().0.to_vec())
        } else if faces_allowed && s.len() as u128 == counts.face_total() {
            faces_to_centres(s, r, &counts)
        } else {
            None
        }
    };
    let vectors = match data {
        ChannelData::Vector(v) if v.len() as u128 == counts.voxels => Some(v),
        ChannelData::DoubleVector(v) if v.len() as u128 == counts.voxels => Some(
            v.into_iter()
                .map(|[x, y, z]| [x as f32, y as f32, z as f32])
                .collect(),
        ),
        ChannelData::Float(s) => from_scalars(&s),
        ChannelData::Double(s) => {
            from_scalars(&s.into_iter().map(|x| x as f32).collect::<Vec<f32>>())
        }
        _ => None,
    };
    let Some(vectors) = vectors else {
        let mut expected = format!("{} (3 per voxel)", 3 * counts.voxels);
        if faces_allowed {
            let [u, v, w] = counts.faces;
            expected += &format!(
                " or {} (face-centred: {u} + {v} + {w})",
                counts.face_total()
            );
        }
        return Err(mismatch(path, &name, found, r, expected));
    };
    VectorGrid::new(r, vectors).map_err(|e| grid_error(path, &name, e))
}

/// Voxel-centre velocity from the three face blocks (lengths already checked).
fn faces_to_centres(s: &[f32], r: UVec3, counts: &Counts) -> Option<Vec<[f32; 3]>> {
    let fu = usize::try_from(counts.faces[0]).ok()?;
    let fv = usize::try_from(counts.faces[1]).ok()?;
    let (u, rest) = s.split_at_checked(fu)?;
    let (v, w) = rest.split_at_checked(fv)?;
    let (nx, ny, nz) = (r.x as usize, r.y as usize, r.z as usize);
    let at = |a: &[f32], i: usize| a.get(i).copied().unwrap_or(0.0);
    let mut out = Vec::with_capacity(usize::try_from(counts.voxels).ok()?);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let ui = i + (nx + 1) * (j + ny * k);
                let vi = i + nx * (j + (ny + 1) * k);
                let wi = i + nx * (j + ny * k);
                out.push([
                    0.5 * (at(u, ui) + at(u, ui + 1)),
                    0.5 * (at(v, vi) + at(v, vi + nx)),
                    0.5 * (at(w, wi) + at(w, wi + nx * ny)),
                ]);
            }
        }
    }
    Some(out)
}
fn fluid(path: &Path, shape: &str, frame: Frame, fallback: Option<UVec3>) -> Result<FluidFrame> {
    let name = |suffix: &str| format!("{shape}_{suffix}");
    let available = || {
        let names: Vec<&str> = frame.channels.iter().map(|c| c.name.as_str()).collect();
        if names.is_empty() {
            "no channels".to_owned()
        } else {
            names.join(", ")
        }
    };
    let prefix = name("");
    if !frame.channels.iter().any(|c| c.name.starts_with(&prefix)) {
        return Err(Error::NoSuchChannel {
            path: path.to_path_buf(),
            channel: format!("{shape}_*"),
            available: available(),
        });
    }
    let resolution = match frame.channel(&name("resolution")) {
        Some(c) => resolution_of(path, c)?,
        None => fallback.ok_or_else(|| Error::NoSuchChannel {
            path: path.to_path_buf(),
            channel: name("resolution"),
            available: available(),
        })?,
    };
    let offset = match frame.channel(&name("offset")) {
        Some(c) => {
            let [x, y, z] = three(path, c)?;
            Vec3::new(x as f32, y as f32, z as f32)
        }
        None => Vec3::ZERO,
    };
    let mut out = FluidFrame {
        resolution,
        offset,
        grids: Grids::default(),
        color: None,
    };
    for c in frame.channels {
        let Some(property) = c.name.strip_prefix(&prefix) else {
            continue;
        };
        match property {
            "density" => out.grids.density = Some(scalar_grid(path, c, resolution)?),
            "temperature" => out.grids.temperature = Some(scalar_grid(path, c, resolution)?),
            "fuel" => out.grids.fuel = Some(scalar_grid(path, c, resolution)?),
            "pressure" => out.grids.pressure = Some(scalar_grid(path, c, resolution)?),
            "falloff" => out.grids.falloff = Some(scalar_grid(path, c, resolution)?),
            "velocity" => out.grids.velocity = Some(vector_grid(path, c, resolution, true)?),
            "color" => out.color = Some(vector_grid(path, c, resolution, false)?),
            _ => {}
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Writing.

/// The channels a fluid cache may hold, in the order written.
pub(super) const PROPERTIES: [&str; 8] = [
    "density",
    "velocity",
    "temperature",
    "fuel",
    "pressure",
    "falloff",
    "resolution",
    "offset",
];

#[cfg(test)]
mod tests {
    use super::super::write::centres_to_faces;
    use super::*;

    #[test]
    fn faces_of_a_linear_field_average_back_exactly_inside() {
        let r = UVec3::new(4, 3, 2);
        let g = VectorGrid::from_fn(r, |i, j, k| [i as f32, 2.0 * j as f32, -(k as f32)]).unwrap();
        let faces = centres_to_faces(&g);
        let counts = Counts::new(r);
        assert_eq!(faces.len() as u128, counts.face_total());
        let back = faces_to_centres(&faces, r, &counts).unwrap();
        // Interior voxels along each axis are exact; the outermost ones are pulled ¼ step in.
        let at = |i: usize, j: usize, k: usize| back[i + 4 * (j + 3 * k)];
        assert_eq!(at(1, 1, 0), [1.0, 2.0, -0.25]);
        assert_eq!(back[0], [0.25, 0.5, -0.25]);
    }

    #[test]
    fn extra_lines_give_a_resolution() {
        let extra = ["s.resolutionW=3", "s.resolutionH=4", "s.resolutionD=5"].map(String::from);
        assert_eq!(extra_resolution(&extra, "s"), Some(UVec3::new(3, 4, 5)));
        assert_eq!(extra_resolution(&extra, "t"), None);
    }
}
