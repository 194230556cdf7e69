// The shading model's pure functions (docs/shading.md), each mirroring the function of the same
// name in nimbus_scene::shading; crates/gpu/tests/agreement.rs evaluates both at 10⁴ points.
// Constants (T_MIN, BIAS_LIMIT, INPUT_*, DROPOFF_*, ...) come from the prelude Rust emits.
// No entry points.

// Grid values at one sample, already scaled (mirrors shading::GridValues).
struct GridValues {
    density: f32,
    temperature: f32,
    fuel: f32,
    pressure: f32,
    speed: f32,
}

// mirrors nimbus_scene::shading::input_value (docs/shading.md §inputs)
fn input_value(input: u32, u: vec3<f32>, g: GridValues) -> f32 {
    switch input {
        case INPUT_CONSTANT: { return 1.0; }
        case INPUT_X_GRADIENT: { return 1.0 - u.x; }
        case INPUT_Y_GRADIENT: { return 1.0 - u.y; }
        case INPUT_Z_GRADIENT: { return 1.0 - u.z; }
        case INPUT_CENTER_GRADIENT: { return 1.0 - SQRT_2 * length(u - 0.5); }
        case INPUT_DENSITY: { return g.density; }
        case INPUT_TEMPERATURE: { return g.temperature; }
        case INPUT_FUEL: { return g.fuel; }
        case INPUT_PRESSURE: { return g.pressure; }
        case INPUT_SPEED: { return 1.0 - 1.0 / (1.0 + g.speed); }
        case INPUT_DENSITY_AND_FUEL: { return g.density + g.fuel; }
        default: { return 0.0; }
    }
}

// mirrors nimbus_scene::shading::input_bias (docs/shading.md §inputs)
fn input_bias(x: f32, bias: f32) -> f32 {
    let b = clamp(bias, -BIAS_LIMIT, BIAS_LIMIT);
    if b == 0.0 {
        return max(x, 0.0);
    }
    let base = max(x, 0.0);
    if base == 0.0 {
        return 0.0;
    }
    return pow(base, (1.0 - b) / (1.0 + b));
}

// mirrors nimbus_scene::shading::soft_edge (docs/shading.md §dropoff)
fn soft_edge(d: f32, edge: f32) -> f32 {
    if edge <= 0.0 {
        return select(0.0, 1.0, d > 0.0);
    }
    let t = clamp(d / edge, 0.0, 1.0);
    return 0.5 * sin(PI * (t - 0.5)) + 0.5;
}

// mirrors the private linear_edge of nimbus_scene::shading (the gradient dropoffs)
fn linear_edge(d: f32, edge: f32) -> f32 {
    if edge <= 0.0 {
        return select(0.0, 1.0, d > 0.0);
    }
    return clamp(d / edge, 0.0, 1.0);
}

// mirrors nimbus_scene::shading::dropoff (docs/shading.md §dropoff)
fn dropoff(u: vec3<f32>, shape: u32, edge: f32, falloff: f32) -> f32 {
    let c = 2.0 * u - 1.0;
    let radial = sqrt(c.x * c.x + c.y * c.y);
    switch shape {
        case DROPOFF_OFF: { return 1.0; }
        case DROPOFF_SPHERE: { return soft_edge(1.0 - length(c), edge); }
        case DROPOFF_CUBE: {
            return soft_edge(1.0 - abs(c.x), edge) * soft_edge(1.0 - abs(c.y), edge) * soft_edge(1.0 - abs(c.z), edge);
        }
        case DROPOFF_CONE: { return soft_edge(abs(c.z + 1.0) - 2.0 * radial, edge); }
        case DROPOFF_DOUBLE_CONE: { return soft_edge(abs(c.z) - 2.0 * radial, edge); }
        case DROPOFF_X_GRADIENT: { return linear_edge(1.0 - u.x, edge); }
        case DROPOFF_Y_GRADIENT: { return linear_edge(1.0 - u.y, edge); }
        case DROPOFF_Z_GRADIENT: { return linear_edge(1.0 - u.z, edge); }
        case DROPOFF_NEG_X_GRADIENT: { return linear_edge(u.x, edge); }
        case DROPOFF_NEG_Y_GRADIENT: { return linear_edge(u.y, edge); }
        case DROPOFF_NEG_Z_GRADIENT: { return linear_edge(u.z, edge); }
        case DROPOFF_USE_FALLOFF_GRID: {
            let e = clamp(edge, 0.0, 0.999);
            let f = max(falloff, 0.0);
            if f == 0.0 {
                return select(0.0, 1.0, e == 0.0);
            }
            return pow(f, e / (1.0 - e));
        }
        default: { return 1.0; }
    }
}

// mirrors nimbus_scene::shading::decay_factor (docs/shading.md §lights)
fn decay_factor(d: f32, n: u32) -> f32 {
    let x = max(d, DECAY_MIN_DISTANCE);
    var v = 1.0;
    for (var i = 0u; i < n; i++) {
        v /= x;
    }
    return v;
}

// mirrors nimbus_scene::shading::spot_factor (docs/shading.md §lights)
fn spot_factor(cos_theta: f32, cone_angle: f32, penumbra_angle: f32, spot_dropoff: f32) -> f32 {
    if cos_theta <= 0.0 {
        return 0.0;
    }
    let theta = acos(min(cos_theta, 1.0));
    let half_angle = 0.5 * cone_angle;
    let inner = half_angle + min(penumbra_angle, 0.0);
    let outer = half_angle + max(penumbra_angle, 0.0);
    var edge = 0.0;
    if theta <= inner {
        edge = 1.0;
    } else if theta < outer {
        edge = (outer - theta) / (outer - inner);
    }
    return edge * pow(cos_theta, max(spot_dropoff, 0.0));
}

fn hash(x: u32) -> u32 {
    // lowbias32, as nimbus_scene::generate::lowbias32
    var h = x;
    h ^= h >> 16u;
    h *= 0x7feb352du;
    h ^= h >> 15u;
    h *= 0x846ca68bu;
    h ^= h >> 16u;
    return h;
}

/// A hash of world point `q`'s bits (a per-point key for sample rotations and strata).
fn point_hash(q: vec3<f32>) -> u32 {
    return hash(bitcast<u32>(q.x) ^ hash(bitcast<u32>(q.y) ^ hash(bitcast<u32>(q.z))));
}

// mirrors nimbus_scene::shading::integration_step: (the sources' weight T_acc(1 − e^−σΔ), the
// transmittance behind the segment)
struct Step {
    weight: vec3<f32>,
    behind: vec3<f32>,
}

fn integration_step(t_acc: vec3<f32>, sigma: vec3<f32>, delta: f32) -> Step {
    let one_minus_t = vec3<f32>(1.0) - exp(-sigma * delta);
    return Step(t_acc * one_minus_t, t_acc * (vec3<f32>(1.0) - one_minus_t));
}
