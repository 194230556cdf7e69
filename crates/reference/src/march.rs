//! The integrator: one front-to-back march per camera ray through every container it crosses,
//! with exact shadow rays towards each light (docs/shading.md §integration).
//!
//! Per step the containers covering the point add their extinction and sources (one march, not
//! one per container). Emission is gathered exactly at every step. Light that needs a shadow ray is
//! first collected as candidates (step, container, light, weight); then either every candidate gets
//! its own shadow ray (`ShadowRays::All`, the plain quadrature, deterministic) or a few candidates
//! are drawn in proportion to their weight, stratified along the ray (`ShadowRays::PerRay(k)`), an
//! unbiased estimate of the same sum that costs k shadow rays instead of one per step. Averaged over
//! samples per pixel both converge to the same image.

use crate::sampler::Sampler;
use crate::surface::{Hit, Surfaces};
use crate::volume::{Sample, Volume};
use glam::Vec3;
use nimbus_scene::camera::Ray;
use nimbus_scene::light::{Incident, Light, LightKind, source_point};
use nimbus_scene::mesh::{SurfaceLight, shade};
use nimbus_scene::params::{self, ContainerParams, flags};
use nimbus_scene::shading::{T_MIN, integration_step};

/// Shadow transmittance below which a shadow ray stops (it can no longer matter).
const SHADOW_T_MIN: f32 = 1e-5;

/// How many shadow rays each camera ray traces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowRays {
    /// One per march step and light: the exact quadrature.
    All,
    /// This many per camera ray, drawn by weight: unbiased, much cheaper.
    PerRay(u32),
}

/// A ray's stretch through one container.
#[derive(Clone, Copy, Debug)]
struct Span {
    volume: usize,
    t0: f32,
    t1: f32,
    origin_u: Vec3,
    dir_u: Vec3,
    /// Local units per world unit along the ray.
    k: f32,
}

/// Light waiting for a shadow ray.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    point: Vec3,
    volume: usize,
    light: Option<usize>,
    weight: Vec3,
}

/// The ray's parameter interval inside the unit cube, for a ray `o + t·d` in texture space.
fn slab(o: Vec3, d: Vec3, t_max: f32) -> Option<(f32, f32)> {
    let inv = d.recip();
    let a = (Vec3::ZERO - o) * inv;
    let b = (Vec3::ONE - o) * inv;
    // 0·∞ = NaN on an axis-parallel ray on a face: max/min below drop NaNs
    let t0 = a.min(b).max_element().max(0.0);
    let t1 = a.max(b).min_element().min(t_max);
    (t0 < t1).then_some((t0, t1))
}

/// The scene as the integrator sees it.
pub struct Integrator<'a> {
    /// The containers.
    pub volumes: Vec<Volume<'a>>,
    /// The meshes, where the scene has any: a camera ray stops at the nearest one.
    pub surfaces: Option<Surfaces<'a>>,
    /// The scene's lights, resolved once through [`nimbus_scene::params::LightParams`] (as the GPU reads them) and
    /// turned back into the model type for the exact per-sample evaluation.
    pub lights: Vec<Light>,
    /// The containers' records (as [`params::shadows`] reads them).
    pub params: Vec<ContainerParams>,
    /// World march step = container step / this.
    pub step_scale: f32,
    /// Shadow-ray strategy.
    pub shadow_rays: ShadowRays,
}

/// Scratch space one thread reuses from ray to ray.
#[derive(Debug, Default)]
pub struct Scratch {
    spans: Vec<Span>,
    candidates: Vec<Candidate>,
    /// The containers' samples at the current step: (container, σ per world unit, sample).
    here: Vec<(usize, Vec3, Sample)>,
}

