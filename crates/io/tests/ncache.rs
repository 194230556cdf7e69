//! Tests of the Maya nCache reader and writer: the two real Maya caches in shared data, fluid
//! caches written here read back in all four layouts, the writer's bytes against a layout built
//! here from the format description, and damaged files (truncated, bit-flipped, wrong sizes,
//! missing files, malformed XML), which must be errors naming the file, never panics.
//!
//! Real files are read from `$NIMBUS_SHARED_DATA/ncache`; without the variable those tests print
//! a note and pass. Files written here go to `target/test-output/ncache/<test>`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use glam::UVec3;
use nimbus_io::ncache::{
    self, CacheKind, ChannelData, ChannelType, DataFile, Description, Error, Format, Sampling,
};
use nimbus_scene::generate::{GeneratorKind, generate};
use nimbus_scene::grid::{Grids, ScalarGrid, VectorGrid};

mod common;

use common::LARGEST_ALLOCATION;

/// Nothing any test here loads legitimately comes near this.
const ABSURD_ALLOCATION: usize = 256 << 20;

fn shared(test: &str) -> Option<PathBuf> {
    common::shared(test).map(|d| d.join("ncache"))
}

/// A fresh, empty output folder for `test`.
fn out_dir(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../target/test-output/ncache")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `f`, which must not panic; returns its error message (None for `Ok`). An error's message
/// must contain `path`.
fn no_panic<T>(path: &Path, context: &str, f: impl FnOnce() -> Result<T, Error>) -> Option<String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Err(_) => panic!("{context}: panicked"),
        Ok(Ok(_)) => None,
        Ok(Err(e)) => {
            let message = e.to_string();
            let shown = path.display().to_string();
            assert!(
                message.starts_with(&shown),
                "{context}: message does not start with {shown}: {message}"
            );
            assert_eq!(e.path(), path, "{context}");
            Some(message)
        }
    }
}

/// Like [`no_panic`], and the call must fail.
fn must_fail<T>(path: &Path, context: &str, f: impl FnOnce() -> Result<T, Error>) -> String {
    no_panic(path, context, f).unwrap_or_else(|| panic!("{context}: succeeded"))
}

/// The expected frames of a description, computed from its channels' regular sampling.
fn xml_frames(d: &Description) -> Vec<f64> {
    let mut ticks: Vec<i64> = d
        .channels
        .iter()
        .flat_map(|c| (c.start_tick..=c.end_tick).step_by(c.sampling_rate as usize))
        .collect();
    ticks.sort_unstable();
    ticks.dedup();
    ticks
        .into_iter()
        .map(|t| t as f64 / f64::from(d.ticks_per_frame))
        .collect()
}

fn bits(g: &ScalarGrid) -> Vec<u32> {
    g.data().iter().map(|v| v.to_bits()).collect()
}

/// Three frames of a fire ball with a made-up smooth velocity.
fn fireball_frames() -> (Vec<Grids>, [f64; 3]) {
    let generated = generate(GeneratorKind::FireBall, 12, 1).unwrap();
    let base = generated.grids;
    let r = base.resolution().unwrap();
    let n = r.as_vec3();
    let frames = (0..3)
        .map(|f| {
            let s = 1.0 + 0.25 * f as f32;
            let scaled = |g: &Option<ScalarGrid>| {
                g.as_ref().map(|g| {
                    ScalarGrid::from_fn(r, |i, j, k| g.voxel(i as i32, j as i32, k as i32) * s)
                        .unwrap()
                })
            };
            let velocity = VectorGrid::from_fn(r, |i, j, k| {
                let (x, y, z) = (
                    (i as f32 + 0.5) / n.x,
                    (j as f32 + 0.5) / n.y,
                    (k as f32 + 0.5) / n.z,
                );
                [
                    (std::f32::consts::PI * x).sin() * s,
                    0.5 + y * z - 0.2 * f as f32,
                    (x - 0.5) * (1.0 + z * z),
                ]
            })
            .unwrap();
            Grids {
                density: scaled(&base.density),
                temperature: scaled(&base.temperature),
                fuel: scaled(&base.fuel),
                velocity: Some(velocity),
                ..Grids::default()
            }
        })
        .collect();
    let d = generated.dimensions;
    (frames, [d.x, d.y, d.z])
}

const ALL_LAYOUTS: [(CacheKind, Format); 4] = [
    (CacheKind::OneFile, Format::Mcc),
    (CacheKind::OneFile, Format::Mcx),
    (CacheKind::OneFilePerFrame, Format::Mcc),
    (CacheKind::OneFilePerFrame, Format::Mcx),
];

/// Writes the fire ball for frames 1–3 in `layout` under `dir`; returns the XML path.
fn write_fireball(dir: &Path, layout: (CacheKind, Format)) -> PathBuf {
    let (frames, dims) = fireball_frames();
    let list: Vec<(i32, &Grids)> = frames.iter().zip(1..).map(|(g, f)| (f, g)).collect();
    ncache::write_fluid(
        dir,
        "fireCache",
        "fluidShape1",
        layout.0,
        layout.1,
        250,
        &list,
        dims,
    )
    .unwrap()
}

