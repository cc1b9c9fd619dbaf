// RSM gather entry points: the full-resolution gather (`fs_main`, indirect radiance
// albedo/π · E), and the low-resolution irradiance of the paper's screen-space interpolation
// (`fs_lowres`, Dachsbacher & Stamminger 2005 §4), evaluated at one representative pixel per
// f × f block.
// Prepended: shaders/fullscreen.wgsl, shaders/light.wgsl, rsm_kernel.wgsl.

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
// Direct light; alpha is the shadow visibility V.
@group(0) @binding(3) var direct: texture_2d<f32>;
// Every light view (shaders/light.wgsl).
@group(0) @binding(4) var<storage, read> lights: array<Light>;
@group(0) @binding(5) var<storage, read> params_block: RsmGatherParams;

// The parameters as flat varyings, copied into `params` by each fragment entry point
// (shaders/fullscreen.wgsl).
struct RsmGatherIn {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) modes: vec4<u32>,
    @location(1) @interpolate(flat) lowres: vec4<f32>,
    @location(2) @interpolate(flat) camera: vec4<f32>,
};

var<private> params: RsmGatherParams;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> RsmGatherIn {
    let p = params_block;
    let modes = vec4<u32>(p.samples, p.brute_force, p.resolution, p.shadowed);
    return RsmGatherIn(fullscreen_clip(index), modes, p.lowres, p.camera);
}

fn frame_params(in: RsmGatherIn) {
    params = RsmGatherParams(in.modes.x, in.modes.y, in.modes.z, in.modes.w, in.lowres, in.camera);
}

const INV_PI: f32 = 0.31830988618379067;

// How much indirect light the pixel receives: 1, or 1 − V in `shadowed` mode.
fn indirect_mask(pixel: vec2<i32>) -> f32 {
    if params.shadowed == 1u {
        return 1.0 - textureLoad(direct, pixel, 0).a;
    }
    return 1.0;
}

@fragment
fn fs_main(in: RsmGatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    let pixel = vec2<i32>(in.clip.xy);
    let position = textureLoad(gbuffer_position, pixel, 0);
    let mask = indirect_mask(pixel);
    if position.w == 0.0 || mask <= 0.0 {
        return vec4<f32>(0.0);
    }
    let n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    let albedo = textureLoad(gbuffer_albedo, pixel, 0).rgb;
    let e = rsm_irradiance(params, position.xyz, n);
    return vec4<f32>(albedo * INV_PI * e * mask, 1.0);
}

// The full-resolution pixel that stands for low-resolution pixel `low`.
fn representative(low: vec2<i32>) -> vec2<i32> {
    let stride = i32(params.lowres.x);
    let size = vec2<i32>(params.lowres.zw);
    return min(low * stride + vec2<i32>(stride / 2), size - vec2<i32>(1));
}

@fragment
fn fs_lowres(in: RsmGatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    let pixel = representative(vec2<i32>(in.clip.xy));
    let position = textureLoad(gbuffer_position, pixel, 0);
    if position.w == 0.0 {
        return vec4<f32>(0.0);
    }
    let n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    return vec4<f32>(rsm_irradiance(params, position.xyz, n), 1.0);
}
