// BIRSM near field from the RSM (techniques/birsm/mod.rs `BirsmSettings::near_field`, K; docs/birsm.md
// "The near field from the RSM"): the light volume leaves out the own slice and the transfers
// k < K, and the gather adds, from the RSM's VPLs, the exact point-to-point irradiance (the RSM
// gather's kernel, shaders/vpl.wgsl `vpl_kernel`) times the share of each VPL's light that the
// volume's transfers ≥ K leave out at this receiver.
//
// That share, per family: a VPL with normal n_s sends n_a² of its light into the family
// travelling along sign(n_a)·a (weighted injection). Injection splats it linearly over the two
// slice centres around it (a hat, the linear B-spline), and the receiver reads the ambient cube
// with the B-spline across its dominant axis and linearly along it (shaders/ambient_cube.wgsl),
// so along axis a the volume takes the VPL's light into transfer k with weight B(D − k), D the
// receiver's read position minus the VPL's, in slices, along the family's direction, and B the
// hat convolved with the receiver's filter: the quintic B-spline across, the cubic one along the
// dominant axis (and along every axis with the trilinear filter). The volume keeps Σ_{k≥K}
// B(D − k); the near field takes the rest, 1 − Σ_a n_a² Σ_{k≥K} B(D_a − k), of the VPL's exact light.
// CPU mirror of the share: techniques/birsm/mod.rs `near_share`.
// Appended to birsm_gather.wgsl; needs shaders/light.wgsl and shaders/vpl.wgsl.

@group(2) @binding(0) var rsm_position: texture_2d_array<f32>;
@group(2) @binding(1) var rsm_normal: texture_2d_array<f32>;
@group(2) @binding(2) var rsm_flux: texture_2d_array<f32>;
// The light views (gi.rs `Gi::light_table`): a row of 16 texels each, the bytes of `Light`.
@group(2) @binding(3) var near_lights: texture_2d<f32>;

// C(t) for the quintic B-spline: with t = i + u (i = ⌊t⌋), the six B(t − m) that can be nonzero
// are the uniform quintic basis weights b_0 … b_5 of u, for m = i − 2 … i + 3, and C keeps those
// with m ≥ 0. Exact (techniques/birsm/mod.rs `far_share`); t is clamped to [−3, 3], beyond
// which C is 0 or 1. CPU mirror: techniques/birsm/mod.rs `far_share_basis`.
fn far_share_quintic(t: f32) -> f32 {
    let tc = clamp(t, -3.0, 3.0);
    let i = floor(tc);
    let u = tc - i;
    let v = 1.0 - u;
    let u2 = u * u;
    let u3 = u2 * u;
    let u4 = u2 * u2;
    let u5 = u4 * u;
    let b0 = v * v * v * v * v;
    let b1 = 26.0 - 50.0 * u + 20.0 * u2 + 20.0 * u3 - 20.0 * u4 + 5.0 * u5;
    let b2 = 66.0 - 60.0 * u2 + 30.0 * u4 - 10.0 * u5;
    let b3 = 26.0 + 50.0 * u + 20.0 * u2 - 20.0 * u3 - 20.0 * u4 + 10.0 * u5;
    let b4 = 1.0 + 5.0 * u + 10.0 * u2 + 10.0 * u3 + 5.0 * u4 - 5.0 * u5;
    let sum = u5 + select(0.0, b4, i >= -2.0) + select(0.0, b3, i >= -1.0) + select(0.0, b2, i >= 0.0)
        + select(0.0, b1, i >= 1.0) + select(0.0, b0, i >= 2.0);
    return sum / 120.0;
}

// C(t) for the cubic B-spline: the four cubic basis weights of u for m = i − 1 … i + 2.
fn far_share_cubic(t: f32) -> f32 {
    let tc = clamp(t, -2.0, 2.0);
    let i = floor(tc);
    let u = tc - i;
    let v = 1.0 - u;
    let u2 = u * u;
    let u3 = u2 * u;
    let c0 = v * v * v;
    let c1 = 4.0 - 6.0 * u2 + 3.0 * u3;
    let c2 = 1.0 + 3.0 * u + 3.0 * u2 - 3.0 * u3;
    let sum = u3 + select(0.0, c2, i >= -1.0) + select(0.0, c1, i >= 0.0) + select(0.0, c0, i >= 1.0);
    return sum / 6.0;
}

// The share of a VPL (normalized position ps, normal ns) that the near field takes at a receiver
// reading the cube at normalized position pr; `linear_axis` the axis read linearly, `all_linear`
// with the trilinear filter, `first` the volume's first transfer, `cells` N. The quintic C on
// every axis, then the linear axis's term replaced by the cubic one: four evaluations, not six
// (this CPU rasteriser runs both sides of a branch that neighbouring pixels disagree on).
fn near_share(pr: vec3<f32>, ps: vec3<f32>, ns: vec3<f32>, linear_axis: u32, all_linear: bool, first: f32, cells: f32) -> f32 {
    let t = (pr - ps) * cells * sign(ns) - vec3<f32>(first);
    let w = ns * ns;
    if all_linear {
        return 1.0 - dot(w, vec3<f32>(far_share_cubic(t.x), far_share_cubic(t.y), far_share_cubic(t.z)));
    }
    let q = vec3<f32>(far_share_quintic(t.x), far_share_quintic(t.y), far_share_quintic(t.z));
    let tl = select(select(t.z, t.y, linear_axis == 1u), t.x, linear_axis == 0u);
    let ql = select(select(q.z, q.y, linear_axis == 1u), q.x, linear_axis == 0u);
    let wl = select(select(w.z, w.y, linear_axis == 1u), w.x, linear_axis == 0u);
    return 1.0 - dot(w, q) - wl * (far_share_cubic(tl) - ql);
}

