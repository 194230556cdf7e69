//! Scratch timing: prepares a scene file once, marches it N times, prints the median.
use nimbus_gpu::{device::Gpu, march};
use nimbus_scene::scene::{LoadedSource, SceneFile, SourceLoader, SourceRequest};
use std::path::Path;
use std::time::Instant;

struct NoFiles;
impl SourceLoader for NoFiles {
    fn load(&self, request: &SourceRequest<'_>) -> Result<LoadedSource, String> {
        Err(format!("{}: no files", request.path.display()))
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = Path::new(&args[1]);
    let text = std::fs::read_to_string(path).unwrap();
    let file = SceneFile::parse(&text, path).unwrap();
    let scene = file.resolve(path, &NoFiles).unwrap();
    let gpu = Gpu::new().unwrap();
    eprintln!("{}", gpu.describe());
    let start = Instant::now();
    let mut p = march::Prepared::new(&gpu, &scene).unwrap();
    eprintln!(
        "prepare {:.1} ms (shadows {:.1} ms)",
        start.elapsed().as_secs_f64() * 1e3,
        p.shadow_seconds * 1e3
    );
    let mut times = Vec::new();
    for i in 0..7 {
        let start = Instant::now();
        p.march(i).unwrap();
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    eprintln!(
        "march median {:.1} ms, min {:.1} ms",
        times[3] * 1e3,
        times[0] * 1e3
    );
    if let Some(out) = args.get(2) {
        let image = p.read(7).unwrap();
        let bytes: Vec<u8> = image
            .pixels
            .iter()
            .flat_map(|p| {
                p[..3]
                    .iter()
                    .map(|v| (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0) as u8)
                    .collect::<Vec<_>>()
            })
            .collect();
        let mut ppm = format!("P6\n{} {}\n255\n", image.width, image.height).into_bytes();
        ppm.extend(bytes);
        std::fs::write(out, ppm).unwrap();
    }
}