/// The expected voxel-centre velocity after a face-centred round trip: the ¼ ½ ¼ filter along
/// each component's own axis, the outer faces clamped.
fn face_filtered(g: &VectorGrid) -> Vec<[f32; 3]> {
    let r = g.resolution();
    let mut out = Vec::new();
    for k in 0..r.z as i32 {
        for j in 0..r.y as i32 {
            for i in 0..r.x as i32 {
                let c = g.voxel(i, j, k);
                let f = |a: [f32; 3], b: [f32; 3], axis: usize| {
                    let lo = 0.5 * (a[axis] + c[axis]);
                    let hi = 0.5 * (c[axis] + b[axis]);
                    0.5 * (lo + hi)
                };
                out.push([
                    f(g.voxel(i - 1, j, k), g.voxel(i + 1, j, k), 0),
                    f(g.voxel(i, j - 1, k), g.voxel(i, j + 1, k), 1),
                    f(g.voxel(i, j, k - 1), g.voxel(i, j, k + 1), 2),
                ]);
            }
        }
    }
    out
}

/// The largest step between neighbouring voxels along each component's own axis.
fn largest_step(g: &VectorGrid) -> f32 {
    let r = g.resolution().as_ivec3();
    let mut step = 0.0f32;
    for k in 0..r.z {
        for j in 0..r.y {
            for i in 0..r.x {
                let c = g.voxel(i, j, k);
                step = step
                    .max((g.voxel(i + 1, j, k)[0] - c[0]).abs())
                    .max((g.voxel(i, j + 1, k)[1] - c[1]).abs())
                    .max((g.voxel(i, j, k + 1)[2] - c[2]).abs());
            }
        }
    }
    step
}

// ---------------------------------------------------------------------------------------------
// A data file built here, byte by byte, from the format description.

fn chunk(format: Format, tag: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut out = tag.to_vec();
    match format {
        Format::Mcc => out.extend_from_slice(&(data.len() as u32).to_be_bytes()),
        Format::Mcx => {
            out.extend_from_slice(&[0; 4]);
            out.extend_from_slice(&(data.len() as u64).to_be_bytes());
        }
    }
    out.extend_from_slice(data);
    let align = if format == Format::Mcc { 4 } else { 8 };
    while !(out.len() - if format == Format::Mcc { 8 } else { 16 }).is_multiple_of(align) {
        out.push(0);
    }
    out
}

fn group(format: Format, group_type: &[u8; 4], body: &[u8]) -> Vec<u8> {
    let mut data = group_type.to_vec();
    data.extend_from_slice(body);
    let tag = if format == Format::Mcc {
        b"FOR4"
    } else {
        b"FOR8"
    };
    let mut out = tag.to_vec();
    match format {
        Format::Mcc => out.extend_from_slice(&(data.len() as u32).to_be_bytes()),
        Format::Mcx => {
            out.extend_from_slice(&[0; 4]);
            out.extend_from_slice(&(data.len() as u64).to_be_bytes());
        }
    }
    out.extend_from_slice(&data);
    out
}

fn floats(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_be_bytes()).collect()
}

/// One time sample: its TIME (if written) and its float channels.
type Sample<'a> = (Option<i32>, Vec<(&'a str, Vec<f32>)>);

/// A data file: header with STIM/ETIM, then one MYCH per (time, channels).
fn data_file(format: Format, start: i32, end: i32, samples: &[Sample<'_>]) -> Vec<u8> {
    let mut header = chunk(format, b"VRSN", b"0.1\0");
    header.extend(chunk(format, b"STIM", &start.to_be_bytes()));
    header.extend(chunk(format, b"ETIM", &end.to_be_bytes()));
    let mut out = group(format, b"CACH", &header);
    for (time, channels) in samples {
        let mut body = Vec::new();
        if let Some(t) = time {
            body.extend(chunk(format, b"TIME", &t.to_be_bytes()));
        }
        for (name, values) in channels {
            let mut n = name.as_bytes().to_vec();
            n.push(0);
            body.extend(chunk(format, b"CHNM", &n));
            body.extend(chunk(format, b"SIZE", &(values.len() as u32).to_be_bytes()));
            body.extend(chunk(format, b"FBCA", &floats(values)));
        }
        out.extend(group(format, b"MYCH", &body));
    }
    out
}

/// A one-file-per-frame description of float channels.
fn description_xml(format: &str, channels: &[&str], range: (i32, i32)) -> String {
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<Autodesk_Cache_File>\n  <cacheType Type=\"OneFilePerFrame\" \
         Format=\"{format}\"/>\n  <time Range=\"{}-{}\"/>\n  <cacheTimePerFrame \
         TimePerFrame=\"250\"/>\n  <cacheVersion Version=\"2.0\"/>\n  <Channels>\n",
        range.0, range.1
    );
    for (i, c) in channels.iter().enumerate() {
        s += &format!(
            "    <channel{i} ChannelName=\"{c}\" ChannelType=\"FloatArray\" \
             ChannelInterpretation=\"x\" SamplingType=\"Regular\" SamplingRate=\"250\" \
             StartTime=\"{}\" EndTime=\"{}\"/>\n",
            range.0, range.1
        );
    }
    s + "  </Channels>\n</Autodesk_Cache_File>\n"
}

// ---------------------------------------------------------------------------------------------
// Real Maya caches.

