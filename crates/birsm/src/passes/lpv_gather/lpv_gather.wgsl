// LPV gather (Kaplanyan & Dachsbacher 2010, §3.4; techniques/lpv): per camera pixel at x with
// normal n, the accumulated grid read half a cell in front of the surface — trilinearly
// (hardware filtering, the paper) or with a tricubic B-spline (eight trilinear fetches); irradiance E = ((√π/2)·c0 − √(π/3)·c1·n) / s² per channel, damped where the DC intensity
// falls from half a cell to one and a half cells out (self-illumination), times the `shadowed`
// mask when asked; radiance albedo/π · E / (RSM flux scale). Golden model:
// techniques/lpv/reference.rs `gather`. Prepended: shaders/fullscreen.wgsl, shaders/lpv.wgsl, shaders/cubic.wgsl.

struct LpvGatherParams {
    // xyz: corner of cell (0, 0, 0); w: cell side.
    grid: vec4<f32>,
    // cells: cells per side n; shadowed: 1 = shadowed pixels only; damping: 1 = damping; unused: unused.
    cells: u32,
    shadowed: u32,
    damping: u32,
    unused: u32,
    // x: intensity / RSM flux scale.
    scale: vec4<f32>,
};

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var direct: texture_2d<f32>;
@group(0) @binding(4) var<storage, read> params: LpvGatherParams;
@group(1) @binding(0) var accum: texture_3d<f32>;
@group(1) @binding(1) var accum_sampler: sampler;

// The three channels' SH at world point p.
// One channel's trilinear read at grid position (x, y, z) in cells; x is clamped to the channel's
// own third of the texture so that filtering never mixes channels.
fn fetch_channel(ch: u32, g: vec3<f32>) -> vec4<f32> {
    let n = f32(gather.cells);
    let x = clamp(g.x, 0.5, n - 0.5);
    return textureSampleLevel(accum, accum_sampler, vec3<f32>((x + f32(ch) * n) / (3.0 * n), g.y / n, g.z / n), 0.0);
}

// The grid at world point p, trilinearly or (`cubic`) with the tricubic B-spline, the position
// clamped to the outermost cell centres as the golden model does.
fn sample_cell(p: vec3<f32>, cubic: bool) -> array<vec4<f32>, 3> {
    let n = f32(gather.cells);
    let g = clamp((p - gather.grid.xyz) / gather.grid.w, vec3<f32>(0.5), vec3<f32>(n - 0.5));
    var out: array<vec4<f32>, 3>;
    if cubic {
        let t = cubic_taps(g / n, vec3<f32>(n));
        for (var ch = 0u; ch < 3u; ch++) {
            var sum = vec4<f32>(0.0);
            for (var i = 0u; i < 8u; i++) {
                sum += cubic_weight(t, i) * fetch_channel(ch, cubic_corner(t, i) * n);
            }
            out[ch] = sum;
        }
    } else {
        for (var ch = 0u; ch < 3u; ch++) {
            out[ch] = fetch_channel(ch, g);
        }
    }
    return out;
}

// The parameters as flat varyings, copied into `gather` by each fragment entry point
// (shaders/fullscreen.wgsl).
struct LpvGatherIn {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) grid: vec4<f32>,
    @location(1) @interpolate(flat) modes: vec4<u32>,
    @location(2) @interpolate(flat) scale: vec4<f32>,
};

var<private> gather: LpvGatherParams;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> LpvGatherIn {
    let p = params;
    return LpvGatherIn(fullscreen_clip(index), p.grid, vec4<u32>(p.cells, p.shadowed, p.damping, p.unused), p.scale);
}

fn frame_params(in: LpvGatherIn) {
    gather = LpvGatherParams(in.grid, in.modes.x, in.modes.y, in.modes.z, in.modes.w, in.scale);
}

// One entry point per filter, each with a constant `cubic` the compiler folds.
@fragment
fn fs_trilinear(in: LpvGatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    return shade(in, false);
}

@fragment
fn fs_cubic(in: LpvGatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    return shade(in, true);
}

fn shade(in: LpvGatherIn, cubic: bool) -> vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let position = textureLoad(gbuffer_position, pixel, 0);
    var mask = 1.0;
    if gather.shadowed == 1u {
        mask = 1.0 - textureLoad(direct, pixel, 0).a;
    }
    if position.w == 0.0 || mask <= 0.0 {
        return vec4<f32>(0.0);
    }
    let n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    let albedo = textureLoad(gbuffer_albedo, pixel, 0).rgb;
    let s = gather.grid.w;
    let near = sample_cell(position.xyz + 0.5 * s * n, cubic);
    var e = vec3<f32>(0.0);
    for (var ch = 0u; ch < 3u; ch++) {
        let c = near[ch];
        e[ch] = max(SH_LOBE0 * c.x - SH_LOBE1 * dot(c.yzw, n), 0.0) / (s * s);
    }
    if gather.damping == 1u {
        let far = sample_cell(position.xyz + 1.5 * s * n, cubic);
        let a = near[0].x + near[1].x + near[2].x;
        let b = far[0].x + far[1].x + far[2].x;
        if a > 0.0 && b < a {
            e *= max(b / a, 0.0);
        }
    }
    return vec4<f32>(albedo * LPV_INV_PI * e * gather.scale.x * mask, 1.0);
}
