// BIRSM bounces: the ambient cube the gather reads is the sum of every bounce's:
// total_out = total_in + bounce, texel by texel of the total's atlas (edge cells included), the
// bounce's cube — on the bounces' coarser grid — read trilinearly at each cell's centre.
// Prepended: shaders/cubic.wgsl, shaders/ambient_cube.wgsl.

@group(0) @binding(0) var total_in: texture_3d<f32>;
@group(0) @binding(1) var bounce: texture_3d<f32>;
@group(0) @binding(2) var bounce_sampler: sampler;
@group(0) @binding(3) var total_out: texture_storage_3d<rgba16float, write>;

@compute @workgroup_size(4, 4, 4)
fn cs_sum(@builtin(global_invocation_id) id: vec3<u32>) {
    let dims = textureDimensions(total_out);
    if any(id >= dims) {
        return;
    }
    // The atlas is N × N × 6(N + 2P): face f's block of N + 2P, its cell z at depth P + z.
    let n = dims.x;
    let block = dims.z / 6u;
    let pad = (block - n) / 2u;
    let face = id.z / block;
    let z = u32(clamp(i32(id.z % block) - i32(pad), 0, i32(n) - 1));
    let p = (vec3<f32>(f32(id.x), f32(id.y), f32(z)) + 0.5) / f32(n);
    let c = cube_coord(p, face, vec3<f32>(textureDimensions(bounce)), pad);
    let light = textureSampleLevel(bounce, bounce_sampler, c, 0.0);
    let texel = vec3<i32>(id);
    textureStore(total_out, texel, textureLoad(total_in, texel, 0) + vec4<f32>(light.rgb, 0.0));
}
