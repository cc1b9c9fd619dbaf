// The scene's vertex (gpu_scene::Vertex) and what rasterising passes interpolate from it.
// Shared by the G-buffer and the RSM, which differ only in the matrix they project with.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) material: u32,
    @location(3) uv: vec2<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(3) uv: vec2<f32>,
    // The material (material.wgsl `Material`), read here and handed on flat: a fragment stage
    // loads a storage buffer lane by lane on lavapipe (shaders/fullscreen.wgsl).
    @location(4) @interpolate(flat) albedo: vec4<f32>,
    @location(5) @interpolate(flat) texture: vec4<f32>,
};

fn scene_vertex(v: VertexIn, view_proj: mat4x4<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = view_proj * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    out.uv = v.uv;
    let m = materials[v.material];
    out.albedo = m.albedo;
    out.texture = m.texture;
    return out;
}
