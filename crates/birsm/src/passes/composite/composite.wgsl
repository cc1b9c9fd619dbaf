// Composite: sums the technique's radiance images into the final linear image, and tone maps
// it for display:  c = T(L · 2^EV), then sRGB encoding (by the target format when it is an
// *Srgb format, else here). T is `clamp` (clip to [0, 1], what Mitsuba writes to PNG) or the
// ACES filmic curve (Narkowicz 2015 fit). The linear sum goes to a second target, for EXR.
// Prepended: shaders/fullscreen.wgsl.

struct CompositeParams {
    // x: exposure scale 2^EV; y: tone map (0 = clamp, 1 = ACES); z: 1 = encode sRGB here;
    // w: 1 = add the indirect image (0 for techniques without indirect light).
    exposure: vec4<f32>,
};

@group(0) @binding(0) var direct: texture_2d<f32>;
@group(0) @binding(1) var indirect: texture_2d<f32>;
@group(0) @binding(2) var<storage, read> params: CompositeParams;

// The parameters as flat varyings (shaders/fullscreen.wgsl).
struct CompositeIn {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) exposure: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> CompositeIn {
    return CompositeIn(fullscreen_clip(index), params.exposure);
}

struct CompositeOut {
    @location(0) display: vec4<f32>,
    @location(1) linear: vec4<f32>,
};

fn aces(x: vec3<f32>) -> vec3<f32> {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn srgb_encode(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(in: CompositeIn) -> CompositeOut {
    let pixel = vec2<i32>(in.clip.xy);
    var radiance = textureLoad(direct, pixel, 0).rgb;
    if in.exposure.w > 0.5 {
        radiance += textureLoad(indirect, pixel, 0).rgb;
    }
    let exposed = max(radiance * in.exposure.x, vec3<f32>(0.0));
    var mapped = clamp(exposed, vec3<f32>(0.0), vec3<f32>(1.0));
    if in.exposure.y > 0.5 {
        mapped = aces(exposed);
    }
    if in.exposure.z > 0.5 {
        mapped = srgb_encode(mapped);
    }
    var out: CompositeOut;
    out.display = vec4<f32>(mapped, 1.0);
    out.linear = vec4<f32>(radiance, 1.0);
    return out;
}