/// Checks every frame of a real cache: channel names in XML order, types as declared, the same
/// element count in every frame. Returns the frames' data.
fn check_real_frames(d: &Description) -> Vec<ncache::Frame> {
    let names: Vec<&str> = d.channels.iter().map(|c| c.name.as_str()).collect();
    let mut lengths: Option<Vec<usize>> = None;
    let mut out = Vec::new();
    for f in d.frames() {
        let frame = d.read_frame(f).unwrap();
        assert_eq!(frame.tick as f64, f * 250.0, "frame {f}");
        let got: Vec<&str> = frame.channels.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(got, names, "frame {f}");
        for (c, info) in frame.channels.iter().zip(&d.channels) {
            assert_eq!(c.data.kind(), info.kind, "frame {f} channel {}", c.name);
            assert!(!c.data.is_empty());
            if let ChannelData::Vector(v) = &c.data {
                assert!(v.iter().flatten().all(|x| x.is_finite()));
            }
        }
        let l: Vec<usize> = frame.channels.iter().map(|c| c.data.len()).collect();
        match &lengths {
            None => lengths = Some(l),
            Some(first) => assert_eq!(&l, first, "frame {f}: element counts differ"),
        }
        out.push(frame);
    }
    out
}

#[test]
fn real_one_file_mcx_cache() {
    let Some(dir) = shared("real_one_file_mcx_cache") else {
        return;
    };
    let xml = dir.join("ufbx_sine_mxsf_regular/cache.xml");
    let d = ncache::read_description(&xml).unwrap();
    assert_eq!((d.kind, d.format), (CacheKind::OneFile, Format::Mcx));
    assert_eq!(
        (d.ticks_per_frame, d.start_tick, d.end_tick),
        (250, 250, 7500)
    );
    assert_eq!(
        d.extra,
        [
            "W:/Temp/ufbx_test_source/sine_cube.mb",
            "maya 2022",
            "Datacube"
        ]
    );
    let names: Vec<&str> = d.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["pCubeShape2", "pCubeShape1"]);
    for c in &d.channels {
        assert_eq!(c.kind, ChannelType::FloatVectorArray);
        assert_eq!(c.interpretation, "positions");
        assert_eq!(c.sampling, Sampling::Regular);
        assert_eq!(
            (c.sampling_rate, c.start_tick, c.end_tick),
            (250, 250, 7500)
        );
    }
    let expected = xml_frames(&d);
    assert_eq!(expected, (1..=30).map(f64::from).collect::<Vec<_>>());
    assert_eq!(d.frames(), expected);
    assert_eq!(
        d.data_file(7.0),
        dir.join("ufbx_sine_mxsf_regular/cache.mcx")
    );
    assert!(d.fluid_shapes().is_empty());

    let frames = check_real_frames(&d);
    assert_eq!(frames.len(), 30);
    // Reading the whole file at once gives the same samples.
    let path = d.data_file(1.0);
    let whole = ncache::read_data(&path).unwrap();
    assert_eq!(whole.format, Format::Mcx);
    assert_eq!(whole.version, "0.1");
    assert_eq!(whole.frames, frames);

    let e = must_fail(&xml, "frame 31", || d.read_frame(31.0));
    assert!(e.contains("frame 31 is not in the cache"), "{e}");
    assert!(e.contains("frames 1, 2, 3, …, 30 (30 frames)"), "{e}");
    must_fail(&xml, "frame 1.5", || d.read_frame(1.5));
}

#[test]
fn real_one_file_per_frame_mcc_cache() {
    let Some(dir) = shared("real_one_file_per_frame_mcc_cache") else {
        return;
    };
    let folder = dir.join("ufbx_sine_mcmf_undersample");
    let xml = folder.join("cache.xml");
    let d = ncache::read_description(&xml).unwrap();
    assert_eq!(
        (d.kind, d.format),
        (CacheKind::OneFilePerFrame, Format::Mcc)
    );
    assert_eq!(
        (d.ticks_per_frame, d.start_tick, d.end_tick),
        (250, 250, 7250)
    );
    let names: Vec<&str> = d.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["pCubeShape2", "pCubeShape1"]);
    for c in &d.channels {
        assert_eq!(c.kind, ChannelType::FloatVectorArray);
        assert_eq!(c.interpretation, "positions");
        assert_eq!(c.sampling, Sampling::Regular);
        assert_eq!(
            (c.sampling_rate, c.start_tick, c.end_tick),
            (500, 250, 7250)
        );
    }
    // The frames: from the XML's sampling, and from the files there.
    let mut on_disk: Vec<f64> = std::fs::read_dir(&folder)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.strip_prefix("cacheFrame")?
                .strip_suffix(".mc")?
                .parse::<f64>()
                .ok()
        })
        .collect();
    on_disk.sort_by(f64::total_cmp);
    assert_eq!(
        on_disk,
        (1..=29).step_by(2).map(f64::from).collect::<Vec<_>>()
    );
    assert_eq!(xml_frames(&d), on_disk);
    assert_eq!(d.frames(), on_disk);
    assert_eq!(d.data_file(3.0), folder.join("cacheFrame3.mc"));
    assert_eq!(d.data_file(3.5), folder.join("cacheFrame3Tick125.mc"));

    let frames = check_real_frames(&d);
    assert_eq!(frames.len(), 15);
    for (frame, f) in frames.iter().zip(&on_disk) {
        let whole = ncache::read_data(&d.data_file(*f)).unwrap();
        assert_eq!(whole.format, Format::Mcc);
        assert_eq!(whole.start_tick, frame.tick);
        assert_eq!(whole.frames.len(), 1);
    }
    // Same scene as the one-file cache: the sampled frames hold the same positions.
    let mcx = ncache::read_description(&dir.join("ufbx_sine_mxsf_regular/cache.xml")).unwrap();
    for (frame, &f) in frames.iter().zip(&on_disk) {
        assert_eq!(&mcx.read_frame(f).unwrap(), frame, "frame {f}");
    }

    // Frame 2 is not sampled (every other frame), frame 31 is past the end.
    for f in [2.0, 31.0, 0.0] {
        let e = must_fail(&xml, "unsampled frame", || d.read_frame(f));
        assert!(e.contains("frames 1, 3, 5, …, 29 (15 frames)"), "{e}");
    }
}

