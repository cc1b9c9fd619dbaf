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
//   reads of one atlas texture (shaders/ambient_cube.wgsl); with the cubic filter every axis
//   trilinearly and the dominant one's correction to the B-spline across it (linear along it),
//   the axes of non-zero weight in a loop (`cube_irradiance_cubic`).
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
    // How far in front of its surface a receiver reads the volume, in cells along its normal
    // (techniques/birsm/mod.rs `BirsmSettings::lookup_offset`).
    lookup_offset: f32,
    // xyz: the camera's position; w: a pixel's footprint per unit of distance, 2·tan(fov_y/2) /
    // height (the half-resolution upsample's plane tolerance).
    camera: vec4<f32>,
    // The near field (`near.wgsl`): x the volume's first transfer K (0 = none), y samples, z the
    // sampling radius, w the factor from the RSM's stored flux to the cube's irradiance units.
    near: vec4<f32>,
};

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var direct: texture_2d<f32>;
@group(0) @binding(4) var<storage, read> params_block: BirsmGatherParams;

// The parameters as flat varyings, copied into `params` by each fragment entry point
// (shaders/fullscreen.wgsl).
struct GatherIn {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) volume_min: vec4<f32>,
    @location(1) @interpolate(flat) volume_inv_size: vec4<f32>,
    @location(2) @interpolate(flat) family_scale: vec4<f32>,
    @location(3) @interpolate(flat) modes: vec3<u32>,
    @location(4) @interpolate(flat) lookup_offset: f32,
    @location(5) @interpolate(flat) camera: vec4<f32>,
    @location(6) @interpolate(flat) near: vec4<f32>,
};

var<private> params: BirsmGatherParams;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> GatherIn {
    let p = params_block;
    let modes = vec3<u32>(p.shadowed, p.hemisphere, p.cube_pad);
    return GatherIn(fullscreen_clip(index), p.volume_min, p.volume_inv_size, p.family_scale, modes, p.lookup_offset, p.camera, p.near);
}

fn frame_params(in: GatherIn) {
    params = BirsmGatherParams(
        in.volume_min,
        in.volume_inv_size,
        in.family_scale,
        in.modes.x,
        in.modes.y,
        in.modes.z,
        in.lookup_offset,
        in.camera,
        in.near,
    );
    near_pixel = in.clip.xy;
}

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
// own shading function. The `_half` ones shade one sample per 2 × 2 block (`block_sample`)
// into a half-resolution target, writing irradiance E (alpha 1 on geometry) for `fs_upsample`.
@fragment
fn fs_trilinear(in: GatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    return shade_families(receiver(in), false);
}

@fragment
fn fs_cubic(in: GatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    return shade_families(receiver(in), true);
}

@fragment
fn fs_cube_trilinear(in: GatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    return shade_cube(receiver(in), false);
}

@fragment
fn fs_cube_cubic(in: GatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    return shade_cube(receiver(in), true);
}

@fragment
fn fs_cube_near_trilinear(in: GatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    return shade_cube_near(receiver(in), false);
}

@fragment
fn fs_cube_near_cubic(in: GatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    return shade_cube_near(receiver(in), true);
}

@fragment
fn fs_half_trilinear(in: GatherIn) -> @location(0) vec4<u32> {
    frame_params(in);
    let b = block_sample(in);
    return pack_sample(shade_families(b.receiver, false), b.plane);
}

@fragment
fn fs_half_cubic(in: GatherIn) -> @location(0) vec4<u32> {
    frame_params(in);
    let b = block_sample(in);
    return pack_sample(shade_families(b.receiver, true), b.plane);
}

@fragment
fn fs_cube_half_trilinear(in: GatherIn) -> @location(0) vec4<u32> {
    frame_params(in);
    let b = block_sample(in);
    return pack_sample(shade_cube(b.receiver, false), b.plane);
}

@fragment
fn fs_cube_half_cubic(in: GatherIn) -> @location(0) vec4<u32> {
    frame_params(in);
    let b = block_sample(in);
    return pack_sample(shade_cube(b.receiver, true), b.plane);
}

@fragment
fn fs_cube_near_half_trilinear(in: GatherIn) -> @location(0) vec4<u32> {
    frame_params(in);
    let b = block_sample(in);
    return pack_sample(shade_cube_near(b.receiver, false), b.plane);
}

@fragment
fn fs_cube_near_half_cubic(in: GatherIn) -> @location(0) vec4<u32> {
    frame_params(in);
    let b = block_sample(in);
    return pack_sample(shade_cube_near(b.receiver, true), b.plane);
}

