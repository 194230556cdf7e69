//! Loading a file for rendering: grids are mapped to nimbus roles by name and made dense in one
//! common box.
//!
//! Default names (case-insensitive): `density` → density; `temperature`, `heat` → temperature;
//! `fuel`, `flame`, `flames` → fuel; `vel`, `velocity`, `v` → velocity; `pressure` → pressure.
//! Other grids are ignored unless requested by name. When two grids map to one role, the one
//! named exactly like the role wins, else the first in the file.

use glam::{DMat4, DVec3, IVec3, UVec3};
use nimbus_scene::grid::{Grids, ScalarGrid};

use super::dense::{DEFAULT_MAX_DENSE_VOXELS, DenseGrid, Prepared};
use super::error::ErrorKind;
use super::file::VdbFile;

/// What a grid is used for in a nimbus container.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// Density.
    Density,
    /// Temperature.
    Temperature,
    /// Fuel.
    Fuel,
    /// Velocity (a vector grid).
    Velocity,
    /// Pressure.
    Pressure,
    /// Falloff (never mapped by default).
    Falloff,
}

impl Role {
    /// The role a grid name maps to by default.
    pub fn for_grid_name(name: &str) -> Option<Self> {
        Some(match name.to_ascii_lowercase().as_str() {
            "density" => Self::Density,
            "temperature" | "heat" => Self::Temperature,
            "fuel" | "flame" | "flames" => Self::Fuel,
            "vel" | "velocity" | "v" => Self::Velocity,
            "pressure" => Self::Pressure,
            _ => return None,
        })
    }

    /// The role's name (also its preferred grid name).
    pub fn name(self) -> &'static str {
        match self {
            Self::Density => "density",
            Self::Temperature => "temperature",
            Self::Fuel => "fuel",
            Self::Velocity => "velocity",
            Self::Pressure => "pressure",
            Self::Falloff => "falloff",
        }
    }
}

/// What [`load_volume`](super::load_volume) loads.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// Grids to use for a role by name (or unique name), e.g. `("smoke", Role::Density)`; these
    /// override the default name mapping for their role. The first entry for a role wins.
    pub names: Vec<(String, Role)>,
    /// Further scalar grids to load by name into [`DenseVolume::extra`].
    pub extra: Vec<String>,
    /// The most voxels the common dense box may have.
    pub max_dense_voxels: u64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            names: Vec::new(),
            extra: Vec::new(),
            max_dense_voxels: DEFAULT_MAX_DENSE_VOXELS,
        }
    }
}

/// A file's role grids, dense over one common index box.
#[derive(Clone, Debug)]
pub struct DenseVolume {
    /// Index coordinate of dense voxel (0, 0, 0).
    pub index_min: IVec3,
    /// Voxels per axis.
    pub resolution: UVec3,
    /// Index-to-world transform (voxel centres at integer index coordinates).
    pub index_to_world: DMat4,
    /// The role grids.
    pub grids: Grids,
    /// The extra grids requested by name.
    pub extra: Vec<(String, ScalarGrid)>,
    /// Which grid filled which role.
    pub sources: Vec<(Role, String)>,
}

impl DenseVolume {
    /// The map from nimbus texture space (the unit cube; voxel (i, j, k) centred at
    /// ((i + ½)/nx, …)) to world space.
    pub fn texture_to_world(&self) -> DMat4 {
        let res = self.resolution.as_dvec3();
        self.index_to_world
            * DMat4::from_translation(self.index_min.as_dvec3() - DVec3::splat(0.5))
            * DMat4::from_scale(res)
    }
}

impl VdbFile {
    /// Loads the role grids (and requested extras) densely in one box. Fails when a chosen grid
    /// is not a float fog volume of the right kind (scalar, or vector for velocity), when the
    /// density grid has no active voxels, when no grid maps to a role, or when the box is too big.
    pub fn load_volume(&self, options: &LoadOptions) -> super::Result<DenseVolume> {
        self.load_volume_inner(options)
            .map_err(|kind| super::Error::new(&self.path, kind))
    }

