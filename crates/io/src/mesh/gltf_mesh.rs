//! glTF 2.0 (`.gltf` with its buffers, `.glb`) through the `gltf` crate's JSON and GLB parsing:
//! the node hierarchy, every triangle primitive, metallic–roughness materials with their base
//! colour textures, vertex colours, and the first camera. Every accessor, buffer view and image
//! is checked against the bytes it has before it is read.

use super::{Loaded, Textures};
use glam::{Mat4, Vec2, Vec3};
use nimbus_scene::camera::FilmFit;
use nimbus_scene::mesh::{ColorMap, Material, Mesh, Texture, Wrap};
use nimbus_scene::scene::CameraSpec;
use std::path::Path;
use std::sync::Arc;

/// The meshes of the glTF or GLB `bytes`, the contents of `path` (its buffers and images read
/// beside it).
pub(super) fn read(path: &Path, bytes: &[u8]) -> Result<Loaded, String> {
    // the GLB header's declared length, checked before the gltf crate subtracts from it
    if let Some(header) = bytes.strip_prefix(b"glTF") {
        let length = header
            .get(4..8)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or("a GLB header cut short")?;
        if length < 12 || length > bytes.len() {
            return Err(format!(
                "its GLB header declares {length} bytes; the file has {}",
                bytes.len()
            ));
        }
    }
    let raw = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| format!("not a valid glTF file: {e}"))?;
    // the gltf crate's validation indexes a primitive's POSITION accessor before checking it
    // (found by the fuzzer): every accessor a primitive names is checked first
    let json = raw.document.as_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let named = primitive
                .attributes
                .values()
                .chain(primitive.indices.iter());
            if let Some(bad) = named
                .map(|i| i.value())
                .find(|&i| i >= json.accessors.len())
            {
                return Err(format!(
                    "not a valid glTF file: mesh {m} primitive {p} names accessor {bad} of {}",
                    json.accessors.len()
                ));
            }
        }
    }
    let gltf = gltf::Gltf {
        document: gltf::Document::from_json(raw.document.into_json())
            .map_err(|e| format!("not a valid glTF file: {e}"))?,
        blob: raw.blob,
    };
    let base = path.parent().unwrap_or(Path::new("."));
    // every buffer's bytes, each checked against its declared length
    let mut buffers = Vec::new();
    for buffer in gltf.document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or("buffer 0 is the binary chunk, which the file does not have")?,
            gltf::buffer::Source::Uri(uri) => {
                uri_bytes(uri, base).map_err(|e| format!("buffer {}: {e}", buffer.index()))?
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "buffer {} declares {} bytes and has {}",
                buffer.index(),
                buffer.length(),
                data.len()
            ));
        }
        buffers.push(data);
    }
    let mut loaded = Loaded::default();
    let mut warned = std::collections::HashSet::new();
    let mut textures = Textures::default();
    if gltf
        .document
        .extensions_used()
        .any(|e| e == "KHR_texture_transform")
    {
        loaded.warnings.push(format!(
            "{}: uses KHR_texture_transform, which nimbus does not apply; its textures are placed untransformed",
            path.display()
        ));
    }
    for (node, world) in world_nodes(&gltf.document)? {
        if let Some(mesh) = node.mesh() {
            for (p, primitive) in mesh.primitives().enumerate() {
                let name = format!("{}#{p}", mesh.name().unwrap_or("mesh"));
                let gltf_mat = primitive.material();
                let image = |source: gltf::image::Source| image_bytes(source, &buffers, base);
                let color_map = gltf_mat
                    .pbr_metallic_roughness()
                    .base_color_texture()
                    .and_then(|info| {
                        let texture = info.texture();
                        let source = texture.source();
                        let name = match (source.source(), source.name()) {
                            (gltf::image::Source::Uri { uri, .. }, _)
                                if !uri.starts_with("data:") =>
                            {
                                uri_file(uri, base).display().to_string()
                            }
                            (_, Some(n)) => format!("{} image `{n}`", path.display()),
                            (_, None) => format!("{} image {}", path.display(), source.index()),
                        };
                        let image =
                            textures.get(name, &mut loaded.warnings, || image(source.source()))?;
                        Some((info.tex_coord(), sampled(image, &texture.sampler())))
                    });
                let uv_set = color_map.as_ref().map(|m| m.0);
                let m = read_primitive(&primitive, &buffers, &name, uv_set)?;
                let mut material = gltf_material(&gltf_mat);
                material.color_map = color_map.map(|m| m.1);
                if material.transparent && warned.insert(material.name.clone()) {
                    loaded.warnings.push(format!(
                        "{}: material `{}` is transparent (blend, mask or transmission); drawn opaque",
                        path.display(),
                        material.name
                    ));
                }
                let mut mesh = Mesh::new(name, m.positions, m.normals, m.triangles, material)?;
                if let Some(uvs) = m.uvs {
                    mesh = mesh.with_uvs(uvs)?;
                }
                if let Some(colors) = m.colors {
                    mesh = mesh.with_colors(colors)?;
                }
                loaded.meshes.push(mesh.transformed(world.as_dmat4()));
            }
        }
    }
    Ok(loaded)
}

