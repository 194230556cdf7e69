//! Tests of the OpenVDB reader: real files against OpenVDB's own `vdb_print` listings, the S1
//! benchmark grid against its check values, damaged files, and small files built here.
//!
//! Real files are read from `$NIMBUS_SHARED_DATA/vdb` (and `$NIMBUS_SHARED_DATA/../bench`);
//! without the variable those tests print a note and pass.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use glam::{DVec3, IVec3};
use nimbus_io::vdb::{self, ErrorKind, GridClass, LoadOptions, Role, ValueType};

mod common;

use common::LARGEST_ALLOCATION;

/// Nothing any test here loads legitimately comes near this.
const ABSURD_ALLOCATION: usize = 256 << 20;

use common::shared;

fn vdb_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("vdb"))
        .expect("$NIMBUS_SHARED_DATA/vdb")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vdb"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    files
}

/// One grid of a `vdb_print -l -m` listing.
#[derive(Debug, Default)]
struct Printed {
    name: String,
    active_voxels: u64,
    active_tiles: u64,
    leaves: u64,
    bounds: Option<([i32; 3], [i32; 3])>,
    min: Vec<f32>,
    max: Vec<f32>,
    background: Vec<f32>,
    voxel_size: f64,
    class: String,
}

fn numbers(s: &str) -> Vec<f64> {
    s.split(|c: char| !(c.is_ascii_digit() || "-+.e".contains(c)))
        .filter_map(|t| t.parse().ok())
        .collect()
}

