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
//   one to three reads of one atlas texture (shaders/ambient_cube.wgsl).
// Golden model: techniques/birsm/reference.rs `gather`.
// Prepended: shaders/fullscreen.wgsl, shaders/cubic.wgsl, shaders/ambient_cube.wgsl.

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
    // xyz: the camera's position; w: a pixel's footprint per unit of distance, 2·tan(fov_y/2) /
    // height (the half-resolution upsample's plane tolerance).
    camera: vec4<f32>,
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
    return sample_tricubic(volume, volume_sampler, t);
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

// Each entry point passes constants, which the compiler folds: no pipeline carries another's
// reads. The family and cube entry points bind different group-1 resources, so each calls its
// own shading function. The `_half` ones shade one pixel of each 2 × 2 block (its top-left)
// into a half-resolution target, writing irradiance E (alpha 1 on geometry) for `fs_upsample`.
@fragment
fn fs_trilinear(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade_families(in, false, false);
}

@fragment
fn fs_cubic(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade_families(in, true, false);
}

@fragment
fn fs_cube_trilinear(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade_cube(in, false, false);
}

@fragment
fn fs_cube_cubic(in: FullscreenOut) -> @location(0) vec4<f32> {
    return shade_cube(in, true, false);
}

@fragment
fn fs_half_trilinear(in: FullscreenOut) -> HalfOut {
    return HalfOut(shade_families(in, false, true), sample_plane(in));
}

@fragment
fn fs_half_cubic(in: FullscreenOut) -> HalfOut {
    return HalfOut(shade_families(in, true, true), sample_plane(in));
}

@fragment
fn fs_cube_half_trilinear(in: FullscreenOut) -> HalfOut {
    return HalfOut(shade_cube(in, false, true), sample_plane(in));
}

@fragment
fn fs_cube_half_cubic(in: FullscreenOut) -> HalfOut {
    return HalfOut(shade_cube(in, true, true), sample_plane(in));
}

// What a half-resolution sample writes: irradiance E (alpha 1 on geometry) and the plane of its
// surface, unit normal n_s and n_s·x_s, which the upsample tests every pixel against.
struct HalfOut {
    @location(0) irradiance: vec4<f32>,
    @location(1) plane: vec4<f32>,
};

fn sample_plane(in: FullscreenOut) -> vec4<f32> {
    let pixel = min(2 * vec2<i32>(in.clip.xy), vec2<i32>(textureDimensions(gbuffer_position)) - 1);
    let n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    return vec4<f32>(n, dot(n, textureLoad(gbuffer_position, pixel, 0).xyz));
}

// The pixel's G-buffer: normalized volume position p, normal n, and albedo/π times the shadow
// mask (zero where nothing is to be lit). At half resolution (`half`) the block's top-left
// pixel, unmasked and without albedo: the upsample applies both at every pixel.
struct Receiver {
    p: vec3<f32>,
    n: vec3<f32>,
    reflectance: vec3<f32>,
    lit: bool,
};

fn receiver(in: FullscreenOut, half: bool) -> Receiver {
    var pixel = vec2<i32>(in.clip.xy);
    if half {
        pixel = min(2 * pixel, vec2<i32>(textureDimensions(gbuffer_position)) - 1);
    }
    let position = textureLoad(gbuffer_position, pixel, 0);
    var r: Receiver;
    var mask = 1.0;
    if params.shadowed == 1u && !half {
        mask = 1.0 - textureLoad(direct, pixel, 0).a;
    }
    r.lit = position.w != 0.0 && mask > 0.0;
    if !r.lit {
        return r;
    }
    r.n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    r.reflectance = vec3<f32>(1.0);
    if !half {
        r.reflectance = textureLoad(gbuffer_albedo, pixel, 0).rgb * INV_PI * mask;
    }
    r.p = (position.xyz - params.volume_min.xyz) * params.volume_inv_size.xyz;
    return r;
}

