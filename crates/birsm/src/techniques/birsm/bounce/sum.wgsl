// BIRSM bounces: the ambient cube the gather reads is the sum of every bounce's, texel by texel
// (the atlases have one layout, edge cells included): total_out = total_in + bounce.

@group(0) @binding(0) var total_in: texture_3d<f32>;
@group(0) @binding(1) var bounce: texture_3d<f32>;
@group(0) @binding(2) var total_out: texture_storage_3d<rgba16float, write>;

@compute @workgroup_size(4, 4, 4)
fn cs_sum(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id >= textureDimensions(total_out)) {
        return;
    }
    let c = vec3<i32>(id);
    textureStore(total_out, c, textureLoad(total_in, c, 0) + textureLoad(bounce, c, 0));
}
