//! Fluid channels ↔ nimbus grids, and the fluid cache writer. The velocity layout and how it
//! round-trips are described at [`FluidFrame`].

use std::borrow::Cow;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use glam::{UVec3, Vec3};
use nimbus_scene::grid::{Grids, ScalarGrid, VectorGrid};

use super::error::{Error, Result};
use super::iff::Encoder;
use super::{
    CacheKind, Channel, ChannelData, ChannelInfo, ChannelType, Description, Format, Frame, Sampling,
};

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
struct Counts {
    voxels: u128,
    faces: [u128; 3],
}

impl Counts {
    fn new(r: UVec3) -> Self {
        let (x, y, z) = (u128::from(r.x), u128::from(r.y), u128::from(r.z));
        Self {
            voxels: x * y * z,
            faces: [(x + 1) * y * z, x * (y + 1) * z, x * y * (z + 1)],
        }
    }

    fn face_total(&self) -> u128 {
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

/// The face-centred layout of a voxel-centre velocity (see [`FluidFrame`]).
fn centres_to_faces(g: &VectorGrid) -> Vec<f32> {
    let r = g.resolution().as_ivec3();
    let counts = Counts::new(g.resolution());
    let mut out = Vec::with_capacity(usize::try_from(counts.face_total()).unwrap_or(0));
    let mean = |a: f32, b: f32| 0.5 * (a + b);
    for k in 0..r.z {
        for j in 0..r.y {
            for i in 0..=r.x {
                out.push(mean(g.voxel(i - 1, j, k)[0], g.voxel(i, j, k)[0]));
            }
        }
    }
    for k in 0..r.z {
        for j in 0..=r.y {
            for i in 0..r.x {
                out.push(mean(g.voxel(i, j - 1, k)[1], g.voxel(i, j, k)[1]));
            }
        }
    }
    for k in 0..=r.z {
        for j in 0..r.y {
            for i in 0..r.x {
                out.push(mean(g.voxel(i, j, k - 1)[2], g.voxel(i, j, k)[2]));
            }
        }
    }
    out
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
const PROPERTIES: [&str; 8] = [
    "density",
    "velocity",
    "temperature",
    "fuel",
    "pressure",
    "falloff",
    "resolution",
    "offset",
];

/// The values written for `property`, if `grids` has it.
fn values<'a>(grids: &'a Grids, property: &str, r: UVec3) -> Option<Cow<'a, [f32]>> {
    let scalar = |g: &'a Option<ScalarGrid>| g.as_ref().map(|g| Cow::Borrowed(g.data()));
    match property {
        "density" => scalar(&grids.density),
        "temperature" => scalar(&grids.temperature),
        "fuel" => scalar(&grids.fuel),
        "pressure" => scalar(&grids.pressure),
        "falloff" => scalar(&grids.falloff),
        "velocity" => grids
            .velocity
            .as_ref()
            .map(|g| Cow::Owned(centres_to_faces(g))),
        "resolution" => Some(Cow::Owned(vec![r.x as f32, r.y as f32, r.z as f32])),
        "offset" => Some(Cow::Owned(vec![0.0; 3])),
        _ => None,
    }
}

/// The resolutions of the grids present.
fn resolutions(g: &Grids) -> Vec<UVec3> {
    [&g.density, &g.temperature, &g.fuel, &g.pressure, &g.falloff]
        .into_iter()
        .flatten()
        .map(ScalarGrid::resolution)
        .chain(g.velocity.as_ref().map(VectorGrid::resolution))
        .collect()
}

/// Writes a fluid cache for `shape`: `<dir>/<base>.xml` and its data files (`<base>.mc[x]`, or
/// `<base>Frame<N>.mc[x]` per frame), and returns the XML's path.
///
/// Each entry of `frames` is a frame number and the grids at it; frame numbers must increase,
/// and every frame must hold the same grids at one resolution. The cache holds
/// `<shape>_density`, `_velocity`, `_temperature`, `_fuel`, `_pressure`, `_falloff` (those
/// present), `_resolution` and `_offset` (zero), all `FloatArray`; velocity is written
/// face-centred, so it reads back smoothed (see [`FluidFrame`]), the scalar grids bit for bit.
/// The XML's extra lines give `<shape>.resolutionW/H/D` and `<shape>.dimensionsW/H/D`
/// (`dimensions`). Frames at a constant step are sampled `Regular` every step; others
/// `Irregular`.
#[allow(
    clippy::too_many_arguments,
    reason = "the signature the cache layout asks for; every argument is a separate choice"
)]
pub fn write_fluid(
    dir: &Path,
    base: &str,
    shape: &str,
    kind: CacheKind,
    format: Format,
    ticks_per_frame: u32,
    frames: &[(i32, &Grids)],
    dimensions: [f64; 3],
) -> Result<PathBuf> {
    let xml = dir.join(format!("{base}.xml"));
    let invalid = |message: String| Error::InvalidInput {
        path: xml.clone(),
        message,
    };
    if base.is_empty() || base.contains(['/', '\\']) {
        return Err(invalid(format!(
            "the base name `{base}` must be a non-empty file name"
        )));
    }
    if shape.is_empty()
        || !shape
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':')
    {
        return Err(invalid(format!(
            "the shape name `{shape}` must be a Maya node name (letters, digits, _ and :)"
        )));
    }
    if ticks_per_frame == 0 {
        return Err(invalid("ticks per frame must be positive".to_owned()));
    }
    let Some(&(_, first)) = frames.first() else {
        return Err(invalid("no frames to write".to_owned()));
    };
    let Some(resolution) = first.resolution() else {
        return Err(invalid("the first frame holds no grid".to_owned()));
    };
    let present = |g: &Grids| -> Vec<&str> {
        PROPERTIES
            .into_iter()
            .filter(|p| values_present(g, p))
            .collect()
    };
    let properties = present(first);
    let mut ticks = Vec::with_capacity(frames.len());
    for (i, &(frame, grids)) in frames.iter().enumerate() {
        if let Some(&(previous, _)) = i.checked_sub(1).and_then(|p| frames.get(p))
            && frame <= previous
        {
            return Err(invalid(format!(
                "frame numbers must increase: {frame} follows {previous}"
            )));
        }
        if present(grids) != properties {
            return Err(invalid(format!(
                "frame {frame} holds the grids {:?}, the first frame {properties:?}; every frame \
                 must hold the same",
                present(grids)
            )));
        }
        if let Some(r) = resolutions(grids).into_iter().find(|&r| r != resolution) {
            return Err(invalid(format!(
                "frame {frame} has a grid of {r}, another of {resolution}; all must match"
            )));
        }
        let tick = i64::from(frame) * i64::from(ticks_per_frame);
        if i32::try_from(tick).is_err() {
            return Err(invalid(format!(
                "frame {frame} is tick {tick}, outside the 32-bit times of the format"
            )));
        }
        ticks.push(tick);
    }
    let (start_tick, end_tick) = match (ticks.first(), ticks.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => return Err(invalid("no frames to write".to_owned())),
    };
    let steps: Vec<i64> = ticks
        .windows(2)
        .filter_map(|w| Some(w.get(1)? - w.first()?))
        .collect();
    let (sampling, sampling_rate) = match steps.first() {
        None => (Sampling::Regular, ticks_per_frame),
        Some(&s) if steps.iter().all(|&t| t == s) && u32::try_from(s).is_ok() => (
            Sampling::Regular,
            u32::try_from(s).unwrap_or(ticks_per_frame),
        ),
        Some(_) => (Sampling::Irregular, ticks_per_frame),
    };

    std::fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut description = Description {
        path: xml.clone(),
        kind,
        format,
        ticks_per_frame,
        start_tick,
        end_tick,
        channels: properties
            .iter()
            .map(|p| ChannelInfo {
                name: format!("{shape}_{p}"),
                kind: ChannelType::FloatArray,
                interpretation: (*p).to_owned(),
                sampling,
                sampling_rate,
                start_tick,
                end_tick,
            })
            .collect(),
        extra: Vec::new(),
    };
    description
        .extra
        .push(format!("nimbus {}", env!("CARGO_PKG_VERSION")));
    for (axis, n) in ["W", "H", "D"].iter().zip(resolution.to_array()) {
        description
            .extra
            .push(format!("{shape}.resolution{axis}={n}"));
    }
    for (axis, d) in ["W", "H", "D"].iter().zip(dimensions) {
        description
            .extra
            .push(format!("{shape}.dimensions{axis}={d}"));
    }

    let mut enc = Encoder::new(format);
    match kind {
        CacheKind::OneFile => {
            let path = description.data_file(description.frame_of_tick(start_tick));
            let err = |message: String| Error::InvalidInput {
                path: path.clone(),
                message,
            };
            let mut out = Output::create(&path)?;
            header(&mut enc, start_tick, end_tick).map_err(err)?;
            out.write(&enc.take())?;
            for (&(_, grids), &tick) in frames.iter().zip(&ticks) {
                sample(&mut enc, shape, grids, &properties, resolution, Some(tick)).map_err(err)?;
                out.write(&enc.take())?;
            }
            out.finish()?;
        }
        CacheKind::OneFilePerFrame => {
            for (&(_, grids), &tick) in frames.iter().zip(&ticks) {
                let path = description.data_file(description.frame_of_tick(tick));
                let err = |message: String| Error::InvalidInput {
                    path: path.clone(),
                    message,
                };
                header(&mut enc, tick, tick).map_err(err)?;
                sample(&mut enc, shape, grids, &properties, resolution, None).map_err(err)?;
                let mut out = Output::create(&path)?;
                out.write(&enc.take())?;
                out.finish()?;
            }
        }
    }
    std::fs::write(&xml, xml_text(&description)).map_err(|source| Error::Write {
        path: xml.clone(),
        source,
    })?;
    Ok(xml)
}

