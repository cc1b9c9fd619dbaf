// BIRSM gather (thesis §3.6, eq. 3.6; SPEC §2.6): per camera pixel at normalized position p with
// normal n, E = Σ_f w_f(n) · L_f(p), w_f = max(0, -n·dir_f) (the thesis) or (1 - n·dir_f)/2 (a
// tilted plane under a uniform hemisphere of light, the default; see techniques/birsm), L_f read
// from family f's light volume with a tricubic B-spline (the default: smooth across slices, no
// bands) or trilinearly (the thesis' interpolation between neighbouring slices, eq. 3.6),
// converted to irradiance by
// the family's scale (1 / (texel area · RSM flux scale)). Radiance albedo/π · E, times the
// `shadowed` mask when asked. With DIRECTIONAL the weight is techniques/birsm/mod.rs
// `directional_weight`: the mean source point p̄ = M1 / L (moment volume, same filter) and the
// sources' in-plane variance σ² (the flux volume's alpha over its L) give
//     w = κ · max(0, -n·r̂) / max(dir·r̂, 0.17) + (1 - κ) · w_receiver,
// r = x - p̄ in moment space, κ = 1 / (1 + 0.53·√s + 0.76·s), s = σ² / |r|².
// Golden model: techniques/birsm/reference.rs `gather`.
// Prepended: shaders/fullscreen.wgsl, shaders/cubic.wgsl.

override DIRECTIONAL: bool = false;

struct BirsmGatherParams {
    volume_min: vec4<f32>,
    volume_inv_size: vec4<f32>,
    // Irradiance per volume unit, for slices along x, y, z.
    family_scale: vec4<f32>,
    // x: 1 = shadowed pixels only; y: receiver weight, 0 = cosine max(0, -n·d) (the thesis),
    // 1 = hemisphere (1 - n·d)/2. The filter is the entry point: fs_cubic or fs_trilinear.
    config: vec4<u32>,
    // xyz: moment-space aspect (size / max size).
    aspect: vec4<f32>,
};

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var direct: texture_2d<f32>;
@group(0) @binding(4) var<storage, read> params: BirsmGatherParams;

// Families 2a + s: light travelling along +a (s = 0) or -a (s = 1).
@group(1) @binding(0) var volume_px: texture_3d<f32>;
@group(1) @binding(1) var volume_nx: texture_3d<f32>;
@group(1) @binding(2) var volume_py: texture_3d<f32>;
@group(1) @binding(3) var volume_ny: texture_3d<f32>;
@group(1) @binding(4) var volume_pz: texture_3d<f32>;
@group(1) @binding(5) var volume_nz: texture_3d<f32>;
// Their moments (Σ L·q, L), read only with DIRECTIONAL.
@group(1) @binding(7) var moments_px: texture_3d<f32>;
@group(1) @binding(8) var moments_nx: texture_3d<f32>;
@group(1) @binding(9) var moments_py: texture_3d<f32>;
@group(1) @binding(10) var moments_ny: texture_3d<f32>;
@group(1) @binding(11) var moments_pz: texture_3d<f32>;
@group(1) @binding(12) var moments_nz: texture_3d<f32>;

const INV_PI: f32 = 0.31830988618379067;

// The volumes are read with the sampler's trilinear filtering (clamp-to-edge): one sample
// instead of eight texel loads per family (eight samples instead of 64 loads for the cubic).
@group(1) @binding(6) var volume_sampler: sampler;

fn fetch(volume: texture_3d<f32>, c: vec3<f32>) -> vec4<f32> {
    return textureSampleLevel(volume, volume_sampler, c, 0.0);
}

fn tricubic(volume: texture_3d<f32>, t: CubicTaps) -> vec4<f32> {
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < 8u; i++) {
        sum += cubic_weight(t, i) * fetch(volume, cubic_corner(t, i));
    }
    return sum;
}


// techniques/birsm/mod.rs `MIN_AXIS_COSINE`, `SPREAD_SQRT`, `SPREAD_LINEAR`.
const MIN_AXIS_COSINE: f32 = 0.17;
const SPREAD_SQRT: f32 = 0.53;
const SPREAD_LINEAR: f32 = 0.76;

