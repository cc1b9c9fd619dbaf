// BIRSM gather (thesis §3.6, eq. 3.6; docs/birsm.md "The method in short", step 5): per camera pixel at normalized position p with
// normal n, radiance albedo/π · E, times the `shadowed` mask when asked. Every volume is read
// with a tricubic B-spline (`fs_cubic`, `fs_cube_cubic`: smooth across slices, no bands) or
// trilinearly (`fs_trilinear`, `fs_cube_trilinear`: the thesis' interpolation between
// neighbouring slices, eq. 3.6).
// - Families (`fs_cubic`, `fs_trilinear`; without directional transfer): E = Σ_f w_f(n) · L_f(p),
//   w_f = max(0, -n·dir_f) (the thesis) or (1 - n·dir_f)/2 (a tilted plane under a uniform
//   hemisphere of light, the default receiver; see techniques/birsm), L_f from family f's light
//   volume converted to irradiance by the family's scale (1 / (texel area · RSM flux scale)).
// - Ambient cube (`fs_cube_*`; with directional transfer): group 1 holds the irradiance of the
//   six axis normals +X, -X, +Y, -Y, +Z, -Z (techniques/birsm/birsm_cube), and E = Σ_a n_a² · E_{sign(n_a)·a}(p):
//   one to three reads of one atlas texture (face 2a + s's N³ block at depth (2a + s)(N + 2P) + P,
//   P edge cells repeated on each side), the face chosen by arithmetic, not by a branch.
// Golden model: techniques/birsm/reference.rs `gather`.
// Prepended: shaders/fullscreen.wgsl, shaders/cubic.wgsl.

struct BirsmGatherParams {
    volume_min: vec4<f32>,
    volume_inv_size: vec4<f32>,
    // Irradiance per volume unit, for slices along x, y, z.
    family_scale: vec4<f32>,
    // shadowed: 1 = shadowed pixels only; hemisphere: receiver weight, 0 = cosine max(0, -n·d) (the thesis),
    // 1 = hemisphere (1 - n·d)/2; cube_pad: P, the ambient cube atlas's edge cells on each side of a
    // face's block (techniques/birsm/birsm_cube `CUBE_PAD`).
    shadowed: u32,
    hemisphere: u32,
    cube_pad: u32,
    unused: u32,
};

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var direct: texture_2d<f32>;
@group(0) @binding(4) var<storage, read> params: BirsmGatherParams;

// Families 2a + s: light travelling along +a (s = 0) or -a (s = 1) (`fs_trilinear`, `fs_cubic`).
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

// The ambient cube's atlas (`fs_cube_*`): the irradiance of normal +a (face 2a) or -a (2a + 1),
// world order (x, y, z), faces stacked along z.
@group(1) @binding(7) var cube_atlas: texture_3d<f32>;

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

// Where face `face`'s block of the atlas holds normalized position p. Along z the position is
// clamped to one cell beyond the grid (texel coordinate -1 ..= N), where every read — tricubic
// reaches two cells further — still lands on the block's repeated edge cells and so equals the
// clamp-to-edge read of a face of its own (techniques/birsm/reference.rs `gather`).
fn cube_coord(p: vec3<f32>, face: u32, dims: vec3<f32>) -> vec3<f32> {
    let n = dims.x;
    let pad = f32(params.cube_pad);
    let z = clamp(p.z * n, -0.5, n + 0.5) + pad + f32(face) * (n + 2.0 * pad);
    return vec3<f32>(p.xy, z / dims.z);
}

// The ambient cube's irradiance along axis a: normal component na, squared weight.
fn cube_axis(p: vec3<f32>, a: u32, na: f32, cubic: bool) -> vec3<f32> {
    if na * na < CUBE_MIN_WEIGHT {
        return vec3<f32>(0.0);
    }
    let dims = vec3<f32>(textureDimensions(cube_atlas));
    let c = cube_coord(p, 2u * a + select(0u, 1u, na < 0.0), dims);
    if cubic {
        return na * na * tricubic(cube_atlas, cubic_taps(c, dims));
    }
    return na * na * fetch(cube_atlas, c);
}

// Each entry point passes constants, which the compiler folds: no pipeline carries another's
// reads. The family and cube entry points bind different group-1 resources, so each calls its
// own shading function.
@fragment
fn fs_trilinear(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade_families(in, false);
}

@fragment
fn fs_cubic(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade_families(in, true);
}

@fragment
fn fs_cube_trilinear(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade_cube(in, false);
}

@fragment
fn fs_cube_cubic(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade_cube(in, true);
}

// The pixel's G-buffer: normalized volume position p, normal n, and albedo/π times the shadow
// mask (zero where nothing is to be lit).
struct Receiver {
    p: vec3<f32>,
    n: vec3<f32>,
    reflectance: vec3<f32>,
    lit: bool,
};

fn receiver(in: FullscreenOut) -> Receiver {
    let pixel = vec2<i32>(in.clip.xy);
    let position = textureLoad(gbuffer_position, pixel, 0);
    var r: Receiver;
    var mask = 1.0;
    if params.shadowed == 1u {
        mask = 1.0 - textureLoad(direct, pixel, 0).a;
    }
    r.lit = position.w != 0.0 && mask > 0.0;
    if !r.lit {
        return r;
    }
    r.n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    r.reflectance = textureLoad(gbuffer_albedo, pixel, 0).rgb * INV_PI * mask;
    r.p = (position.xyz - params.volume_min.xyz) * params.volume_inv_size.xyz;
    return r;
}

fn shade_cube(in: FullscreenOut, cubic: bool) -> vec4<f32> {
    let r = receiver(in);
    if !r.lit {
        return vec4<f32>(0.0);
    }
    let e = cube_axis(r.p, 0u, r.n.x, cubic) + cube_axis(r.p, 1u, r.n.y, cubic) + cube_axis(r.p, 2u, r.n.z, cubic);
    return vec4<f32>(r.reflectance * e, 1.0);
}

fn shade_families(in: FullscreenOut, cubic: bool) -> vec4<f32> {
    let r = receiver(in);
    if !r.lit {
        return vec4<f32>(0.0);
    }
    let n = r.n;
    // Slices along x read (y, z, x); along y (z, x, y); along z (x, y, z).
    let cx = r.p.yzx;
    let cy = r.p.zxy;
    let cz = r.p.xyz;
    // Weight of the families travelling along +x, +y, +z (index 0) and -x, -y, -z (index 1).
    var wp = max(-n, vec3<f32>(0.0));
    var wn = max(n, vec3<f32>(0.0));
    if params.hemisphere == 1u {
        wp = 0.5 * (vec3<f32>(1.0) - n);
        wn = 0.5 * (vec3<f32>(1.0) + n);
    }
    var e = params.family_scale.x * axis_light(volume_px, volume_nx, cx, wp.x, wn.x, cubic);
    e += params.family_scale.y * axis_light(volume_py, volume_ny, cy, wp.y, wn.y, cubic);
    e += params.family_scale.z * axis_light(volume_pz, volume_nz, cz, wp.z, wn.z, cubic);
    return vec4<f32>(r.reflectance * e, 1.0);
}
