//! Shader agreement: the WGSL shading functions, run on the adapter at 10⁴ points, equal their
//! Rust twins in nimbus_scene::shading within a stated tolerance.

use nimbus_gpu::{shaders, testing};
use nimbus_scene::generate::lowbias32;
use nimbus_scene::shading::{self, Dropoff, GridValues, Input};
use wgpu::util::DeviceExt;

/// f32 transcendental functions (pow, sin, acos) on GPUs are accurate to a few ulp, lavapipe's
/// to about 1e-6 relative; 1e-4 relative to max(1, |value|) leaves room and still catches any
/// formula that differs.
const TOLERANCE: f32 = 1e-4;
/// The spot cone goes through acos, which WGSL only bounds loosely (lavapipe is off by ~2e-5 rad),
/// and the penumbra ramp divides that by the 10° penumbra width: 1e-3.
const SPOT_TOLERANCE: f32 = 1e-3;
const POINTS: usize = 10_000;
const OUT_STRIDE: usize = 35;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Point {
    u: [f32; 3],
    x: f32,
    bias: f32,
    edge: f32,
    falloff: f32,
    cos_theta: f32,
}

fn uniform(i: usize, k: u32) -> f32 {
    (lowbias32((i as u32).wrapping_mul(0x9E37_79B9) ^ k.wrapping_mul(0x85EB_CA6B)) >> 8) as f32
        / 16_777_216.0
}

fn points() -> Vec<Point> {
    (0..POINTS)
        .map(|i| Point {
            // a little outside the unit cube too, where dropoffs must clamp
            u: [
                uniform(i, 1) * 1.2 - 0.1,
                uniform(i, 2) * 1.2 - 0.1,
                uniform(i, 3) * 1.2 - 0.1,
            ],
            x: uniform(i, 4) * 1.5 - 0.25,
            bias: uniform(i, 5) * 2.2 - 1.1,
            edge: if i % 10 == 0 {
                0.0
            } else {
                uniform(i, 6) * 0.5
            },
            falloff: uniform(i, 7),
            cos_theta: uniform(i, 8) * 1.2 - 0.2,
        })
        .collect()
}

/// What the kernel computes, from the Rust functions, in its output order.
fn expected(p: &Point) -> [f32; OUT_STRIDE] {
    let u = glam::Vec3::from(p.u);
    let mut out = [0.0; OUT_STRIDE];
    out[0] = shading::input_bias(p.x, p.bias);
    for shape in 0..12 {
        out[1 + shape] = shading::dropoff(
            u,
            Dropoff::from_maya(shape as i64).unwrap(),
            p.edge,
            p.falloff,
        );
    }
    out[13] = shading::spot_factor(p.cos_theta, 40f32.to_radians(), 10f32.to_radians(), 1.5);
    let g = GridValues {
        density: p.x,
        ..GridValues::default()
    };
    for input in 0..5 {
        out[14 + input] = shading::input_value(Input::from_maya(input as i64).unwrap(), u, &g);
    }
    out[19] = shading::decay_factor(3.0 * p.x, 2);
    let sigma = glam::Vec3::new(8.0 * p.x, 2.0 * p.edge, p.falloff);
    let (weight, behind) = shading::integration_step(u, sigma, 0.3);
    out[20..23].copy_from_slice(&weight.to_array());
    out[23..26].copy_from_slice(&behind.to_array());
    let c = testing::Composition::default();
    let mut params = c.params;
    params.biases = glam::Vec4::new(p.bias, -0.5 * p.bias, 0.7 * p.bias, 0.0);
    let s = nimbus_scene::sample::compose(
        &params,
        glam::Vec3::new(p.falloff, 0.0, 2.0 * p.edge),
        p.cos_theta,
        p.falloff,
        |w| [p.x, p.u[0], p.u[1]][w],
        |w, x| match w {
            0 => c.color.eval(x),
            1 => c.incandescence.eval(x),
            _ => glam::Vec3::splat(c.opacity.eval(x)),
        },
    );
    out[26..29].copy_from_slice(&s.sigma.to_array());
    out[29..32].copy_from_slice(&s.color.to_array());
    out[32..35].copy_from_slice(&s.emission.to_array());
    out
}

#[test]
fn shading_functions_agree_at_ten_thousand_points() {
    let Some(gpu) = testing::device("shading_functions_agree_at_ten_thousand_points") else {
        return;
    };
    let source = testing::Composition::default().kernel();
    let points = points();
    let results = run_kernel(
        &gpu,
        &source,
        bytemuck::cast_slice(&points),
        POINTS,
        POINTS * OUT_STRIDE,
    );

    let names = ["input_bias"]
        .into_iter()
        .map(String::from)
        .chain((0..12).map(|s| format!("dropoff {:?}", Dropoff::from_maya(s).unwrap())))
        .chain(["spot_factor".to_string()])
        .chain((0..5).map(|i| format!("input_value {:?}", Input::from_maya(i).unwrap())))
        .chain(["decay_factor".to_string()])
        .chain((0..3).map(|c| format!("integration_step weight {c}")))
        .chain((0..3).map(|c| format!("integration_step behind {c}")))
        .chain(
            ["σ", "colour", "emission"]
                .iter()
                .flat_map(|what| (0..3).map(move |c| format!("sample::compose {what} {c}"))),
        )
        .collect::<Vec<_>>();
    assert_eq!(names.len(), OUT_STRIDE);
    let mut worst = vec![0.0f32; OUT_STRIDE];
    for (i, p) in points.iter().enumerate() {
        let want = expected(p);
        for k in 0..OUT_STRIDE {
            let got = results[i * OUT_STRIDE + k];
            let err = (got - want[k]).abs() / want[k].abs().max(1.0);
            worst[k] = worst[k].max(err);
            let tolerance = if k == 13 { SPOT_TOLERANCE } else { TOLERANCE };
            assert!(
                err <= tolerance,
                "{} at point {i} ({:?}, x {}, bias {}, edge {}): GPU {got}, Rust {}",
                names[k],
                p.u,
                p.x,
                p.bias,
                p.edge,
                want[k]
            );
        }
    }
    eprintln!(
        "worst relative error per function: {:?}",
        names.iter().zip(&worst).collect::<Vec<_>>()
    );
}