// ---------------------------------------------------------------------------------------------
// Round trips.

#[test]
fn fluid_round_trip_in_all_four_layouts() {
    let (frames, dims) = fireball_frames();
    for layout in ALL_LAYOUTS {
        let dir = out_dir(&format!("round_trip_{:?}_{:?}", layout.0, layout.1));
        let xml = write_fireball(&dir, layout);
        assert_eq!(xml, dir.join("fireCache.xml"));
        let d = ncache::read_description(&xml).unwrap();
        assert_eq!((d.kind, d.format), layout);
        assert_eq!(
            (d.ticks_per_frame, d.start_tick, d.end_tick),
            (250, 250, 750)
        );
        let names: Vec<&str> = d.channels.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "fluidShape1_density",
                "fluidShape1_velocity",
                "fluidShape1_temperature",
                "fluidShape1_fuel",
                "fluidShape1_resolution",
                "fluidShape1_offset"
            ]
        );
        for c in &d.channels {
            assert_eq!(c.kind, ChannelType::FloatArray);
            assert_eq!((c.sampling, c.sampling_rate), (Sampling::Regular, 250));
            assert_eq!((c.start_tick, c.end_tick), (250, 750));
        }
        let r = frames[0].resolution().unwrap();
        for (axis, n) in ["W", "H", "D"].iter().zip(r.to_array()) {
            assert!(
                d.extra
                    .contains(&format!("fluidShape1.resolution{axis}={n}"))
            );
        }
        for (axis, x) in ["W", "H", "D"].iter().zip(dims) {
            assert!(
                d.extra
                    .contains(&format!("fluidShape1.dimensions{axis}={x}"))
            );
        }
        assert_eq!(d.frames(), [1.0, 2.0, 3.0]);
        assert_eq!(d.fluid_shapes(), ["fluidShape1"]);
        // The data files, by layout.
        let ext = layout.1.extension();
        let magic: &[u8] = if layout.1 == Format::Mcc {
            b"FOR4"
        } else {
            b"FOR8"
        };
        let files: Vec<PathBuf> = match layout.0 {
            CacheKind::OneFile => vec![dir.join(format!("fireCache.{ext}"))],
            CacheKind::OneFilePerFrame => (1..=3)
                .map(|f| dir.join(format!("fireCacheFrame{f}.{ext}")))
                .collect(),
        };
        for f in &files {
            assert!(
                std::fs::read(f).unwrap().starts_with(magic),
                "{}",
                f.display()
            );
        }

        for (grids, f) in frames.iter().zip([1.0, 2.0, 3.0]) {
            let fluid = d.read_fluid("fluidShape1", f).unwrap();
            assert_eq!(fluid.resolution, r);
            assert_eq!(fluid.offset, glam::Vec3::ZERO);
            assert!(fluid.color.is_none());
            let g = &fluid.grids;
            for (got, want) in [
                (&g.density, &grids.density),
                (&g.temperature, &grids.temperature),
                (&g.fuel, &grids.fuel),
            ] {
                let (got, want) = (got.as_ref().unwrap(), want.as_ref().unwrap());
                assert_eq!(got.resolution(), r);
                assert_eq!(bits(got), bits(want), "{layout:?} frame {f}");
            }
            assert!(g.pressure.is_none() && g.falloff.is_none());
            // Velocity: exactly the face filter (to rounding), and within half the largest
            // neighbour step of the original (the documented bound).
            let (got, want) = (
                g.velocity.as_ref().unwrap(),
                grids.velocity.as_ref().unwrap(),
            );
            let filtered = face_filtered(want);
            let tolerance = 0.5 * largest_step(want) + 1e-5;
            for ((a, b), c) in got.data().iter().zip(&filtered).zip(want.data()) {
                for axis in 0..3 {
                    assert!((a[axis] - b[axis]).abs() <= 1e-5, "{a:?} vs filtered {b:?}");
                    assert!((a[axis] - c[axis]).abs() <= tolerance, "{a:?} vs {c:?}");
                }
            }
            let frame = d.read_frame(f).unwrap();
            assert_eq!(frame.tick as f64, f * 250.0);
            let res = frame.channel("fluidShape1_resolution").unwrap();
            assert_eq!(
                res.data,
                ChannelData::Float(vec![r.x as f32, r.y as f32, r.z as f32])
            );
            let vel = frame.channel("fluidShape1_velocity").unwrap();
            let (x, y, z) = (r.x as usize, r.y as usize, r.z as usize);
            assert_eq!(
                vel.data.len(),
                (x + 1) * y * z + x * (y + 1) * z + x * y * (z + 1)
            );
        }
        must_fail(&xml, "frame 4", || d.read_fluid("fluidShape1", 4.0));
        let e = must_fail(&files[0], "no such shape", || d.read_fluid("smoke", 1.0));
        assert!(e.contains("no channel `smoke_*`"), "{e}");
    }
}

