// BIRSM near field from the RSM (techniques/birsm/mod.rs `BirsmSettings::near_field`, K; docs/birsm.md
// "The near field from the RSM"): the light volume leaves out the own slice and the transfers
// k < K, and the gather adds, from the RSM's VPLs, the exact point-to-point irradiance (the RSM
// gather's kernel, passes/rsm_gather/rsm_kernel.wgsl) times the share of each VPL's light that the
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
// The sampling pattern (techniques/rsm `sample_pattern` for radius 1: [du, dv, weight, 0],
// weights in units of the radius squared), sample i at texel (i, 0).
@group(2) @binding(3) var near_pattern: texture_2d<f32>;
// The light views (gi.rs `Gi::light_table`): a row of 16 texels each, the bytes of `Light`.
@group(2) @binding(4) var near_lights: texture_2d<f32>;

// C(t) = Σ_{m≥0} B(t − m) over t in [−3, 3] (techniques/birsm/mod.rs `far_share_table`): red with
// B the quintic B-spline, green the cubic one; read bilinearly through the cube's sampler
// (clamp to edge: 0 below −3, 1 above 3).
@group(2) @binding(5) var far_share_table: texture_2d<f32>;

// The share of a VPL's light at read distance d (slices) that the volume's transfers from
// `first` on carry, C(d − first): quintic, or (`cubic_b`) cubic.
fn far_share(d: f32, first: f32, cubic_b: bool) -> f32 {
    let texels = f32(textureDimensions(far_share_table).x);
    let u = ((d - first + 3.0) / 6.0 * (texels - 1.0) + 0.5) / texels;
    let c = textureSampleLevel(far_share_table, volume_sampler, vec2<f32>(u, 0.5), 0.0);
    return select(c.r, c.g, cubic_b);
}

// The share of a VPL (normalized position ps, normal ns) that the near field takes at a receiver
// reading the cube at normalized position pr; `linear_axis` the axis read linearly, `all_linear`
// with the trilinear filter, `first` the volume's first transfer, `cells` N.
fn near_share(pr: vec3<f32>, ps: vec3<f32>, ns: vec3<f32>, linear_axis: u32, all_linear: bool, first: f32, cells: f32) -> f32 {
    let d = (pr - ps) * cells * sign(ns);
    var keep = 0.0;
    for (var a = 0u; a < 3u; a++) {
        keep += ns[a] * ns[a] * far_share(d[a], first, all_linear || a == linear_axis);
    }
    return 1.0 - keep;
}

// The pixel being shaded: the pattern is rotated per pixel by interleaved gradient noise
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
    return vpl_kernel(x, n, xs, ns, flux, weight * share);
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
    let rot = mat2x2<f32>(cos(angle), sin(angle), -sin(angle), cos(angle));
    for (var layer = 0u; layer < layers; layer++) {
        let m = table_view_proj(near_lights, layer);
        let c = near_uv(m, x);
        // The disc's radius in uv: x moved by the radius across the view's line of sight.
        let position = textureLoad(near_lights, vec2<i32>(4, i32(layer)), 0);
        let direction = textureLoad(near_lights, vec2<i32>(5, i32(layer)), 0).xyz;
        let spot = position.w > 0.5; // shaders/light.wgsl `light_is_spot`: spot or point face
        let dir = select(direction, normalize(x - position.xyz), spot);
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
        for (var i = 0u; i < samples; i++) {
            let s = textureLoad(near_pattern, vec2<u32>(i, 0u), 0);
            let t = (c.xy + rot * s.xy * r_uv) * res;
            if any(t < vec2<f32>(0.0)) || any(t >= vec2<f32>(res)) {
                continue;
            }
            e += near_vpl(vec2<u32>(t), layer, x, n, pr, linear_axis, !cubic, first, cells, s.z * area);
        }
    }
    return e * params.near.w;
}
