//! A fluid's stored contents made into grids, with notes on what was used.

use super::*;

#[derive(Default)]
pub(super) struct ContentNotes {
    /// Report lines of grid values to mark not parsed, with why.
    pub(super) grid_errors: Vec<(usize, String)>,
    /// Channels without values, for the contents line.
    pub(super) missing: Vec<String>,
}

pub(super) enum GridOut {
    Scalar(ScalarGrid),
    Vector(VectorGrid),
}

pub(super) fn grid_from_values(
    g: &GridValues,
    resolution: UVec3,
    voxels: u64,
) -> Result<GridOut, String> {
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
