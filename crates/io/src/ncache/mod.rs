//! Maya nCache files (fluid caches, and any other nCache): reading and writing.
//!
//! A cache is an XML description (`<Autodesk_Cache_File>`, see [`read_description`]) and binary
//! data files beside it: one file `<base>.mc` / `<base>.mcx` for a [`CacheKind::OneFile`] cache, or
//! `<base>Frame<N>.mc[x]` (sub-frame samples `<base>Frame<N>Tick<T>.mc[x]`) for
//! [`CacheKind::OneFilePerFrame`], where `<base>` is the XML file's stem. Times are in ticks of
//! 1/6000 s; frame N is tick N·`ticks_per_frame`.
//!
//! The data files are big-endian IFF: chunks of a 4-byte tag, a size (u32 in `FOR4` files,
//! [`Format::Mcc`]; 4 unused bytes and a u64 in `FOR8` files, [`Format::Mcx`]) and the data, padded
//! to 4 or 8 bytes (padding not counted in the size). A `CACH` group (`VRSN` "0.1", `STIM`, `ETIM`)
//! comes first, then one `MYCH` group per time sample: `TIME` (in one-file caches), then per
//! channel `CHNM` (name), `SIZE` (element count) and `FBCA`/`FVCA`/`DBLA`/`DVCA` (f32, 3×f32, f64,
//! 3×f64 data). [`parse_data`] parses such a file from memory.
//!
//! Fluids store one channel per property, named `<shape>_<property>`: `density`, `temperature`,
//! `fuel`, `pressure`, `falloff` (one value per voxel, x fastest), `velocity` (face-centred, see
//! [`FluidFrame`]), `color` (3 per voxel), `resolution` (3 values), `offset` (3 values, the
//! auto-resize offset); [`Description::read_fluid`] turns them into [`nimbus_scene::grid::Grids`],
//! [`write_fluid`] writes them.
//!
//! Every size in a data file is checked against the bytes there before anything is allocated for
//! it, and every failure is an [`Error`] whose message starts with the file's path.

mod error;
mod fluid;
mod iff;
mod write;
mod xml;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

pub use error::{Error, Result};
pub use fluid::FluidFrame;
pub use write::write_fluid;

/// How the time samples are spread over data files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CacheKind {
    /// One data file holds every sample (`<base>.mc[x]`).
    OneFile,
    /// One data file per sample (`<base>Frame<N>[Tick<T>].mc[x]`).
    OneFilePerFrame,
}

/// The data file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// `.mc` files: IFF `FOR4`, 32-bit chunk sizes, data padded to 4 bytes.
    Mcc,
    /// `.mcx` files: IFF `FOR8`, 64-bit chunk sizes, data padded to 8 bytes.
    Mcx,
}

impl Format {
    /// The data file extension, without the dot: `mc` or `mcx`.
    pub fn extension(self) -> &'static str {
        match self {
            Self::Mcc => "mc",
            Self::Mcx => "mcx",
        }
    }
}

/// The element type of a channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChannelType {
    /// `f32` values (data chunk `FBCA`).
    FloatArray,
    /// 3×`f32` vectors (`FVCA`).
    FloatVectorArray,
    /// `f64` values (`DBLA`).
    DoubleArray,
    /// 3×`f64` vectors (`DVCA`).
    DoubleVectorArray,
}

impl ChannelType {
    /// The name used in the XML `ChannelType` attribute.
    pub fn name(self) -> &'static str {
        match self {
            Self::FloatArray => "FloatArray",
            Self::FloatVectorArray => "FloatVectorArray",
            Self::DoubleArray => "DoubleArray",
            Self::DoubleVectorArray => "DoubleVectorArray",
        }
    }

    /// The type named `name` in the XML, if it is one of the four.
    pub fn from_name(name: &str) -> Option<Self> {
        [
            Self::FloatArray,
            Self::FloatVectorArray,
            Self::DoubleArray,
            Self::DoubleVectorArray,
        ]
        .into_iter()
        .find(|t| t.name() == name)
    }
}

/// How a channel's samples are spaced in time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sampling {
    /// Every `sampling_rate` ticks from `start_tick` to `end_tick`.
    Regular,
    /// At times only the data says.
    Irregular,
}

