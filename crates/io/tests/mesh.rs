//! The mesh readers (glTF, OBJ) on every real mesh file of the shared data set, by what each file
//! is, and on broken input: each error names the file and the problem, nothing panics, no
//! declared size is allocated before it is checked.

mod common;

use nimbus_io::mesh;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            out.extend(files(&path));
        } else if mesh::is_mesh_file(&path) {
            out.push(path);
        }
    }
    out.sort();
    out
}

#[test]
fn every_shared_mesh_file_loads() {
    let Some(data) = common::shared("every_shared_mesh_file_loads") else {
        return;
    };
    let all = files(&data.join("mesh"));
    assert!(!all.is_empty(), "no mesh files under {}", data.display());
    for path in &all {
        let loaded = mesh::read(path).unwrap_or_else(|e| panic!("{e}"));
        let triangles: usize = loaded.meshes.iter().map(|m| m.triangles.len()).sum();
        assert!(triangles > 0, "{}", path.display());
        for m in &loaded.meshes {
            assert_eq!(m.normals.len(), m.positions.len(), "{}", m.name);
            assert!(m.positions.iter().all(|p| p.is_finite()), "{}", m.name);
        }
        eprintln!(
            "{}: {} meshes, {triangles} triangles, {} warnings",
            path.display(),
            loaded.meshes.len(),
            loaded.warnings.len()
        );
    }
    // what the data set's README says of some of them
    let read = |name: &str| mesh::read(&data.join("mesh").join(name)).unwrap();
    let bx = read("gltf/Box.glb");
    assert_eq!(
        bx.meshes.iter().map(|m| m.triangles.len()).sum::<usize>(),
        12
    );
    let red = &bx.meshes[0].material;
    assert!((red.color - glam::Vec3::new(0.8, 0.0, 0.0)).length() < 1e-6);
    // the root node turns Z-up to Y-up: the box is still a unit cube about the origin
    let (lo, hi) = bx.meshes[0].bounds().unwrap();
    assert!((hi - lo - glam::Vec3::ONE).length() < 1e-5, "{lo} {hi}");
    let cornell = read("obj/cornell_box.obj");
    let quads: usize = cornell.meshes.iter().map(|m| m.triangles.len()).sum();
    assert_eq!(
        quads,
        2 * 18,
        "18 quads (the front wall's face is commented out)"
    );
    assert!(cornell.meshes.iter().any(|m| m.material.name == "red"));
    let spot = read("obj/spot.obj");
    assert_eq!(spot.meshes[0].triangles.len(), 5856);
    let textured = read("gltf/BoxTextured/BoxTextured.gltf");
    let logo = textured.meshes[0]
        .material
        .color_map
        .as_ref()
        .expect("its texture");
    assert_eq!((logo.texture.width, logo.texture.height), (256, 256));
    assert_eq!(
        textured.meshes[0].uvs.len(),
        textured.meshes[0].positions.len()
    );
    let blend = read("gltf/AlphaBlendModeTest.glb");
    assert!(
        blend.warnings.iter().any(|w| w.contains("transparent")),
        "{:?}",
        blend.warnings
    );
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nimbus-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn error(path: &Path) -> String {
    let e = mesh::read(path).unwrap_err().to_string();
    assert!(e.contains(&path.display().to_string()), "{e}");
    e
}

fn base64(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut b64 = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, &b)| n | u32::from(b) << (16 - 8 * i));
        for k in 0..=chunk.len() {
            b64.push(DIGITS[(n >> (18 - 6 * k) & 63) as usize] as char);
        }
        b64.push_str(&"=".repeat(3 - chunk.len()));
    }
    b64
}

/// A 2 × 1 PNG, black | white, written by nimbus's own writer; its bytes.
fn black_white_png(path: &Path) -> Vec<u8> {
    let image = nimbus_scene::image::Image {
        width: 2,
        height: 1,
        pixels: vec![[0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0]],
    };
    nimbus_io::image::write(path, &image, [0.0; 3], None).unwrap();
    std::fs::read(path).unwrap()
}

/// A one-triangle glTF with texture coordinates (set 1), vertex colours and a base colour
/// texture (a data-URI PNG) sampled as `sampler` says; `uv_type` is TEXCOORD_1's component type.
fn textured_gltf(png: &[u8], sampler: &str, uv_type: &str) -> String {
    let mut bytes = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bytes.extend(v.to_le_bytes());
    }
    for v in [0.25f32, 0.5, 0.75, 0.5, 1.5, -1.0] {
        bytes.extend(v.to_le_bytes());
    }
    // COLOR_0: unsigned bytes, normalized, RGBA
    bytes.extend([255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255]);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_1":1,"COLOR_0":2}},"material":0}}]}}],
