// BIRSM injection, first half with B > 1 (techniques/birsm/mod.rs `BirsmSettings::rsm_block`), one
// of the log2 B levels of the reduction: each 2 × 2 block of RSM texels (or, from the second
// level on, of the level below's merged VPLs, read the same way) becomes one VPL — flux Σ Φ_i, the luminance-weighted mean
// position and normal — where its lit texels lie on one surface: within two texels of the
// finest slice level the propagation tells apart (techniques/birsm/mod.rs `merge_cells`) of each other and with normals within ~8° (cosine 0.99) of the mean. Its weight α falls
// linearly to 0 at four texels and at ~18° (cosine 0.95), so that a moving light fades a block
// from one VPL to four instead of jumping; the VPL carries α·Σ Φ_i and each texel is injected
// again with (1 − α) of its own flux (inject.wgsl with FALLBACK). Injection then scatters about
// 1/B² as many VPLs, for the same light: exact for a flat block inside one splat cell,
// second order in the block's extent otherwise.
// Golden model: techniques/birsm/reference.rs `reduce_rsm`.

struct ReduceParams {
    volume_min: vec4<f32>,
    volume_inv_size: vec4<f32>,
    // rsm_resolution: RSM resolution; merge_cells: cells per unit of the normalized box (`merge_cells`).
    rsm_resolution: u32,
    merge_cells: u32,
    unused0: u32,
    unused1: u32,
};

// A layer per light view: invocation z reduces layer z.
@group(0) @binding(0) var rsm_position: texture_2d_array<f32>;
@group(0) @binding(1) var rsm_normal: texture_2d_array<f32>;
@group(0) @binding(2) var rsm_flux: texture_2d_array<f32>;
@group(0) @binding(3) var<storage, read> params_block: ReduceParams;
// The parameters, copied at the top of every entry point: lavapipe loads a storage buffer at
// a uniform offset once for all lanes only outside any branch or loop (an early return puts
// the rest of the shader in one), else lane by lane (DEVELOPERS.md).
var<private> params: ReduceParams;
// The merged VPLs: world position and α in w, normal, flux (α·Σ Φ_i).
@group(0) @binding(4) var out_position: texture_storage_2d_array<rgba32float, write>;
@group(0) @binding(5) var out_normal: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(6) var out_flux: texture_storage_2d_array<rgba16float, write>;
// The blocks not wholly merged (α < 1 with lit texels), for inject.wgsl `cs_fallback`: [0..3]
// the indirect dispatch's workgroups (x, y, z), [3] their count, then layer · blocks² + block
// each. Zeroed before the pass.
@group(0) @binding(7) var<storage, read_write> rest: array<atomic<u32>>;

// The cosines between a texel's normal and the block's mean over which α falls from 1 to 0.
const FULL_COSINE: f32 = 0.99;
const NO_COSINE: f32 = 0.95;

@compute @workgroup_size(8, 8, 1)
fn cs_reduce(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let res = i32(params.rsm_resolution);
    let half_res = (res + 1) / 2;
    if i32(id.x) >= half_res || i32(id.y) >= half_res {
        return;
    }
    var flux = vec3<f32>(0.0);
    var lum = 0.0;
    var position = vec3<f32>(0.0);
    var normal = vec3<f32>(0.0);
    var lo = vec3<f32>(3.4e38);
    var hi = vec3<f32>(-3.4e38);
    var normals: array<vec3<f32>, 4>;
    var lit: array<bool, 4>;
    for (var i = 0; i < 4; i++) {
        let texel = vec2<i32>(id.xy) * 2 + vec2<i32>(i % 2, i / 2);
        if texel.x >= res || texel.y >= res {
            continue;
        }
        let f = textureLoad(rsm_flux, texel, id.z, 0).rgb;
        if max(f.r, max(f.g, f.b)) <= 0.0 {
            continue;
        }
        let p = textureLoad(rsm_position, texel, id.z, 0).xyz;
        let n = textureLoad(rsm_normal, texel, id.z, 0).xyz;
        let l = f.r + f.g + f.b;
        flux += f;
        lum += l;
        position += l * p;
        normal += l * n;
        lo = min(lo, p);
        hi = max(hi, p);
        normals[i] = n;
        lit[i] = true;
    }
    var alpha = 0.0;
    var mean = vec3<f32>(0.0);
    var n_mean = vec3<f32>(0.0, 0.0, 1.0);
    if lum > 0.0 && dot(normal, normal) > 0.0 {
        mean = position / lum;
        n_mean = normalize(normal);
        var cosine = 1.0;
        for (var i = 0; i < 4; i++) {
            if lit[i] {
                cosine = min(cosine, dot(normals[i], n_mean));
            }
        }
        let extent = (hi - lo) * params.volume_inv_size.xyz * f32(params.merge_cells);
        let e = max(extent.x, max(extent.y, extent.z));
        let by_extent = clamp(2.0 - 2.0 * e, 0.0, 1.0);
        let by_normal = clamp((cosine - NO_COSINE) / (FULL_COSINE - NO_COSINE), 0.0, 1.0);
        alpha = by_extent * by_normal;
    }
    if lum > 0.0 && alpha < 1.0 {
        let blocks = u32(half_res) * u32(half_res);
        let e = atomicAdd(&rest[3], 1u);
        atomicStore(&rest[4u + e], id.z * blocks + id.y * u32(half_res) + id.x);
        // Workgroups of 64 for four texels a block, at most 65535 (the fallback loops).
        atomicMax(&rest[0], min((4u * (e + 1u) + 63u) / 64u, 65535u));
        atomicStore(&rest[1], 1u);
        atomicStore(&rest[2], 1u);
    }
    textureStore(out_position, vec2<i32>(id.xy), id.z, vec4<f32>(mean, alpha));
    textureStore(out_normal, vec2<i32>(id.xy), id.z, vec4<f32>(n_mean, 0.0));
    textureStore(out_flux, vec2<i32>(id.xy), id.z, vec4<f32>(flux * alpha, 0.0));
}
