// G-buffer: per camera pixel, world position, world normal and diffuse albedo (Saito &
// Takahashi 1990, "deferred shading"). Surfaces are one-sided like Mitsuba 3's `diffuse`:
// a back face is written with albedo 0, so it is black, as in the reference renderer.
// Alpha-masked materials are cut out. Prepended: shaders/camera.wgsl, shaders/scene_vertex.wgsl,
// shaders/material.wgsl.

@group(0) @binding(0) var<storage, read> camera: Camera;

struct GBufferOut {
    // xyz: world position; w: 1 where geometry was drawn (0 = background, the clear value).
    @location(0) position: vec4<f32>,
    // xyz: unit world normal of the front side.
    @location(1) normal: vec4<f32>,
    // rgb: diffuse albedo, 0 on back faces.
    @location(2) albedo: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    return scene_vertex(v, camera.view_proj);
}

@fragment
fn fs_main(v: VertexOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let material = fragment_material(v);
    let colour = material_colour(material, v.uv);
    if material_cut(material, colour.a) {
        discard;
    }
    var out: GBufferOut;
    out.position = vec4<f32>(v.world, 1.0);
    out.normal = vec4<f32>(normalize(v.normal), 0.0);
    var albedo = colour.rgb;
    if !front {
        albedo = vec3<f32>(0.0);
    }
    out.albedo = vec4<f32>(albedo, 1.0);
    return out;
}
