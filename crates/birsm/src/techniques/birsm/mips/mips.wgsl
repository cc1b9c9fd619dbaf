// BIRSM mip chains (thesis §3.4; docs/birsm.md "The method in short", step 3), for every slice
// of a family at once: each texel of the level above splits its light linearly between the
// two texels of this level nearest to it, per axis (taps 1/8, 3/8, 3/8, 1/8 over four texels,
// clamped at the edges; techniques/birsm/mod.rs `MIP_TAPS`), each weighted by the share this
// level's spread keeps in the plane over the share the level above kept (`child_weight`).
// Slice texels hold flux per level-0 texel (a level-l texel stands for 4^l level-0 texels).
// Golden model: techniques/birsm/reference.rs `build_mips`.

@group(0) @binding(0) var source: texture_2d_array<f32>;
@group(0) @binding(1) var destination: texture_storage_2d_array<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(destination);
    if id.x >= size.x || id.y >= size.y || id.z >= textureNumLayers(destination) {
        return;
    }
    let c = vec2<i32>(id.xy) * 2 - vec2<i32>(1);
    let layer = i32(id.z);
    let last = vec2<i32>(textureDimensions(source)) - vec2<i32>(1);
    let w = array<f32, 4>(0.125, 0.375, 0.375, 0.125);
    let cw = 1.0 / f32(textureDimensions(source).x);
    var sum = vec4<f32>(0.0);
    for (var j = 0; j < 4; j++) {
        for (var i = 0; i < 4; i++) {
            let t = clamp(c + vec2<i32>(i, j), vec2<i32>(0), last);
            let k = child_weight((vec2<f32>(t) + 0.5) * cw, cw);
            sum += (w[i] * w[j] * k.x * k.y) * textureLoad(source, t, layer, 0);
        }
    }
    textureStore(destination, vec2<i32>(id.xy), layer, sum);
}

// techniques/birsm/mod.rs `mip_child_weight`, per axis.
fn child_weight(x: vec2<f32>, w: f32) -> vec2<f32> {
    return vec2<f32>(
        plane_share(x.x, 2.0 * LEVEL_SPREAD * w) / plane_share(x.x, LEVEL_SPREAD * w),
        plane_share(x.y, 2.0 * LEVEL_SPREAD * w) / plane_share(x.y, LEVEL_SPREAD * w),
    );
}
