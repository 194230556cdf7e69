// The exact light cache (nimbus_gpu::light_cache): one invocation per cache vertex of one layer
// (a receiving container and one light) marches the shadow ray from the vertex towards the light
// through every container that shadows the receiver from it, as the reference's
// Integrator::transmittance does from a sample, and stores the optical depth τ per channel.
//
// The cache is vertex-centred: a receiver of n voxels along an axis has n + 1 vertices at texture
// positions i / n, so it spans the container edge to edge and a sample at the lit face reads the
// optical depth at that face, not at the first voxel centre. The volume pass interpolates τ
// trilinearly and takes exp(−τ): for a homogeneous medium τ is linear along the light and the
// interpolation is exact, where interpolating the transmittance itself would darken every sample
// near the lit face of a dense cloud.
//
// The scene block ahead of this file defines the constant records C<i>, S<i>, K<i> and the glue
// `layer_tau(q)`: a switch on the pipeline-overridable LAYER that sums `caster_tau` over the
// layer's casters with constant records, so every shading branch folds away per pipeline.

struct CacheLayer {
    world_from_texture: mat4x4<f32>,
    // the receiver's voxels per axis (vertices: one more)
    resolution: vec3<u32>,
    // first z texel of this layer in the cache
    origin_z: u32,
}

@group(0) @binding(0) var<uniform> layer: CacheLayer;
@group(0) @binding(6) var light_cache: texture_storage_3d<rgba16float, write>;

@compute @workgroup_size(4, 4, 4)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id > layer.resolution) {
        return;
    }
    let u = vec3<f32>(id) / vec3<f32>(layer.resolution);
    let q = (layer.world_from_texture * vec4<f32>(u, 1.0)).xyz;
    let tau = min(layer_tau(q), vec3<f32>(TAU_CAP));
    textureStore(light_cache, vec3<u32>(id.xy, id.z + layer.origin_z), vec4<f32>(tau, 0.0));
}
