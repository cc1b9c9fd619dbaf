// Direct lighting: Lambertian reflection of the scene's lights with shadow-map visibility,
// plus the `direct` technique's constant ambient term (the thesis' baseline, its Fig. 2.4):
//     L_direct(x) = albedo/π · (Σ_v V_v(x) · E_v(x) + E_ambient)
// over the light views v (of a point light's six faces, the one holding x). Writes
// linear radiance; alpha holds how directly lit x is — V(x) times the spot falloff, 0 facing
// away, the largest over the views — the shadow mask that later gathers read.
// Prepended: shaders/fullscreen.wgsl, shaders/light.wgsl.

struct LightingParams {
    // rgb: ambient irradiance added everywhere (0 = none).
    ambient: vec4<f32>,
};

@group(0) @binding(0) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_albedo: texture_2d<f32>;
@group(0) @binding(3) var shadow_map: texture_depth_2d_array;
@group(0) @binding(4) var shadow_sampler: sampler_comparison;
// The light views, a row of 16 texels each: the bytes of `Light` (gi.rs `Gi::light_table`).
@group(0) @binding(5) var light_table: texture_2d<f32>;
@group(0) @binding(6) var<storage, read> params: LightingParams;

// The parameters and light view 0 as flat varyings (shaders/fullscreen.wgsl): a scene of one
// directional or spot light reads no light table in its fragments.
struct LightingIn {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) ambient: vec4<f32>,
    @location(1) @interpolate(flat) view_proj0: vec4<f32>,
    @location(2) @interpolate(flat) view_proj1: vec4<f32>,
    @location(3) @interpolate(flat) view_proj2: vec4<f32>,
    @location(4) @interpolate(flat) view_proj3: vec4<f32>,
    @location(5) @interpolate(flat) position: vec4<f32>,
    @location(6) @interpolate(flat) direction: vec4<f32>,
    @location(7) @interpolate(flat) color: vec4<f32>,
    @location(8) @interpolate(flat) spot: vec4<f32>,
    @location(9) @interpolate(flat) shadow: vec4<f32>,
    @location(10) @interpolate(flat) shadow2: vec4<f32>,
    @location(11) @interpolate(flat) view: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> LightingIn {
    let l = light_view(0u);
    let m = l.view_proj;
    return LightingIn(
        fullscreen_clip(index),
        params.ambient,
        m[0],
        m[1],
        m[2],
        m[3],
        l.position,
        l.direction,
        l.color,
        l.spot,
        l.shadow,
        l.shadow2,
        l.view,
    );
}

fn first_view(in: LightingIn) -> Light {
    let m = mat4x4<f32>(in.view_proj0, in.view_proj1, in.view_proj2, in.view_proj3);
    let pad = array<vec4<f32>, 5>();
    return Light(m, in.position, in.direction, in.color, in.spot, in.shadow, in.shadow2, in.view, pad);
}

const INV_PI: f32 = 0.31830988618379067;

// Light view v from the table (shaders/light.wgsl `table_light`).
fn light_view(v: u32) -> Light {
    return table_light(light_table, v);
}

fn view_proj(v: u32) -> mat4x4<f32> {
    return table_view_proj(light_table, v);
}

// Adds light view v's irradiance at x (normal n) to `e` and how directly it lights x to `lit`
// (the largest over the views); returns the views it stands for: 6 for a point light's face 0,
// whose six faces the one holding x replaces, else 1.
fn add_view(view: Light, v: u32, x: vec3<f32>, n: vec3<f32>, e: ptr<function, vec3<f32>>, lit: ptr<function, f32>) -> u32 {
    var light = view;
    var face = v;
    var count = 1u;
    if light_is_point_face(light) {
        // Of what this pass reads, the six faces differ in their view-projection alone
        // (uniforms.rs `LightUniform::views`).
        face += cube_face(shadow_point(light, x, n) - light.position.xyz);
        light.view_proj = view_proj(face);
        count = 6u;
    }
    let l = light_dir_from(light, x);
    // How directly lit the pixel is, 1 = fully: shadow visibility, times the spot's falloff, 0
    // where the surface faces away. `indirect-on shadowed` gathers where this is below 1.
    if dot(n, l) > 0.0 {
        let visibility = shadow_visibility(light, shadow_map, face, shadow_sampler, x, n);
        *e += light_irradiance(light, x, n) * visibility;
        var view_lit = visibility;
        if light_is_spot(light) {
            view_lit *= spot_falloff(light, dot(light.direction.xyz, -l));
        }
        *lit = max(*lit, view_lit);
    }
    return count;
}

@fragment
fn fs_main(in: LightingIn) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(in.clip.xy);
    let position = textureLoad(gbuffer_position, pixel, 0);
    if position.w == 0.0 {
        return vec4<f32>(0.0);
    }
    let x = position.xyz;
    let n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    let albedo = textureLoad(gbuffer_albedo, pixel, 0).rgb;
    var e = vec3<f32>(0.0);
    var lit = 0.0;
    // One step per light: a point light's six faces follow each other from face 0, of which
    // only the one holding x is read (a loop over all six views would run every face's shadow
    // lookup on a CPU rasteriser, which executes both sides of a branch). The first light from
    // the varyings, outside any loop; the others from the table, in a loop that no pixel enters
    // when there is one light.
    let views = u32(in.view.x);
    var next = 0u;
    if views > 0u {
        next = add_view(first_view(in), 0u, x, n, &e, &lit);
    }
    while next < views {
        next += add_view(light_view(next), next, x, n, &e, &lit);
    }
    let radiance = albedo * INV_PI * (e + in.ambient.rgb);
    return vec4<f32>(radiance, lit);
}
