// BIRSM propagation transfer (thesis eqs. 3.1-3.2; SPEC §2.5): slice j of family ±a receives
//     transfer(j) = Σ_{k=1..T} spread(j ∓ k, k),
// the source slice spread like a Lambertian emitter at distance k·Δ: three B-spline components
// of widths 0.95·k·Δ·2^i (mip levels lod(k) + i, each blending two neighbouring levels by the
// fraction of lod(k), as the thesis blends two levels), weighted to follow the kernel's long tail,
// scaled down where wider than the plane; reads outside the plane are zero (the light left
// through the box's side). Derivation: techniques/birsm/mod.rs `KERNEL_WIDTH_PER_DISTANCE`.
// Filtering is done here with texel loads, so the result does not depend on the sampler's
// precision. Writes the family's light volume.
// Golden model: techniques/birsm/reference.rs `transfer`, `propagate`.

struct PropagateParams {
    // x: axis; y: 1 = family -axis; z: slices N; w: transfers T.
    config: vec4<u32>,
    // x: slice resolution R; y: volume resolution V; z: mip levels; w: offset of this axis'
    // lods in `lods`.
    sizes: vec4<u32>,
};

@group(0) @binding(0) var slices: texture_2d_array<f32>;
@group(0) @binding(1) var<storage, read> lods: array<f32>;
@group(0) @binding(2) var<storage, read> params: PropagateParams;
@group(0) @binding(3) var volume: texture_storage_3d<rgba16float, write>;


fn texel(level: u32, layer: i32, c: vec2<i32>, s: i32) -> vec3<f32> {
    if any(c < vec2<i32>(0)) || any(c >= vec2<i32>(s)) {
        return vec3<f32>(0.0);
    }
    return textureLoad(slices, c, layer, i32(level)).rgb;
}

fn bilinear(level: u32, layer: i32, uv: vec2<f32>) -> vec3<f32> {
    let s = i32(params.sizes.x >> level);
    let x = uv * f32(s) - 0.5;
    let x0 = floor(x);
    let f = x - x0;
    let i0 = vec2<i32>(x0);
    let a = texel(level, layer, i0, s);
    let b = texel(level, layer, i0 + vec2<i32>(1, 0), s);
    let c = texel(level, layer, i0 + vec2<i32>(0, 1), s);
    let d = texel(level, layer, i0 + vec2<i32>(1, 1), s);
    let top = a + (b - a) * f.x;
    let bottom = c + (d - c) * f.x;
    return top + (bottom - top) * f.y;
}

@compute @workgroup_size(4, 4, 4)
fn cs_propagate(@builtin(global_invocation_id) id: vec3<u32>) {
    let v = params.sizes.y;
    let n = i32(params.config.z);
    if id.x >= v || id.y >= v || i32(id.z) >= n {
        return;
    }
    let uv = (vec2<f32>(id.xy) + 0.5) / f32(v);
    let j = i32(id.z);
    let max_level = params.sizes.z - 1u;
    var sum = vec3<f32>(0.0);
    for (var k = 1; k <= i32(params.config.w); k++) {
        var source = j - k;
        if params.config.y == 1u {
            source = j + k;
        }
        if source < 0 || source >= n {
            break;
        }
        let lod = lods[params.sizes.w + u32(k - 1)];
        let base = floor(lod);
        let frac = lod - base;
        var reads: array<vec3<f32>, 4>;
        for (var i = 0u; i < 4u; i++) {
            reads[i] = bilinear(min(u32(base) + i, max_level), source, uv);
        }
        // Weights of the kernel's three components (techniques/birsm/mod.rs `KERNEL_WEIGHTS`).
        var kernel = array<f32, 3>(0.2329, 0.4950, 0.2721);
        for (var i = 0u; i < 3u; i++) {
            let beyond = max(lod + f32(i) - f32(max_level), 0.0);
            let weight = kernel[i] * exp2(-2.0 * beyond);
            sum += weight * (reads[i] + (reads[i + 1u] - reads[i]) * frac);
        }
    }
    textureStore(volume, vec3<i32>(id), vec4<f32>(sum, 0.0));
}