/// Every node of the document's scene (its default one, else its first, else every node) with
/// its world transform, parents before children.
fn world_nodes(document: &gltf::Document) -> Result<Vec<(gltf::Node<'_>, Mat4)>, String> {
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next());
    let roots: Vec<gltf::Node> = match scene {
        Some(s) => s.nodes().collect(),
        None => document.nodes().collect(),
    };
    let mut stack: Vec<(gltf::Node, Mat4, usize)> =
        roots.into_iter().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    // a node reached twice would be drawn twice (glTF forbids it); a budget bounds the walk
    let mut budget = 4 * document.nodes().len() + 16;
    let mut out = Vec::new();
    while let Some((node, parent, depth)) = stack.pop() {
        budget = budget
            .checked_sub(1)
            .ok_or("the node hierarchy reaches nodes more than once")?;
        if depth > 256 {
            return Err("the node hierarchy is deeper than 256 (a cycle?)".into());
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        stack.extend(node.children().map(|c| (c, world, depth + 1)));
        out.push((node, world));
    }
    Ok(out)
}

/// The camera a glTF file sees itself through (its scene's first node with a camera), as a
/// scene-file camera: perspective `yfov` on a vertical film fit, orthographic `ymag`, clip planes,
/// and `aspectRatio` as (width, height) to render at; None where the file has no camera or
/// cannot be read (its mesh reader reports why). Only the JSON is read.
pub fn gltf_camera(path: &Path) -> Option<(CameraSpec, Option<f64>)> {
    use std::io::Read;
    let mut file = std::fs::File::open(path).ok()?;
    let mut head = [0u8; 20];
    let n = file.read(&mut head).ok()?;
    let json = if head[..n].starts_with(b"glTF") {
        // the first chunk of a GLB is its JSON
        if n < 20 || &head[16..20] != b"JSON" {
            return None;
        }
        let length = u32::from_le_bytes([head[12], head[13], head[14], head[15]]) as u64;
        if length > file.metadata().ok()?.len() {
            return None;
        }
        let mut json = vec![0; length as usize];
        file.read_exact(&mut json).ok()?;
        json
    } else {
        let mut json = head[..n].to_vec();
        file.read_to_end(&mut json).ok()?;
        json
    };
    let gltf = gltf::Gltf::from_slice_without_validation(&json).ok()?;
    let document = gltf::Document::from_json(gltf.document.into_json()).ok()?;
    let (node, world) = world_nodes(&document)
        .ok()?
        .into_iter()
        .find(|(n, _)| n.camera().is_some())?;
    let camera = node.camera()?;
    let world = world.as_dmat4();
    let eye = world.transform_point3(glam::DVec3::ZERO);
    let target = world.transform_point3(-glam::DVec3::Z);
    let up = world.transform_vector3(glam::DVec3::Y);
    let mut spec = CameraSpec {
        eye: Some(eye.to_array()),
        target: Some(target.to_array()),
        up: up.to_array(),
        film_fit: FilmFit::Vertical,
        ..CameraSpec::default()
    };
    let aspect = match camera.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let half = f64::from(p.yfov()) / 2.0;
            if !(half > 0.0 && half < std::f64::consts::FRAC_PI_2) {
                return None;
            }
            // the film's half height over the focal length is tan(yfov / 2)
            spec.focal_length = spec.vertical_film_aperture * 25.4 / 2.0 / half.tan();
            spec.near_clip = f64::from(p.znear());
            spec.far_clip = p.zfar().map_or(1e7, f64::from);
            p.aspect_ratio().map(f64::from)
        }
        gltf::camera::Projection::Orthographic(o) => {
            spec.orthographic = true;
            spec.film_fit = FilmFit::Horizontal;
            spec.orthographic_width = 2.0 * f64::from(o.xmag()).abs();
            spec.near_clip = f64::from(o.znear());
            spec.far_clip = f64::from(o.zfar());
            (o.ymag() != 0.0).then(|| f64::from(o.xmag() / o.ymag()).abs())
        }
    };
    Some((
        spec,
        aspect.filter(|a| a.is_finite() && *a > 0.01 && *a < 100.0),
    ))
}

