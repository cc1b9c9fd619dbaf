// BIRSM gather (thesis §3.6, eq. 3.6; SPEC §2.6): per camera pixel at normalized position p with
// normal n, radiance albedo/π · E, times the `shadowed` mask when asked. Every volume is read
// with a tricubic B-spline (`fs_cubic`, `fs_cube_cubic`: smooth across slices, no bands) or
// trilinearly (`fs_trilinear`, `fs_cube_trilinear`: the thesis' interpolation between
// neighbouring slices, eq. 3.6).
// - Families (`fs_cubic`, `fs_trilinear`; without directional transfer): E = Σ_f w_f(n) · L_f(p),
//   w_f = max(0, -n·dir_f) (the thesis) or (1 - n·dir_f)/2 (a tilted plane under a uniform
//   hemisphere of light, the default receiver; see techniques/birsm), L_f from family f's light
//   volume converted to irradiance by the family's scale (1 / (texel area · RSM flux scale)).
// - Ambient cube (`fs_cube_*`; with directional transfer): group 1 holds the irradiance of the
//   six axis normals +X, -X, +Y, -Y, +Z, -Z (passes/birsm_cube), and E = Σ_a n_a² · E_{sign(n_a)·a}(p):
//   one to three reads.
// Golden model: techniques/birsm/reference.rs `gather`.
// Prepended: shaders/fullscreen.wgsl, shaders/cubic.wgsl.

struct BirsmGatherParams {
    volume_min: vec4<f32>,
    volume_inv_size: vec4<f32>,
    // Irradiance per volume unit, for slices along x, y, z.
    family_scale: vec4<f32>,
    // x: 1 = shadowed pixels only; y: receiver weight, 0 = cosine max(0, -n·d) (the thesis),
    // 1 = hemisphere (1 - n·d)/2.
    config: vec4<u32>,
};

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var direct: texture_2d<f32>;
@group(0) @binding(4) var<storage, read> params: BirsmGatherParams;

// Families 2a + s: light travelling along +a (s = 0) or -a (s = 1); in the ambient-cube entry
// points, the irradiance of normal +a (s = 0) or -a (s = 1), world order (x, y, z).
@group(1) @binding(0) var volume_px: texture_3d<f32>;
@group(1) @binding(1) var volume_nx: texture_3d<f32>;
@group(1) @binding(2) var volume_py: texture_3d<f32>;
@group(1) @binding(3) var volume_ny: texture_3d<f32>;
@group(1) @binding(4) var volume_pz: texture_3d<f32>;
@group(1) @binding(5) var volume_nz: texture_3d<f32>;

const INV_PI: f32 = 0.31830988618379067;

// The volumes are read with the sampler's trilinear filtering (clamp-to-edge): one sample
// instead of eight texel loads per volume (eight samples instead of 64 loads for the cubic).
@group(1) @binding(6) var volume_sampler: sampler;

fn fetch(volume: texture_3d<f32>, c: vec3<f32>) -> vec3<f32> {
    return textureSampleLevel(volume, volume_sampler, c, 0.0).rgb;
}

fn tricubic(volume: texture_3d<f32>, t: CubicTaps) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < 8u; i++) {
        sum += cubic_weight(t, i) * fetch(volume, cubic_corner(t, i));
    }
    return sum;
}

fn read_volume(volume: texture_3d<f32>, c: vec3<f32>, cubic: bool) -> vec3<f32> {
    if cubic {
        return tricubic(volume, cubic_taps(c, vec3<f32>(textureDimensions(volume))));
    }
    return fetch(volume, c);
}

// The light of the two families along one axis at volume coordinate c (texture order), with
// weights wp (travelling +a) and wn (-a); a family of weight 0 is not read.
fn axis_light(vp: texture_3d<f32>, vn: texture_3d<f32>, c: vec3<f32>, wp: f32, wn: f32, cubic: bool) -> vec3<f32> {
    var l = vec3<f32>(0.0);
    if cubic {
        let t = cubic_taps(c, vec3<f32>(textureDimensions(vp)));
        if wp > 0.0 {
            l += wp * tricubic(vp, t);
        }
        if wn > 0.0 {
            l += wn * tricubic(vn, t);
        }
    } else {
        if wp > 0.0 {
            l += wp * fetch(vp, c);
        }
        if wn > 0.0 {
            l += wn * fetch(vn, c);
        }
    }
    return l;
}

// Normal components whose square is below this are not read (≤ 0.1 % of the light): G-buffer
// normals of axis-aligned faces are off by rounding, which would otherwise read all three axes.
// techniques/birsm/reference.rs `CUBE_MIN_WEIGHT`.
const CUBE_MIN_WEIGHT: f32 = 1e-3;

// The ambient cube's irradiance along one axis: normal component na, squared weight.
fn cube_axis(vp: texture_3d<f32>, vn: texture_3d<f32>, p: vec3<f32>, na: f32, cubic: bool) -> vec3<f32> {
    if na * na < CUBE_MIN_WEIGHT {
        return vec3<f32>(0.0);
    }
    if na > 0.0 {
        return na * na * read_volume(vp, p, cubic);
    }
    return na * na * read_volume(vn, p, cubic);
}

// Each entry point passes constants, which the compiler folds: no pipeline carries another's
// reads.
@fragment
fn fs_trilinear(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade(in, false, false);
}

@fragment
fn fs_cubic(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade(in, true, false);
}

@fragment
fn fs_cube_trilinear(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade(in, false, true);
}

@fragment
fn fs_cube_cubic(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade(in, true, true);
}

fn shade(in: FullscreenOut, cubic: bool, cube: bool) -> vec4<f32> {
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
    var e = vec3<f32>(0.0);
    if cube {
        e += cube_axis(volume_px, volume_nx, p, n.x, cubic);
        e += cube_axis(volume_py, volume_ny, p, n.y, cubic);
        e += cube_axis(volume_pz, volume_nz, p, n.z, cubic);
    } else {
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
        e += params.family_scale.x * axis_light(volume_px, volume_nx, cx, wp.x, wn.x, cubic);
        e += params.family_scale.y * axis_light(volume_py, volume_ny, cy, wp.y, wn.y, cubic);
        e += params.family_scale.z * axis_light(volume_pz, volume_nz, cz, wp.z, wn.z, cubic);
    }
    return vec4<f32>(albedo * INV_PI * e * mask, 1.0);
}