#[test]
fn writer_bytes_follow_the_layout() {
    let r = UVec3::new(2, 1, 1);
    let density = |s: f32| ScalarGrid::new(r, vec![s, 2.0 * s]).unwrap();
    let grids = [
        Grids {
            density: Some(density(1.0)),
            ..Grids::default()
        },
        Grids {
            density: Some(density(3.0)),
            ..Grids::default()
        },
    ];
    let channels = |s: f32| {
        vec![
            ("smoke_density", vec![s, 2.0 * s]),
            ("smoke_resolution", vec![2.0, 1.0, 1.0]),
            ("smoke_offset", vec![0.0; 3]),
        ]
    };
    for layout in ALL_LAYOUTS {
        let dir = out_dir(&format!("layout_{:?}_{:?}", layout.0, layout.1));
        let list = [(4, &grids[0]), (6, &grids[1])];
        let xml = ncache::write_fluid(&dir, "c", "smoke", layout.0, layout.1, 250, &list, [1.0; 3])
            .unwrap();
        let ext = layout.1.extension();
        match layout.0 {
            CacheKind::OneFile => {
                let want = data_file(
                    layout.1,
                    1000,
                    1500,
                    &[(Some(1000), channels(1.0)), (Some(1500), channels(3.0))],
                );
                assert_eq!(std::fs::read(dir.join(format!("c.{ext}"))).unwrap(), want);
            }
            CacheKind::OneFilePerFrame => {
                for (f, s) in [(4, 1.0), (6, 3.0)] {
                    let t = f * 250;
                    let want = data_file(layout.1, t, t, &[(None, channels(s))]);
                    let got = std::fs::read(dir.join(format!("cFrame{f}.{ext}"))).unwrap();
                    assert_eq!(got, want, "{layout:?} frame {f}");
                }
            }
        }
        let text = std::fs::read_to_string(&xml).unwrap();
        assert!(text.contains("<time Range=\"1000-1500\"/>"), "{text}");
        assert!(text.contains("<cacheVersion Version=\"2.0\"/>"), "{text}");
        assert!(text.contains(
            "<channel0 ChannelName=\"smoke_density\" ChannelType=\"FloatArray\" \
             ChannelInterpretation=\"density\" SamplingType=\"Regular\" SamplingRate=\"500\" \
             StartTime=\"1000\" EndTime=\"1500\"/>"
        ));
        let d = ncache::read_description(&xml).unwrap();
        assert_eq!(d.frames(), [4.0, 6.0]);
        let back = d.read_fluid("smoke", 6.0).unwrap();
        assert_eq!(back.grids.density.unwrap().data(), [3.0, 6.0]);
    }
}

#[test]
fn writer_refuses_what_it_cannot_write() {
    let dir = out_dir("writer_refuses");
    let xml = dir.join("c.xml");
    let a = Grids {
        density: Some(ScalarGrid::new(UVec3::new(2, 1, 1), vec![1.0, 2.0]).unwrap()),
        ..Grids::default()
    };
    let b = Grids {
        density: Some(ScalarGrid::new(UVec3::new(1, 1, 1), vec![1.0]).unwrap()),
        ..Grids::default()
    };
    let write = |frames: &[(i32, &Grids)], shape: &str, tpf: u32| {
        ncache::write_fluid(
            &dir,
            "c",
            shape,
            CacheKind::OneFile,
            Format::Mcc,
            tpf,
            frames,
            [1.0; 3],
        )
    };
    must_fail(&xml, "no frames", || write(&[], "s", 250));
    must_fail(&xml, "empty grids", || {
        write(&[(1, &Grids::default())], "s", 250)
    });
    must_fail(&xml, "decreasing", || write(&[(2, &a), (1, &a)], "s", 250));
    must_fail(&xml, "resolutions", || write(&[(1, &a), (2, &b)], "s", 250));
    must_fail(&xml, "shape name", || write(&[(1, &a)], "bad name", 250));
    must_fail(&xml, "tpf", || write(&[(1, &a)], "s", 0));
    must_fail(&xml, "32-bit ticks", || write(&[(i32::MAX, &a)], "s", 250));
}

// ---------------------------------------------------------------------------------------------
// Damaged input.

/// Data files to damage: the written fire ball in both formats and layouts, and the real caches.
fn sample_files(test: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = out_dir(test);
    let mut files = Vec::new();
    for layout in ALL_LAYOUTS {
        let sub = dir.join(format!("{:?}_{:?}", layout.0, layout.1));
        write_fireball(&sub, layout);
        let ext = layout.1.extension();
        let name = match layout.0 {
            CacheKind::OneFile => format!("fireCache.{ext}"),
            CacheKind::OneFilePerFrame => format!("fireCacheFrame2.{ext}"),
        };
        let path = sub.join(name);
        files.push((path.clone(), std::fs::read(&path).unwrap()));
    }
    if let Some(shared) = shared(test) {
        for name in [
            "ufbx_sine_mxsf_regular/cache.mcx",
            "ufbx_sine_mcmf_undersample/cacheFrame7.mc",
        ] {
            let path = shared.join(name);
            files.push((path.clone(), std::fs::read(&path).unwrap()));
        }
    }
    files
}

