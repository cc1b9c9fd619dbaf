// BIRSM mip chains (thesis §3.4; docs/birsm.md "The method in short", step 3): each level is the 2 × 2 box average of the level
// above, for every slice of a family at once. Slice texels hold flux per level-0 texel, so the
// average keeps the total (a level-l texel stands for 4^l level-0 texels).
// Golden model: techniques/birsm/reference.rs `build_mips`.

@group(0) @binding(0) var source: texture_2d_array<f32>;
@group(0) @binding(1) var destination: texture_storage_2d_array<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(destination);
    if id.x >= size.x || id.y >= size.y || id.z >= textureNumLayers(destination) {
        return;
    }
    let c = vec2<i32>(id.xy) * 2;
    let layer = i32(id.z);
    let sum = textureLoad(source, c, layer, 0) + textureLoad(source, c + vec2<i32>(1, 0), layer, 0)
        + textureLoad(source, c + vec2<i32>(0, 1), layer, 0) + textureLoad(source, c + vec2<i32>(1, 1), layer, 0);
    textureStore(destination, vec2<i32>(id.xy), layer, 0.25 * sum);
}