fn parse_listing(text: &str) -> Vec<Printed> {
    text.split("\nName: ")
        .skip(1)
        .map(|section| {
            let mut p = Printed {
                name: section.lines().next().unwrap().trim().to_owned(),
                ..Default::default()
            };
            for line in section.lines().map(str::trim) {
                let value = |key: &str| line.strip_prefix(key).map(str::trim);
                if let Some(v) = value("Number of active voxels:") {
                    p.active_voxels = v.replace(',', "").parse().unwrap();
                } else if let Some(v) = value("Number of active tiles:") {
                    p.active_tiles = v.replace(',', "").parse().unwrap();
                } else if let Some(v) = value("Root(") {
                    let leaf = v.split("Leaf(").nth(1).unwrap();
                    p.leaves = leaf
                        .split(" x")
                        .next()
                        .unwrap()
                        .replace(',', "")
                        .parse()
                        .unwrap();
                } else if let Some(v) = value("Bounding box of active voxels:") {
                    let n: Vec<i32> = numbers(v).into_iter().map(|x| x as i32).collect();
                    p.bounds = Some(([n[0], n[1], n[2]], [n[3], n[4], n[5]]));
                } else if let Some(v) = value("Min value:") {
                    p.min = numbers(v).into_iter().map(|x| x as f32).collect();
                } else if let Some(v) = value("Max value:") {
                    p.max = numbers(v).into_iter().map(|x| x as f32).collect();
                } else if let Some(v) = value("Background value:") {
                    p.background = numbers(v).into_iter().map(|x| x as f32).collect();
                } else if let Some(v) = value("voxel size:") {
                    p.voxel_size = v.parse().unwrap();
                } else if let Some(v) = value("class:") {
                    p.class = v.to_owned();
                }
            }
            p
        })
        .collect()
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

// ---------------------------------------------------------------------------------------------
// Real files.

#[test]
fn every_file_matches_its_vdb_print_listing() {
    let Some(dir) = shared("every_file_matches_its_vdb_print_listing") else {
        return;
    };
    for path in vdb_files(&dir) {
        let listing = std::fs::read_to_string(path.with_extension("vdb.vdb_print.txt")).unwrap();
        let printed = parse_listing(&listing);
        let file = vdb::open(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!((220..=224).contains(&file.file_version));
        let infos = file.info().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(infos.len(), printed.len(), "{}", path.display());
        for p in &printed {
            let at = format!("{} grid {}", path.display(), p.name);
            let info = infos
                .iter()
                .find(|i| i.name == p.name)
                .unwrap_or_else(|| panic!("{at}: missing"));
            assert_eq!(info.active_voxels, Some(p.active_voxels), "{at}");
            assert_eq!(info.active_tiles, Some(p.active_tiles), "{at}");
            assert_eq!(info.leaf_nodes, Some(p.leaves), "{at}");
            assert_eq!(
                info.active_bounds
                    .map(|(a, b)| (a.to_array(), b.to_array())),
                p.bounds,
                "{at}"
            );
            let bg = info.background.as_ref().unwrap();
            assert!(
                bg.iter()
                    .zip(&p.background)
                    .all(|(a, b)| close(*a, *b, 1e-3)),
                "{at}: {bg:?}"
            );
            let vs = info.voxel_size.unwrap();
            // vdb_print rounds to three significant digits.
            assert!(
                (vs - DVec3::splat(p.voxel_size)).abs().max_element() <= 5e-3 * p.voxel_size,
                "{at}: {vs}"
            );
            let class = match p.class.as_str() {
                "fog volume" => GridClass::FogVolume,
                "level set" => GridClass::LevelSet,
                "staggered" => GridClass::Staggered,
                _ => GridClass::Unknown,
            };
            assert_eq!(info.class, class, "{at}");
            match (info.value_range, p.min.len()) {
                (None, _) => assert_eq!(p.active_voxels, 0, "{at}"),
                (Some((lo, hi)), 1) => {
                    assert!(
                        close(lo, p.min[0], 1e-3) && close(hi, p.max[0], 1e-3),
                        "{at}: {lo}..{hi}"
                    );
                }
                (Some((lo, hi)), _) => {
                    // vdb_print's vector min/max are the lexicographically extreme values; their
                    // lengths must lie within our range of lengths.
                    assert!(info.value_type.is_vector(), "{at}");
                    for v in [&p.min, &p.max] {
                        let len = v.iter().map(|c| c * c).sum::<f32>().sqrt();
                        assert!(
                            lo - 1e-3 <= len && len <= hi + 1e-3,
                            "{at}: |{v:?}| not in {lo}..{hi}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn fog_volumes_load_densely_and_level_sets_are_refused() {
    let Some(dir) = shared("fog_volumes_load_densely_and_level_sets_are_refused") else {
        return;
    };
    for path in vdb_files(&dir) {
        let file = vdb::open(&path).unwrap();
        let infos = file.info().unwrap();
        if let Some(ls) = infos.iter().find(|i| i.class == GridClass::LevelSet) {
            // Not mapped by name, so ask for it.
            let options = LoadOptions {
                names: vec![(ls.name.clone(), Role::Density)],
                ..Default::default()
            };
            let result = file.load_volume(&options);
            let e = result.unwrap_err().to_string();
            assert!(
                e.starts_with(&path.display().to_string()) && e.contains("is a level set"),
                "{e}"
            );
            assert!(e.contains("nimbus renders fog volumes"), "{e}");
            continue;
        }
        let v = file
            .load_volume(&LoadOptions::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let density = infos.iter().find(|i| i.name == "density").unwrap();
        let (lo, hi) = density.active_bounds.unwrap();
        // Every role grid of these files shares the density box.
        assert_eq!(v.index_min, lo, "{}", path.display());
        assert_eq!(v.resolution, (hi - lo + 1).as_uvec3(), "{}", path.display());
        let d = v.grids.density.as_ref().unwrap();
        let (dmin, dmax) = d.range();
        let (amin, amax) = density.value_range.unwrap();
        assert!(
            close(dmax, amax, 1e-6) || dmax >= amax,
            "{}",
            path.display()
        );
        assert!(dmin <= amin + 1e-6, "{}", path.display());
        assert_eq!(v.index_to_world, density.index_to_world.unwrap());
    }
}

#[test]
fn blender_grids_map_to_roles_in_one_box() {
    let Some(dir) = shared("blender_grids_map_to_roles_in_one_box") else {
        return;
    };
    let path = dir.join("vdb/blender_fluid_data_0001.vdb");
    let v = vdb::load_volume(&path, &LoadOptions::default()).unwrap();
    assert_eq!(v.index_min, IVec3::splat(5));
    assert_eq!(v.resolution.to_array(), [14, 14, 15]);
    let roles: Vec<(Role, &str)> = v.sources.iter().map(|(r, n)| (*r, n.as_str())).collect();
    assert!(roles.contains(&(Role::Density, "density")));
    assert!(roles.contains(&(Role::Velocity, "velocity")));
    assert!(roles.contains(&(Role::Temperature, "temperature")));
    assert!(roles.contains(&(Role::Fuel, "flame")));
    // `flame` has no active voxels: it is its background (0) over the box.
    assert_eq!(v.grids.fuel.as_ref().unwrap().range(), (0.0, 0.0));
    let t = v.grids.temperature.as_ref().unwrap();
    assert!(
        t.data()
            .iter()
            .all(|&x| x == 0.0 || close(x, 1.97461, 1e-3))
    );
    let vel = v.grids.velocity.as_ref().unwrap();
    assert!(
        vel.data()
            .iter()
            .all(|c| c.iter().all(|x| x.is_finite() && x.abs() < 2.0))
    );
    assert!(vel.data().iter().any(|c| c != &[0.0; 3]));
    // An extra grid joins the box: `shadow` is active over 0..=22 × 0..=22 × 0..=23.
    let options = LoadOptions {
        extra: vec!["shadow".into()],
        ..Default::default()
    };
    let v = vdb::load_volume(&path, &options).unwrap();
    assert_eq!(
        (v.index_min, v.resolution.to_array()),
        (IVec3::ZERO, [23, 23, 24])
    );
    assert_eq!(v.extra[0].0, "shadow");
    assert_eq!(v.extra[0].1.range(), (-1.0, -1.0));
    // Asking for the empty grid as density: "no active voxels".
    let options = LoadOptions {
        names: vec![("flame".into(), Role::Density)],
        ..Default::default()
    };
    let e = vdb::load_volume(&path, &options).unwrap_err().to_string();
    assert!(e.contains("no active voxels") && e.contains("flame"), "{e}");
    // A vector grid for a scalar role, and a missing name.
    let options = LoadOptions {
        names: vec![("velocity".into(), Role::Pressure)],
        ..Default::default()
    };
    assert!(
        vdb::load_volume(&path, &options)
            .unwrap_err()
            .to_string()
            .contains("scalar")
    );
    let options = LoadOptions {
        names: vec![("smoke".into(), Role::Density)],
        ..Default::default()
    };
    let e = vdb::load_volume(&path, &options).unwrap_err().to_string();
    assert!(
        e.contains("no grid named `smoke`") && e.contains("`density`"),
        "{e}"
    );
}

#[test]
fn a_box_over_the_limit_is_an_error_naming_grid_box_and_limit() {
    let Some(dir) = shared("a_box_over_the_limit_is_an_error_naming_grid_box_and_limit") else {
        return;
    };
    let path = dir.join("vdb/vpt_wdas_cloud_sixteenth.vdb");
    let options = LoadOptions {
        max_dense_voxels: 1_000_000,
        ..Default::default()
    };
    let e = vdb::load_volume(&path, &options).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(
            e.kind,
            ErrorKind::TooLarge {
                limit: 1_000_000,
                ..
            }
        ),
        "{msg}"
    );
    assert_eq!(e.kind.box_voxels(), Some(126 * 86 * 154));
    assert!(
        msg.contains("`density`") && msg.contains("[-66, -21, -90]") && msg.contains("1000000"),
        "{msg}"
    );
    assert_eq!(vdb::DEFAULT_MAX_DENSE_VOXELS, 1 << 30);
}

#[test]
fn s1_bench_grid_has_its_check_values() {
    let Some(dir) = shared("s1_bench_grid_has_its_check_values") else {
        return;
    };
    let path = dir.join("../bench/s1_smoke_128.vdb");
    let v = vdb::load_volume(&path, &LoadOptions::default()).unwrap();
    let d = v.grids.density.as_ref().unwrap();
    let data = d.data();
    let sum: f64 = data.iter().map(|&x| f64::from(x)).sum();
    let nonzero = data.iter().filter(|&&x| x != 0.0).count();
    let max = data.iter().copied().fold(f32::MIN, f32::max);
    assert_eq!(nonzero, 335_904);
    assert!((sum - 131_895.37).abs() < 0.05, "sum {sum}");
    // The README rounds the maximum to 0.92844; the file (and the README's own generator, checked
    // voxel by voxel against this reader) has 0.9284115.
    assert!(close(max, 0.92844, 1e-4), "max {max}");
    // Likewise the mean: the sum gives 0.0628926, the README says 0.062889.
    assert!((sum / 128f64.powi(3) - 0.062889).abs() < 1e-5);
    // Index (0, 0, 0) sits at world (−0.49609375, …), voxels are 1/128 wide.
    let origin = v.index_to_world.transform_point3(DVec3::ZERO);
    assert!(
        (origin - DVec3::splat(-0.49609375)).abs().max_element() < 1e-12,
        "{origin}"
    );
    let step = v.index_to_world.transform_vector3(DVec3::ONE);
    assert!((step - DVec3::splat(1.0 / 128.0)).abs().max_element() < 1e-12);
    // The dense box is the active box, inside 0..128.
    assert!(
        v.index_min.min_element() >= 0
            && (v.index_min + v.resolution.as_ivec3()).max_element() <= 128
    );
}

// ---------------------------------------------------------------------------------------------
// Damaged files.

/// Parses, lists and loads a damaged file; returns the outcome, asserting no panic, an error
/// message that starts with the path, and no absurd allocation.
fn try_damaged(path: &Path, data: Vec<u8>) -> Result<(), String> {
    let outcome = catch_unwind(AssertUnwindSafe(|| -> Result<(), vdb::Error> {
        let file = vdb::parse(path, data)?;
        file.info()?;
        // A damaged origin can make a box of any size up to the limit; keep it small here.
        file.load_volume(&LoadOptions {
            max_dense_voxels: 1 << 22,
            ..Default::default()
        })
        .map(|_| ())
    }));
    let outcome = outcome.unwrap_or_else(|_| panic!("{}: the reader panicked", path.display()));
    let largest = LARGEST_ALLOCATION.load(Ordering::Relaxed);
    assert!(
        largest < ABSURD_ALLOCATION,
        "{}: allocated {largest} bytes at once",
        path.display()
    );
    outcome.map_err(|e| {
        let msg = e.to_string();
        assert!(msg.starts_with(&path.display().to_string()), "{msg}");
        msg
    })
}

/// Files that load without error when intact (the level set is refused by design).
fn loadable(dir: &Path) -> Vec<PathBuf> {
    vdb_files(dir)
        .into_iter()
        .filter(|p| !p.to_string_lossy().contains("cortex"))
        .collect()
}

#[test]
fn truncated_files_are_errors() {
    let Some(dir) = shared("truncated_files_are_errors") else {
        return;
    };
    for path in vdb_files(&dir) {
        let data = std::fs::read(&path).unwrap();
        let n = data.len();
        let lengths = (0..20)
            .map(|i| i * n / 20)
            .chain(0..200.min(n))
            .chain([n - 1]);
        for len in lengths {
            let label = PathBuf::from(format!("{}@{len}", path.display()));
            let e = try_damaged(&label, data[..len].to_vec());
            assert!(
                e.is_err(),
                "{}: truncated at {len} bytes was accepted",
                path.display()
            );
        }
    }
}

#[test]
fn zero_filled_files_are_errors() {
    let Some(dir) = shared("zero_filled_files_are_errors") else {
        return;
    };
    for path in vdb_files(&dir) {
        let n = std::fs::metadata(&path).unwrap().len() as usize;
        let e = try_damaged(&path, vec![0; n]).unwrap_err();
        assert!(e.contains("not an OpenVDB file"), "{e}");
    }
}

#[test]
fn bit_flips_never_panic() {
    let Some(dir) = shared("bit_flips_never_panic") else {
        return;
    };
    for path in vdb_files(&dir) {
        let data = std::fs::read(&path).unwrap();
        let mut state = 0x9e37_79b9_7f4a_7c15u64 ^ data.len() as u64;
        let (mut errors, mut flips) = (0, 0);
        // Every bit of the header (but the UUID, which nothing reads) and the first metadata,
        // then pseudo-random positions.
        let random = if data.len() < 1 << 20 { 300 } else { 100 };
        let positions = (0..21 * 8)
            .chain(57 * 8..89 * 8)
            .map(|b| (b / 8, b % 8))
            .chain((0..random).map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (
                    (state >> 33) as usize % data.len(),
                    (state >> 29) as usize % 8,
                )
            }))
            .collect::<Vec<_>>();
        for (byte, bit) in positions {
            let mut d = data.clone();
            d[byte] ^= 1 << bit;
            let label = PathBuf::from(format!("{}@{byte}.{bit}", path.display()));
            flips += 1;
            errors += usize::from(try_damaged(&label, d).is_err());
        }
        eprintln!("{}: {errors} of {flips} bit flips rejected", path.display());
    }
}

#[test]
fn absurd_header_values_are_errors() {
    let Some(dir) = shared("absurd_header_values_are_errors") else {
        return;
    };
    let path = dir.join("vdb/vpt_box.vdb");
    let data = std::fs::read(&path).unwrap();
    let file = vdb::parse(&path, data.clone()).unwrap();
    let tree = file.grids[0].tree_offset as usize;
    // Offsets: 57 file metadata count, 61 the first metadata name's length.
    let meta_count = 57;
    let name_len = 61;
    let grid_count = 61
        + 4
        + 7
        + 4
        + 6
        + 4
        + u32::from_le_bytes(data[61 + 4 + 7 + 4 + 6..][..4].try_into().unwrap()) as usize;
    let patches: Vec<(&str, usize, Vec<u8>)> = vec![
        (
            "string length 2^32-1",
            name_len,
            u32::MAX.to_le_bytes().to_vec(),
        ),
        (
            "metadata count 2^32-1",
            meta_count,
            u32::MAX.to_le_bytes().to_vec(),
        ),
        (
            "grid count 2^31-1",
            grid_count,
            i32::MAX.to_le_bytes().to_vec(),
        ),
        (
            "grid count -2^31",
            grid_count,
            i32::MIN.to_le_bytes().to_vec(),
        ),
        (
            "root tile count 2^32-1",
            tree + 8,
            u32::MAX.to_le_bytes().to_vec(),
        ),
        (
            "root child count 2^32-1",
            tree + 12,
            u32::MAX.to_le_bytes().to_vec(),
        ),
        (
            "grid offset 2^60",
            grid_count + 4 + 4 + 7 + 4 + 16 + 4,
            (1i64 << 60).to_le_bytes().to_vec(),
        ),
    ];
    assert_eq!(&data[grid_count + 8..grid_count + 15], b"density");
    for (what, at, bytes) in patches {
        let mut d = data.clone();
        d[at..at + bytes.len()].copy_from_slice(&bytes);
        let label = PathBuf::from(format!("{}({what})", path.display()));
        let e = try_damaged(&label, d);
        assert!(e.is_err(), "{what} was accepted");
        eprintln!("{what}: {}", e.unwrap_err());
    }
    // The first blosc byte count of the root child's tile values: origin, two 32³ masks, then
    // the metadata byte (vpt_box stores no inactive values or selection mask there).
    let count_at = tree + 16 + 12 + 2 * 4096 + 1;
    assert_eq!(
        data[count_at - 1],
        0,
        "expected metadata byte 0 (NO_MASK_OR_INACTIVE_VALS)"
    );
    let mut d = data.clone();
    d[count_at..count_at + 8].copy_from_slice(&(1i64 << 60).to_le_bytes());
    let e = try_damaged(&path, d).unwrap_err();
    assert!(e.contains("truncated") && e.contains("blosc"), "{e}");
    for path in loadable(&dir) {
        try_damaged(&path, std::fs::read(&path).unwrap()).unwrap();
    }
}

#[test]
fn missing_files_and_non_vdb_data_are_errors() {
    let e = vdb::open(Path::new("/nonexistent/x.vdb"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/nonexistent/x.vdb: cannot read"), "{e}");
    let e = vdb::parse(Path::new("a.vdb"), b"hello world, not a vdb".to_vec())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("a.vdb: not an OpenVDB file"), "{e}");
    let mut old = 0x5644_4220u64.to_le_bytes().to_vec();
    old.extend(219u32.to_le_bytes());
    let e = vdb::parse(Path::new("a.vdb"), old).unwrap_err().to_string();
    assert_eq!(e, "a.vdb: file version 219 is not supported (220–224 are)");
    let e = vdb::parse(Path::new("a.vdb"), vec![0x20, 0x42])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(
            "a.vdb: truncated: file header magic number needs 8 bytes at offset 0, 2 left"
        ),
        "{e}"
    );
}

#[test]
fn role_names() {
    for (name, role) in [
        ("density", Role::Density),
        ("Density", Role::Density),
        ("heat", Role::Temperature),
        ("TEMPERATURE", Role::Temperature),
        ("flames", Role::Fuel),
        ("fuel", Role::Fuel),
        ("v", Role::Velocity),
        ("vel", Role::Velocity),
        ("pressure", Role::Pressure),
    ] {
        assert_eq!(Role::for_grid_name(name), Some(role), "{name}");
    }
    assert_eq!(Role::for_grid_name("smoke"), None);
    assert_eq!(Role::for_grid_name("color_r"), None);
}

// ---------------------------------------------------------------------------------------------
// Files built here: a 5-4-3 tree with one root child, one 16³ node and one leaf.

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, v: u8) -> &mut Self {
        self.0.push(v);
        self
    }
    fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend(v.to_le_bytes());
        self
    }
    fn i32(&mut self, v: i32) -> &mut Self {
        self.0.extend(v.to_le_bytes());
        self
    }
    fn i64(&mut self, v: i64) -> &mut Self {
        self.0.extend(v.to_le_bytes());
        self
    }
    fn f32s(&mut self, v: &[f32]) -> &mut Self {
        v.iter().for_each(|x| self.0.extend(x.to_le_bytes()));
        self
    }
    fn f64s(&mut self, v: &[f64]) -> &mut Self {
        v.iter().for_each(|x| self.0.extend(x.to_le_bytes()));
        self
    }
    fn str(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32);
        self.0.extend(s.as_bytes());
        self
    }
    fn mask(&mut self, bits: usize, on: &[usize]) -> &mut Self {
        let mut m = vec![0u8; bits / 8];
        on.iter().for_each(|&n| m[n / 8] |= 1 << (n % 8));
        self.0.extend(m);
        self
    }
}

/// A grid: name, type, class, background, active node-4 tiles (slot, value), and the leaf at
/// the origin: (slot, value) of its active voxels. Compression: active mask only.
struct Grid<'a> {
    name: &'a str,
    type_name: &'a str,
    class: &'a str,
    components: usize,
    background: f32,
    tiles: Vec<(usize, f32)>,
    voxels: Vec<(usize, [f32; 3])>,
}

/// A grid's data. From version 222: per-grid compression flags (active mask), a metadata byte
/// before each value array, and only active values stored. Before: every tile value of slots
/// without a child, and leaf buffers that repeat the origin and a buffer count.
fn grid_body(g: &Grid<'_>, version: u32) -> Vec<u8> {
    let new = version >= 222;
    let mut w = Writer(Vec::new());
    let c = g.components;
    let bg = vec![g.background; c];
    if new {
        w.u32(0x2);
    }
    w.u32(1).str("class").str("string").str(g.class);
    w.str("ScaleTranslateMap")
        .f64s(&[1.0, 2.0, 3.0])
        .f64s(&[0.5; 3])
        .f64s(&[0.5; 3])
        .f64s(&[2.0; 3]);
    w.f64s(&[4.0; 3]).f64s(&[1.0; 3]);
    // Topology: buffer count, background, no root tiles, one child at the origin.
    w.i32(1).f32s(&bg).u32(0).u32(1).i32(0).i32(0).i32(0);
    // 32³ node: child at slot 0, no active tiles.
    w.mask(32768, &[0]).mask(32768, &[]);
    if new {
        w.u8(0); // no inactive values stored
    } else {
        w.f32s(&vec![g.background; c * 32767]);
    }
    // 16³ node: child at slot 0, active tiles.
    let tile_slots: Vec<usize> = g.tiles.iter().map(|t| t.0).collect();
    w.mask(4096, &[0]).mask(4096, &tile_slots);
    if new {
        w.u8(0);
        g.tiles.iter().for_each(|(_, v)| {
            w.f32s(&vec![*v; c]);
        });
    } else {
        for n in 1..4096 {
            let v = g
                .tiles
                .iter()
                .find(|t| t.0 == n)
                .map_or(g.background, |t| t.1);
            w.f32s(&vec![v; c]);
        }
    }
    // Leaf topology, then its buffer.
    let slots: Vec<usize> = g.voxels.iter().map(|v| v.0).collect();
    w.mask(512, &slots);
    w.mask(512, &slots);
    if new {
        w.u8(0);
        g.voxels.iter().for_each(|(_, v)| {
            w.f32s(&v[..c]);
        });
    } else {
        w.i32(0).i32(0).i32(0).u8(1);
        for n in 0..512 {
            let v = g
                .voxels
                .iter()
                .find(|v| v.0 == n)
                .map_or([g.background; 3], |v| v.1);
            w.f32s(&v[..c]);
        }
    }
    w.0
}

fn build_file(grids: &[Grid<'_>]) -> Vec<u8> {
    build_file_version(224, grids)
}

fn build_file_version(version: u32, grids: &[Grid<'_>]) -> Vec<u8> {
    let mut w = Writer(Vec::new());
    w.i64(0x5644_4220).u32(version).u32(10).u32(0).u8(1);
    if version < 222 {
        w.u8(0); // not zipped
    }
    w.0.extend([b'0'; 36]);
    w.u32(0).i32(grids.len() as i32);
    for g in grids {
        w.str(g.name).str(g.type_name).str("");
        let body = grid_body(g, version);
        let start = w.0.len() as i64 + 24;
        w.i64(start).i64(start).i64(start + body.len() as i64);
        w.0.extend(body);
    }
    w.0
}

fn slot(x: usize, y: usize, z: usize) -> usize {
    (x << 6) | (y << 3) | z
}

#[test]
fn a_built_file_reads_back() {
    let density = Grid {
        name: "density",
        type_name: "Tree_float_5_4_3",
        class: "fog volume",
        components: 1,
        background: 0.0,
        // 16³-node slot (1, 0, 0): the 8³ tile at index (8, 0, 0).
        tiles: vec![(1 << 8, 2.0)],
        voxels: vec![(slot(1, 2, 3), [0.5; 3]), (slot(2, 2, 3), [0.25; 3])],
    };
    // A staggered velocity over the whole leaf: vx = x, vy = 10 y, vz = 100 z on the min faces.
    let vel = Grid {
        name: "vel",
        type_name: "Tree_vec3s_5_4_3",
        class: "staggered",
        components: 3,
        background: 0.0,
        tiles: vec![],
        voxels: (0..512)
            .map(|n| {
                (
                    n,
                    [
                        (n >> 6) as f32,
                        10.0 * ((n >> 3) & 7) as f32,
                        100.0 * (n & 7) as f32,
                    ],
                )
            })
            .collect(),
    };
    let ls = Grid {
        name: "surface",
        class: "level set",
        ..density_like()
    };
    let mask = Grid {
        name: "mask",
        type_name: "Tree_bool_5_4_3",
        ..density_like()
    };
    let data = build_file(&[density, vel, ls]);
    let path = Path::new("built.vdb");
    let file = vdb::parse(path, data.clone()).unwrap();
    let infos = file.info().unwrap();
    let d = &infos[0];
    assert_eq!(
        (d.value_type.clone(), d.class),
        (ValueType::Float, GridClass::FogVolume)
    );
    assert_eq!(d.active_voxels, Some(2 + 512));
    assert_eq!(d.active_tiles, Some(1));
    assert_eq!(
        d.active_bounds,
        Some((IVec3::new(1, 0, 0), IVec3::new(15, 7, 7)))
    );
    assert_eq!(d.value_range, Some((0.25, 2.0)));
    let m = d.index_to_world.unwrap();
    assert_eq!(
        m.transform_point3(DVec3::new(2.0, 0.0, 0.0)),
        DVec3::new(2.0, 2.0, 3.0)
    );
    assert_eq!(infos[1].value_type, ValueType::Vec3Float);

    let v = file.load_volume(&LoadOptions::default()).unwrap();
    assert_eq!(
        (v.index_min, v.resolution.to_array()),
        (IVec3::ZERO, [16, 8, 8])
    );
    let g = v.grids.density.as_ref().unwrap();
    assert_eq!(g.voxel(1, 2, 3), 0.5);
    assert_eq!(g.voxel(2, 2, 3), 0.25);
    assert_eq!(g.voxel(0, 0, 0), 0.0);
    assert_eq!(g.voxel(8, 0, 0), 2.0);
    assert_eq!(g.voxel(15, 7, 7), 2.0);
    let vel = v.grids.velocity.as_ref().unwrap();
    assert_eq!(vel.voxel(3, 4, 5), [3.5, 45.0, 550.0]);
    // The last face of the leaf is followed by background.
    assert_eq!(vel.voxel(7, 7, 7), [3.5, 35.0, 350.0]);
    assert_eq!(vel.voxel(10, 0, 0), [0.0; 3]);
    // The texture-space unit cube spans the box.
    let t = v.texture_to_world();
    assert_eq!(
        t.transform_point3(DVec3::ZERO),
        m.transform_point3(DVec3::splat(-0.5))
    );

    let e = file
        .load_dense(&["surface"], 1 << 20)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "built.vdb: grid `surface` is a level set; nimbus renders fog volumes"
    );
    let file = vdb::parse(path, build_file(&[mask])).unwrap();
    let info = file.info().unwrap();
    assert_eq!(
        (info[0].value_type.clone(), info[0].active_voxels),
        (ValueType::Bool, None)
    );
    let e = file.load_dense(&["mask"], 1 << 20).unwrap_err().to_string();
    assert!(e.contains("`mask` is a boolean mask grid"), "{e}");

    // Every truncation of a built file is an error.
    for len in 0..data.len() {
        assert!(
            try_damaged(&PathBuf::from(format!("built@{len}")), data[..len].to_vec()).is_err(),
            "{len}"
        );
    }
}

#[test]
fn a_built_version_221_file_reads_back() {
    let density = Grid {
        tiles: vec![(1 << 8, 2.0)],
        voxels: vec![(slot(1, 2, 3), [0.5; 3]), (slot(2, 2, 3), [0.25; 3])],
        background: 0.125,
        ..density_like()
    };
    let data = build_file_version(221, &[density]);
    let file = vdb::parse(Path::new("old.vdb"), data).unwrap();
    assert_eq!((file.file_version, file.grids[0].compression), (221, 0));
    let info = &file.info().unwrap()[0];
    assert_eq!(info.active_voxels, Some(2 + 512));
    assert_eq!(
        info.active_bounds,
        Some((IVec3::new(1, 0, 0), IVec3::new(15, 7, 7)))
    );
    let v = file
        .load_volume(&LoadOptions {
            names: vec![("d".into(), Role::Density)],
            ..Default::default()
        })
        .unwrap();
    assert_eq!(v.index_min, IVec3::new(1, 0, 0));
    let g = v.grids.density.unwrap();
    // Dense (i, j, k) is index (i + 1, j, k).
    assert_eq!(
        (
            g.voxel(0, 2, 3),
            g.voxel(1, 2, 3),
            g.voxel(7, 0, 0),
            g.voxel(0, 0, 0)
        ),
        (0.5, 0.25, 2.0, 0.125)
    );
}

fn density_like() -> Grid<'static> {
    Grid {
        name: "d",
        type_name: "Tree_float_5_4_3",
        class: "fog volume",
        components: 1,
        background: 0.0,
        tiles: vec![],
        voxels: vec![(0, [1.0; 3])],
    }
}

/// Random damage to every real file; FUZZ_ITERS raises the count (30,000 in all ran clean by hand).
#[test]
fn random_damage_never_panics() {
    let Some(dir) = shared("random_damage_never_panics") else {
        return;
    };
    let iters: usize = std::env::var("FUZZ_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    for path in vdb_files(&dir) {
        let data = std::fs::read(&path).unwrap();
        let mut state = 0x1234_5678_9abc_def0u64 ^ data.len() as u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as usize
        };
        let mut errors = 0;
        for it in 0..iters {
            let mut d = data.clone();
            match it % 4 {
                0 => (0..1 + next() % 8).for_each(|_| {
                    let p = next() % d.len();
                    d[p] ^= 1 << (next() % 8)
                }),
                1 => {
                    let p = next() % d.len();
                    let v = next() as u8;
                    let n = 1 + next() % 16;
                    for b in d.iter_mut().skip(p).take(n) {
                        *b = v
                    }
                }
                2 => {
                    let p = next() % d.len();
                    let n = 1 + next() % 8;
                    for b in d.iter_mut().skip(p).take(n) {
                        *b = 0xff
                    }
                }
                _ => {
                    let p = next() % d.len();
                    d[p] = d[p].wrapping_add(1 + (next() % 3) as u8);
                }
            }
            errors += usize::from(
                try_damaged(&PathBuf::from(format!("{}#{it}", path.display())), d).is_err(),
            );
        }
        eprintln!("{}: {errors} of {iters} rejected", path.display());
    }
}