// The golden-angle spiral of techniques/rsm `sample_pattern` (radius 1): sample i at radius
// ξ = (i + ½)/S and angle 2π·frac(i·g), g = (√5 − 1)/2, weight 2π·ξ/S of the disc's area in
// units of its radius squared; made here by turning a direction by 2πg each sample, with no
// texture read.
const GOLDEN_COS: f32 = -0.7373688780783199;
const GOLDEN_SIN: f32 = -0.6754902942615236;

// The pixel being shaded (set by birsm_gather.wgsl `frame_params`): the pattern is rotated per pixel by interleaved gradient noise
// (Jimenez 2014), so that its error is fine noise that the upsample and the eye average, not a
// pattern fixed to the receiver's projection.
var<private> near_pixel: vec2<f32>;

// Where x falls in a view's map (uv, row 0 at the top), unclamped; z ≤ 0 behind the view.
fn near_uv(m: mat4x4<f32>, x: vec3<f32>) -> vec3<f32> {
    let clip = m * vec4<f32>(x, 1.0);
    let ndc = clip.xy / max(abs(clip.w), 1e-20);
    return vec3<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5, clip.w);
}

// One VPL's near-field irradiance at x (normal n, reading the cube at pr), standing for `weight`
// texels: the RSM gather's kernel (shaders/vpl.wgsl) times `near_share`.
fn near_vpl(t: vec2<u32>, layer: u32, x: vec3<f32>, n: vec3<f32>, pr: vec3<f32>, linear_axis: u32, all_linear: bool, first: f32, cells: f32, weight: f32) -> vec3<f32> {
    let flux = textureLoad(rsm_flux, t, layer, 0);
    let xs = textureLoad(rsm_position, t, layer, 0).xyz;
    let ns = textureLoad(rsm_normal, t, layer, 0).xyz;
    let share = near_share(pr, volume_position(xs), ns, linear_axis, all_linear, first, cells);
    // No sample gives more than its surface's radiosity Φ/A, what a whole hemisphere of it would.
    return min(vpl_kernel(x, n, xs, ns, flux, weight), flux.rgb / max(flux.a, 1e-30)) * share;
}

// The near field's irradiance (the cube's units) at world position x, normal n, reading the cube
// at pr: per light view whose map the disc reaches, the pattern's samples (`params.near.y`)
// scaled to a disc of world radius `params.near.z` around x's projection.
fn near_irradiance(x: vec3<f32>, n: vec3<f32>, pr: vec3<f32>, cubic: bool) -> vec3<f32> {
    let dims = textureDimensions(rsm_flux);
    let layers = textureNumLayers(rsm_flux);
    let cells = f32(textureDimensions(cube_atlas).x);
    let first = params.near.x;
    let samples = u32(params.near.y);
    let w = n * n;
    let linear_axis = select(select(2u, 1u, w.y >= w.z), 0u, w.x >= w.y && w.x >= w.z);
    var e = vec3<f32>(0.0);
    let res = f32(dims.x);
    let angle = 6.2831853 * fract(52.9829189 * fract(dot(near_pixel, vec2<f32>(0.06711056, 0.00583715))));
    // Sample 0's direction, (sin φ, cos φ) at φ = −angle; each next one turns by the golden angle.
    let start = vec2<f32>(-sin(angle), cos(angle));
    let inv_samples = 1.0 / f32(samples);
    for (var layer = 0u; layer < layers; layer++) {
        let light = table_light(near_lights, layer);
        let m = light.view_proj;
        let c = near_uv(m, x);
        // The disc's radius in uv: x moved by the radius across the view's line of sight.
        // The direction the light travels at x.
        let dir = -light_dir_from(light, x);
        var side = cross(dir, vec3<f32>(0.0, 1.0, 0.0));
        if dot(side, side) < 1e-6 {
            side = cross(dir, vec3<f32>(1.0, 0.0, 0.0));
        }
        let r_uv = distance(near_uv(m, x + params.near.z * normalize(side)).xy, c.xy);
        // A view the disc does not reach (behind it, or beyond its map) is not sampled.
        if c.z <= 0.0 || any(c.xy < vec2<f32>(-r_uv)) || any(c.xy > vec2<f32>(1.0 + r_uv)) {
            continue;
        }
        let area = (r_uv * res) * (r_uv * res);
        var turn = start;
        for (var i = 0u; i < samples; i++) {
            let along = (f32(i) + 0.5) * inv_samples;
            let offset = turn * along;
            turn = vec2<f32>(turn.x * GOLDEN_COS + turn.y * GOLDEN_SIN, turn.y * GOLDEN_COS - turn.x * GOLDEN_SIN);
            let t = (c.xy + offset * r_uv) * res;
            if any(t < vec2<f32>(0.0)) || any(t >= vec2<f32>(res)) {
                continue;
            }
            e += near_vpl(vec2<u32>(t), layer, x, n, pr, linear_axis, !cubic, first, cells, 2.0 * VPL_PI * along * inv_samples * area);
        }
    }
    return e * params.near.w;
}