    fn load_volume_inner(&self, options: &LoadOptions) -> Result<DenseVolume, ErrorKind> {
        let mut chosen: Vec<(Role, &str)> = Vec::new();
        for (name, role) in &options.names {
            let grid = self.grid(name).ok_or_else(|| ErrorKind::NoSuchGrid {
                name: name.clone(),
                available: self.grid_names(),
            })?;
            if !chosen.iter().any(|(r, _)| r == role) {
                chosen.push((*role, &grid.unique_name));
            }
        }
        // Default mapping: exact role names before aliases, then file order.
        let mut candidates: Vec<(bool, usize, Role, &str)> = self
            .grids
            .iter()
            .enumerate()
            .filter_map(|(i, g)| {
                let role = Role::for_grid_name(&g.name)?;
                Some((
                    !g.name.eq_ignore_ascii_case(role.name()),
                    i,
                    role,
                    g.unique_name.as_str(),
                ))
            })
            .collect();
        candidates.sort_by_key(|&(alias, index, _, _)| (alias, index));
        for (_, _, role, name) in candidates {
            if !chosen.iter().any(|(r, n)| *r == role || *n == name) {
                chosen.push((role, name));
            }
        }
        if chosen.is_empty() && options.extra.is_empty() {
            // A file of one scalar grid with another name is rendered as density; a level set or
            // a point grid is then refused by `prepare` with a message that says what it is.
            match self.grids.as_slice() {
                [only] if !only.value_type.is_vector() => {
                    chosen.push((Role::Density, &only.unique_name))
                }
                _ => return Err(ErrorKind::NoRoleGrid(self.grid_names())),
            }
        }

        let mut prepared: Vec<Prepared<'_>> = Vec::new();
        for (role, name) in &chosen {
            let p = self.prepare(name)?;
            if p.desc.value_type.is_vector() != (*role == Role::Velocity) {
                return Err(ErrorKind::ValueType {
                    grid: p.desc.name.clone(),
                    found: p.desc.value_type.kind(),
                    expected: if *role == Role::Velocity {
                        "vec3"
                    } else {
                        "scalar"
                    },
                    purpose: role.name(),
                });
            }
            if *role == Role::Density && p.stats.active_voxels == 0 {
                return Err(ErrorKind::NoActiveVoxels(format!("`{}`", p.desc.name)));
            }
            prepared.push(p);
        }
        for name in &options.extra {
            let p = self.prepare(name)?;
            if p.desc.value_type.is_vector() {
                return Err(ErrorKind::ValueType {
                    grid: p.desc.name.clone(),
                    found: p.desc.value_type.kind(),
                    expected: "scalar",
                    purpose: "an extra grid",
                });
            }
            prepared.push(p);
        }

        let set = self.densify(&prepared, options.max_dense_voxels)?;
        let mut grids = Grids::default();
        let mut extra = Vec::new();
        let mut dense = set.grids.into_iter();
        for (role, name) in &chosen {
            let Some((_, grid)) = dense.next() else { break };
            match (role, grid) {
                (Role::Velocity, DenseGrid::Vector(v)) => grids.velocity = Some(v),
                (Role::Density, DenseGrid::Scalar(s)) => grids.density = Some(s),
                (Role::Temperature, DenseGrid::Scalar(s)) => grids.temperature = Some(s),
                (Role::Fuel, DenseGrid::Scalar(s)) => grids.fuel = Some(s),
                (Role::Pressure, DenseGrid::Scalar(s)) => grids.pressure = Some(s),
                (Role::Falloff, DenseGrid::Scalar(s)) => grids.falloff = Some(s),
                _ => {
                    return Err(ErrorKind::Corrupt(format!(
                        "grid `{name}` changed kind while loading"
                    )));
                }
            }
        }
        for (name, grid) in dense {
            if let DenseGrid::Scalar(s) = grid {
                extra.push((name, s));
            }
        }
        let sources = chosen
            .iter()
            .map(|(role, name)| {
                (
                    *role,
                    self.grid(name)
                        .map_or_else(|| (*name).to_owned(), |g| g.name.clone()),
                )
            })
            .collect();
        Ok(DenseVolume {
            index_min: set.index_min,
            resolution: set.resolution,
            index_to_world: set.index_to_world,
            grids,
            extra,
            sources,
        })
    }
}