/// Parses `bytes` as data file `path` and, for fluid shapes, converts every frame.
fn parse_everything(path: &Path, bytes: &[u8]) -> Result<DataFile, Error> {
    let data = ncache::parse_data(path, bytes)?;
    for frame in &data.frames {
        if frame
            .channels
            .iter()
            .any(|c| c.name.starts_with("fluidShape1_"))
        {
            frame.clone().into_fluid(path, "fluidShape1")?;
        }
    }
    Ok(data)
}

#[test]
fn truncated_data_files_are_errors() {
    for (path, bytes) in sample_files("truncated_data_files_are_errors") {
        let full = ncache::parse_data(&path, &bytes).unwrap();
        let len = bytes.len();
        let cuts = (1..20).map(|i| len * i / 20).chain(0..64.min(len));
        for cut in cuts {
            let context = format!("{} cut to {cut} bytes", path.display());
            let head = &bytes[..cut];
            // A cut that falls between two time samples leaves a valid, shorter file.
            if no_panic(&path, &context, || parse_everything(&path, head)).is_none() {
                let part = ncache::parse_data(&path, head).unwrap();
                assert!(part.frames.len() < full.frames.len(), "{context}");
                assert!(full.frames.starts_with(&part.frames), "{context}");
            }
        }
    }
}

#[test]
fn truncated_files_on_disk_are_errors() {
    for layout in ALL_LAYOUTS {
        let dir = out_dir(&format!("truncated_on_disk_{:?}_{:?}", layout.0, layout.1));
        let xml = write_fireball(&dir, layout);
        let d = ncache::read_description(&xml).unwrap();
        let path = d.data_file(2.0);
        let bytes = std::fs::read(&path).unwrap();
        for i in 0..20 {
            let cut = bytes.len() * i / 20;
            std::fs::write(&path, &bytes[..cut]).unwrap();
            for f in [1.0, 2.0, 3.0] {
                let context = format!("{layout:?} cut to {cut}, frame {f}");
                let result = no_panic(&path, &context, || d.read_fluid("fluidShape1", f));
                match (layout.0, result) {
                    // Only frame 2's file is cut; the others read as before.
                    (CacheKind::OneFilePerFrame, result) => {
                        assert_eq!(result.is_some(), f == 2.0, "{context}: {result:?}");
                    }
                    // Only samples wholly before the cut of a one-file cache may still be read.
                    (CacheKind::OneFile, None) => assert!(f < 3.0 && cut > 0, "{context}"),
                    (CacheKind::OneFile, Some(_)) => {}
                }
            }
        }
    }
}

#[test]
fn bit_flips_are_errors_or_values_never_panics() {
    for (path, bytes) in sample_files("bit_flips_are_errors_or_values_never_panics") {
        // Every bit of the first 256 bytes (headers), then deterministic scattered positions.
        let mut positions: Vec<(usize, u8)> = (0..bytes.len().min(256))
            .flat_map(|p| (0..8).map(move |b| (p, b)))
            .collect();
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..1500 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            positions.push(((state >> 8) as usize % bytes.len(), (state % 8) as u8));
        }
        let mut damaged = bytes.clone();
        for (p, b) in positions {
            damaged[p] ^= 1 << b;
            let context = format!("{} bit {b} of byte {p} flipped", path.display());
            no_panic(&path, &context, || parse_everything(&path, &damaged));
            damaged[p] ^= 1 << b;
        }
    }
}

/// The offset of the data chunk header (after CHNM and SIZE) of `channel`, and the SIZE value's
/// offset, in a written file.
fn find_channel(bytes: &[u8], format: Format, channel: &str) -> (usize, usize) {
    let mut name = channel.as_bytes().to_vec();
    name.push(0);
    let at = bytes.windows(name.len()).position(|w| w == name).unwrap();
    let header = if format == Format::Mcc { 8 } else { 16 };
    let padded = name
        .len()
        .next_multiple_of(if format == Format::Mcc { 4 } else { 8 });
    let size_chunk = at + padded;
    assert_eq!(&bytes[size_chunk..size_chunk + 4], b"SIZE");
    let size_value = size_chunk + header;
    let data = size_value + if format == Format::Mcc { 4 } else { 8 };
    (data, size_value)
}

#[test]
fn a_wrong_size_is_an_error() {
    for layout in ALL_LAYOUTS {
        let dir = out_dir(&format!("wrong_size_{:?}_{:?}", layout.0, layout.1));
        let xml = write_fireball(&dir, layout);
        let d = ncache::read_description(&xml).unwrap();
        let path = d.data_file(1.0);
        let mut bytes = std::fs::read(&path).unwrap();
        let (data, size) = find_channel(&bytes, layout.1, "fluidShape1_density");
        assert_eq!(&bytes[data..data + 4], b"FBCA");
        let count = u32::from_be_bytes(bytes[size..size + 4].try_into().unwrap());
        bytes[size..size + 4].copy_from_slice(&(count - 1).to_be_bytes());
        let e = must_fail(&path, "SIZE - 1", || ncache::parse_data(&path, &bytes));
        assert!(
            e.contains(&format!(
                "channel `fluidShape1_density`: SIZE says {} elements ({} bytes of FBCA), but \
                 the data chunk holds {} bytes",
                count - 1,
                4 * (count - 1),
                4 * count
            )),
            "{e}"
        );
        std::fs::write(&path, &bytes).unwrap();
        must_fail(&path, "read_fluid", || d.read_fluid("fluidShape1", 1.0));
    }
}