/// One channel entry of the XML description.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelInfo {
    /// `ChannelName`, e.g. `fluidShape1_density`.
    pub name: String,
    /// `ChannelType`.
    pub kind: ChannelType,
    /// `ChannelInterpretation`, e.g. `density` or `positions`.
    pub interpretation: String,
    /// `SamplingType`.
    pub sampling: Sampling,
    /// `SamplingRate`: ticks between samples.
    pub sampling_rate: u32,
    /// `StartTime` in ticks.
    pub start_tick: i64,
    /// `EndTime` in ticks.
    pub end_tick: i64,
}

/// A cache's XML description file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Description {
    /// The XML file.
    pub path: PathBuf,
    /// `cacheType Type`.
    pub kind: CacheKind,
    /// `cacheType Format`.
    pub format: Format,
    /// `cacheTimePerFrame TimePerFrame` (250 = 24 fps; 250 when absent).
    pub ticks_per_frame: u32,
    /// The first tick of `time Range`.
    pub start_tick: i64,
    /// The last tick of `time Range`.
    pub end_tick: i64,
    /// The `Channels` entries, in file order.
    pub channels: Vec<ChannelInfo>,
    /// The text of each `extra` element (e.g. `fluidShape1.resolutionW=10`).
    pub extra: Vec<String>,
}

/// The values of one channel at one time.
#[derive(Clone, Debug, PartialEq)]
pub enum ChannelData {
    /// From an `FBCA` chunk.
    Float(Vec<f32>),
    /// From an `FVCA` chunk.
    Vector(Vec<[f32; 3]>),
    /// From a `DBLA` chunk.
    Double(Vec<f64>),
    /// From a `DVCA` chunk.
    DoubleVector(Vec<[f64; 3]>),
}

impl ChannelData {
    /// Elements (values, or vectors for the vector types): the `SIZE` in the file.
    pub fn len(&self) -> usize {
        match self {
            Self::Float(v) => v.len(),
            Self::Vector(v) => v.len(),
            Self::Double(v) => v.len(),
            Self::DoubleVector(v) => v.len(),
        }
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The element type.
    pub fn kind(&self) -> ChannelType {
        match self {
            Self::Float(_) => ChannelType::FloatArray,
            Self::Vector(_) => ChannelType::FloatVectorArray,
            Self::Double(_) => ChannelType::DoubleArray,
            Self::DoubleVector(_) => ChannelType::DoubleVectorArray,
        }
    }
}

/// One channel of a time sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The channel name (`CHNM`).
    pub name: String,
    /// Its values.
    pub data: ChannelData,
}

/// One time sample (a `MYCH` group).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Its time in ticks (`TIME`; for a per-frame file, the time its name gives).
    pub tick: i64,
    /// The channels, in file order.
    pub channels: Vec<Channel>,
}

impl Frame {
    /// The channel named `name`.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }
}

/// A whole data file.
#[derive(Clone, Debug, PartialEq)]
pub struct DataFile {
    /// `FOR4` ([`Format::Mcc`]) or `FOR8` ([`Format::Mcx`]), from the file's first bytes.
    pub format: Format,
    /// The header's `VRSN` (Maya writes "0.1").
    pub version: String,
    /// The header's `STIM`.
    pub start_tick: i64,
    /// The header's `ETIM`.
    pub end_tick: i64,
    /// The time samples, in file order.
    pub frames: Vec<Frame>,
}

/// Reads the XML description of a cache.
pub fn read_description(xml: &Path) -> Result<Description> {
    xml::read(xml)
}

/// Parses the bytes of a data file (`.mc` or `.mcx`, told apart by their first bytes); `path`
/// is only used in error messages.
pub fn parse_data(path: &Path, bytes: &[u8]) -> Result<DataFile> {
    iff::parse(path, bytes)
}

/// Reads and parses the data file at `path`.
pub fn read_data(path: &Path) -> Result<DataFile> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_data(path, &bytes)
}

/// At most this many samples are listed per channel by [`Description::frames`] (a guard
/// against a description claiming billions).
const MAX_LISTED_SAMPLES: usize = 1 << 20;

impl Description {
    /// The data files' base name: the XML file's stem.
    pub fn base(&self) -> String {
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// The folder of the XML file, where the data files are.
    pub fn directory(&self) -> PathBuf {
        match self.path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        }
    }

    /// The frame at `tick`.
    pub fn frame_of_tick(&self, tick: i64) -> f64 {
        tick as f64 / f64::from(self.ticks_per_frame)
    }

    /// The tick of `frame`, if it falls on a whole tick.
    pub fn tick_of_frame(&self, frame: f64) -> Option<i64> {
        let t = frame * f64::from(self.ticks_per_frame);
        let r = t.round();
        ((t - r).abs() <= 1e-3 && r.abs() < 9.0e18).then_some(r as i64)
    }

