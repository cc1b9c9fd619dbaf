// The RSM gather's kernel (Dachsbacher & Stamminger 2005, eq. 1 and §3.2): irradiance at x from
// the RSM's texels as diffuse emitters,
//     E(x) = Σ_p w_p Φ_p · max(0, n_p·(x−x_p)) · max(0, n·(x_p−x)) / (‖x−x_p‖² (π‖x−x_p‖² + A_p))
// i.e. Φ_p cosθ_p cosθ_x / (π (d² + A_p/π)): the paper's kernel with the 1/π of a Lambertian
// emitter and a near-field clamp (the on-axis irradiance of a disc of area A_p). Samples come
// from a fixed pattern around x's projection into the RSM, weighted by the area they stand for
// (w_p texels); the brute-force mode visits every texel with w_p = 1. With several light views
// (several lights, a point light's six faces) E sums every view's layer of the RSM, each
// sampled around x's projection into that view.
// Prepended: shaders/light.wgsl (the views' projections), shaders/vpl.wgsl (the kernel).

struct RsmGatherParams {
    // samples: samples; brute_force: 1 = brute force; resolution: RSM resolution; shadowed: 1 = shadowed pixels only.
    samples: u32,
    brute_force: u32,
    resolution: u32,
    shadowed: u32,
    // x: low-resolution stride f (1 = full resolution); y: 2·tan(fov_y/2)/height, the angle of
    // one pixel; z: width; w: height (full resolution).
    lowres: vec4<f32>,
    // xyz: camera position.
    camera: vec4<f32>,
};

@group(1) @binding(0) var rsm_position: texture_2d_array<f32>;
@group(1) @binding(1) var rsm_normal: texture_2d_array<f32>;
@group(1) @binding(2) var rsm_flux: texture_2d_array<f32>;
// [du, dv, weight, 0] per sample: offset in RSM uv, weight in texels.
// Sample i at texel (i mod PATTERN_ROW, i / PATTERN_ROW) (rsm_gather/mod.rs `PATTERN_ROW`).
@group(1) @binding(3) var pattern: texture_2d<f32>;
const PATTERN_ROW: u32 = 64u;

fn vpl_irradiance(x: vec3<f32>, n: vec3<f32>, texel: vec2<i32>, layer: u32, weight: f32) -> vec3<f32> {
    let flux = textureLoad(rsm_flux, texel, layer, 0);
    if flux.r + flux.g + flux.b <= 0.0 {
        return vec3<f32>(0.0);
    }
    let xp = textureLoad(rsm_position, texel, layer, 0).xyz;
    let np = textureLoad(rsm_normal, texel, layer, 0).xyz;
    return vpl_kernel(x, n, xp, np, flux, weight);
}

// Physical flux from the RSM's scaled values (see passes/rsm/rsm.wgsl; one scale for all views).
fn unscale_flux(light: Light, e: vec3<f32>) -> vec3<f32> {
    return e / light.shadow2.z;
}

// Where x falls in the view's RSM layer, in uv (0..1, row 0 at the top): its projection,
// clamped to the map for points outside the view's frustum, and the map's centre for points
// behind a spot light or a point light's face (which have no projection).
fn rsm_uv(light: Light, x: vec3<f32>) -> vec2<f32> {
    let clip = light.view_proj * vec4<f32>(x, 1.0);
    if clip.w <= 0.0 {
        return vec2<f32>(0.5);
    }
    let ndc = clip.xy / clip.w;
    return clamp(vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5), vec2<f32>(0.0), vec2<f32>(1.0));
}

// The irradiance from light view `layer` (scaled flux units).
fn rsm_view_irradiance(light: Light, layer: u32, params: RsmGatherParams, x: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let res = i32(params.resolution);
    var e = vec3<f32>(0.0);
    if params.brute_force == 1u {
        for (var ty = 0; ty < res; ty++) {
            for (var tx = 0; tx < res; tx++) {
                e += vpl_irradiance(x, n, vec2<i32>(tx, ty), layer, 1.0);
            }
        }
        return e;
    }
    let uv = rsm_uv(light, x);
    let fres = f32(res);
    for (var i = 0u; i < params.samples; i++) {
        let s = textureLoad(pattern, vec2<i32>(vec2<u32>(i % PATTERN_ROW, i / PATTERN_ROW)), 0);
        let t = (uv + s.xy) * fres;
        if any(t < vec2<f32>(0.0)) || any(t >= vec2<f32>(fres)) {
            continue;
        }
        e += vpl_irradiance(x, n, vec2<i32>(t), layer, s.z);
    }
    return e;
}

// The irradiance at x from every light view's RSM layer.
fn rsm_irradiance(params: RsmGatherParams, x: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    var e = vec3<f32>(0.0);
    let views = u32(lights[0].view.x);
    for (var v = 0u; v < views; v++) {
        e += rsm_view_irradiance(lights[v], v, params, x, n);
    }
    return unscale_flux(lights[0], e);
}
