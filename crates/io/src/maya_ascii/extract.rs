//! Scene extraction: the raw node graph becomes fluids, transforms, lights and cameras, with a
//! report line for every attribute set on them.

use super::attr::{self, Index, Segment};
use super::commands::{Kind, RawNode, RawScene, SetAttr, Value, resolve, short_name, split_plug};
use super::{
    CacheRef, Channel, Connection, ContentMethods, Contents, Gradient, MayaCamera, MayaFluid,
    MayaLight, MayaScene, MayaTexture, MayaTransform, Method, Report, Status,
};
use glam::{DMat4, DVec3, UVec3, Vec3};
use nimbus_scene::camera::{Camera, FilmFit};
use nimbus_scene::fluid::FluidShading;
use nimbus_scene::grid::{Grids, Interpolation, ScalarGrid, VectorGrid};
use nimbus_scene::light::{Light, LightKind};
use nimbus_scene::ramp::{Ramp, RampEntry, RampInterp};
use nimbus_scene::shading::{Decay, Dropoff, Input};
use nimbus_scene::transform::RotateOrder;
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

const SIMULATION: &str = "simulation attribute (nimbus renders grids, it does not simulate)";
const VIEWPORT: &str = "viewport display only";
const CACHE_SETTING: &str = "cache setting (which grids Maya writes to its cache)";
const TEXTURE: &str = "texture attribute";
const CUSTOM: &str = "custom attribute (addAttr): not used";
const UNKNOWN: &str = "not used by nimbus";

/// What applying one attribute did.
enum Outcome {
    /// Read; a note (may be empty).
    Read(String),
    /// Ignored, with the reason.
    Ignored(String),
}

type Applied = Result<Outcome, String>;

fn read() -> Applied {
    Ok(Outcome::Read(String::new()))
}

fn ignored(reason: &str) -> Applied {
    Ok(Outcome::Ignored(reason.to_owned()))
}

/// A resolved connection.
struct Link {
    line: usize,
    source: Option<usize>,
    source_attr: String,
    destination: Option<usize>,
    destination_attr: String,
    source_plug: String,
}

pub(crate) fn extract(path: &Path, mut raw: RawScene, time: Option<f64>) -> MayaScene {
    let current_time = time.unwrap_or_else(|| current_time(&raw));
    let radians_per_angle_unit = raw.units.radians_per_angle_unit();
    let links: Vec<Link> = raw
        .connections
        .iter()
        .map(|c| {
            let (sn, sa) = split_plug(&c.source).unwrap_or((&c.source, ""));
            let (dn, da) = split_plug(&c.destination).unwrap_or((&c.destination, ""));
            Link {
                line: c.line,
                source: resolve(&raw, sn),
                source_attr: sa.to_owned(),
                destination: resolve(&raw, dn),
                destination_attr: da.to_owned(),
                source_plug: c.source.trim_start_matches(':').to_owned(),
            }
        })
        .collect();

    // time-driven animation curves: their value now becomes a setAttr of the driven node
    for link in &links {
        let (Some(s), Some(d)) = (link.source, link.destination) else {
            continue;
        };
        let (Some(src), Some(dst)) = (raw.nodes.get(s), raw.nodes.get(d)) else {
            continue;
        };
        if src.kind != Kind::AnimCurve || !reported_kind(dst.kind) && dst.kind != Kind::Other {
            continue;
        }
        let Some(value) = evaluate_curve(src, current_time) else {
            continue;
        };
        let origin = format!(
            "animated by {} ({}): its value at frame {current_time}, linear between keys \
             (Maya's tangents are not evaluated)",
            src.name, src.type_name
        );
        if let Some(dst) = raw.nodes.get_mut(d) {
            dst.attrs.push(SetAttr {
                line: link.line,
                attr: link.destination_attr.clone(),
                ty: None,
                values: vec![Value::Num(value)],
                radians_per_angle_unit,
                origin: Some(origin),
            });
        }
    }

    let mut incoming = vec![Vec::new(); raw.nodes.len()];
    for (k, link) in links.iter().enumerate() {
        if let Some(list) = link.destination.and_then(|d| incoming.get_mut(d)) {
            list.push(k);
        }
    }
    let mut x = Extractor {
        raw: &raw,
        links: &links,
        incoming: &incoming,
        path,
        report: Vec::new(),
        locals: Vec::new(),
        parent_notes: HashSet::new(),
    };
    x.locals = raw
        .nodes
        .iter()
        .map(|n| match n.kind {
            Kind::Transform | Kind::Other => {
                let t = build_transform(n);
                (t.local_matrix(), t.visible, t.inherits_transform)
            }
            _ => (DMat4::IDENTITY, true, true),
        })
        .collect();

    let mut transforms = Vec::new();
    let mut fluids = Vec::new();
    let mut lights = Vec::new();
    let mut cameras = Vec::new();
    for (index, node) in raw.nodes.iter().enumerate() {
        match node.kind {
            Kind::Transform => transforms.push(x.transform(index, node)),
            Kind::Fluid => fluids.push(x.fluid(index, node)),
            Kind::Light(kind) => lights.push(x.light(index, node, kind)),
            Kind::Camera => cameras.push(x.camera(index, node)),
            _ => {}
        }
    }
    let render_camera = choose_render_camera(&cameras);
    let connections = links
        .iter()
        .map(|l| Connection {
            line: l.line,
            source: node_name(&raw, l.source, &l.source_plug),
            source_attr: l.source_attr.clone(),
            destination: node_name(&raw, l.destination, ""),
            destination_attr: l.destination_attr.clone(),
        })
        .collect();
    let report = x.report;
    MayaScene {
        path: path.to_owned(),
        maya_version: raw.maya_version.clone(),
        linear_unit: raw.units.linear.clone(),
        angle_unit: raw.units.angle.clone(),
        time_unit: raw.units.time.clone(),
        current_time,
        file_info: raw.file_info.clone(),
        plugins: raw.plugins.clone(),
        fluids,
        transforms,
        lights,
        cameras,
        render_camera,
        connections,
        report,
        skipped: raw.skipped,
    }
}

fn node_name(raw: &RawScene, index: Option<usize>, plug: &str) -> String {
    match index.and_then(|i| raw.nodes.get(i)) {
        Some(n) => n.name.clone(),
        None => split_plug(plug)
            .map(|(n, _)| n)
            .unwrap_or(plug)
            .trim_start_matches(':')
            .to_owned(),
    }
}

/// Kinds whose attributes get report lines.
fn reported_kind(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Fluid | Kind::Transform | Kind::Camera | Kind::Light(_)
    )
}

/// `time1.outTime` (`o`), 1 without one.
fn current_time(raw: &RawScene) -> f64 {
    raw.nodes
        .iter()
        .filter(|n| n.kind == Kind::Time)
        .flat_map(|n| n.attrs.iter())
        .filter(|a| a.attr == "o" || a.attr == "outTime")
        .filter_map(|a| attr::scalar(a).ok())
        .next_back()
        .unwrap_or(1.0)
}

