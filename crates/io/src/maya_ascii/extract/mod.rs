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
use nimbus_scene::light::{DepthMap, Light, LightKind, MAX_DEPTH_MAP, MAX_FILTER, MAX_SHADOW_RAYS};
use nimbus_scene::ramp::{Ramp, RampEntry, RampInterp};
use nimbus_scene::shading::{Decay, Dropoff, Input};
use nimbus_scene::transform::RotateOrder;
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

mod animation;
mod fluid;
mod fluid_attrs;
mod grids;
mod lights;
mod links;
mod mesh;
mod ramp;
mod transform;
mod values;

use animation::*;
use fluid::*;
use fluid_attrs::*;
use grids::*;
use lights::*;
pub use mesh::MayaMesh;
use ramp::*;
use transform::*;
use values::*;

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
    destination_plug: String,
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
                destination_plug: c.destination.trim_start_matches(':').to_owned(),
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
    let mut meshes = Vec::new();
    for (index, node) in raw.nodes.iter().enumerate() {
        match node.kind {
            Kind::Mesh => match x.mesh(index, node) {
                Ok(m) => meshes.push(m),
                Err(e) => x.push(node, node.line, "(mesh)", Status::NotParsed, e),
            },
            Kind::Transform => transforms.push(x.transform(index, node)),
            Kind::Fluid => fluids.push(x.fluid(index, node)),
            Kind::Light(kind) => lights.push(x.light(index, node, kind)),
            Kind::Camera => cameras.push(x.camera(index, node)),
            _ => {}
        }
    }
    let render_camera = choose_render_camera(&cameras);
    let connections: Vec<Connection> = links
        .iter()
        .map(|l| Connection {
            line: l.line,
            source: node_name(&raw, l.source, &l.source_plug),
            source_attr: l.source_attr.clone(),
            destination: node_name(&raw, l.destination, &l.destination_plug),
            destination_attr: l.destination_attr.clone(),
        })
        .collect();
    let report = x.report;
    let linkers: Vec<&str> = raw
        .nodes
        .iter()
        .filter(|n| n.type_name == "lightLinker")
        .map(|n| n.name.as_str())
        .collect();
    links::link_lights(&connections, &linkers, &mut lights, &fluids, &meshes);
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
        meshes,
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
                shadow_color: Vec3::from(l.shadow_color.map(|c| (c as f32).max(0.0))),
                // ray-traced shadows win where both are on (Maya's renderers)
                depth_map: (l.depth_map_shadows && !l.ray_trace_shadows).then_some(l.depth_map),
                size: match kind {
                    LightKind::Directional => l.light_angle as f32,
                    LightKind::Ambient => 0.0,
                    _ => l.light_radius as f32,
                },
                shadow_rays: l.shadow_rays,
            },
            ray_trace_shadows: l.ray_trace_shadows,
            depth_map_shadows: l.depth_map_shadows,
            visible: l.visible && parents_visible,
            unlinked: Vec::new(),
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
            background: c.background,
        }
    }
}