// techniques/birsm/mod.rs `directional_weight`.
fn directional_weight(n: vec3<f32>, dir: vec3<f32>, to_receiver: vec3<f32>, spread: f32, fallback: f32) -> f32 {
    let len2 = dot(to_receiver, to_receiver);
    if len2 <= 0.0 {
        return fallback;
    }
    let r = to_receiver / sqrt(len2);
    let s = max(spread, 0.0) / len2;
    let kappa = 1.0 / (1.0 + SPREAD_SQRT * sqrt(s) + SPREAD_LINEAR * s);
    let point = max(-dot(n, r), 0.0) / max(dot(dir, r), MIN_AXIS_COSINE);
    return kappa * point + (1.0 - kappa) * fallback;
}

// The irradiance (in volume units) of one family at volume coordinate c (texture order), for
// a receiver at moment-space position q with normal n; `fallback` is its receiver weight.
fn family_light(
    volume: texture_3d<f32>,
    moments: texture_3d<f32>,
    c: vec3<f32>,
    q: vec3<f32>,
    n: vec3<f32>,
    dir: vec3<f32>,
    fallback: f32,
    cubic: bool,
) -> vec3<f32> {
    if !DIRECTIONAL && fallback <= 0.0 {
        return vec3<f32>(0.0);
    }
    // The moments are read with the same filter as the flux (a trilinear ratio would kink at
    // every texel centre: slice bands again).
    var l: vec4<f32>;
    var m: vec4<f32>;
    if cubic {
        let t = cubic_taps(c, vec3<f32>(textureDimensions(volume)));
        l = tricubic(volume, t);
        if DIRECTIONAL {
            m = tricubic(moments, t);
        }
    } else {
        l = fetch(volume, c);
        if DIRECTIONAL {
            m = fetch(moments, c);
        }
    }
    var w = fallback;
    if DIRECTIONAL {
        let lum = l.r + l.g + l.b;
        if m.w > 0.0 && lum > 0.0 {
            w = directional_weight(n, dir, q - m.xyz / m.w, l.a / lum, fallback);
        }
    }
    return w * l.rgb;
}

// Each entry point passes a constant `cubic`, which the compiler folds: neither pipeline carries
// the other's reads.
@fragment
fn fs_trilinear(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade(in, false);
}

@fragment
fn fs_cubic(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade(in, true);
}

fn shade(in: FullscreenOut, cubic: bool) -> vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let position = textureLoad(gbuffer_position, pixel, 0);
    var mask = 1.0;
    if params.config.x == 1u {
        mask = 1.0 - textureLoad(direct, pixel, 0).a;
    }
    if position.w == 0.0 || mask <= 0.0 {
        return vec4<f32>(0.0);
    }
    let n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    let albedo = textureLoad(gbuffer_albedo, pixel, 0).rgb;
    let p = (position.xyz - params.volume_min.xyz) * params.volume_inv_size.xyz;
    // Slices along x read (y, z, x); along y (z, x, y); along z (x, y, z).
    let cx = p.yzx;
    let cy = p.zxy;
    let cz = p.xyz;
    // Weight of the families travelling along +x, +y, +z (index 0) and -x, -y, -z (index 1).
    var wp = max(-n, vec3<f32>(0.0));
    var wn = max(n, vec3<f32>(0.0));
    if params.config.y == 1u {
        wp = 0.5 * (vec3<f32>(1.0) - n);
        wn = 0.5 * (vec3<f32>(1.0) + n);
    }
    let q = (p - vec3<f32>(0.5)) * params.aspect.xyz;
    let x = vec3<f32>(1.0, 0.0, 0.0);
    let y = vec3<f32>(0.0, 1.0, 0.0);
    let z = vec3<f32>(0.0, 0.0, 1.0);
    var lx = family_light(volume_px, moments_px, cx, q, n, x, wp.x, cubic);
    lx += family_light(volume_nx, moments_nx, cx, q, n, -x, wn.x, cubic);
    var ly = family_light(volume_py, moments_py, cy, q, n, y, wp.y, cubic);
    ly += family_light(volume_ny, moments_ny, cy, q, n, -y, wn.y, cubic);
    var lz = family_light(volume_pz, moments_pz, cz, q, n, z, wp.z, cubic);
    lz += family_light(volume_nz, moments_nz, cz, q, n, -z, wn.z, cubic);
    let e = params.family_scale.x * lx + params.family_scale.y * ly + params.family_scale.z * lz;
    return vec4<f32>(albedo * INV_PI * e * mask, 1.0);
}