/// An animation curve's keys (time, value), sorted by time.
fn curve_keys(node: &RawNode) -> Vec<(f64, f64)> {
    let mut keys: BTreeMap<u32, (Option<f64>, Option<f64>)> = BTreeMap::new();
    for set in &node.attrs {
        let Ok(path) = attr::parse_path(&set.attr) else {
            continue;
        };
        let [first, rest @ ..] = path.as_slice() else {
            continue;
        };
        if first.name != "ktv" && first.name != "keyTimeValue" {
            continue;
        }
        let Some((lo, hi)) = first.index.range() else {
            continue;
        };
        let Ok(numbers) = attr::numbers(set) else {
            continue;
        };
        match rest {
            [] => {
                if numbers.len() as u64 != 2 * (u64::from(hi - lo) + 1) {
                    continue;
                }
                for (k, pair) in (lo..=hi).zip(numbers.chunks_exact(2)) {
                    if let [t, v] = pair {
                        keys.insert(k, (Some(*t), Some(*v)));
                    }
                }
            }
            [child] if lo == hi => {
                let Some(&n) = numbers.first() else { continue };
                let e = keys.entry(lo).or_default();
                match child.name {
                    "kt" | "keyTime" => e.0 = Some(n),
                    "kv" | "keyValue" => e.1 = Some(n),
                    _ => {}
                }
            }
            _ => {}
        }
    }
    let mut out: Vec<(f64, f64)> = keys
        .into_values()
        .filter_map(|(t, v)| Some((t?, v?)))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The curve's value at `time`: linear between keys, constant beyond the ends.
fn evaluate_curve(node: &RawNode, time: f64) -> Option<f64> {
    let keys = curve_keys(node);
    let (first, last) = (keys.first()?, keys.last()?);
    if time <= first.0 {
        return Some(first.1);
    }
    if time >= last.0 {
        return Some(last.1);
    }
    keys.windows(2).find_map(|w| match w {
        [a, b] if time >= a.0 && time <= b.0 => {
            let span = b.0 - a.0;
            let t = if span > 0.0 { (time - a.0) / span } else { 0.0 };
            Some(a.1 + (b.1 - a.1) * t)
        }
        _ => None,
    })
}

/// Default cameras: Maya's persp, top, front and side.
fn is_default_camera(shape: &str, transform: &str) -> bool {
    matches!(
        short_name(shape),
        "perspShape" | "topShape" | "frontShape" | "sideShape"
    ) || matches!(short_name(transform), "persp" | "top" | "front" | "side")
}

fn choose_render_camera(cameras: &[MayaCamera]) -> Option<usize> {
    cameras
        .iter()
        .position(|c| c.renderable && !c.default_camera)
        .or_else(|| {
            cameras.iter().position(|c| {
                short_name(&c.name) == "perspShape" || short_name(&c.transform) == "persp"
            })
        })
        .or(if cameras.is_empty() { None } else { Some(0) })
}

struct Extractor<'a> {
    raw: &'a RawScene,
    links: &'a [Link],
    /// Indices into `links` of the connections into each node.
    incoming: &'a [Vec<usize>],
    path: &'a Path,
    report: Vec<Report>,
    /// parent_from_local, visibility and inheritsTransform of every node.
    locals: Vec<(DMat4, bool, bool)>,
    /// Non-transform parents already reported.
    parent_notes: HashSet<usize>,
}

impl<'a> Extractor<'a> {
    /// The connections into node `index`.
    fn links_into(&self, index: Option<usize>) -> impl Iterator<Item = &'a Link> + 'a {
        let (links, incoming) = (self.links, self.incoming);
        index
            .and_then(|i| incoming.get(i))
            .into_iter()
            .flatten()
            .filter_map(move |&k| links.get(k))
    }

    fn push(
        &mut self,
        node: &RawNode,
        line: usize,
        attribute: &str,
        status: Status,
        reason: String,
    ) {
        self.report.push(Report {
            line,
            node: node.name.clone(),
            node_type: node.type_name.clone(),
            attribute: attribute.to_owned(),
            status,
            reason,
        });
    }

    /// Runs `apply` on every attribute of `node` (custom and valueless ones excepted) and reports
    /// each; then reports the connections driving the node.
    fn apply_all(
        &mut self,
        index: usize,
        node: &RawNode,
        mut apply: impl FnMut(&[Segment<'_>], &SetAttr, usize) -> Applied,
    ) {
        for set in &node.attrs {
            let outcome = match attr::parse_path(&set.attr) {
                Err(e) => Err(e),
                Ok(path) => {
                    let first = path.first().map(|s| s.name).unwrap_or_default();
                    if node.custom.iter().any(|c| c == first) {
                        ignored(CUSTOM)
                    } else if set.values.is_empty() {
                        ignored("no value (only flags: keyable, lock or an array size hint)")
                    } else {
                        apply(&path, set, self.report.len())
                    }
                }
            };
            let (status, mut reason) = match outcome {
                Ok(Outcome::Read(note)) => (Status::Read, note),
                Ok(Outcome::Ignored(why)) => (Status::Ignored, why),
                Err(why) => (Status::NotParsed, why),
            };
            if let Some(origin) = &set.origin {
                reason = if reason.is_empty() {
                    origin.clone()
                } else {
                    format!("{origin}; {reason}")
                };
            }
            self.push(node, set.line, &set.attr, status, reason);
        }
        let raw = self.raw;
        for link in self.links_into(Some(index)) {
            let source = link.source.and_then(|s| raw.nodes.get(s));
            let (status, reason) = match source.map(|s| s.kind) {
                // reported through the set it produced (or here when it has no keys)
                Some(Kind::AnimCurve) => {
                    if source.is_some_and(|s| evaluate_curve(s, 0.0).is_some()) {
                        continue;
                    }
                    (Status::Ignored, "animation curve without keys".to_owned())
                }
                Some(Kind::CacheFile | Kind::CacheBlend) if node.kind == Kind::Fluid => (
                    Status::Read,
                    format!("cache input from {}", link.source_plug),
                ),
                Some(Kind::Time) if node.kind == Kind::Fluid => (
                    Status::Ignored,
                    format!(
                        "driven by {}: the time of Maya's simulation",
                        link.source_plug
                    ),
                ),
                _ => {
                    let ty = source.map(|s| s.type_name.as_str()).unwrap_or("unknown");
                    (
                        Status::Ignored,
                        format!(
                            "driven by {} ({}): not evaluated; the value in the file (or \
                             Maya's default) is used",
                            link.source_plug,
                            if ty.is_empty() { "default node" } else { ty }
                        ),
                    )
                }
            };
            self.push(node, link.line, &link.destination_attr, status, reason);
        }
    }

    /// `world_from_local` of a node under `parent`, and whether it and its parents are visible.
    fn world(&mut self, shape: &RawNode, parent: Option<usize>) -> (DMat4, bool) {
        let mut m = DMat4::IDENTITY;
        let mut visible = true;
        let mut node = parent;
        let mut steps = 0;
        let raw = self.raw;
        while let Some(i) = node {
            steps += 1;
            if steps > raw.nodes.len() {
                break;
            }
            let Some(&(local, vis, inherits)) = self.locals.get(i) else {
                break;
            };
            let Some(n) = raw.nodes.get(i) else {
                break;
            };
            if n.kind != Kind::Transform && self.parent_notes.insert(i) {
                let reason = format!(
                    "a {} node parenting {}: its transform attributes are applied",
                    if n.type_name.is_empty() {
                        "default"
                    } else {
                        &n.type_name
                    },
                    shape.name
                );
                self.push(n, n.line, "(transform)", Status::Read, reason);
            }
            m = local * m;
            visible &= vis;
            if !inherits {
                break;
            }
            node = n.parent;
        }
        (m, visible)
    }

    fn parent_name(&self, node: &RawNode) -> String {
        node.parent
            .and_then(|p| self.raw.nodes.get(p))
            .map(|p| p.name.clone())
            .unwrap_or_default()
    }

    fn transform(&mut self, index: usize, node: &RawNode) -> MayaTransform {
        let mut t = MayaTransform {
            name: node.name.clone(),
            parent: node
                .parent
                .and_then(|p| self.raw.nodes.get(p))
                .map(|p| p.name.clone()),
            line: node.line,
            ..MayaTransform::default()
        };
        self.apply_all(index, node, |path, set, _| {
            transform_attr(&mut t, path, set)
        });
        t.world_from_local = self.world(node, Some(index)).0;
        t
    }

    fn fluid(&mut self, index: usize, node: &RawNode) -> MayaFluid {
        let mut b = FluidBuilder::default();
        self.apply_all(index, node, |path, set, report_index| {
            b.apply(path, set, report_index)
        });
        let (world, parents_visible) = self.world(node, node.parent);
        let cache = self.cache_of(index, node);
        let name = node.name.clone();
        let (contents, methods, notes) = b.contents(cache, &name);
        for (report_index, reason) in notes.grid_errors {
            if let Some(r) = self.report.get_mut(report_index) {
                r.status = Status::NotParsed;
                r.reason = reason;
            }
        }
        let summary = match &contents {
            Contents::Cache(c) => (Status::Read, format!("cache {}", c.xml.display())),
            Contents::Static { grids, gradients } => {
                let mut parts: Vec<String> = Vec::new();
                for (channel, present) in [
                    (Channel::Density, grids.density.is_some()),
                    (Channel::Temperature, grids.temperature.is_some()),
                    (Channel::Fuel, grids.fuel.is_some()),
                    (Channel::Velocity, grids.velocity.is_some()),
                    (Channel::Pressure, grids.pressure.is_some()),
                ] {
                    if present {
                        parts.push(format!("{} values in the file", channel.maya_name()));
                    }
                }
                for (channel, gradient) in gradients {
                    parts.push(format!("{} {gradient:?} gradient", channel.maya_name()));
                }
                parts.extend(notes.missing.iter().cloned());
                if parts.is_empty() {
                    parts.push("no grids (every contents method is off)".into());
                }
                (Status::Read, parts.join("; "))
            }
            Contents::Empty { reason } => (Status::Ignored, reason.clone()),
        };
        self.push(node, node.line, "(contents)", summary.0, summary.1);
        let texture = b.texture_on().then(|| b.texture.clone());
        let [dox, doy, doz] = b.dynamic_offset;
        MayaFluid {
            name,
            transform: self.parent_name(node),
            line: node.line,
            resolution: b.resolution,
            dimensions: b.dimensions,
            is_2d: b.is_2d,
            visible: b.visible && parents_visible,
            dynamic_offset: b.dynamic_offset,
            world_from_local: world * DMat4::from_translation(DVec3::new(dox, doy, doz)),
            shading: b.shading(),
            methods,
            contents,
            texture,
        }
    }

    /// The cacheFile feeding fluid `index`, directly or through a cacheBlend.
    fn cache_of(&self, index: usize, fluid: &RawNode) -> Option<CacheRef> {
        let kind = |i: Option<usize>| i.and_then(|i| self.raw.nodes.get(i)).map(|n| n.kind);
        let mut cache = None;
        for link in self.links_into(Some(index)) {
            match kind(link.source) {
                Some(Kind::CacheFile) => cache = link.source,
                Some(Kind::CacheBlend) => {
                    cache = self
                        .links_into(link.source)
                        .find(|l| kind(l.source) == Some(Kind::CacheFile))
                        .and_then(|l| l.source);
                }
                _ => {}
            }
            if cache.is_some() {
                break;
            }
        }
        let node = self.raw.nodes.get(cache?)?;
        let (mut cache_path, mut cache_name, mut channels) =
            (String::new(), String::new(), Vec::new());
        for set in &node.attrs {
            let Ok(path) = attr::parse_path(&set.attr) else {
                continue;
            };
            match path.first().map(|s| s.name) {
                Some("cp" | "cachePath") => cache_path = attr::string(set).unwrap_or_default(),
                Some("cn" | "cacheName") => cache_name = attr::string(set).unwrap_or_default(),
                Some("ch" | "channel") => {
                    channels.extend(set.values.iter().filter_map(|v| match v {
                        Value::Str(s) => Some(s.clone()),
                        _ => None,
                    }));
                }
                _ => {}
            }
        }
        let folder = self.path.parent().unwrap_or(Path::new(""));
        let dir = PathBuf::from(&cache_path);
        let dir = if dir.is_absolute() {
            dir
        } else {
            folder.join(dir)
        };
        let file = if cache_name.ends_with(".xml") {
            cache_name.clone()
        } else {
            format!("{cache_name}.xml")
        };
        const SUFFIXES: [&str; 10] = [
            "_density",
            "_velocity",
            "_temperature",
            "_fuel",
            "_pressure",
            "_color",
            "_coordinates",
            "_falloff",
            "_resolution",
            "_offset",
        ];
        let channel_prefix = channels
            .iter()
            .find_map(|c| SUFFIXES.iter().find_map(|s| c.strip_suffix(s)))
            .map(str::to_owned)
            .unwrap_or_else(|| fluid.name.replace(':', "_"));
        Some(CacheRef {
            node: node.name.clone(),
            xml: dir.join(file),
            channel_prefix,
            channels,
        })
    }

    fn light(&mut self, index: usize, node: &RawNode, kind: LightKind) -> MayaLight {
        let mut l = LightBuilder::default();
        self.apply_all(index, node, |path, set, _| l.apply(path, set));
        let (world, parents_visible) = self.world(node, node.parent);
        let position = world.transform_point3(DVec3::ZERO).as_vec3();
        let direction = world
            .transform_vector3(DVec3::NEG_Z)
            .as_vec3()
            .normalize_or(Vec3::NEG_Z);
        MayaLight {
            name: node.name.clone(),
            transform: self.parent_name(node),
            light: Light {
                kind,
                color: Vec3::from(l.color.map(|c| c as f32)),
                intensity: l.intensity as f32,
                position,
                direction,
                decay: l.decay,
                cone_angle: l.cone_angle as f32,
                penumbra_angle: l.penumbra_angle as f32,
                dropoff: l.dropoff as f32,
                shadows: l.ray_trace_shadows || l.depth_map_shadows,
            },
            ray_trace_shadows: l.ray_trace_shadows,
            depth_map_shadows: l.depth_map_shadows,
            visible: l.visible && parents_visible,
        }
    }

    fn camera(&mut self, index: usize, node: &RawNode) -> MayaCamera {
        let mut c = CameraBuilder::default();
        self.apply_all(index, node, |path, set, _| c.apply(path, set));
        let (world, _) = self.world(node, node.parent);
        let transform = self.parent_name(node);
        MayaCamera {
            default_camera: is_default_camera(&node.name, &transform),
            name: node.name.clone(),
            transform,
            camera: Camera {
                world_from_view: world,
                ..c.camera
            },
            renderable: c.renderable,
        }
    }
}

/// A path with one segment and no index: its name; otherwise an error for known attributes.
fn simple<'a>(path: &[Segment<'a>]) -> Result<&'a str, String> {
    match path {
        [only] if only.index == Index::None => Ok(only.name),
        _ => Err("unexpected index or child for this attribute".into()),
    }
}