"materials":[{{"name":"logo","pbrMetallicRoughness":{{"baseColorFactor":[0.5,1,1,1],"metallicFactor":0.25,"baseColorTexture":{{"index":0,"texCoord":1}}}}}}],
"textures":[{{"source":0,"sampler":0}}],"samplers":[{sampler}],
"images":[{{"name":"bw","uri":"data:image/png;base64,{}"}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","max":[1,1,0],"min":[0,0,0]}},
{{"bufferView":1,"componentType":{uv_type},"count":3,"type":"VEC2"}},
{{"bufferView":2,"componentType":5121,"normalized":true,"count":3,"type":"VEC4"}}],
"bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":24}},{{"buffer":0,"byteOffset":60,"byteLength":12}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        base64(png),
        bytes.len(),
        base64(&bytes)
    )
}

#[test]
fn textures_texture_coordinates_and_vertex_colours_are_read() {
    use nimbus_scene::mesh::Wrap;
    let png = black_white_png(&temp("bw.png"));
    // glTF: the texture coordinate set the texture names, its sampler, COLOR_0, metallic
    let gltf = temp("textured.gltf");
    std::fs::write(
        &gltf,
        textured_gltf(
            &png,
            r#"{"magFilter":9728,"wrapS":33071,"wrapT":33648}"#,
            "5126",
        ),
    )
    .unwrap();
    let loaded = mesh::read(&gltf).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let m = &loaded.meshes[0];
    assert_eq!(m.uvs[2], glam::Vec2::new(1.5, -1.0));
    assert!(
        (m.colors[1] - glam::Vec3::Y).length() < 1e-6,
        "{:?}",
        m.colors
    );
    let map = m.material.color_map.as_ref().expect("a colour map");
    assert_eq!((map.texture.width, map.texture.height), (2, 1));
    assert_eq!(map.texture.texels, [[0, 0, 0, 255], [255, 255, 255, 255]]);
    assert_eq!(map.wrap, [Wrap::Clamp, Wrap::Mirror]);
    assert!(map.nearest);
    // base · (1 − metallic) and base · metallic
    assert!((m.material.color - glam::Vec3::new(0.375, 0.75, 0.75)).length() < 1e-6);
    assert!((m.material.metal - glam::Vec3::new(0.125, 0.25, 0.25)).length() < 1e-6);
    // at the second corner: green × the white texel
    assert!((m.tint_at(0, 1.0, 0.0) - glam::Vec3::Y).length() < 1e-6);
    assert!(m.tint_at(0, 0.0, 0.0).length() < 1e-6, "the black texel");

    // a texture coordinate of a type glTF does not allow (the gltf crate's reader would reach
    // `unreachable!`) is an error naming the file
    let bad = temp("bad-uv.gltf");
    std::fs::write(&bad, textured_gltf(&png, "{}", "5125")).unwrap();
    let e = error(&bad);
    assert!(
        e.contains("TexCoords(1)") && e.contains("does not allow"),
        "{e}"
    );
    // a broken image is drawn without its texture, with a warning naming it
    let broken = temp("broken-image.gltf");
    std::fs::write(&broken, textured_gltf(b"\x89PNG\r\n\x1a\nxx", "{}", "5126")).unwrap();
    let loaded = mesh::read(&broken).unwrap();
    assert!(loaded.meshes[0].material.color_map.is_none());
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("image `bw`") && w.contains("PNG")),
        "{:?}",
        loaded.warnings
    );

    // OBJ: vt with v flipped to glTF's convention, map_Kd after its options, a missing map
    let obj = temp("textured.obj");
    std::fs::write(
        &obj,
        "mtllib textured.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 3/3 2/2\n",
    )
    .unwrap();
    std::fs::write(
        temp("textured.mtl"),
        "newmtl a\nKd 1 1 1\nmap_Kd -s 1 1 1 bw.png\nnewmtl b\nKd 1 1 1\nmap_Kd gone.png\n",
    )
    .unwrap();
    let loaded = mesh::read(&obj).unwrap();
    let a = loaded
        .meshes
        .iter()
        .find(|m| m.material.name == "a")
        .unwrap();
    assert_eq!(a.uvs[0], glam::Vec2::new(0.0, 1.0));
    assert_eq!(a.material.color_map.as_ref().unwrap().texture.width, 2);
    let b = loaded
        .meshes
        .iter()
        .find(|m| m.material.name == "b")
        .unwrap();
    assert!(b.material.color_map.is_none());
    assert!(
        loaded.warnings.iter().any(|w| w.contains("gone.png")),
        "{:?}",
        loaded.warnings
    );
}