#[test]
fn a_channel_not_matching_the_resolution_is_an_error() {
    let dir = out_dir("resolution_mismatch");
    let xml = dir.join("bad.xml");
    let channels = [
        "fluidShape1_density",
        "fluidShape1_resolution",
        "fluidShape1_offset",
    ];
    std::fs::write(&xml, description_xml("mcc", &channels, (250, 250))).unwrap();
    let frame = |density: usize, velocity: Option<usize>| {
        let mut c = vec![
            ("fluidShape1_density", vec![0.5; density]),
            ("fluidShape1_resolution", vec![10.0, 10.0, 10.0]),
            ("fluidShape1_offset", vec![0.0; 3]),
        ];
        if let Some(v) = velocity {
            c.push(("fluidShape1_velocity", vec![0.0; v]));
        }
        data_file(Format::Mcc, 250, 250, &[(None, c)])
    };
    let path = dir.join("badFrame1.mc");
    let d = ncache::read_description(&xml).unwrap();

    std::fs::write(&path, frame(999, None)).unwrap();
    let e = must_fail(&path, "999 densities", || d.read_fluid("fluidShape1", 1.0));
    assert_eq!(
        e,
        format!(
            "{}: channel `fluidShape1_density` holds 999 values, the 10x10x10 grid needs 1000",
            path.display()
        )
    );
    std::fs::write(&path, frame(1000, Some(3299))).unwrap();
    let e = must_fail(&path, "3299 velocities", || {
        d.read_fluid("fluidShape1", 1.0)
    });
    assert!(
        e.contains("holds 3299 values, the 10x10x10 grid needs 3000 (3 per voxel) or 3300"),
        "{e}"
    );
    // Both accepted velocity layouts.
    for n in [3000, 3300] {
        std::fs::write(&path, frame(1000, Some(n))).unwrap();
        let fluid = d.read_fluid("fluidShape1", 1.0).unwrap();
        assert_eq!(fluid.grids.velocity.unwrap().data().len(), 1000);
        assert_eq!(fluid.grids.density.unwrap().data().len(), 1000);
    }
    // A resolution that is not three whole numbers.
    let bad = data_file(
        Format::Mcc,
        250,
        250,
        &[(None, vec![("fluidShape1_resolution", vec![10.0, 2.5, 1.0])])],
    );
    std::fs::write(&path, bad).unwrap();
    must_fail(&path, "fractional resolution", || {
        d.read_fluid("fluidShape1", 1.0)
    });
}

#[test]
fn missing_data_files_are_named() {
    // Per frame: one file removed.
    let dir = out_dir("missing_per_frame");
    let xml = write_fireball(&dir, (CacheKind::OneFilePerFrame, Format::Mcx));
    let gone = dir.join("fireCacheFrame2.mcx");
    std::fs::remove_file(&gone).unwrap();
    let d = ncache::read_description(&xml).unwrap();
    assert_eq!(d.frames(), [1.0, 3.0]);
    let e = must_fail(&gone, "frame 2", || d.read_frame(2.0));
    assert!(e.contains("data file not found"), "{e}");
    assert!(e.contains(&xml.display().to_string()), "{e}");
    d.read_fluid("fluidShape1", 3.0).unwrap();

    // One file: the file removed.
    let dir = out_dir("missing_one_file");
    let xml = write_fireball(&dir, (CacheKind::OneFile, Format::Mcc));
    let gone = dir.join("fireCache.mc");
    std::fs::remove_file(&gone).unwrap();
    let d = ncache::read_description(&xml).unwrap();
    must_fail(&gone, "one file", || d.read_fluid("fluidShape1", 1.0));

    // A description whose data files were never there.
    let dir = out_dir("missing_all");
    let xml = dir.join("lonely.xml");
    std::fs::write(&xml, description_xml("mcc", &["a_density"], (250, 500))).unwrap();
    let d = ncache::read_description(&xml).unwrap();
    assert!(d.frames().is_empty());
    must_fail(&dir.join("lonelyFrame1.mc"), "never written", || {
        d.read_frame(1.0)
    });
}

#[test]
fn malformed_descriptions_are_errors() {
    let dir = out_dir("malformed_xml");
    let good = description_xml("mcc", &["a_density"], (250, 500));
    let cases: Vec<(&str, String)> = vec![
        ("not xml", "<Autodesk_Cache_File><cacheType".to_owned()),
        ("empty", String::new()),
        ("wrong root", good.replace("Autodesk_Cache_File", "Cache")),
        ("no cacheType", good.replace("cacheType", "cacheKind")),
        ("bad type", good.replace("OneFilePerFrame", "ManyFiles")),
        ("bad format", good.replace("\"mcc\"", "\"abc\"")),
        ("bad range", good.replace("250-500", "250:500")),
        (
            "zero tpf",
            good.replace("TimePerFrame=\"250\"", "TimePerFrame=\"0\""),
        ),
        (
            "unknown channel type",
            good.replace("FloatArray", "IntArray"),
        ),
        ("bad sampling", good.replace("Regular", "Sometimes")),
        (
            "bad start",
            good.replace("StartTime=\"250\"", "StartTime=\"soon\""),
        ),
        ("no name", good.replace("ChannelName", "Name")),
    ];
    for (i, (what, text)) in cases.iter().enumerate() {
        let xml = dir.join(format!("case{i}.xml"));
        std::fs::write(&xml, text).unwrap();
        let e = must_fail(&xml, what, || ncache::read_description(&xml));
        if *what == "unknown channel type" {
            assert!(
                e.contains("channel `a_density` has ChannelType `IntArray`"),
                "{e}"
            );
        }
    }
    let xml = dir.join("binary.xml");
    std::fs::write(&xml, [0xff, 0xfe, 0x00, 0x3c]).unwrap();
    must_fail(&xml, "not UTF-8", || ncache::read_description(&xml));
    let xml = dir.join("absent.xml");
    must_fail(&xml, "absent", || ncache::read_description(&xml));
}