    /// The frames that have data, in order: for a one-file cache, those the XML's regular
    /// sampling gives (or, when a channel is irregularly sampled, those in the data file); for
    /// a per-frame cache, those within the time range whose files exist.
    pub fn frames(&self) -> Vec<f64> {
        let ticks = match self.kind {
            CacheKind::OneFile => self
                .regular_ticks()
                .unwrap_or_else(|| self.ticks_in_data_file().unwrap_or_default()),
            CacheKind::OneFilePerFrame => self.ticks_on_disk(),
        };
        ticks.into_iter().map(|t| self.frame_of_tick(t)).collect()
    }

    /// The ticks the XML's regular sampling gives; `None` when a channel is irregular.
    fn regular_ticks(&self) -> Option<Vec<i64>> {
        let mut ticks = BTreeSet::new();
        let mut add = |start: i64, end: i64, step: u32| {
            let step = i64::from(step.max(1));
            let mut t = start;
            for _ in 0..MAX_LISTED_SAMPLES {
                if t > end {
                    break;
                }
                ticks.insert(t);
                match t.checked_add(step) {
                    Some(next) => t = next,
                    None => break,
                }
            }
        };
        if self.channels.is_empty() {
            add(self.start_tick, self.end_tick, self.ticks_per_frame);
        }
        for c in &self.channels {
            if c.sampling == Sampling::Irregular {
                return None;
            }
            add(c.start_tick, c.end_tick, c.sampling_rate);
        }
        Some(ticks.into_iter().collect())
    }

    /// Whether `tick` is a sample of the XML's regular sampling; `None` when a channel is
    /// irregular.
    fn on_regular_grid(&self, tick: i64) -> Option<bool> {
        if self
            .channels
            .iter()
            .any(|c| c.sampling == Sampling::Irregular)
        {
            return None;
        }
        if self.channels.is_empty() {
            return Some(true);
        }
        Some(self.channels.iter().any(|c| {
            let rate = i128::from(c.sampling_rate.max(1));
            (c.start_tick..=c.end_tick).contains(&tick)
                && (i128::from(tick) - i128::from(c.start_tick)) % rate == 0
        }))
    }

    fn ticks_in_data_file(&self) -> Result<Vec<i64>> {
        let path = self.data_file(self.frame_of_tick(self.start_tick));
        let mut src = iff::FileSource::open(&path)?;
        let index = iff::index(&mut src, &path)?;
        let ticks: BTreeSet<i64> = index.groups.iter().map(|g| g.tick).collect();
        Ok(ticks.into_iter().collect())
    }

    /// The ticks of the per-frame files in the folder, within the time range.
    fn ticks_on_disk(&self) -> Vec<i64> {
        let prefix = format!("{}Frame", self.base());
        let suffix = format!(".{}", self.format.extension());
        let Ok(entries) = std::fs::read_dir(self.directory()) else {
            return Vec::new();
        };
        let mut ticks = BTreeSet::new();
        for entry in entries.flatten() {
            let name = entry.file_name();
            let Some(stamp) = name
                .to_str()
                .and_then(|n| n.strip_prefix(&prefix))
                .and_then(|n| n.strip_suffix(&suffix))
            else {
                continue;
            };
            if let Some(t) = self.parse_stamp(stamp)
                && (self.start_tick..=self.end_tick).contains(&t)
                && entry.path().is_file()
            {
                ticks.insert(t);
            }
        }
        ticks.into_iter().collect()
    }

    /// `"12"` or `"12Tick125"` as a tick.
    fn parse_stamp(&self, stamp: &str) -> Option<i64> {
        let (frame, tick) = match stamp.split_once("Tick") {
            Some((f, t)) => (f, t.parse::<u32>().ok()?),
            None => (stamp, 0),
        };
        if frame.starts_with('+') || tick >= self.ticks_per_frame {
            return None;
        }
        frame
            .parse::<i64>()
            .ok()?
            .checked_mul(i64::from(self.ticks_per_frame))?
            .checked_add(i64::from(tick))
    }

