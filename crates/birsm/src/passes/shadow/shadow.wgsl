// Shadow map: depth of the scene seen from the light (Williams 1978), rendered with the
// light's orthographic (directional) or perspective (spot) projection. Depth only; the fragment
// shader only cuts out alpha-masked texels.
// Prepended: shaders/light.wgsl, shaders/scene_vertex.wgsl, shaders/material.wgsl.

@group(0) @binding(0) var<storage, read> light: Light;

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    return scene_vertex(v, light.view_proj);
}

@fragment
fn fs_main(v: VertexOut) {
    let material = fragment_material(v);
    let colour = material_colour(material, v.uv);
    if material_cut(material, colour.a) {
        discard;
    }
}