fn enum_value<T>(
    set: &SetAttr,
    what: &str,
    range: &str,
    f: impl Fn(i64) -> Option<T>,
) -> Result<T, String> {
    let i = attr::integer(set)?;
    f(i).ok_or_else(|| format!("{i} is not a {what} ({range})"))
}

/// Sets `target` from a compound or child set, scaled by `scale`.
fn set_vec3_scaled(
    target: &mut [f64; 3],
    component: Option<usize>,
    set: &SetAttr,
    scale: f64,
) -> Result<(), String> {
    let mut v = *target;
    attr::set_vec3(&mut v, component, set)?;
    for (k, (t, new)) in target.iter_mut().zip(v).enumerate() {
        if component.is_none_or(|c| c == k) {
            *t = new * scale;
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Transforms.

#[derive(Clone, Copy)]
enum TVec {
    Translate,
    Rotate,
    Scale,
    Shear,
    RotatePivot,
    RotatePivotTranslate,
    ScalePivot,
    ScalePivotTranslate,
    RotateAxis,
}

/// A vec3 attribute name: the compound (component None) or a child.
fn vec3_name(
    name: &str,
    table: &[(&str, &str, [&str; 3], [&str; 3])],
) -> Option<(usize, Option<usize>)> {
    table
        .iter()
        .enumerate()
        .find_map(|(k, (long, short, longs, shorts))| {
            if name == *long || name == *short {
                return Some((k, None));
            }
            (0..3)
                .find(|&c| longs.get(c) == Some(&name) || shorts.get(c) == Some(&name))
                .map(|c| (k, Some(c)))
        })
}

const TRANSFORM_VEC3: [(&str, &str, [&str; 3], [&str; 3]); 9] = [
    (
        "translate",
        "t",
        ["translateX", "translateY", "translateZ"],
        ["tx", "ty", "tz"],
    ),
    (
        "rotate",
        "r",
        ["rotateX", "rotateY", "rotateZ"],
        ["rx", "ry", "rz"],
    ),
    (
        "scale",
        "s",
        ["scaleX", "scaleY", "scaleZ"],
        ["sx", "sy", "sz"],
    ),
    (
        "shear",
        "sh",
        ["shearXY", "shearXZ", "shearYZ"],
        ["shxy", "shxz", "shyz"],
    ),
    (
        "rotatePivot",
        "rp",
        ["rotatePivotX", "rotatePivotY", "rotatePivotZ"],
        ["rpx", "rpy", "rpz"],
    ),
    (
        "rotatePivotTranslate",
        "rpt",
        [
            "rotatePivotTranslateX",
            "rotatePivotTranslateY",
            "rotatePivotTranslateZ",
        ],
        ["rptx", "rpty", "rptz"],
    ),
    (
        "scalePivot",
        "sp",
        ["scalePivotX", "scalePivotY", "scalePivotZ"],
        ["spx", "spy", "spz"],
    ),
    (
        "scalePivotTranslate",
        "spt",
        [
            "scalePivotTranslateX",
            "scalePivotTranslateY",
            "scalePivotTranslateZ",
        ],
        ["sptx", "spty", "sptz"],
    ),
    (
        "rotateAxis",
        "ra",
        ["rotateAxisX", "rotateAxisY", "rotateAxisZ"],
        ["rax", "ray", "raz"],
    ),
];

const TVECS: [TVec; 9] = [
    TVec::Translate,
    TVec::Rotate,
    TVec::Scale,
    TVec::Shear,
    TVec::RotatePivot,
    TVec::RotatePivotTranslate,
    TVec::ScalePivot,
    TVec::ScalePivotTranslate,
    TVec::RotateAxis,
];

fn build_transform(node: &RawNode) -> MayaTransform {
    let mut t = MayaTransform::default();
    for set in node.attrs.iter().filter(|s| !s.values.is_empty()) {
        if let Ok(path) = attr::parse_path(&set.attr) {
            // errors are reported where the node itself is reported
            let _ = transform_attr(&mut t, &path, set);
        }
    }
    t
}

fn transform_attr(t: &mut MayaTransform, path: &[Segment<'_>], set: &SetAttr) -> Applied {
    let name = match simple(path) {
        Ok(name) => name,
        Err(_) => return ignored(UNKNOWN),
    };
    if let Some((k, component)) = vec3_name(name, &TRANSFORM_VEC3) {
        let degrees_per_unit = set.radians_per_angle_unit.to_degrees();
        let (target, scale) = match TVECS.get(k) {
            Some(TVec::Translate) => (&mut t.translate, 1.0),
            Some(TVec::Rotate) => (&mut t.rotate, degrees_per_unit),
            Some(TVec::Scale) => (&mut t.scale, 1.0),
            Some(TVec::Shear) => (&mut t.shear, 1.0),
            Some(TVec::RotatePivot) => (&mut t.rotate_pivot, 1.0),
            Some(TVec::RotatePivotTranslate) => (&mut t.rotate_pivot_translate, 1.0),
            Some(TVec::ScalePivot) => (&mut t.scale_pivot, 1.0),
            Some(TVec::ScalePivotTranslate) => (&mut t.scale_pivot_translate, 1.0),
            Some(TVec::RotateAxis) => (&mut t.rotate_axis, degrees_per_unit),
            None => return ignored(UNKNOWN),
        };
        set_vec3_scaled(target, component, set, scale)?;
        return read();
    }
    match name {
        "ro" | "rotateOrder" => {
            t.rotate_order = enum_value(set, "rotateOrder", "0–5", RotateOrder::from_maya)?;
            read()
        }
        "v" | "visibility" => {
            t.visible = attr::boolean(set)?;
            read()
        }
        "it" | "inheritsTransform" => {
            t.inherits_transform = attr::boolean(set)?;
            read()
        }
        "jo" | "jointOrient" => ignored("joint orient is not applied"),
        "do" | "drawOverride" | "dsp" | "displayHandle" | "hdl" | "selectHandle" => {
            ignored(VIEWPORT)
        }
        _ => ignored(UNKNOWN),
    }
}

// ---------------------------------------------------------------------------------------------
// Fluids.

#[derive(Clone, Copy, PartialEq, Eq)]
enum RampKind {
    Color,
    Incandescence,
    Opacity,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum RampChild {
    Position,
    /// The value, or one colour component.
    Value(Option<usize>),
    Interp,
}

impl RampKind {
    fn of(name: &str) -> Option<Self> {
        Some(match name {
            "cl" | "color" => RampKind::Color,
            "i" | "incandescence" => RampKind::Incandescence,
            "opa" | "opacity" => RampKind::Opacity,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        match self {
            RampKind::Color => "color",
            RampKind::Incandescence => "incandescence",
            RampKind::Opacity => "opacity",
        }
    }

    fn value_width(self) -> usize {
        if self == RampKind::Opacity { 1 } else { 3 }
    }

    fn child(self, name: &str) -> Option<RampChild> {
        use RampChild::*;
        Some(match (self, name) {
            (RampKind::Color, "clp" | "color_Position") => Position,
            (RampKind::Color, "clc" | "color_Color") => Value(None),
            (RampKind::Color, "clcr" | "color_ColorR") => Value(Some(0)),
            (RampKind::Color, "clcg" | "color_ColorG") => Value(Some(1)),
            (RampKind::Color, "clcb" | "color_ColorB") => Value(Some(2)),
            (RampKind::Color, "cli" | "color_Interp") => Interp,
            (RampKind::Incandescence, "ip" | "incandescence_Position") => Position,
            (RampKind::Incandescence, "ic" | "incandescence_Color") => Value(None),
            (RampKind::Incandescence, "icr" | "incandescence_ColorR") => Value(Some(0)),
            (RampKind::Incandescence, "icg" | "incandescence_ColorG") => Value(Some(1)),
            (RampKind::Incandescence, "icb" | "incandescence_ColorB") => Value(Some(2)),
            (RampKind::Incandescence, "ii" | "incandescence_Interp") => Interp,
            (RampKind::Opacity, "opap" | "opacity_Position") => Position,
            (RampKind::Opacity, "opafv" | "opacity_FloatValue") => Value(None),
            (RampKind::Opacity, "opai" | "opacity_Interp") => Interp,
            _ => return None,
        })
    }
}

#[derive(Clone, Copy, Default)]
struct PartialEntry {
    position: Option<f64>,
    value: [Option<f64>; 3],
    interp: Option<RampInterp>,
}

/// A ramp as the file writes it: entries by index, each child possibly missing.
#[derive(Default)]
struct RampBuilder {
    entries: BTreeMap<u32, PartialEntry>,
}

fn interp(v: f64) -> Result<RampInterp, String> {
    if v.fract() != 0.0 {
        return Err(format!("ramp interpolation {v} is not a whole number"));
    }
    RampInterp::from_maya(v as i64)
        .ok_or_else(|| format!("ramp interpolation {v} is not 0–3 (none, linear, smooth, spline)"))
}

impl RampBuilder {
    fn apply(
        &mut self,
        kind: RampKind,
        index: Index,
        rest: &[Segment<'_>],
        set: &SetAttr,
    ) -> Applied {
        let Some((lo, hi)) = index.range() else {
            return Err(format!(
                "the {} ramp needs an element index ([i] or [a:b])",
                kind.name()
            ));
        };
        let child = match rest {
            [] => None,
            [c] if c.index == Index::None => Some(kind.child(c.name).ok_or_else(|| {
                format!("`{}` is not a child of the {} ramp", c.name, kind.name())
            })?),
            _ => return Err("unexpected path form".into()),
        };
        // position, value(s), interp per element; or one child
        let width = match child {
            None => kind.value_width() + 2,
            Some(RampChild::Value(None)) => kind.value_width(),
            Some(_) => 1,
        };
        let numbers = attr::numbers(set)?;
        let count = u64::from(hi - lo) + 1;
        if numbers.len() as u64 != count * width as u64 {
            return Err(format!(
                "{} values for {count} element{} of {width}",
                numbers.len(),
                if count == 1 { "" } else { "s" }
            ));
        }
        // check every interpolation before changing anything
        for chunk in numbers.chunks_exact(width) {
            match child {
                None | Some(RampChild::Interp) => {
                    interp(chunk.last().copied().unwrap_or_default())?;
                }
                _ => {}
            }
        }
        for (k, chunk) in (lo..=hi).zip(numbers.chunks_exact(width)) {
            let e = self.entries.entry(k).or_default();
            match (child, chunk) {
                (None, [p, r, g, b, i]) => {
                    e.position = Some(*p);
                    e.value = [Some(*r), Some(*g), Some(*b)];
                    e.interp = interp(*i).ok();
                }
                (None, [p, v, i]) => {
                    e.position = Some(*p);
                    e.value[0] = Some(*v);
                    e.interp = interp(*i).ok();
                }
                (Some(RampChild::Position), [p]) => e.position = Some(*p),
                (Some(RampChild::Interp), [i]) => e.interp = interp(*i).ok(),
                (Some(RampChild::Value(None)), values) => {
                    for (slot, v) in e.value.iter_mut().zip(values) {
                        *slot = Some(*v);
                    }
                }
                (Some(RampChild::Value(Some(c))), [v]) => {
                    if let Some(slot) = e.value.get_mut(c) {
                        *slot = Some(*v);
                    }
                }
                _ => {}
            }
        }
        read()
    }

    fn is_set(&self) -> bool {
        !self.entries.is_empty()
    }

    /// The written entries (missing children: position 0, value 0, linear).
    fn entries(&self) -> impl Iterator<Item = (f32, [f32; 3], RampInterp)> + '_ {
        self.entries.values().map(|e| {
            (
                e.position.unwrap_or(0.0) as f32,
                e.value.map(|v| v.unwrap_or(0.0) as f32),
                e.interp.unwrap_or(RampInterp::Linear),
            )
        })
    }

    fn color(&self) -> Ramp<Vec3> {
        Ramp::new(
            self.entries()
                .map(|(position, value, interp)| RampEntry {
                    position,
                    value: Vec3::from(value),
                    interp,
                })
                .collect(),
        )
    }

    fn scalar(&self) -> Ramp<f32> {
        Ramp::new(
            self.entries()
                .map(|(position, [value, ..], interp)| RampEntry {
                    position,
                    value,
                    interp,
                })
                .collect(),
        )
    }
}

/// Grid values written in the file.
struct GridValues {
    channel: Channel,
    values: Vec<f64>,
    report_index: usize,
}

struct FluidBuilder {
    base: FluidShading,
    resolution: [u32; 3],
    dimensions: [f64; 3],
    is_2d: bool,
    visible: bool,
    dynamic_offset: [f64; 3],
    transparency: [f64; 3],
    directional_light: [f64; 3],
    light_color: [f64; 3],
    ambient_color: [f64; 3],
    velocity_scale: [f64; 3],
    /// densityMethod etc. (0–3) for density, temperature, fuel, velocity.
    methods: [i64; 4],
    gradients: [Gradient; 4],
    color: RampBuilder,
    incandescence: RampBuilder,
    opacity: RampBuilder,
    grids: Vec<GridValues>,
    texture: MayaTexture,
}

impl Default for FluidBuilder {
    fn default() -> Self {
        let base = FluidShading::default();
        let wide = |v: [f32; 3]| v.map(f64::from);
        Self {
            resolution: [10; 3],
            dimensions: [3.0; 3],
            is_2d: false,
            visible: true,
            dynamic_offset: [0.0; 3],
            transparency: wide(base.transparency),
            directional_light: wide(base.directional_light),
            light_color: wide(base.light_color),
            ambient_color: wide(base.ambient_color),
            velocity_scale: wide(base.velocity_scale),
            methods: [2, 0, 0, 2],
            gradients: [Gradient::Constant; 4],
            color: RampBuilder::default(),
            incandescence: RampBuilder::default(),
            opacity: RampBuilder::default(),
            grids: Vec::new(),
            texture: MayaTexture::default(),
            base,
        }
    }
}

const FLUID_VEC3: [(&str, &str, [&str; 3], [&str; 3]); 8] = [
    (
        "transparency",
        "t",
        ["transparencyR", "transparencyG", "transparencyB"],
        ["tr", "tg", "tb"],
    ),
    (
        "directionalLight",
        "dl",
        [
            "directionalLightX",
            "directionalLightY",
            "directionalLightZ",
        ],
        ["dlx", "dly", "dlz"],
    ),
    (
        "lightColor",
        "lco",
        ["lightColorR", "lightColorG", "lightColorB"],
        ["lcor", "lcog", "lcob"],
    ),
    (
        "ambientColor",
        "ambc",
        ["ambientColorR", "ambientColorG", "ambientColorB"],
        ["ambr", "ambg", "ambb"],
    ),
    (
        "velocityScale",
        "vsc",
        ["velocityScaleX", "velocityScaleY", "velocityScaleZ"],
        ["vsx", "vsy", "vsz"],
    ),
    (
        "resolution",
        "res",
        ["resolutionW", "resolutionH", "resolutionD"],
        ["rw", "rh", "rd"],
    ),
    (
        "dimensions",
        "dim",
        ["dimensionsW", "dimensionsH", "dimensionsD"],
        ["dw", "dh", "dd"],
    ),
    (
        "dynamicOffset",
        "dof",
        ["dynamicOffsetX", "dynamicOffsetY", "dynamicOffsetZ"],
        ["dofx", "dofy", "dofz"],
    ),
];

const TEXTURE_VEC3: [(&str, &str, [&str; 3], [&str; 3]); 4] = [
    (
        "textureScale",
        "txsc",
        ["textureScaleX", "textureScaleY", "textureScaleZ"],
        ["tscx", "tscy", "tscz"],
    ),
    (
        "textureOrigin",
        "tor",
        ["textureOriginX", "textureOriginY", "textureOriginZ"],
        ["torx", "tory", "torz"],
    ),
    (
        "textureRotate",
        "",
        ["textureRotateX", "textureRotateY", "textureRotateZ"],
        ["", "", ""],
    ),
    (
        "implodeCenter",
        "imc",
        ["implodeCenterX", "implodeCenterY", "implodeCenterZ"],
        ["imx", "imy", "imz"],
    ),
];

/// Why a fluidShape attribute is not used, for the ones nimbus knows.
fn fluid_ignored(name: &str) -> Option<&'static str> {
    Some(match name {
        // simulation
        "bndx"
        | "bndy"
        | "bndz"
        | "boundaryX"
        | "boundaryY"
        | "boundaryZ"
        | "vsw"
        | "velocitySwirl"
        | "buo"
        | "buoyancy"
        | "resp"
        | "reactionSpeed"
        | "fuit"
        | "fuelIgnitionTemp"
        | "mxrt"
        | "maxReactionTemp"
        | "afrt"
        | "airFuelRatio"
        | "hre"
        | "heatReleased"
        | "lre"
        | "lightReleased"
        | "dsb"
        | "densityBuoyancy"
        | "dds"
        | "densityDissipation"
        | "tst"
        | "turbulenceStrength"
        | "srs"
        | "simulationRateScale"
        | "densityDiffusion"
        | "densityPressure"
        | "densityPressureThreshold"
        | "densityNoise"
        | "densityTension"
        | "tensionForce"
        | "densityGradientForce"
        | "velocityDamp"
        | "velocityNoise"
        | "turbulenceFrequency"
        | "turbulenceSpeed"
        | "turbulenceRes"
        | "temperatureDissipation"
        | "temperatureDiffusion"
        | "temperatureTurbulence"
        | "temperatureNoise"
        | "temperaturePressure"
        | "temperaturePressureThreshold"
        | "fuelDissipation"
        | "fuelDiffusion"
        | "gravity"
        | "viscosity"
        | "friction"
        | "mass"
        | "startFrame"
        | "solver"
        | "solverQuality"
        | "gridInterpolator"
        | "highDetailSolve"
        | "substeps"
        | "forwardAdvection"
        | "conserveMass"
        | "emitInSubsteps"
        | "autoResize"
        | "fce"
        | "fieldData"
        | "eml"
        | "emissionList"
        | "inh"
        | "ifl"
        | "sti"
        | "sd" => SIMULATION,
        "cti" | "currentTime" => "simulation time (drives Maya's solver)",
        "cdns"
        | "cacheDensity"
        | "cvel"
        | "cacheVelocity"
        | "ctmp"
        | "cacheTemperature"
        | "ccol"
        | "cacheColor"
        | "crea"
        | "cacheReaction"
        | "catc"
        | "cacheTextureCoordinates"
        | "cacheFalloff"
        | "playFromCache"
        | "pfc" => CACHE_SETTING,
        "hss" | "hardwareSelfShadow" | "bod" | "boundaryDraw" | "shadedDisplay"
        | "opacityPreviewGain" | "slicesPerVoxel" | "voxelQuality" | "drawSubVolume"
        | "velocityDraw" | "densityDraw" | "drawHeads" => VIEWPORT,
        "gi" | "glowIntensity" => "glow is a post-process, not rendered",
        "spc" | "specularColor" | "csp" | "cosinePower" => "specular highlights are not rendered",
        "env" | "environment" => "the environment reflection ramp is not rendered",
        "mom" | "matteOpacityMode" | "mog" | "matteOpacity" => {
            "matte opacity (compositing) is not rendered"
        }
        "srr" | "surfaceRender" | "srt" | "surfaceThreshold" | "stl" | "surfaceTolerance"
        | "ssf" | "softSurface" | "rei" | "refractiveIndex" => {
            "the surface render mode is not rendered"
        }
        "hfld" | "heightField" => "height-field display is not rendered",
        "smpm" | "sampleMethod" | "ctl" | "contrastTolerance" => {
            "Maya's sampling controls (nimbus samples by quality)"
        }
        "vis"
        | "primaryVisibility"
        | "vir"
        | "visibleInReflections"
        | "vif"
        | "visibleInRefractions"
        | "mb"
        | "motionBlur"
        | "smo"
        | "smoothShading"
        | "volumeSamplesOverride"
        | "volumeSamples" => "render flag not applied by nimbus",
        "io" | "intermediateObject" => "intermediate object flag not used",
        "lightType" | "pointLight" | "pointLightX" | "pointLightY" | "pointLightZ"
        | "pointLightDecay" | "ambientDiffusion" => {
            "built-in light option nimbus does not model (directional built-in light only)"
        }
        _ => return None,
    })
}

fn grid_channel(name: &str) -> Option<Channel> {
    // long names are Maya's; the short ones are guesses (unsure)
    Some(match name {
        "density" | "dns" | "dens" => Channel::Density,
        "temperature" | "tmp" | "temp" => Channel::Temperature,
        "fuel" | "fue" => Channel::Fuel,
        "velocity" | "vel" => Channel::Velocity,
        "pressure" | "prs" | "pres" => Channel::Pressure,
        _ => return None,
    })
}

fn f32_of(v: f64) -> f32 {
    v as f32
}

impl FluidBuilder {
    fn apply(&mut self, path: &[Segment<'_>], set: &SetAttr, report_index: usize) -> Applied {
        let Some(first) = path.first() else {
            return Err("empty attribute".into());
        };
        if let Some(kind) = RampKind::of(first.name) {
            let ramp = match kind {
                RampKind::Color => &mut self.color,
                RampKind::Incandescence => &mut self.incandescence,
                RampKind::Opacity => &mut self.opacity,
            };
            return ramp.apply(kind, first.index, path.get(1..).unwrap_or_default(), set);
        }
        if let Some(reason) = fluid_ignored(first.name) {
            return ignored(reason);
        }
        let Ok(name) = simple(path) else {
            return ignored(UNKNOWN);
        };
        if let Some((k, component)) = vec3_name(name, &FLUID_VEC3) {
            return self.vec3(k, component, set);
        }
        if let Some((k, component)) = vec3_name(name, &TEXTURE_VEC3) {
            let target = match k {
                0 => &mut self.texture.texture_scale,
                1 => &mut self.texture.texture_origin,
                2 => &mut self.texture.texture_rotate,
                _ => &mut self.texture.implode_center,
            };
            attr::set_vec3(target, component, set)?;
            return Ok(Outcome::Read(TEXTURE.into()));
        }
        if let Some(channel) = grid_channel(name) {
            let values = attr::numbers(set)?;
            self.grids.retain(|g| g.channel != channel);
            self.grids.push(GridValues {
                channel,
                values,
                report_index,
            });
            return Ok(Outcome::Read(
                "grid values (checked against the resolution)".into(),
            ));
        }
        if let Some(result) = self.texture_attr(name, set) {
            result?;
            if matches!(name, "tty" | "textureType")
                && nimbus_scene::texture::TextureType::from_maya(self.texture.texture_type)
                    .is_none()
            {
                return ignored(&format!(
                    "textureType {} (Mandelbrot or newer) is not one nimbus renders: the fluid renders untextured",
                    self.texture.texture_type
                ));
            }
            return Ok(Outcome::Read(TEXTURE.into()));
        }
        let s = &mut self.base;
        let scalar = |set: &SetAttr| attr::scalar(set).map(f32_of);
        match name {
            "dsc" | "densityScale" => s.density_scale = scalar(set)?,
            "tmsc" | "temperatureScale" => s.temperature_scale = scalar(set)?,
            "fesc" | "fuelScale" => s.fuel_scale = scalar(set)?,
            "pressureScale" => s.pressure_scale = scalar(set)?,
            "cib" | "colorInputBias" => s.color_input_bias = scalar(set)?,
            "iib" | "incandescenceInputBias" => s.incandescence_input_bias = scalar(set)?,
            "oib" | "opacityInputBias" => s.opacity_input_bias = scalar(set)?,
            "edr" | "edgeDropoff" => s.edge_dropoff = scalar(set)?,
            "qua" | "quality" => s.quality = scalar(set)?,
            "shp" | "shadowOpacity" => s.shadow_opacity = scalar(set)?,
            "shadowDiffusion" => s.shadow_diffusion = scalar(set)?,
            "lbrt" | "lightBrightness" => s.light_brightness = scalar(set)?,
            "abrt" | "ambientBrightness" => s.ambient_brightness = scalar(set)?,
            "ss" | "selfShadowing" => s.self_shadowing = attr::boolean(set)?,
            "rl" | "realLights" => s.real_lights = attr::boolean(set)?,
            "csh" | "castsShadows" => s.casts_shadows = attr::boolean(set)?,
            "rcsh" | "receiveShadows" => s.receive_shadows = attr::boolean(set)?,
            "is2" | "is2d" => self.is_2d = attr::boolean(set)?,
            "v" | "visibility" => self.visible = attr::boolean(set)?,
            "coi" | "colorInput" => {
                s.color_input = enum_value(set, "colorInput", "0–10", Input::from_maya)?;
            }
            "ili" | "incandescenceInput" => {
                s.incandescence_input =
                    enum_value(set, "incandescenceInput", "0–10", Input::from_maya)?;
            }
            "opi" | "opacityInput" => {
                s.opacity_input = enum_value(set, "opacityInput", "0–10", Input::from_maya)?;
            }
            "dos" | "dropoffShape" => {
                s.dropoff_shape = enum_value(set, "dropoffShape", "0–11", Dropoff::from_maya)?;
            }
            "rin" | "renderInterpolator" => {
                let i = attr::integer(set)?;
                if i < 0 {
                    return Err(format!(
                        "{i} is not a renderInterpolator (0 linear, ≥ 1 smooth)"
                    ));
                }
                s.render_interpolator = if i == 0 {
                    Interpolation::Linear
                } else {
                    Interpolation::Smooth
                };
                if i > 0 {
                    return Ok(Outcome::Read(format!(
                        "{i} read as smooth (presets store 3 for smooth; every value ≥ 1 is \
                         read as smooth) [unsure of Maya's index table]"
                    )));
                }
            }
            "dmt" | "densityMethod" => self.method(0, set)?,
            "tmet" | "temperatureMethod" => self.method(1, set)?,
            "fmet" | "fuelMethod" => self.method(2, set)?,
            "vmt" | "velocityMethod" => self.method(3, set)?,
            "dgr" | "densityGradient" => self.gradient(0, set)?,
            "tgr" | "temperatureGradient" => self.gradient(1, set)?,
            "fgr" | "fuelGradient" => self.gradient(2, set)?,
            "vgr" | "velocityGradient" => {
                self.gradient(3, set)?;
                return ignored("velocity gradients are not built (speed input sees zero)");
            }
            "cmt" | "colorMethod" => {
                return match attr::integer(set)? {
                    0 => read(),
                    1 | 2 => ignored("colour grids are not supported: the color ramp is used"),
                    i => Err(format!("{i} is not a colorMethod (0–2)")),
                };
            }
            "fmt" | "falloffMethod" => {
                return ignored("the falloff grid is not read (use_falloff_grid sees 1)");
            }
            _ => return ignored(UNKNOWN),
        }
        read()
    }

    fn vec3(&mut self, k: usize, component: Option<usize>, set: &SetAttr) -> Applied {
        match k {
            5 => {
                let mut v = self.resolution.map(f64::from);
                attr::set_vec3(&mut v, component, set)?;
                if v.iter()
                    .any(|r| r.fract() != 0.0 || *r < 1.0 || *r > f64::from(u32::MAX))
                {
                    return Err(format!("resolution {v:?} must be whole numbers ≥ 1"));
                }
                self.resolution = v.map(|r| r as u32);
            }
            6 => {
                let mut v = self.dimensions;
                attr::set_vec3(&mut v, component, set)?;
                if v.iter().any(|d| *d <= 0.0) {
                    return Err(format!("dimensions {v:?} must be > 0"));
                }
                self.dimensions = v;
            }
            _ => {
                let target = match k {
                    0 => &mut self.transparency,
                    1 => &mut self.directional_light,
                    2 => &mut self.light_color,
                    3 => &mut self.ambient_color,
                    4 => &mut self.velocity_scale,
                    _ => &mut self.dynamic_offset,
                };
                attr::set_vec3(target, component, set)?;
            }
        }
        read()
    }

    fn method(&mut self, channel: usize, set: &SetAttr) -> Result<(), String> {
        let i = attr::integer(set)?;
        if !(0..=3).contains(&i) {
            return Err(format!(
                "{i} is not a contents method (0 off, 1 static, 2 dynamic, 3 gradient)"
            ));
        }
        if let Some(m) = self.methods.get_mut(channel) {
            *m = i;
        }
        Ok(())
    }

    fn gradient(&mut self, channel: usize, set: &SetAttr) -> Result<(), String> {
        let g = enum_value(set, "contents gradient", "0–7", Gradient::from_maya)?;
        if let Some(slot) = self.gradients.get_mut(channel) {
            *slot = g;
        }
        Ok(())
    }

    fn texture_attr(&mut self, name: &str, set: &SetAttr) -> Option<Result<(), String>> {
        let t = &mut self.texture;
        let f = |target: &mut f64| attr::scalar(set).map(|v| *target = v);
        let b = |target: &mut bool| attr::boolean(set).map(|v| *target = v);
        let i = |target: &mut i64| attr::integer(set).map(|v| *target = v);
        Some(match name {
            "tty" | "textureType" => i(&mut t.texture_type),
            "ctx" | "colorTexture" => b(&mut t.color_texture),
            "ctxg" | "colorTexGain" => f(&mut t.color_tex_gain),
            "itx" | "incandTexture" => b(&mut t.incand_texture),
            "itxg" | "incandTexGain" => f(&mut t.incand_tex_gain),
            "otx" | "opacityTexture" => b(&mut t.opacity_texture),
            "otxg" | "opacityTexGain" => f(&mut t.opacity_tex_gain),
            "ivt" | "invertTexture" => b(&mut t.invert_texture),
            "a" | "amplitude" => f(&mut t.amplitude),
            "ra" | "ratio" => f(&mut t.ratio),
            "th" | "threshold" => f(&mut t.threshold),
            "fq" | "frequency" => f(&mut t.frequency),
            "fr" | "frequencyRatio" => f(&mut t.frequency_ratio),
            "dm" | "depthMax" => i(&mut t.depth_max),
            "in" | "inflection" => b(&mut t.inflection),
            "tti" | "textureTime" => f(&mut t.texture_time),
            "zfc" | "zoomFactor" => f(&mut t.zoom_factor),
            "imp" | "implode" => f(&mut t.implode),
            "bd" | "billowDensity" => f(&mut t.billow_density),
            "sp" | "spottyness" => f(&mut t.spottyness),
            "sr" | "sizeRand" => f(&mut t.size_rand),
            "rnd" | "randomness" => f(&mut t.randomness),
            "falo" | "falloff" => i(&mut t.falloff),
            "nw" | "numWaves" => i(&mut t.num_waves),
            "cmet" | "coordinateMethod" => i(&mut t.coordinate_method),
            "csd" | "coordinateSpeed" => f(&mut t.coordinate_speed),
            _ => return None,
        })
    }

    fn texture_on(&self) -> bool {
        let t = &self.texture;
        t.color_texture || t.incand_texture || t.opacity_texture
    }

    fn shading(&self) -> FluidShading {
        let narrow = |v: [f64; 3]| v.map(f32_of);
        let mut s = self.base.clone();
        s.transparency = narrow(self.transparency);
        s.directional_light = narrow(self.directional_light);
        s.light_color = narrow(self.light_color);
        s.ambient_color = narrow(self.ambient_color);
        s.velocity_scale = narrow(self.velocity_scale);
        if self.color.is_set() {
            s.color = self.color.color();
        }
        if self.incandescence.is_set() {
            s.incandescence = self.incandescence.color();
        }
        if self.opacity.is_set() {
            s.opacity = self.opacity.scalar();
        }
        if self.texture_on() {
            s.texture = self.texture.texture().unwrap_or_default();
            if self.texture.texture().is_none() {
                s.texture.color_texture = false;
                s.texture.incand_texture = false;
                s.texture.opacity_texture = false;
            }
        }
        s
    }

    /// The contents, the methods, and notes for the report.
    fn contents(
        &self,
        cache: Option<CacheRef>,
        name: &str,
    ) -> (Contents, ContentMethods, ContentNotes) {
        let method = |k: usize| {
            let gradient = self.gradients.get(k).copied().unwrap_or(Gradient::Constant);
            Method::from_maya(self.methods.get(k).copied().unwrap_or(0), gradient)
                .unwrap_or(Method::Off)
        };
        let methods = ContentMethods {
            density: method(0),
            temperature: method(1),
            fuel: method(2),
            velocity: method(3),
        };
        let mut notes = ContentNotes::default();
        let [nx, ny, nz] = self.resolution;
        let resolution = UVec3::new(nx, ny, nz);
        let voxels = u64::from(nx)
            .saturating_mul(u64::from(ny))
            .saturating_mul(u64::from(nz));
        // the file's grid values, checked
        let mut grids = Grids::default();
        for g in &self.grids {
            match grid_from_values(g, resolution, voxels) {
                Ok(GridOut::Scalar(grid)) => {
                    let slot = match g.channel {
                        Channel::Density => &mut grids.density,
                        Channel::Temperature => &mut grids.temperature,
                        Channel::Fuel => &mut grids.fuel,
                        Channel::Pressure => &mut grids.pressure,
                        Channel::Velocity => continue,
                    };
                    *slot = Some(grid);
                }
                Ok(GridOut::Vector(grid)) => grids.velocity = Some(grid),
                Err(e) => notes.grid_errors.push((g.report_index, e)),
            }
        }
        if let Some(cache) = cache {
            return (Contents::Cache(cache), methods, notes);
        }
        let mut gradients = Vec::new();
        let mut missing = Vec::new();
        for (channel, m) in [
            (Channel::Density, methods.density),
            (Channel::Temperature, methods.temperature),
            (Channel::Fuel, methods.fuel),
            (Channel::Velocity, methods.velocity),
        ] {
            let present = match channel {
                Channel::Density => grids.density.is_some(),
                Channel::Temperature => grids.temperature.is_some(),
                Channel::Fuel => grids.fuel.is_some(),
                _ => grids.velocity.is_some(),
            };
            match m {
                Method::Off => {
                    if present {
                        notes.missing.push(format!(
                            "{} values present but its method is off: dropped",
                            channel.maya_name()
                        ));
                        match channel {
                            Channel::Density => grids.density = None,
                            Channel::Temperature => grids.temperature = None,
                            Channel::Fuel => grids.fuel = None,
                            _ => grids.velocity = None,
                        }
                    }
                }
                Method::StaticGrid | Method::DynamicGrid if !present => missing.push((channel, m)),
                Method::StaticGrid | Method::DynamicGrid => {}
                Method::Gradient(g) => {
                    if channel == Channel::Velocity {
                        notes.missing.push("velocity gradient not built".into());
                    } else if voxels > super::MAX_GRID_VOXELS {
                        notes.missing.push(format!(
                            "{} gradient not built: {voxels} voxels is over the limit of {}",
                            channel.maya_name(),
                            super::MAX_GRID_VOXELS
                        ));
                    } else {
                        gradients.push((channel, g));
                    }
                }
            }
        }
        let describe = |list: &[(Channel, Method)]| {
            list.iter()
                .map(|(c, m)| {
                    format!(
                        "{} ({})",
                        c.maya_name(),
                        if *m == Method::StaticGrid {
                            "static grid"
                        } else {
                            "dynamic grid"
                        }
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        let has_values = grids.density.is_some()
            || grids.temperature.is_some()
            || grids.fuel.is_some()
            || grids.velocity.is_some()
            || grids.pressure.is_some();
        let shaded_missing: Vec<(Channel, Method)> = missing
            .iter()
            .copied()
            .filter(|(c, _)| *c != Channel::Velocity)
            .collect();
        if !has_values && gradients.is_empty() && !shaded_missing.is_empty() {
            let reason = format!(
                "no grids to render: {} {} neither a cache nor values in the file (Maya \
                 simulates {name}; cache it to render it)",
                describe(&missing),
                if missing.len() == 1 { "has" } else { "have" }
            );
            return (Contents::Empty { reason }, methods, notes);
        }
        for (c, m) in &missing {
            notes.missing.push(format!(
                "{} has no values ({}): zero",
                c.maya_name(),
                if *m == Method::StaticGrid {
                    "static grid"
                } else {
                    "dynamic grid, no cache"
                }
            ));
        }
        (Contents::Static { grids, gradients }, methods, notes)
    }
}

#[derive(Default)]
struct ContentNotes {
    /// Report lines of grid values to mark not parsed, with why.
    grid_errors: Vec<(usize, String)>,
    /// Channels without values, for the contents line.
    missing: Vec<String>,
}

enum GridOut {
    Scalar(ScalarGrid),
    Vector(VectorGrid),
}

fn grid_from_values(g: &GridValues, resolution: UVec3, voxels: u64) -> Result<GridOut, String> {
    let n = g.values.len() as u64;
    if g.channel != Channel::Velocity {
        if n != voxels {
            return Err(format!(
                "{} values, but resolution {:?} needs {voxels}",
                n,
                resolution.to_array()
            ));
        }
        let data = g.values.iter().map(|v| *v as f32).collect();
        return ScalarGrid::new(resolution, data)
            .map(GridOut::Scalar)
            .map_err(|e| e.to_string());
    }
    // velocity: three per voxel centre, or Maya's face-centred layout (all X faces, then Y, then
    // Z, each x fastest) averaged to the centres (layout unsure)
    let [nx, ny, nz] = resolution.to_array().map(u64::from);
    let mul = |a: u64, b: u64, c: u64| a.saturating_mul(b).saturating_mul(c);
    let faces = [
        mul(nx + 1, ny, nz),
        mul(nx, ny + 1, nz),
        mul(nx, ny, nz + 1),
    ];
    let face_total = faces.iter().fold(0u64, |a, f| a.saturating_add(*f));
    if n == voxels.saturating_mul(3) {
        let data = g
            .values
            .chunks_exact(3)
            .map(|c| match c {
                [x, y, z] => [*x as f32, *y as f32, *z as f32],
                _ => [0.0; 3],
            })
            .collect();
        return VectorGrid::new(resolution, data)
            .map(GridOut::Vector)
            .map_err(|e| e.to_string());
    }
    if n == face_total {
        let [fx, fy, _] = faces.map(|f| usize::try_from(f).unwrap_or(usize::MAX));
        let (x_faces, rest) = g.values.split_at_checked(fx).unwrap_or_default();
        let (y_faces, z_faces) = rest.split_at_checked(fy).unwrap_or_default();
        let at = |data: &[f64], i: u64, j: u64, k: u64, sx: u64, sy: u64| -> f64 {
            data.get((i + sx * (j + sy * k)) as usize)
                .copied()
                .unwrap_or(0.0)
        };
        let grid = VectorGrid::from_fn(resolution, |i, j, k| {
            let (i, j, k) = (u64::from(i), u64::from(j), u64::from(k));
            let x = 0.5 * (at(x_faces, i, j, k, nx + 1, ny) + at(x_faces, i + 1, j, k, nx + 1, ny));
            let y = 0.5 * (at(y_faces, i, j, k, nx, ny + 1) + at(y_faces, i, j + 1, k, nx, ny + 1));
            let z = 0.5 * (at(z_faces, i, j, k, nx, ny) + at(z_faces, i, j, k + 1, nx, ny));
            [x as f32, y as f32, z as f32]
        })
        .map_err(|e| e.to_string())?;
        return Ok(GridOut::Vector(grid));
    }
    Err(format!(
        "{n} velocity values, but resolution {:?} needs {} (3 per voxel) or {} (face-centred)",
        resolution.to_array(),
        voxels.saturating_mul(3),
        face_total
    ))
}

// ---------------------------------------------------------------------------------------------
// Lights.

struct LightBuilder {
    color: [f64; 3],
    intensity: f64,
    decay: Decay,
    cone_angle: f64,
    penumbra_angle: f64,
    dropoff: f64,
    ray_trace_shadows: bool,
    depth_map_shadows: bool,
    visible: bool,
}

impl Default for LightBuilder {
    fn default() -> Self {
        let l = Light::default();
        Self {
            color: l.color.as_dvec3().to_array(),
            intensity: f64::from(l.intensity),
            decay: Decay::None,
            cone_angle: f64::from(l.cone_angle),
            penumbra_angle: 0.0,
            dropoff: 0.0,
            ray_trace_shadows: false,
            depth_map_shadows: false,
            visible: true,
        }
    }
}

const LIGHT_COLOR: [(&str, &str, [&str; 3], [&str; 3]); 1] = [(
    "color",
    "cl",
    ["colorR", "colorG", "colorB"],
    ["cr", "cg", "cb"],
)];

impl LightBuilder {
    fn apply(&mut self, path: &[Segment<'_>], set: &SetAttr) -> Applied {
        let Ok(name) = simple(path) else {
            return ignored(UNKNOWN);
        };
        if let Some((_, component)) = vec3_name(name, &LIGHT_COLOR) {
            attr::set_vec3(&mut self.color, component, set)?;
            return read();
        }
        match name {
            "in" | "intensity" => self.intensity = attr::scalar(set)?,
            "de" | "decayRate" => {
                self.decay = enum_value(set, "decayRate", "0–3", |i| match i {
                    0 => Some(Decay::None),
                    1 => Some(Decay::Linear),
                    2 => Some(Decay::Quadratic),
                    3 => Some(Decay::Cubic),
                    _ => None,
                })?;
            }
            "ca" | "coneAngle" => self.cone_angle = attr::scalar(set)? * set.radians_per_angle_unit,
            "pa" | "penumbraAngle" => {
                self.penumbra_angle = attr::scalar(set)? * set.radians_per_angle_unit;
            }
            "dro" | "dropoff" => self.dropoff = attr::scalar(set)?,
            "urs" | "useRayTraceShadows" => self.ray_trace_shadows = attr::boolean(set)?,
            "dms" | "useDepthMapShadows" => self.depth_map_shadows = attr::boolean(set)?,
            "v" | "visibility" => self.visible = attr::boolean(set)?,
            "ed" | "emitDiffuse" | "sn" | "emitSpecular" => {
                return ignored("nimbus lights always light the fluid");
            }
            "sc" | "shadowColor" => return ignored("shadow colour is not used"),
            _ => return ignored(UNKNOWN),
        }
        read()
    }
}

// ---------------------------------------------------------------------------------------------
// Cameras.

struct CameraBuilder {
    camera: Camera,
    renderable: bool,
}

impl Default for CameraBuilder {
    fn default() -> Self {
        Self {
            camera: Camera::default(),
            renderable: true,
        }
    }
}

impl CameraBuilder {
    fn apply(&mut self, path: &[Segment<'_>], set: &SetAttr) -> Applied {
        let Ok(name) = simple(path) else {
            return ignored(UNKNOWN);
        };
        let c = &mut self.camera;
        let positive = |set: &SetAttr, what: &str| {
            attr::scalar(set).and_then(|v| {
                if v > 0.0 {
                    Ok(v)
                } else {
                    Err(format!("{what} {v} must be > 0"))
                }
            })
        };
        match name {
            "fl" | "focalLength" => c.focal_length = positive(set, "focalLength")?,
            "hfa" | "horizontalFilmAperture" => {
                c.horizontal_film_aperture = positive(set, "horizontalFilmAperture")?;
            }
            "vfa" | "verticalFilmAperture" => {
                c.vertical_film_aperture = positive(set, "verticalFilmAperture")?;
            }
            "cap" | "cameraAperture" => {
                let v = attr::exactly(set, 2)?;
                if let [h, w] = v[..] {
                    if h <= 0.0 || w <= 0.0 {
                        return Err(format!("cameraAperture {h} {w} must be > 0"));
                    }
                    (c.horizontal_film_aperture, c.vertical_film_aperture) = (h, w);
                }
            }
            "ff" | "filmFit" => c.film_fit = enum_value(set, "filmFit", "0–3", FilmFit::from_maya)?,
            "hfo" | "horizontalFilmOffset" => c.horizontal_film_offset = attr::scalar(set)?,
            "vfo" | "verticalFilmOffset" => c.vertical_film_offset = attr::scalar(set)?,
            "fio" | "filmOffset" => {
                let v = attr::exactly(set, 2)?;
                if let [h, w] = v[..] {
                    (c.horizontal_film_offset, c.vertical_film_offset) = (h, w);
                }
            }
            "ncp" | "nearClipPlane" => c.near_clip = positive(set, "nearClipPlane")?,
            "fcp" | "farClipPlane" => c.far_clip = positive(set, "farClipPlane")?,
            "o" | "orthographic" => c.orthographic = attr::boolean(set)?,
            "ow" | "orthographicWidth" => {
                c.orthographic_width = positive(set, "orthographicWidth")?;
            }
            "rnd" | "renderable" => self.renderable = attr::boolean(set)?,
            "ovr" | "overscan" | "coi" | "centerOfInterest" | "dr" | "displayResolution"
            | "dfg" | "displayFilmGate" | "hc" | "homeCommand" => return ignored(VIEWPORT),
            "imn" | "imageName" | "den" | "depthName" | "man" | "maskName" => {
                return ignored("render output names are not used");
            }
            "col" | "backgroundColor" => {
                return ignored("background colour is not read (the render settings decide)");
            }
            "lsr" | "lensSqueezeRatio" | "cs" | "cameraScale" | "ffo" | "filmFitOffset"
            | "ptsc" | "postScale" | "pre" | "preScale" | "ct" | "filmTranslate" => {
                return ignored("film-back option nimbus does not apply");
            }
            "v" | "visibility" => return ignored("camera visibility does not stop it rendering"),
            _ => return ignored(UNKNOWN),
        }
        read()
    }
}