/// A colour map of `texture` sampled as `sampler` says (its wrap modes; NEAREST magnification
/// as nearest, every other filter bilinear).
fn sampled(texture: Arc<Texture>, sampler: &gltf::texture::Sampler) -> ColorMap {
    use gltf::texture::{MagFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::ClampToEdge => Wrap::Clamp,
        WrappingMode::MirroredRepeat => Wrap::Mirror,
    };
    ColorMap {
        texture,
        wrap: [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())],
        nearest: sampler.mag_filter() == Some(MagFilter::Nearest),
    }
}

/// An image's bytes: a buffer view (checked against its buffer), a data URI or a file beside
/// the glTF.
fn image_bytes(
    source: gltf::image::Source,
    buffers: &[Vec<u8>],
    base: &Path,
) -> Result<Vec<u8>, String> {
    match source {
        gltf::image::Source::View { view, .. } => {
            let buffer = buffers
                .get(view.buffer().index())
                .map_or(&[][..], Vec::as_slice);
            view.offset()
                .checked_add(view.length())
                .and_then(|end| buffer.get(view.offset()..end))
                .map(<[u8]>::to_vec)
                .ok_or_else(|| {
                    format!(
                        "its buffer view {} ({} bytes at {}) runs past its buffer of {} bytes",
                        view.index(),
                        view.length(),
                        view.offset(),
                        buffer.len()
                    )
                })
        }
        gltf::image::Source::Uri { uri, .. } => uri_bytes(uri, base),
    }
}

/// The file a relative URI names, beside the glTF (percent-decoded).
fn uri_file(uri: &str, base: &Path) -> std::path::PathBuf {
    base.join(percent_decode(uri))
}

/// The bytes a buffer's or image's URI holds: a base64 data URI's, or its file's.
fn uri_bytes(uri: &str, base: &Path) -> Result<Vec<u8>, String> {
    if uri.starts_with("data:") {
        let (_, b64) = uri
            .split_once(";base64,")
            .ok_or("a data URI that is not base64")?;
        return base64(b64).ok_or_else(|| "a data URI with bad base64".into());
    }
    let file = uri_file(uri, base);
    std::fs::read(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))
}

/// A primitive's vertices: positions, normals, triangles, and the texture coordinates (of the
/// set its colour map reads) and vertex colours where it has them.
struct Primitive {
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    triangles: Vec<[u32; 3]>,
    uvs: Option<Vec<Vec2>>,
    colors: Option<Vec<Vec3>>,
}

fn read_primitive(
    primitive: &gltf::Primitive,
    buffers: &[Vec<u8>],
    name: &str,
    uv_set: Option<u32>,
) -> Result<Primitive, String> {
    use gltf::mesh::Mode;
    if primitive.mode() != Mode::Triangles
        && primitive.mode() != Mode::TriangleStrip
        && primitive.mode() != Mode::TriangleFan
    {
        // points and lines have no surface
        return Ok(Primitive {
            positions: Vec::new(),
            normals: None,
            triangles: Vec::new(),
            uvs: None,
            colors: None,
        });
    }
    use gltf::accessor::{DataType, Dimensions};
    use gltf::mesh::Semantic;
    for (semantic, accessor) in primitive.attributes() {
        check_accessor(&accessor, buffers, name)?;
        let vec3 =
            accessor.data_type() == DataType::F32 && accessor.dimensions() == Dimensions::Vec3;
        // the types the specification allows (the gltf crate's reader panics on others)
        let (ty, dims) = (accessor.data_type(), accessor.dimensions());
        let allowed = match semantic {
            Semantic::Positions | Semantic::Normals => vec3,
            Semantic::TexCoords(_) => {
                matches!(ty, DataType::F32 | DataType::U8 | DataType::U16)
                    && dims == Dimensions::Vec2
            }
            Semantic::Colors(_) => {
                matches!(ty, DataType::F32 | DataType::U8 | DataType::U16)
                    && matches!(dims, Dimensions::Vec3 | Dimensions::Vec4)
            }
            _ => true,
        };
        if !allowed {
            return Err(format!(
                "{name}: its {semantic:?} attribute is {ty:?} {dims:?}, which glTF does not allow"
            ));
        }
    }
    if let Some(indices) = primitive.indices() {
        check_accessor(&indices, buffers, name)?;
        let integer = matches!(
            indices.data_type(),
            DataType::U8 | DataType::U16 | DataType::U32
        );
        if !integer || indices.dimensions() != Dimensions::Scalar {
            return Err(format!(
                "{name}: its indices are {:?} {:?}, not unsigned integer SCALAR",
                indices.data_type(),
                indices.dimensions()
            ));
        }
    }
    let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let positions: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| format!("{name}: no POSITION attribute"))?
        .map(Vec3::from)
        .collect();
    let normals = reader
        .read_normals()
        .map(|n| n.map(Vec3::from).collect::<Vec<_>>());
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..positions.len() as u32).collect(),
    };
    let triangles = match primitive.mode() {
        Mode::TriangleStrip => (2..indices.len())
            .map(|i| {
                if i % 2 == 0 {
                    [indices[i - 2], indices[i - 1], indices[i]]
                } else {
                    [indices[i - 1], indices[i - 2], indices[i]]
                }
            })
            .collect(),
        Mode::TriangleFan => (2..indices.len())
            .map(|i| [indices[0], indices[i - 1], indices[i]])
            .collect(),
        _ => indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
    };
    let uvs = uv_set
        .and_then(|set| reader.read_tex_coords(set))
        .map(|t| t.into_f32().map(Vec2::from).collect());
    let colors = reader
        .read_colors(0)
        .map(|c| c.into_rgb_f32().map(Vec3::from).collect());
    Ok(Primitive {
        positions,
        normals,
        triangles,
        uvs,
        colors,
    })
}