fn shade_cube(in: FullscreenOut, cubic: bool, half: bool) -> vec4<f32> {
    let r = receiver(in, half);
    if !r.lit {
        return vec4<f32>(0.0);
    }
    let e = cube_irradiance(cube_atlas, volume_sampler, r.p, r.n, params.cube_pad, cubic);
    return vec4<f32>(r.reflectance * e, 1.0);
}

fn shade_families(in: FullscreenOut, cubic: bool, half: bool) -> vec4<f32> {
    let r = receiver(in, half);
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

// The half-resolution samples (`fs_*_half`): texel (i, j) was shaded at pixel (2i, 2j).
@group(1) @binding(8) var half_irradiance: texture_2d<f32>;
@group(1) @binding(9) var half_plane: texture_2d<f32>;

// Half-resolution upsample: each pixel takes the half-resolution samples around it with the
// weights of a quadratic B-spline over the sample grid (3 × 3 taps; per axis (1/8, 3/4, 1/8) on
// a sample's own pixel, (1/2, 1/2, 0) between two: the result has a continuous first
// derivative, so the 2-pixel grid leaves no kinks, where bilinear weights would), each times how
// surely the sample lies on the pixel's surface — the pixel's distance from the sample's plane
// against the pixel footprint there (exactly 0 on a common plane, at any angle) and the
// agreement of the normals, cos⁸ — and applies its own albedo and shadow mask. A small floor on
// the weight of every sample on geometry keeps a pixel whose surface none of the nine hit from
// going black. Golden model: none; tests/birsm.rs compares it against the full-resolution
// gather.
const UPSAMPLE_FLOOR: f32 = 1e-4;

@fragment
fn fs_upsample(in: FullscreenOut) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let position = textureLoad(gbuffer_position, pixel, 0);
    var mask = 1.0;
    if params.shadowed == 1u {
        mask = 1.0 - textureLoad(direct, pixel, 0).a;
    }
    if position.w == 0.0 || mask <= 0.0 {
        return vec4<f32>(0.0);
    }
    let x = position.xyz;
    let n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    let inv_footprint = 1.0 / max(params.camera.w * distance(params.camera.xyz, x), 1e-6);
    let low = vec2<i32>(textureDimensions(half_irradiance));
    // Per axis: an even pixel 2i sits on sample i (taps i - 1, i, i + 1), an odd one 2i + 1
    // halfway between i and i + 1 (taps i, i + 1, i + 2, the last of weight 0).
    let odd = (pixel & vec2<i32>(1)) == vec2<i32>(1);
    let first = pixel / 2 - select(vec2<i32>(1), vec2<i32>(0), odd);
    let w0 = select(vec2<f32>(0.125), vec2<f32>(0.5), odd);
    let w1 = select(vec2<f32>(0.75), vec2<f32>(0.5), odd);
    let w2 = select(vec2<f32>(0.125), vec2<f32>(0.0), odd);
    var sum = vec3<f32>(0.0);
    var weight = 0.0;
    for (var k = 0; k < 9; k++) {
        let o = vec2<i32>(k % 3, k / 3);
        let s = clamp(first + o, vec2<i32>(0), low - 1);
        let wx = select(select(w2.x, w1.x, o.x == 1), w0.x, o.x == 0);
        let wy = select(select(w2.y, w1.y, o.y == 1), w0.y, o.y == 0);
        let e = textureLoad(half_irradiance, s, 0);
        let plane = textureLoad(half_plane, s, 0);
        let d = (dot(plane.xyz, x) - plane.w) * inv_footprint;
        let c = max(dot(n, plane.xyz), 0.0);
        let c2 = c * c;
        let c4 = c2 * c2;
        let w = wx * wy * e.a * (exp(-d * d) * c4 * c4 + UPSAMPLE_FLOOR);
        sum += w * e.rgb;
        weight += w;
    }
    let albedo = textureLoad(gbuffer_albedo, pixel, 0).rgb;
    return vec4<f32>(albedo * INV_PI * mask * sum / max(weight, 1e-20), 1.0);
}