// With the near field's denoise (`fs_near_denoise`): the ambient cube's light packed with the
// plane, and the near field's apart, so that only the near field's noise is averaged.
struct NearSplit {
    @location(0) sample: vec4<u32>,
    @location(1) near: vec4<f32>,
};

fn near_split(b: BlockSample, cubic: bool) -> NearSplit {
    if !b.receiver.lit {
        return NearSplit(pack_sample(vec4<f32>(0.0), b.plane), vec4<f32>(0.0));
    }
    return NearSplit(pack_sample(shade_cube(b.receiver, cubic), b.plane), vec4<f32>(near_light(b.receiver, cubic), 1.0));
}

@fragment
fn fs_cube_near_split_half_trilinear(in: GatherIn) -> NearSplit {
    frame_params(in);
    return near_split(block_sample(in), false);
}

@fragment
fn fs_cube_near_split_half_cubic(in: GatherIn) -> NearSplit {
    frame_params(in);
    return near_split(block_sample(in), true);
}

// What a half-resolution sample writes, one texel of four 32-bit words (the upsample reads
// four texels a pixel, not eight): irradiance E and the plane of its surface, unit normal n_s
// and n_s·x_s, which the upsample tests every pixel against — E and n_s as half floats
// (pack2x16float: E.rg, (E.b, n_s.x), n_s.yz), n_s·x_s as a float. Off geometry n_s is 0.
fn pack_sample(e: vec4<f32>, plane: vec4<f32>) -> vec4<u32> {
    let n = select(vec3<f32>(0.0), plane.xyz, e.a > 0.0);
    return vec4<u32>(pack2x16float(e.rg), pack2x16float(vec2<f32>(e.b, n.x)), pack2x16float(n.yz), bitcast<u32>(plane.w));
}

// A sample unpacked: irradiance E, plane (n_s, n_s·x_s).
struct HalfSample {
    e: vec3<f32>,
    plane: vec4<f32>,
};

fn unpack_sample(t: vec4<u32>) -> HalfSample {
    let rg = unpack2x16float(t.x);
    let bx = unpack2x16float(t.y);
    let yz = unpack2x16float(t.z);
    return HalfSample(vec3<f32>(rg, bx.x), vec4<f32>(bx.y, yz, bitcast<f32>(t.w)));
}

// A receiver: normalized volume position p, normal n, and albedo/π times the shadow mask (1 for
// a half-resolution sample: the upsample applies both at every pixel); `lit` false where nothing
// is to be lit.
struct Receiver {
    p: vec3<f32>,
    n: vec3<f32>,
    reflectance: vec3<f32>,
    lit: bool,
};

fn volume_position(x: vec3<f32>) -> vec3<f32> {
    return (x - params.volume_min.xyz) * params.volume_inv_size.xyz;
}

// The pixel's own G-buffer (the full-resolution gather).
fn receiver(in: GatherIn) -> Receiver {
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
    r.p = volume_position(position.xyz);
    return r;
}

// A half-resolution sample: block (i, j)'s pixels 2i..2i+1 × 2j..2j+1, taken at the middle of
// its top-left pixel and the diagonal one (2i + 1, 2j + 1) where that lies on the top-left's
// plane (within a pixel footprint), else at the top-left pixel; with the top-left's normal. On
// one surface that is the block's centre, 2i + ½, where the upsample puts the sample: three
// G-buffer reads, where the mean of the block's pixels on that surface took eight for the same
// point (docs/birsm.md "What the light costs", item 29).
struct BlockSample {
    receiver: Receiver,
    plane: vec4<f32>,
};

fn block_sample(in: GatherIn) -> BlockSample {
    let size = vec2<i32>(textureDimensions(gbuffer_position));
    let corner = min(2 * vec2<i32>(in.clip.xy), size - 1);
    let p0 = textureLoad(gbuffer_position, corner, 0);
    var b: BlockSample;
    b.receiver.lit = p0.w != 0.0;
    if !b.receiver.lit {
        return b;
    }
    let n0 = textureLoad(gbuffer_normal, corner, 0).xyz;
    let tolerance = params.camera.w * distance(params.camera.xyz, p0.xyz);
    let p3 = textureLoad(gbuffer_position, min(corner + 1, size - 1), 0);
    var x = p0.xyz;
    if p3.w != 0.0 && abs(dot(n0, p3.xyz - p0.xyz)) <= tolerance {
        x = 0.5 * (x + p3.xyz);
    }
    let n = n0;
    b.receiver.p = volume_position(x);
    b.receiver.n = n;
    b.receiver.reflectance = vec3<f32>(1.0);
    b.plane = vec4<f32>(n, dot(n, x));
    return b;
}