    /// The data file that holds `frame` (rounded to the nearest tick).
    pub fn data_file(&self, frame: f64) -> PathBuf {
        let ext = self.format.extension();
        let base = self.base();
        let name = match self.kind {
            CacheKind::OneFile => format!("{base}.{ext}"),
            CacheKind::OneFilePerFrame => {
                let tpf = i64::from(self.ticks_per_frame);
                let tick = (frame * tpf as f64).round() as i64;
                let (n, t) = (tick.div_euclid(tpf), tick.rem_euclid(tpf));
                if t == 0 {
                    format!("{base}Frame{n}.{ext}")
                } else {
                    format!("{base}Frame{n}Tick{t}.{ext}")
                }
            }
        };
        self.directory().join(name)
    }

    /// The channel entry named `name`.
    pub fn channel(&self, name: &str) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// Reads the time sample at `frame`.
    pub fn read_frame(&self, frame: f64) -> Result<Frame> {
        self.read_frame_at(frame).map(|(_, f)| f)
    }

    /// Reads the time sample at `frame`, with the data file it came from.
    pub(crate) fn read_frame_at(&self, frame: f64) -> Result<(PathBuf, Frame)> {
        let no_such = |frames: &[f64]| Error::NoSuchFrame {
            path: self.path.clone(),
            frame,
            available: summarise(frames),
        };
        let tick = self
            .tick_of_frame(frame)
            .ok_or_else(|| no_such(&self.frames()))?;
        let path = self.data_file(frame);
        let missing = || Error::MissingFile {
            path: path.clone(),
            xml: self.path.clone(),
        };
        let result = match self.kind {
            CacheKind::OneFilePerFrame => {
                let on_grid = self.on_regular_grid(tick).unwrap_or(true);
                if !(self.start_tick..=self.end_tick).contains(&tick) || !on_grid {
                    return Err(no_such(&self.frames()));
                }
                if !path.is_file() {
                    return Err(missing());
                }
                let mut src = iff::FileSource::open(&path)?;
                let index = iff::index(&mut src, &path)?;
                let entry = index
                    .groups
                    .iter()
                    .find(|g| g.tick == tick)
                    .or(index.groups.first())
                    .ok_or_else(|| Error::Corrupt {
                        path: path.clone(),
                        message: "the file holds no MYCH group (no time sample)".to_owned(),
                    })?;
                let mut frame = iff::read_group(&mut src, &path, index.format, entry)?;
                frame.tick = tick;
                frame
            }
            CacheKind::OneFile => {
                if !path.is_file() {
                    return Err(missing());
                }
                let mut src = iff::FileSource::open(&path)?;
                let index = iff::index(&mut src, &path)?;
                let Some(entry) = index.groups.iter().find(|g| g.tick == tick) else {
                    let frames: Vec<f64> = index
                        .groups
                        .iter()
                        .map(|g| self.frame_of_tick(g.tick))
                        .collect();
                    return Err(no_such(&frames));
                };
                iff::read_group(&mut src, &path, index.format, entry)?
            }
        };
        self.check_types(&path, &result)?;
        Ok((path, result))
    }

    /// Each channel of `frame` must hold the type the description declares for it.
    fn check_types(&self, path: &Path, frame: &Frame) -> Result<()> {
        for c in &frame.channels {
            if let Some(info) = self.channel(&c.name)
                && info.kind != c.data.kind()
            {
                return Err(Error::ChannelType {
                    path: path.to_path_buf(),
                    channel: c.name.clone(),
                    found: c.data.kind().name().to_owned(),
                    expected: format!("{} (as the description declares)", info.kind.name()),
                });
            }
        }
        Ok(())
    }

    /// The shapes that have fluid channels (`<shape>_resolution` or `<shape>_density`), in
    /// channel order.
    pub fn fluid_shapes(&self) -> Vec<String> {
        let mut shapes: Vec<String> = Vec::new();
        for c in &self.channels {
            let shape = c
                .name
                .strip_suffix("_resolution")
                .or_else(|| c.name.strip_suffix("_density"));
            if let Some(shape) = shape
                && !shape.is_empty()
                && !shapes.iter().any(|s| s == shape)
            {
                shapes.push(shape.to_owned());
            }
        }
        shapes
    }
}

/// "frames 1, 3, 5, …, 29 (15 frames)".
fn summarise(frames: &[f64]) -> String {
    match frames {
        [] => "no frames".to_owned(),
        [one] => format!("only frame {one}"),
        _ if frames.len() <= 6 => {
            let list: Vec<String> = frames.iter().map(f64::to_string).collect();
            format!("frames {}", list.join(", "))
        }
        [a, b, c, .., last] => format!("frames {a}, {b}, {c}, …, {last} ({} frames)", frames.len()),
        _ => format!("{} frames", frames.len()),
    }
}