impl Integrator<'_> {
    fn spans(&self, ray: &Ray, spans: &mut Vec<Span>) {
        spans.clear();
        for (volume, v) in self.volumes.iter().enumerate() {
            let m = v.params.texture_from_world;
            let origin_u = m.transform_point3(ray.origin);
            let dir_u = m.transform_vector3(ray.direction);
            if let Some((t0, t1)) = slab(origin_u, dir_u, ray.t_far) {
                let k = (v.params.local_per_texture * dir_u).length();
                spans.push(Span {
                    volume,
                    t0,
                    t1,
                    origin_u,
                    dir_u,
                    k,
                });
            }
        }
    }

    /// Traces `ray`: the gathered colour and the transmittance per channel. Where it meets a
    /// surface the march stops there and the surface's radiance is added behind the fluid
    /// (I = C + T·I_surface, the paper's eq. 4); the surface is opaque, so nothing is left to
    /// see past it (transmittance 0).
    pub fn trace(
        &self,
        ray: &Ray,
        sampler: &mut Sampler,
        jitter: bool,
        scratch: &mut Scratch,
    ) -> (Vec3, Vec3) {
        let hit = self
            .surfaces
            .as_ref()
            .and_then(|s| s.hit(ray.origin, ray.direction, ray.t_far));
        let Some(hit) = hit else {
            return self.march(ray, None, sampler, jitter, scratch);
        };
        let clipped = Ray {
            t_far: hit.t,
            ..*ray
        };
        let (c, t) = self.march(&clipped, Some(hit.t), sampler, jitter, scratch);
        (
            c + t * self.surface_radiance(ray, &hit, sampler, jitter),
            Vec3::ZERO,
        )
    }

    /// The radiance a surface hit sends back along `ray`: its material lit by every light, each
    /// (where the light casts shadows) blocked by any mesh between and through the fluids that
    /// cast shadows, exactly.
    fn surface_radiance(&self, ray: &Ray, hit: &Hit, sampler: &mut Sampler, jitter: bool) -> Vec3 {
        let Some(surfaces) = &self.surfaces else {
            return Vec3::ZERO;
        };
        let mesh = &surfaces.meshes()[hit.mesh];
        let material = &mesh.material;
        let point = ray.origin + hit.t * ray.direction;
        let lights = self.lights.iter().enumerate().map(|(index, light)| {
            if mesh.unlit_by.contains(&index) {
                return SurfaceLight {
                    radiance: Vec3::ZERO,
                    to_light: None,
                };
            }
            let incident = light.incident(point);
            if light.kind == LightKind::Ambient {
                return SurfaceLight {
                    radiance: incident.radiance,
                    to_light: None,
                };
            }
            // the meshes first (a blocked light needs no march), then the fluids
            // (a light behind the surface adds nothing: no shadow ray toward it)
            let facing = if hit.normal.dot(ray.direction) > 0.0 {
                -hit.normal
            } else {
                hit.normal
            };
            let shadowed = light.shadows
                && mesh.receives_shadows
                && incident.radiance.max_element() > 0.0
                && facing.dot(incident.to_light) > 0.0;
            let seen = if shadowed {
                mesh_visibility(surfaces, light, point, sampler, jitter)
            } else {
                1.0
            };
            let shadow = if !shadowed {
                Vec3::ONE
            } else if seen == 0.0 {
                Vec3::ZERO
            } else {
                seen * self.transmittance_toward(
                    point,
                    incident.to_light,
                    incident.distance,
                    |caster| self.params[caster].has(flags::CASTS_SHADOWS),
                    sampler,
                    jitter,
                )
            };
            SurfaceLight {
                radiance: incident.radiance * light.shadowed(shadow),
                to_light: Some(incident.to_light),
            }
        });
        let lights: Vec<SurfaceLight> = lights.collect();
        shade(material, hit.tint, hit.normal, -ray.direction, lights)
    }

    /// Marches `ray` through the containers: the gathered colour and the transmittance. With
    /// `surface`, the march ends there exactly: the step that would cross it is cut to the
    /// stretch before it (sampled at that stretch's middle), so a surface inside a fluid sees
    /// just the fluid in front of it.
    fn march(
        &self,
        ray: &Ray,
        surface: Option<f32>,
        sampler: &mut Sampler,
        jitter: bool,
        scratch: &mut Scratch,
    ) -> (Vec3, Vec3) {
        let mut c_acc = Vec3::ZERO;
        let mut t_acc = Vec3::ONE;
        self.spans(ray, &mut scratch.spans);
        let spans = &scratch.spans;
        if spans.is_empty() {
            return (c_acc, t_acc);
        }
        let candidates = &mut scratch.candidates;
        candidates.clear();
        let here = &mut scratch.here;
        let delta = spans
            .iter()
            .map(|s| self.volumes[s.volume].params.step_local / s.k.max(1e-20))
            .fold(f32::INFINITY, f32::min)
            / self.step_scale;
        let t_end = spans.iter().map(|s| s.t1).fold(f32::NEG_INFINITY, f32::max);
        let offset = if jitter { sampler.uniform() } else { 0.5 };
        let t_start = spans.iter().map(|s| s.t0).fold(f32::INFINITY, f32::min);
        let mut t = t_start + offset * delta;
        // the stretch of the step that reaches the surface: [its start, the surface]
        let cut = |t: f32| -> Option<(f32, f32)> {
            let s = surface?;
            let a = (t - offset * delta).max(t_start);
            (t + (1.0 - offset) * delta > s && a < s).then_some((0.5 * (a + s), s - a))
        };

        loop {
            let stretch = cut(t);
            if t >= t_end && stretch.is_none() {
                break;
            }
            let (t_step, delta_step) = stretch.unwrap_or((t, delta));
            // Skip empty space (between containers, and bricks that hold no extinction: the
            // GPU's skipping, exact), staying on the step lattice, so the work a ray costs is
            // bounded by what it crosses that can hold extinction.
            let mut occupied = false;
            let mut next = f32::INFINITY;
            for s in spans {
                if s.t0 <= t_step && t_step < s.t1 {
                    let v = &self.volumes[s.volume];
                    let u = s.origin_u + t_step * s.dir_u;
                    if v.may_hold(u) {
                        occupied = true;
                        break;
                    }
                    next = next.min(v.brick_exit(s.origin_u, s.dir_u, u));
                } else if t_step < s.t0 {
                    next = next.min(s.t0);
                }
            }
            if !occupied {
                if !next.is_finite() {
                    break;
                }
                t += ((next - t) / delta).ceil().max(1.0) * delta;
                continue;
            }
            // Gather every container's extinction (per world unit) here.
            here.clear();
            let mut sigma_total = Vec3::ZERO;
            for s in spans.iter().filter(|s| s.t0 <= t_step && t_step < s.t1) {
                let sample = self.volumes[s.volume].sample(s.origin_u + t_step * s.dir_u);
                if sample.sigma != Vec3::ZERO {
                    let sigma_world = sample.sigma * s.k;
                    sigma_total += sigma_world;
                    here.push((s.volume, sigma_world, sample));
                }
            }
            if !here.is_empty() {
                let (weight, behind) = integration_step(t_acc, sigma_total, delta_step);
                let point = ray.origin + t_step * ray.direction;
                for &(volume, sigma_world, sample) in here.iter() {
                    // this container's share of the step's absorbed light: t_acc·(1 − T_i)·σ_c/σ
                    let share = Vec3::select(
                        sigma_total.cmpgt(Vec3::ZERO),
                        sigma_world / sigma_total,
                        Vec3::ZERO,
                    );
                    let w = weight * share;
                    c_acc += w * sample.emission;
                    let albedo_w = w * sample.color;
                    if albedo_w.max_element() > 0.0 {
                        c_acc += self.light_point(point, volume, albedo_w, candidates);
                    }
                }
                t_acc = behind;
                if t_acc.max_element() < T_MIN {
                    break;
                }
            }
            if delta_step < delta {
                break;
            }
            t += delta;
        }
        c_acc += self.shadowed_light(candidates, sampler, jitter);
        (c_acc, t_acc)
    }

    /// Light at `point` in `volume` for albedo weight `w`: unshadowed light is returned at once;
    /// shadowed light becomes candidates.
    fn light_point(
        &self,
        point: Vec3,
        volume: usize,
        w: Vec3,
        candidates: &mut Vec<Candidate>,
    ) -> Vec3 {
        let p = &self.volumes[volume].params;
        let mut direct = w * p.ambient;
        let mut add = |incident: Incident, light: Option<usize>, shadowable: bool| {
            let weight = w * incident.radiance;
            if weight.max_element() <= 0.0 {
                return;
            }
            if shadowable && self.casts_any(volume, light) {
                candidates.push(Candidate {
                    point,
                    volume,
                    light,
                    weight,
                });
            } else {
                direct += weight;
            }
        };
        if p.has(flags::BUILTIN_LIGHT) {
            let incident = Incident {
                radiance: p.builtin_light,
                to_light: p.builtin_light_dir,
                distance: f32::INFINITY,
            };
            add(incident, None, true);
        } else {
            let unlit = self.volumes[volume].unlit_by;
            for (index, light) in self.lights.iter().enumerate() {
                if unlit.contains(&index) {
                    continue;
                }
                let incident = light.incident(point);
                add(incident, Some(index), light.kind != LightKind::Ambient);
            }
        }
        direct
    }

    /// Whether any container, or a mesh, shadows `receiver` from `light` (`None`: the built-in
    /// light).
    fn casts_any(&self, receiver: usize, light: Option<usize>) -> bool {
        self.meshes_shadow(receiver, light)
            || (0..self.volumes.len()).any(|caster| self.casts(caster, receiver, light))
    }

    /// Whether the meshes that cast shadows shadow `receiver` from `light`
    /// (params::meshes_shadow), and there are such meshes.
    fn meshes_shadow(&self, receiver: usize, light: Option<usize>) -> bool {
        self.surfaces.as_ref().is_some_and(Surfaces::any_casts)
            && params::meshes_shadow(
                &self.params,
                receiver,
                light.map(|l| self.lights[l].shadows),
            )
    }

    /// Whether `caster` shadows `receiver` from `light`: a fluid shadows itself when
    /// self_shadowing is on, whatever the light (Maya's self-shadowing needs no shadow flag on the
    /// light); other fluids only from a real light whose `shadows` flag is on.
    fn casts(&self, caster: usize, receiver: usize, light: Option<usize>) -> bool {
        params::shadows(
            &self.params,
            caster,
            receiver,
            light.map(|l| self.lights[l].shadows),
        )
    }

    fn shadowed_light(
        &self,
        candidates: &[Candidate],
        sampler: &mut Sampler,
        jitter: bool,
    ) -> Vec3 {
        if candidates.is_empty() {
            return Vec3::ZERO;
        }
        match self.shadow_rays {
            ShadowRays::All => candidates
                .iter()
                .map(|c| c.weight * self.light_through(c, sampler, jitter))
                .sum(),
            ShadowRays::PerRay(k) => {
                let k = k.max(1);
                let total: f32 = candidates.iter().map(|c| c.weight.element_sum()).sum();
                if total <= 0.0 {
                    return Vec3::ZERO;
                }
                let mut sum = Vec3::ZERO;
                let (mut j, mut cdf) = (0, candidates[0].weight.element_sum());
                for stratum in 0..k {
                    let target = (stratum as f32 + sampler.uniform()) / k as f32 * total;
                    while cdf < target && j + 1 < candidates.len() {
                        j += 1;
                        cdf += candidates[j].weight.element_sum();
                    }
                    let c = &candidates[j];
                    // weight / probability, probability = weight_sum / total
                    let scale = total / (k as f32 * c.weight.element_sum());
                    sum += c.weight * scale * self.light_through(c, sampler, jitter);
                }
                sum
            }
        }
    }

    /// What of a candidate's light reaches its point: the transmittance, tinted by the light's
    /// shadowColor (Light::shadowed; the built-in light has none).
    fn light_through(&self, c: &Candidate, sampler: &mut Sampler, jitter: bool) -> Vec3 {
        let t = self.transmittance(c, sampler, jitter);
        match c.light {
            Some(l) => self.lights[l].shadowed(t),
            None => t,
        }
    }

    /// Transmittance from a candidate's point towards its light: 0 where a mesh that casts
    /// shadows is in the way, else through every container that shadows the candidate's
    /// container, extinction scaled by each caster's shadow_scale.
    fn transmittance(&self, c: &Candidate, sampler: &mut Sampler, jitter: bool) -> Vec3 {
        let (to_light, distance) = match c.light {
            None => (
                self.volumes[c.volume].params.builtin_light_dir,
                f32::INFINITY,
            ),
            Some(l) => {
                let i = self.lights[l].incident(c.point);
                (i.to_light, i.distance)
            }
        };
        let mut seen = 1.0;
        if let (Some(surfaces), Some(l)) = (&self.surfaces, c.light)
            && self.meshes_shadow(c.volume, c.light)
        {
            seen = mesh_visibility(surfaces, &self.lights[l], c.point, sampler, jitter);
            if seen == 0.0 {
                return Vec3::ZERO;
            }
        }
        seen * self.transmittance_toward(
            c.point,
            to_light,
            distance,
            |caster| self.casts(caster, c.volume, c.light),
            sampler,
            jitter,
        )
    }

    /// Transmittance from `point` along `to_light` for `distance` through every container
    /// `casts` names, extinction scaled by each caster's shadow_scale.
    fn transmittance_toward(
        &self,
        point: Vec3,
        to_light: Vec3,
        distance: f32,
        casts: impl Fn(usize) -> bool,
        sampler: &mut Sampler,
        jitter: bool,
    ) -> Vec3 {
        let mut tau = Vec3::ZERO;
        let tau_max = -SHADOW_T_MIN.ln();
        for (caster, v) in self.volumes.iter().enumerate() {
            if !casts(caster) {
                continue;
            }
            let m = v.params.texture_from_world;
            let (o, d) = (m.transform_point3(point), m.transform_vector3(to_light));
            let Some((s0, s1)) = slab(o, d, distance) else {
                continue;
            };
            let k = (v.params.local_per_texture * d).length();
            let delta = v.params.shadow_step_local / k.max(1e-20) / self.step_scale;
            let scale = v.params.shadow_scale * k * delta;
            let mut s = s0 + if jitter { sampler.uniform() } else { 0.5 } * delta;
            while s < s1 {
                let u = o + s * d;
                if !v.may_hold(u) {
                    s += ((v.brick_exit(o, d, u) - s) / delta).ceil().max(1.0) * delta;
                    continue;
                }
                tau += v.sigma(u) * scale;
                if tau.min_element() > tau_max {
                    return Vec3::ZERO;
                }
                s += delta;
            }
        }
        (-tau).exp()
    }
}