// Where a receiver reads the ambient cube (`lookup_offset` cells in front of its surface), and
// the cube's irradiance there.
fn cube_read_position(r: Receiver) -> vec3<f32> {
    return in_front(r.p, r.n, params.lookup_offset, textureDimensions(cube_atlas).x);
}

fn cube_light(p: vec3<f32>, n: vec3<f32>, cubic: bool) -> vec3<f32> {
    if cubic {
        return cube_irradiance_cubic(cube_atlas, volume_sampler, p, n, params.cube_pad);
    }
    return cube_irradiance(cube_atlas, volume_sampler, p, n, params.cube_pad);
}

fn shade_cube(r: Receiver, cubic: bool) -> vec4<f32> {
    if !r.lit {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(r.reflectance * cube_light(cube_read_position(r), r.n, cubic), 1.0);
}

// The ambient cube's light and the near field's (`near.wgsl`).
fn shade_cube_near(r: Receiver, cubic: bool) -> vec4<f32> {
    if !r.lit {
        return vec4<f32>(0.0);
    }
    let e = cube_light(cube_read_position(r), r.n, cubic) + near_light(r, cubic);
    return vec4<f32>(r.reflectance * e, 1.0);
}

// The near field's irradiance at a lit receiver.
fn near_light(r: Receiver, cubic: bool) -> vec3<f32> {
    return near_irradiance(world_position(r.p), r.n, cube_read_position(r), cubic);
}

fn world_position(p: vec3<f32>) -> vec3<f32> {
    return params.volume_min.xyz + p / params.volume_inv_size.xyz;
}

fn shade_families(r: Receiver, cubic: bool) -> vec4<f32> {
    if !r.lit {
        return vec4<f32>(0.0);
    }
    let n = r.n;
    // The volumes have N slices along their z.
    let p = in_front(r.p, n, params.lookup_offset, textureDimensions(volume_px).z);
    // Slices along x read (y, z, x); along y (z, x, y); along z (x, y, z).
    let cx = p.yzx;
    let cy = p.zxy;
    let cz = p.xyz;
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

// The half-resolution samples (`fs_*_half`, `pack_sample`): texel (i, j) was shaded at pixel (2i, 2j).
@group(1) @binding(8) var half_samples: texture_2d<u32>;

// The near field's light of the half-resolution samples, apart (`fs_cube_near_split_half_*`).
@group(1) @binding(9) var half_near: texture_2d<f32>;

// The near field's noise, averaged at half resolution before the upsample
// (`BirsmSettings::near_denoise`). The near field samples a disc of the RSM with its pattern
// turned per sample by interleaved gradient noise (`near.wgsl`), whose values are spread evenly
// over every 3 × 3 block of samples (Jimenez 2014, the reason for that noise): so each sample
// takes the mean of the near light of the 3 × 3 samples around it, which sees about nine turns
// of the pattern. Each is weighed as the upsample weighs a sample, by how surely it lies on
// this sample's surface — this sample's point against its plane, measured in pixel footprints
// (exp(−d²)), and cos⁸ of the normals — so that light does not cross edges. The ambient cube's
// light is not averaged: at this scale it has detail (averaging it too made `partition` 3 %
// worse at one sample a pixel). Golden model: none; tests/birsm.rs measures it.
@fragment
fn fs_near_denoise(in: GatherIn) -> @location(0) vec4<u32> {
    frame_params(in);
    let t = vec2<i32>(in.clip.xy);
    let raw = textureLoad(half_samples, t, 0);
    let c = unpack_sample(raw);
    if dot(c.plane.xyz, c.plane.xyz) < 0.25 {
        return raw;
    }
    let size = vec2<i32>(textureDimensions(gbuffer_position));
    let x = textureLoad(gbuffer_position, min(2 * t, size - 1), 0).xyz;
    let inv_footprint = 1.0 / max(params.camera.w * distance(params.camera.xyz, x), 1e-6);
    let low = vec2<i32>(textureDimensions(half_samples));
    var sum = vec3<f32>(0.0);
    var weight = 0.0;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let s = t + vec2<i32>(dx, dy);
            if any(s < vec2<i32>(0)) || any(s >= low) {
                continue;
            }
            let plane = unpack_sample(textureLoad(half_samples, s, 0)).plane;
            let d = (dot(plane.xyz, x) - plane.w) * inv_footprint;
            let cs = max(dot(c.plane.xyz, plane.xyz), 0.0);
            let c2 = cs * cs;
            let c4 = c2 * c2;
            let w = exp(-d * d) * c4 * c4;
            sum += w * textureLoad(half_near, s, 0).rgb;
            weight += w;
        }
    }
    return pack_sample(vec4<f32>(c.e + sum / max(weight, 1e-20), 1.0), c.plane);
}