fn xml_text(d: &Description) -> String {
    super::xml::render(d)
}

fn values_present(g: &Grids, property: &str) -> bool {
    match property {
        "density" => g.density.is_some(),
        "temperature" => g.temperature.is_some(),
        "fuel" => g.fuel.is_some(),
        "pressure" => g.pressure.is_some(),
        "falloff" => g.falloff.is_some(),
        "velocity" => g.velocity.is_some(),
        "resolution" | "offset" => true,
        _ => false,
    }
}

/// The `CACH` header group.
fn header(enc: &mut Encoder, start: i64, end: i64) -> Result<(), String> {
    let g = enc.begin_group(b"CACH");
    enc.chunk(b"VRSN", b"0.1\0")?;
    enc.chunk(b"STIM", &tick32(start)?.to_be_bytes())?;
    enc.chunk(b"ETIM", &tick32(end)?.to_be_bytes())?;
    enc.end_group(g)
}

fn tick32(t: i64) -> Result<i32, String> {
    i32::try_from(t).map_err(|_| format!("tick {t} does not fit the format's 32-bit times"))
}

/// One `MYCH` group.
fn sample(
    enc: &mut Encoder,
    shape: &str,
    grids: &Grids,
    properties: &[&str],
    resolution: UVec3,
    time: Option<i64>,
) -> Result<(), String> {
    let g = enc.begin_group(b"MYCH");
    if let Some(t) = time {
        enc.chunk(b"TIME", &tick32(t)?.to_be_bytes())?;
    }
    for p in properties {
        let Some(v) = values(grids, p, resolution) else {
            continue;
        };
        let mut name = format!("{shape}_{p}").into_bytes();
        name.push(0);
        enc.chunk(b"CHNM", &name)?;
        let count = u32::try_from(v.len())
            .map_err(|_| format!("channel `{shape}_{p}` has {} values, over 2^32", v.len()))?;
        enc.chunk(b"SIZE", &count.to_be_bytes())?;
        enc.floats(&v)?;
    }
    enc.end_group(g)
}

/// A data file being written.
struct Output {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
}

impl Output {
    fn create(path: &Path) -> Result<Self> {
        let file = std::fs::File::create(path).map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            file: std::io::BufWriter::new(file),
        })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<()> {
        self.file.write_all(bytes).map_err(|source| Error::Write {
            path: self.path.clone(),
            source,
        })
    }

    fn finish(mut self) -> Result<()> {
        self.file.flush().map_err(|source| Error::Write {
            path: self.path.clone(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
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