/// The fraction of `light`'s source that no mesh casting shadows hides from `point`: the
/// centre alone for a light without a size; else `shadow_rays` rays toward points spread over
/// it (Light::toward_source, light::source_point), each moved within its stratum at random
/// where the samples are jittered — the area light PCSS approximates. The fluids' shadow stays
/// toward the centre (docs/shading.md §shadows).
fn mesh_visibility(
    surfaces: &Surfaces<'_>,
    light: &Light,
    point: Vec3,
    sampler: &mut Sampler,
    jitter: bool,
) -> f32 {
    let n = if light.is_area() {
        light.shadow_rays
    } else {
        1
    };
    let seen = (0..n)
        .filter(|&i| {
            let u = (jitter && light.is_area()).then(|| [sampler.uniform(), sampler.uniform()]);
            let (dir, distance) = light.toward_source(point, source_point(i, n, u));
            !surfaces.occluded(point, dir, distance)
        })
        .count();
    seen as f32 / n as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_clips_to_the_unit_cube() {
        let (t0, t1) = slab(Vec3::new(-1.0, 0.5, 0.5), Vec3::X, 10.0).unwrap();
        assert!((t0 - 1.0).abs() < 1e-6 && (t1 - 2.0).abs() < 1e-6);
        // starting inside: t0 = 0
        let (t0, t1) = slab(Vec3::splat(0.5), Vec3::Y, 10.0).unwrap();
        assert!(t0 == 0.0 && (t1 - 0.5).abs() < 1e-6);
        assert!(slab(Vec3::new(-1.0, 2.0, 0.5), Vec3::X, 10.0).is_none());
        // stops at t_max
        assert_eq!(
            slab(Vec3::new(-1.0, 0.5, 0.5), Vec3::X, 1.5).unwrap().1,
            1.5
        );
    }
}