// Half-resolution upsample: each pixel takes the 2 × 2 half-resolution samples nearest to it,
// treating sample i as the centre of its 2 × 2 block of pixels (2i + ½), with weights 3/4 on
// the nearer and 1/4 on the farther sample per axis: the corner-cutting (Chaikin) step, which
// turns the sample grid into the control points, at pixel spacing, of the same quadratic
// B-spline. Every pixel's second difference along an axis is then a quarter of the samples'
// own, at even and odd pixels alike, so the 2-pixel grid leaves no kinks (bilinear weights
// between samples at 2i alternate between 0 and half the samples': a kink ratio of 6.5 across
// cornell's back wall; docs/birsm.md "The gather at half resolution").
// Each weight is times how surely the sample lies on the pixel's surface — the pixel's distance
// from the sample's plane against the pixel footprint there (exactly 0 on a common plane, at
// any angle) and the agreement of the normals, cos⁸ — and the pixel applies its own albedo and
// shadow mask. A small floor on the weight of every sample on geometry keeps a pixel whose
// surface none of the four hit from going black. Golden model: none; tests/birsm.rs compares it
// against the full-resolution gather.
const UPSAMPLE_FLOOR: f32 = 1e-4;

@fragment
fn fs_upsample(in: GatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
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
    let low = vec2<i32>(textureDimensions(half_samples));
    // Per axis: pixel 2i takes samples i - 1 and i (weights 1/4, 3/4), pixel 2i + 1 samples i
    // and i + 1 (3/4, 1/4). The four samples are read in a straight line and weighed as one
    // vector (lanes: samples (0, 0), (1, 0), (0, 1), (1, 1)): 3–5 ms less than a loop over them
    // here (docs/birsm.md "What the light costs", item 27), the same sums.
    let odd = (pixel & vec2<i32>(1)) == vec2<i32>(1);
    let first = (pixel - 1) >> vec2<u32>(1u);
    let w0 = select(vec2<f32>(0.25), vec2<f32>(0.75), odd);
    let s0 = clamp(first, vec2<i32>(0), low - 1);
    let s1 = clamp(first + 1, vec2<i32>(0), low - 1);
    let h0 = unpack_sample(textureLoad(half_samples, s0, 0));
    let h1 = unpack_sample(textureLoad(half_samples, vec2<i32>(s1.x, s0.y), 0));
    let h2 = unpack_sample(textureLoad(half_samples, vec2<i32>(s0.x, s1.y), 0));
    let h3 = unpack_sample(textureLoad(half_samples, s1, 0));
    let p0 = h0.plane;
    let p1 = h1.plane;
    let p2 = h2.plane;
    let p3 = h3.plane;
    let wx = vec4<f32>(w0.x, 1.0 - w0.x, w0.x, 1.0 - w0.x);
    let wy = vec4<f32>(w0.y, w0.y, 1.0 - w0.y, 1.0 - w0.y);
    let n2 = vec4<f32>(dot(p0.xyz, p0.xyz), dot(p1.xyz, p1.xyz), dot(p2.xyz, p2.xyz), dot(p3.xyz, p3.xyz));
    let on_geometry = select(vec4<f32>(0.0), vec4<f32>(1.0), n2 > vec4<f32>(0.25));
    let d = (vec4<f32>(dot(p0.xyz, x), dot(p1.xyz, x), dot(p2.xyz, x), dot(p3.xyz, x))
        - vec4<f32>(p0.w, p1.w, p2.w, p3.w)) * inv_footprint;
    let c = max(vec4<f32>(dot(n, p0.xyz), dot(n, p1.xyz), dot(n, p2.xyz), dot(n, p3.xyz)), vec4<f32>(0.0));
    let c2 = c * c;
    let c4 = c2 * c2;
    let w = wx * wy * on_geometry * (exp(-d * d) * c4 * c4 + UPSAMPLE_FLOOR);
    let sum = w.x * h0.e + w.y * h1.e + w.z * h2.e + w.w * h3.e;
    let weight = w.x + w.y + w.z + w.w;
    let albedo = textureLoad(gbuffer_albedo, pixel, 0).rgb;
    return vec4<f32>(albedo * INV_PI * mask * sum / max(weight, 1e-20), 1.0);
}