/// A one-triangle glTF whose buffer is a data URI, with `count` positions declared.
fn gltf_with(count: u64, index: u16) -> String {
    // three positions (36 bytes) and three u16 indices (6 bytes + 2 padding)
    let mut bytes = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for v in p {
            bytes.extend(v.to_le_bytes());
        }
    }
    for i in [0u16, 1, index, 0] {
        bytes.extend(i.to_le_bytes());
    }
    let b64 = base64(&bytes);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{count},"type":"VEC3","max":[1,1,0],"min":[0,0,0]}},
{{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}],
"bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":6}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{b64}"}}]}}"#,
        bytes.len()
    )
}

#[test]
fn broken_mesh_files_are_errors_naming_the_file() {
    // a good one first, so the cases below fail for their own reason
    let good = temp("good.gltf");
    std::fs::write(&good, gltf_with(3, 2)).unwrap();
    assert_eq!(mesh::read(&good).unwrap().meshes[0].triangles.len(), 1);

    // float indices (the gltf crate's reader reaches `unreachable!` on them: found by the fuzzer)
    let float_indices = temp("float-indices.gltf");
    std::fs::write(
        &float_indices,
        gltf_with(3, 2).replace(
            r#""componentType":5123,"count":3"#,
            r#""componentType":5126,"count":1"#,
        ),
    )
    .unwrap();
    let e = error(&float_indices);
    assert!(e.contains("not unsigned integer SCALAR"), "{e}");

    // a POSITION naming an accessor that is not there (the gltf crate's validation indexes it:
    // found by the fuzzer)
    let accessor = temp("accessor.gltf");
    std::fs::write(
        &accessor,
        gltf_with(3, 2).replace(r#""POSITION":0"#, r#""POSITION":7"#),
    )
    .unwrap();
    let e = error(&accessor);
    assert!(e.contains("names accessor 7 of 2"), "{e}");

    let index = temp("index.gltf");
    std::fs::write(&index, gltf_with(3, 9)).unwrap();
    let e = error(&index);
    assert!(e.contains("vertex 9 of 3"), "{e}");

    // an absurd declared count: refused before anything that size is allocated
    let absurd = temp("absurd.gltf");
    std::fs::write(&absurd, gltf_with(1 << 40, 2)).unwrap();
    common::LARGEST_ALLOCATION.store(0, Ordering::Relaxed);
    let e = error(&absurd);
    assert!(e.contains("runs past its buffer view"), "{e}");
    assert!(common::LARGEST_ALLOCATION.load(Ordering::Relaxed) < 1 << 24);

    let missing = temp("missing.gltf");
    std::fs::write(
        &missing,
        gltf_with(3, 2).replace("data:application/octet-stream;base64,", "nowhere.bin#"),
    )
    .unwrap();
    let e = error(&missing);
    assert!(e.contains("nowhere.bin"), "{e}");

    let obj = temp("face.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    error(&obj);

    let not = temp("text.glb");
    std::fs::write(&not, b"glTF\x02\x00\x00\x00\xff\xff\xff\x7f").unwrap();
    error(&not);
    // a GLB header declaring less than its own 12 bytes (found by the fuzzer: the gltf crate
    // subtracts without checking)
    let short = temp("short.glb");
    std::fs::write(&short, b"glTF\x02\x00\x00\x00\x02\x00\x00\x00JSON{}").unwrap();
    let e = error(&short);
    assert!(e.contains("GLB header declares 2 bytes"), "{e}");

    if let Some(data) = common::shared("broken_mesh_files_are_errors_naming_the_file") {
        // every real file cut short
        for path in files(&data.join("mesh")) {
            let bytes = std::fs::read(&path).unwrap();
            for fraction in [2, 5, 10] {
                let cut = temp(&format!(
                    "cut{fraction}-{}",
                    path.file_name().unwrap().to_string_lossy()
                ));
                std::fs::write(&cut, &bytes[..bytes.len() * (fraction - 1) / fraction]).unwrap();
                // an OBJ cut short may still be a valid OBJ; a glTF never is
                if let Err(e) = mesh::read(&cut) {
                    assert!(e.to_string().contains(&cut.display().to_string()), "{e}");
                } else {
                    assert!(
                        !path.to_string_lossy().ends_with(".glb"),
                        "{}",
                        cut.display()
                    );
                }
            }
        }
    }
}

/// A glTF camera is the camera of the file rendered on its own: its node's place, yfov on a
/// vertical fit, its aspect ratio the image's.
#[test]
fn a_gltf_camera_frames_the_file_rendered_on_its_own() {
    let text = gltf_with(3, 2).replace(
        r#""scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],"#,
        r#""scenes":[{"nodes":[0,1]}],"nodes":[{"mesh":0},{"camera":0,"translation":[0,1,5]}],
"cameras":[{"type":"perspective","perspective":{"yfov":0.5,"aspectRatio":2.0,"znear":0.01}}],"#,
    );
    let path = temp("camera.gltf");
    std::fs::write(&path, text).unwrap();
    let (camera, aspect) = mesh::gltf_camera(&path).expect("its camera");
    assert_eq!(camera.eye, Some([0.0, 1.0, 5.0]));
    assert_eq!(camera.target, Some([0.0, 1.0, 4.0]));
    assert_eq!(aspect, Some(2.0));
    let focal = 0.945 * 25.4 / 2.0 / 0.25f64.tan();
    assert!((camera.focal_length - focal).abs() < 1e-9);
    let input = nimbus_io::scene::open(&path).unwrap();
    let scene = input
        .resolve(
            1,
            &Default::default(),
            &nimbus_io::scene::FileLoader::default(),
        )
        .unwrap();
    assert_eq!((scene.render.width, scene.render.height), (1200, 600));
    // the camera sees the triangle's plane at z = 0 from z = 5
    let eye = scene
        .camera
        .world_from_view
        .transform_point3(glam::DVec3::ZERO);
    assert!(
        (eye - glam::DVec3::new(0.0, 1.0, 5.0)).length() < 1e-9,
        "{eye}"
    );
    // no camera: none
    std::fs::write(&path, gltf_with(3, 2)).unwrap();
    assert!(mesh::gltf_camera(&path).is_none());
}

/// `[[mesh]]`'s `casts_shadows` and `receive_shadows` reach every mesh of its file.
#[test]
fn scene_file_meshes_take_their_shadow_switches() {
    let obj = temp("switch.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let scene = temp("switch.toml");
    std::fs::write(
        &scene,
        "[[mesh]]\nfile = \"switch.obj\"\ncasts_shadows = false\nreceive_shadows = false\n[[mesh]]\nfile = \"switch.obj\"\n",
    )
    .unwrap();
    let resolved = nimbus_io::scene::open(&scene)
        .unwrap()
        .resolve(
            1,
            &Default::default(),
            &nimbus_io::scene::FileLoader::default(),
        )
        .unwrap();
    let [a, b] = &resolved.meshes[..] else {
        panic!("{} meshes", resolved.meshes.len());
    };
    assert!(!a.casts_shadows && !a.receives_shadows);
    assert!(b.casts_shadows && b.receives_shadows);
}

/// Light links in a scene file: `[[light]] links` names containers and meshes (a `[[mesh]]`
/// entry's `name`, or the file's own mesh names); what it does not name it does not light; a
/// name that is nothing is an error naming it.
#[test]
fn scene_file_light_links_name_what_each_light_lights() {
    let obj = temp("links.obj");
    std::fs::write(
        &obj,
        "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n",
    )
    .unwrap();
    let scene = temp("links.toml");
    let text = "[[mesh]]\nfile = \"links.obj\"\nname = \"props\"\n[[mesh]]\nfile = \"links.obj\"\n[[light]]\ntype = \"directional\"\nlinks = [\"props\", \"b\"]\n[[light]]\ntype = \"ambient\"\n";
    std::fs::write(&scene, text).unwrap();
    let resolve = || {
        nimbus_io::scene::open(&scene).unwrap().resolve(
            1,
            &Default::default(),
            &nimbus_io::scene::FileLoader::default(),
        )
    };
    let resolved = resolve().unwrap();
    let unlit: Vec<(&str, &[usize])> = resolved
        .meshes
        .iter()
        .map(|m| (m.name.as_str(), m.unlit_by.as_slice()))
        .collect();
    assert_eq!(
        unlit,
        [
            ("props/a", &[][..]),
            ("props/b", &[][..]),
            ("a", &[0][..]),
            ("b", &[][..])
        ],
        "{unlit:?}"
    );
    std::fs::write(&scene, text.replace("\"b\"]", "\"nothing\"]")).unwrap();
    let e = resolve().unwrap_err().to_string();
    assert!(e.contains("links `nothing`"), "{e}");
}
