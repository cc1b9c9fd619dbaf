// BIRSM mip chains (thesis §3.4; docs/birsm.md "The method in short", step 3), for every slice
// of a family at once: each texel of the level above splits its light linearly between the
// two texels of this level nearest to it, per axis (taps 1/8, 3/8, 3/8, 1/8 over four texels,
// clamped at the edges; techniques/birsm/mod.rs `MIP_TAPS`), each weighted by the share this
// level's spread keeps in the plane over the share the level above kept (`child_weights`, a
// table per level: mod.rs `mip_child_weight`). Each pair of neighbouring taps is one bilinear
// sample at their weighted position: four samples instead of sixteen loads (the pass 19 → 9 ms
// on `cornell` here, against sixteen loads with the weights computed for each of them).
// Slice texels hold flux per level-0 texel (a level-l texel stands for 4^l level-0 texels).
// Golden model: techniques/birsm/reference.rs `build_mips`.

@group(0) @binding(0) var source: texture_2d_array<f32>;
@group(0) @binding(1) var destination: texture_storage_2d_array<rgba16float, write>;
// Bilinear, clamp-to-edge: each read is two taps per axis.
@group(0) @binding(2) var source_sampler: sampler;
// The source level's child weights by texel index, one axis (techniques/birsm/mod.rs
// `mip_child_weight`; 1 but within a few texels of the edges).
@group(0) @binding(3) var<storage, read> child_weights: array<f32>;

@compute @workgroup_size(8, 8, 1)
fn cs_downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(destination);
    if id.x >= size.x || id.y >= size.y || id.z >= textureNumLayers(destination) {
        return;
    }
    let c = vec2<i32>(id.xy) * 2 - vec2<i32>(1);
    let layer = i32(id.z);
    let last = vec2<i32>(textureDimensions(source)) - vec2<i32>(1);
    let source_size = vec2<f32>(textureDimensions(source));
    // Per axis, the four taps as two pairs of neighbouring texels, each read by one bilinear
    // sample between them at the pair's weighted position (clamped taps fall on one texel).
    var at: array<vec2<f32>, 2>;
    var weight: array<vec2<f32>, 2>;
    for (var p = 0; p < 2; p++) {
        let t0 = clamp(c + vec2<i32>(2 * p), vec2<i32>(0), last);
        let t1 = clamp(c + vec2<i32>(2 * p + 1), vec2<i32>(0), last);
        let a0 = select(0.125, 0.375, p == 1);
        let a1 = select(0.375, 0.125, p == 1);
        let w0 = a0 * vec2<f32>(child_weights[t0.x], child_weights[t0.y]);
        let w1 = a1 * vec2<f32>(child_weights[t1.x], child_weights[t1.y]);
        weight[p] = w0 + w1;
        at[p] = (vec2<f32>(t0) + 0.5 + vec2<f32>(t1 - t0) * w1 / (w0 + w1)) / source_size;
    }
    var sum = vec4<f32>(0.0);
    for (var q = 0; q < 2; q++) {
        for (var p = 0; p < 2; p++) {
            let uv = vec2<f32>(at[p].x, at[q].y);
            sum += (weight[p].x * weight[q].y) * textureSampleLevel(source, source_sampler, uv, layer, 0.0);
        }
    }
    textureStore(destination, vec2<i32>(id.xy), layer, sum);
}
