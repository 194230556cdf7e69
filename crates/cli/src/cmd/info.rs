//! `nimbus info`: what a file holds.

use anyhow::{Result, bail};
use nimbus_io::vdb;
use std::path::PathBuf;

/// Arguments of `nimbus info`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// An OpenVDB file (.vdb), a Maya nCache description (.xml), a Maya ASCII scene (.ma), a
    /// scene file (.toml) or a mesh file (.gltf, .glb, .obj).
    #[arg(required_unless_present = "gpu")]
    input: Option<PathBuf>,
    /// Print the GPU adapter nimbus renders on: name, backend, type, driver, limits, features.
    #[arg(long)]
    gpu: bool,
}

/// The file being described.
struct File {
    input: PathBuf,
}

/// Appends a line to a `String`.
macro_rules! say {
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($arg)*);
    }};
}

/// The adapter, its limits and features.
fn gpu_info() -> Result<String> {
    let gpu = nimbus_gpu::Gpu::new()?;
    let mut out = String::new();
    let i = &gpu.info;
    say!(out, "adapter     {}", i.name);
    say!(out, "backend     {:?}", i.backend);
    say!(out, "type        {:?}", i.device_type);
    say!(out, "driver      {} ({})", i.driver, i.driver_info);
    say!(out, "vendor/device 0x{:04x}/0x{:04x}", i.vendor, i.device);
    let l = &gpu.limits;
    say!(out, "limits");
    say!(
        out,
        "  max_texture_dimension_3d          {}",
        l.max_texture_dimension_3d
    );
    say!(
        out,
        "  max_texture_dimension_2d          {}",
        l.max_texture_dimension_2d
    );
    say!(
        out,
        "  max_buffer_size                   {}",
        l.max_buffer_size
    );
    say!(
        out,
        "  max_storage_buffer_binding_size   {}",
        l.max_storage_buffer_binding_size
    );
    say!(
        out,
        "  max_compute_workgroup_size        {}x{}x{}",
        l.max_compute_workgroup_size_x,
        l.max_compute_workgroup_size_y,
        l.max_compute_workgroup_size_z
    );
    say!(
        out,
        "  max_compute_invocations_per_workgroup {}",
        l.max_compute_invocations_per_workgroup
    );
    say!(
        out,
        "  max_compute_workgroups_per_dimension {}",
        l.max_compute_workgroups_per_dimension
    );
    say!(out, "features    {:?}", gpu.features);
    Ok(out)
}

