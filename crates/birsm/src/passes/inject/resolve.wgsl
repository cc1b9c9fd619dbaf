// BIRSM injection, second half: converts one family's fixed-point sums to floating-point slice
// images (level 0 of its mip chain): flux per level-0 texel, in the RSM's stored units.
// Golden model: techniques/birsm/reference.rs `inject`.

struct ResolveParams {
    // x: slices N; y: slice resolution R; z: sign (0 = +axis, 1 = -axis); w: unused.
    config: vec4<u32>,
    // x: fixed-point scale.
    scale: vec4<f32>,
};

@group(0) @binding(0) var<storage, read> acc: array<u32>;
@group(0) @binding(1) var slices_out: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(2) var<storage, read> params: ResolveParams;

@compute @workgroup_size(8, 8, 1)
fn cs_resolve(@builtin(global_invocation_id) id: vec3<u32>) {
    let slices = params.config.x;
    let r = params.config.y;
    if id.x >= r || id.y >= r || id.z >= slices {
        return;
    }
    let index = (((params.config.z * slices + id.z) * r + id.y) * r + id.x) * 3u;
    let value = vec3<f32>(f32(acc[index]), f32(acc[index + 1u]), f32(acc[index + 2u])) / params.scale.x;
    textureStore(slices_out, vec2<i32>(id.xy), i32(id.z), vec4<f32>(value, 0.0));
}