/// An accessor's bytes lie inside its buffer view, and the view inside its buffer, by checked
/// arithmetic (the reader would otherwise compute past them).
fn check_accessor(a: &gltf::Accessor, buffers: &[Vec<u8>], name: &str) -> Result<(), String> {
    if a.sparse().is_some() {
        return Err(format!(
            "{name}: accessor {} is sparse, which nimbus does not read",
            a.index()
        ));
    }
    let Some(view) = a.view() else {
        return Err(format!("{name}: accessor {} has no buffer view", a.index()));
    };
    let buffer = buffers.get(view.buffer().index()).map_or(0, Vec::len);
    let view_end = view.offset().checked_add(view.length());
    if view_end.is_none_or(|end| end > buffer) {
        return Err(format!(
            "{name}: buffer view {} ({} bytes at {}) runs past its buffer of {buffer} bytes",
            view.index(),
            view.length(),
            view.offset()
        ));
    }
    let element = a.size();
    let stride = view.stride().unwrap_or(element);
    let end = a
        .count()
        .checked_sub(1)
        .and_then(|n| n.checked_mul(stride))
        .and_then(|n| n.checked_add(element))
        .and_then(|n| n.checked_add(a.offset()));
    if end.is_none_or(|end| end > view.length()) {
        return Err(format!(
            "{name}: accessor {} ({} elements) runs past its buffer view of {} bytes",
            a.index(),
            a.count(),
            view.length()
        ));
    }
    Ok(())
}

/// glTF's metallic–roughness on nimbus's surface: colour base · (1 − metallic), specular
/// 0.04 · (1 − metallic) + base · metallic (the base colour texture and vertex colours tint both
/// base terms), n·h exponent 2/α² − 2 with α = roughness² **[choice]**. The colour map is the
/// caller's.
fn gltf_material(m: &gltf::Material) -> Material {
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, _] = pbr.base_color_factor();
    let base = Vec3::new(r, g, b);
    let metallic = pbr.metallic_factor().clamp(0.0, 1.0);
    let roughness = pbr.roughness_factor().clamp(0.03, 1.0);
    let alpha = roughness * roughness;
    let strength = m.emissive_strength().unwrap_or(1.0);
    Material {
        name: m.name().unwrap_or("default").to_owned(),
        color: base * (1.0 - metallic),
        diffuse: 1.0,
        specular: Vec3::splat(0.04 * (1.0 - metallic)),
        metal: base * metallic,
        shininess: (2.0 / (alpha * alpha) - 2.0).max(0.0),
        emission: Vec3::from(m.emissive_factor()) * strength,
        ambient: Vec3::ZERO,
        transparent: m.alpha_mode() != gltf::material::AlphaMode::Opaque
            || m.transmission()
                .is_some_and(|t| t.transmission_factor() > 0.0),
        color_map: None,
    }
}

fn base64(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' | b'-' => Some(62),
        b'/' | b'_' => Some(63),
        _ => None,
    };
    let digits: Vec<u8> = text
        .bytes()
        .filter(|c| !c.is_ascii_whitespace() && *c != b'=')
        .map(value)
        .collect::<Option<_>>()?;
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, &d)| n | u32::from(d) << (18 - 6 * i));
        let bytes = n.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Some(out)
}

fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if bytes[i] == b'%'
            && i + 2 < bytes.len()
            && let (Some(a), Some(b)) = (hex(bytes[i + 1]), hex(bytes[i + 2]))
        {
            out.push((a * 16 + b) as u8);
            i += 3;
            continue;
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_and_percent_decoding() {
        assert_eq!(base64("aGVsbG8=").as_deref(), Some(&b"hello"[..]));
        assert_eq!(base64("AAECAw==").as_deref(), Some(&[0u8, 1, 2, 3][..]));
        assert!(base64("a*b").is_none());
        assert_eq!(percent_decode("a%20b.bin"), "a b.bin");
        assert_eq!(percent_decode("50%"), "50%");
    }
}