/// Runs `nimbus info`.
pub fn run(args: Args) -> Result<()> {
    let mut text = if args.gpu { gpu_info()? } else { String::new() };
    if let Some(input) = &args.input {
        let file = File {
            input: input.clone(),
        };
        text += &match nimbus_io::scene::extension(input).as_deref() {
            Some("vdb") => vdb_info(&file),
            // .nvdb and .mb: `scene::open` names the format and what to convert it to
            Some("toml" | "gltf" | "glb" | "obj" | "nvdb" | "mb") => scene_info(&file),
            Some("xml") => ncache_info(&file),
            Some("ma") => maya_info(&file),
            _ => bail!(
                "{}: unknown file kind (nimbus info reads .vdb, .xml (Maya nCache), .ma, .toml, .gltf, .glb and .obj)",
                input.display()
            ),
        }?;
    }
    // a closed pipe (`nimbus info x | head`) is not an error
    use std::io::Write as _;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

fn vdb_info(args: &File) -> Result<String> {
    let mut out = String::new();
    let file = vdb::open(&args.input)?;
    let infos = file.info()?;
    let (major, minor) = file.library_version;
    say!(
        out,
        "{}: OpenVDB file version {}, library {major}.{minor}, {} grid(s)",
        args.input.display(),
        file.file_version,
        infos.len()
    );
    for (g, descriptor) in infos.iter().zip(&file.grids) {
        say!(out, "grid `{}`", g.name);
        say!(
            out,
            "  type        {} ({})",
            descriptor.type_name,
            g.value_type.kind()
        );
        say!(out, "  class       {}", class_name(g.class));
        match g.active_voxels {
            Some(n) => say!(out, "  voxels      {n} active"),
            None => say!(out, "  voxels      not read ({} grid)", g.value_type.kind()),
        }
        match g.active_bounds {
            Some((lo, hi)) => {
                let size = hi - lo + 1;
                say!(
                    out,
                    "  bounds      [{}, {}, {}] .. [{}, {}, {}] ({}x{}x{} voxels)",
                    lo.x,
                    lo.y,
                    lo.z,
                    hi.x,
                    hi.y,
                    hi.z,
                    size.x,
                    size.y,
                    size.z
                );
            }
            None => say!(out, "  bounds      empty"),
        }
        match g.voxel_size {
            Some(v) => say!(
                out,
                "  voxel size  {:.6} {:.6} {:.6} ({})",
                v.x,
                v.y,
                v.z,
                g.map_type
            ),
            None => say!(out, "  voxel size  unknown ({})", g.map_type),
        }
        match g.value_range {
            Some((lo, hi)) if g.value_type.is_vector() => {
                say!(out, "  values      |v| {lo:.6} .. {hi:.6}")
            }
            Some((lo, hi)) => say!(out, "  values      {lo:.6} .. {hi:.6}"),
            None => say!(out, "  values      none"),
        }
        match vdb::Role::for_grid_name(&g.name) {
            Some(role) => say!(out, "  nimbus      read as {}", role.name()),
            None => say!(out, "  nimbus      not read unless a scene names it"),
        }
    }
    Ok(out)
}

fn class_name(class: vdb::GridClass) -> &'static str {
    match class {
        vdb::GridClass::FogVolume => "fog volume",
        vdb::GridClass::LevelSet => "level set (not rendered: nimbus renders fog volumes)",
        vdb::GridClass::Staggered => "staggered",
        vdb::GridClass::Unknown => "unknown",
    }
}

fn scene_info(args: &File) -> Result<String> {
    let mut out = String::new();
    let input = nimbus_io::scene::open(&args.input)?;
    let scene = input.resolve(
        1,
        &Default::default(),
        &nimbus_io::scene::FileLoader::default(),
    )?;
    say!(
        out,
        "{}: {} container(s), {} mesh(es), {} light(s), {}x{} at {} spp",
        args.input.display(),
        scene.containers.len(),
        scene.meshes.len(),
        scene.lights.len(),
        scene.render.width,
        scene.render.height,
        scene.render.spp
    );
    for c in &scene.containers {
        let r = c.resolution;
        let d = c.dimensions;
        say!(
            out,
            "container `{}`: {}x{}x{} voxels, dimensions {:.4} {:.4} {:.4}, step {:.5}",
            c.name,
            r.x,
            r.y,
            r.z,
            d.x,
            d.y,
            d.z,
            c.step_local()
        );
    }
    for m in &scene.meshes {
        say!(out, "mesh `{}`: {}", m.name, describe_mesh(m));
    }
    for warning in &scene.warnings {
        say!(out, "warning: {warning}");
    }
    for (j, l) in scene.lights.iter().enumerate() {
        // light linking: what the light does not light
        let unlit: Vec<String> = scene
            .containers
            .iter()
            .filter(|c| c.unlit_by.contains(&j))
            .map(|c| format!("`{}`", c.name))
            .chain(
                scene
                    .meshes
                    .iter()
                    .filter(|m| m.unlit_by.contains(&j))
                    .map(|m| format!("`{}`", m.name)),
            )
            .collect();
        let links = if unlit.is_empty() {
            String::new()
        } else {
            format!(", does not light {}", unlit.join(", "))
        };
        say!(
            out,
            "light {} {:?}: intensity {}, colour {:?}{}{links}",
            j + 1,
            l.kind,
            l.intensity,
            l.color.to_array(),
            describe_shadows(l)
        );
    }
    let eye = scene.camera.position();
    say!(
        out,
        "camera at ({:.4}, {:.4}, {:.4}), focal length {} mm",
        eye.x,
        eye.y,
        eye.z,
        scene.camera.focal_length
    );
    Ok(out)
}