#[test]
fn absurd_sizes_are_errors_not_allocations() {
    let path = PathBuf::from("absurd.mcx");
    let frame = data_file(
        Format::Mcx,
        250,
        250,
        &[(
            None,
            vec![("s_density", vec![1.0; 8]), ("s_resolution", vec![2.0; 3])],
        )],
    );
    let (data, size) = find_channel(&frame, Format::Mcx, "s_density");
    let huge = 1u64 << 60;
    // The data chunk's size, then the SIZE count to match it, then the group's size.
    let mut bytes = frame.clone();
    bytes[data + 8..data + 16].copy_from_slice(&huge.to_be_bytes());
    let e = must_fail(&path, "data size 2^60", || {
        ncache::parse_data(&path, &bytes)
    });
    assert!(e.contains("SIZE says 8 elements"), "{e}");
    bytes[size..size + 4].copy_from_slice(&u32::MAX.to_be_bytes());
    must_fail(&path, "SIZE 2^32-1", || ncache::parse_data(&path, &bytes));
    let mut bytes = frame.clone();
    bytes[size..size + 4].copy_from_slice(&u32::MAX.to_be_bytes());
    must_fail(&path, "SIZE alone", || ncache::parse_data(&path, &bytes));
    let mych = frame.windows(4).position(|w| w == b"MYCH").unwrap();
    let mut bytes = frame.clone();
    bytes[mych - 8..mych].copy_from_slice(&huge.to_be_bytes());
    let e = must_fail(&path, "group size 2^60", || {
        ncache::parse_data(&path, &bytes)
    });
    assert!(
        e.contains("truncated: MYCH group body needs 1152921504606846972 bytes"),
        "{e}"
    );
    // A chunk size that wraps when padded.
    let mut bytes = frame.clone();
    bytes[data + 8..data + 16].copy_from_slice(&u64::MAX.to_be_bytes());
    must_fail(&path, "size 2^64-1", || ncache::parse_data(&path, &bytes));

    // The same through a file on disk (read group by group).
    let dir = out_dir("absurd");
    let xml = dir.join("absurd.xml");
    let text =
        description_xml("mcx", &["s_density"], (250, 250)).replace("OneFilePerFrame", "OneFile");
    std::fs::write(&xml, text).unwrap();
    let d = ncache::read_description(&xml).unwrap();
    let on_disk = dir.join("absurd.mcx");
    let mut bytes = frame.clone();
    bytes[mych - 8..mych].copy_from_slice(&huge.to_be_bytes());
    std::fs::write(&on_disk, &bytes).unwrap();
    must_fail(&on_disk, "group size 2^60 on disk", || d.read_frame(1.0));

    // FOR4: a 32-bit size near 2^32.
    let frame4 = data_file(
        Format::Mcc,
        250,
        250,
        &[(None, vec![("s_density", vec![1.0; 8])])],
    );
    let (data4, _) = find_channel(&frame4, Format::Mcc, "s_density");
    let mut bytes = frame4.clone();
    bytes[data4 + 4..data4 + 8].copy_from_slice(&0xffff_fff0u32.to_be_bytes());
    must_fail(&path, "FOR4 size", || ncache::parse_data(&path, &bytes));
    let mut bytes = frame4;
    bytes[4..8].copy_from_slice(&0xffff_fff0u32.to_be_bytes());
    must_fail(&path, "FOR4 header size", || {
        ncache::parse_data(&path, &bytes)
    });

    let largest = LARGEST_ALLOCATION.load(Ordering::Relaxed);
    assert!(
        largest < ABSURD_ALLOCATION,
        "an allocation of {largest} bytes"
    );
}

#[test]
fn other_bytes_are_not_a_cache() {
    let path = Path::new("notes.mc");
    for bytes in [
        &b""[..],
        b"FOR",
        b"FORM\0\0\0\x04CACH",
        b"hello world, not a cache",
    ] {
        must_fail(path, "not IFF", || ncache::parse_data(path, bytes));
    }
    // A FOR8 group inside a FOR4 file.
    let mut bytes = data_file(Format::Mcc, 1, 1, &[]);
    bytes.extend(group(Format::Mcx, b"MYCH", &[]));
    let e = must_fail(path, "mixed", || ncache::parse_data(path, &bytes));
    assert!(e.contains("wrong tag `FOR8`"), "{e}");
    // Several samples without TIME.
    let bytes = data_file(Format::Mcc, 1, 1, &[(None, vec![]), (None, vec![])]);
    let e = must_fail(path, "untimed", || ncache::parse_data(path, &bytes));
    assert!(e.contains("has no TIME chunk"), "{e}");
}
