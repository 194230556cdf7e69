//! Who shadows whom: for each receiving container and each light it sees, the containers that
//! shadow it from that light (params::shadows), and where that layer of the light cache lies.
//! Both ways of filling the cache (exact rays, Fourier opacity maps) and the glue that reads it
//! follow this plan.

use crate::layout::Layout;
use glam::UVec3;
use nimbus_scene::params::{self, flags};

/// A light as a receiver sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightRef {
    /// The container's built-in light (real_lights off).
    Builtin,
    /// The scene's light with this index.
    Scene(usize),
}

/// Per container, each light it sees and the first z texel of its transmittance layer in the
/// light cache (`None`: nothing shadows it from that light).
pub type Layers = Vec<Vec<(LightRef, Option<u32>)>>;

/// The light cache on the GPU and its layers.
pub struct LightCache {
    /// The cache texture (rgba16float optical depths, each layer a receiver's vertices, layers
    /// stacked along z).
    pub view: wgpu::TextureView,
    /// Which layer holds what.
    pub layers: Layers,
    /// Seconds spent recording the passes, which is where their pipelines compile.
    pub compile_seconds: f64,
}

/// One layer of the light cache: a receiver, one light, the containers that shadow the receiver
/// from it, and where the layer starts.
pub(crate) struct Bake {
    pub receiver: usize,
    pub light: LightRef,
    pub casters: Vec<usize>,
    /// Whether the meshes shadow the receiver from the light (params::meshes_shadow).
    pub meshes: bool,
    /// First z texel of the layer in the cache (a layer is the receiver's cache cells + 1 deep: cache_rules).
    pub origin_z: u32,
}

/// Who shadows whom: the cache layers and, per layer, its receiver, light and casters.
pub(crate) struct Plan {
    pub layers: Layers,
    pub bakes: Vec<Bake>,
}

impl Plan {
    pub fn new(up: &Layout) -> Self {
        let n = up.params.len();
        let mut layers: Layers = vec![Vec::new(); n];
        let mut bakes = Vec::new();
        let mut origin_z = 0u32;
        for (i, p) in up.params.iter().enumerate() {
            let seen: Vec<(LightRef, Option<bool>)> = if p.has(flags::BUILTIN_LIGHT) {
                vec![(LightRef::Builtin, None)]
            } else {
                up.lights
                    .iter()
                    .enumerate()
                    // a light not linked to the container does not light it
                    .filter(|(j, _)| !up.unlit[i].contains(j))
                    .map(|(j, l)| (LightRef::Scene(j), Some(l.shadows != 0)))
                    .collect()
            };
            for (light, shadow_flag) in seen {
                let ambient = matches!(light, LightRef::Scene(j) if up.lights[j].kind == 3);
                let casters: Vec<usize> = (0..n)
                    .filter(|&c| !ambient && params::shadows(&up.params, c, i, shadow_flag))
                    .filter(|&c| up.params[c].shadow_scale > 0.0)
                    .collect();
                let meshes = !ambient
                    && up.mesh_casters
                    && params::meshes_shadow(&up.params, i, shadow_flag);
                if casters.is_empty() && !meshes {
                    layers[i].push((light, None));
                } else {
                    layers[i].push((light, Some(origin_z)));
                    bakes.push(Bake {
                        receiver: i,
                        light,
                        casters,
                        meshes,
                        origin_z,
                    });
                    origin_z = origin_z.saturating_add(up.cache_cells[i].z + 1);
                }
            }
        }
        Self { layers, bakes }
    }

    /// The cache texture's size: every layer's vertices (cache cells + 1 per axis), stacked along z.
    pub fn cache_size(&self, up: &Layout) -> UVec3 {
        self.bakes.iter().fold(UVec3::ONE, |size, b| {
            let v = up.cache_cells[b.receiver] + 1;
            size.max(v).with_z(b.origin_z + v.z)
        })
    }
}