fn ncache_info(args: &File) -> Result<String> {
    let mut out = String::new();
    use nimbus_io::ncache;
    let d = ncache::read_description(&args.input)?;
    let frames = d.frames();
    let kind = match d.kind {
        ncache::CacheKind::OneFile => "one file",
        ncache::CacheKind::OneFilePerFrame => "one file per frame",
    };
    say!(
        out,
        "{}: Maya nCache, {kind}, .{}, {} ticks per frame ({:.3} fps), ticks {}..{}",
        args.input.display(),
        d.format.extension(),
        d.ticks_per_frame,
        6000.0 / f64::from(d.ticks_per_frame.max(1)),
        d.start_tick,
        d.end_tick
    );
    match (frames.first(), frames.last()) {
        (Some(first), Some(last)) => {
            say!(
                out,
                "frames      {} with data, {first} .. {last}",
                frames.len()
            )
        }
        _ => say!(out, "frames      none with data"),
    }
    for c in &d.channels {
        say!(
            out,
            "channel     {} ({}, {}, {:?} every {} ticks, {}..{})",
            c.name,
            c.kind.name(),
            c.interpretation,
            c.sampling,
            c.sampling_rate,
            c.start_tick,
            c.end_tick
        );
    }
    for shape in d.fluid_shapes() {
        match frames.first().map(|&f| d.read_fluid(&shape, f)) {
            Some(Ok(fluid)) => {
                let r = fluid.resolution;
                let grids = &fluid.grids;
                let present: Vec<&str> = [
                    ("density", grids.density.is_some()),
                    ("temperature", grids.temperature.is_some()),
                    ("fuel", grids.fuel.is_some()),
                    ("pressure", grids.pressure.is_some()),
                    ("velocity", grids.velocity.is_some()),
                    ("color", fluid.color.is_some()),
                ]
                .into_iter()
                .filter_map(|(name, on)| on.then_some(name))
                .collect();
                say!(
                    out,
                    "fluid       {shape}: {}x{}x{} voxels; {}",
                    r.x,
                    r.y,
                    r.z,
                    present.join(", ")
                );
            }
            Some(Err(e)) => say!(out, "fluid       {shape}: {e}"),
            None => say!(out, "fluid       {shape}"),
        }
    }
    Ok(out)
}

/// A mesh's triangles, vertices and material, for `nimbus info`.
fn describe_mesh(m: &nimbus_scene::mesh::Mesh) -> String {
    let material = &m.material;
    let mut extras = String::new();
    if let Some(map) = &material.color_map {
        let t = &map.texture;
        extras += &format!(", colour map {} ({}×{})", t.name, t.width, t.height);
    }
    if !m.uvs.is_empty() {
        extras += ", texture coordinates";
    }
    if !m.colors.is_empty() {
        extras += ", vertex colours";
    }
    if material.transparent {
        extras += ", transparent: drawn opaque";
    }
    format!(
        "{} triangles, {} vertices, material `{}` (colour {:?}, specular {:?}, shininess {}{extras})",
        m.triangles.len(),
        m.positions.len(),
        material.name,
        material.color.to_array(),
        (material.specular + material.metal).to_array(),
        material.shininess,
    )
}

