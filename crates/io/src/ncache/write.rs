//! The fluid cache writer: nimbus grids to a Maya nCache (its description and one file per frame,
//! or one for all), velocity on the faces as Maya stores it ([`FluidFrame`] says how).

use std::borrow::Cow;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use glam::UVec3;
use nimbus_scene::grid::{Grids, ScalarGrid, VectorGrid};

use super::error::{Error, Result};
#[cfg(doc)]
use super::fluid::FluidFrame;
use super::fluid::{Counts, PROPERTIES};
use super::iff::Encoder;
use super::{CacheKind, ChannelInfo, ChannelType, Description, Format, Sampling};

/// The face-centred layout of a voxel-centre velocity (see [`FluidFrame`]).
pub(super) fn centres_to_faces(g: &VectorGrid) -> Vec<f32> {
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
