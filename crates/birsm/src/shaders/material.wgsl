// Materials (gpu_scene::GpuMaterial) and the scene's base-colour textures, one layer each of a
// 2D array; bindings 1–3 of group 0 in every pass that rasterises the scene (shadow, RSM,
// G-buffer), so that texture colour reaches the flux and alpha-mask cut-outs cut every view.

struct Material {
    // rgb: albedo factor; a: opacity factor (glTF's base-colour alpha).
    albedo: vec4<f32>,
    // x: texture layer, or -1 for none; y: alpha cut-off, 0 = opaque; zw: unused.
    texture: vec4<f32>,
};

// False for scenes without textures: the pipeline then skips the texture read.
override MATERIAL_TEXTURES: bool = true;

@group(0) @binding(1) var<storage, read> materials: array<Material>;
@group(0) @binding(2) var base_colour: texture_2d_array<f32>;
@group(0) @binding(3) var base_sampler: sampler;

// A fragment's material, as the vertex stage read it (scene_vertex.wgsl `VertexOut`).
fn fragment_material(v: VertexOut) -> Material {
    return Material(v.albedo, v.texture);
}

// Albedo (rgb, linear) and opacity (a) of material `m` at `uv`. Samples with implicit
// derivatives: call it in uniform control flow (at the top of a fragment shader).
fn material_colour(m: Material, uv: vec2<f32>) -> vec4<f32> {
    if !MATERIAL_TEXTURES {
        return m.albedo;
    }
    let layer = i32(m.texture.x);
    let texel = textureSample(base_colour, base_sampler, uv, max(layer, 0));
    if layer < 0 {
        return m.albedo;
    }
    return m.albedo * texel;
}

// Whether a fragment of material `m` with opacity `alpha` is cut out.
fn material_cut(m: Material, alpha: f32) -> bool {
    let cutoff = m.texture.y;
    return cutoff > 0.0 && alpha < cutoff;
}