fn maya_info(args: &File) -> Result<String> {
    let mut out = String::new();
    use nimbus_io::maya_ascii::{self, Contents};
    let scene = maya_ascii::read(&args.input)?;
    say!(
        out,
        "{}: Maya ASCII{}, units {} / {}, {} fluid(s), {} mesh(es), {} light(s), {} camera(s)",
        args.input.display(),
        scene
            .maya_version
            .as_deref()
            .map(|v| format!(" (Maya {v})"))
            .unwrap_or_default(),
        scene.linear_unit,
        scene.angle_unit,
        scene.fluids.len(),
        scene.meshes.len(),
        scene.lights.len(),
        scene.cameras.len()
    );
    for f in &scene.fluids {
        let [rx, ry, rz] = f.resolution;
        let [dx, dy, dz] = f.dimensions;
        let contents = match &f.contents {
            Contents::Cache(c) => format!(
                "cache {} (channels {}_*)",
                c.xml.display(),
                c.channel_prefix
            ),
            Contents::Static { grids, gradients } => {
                let values = [
                    ("density", grids.density.is_some()),
                    ("temperature", grids.temperature.is_some()),
                    ("fuel", grids.fuel.is_some()),
                    ("velocity", grids.velocity.is_some()),
                ];
                let values: Vec<&str> = values
                    .iter()
                    .filter_map(|(n, on)| on.then_some(*n))
                    .collect();
                let gradients: Vec<String> = gradients
                    .iter()
                    .map(|(c, g)| format!("{} {g:?} gradient", c.maya_name()))
                    .collect();
                let all: Vec<String> = values
                    .iter()
                    .map(|v| format!("{v} values"))
                    .chain(gradients)
                    .collect();
                if all.is_empty() {
                    "no grids (shaded by its inputs alone)".into()
                } else {
                    all.join(", ")
                }
            }
            Contents::Empty { reason } => format!("renders empty: {reason}"),
        };
        let visible = if f.visible { "" } else { ", hidden" };
        say!(
            out,
            "fluid       {}{visible}: {rx}x{ry}x{rz} voxels, dimensions {dx} {dy} {dz}; {contents}",
            f.name
        );
        if let Some(t) = &f.texture {
            let on: Vec<&str> = [
                (t.color_texture, "colour"),
                (t.incand_texture, "incandescence"),
                (t.opacity_texture, "opacity"),
            ]
            .into_iter()
            .filter_map(|(set, name)| set.then_some(name))
            .collect();
            let kind = match t.texture() {
                Some(texture) => format!("{:?}", texture.texture_type).to_lowercase(),
                None => format!(
                    "textureType {} (not supported: rendered untextured)",
                    t.texture_type
                ),
            };
            say!(
                out,
                "            built-in texture: {kind}, {} octave(s), on {}",
                t.depth_max,
                on.join(", ")
            );
        }
    }
    for m in &scene.meshes {
        let hidden = if m.visible { "" } else { ", hidden" };
        for part in &m.parts {
            say!(
                out,
                "mesh        {}{hidden}: {}",
                part.name,
                describe_mesh(part)
            );
        }
    }
    for l in &scene.lights {
        let links = if l.unlinked.is_empty() {
            String::new()
        } else {
            format!(", does not light {} (light linking)", l.unlinked.join(", "))
        };
        say!(
            out,
            "light       {} ({:?}), intensity {}{}{}{links}",
            l.name,
            l.light.kind,
            l.light.intensity,
            describe_shadows(&l.light),
            if l.visible { "" } else { ", hidden" }
        );
    }
    for (i, c) in scene.cameras.iter().enumerate() {
        let marker = if scene.render_camera == Some(i) {
            " (render camera)"
        } else {
            ""
        };
        say!(
            out,
            "camera      {} [{}]{marker}, focal length {} mm",
            c.transform,
            c.name,
            c.camera.focal_length
        );
    }
    say!(out, "attributes and nodes:");
    for line in scene.report_text().lines() {
        say!(out, "  {line}");
    }
    Ok(out)
}

/// How a light's shadows are made: off, shadow rays, or depth maps with their filter; its
/// source's size.
fn describe_shadows(l: &nimbus_scene::light::Light) -> String {
    use nimbus_scene::light::LightKind;
    if l.kind == LightKind::Ambient {
        return String::new();
    }
    if !l.shadows {
        return ", no shadows".into();
    }
    let mut s = match l.depth_map {
        Some(m) => format!(
            ", depth-map shadows ({}², {:?} filter {}, {:?} taps, bias {})",
            m.resolution, m.filter, m.filter_size, m.sampling, m.bias
        ),
        None => ", ray-traced shadows".to_owned(),
    };
    if l.is_area() {
        let size = match l.kind {
            LightKind::Directional => format!("angle {:.3}°", l.size.to_degrees()),
            _ => format!("radius {}", l.size),
        };
        s.push_str(&format!(", {size}, {} shadow ray(s)", l.shadow_rays));
    }
    s
}