/// Texture values are in [0, 1]; the noises are sums of products of f32 lattice math, so the GPU
/// and Rust differ by rounding, except through cos/sin (Volume Wave, Wispy's warp feeding Perlin)
/// whose f32 versions differ by ~1e-6 per call on lavapipe: 2e-4 absolute.
const TEXTURE_TOLERANCE: f32 = 2e-4;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct TexturePoint {
    local: [f32; 3],
    _pad0: f32,
    velocity: [f32; 3],
    _pad1: f32,
}

/// Runs the texture kernel for `texture` at `points` on the adapter.
fn gpu_texture(
    gpu: &nimbus_gpu::Gpu,
    texture: &nimbus_scene::texture::TextureParams,
    points: &[TexturePoint],
) -> Vec<f32> {
    let source = [
        shaders::prelude().as_str(),
        &shaders::permutation(),
        shaders::SHADING,
        shaders::TEXTURE,
        &format!(
            "const TX: TextureParams = {};\n",
            nimbus_scene::record::literal(texture)
        ),
        shaders::EVAL_TEXTURE,
    ]
    .concat();
    run_kernel(
        gpu,
        &source,
        bytemuck::cast_slice(points),
        points.len(),
        points.len(),
    )
}

/// Runs an agreement kernel (`main`, workgroups of 64; binding 0 the input, binding 1 the
/// results) over `invocations` points and reads back its `outputs` floats.
fn run_kernel(
    gpu: &nimbus_gpu::Gpu,
    source: &str,
    input: &[u8],
    invocations: usize,
    outputs: usize,
) -> Vec<f32> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("agreement kernel"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("agreement kernel"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("agreement points"),
        contents: input,
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = (outputs * 4) as u64;
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("agreement results"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("agreement readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("agreement kernel"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("agreement kernel"),
    });
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("agreement kernel"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(invocations.div_ceil(64) as u32, 1, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
    queue.submit([encoder.finish()]);
    let data = gpu.read(&readback).expect("read the kernel's results");
    bytemuck::cast_slice(&data).to_vec()
}

#[test]
fn textures_agree_at_ten_thousand_points() {
    use nimbus_scene::texture::{self, BillowFalloff, CoordinateMethod, Texture, TextureType};
    let Some(gpu) = testing::device("textures_agree_at_ten_thousand_points") else {
        return;
    };
    let points: Vec<TexturePoint> = (0..POINTS)
        .map(|i| TexturePoint {
            local: [0, 1, 2].map(|k| uniform(i, 10 + k) * 4.0 - 2.0),
            _pad0: 0.0,
            velocity: [0, 1, 2].map(|k| uniform(i, 20 + k) * 2.0 - 1.0),
            _pad1: 0.0,
        })
        .collect();
    let base = Texture {
        opacity_texture: true,
        depth_max: 4,
        texture_time: nimbus_scene::frames::FrameExpr::Number(0.7),
        texture_scale: [0.7, 1.2, 0.9],
        texture_origin: [0.1, -0.2, 0.3],
        texture_rotate: [20.0, -35.0, 10.0],
        frequency: 1.3,
        ..Default::default()
    };
    let cases = [
        ("perlin", Texture { ..base.clone() }),
        (
            "perlin inflected, inverted, imploded",
            Texture {
                inflection: true,
                invert_texture: true,
                implode: 0.4,
                implode_center: [0.2, 0.1, 0.0],
                ..base.clone()
            },
        ),
        (
            "billow",
            Texture {
                texture_type: TextureType::Billow,
                depth_max: 2,
                size_rand: 0.5,
                billow_density: 0.8,
                ..base.clone()
            },
        ),
        (
            "billow bubble",
            Texture {
                texture_type: TextureType::Billow,
                depth_max: 1,
                falloff: BillowFalloff::Bubble,
                ..base.clone()
            },
        ),
        (
            "volume wave",
            Texture {
                texture_type: TextureType::VolumeWave,
                num_waves: 7,
                ..base.clone()
            },
        ),
        (
            "wispy",
            Texture {
                texture_type: TextureType::Wispy,
                ..base.clone()
            },
        ),
        (
            "space time, grid coordinates",
            Texture {
                texture_type: TextureType::SpaceTime,
                coordinate_method: CoordinateMethod::Grid,
                ..base.clone()
            },
        ),
    ];
    for (name, t) in cases {
        let params = t.params();
        let got = gpu_texture(&gpu, &params, &points);
        let mut worst = 0.0f32;
        let mut spread = (1.0f32, 0.0f32);
        for (p, g) in points.iter().zip(&got) {
            let want = texture::evaluate(
                &params,
                texture::lookup_point(
                    &params,
                    glam::Vec3::from(p.local),
                    glam::Vec3::from(p.velocity),
                ),
            );
            spread = (spread.0.min(want), spread.1.max(want));
            let err = (g - want).abs();
            worst = worst.max(err);
            assert!(
                err <= TEXTURE_TOLERANCE,
                "{name} at {:?}: GPU {g}, Rust {want}",
                p.local
            );
        }
        assert!(
            spread.1 - spread.0 > 0.2,
            "{name}: the texture hardly varies over the points ({spread:?})"
        );
        eprintln!("{name}: worst absolute error {worst:.2e}, values {spread:?}");
    }
}
