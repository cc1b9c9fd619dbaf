// BIRSM injection (thesis §3.3, eqs. 3.3-3.5; docs/birsm.md "The method in short", step 2): every lit RSM texel adds its flux to
// the slices of the families of its normal around p_a·N, at texels around (p_u·R, p_v·R), p being
// its position in the scene's normalized [0,1]³ box (splatted linearly over the two nearest
// slices and bilinearly over the four nearest texels, where the thesis took the one it falls in).
// Those level-0 shares are summed into the level-L texels they lie in: the slice images start at
// level L (techniques/birsm/mod.rs `injection_level`; the propagation reads nothing finer). `weighted`: shares
// n_a² to family sign(n_a)·a of each axis; `dominant`: all to the axis of the largest |n_a|.
// Integer atomics in fixed point make the scatter exact and order-independent: the sum over all
// slice texels equals the RSM's flux up to rounding, and repeated frames are bit-identical.
// With DIRECTIONAL, each share's luminance L = r + g + b also adds L·o (x, y, z; signed, two's
// complement) and L·(o_u² + o_v²), o its moment-space offset from the texel's centre in units of
// the moment unit (techniques/birsm/mod.rs `moment_unit`): seven words a texel instead of three.
// With B > 1 the scatter reads the coarsest merged VPLs of reduce.wgsl (1/B² of the texels), and
// then, with FALLBACK (`cs_fallback`), level by level down to the RSM, the VPLs (texels at the
// last) of the blocks reduce.wgsl listed as not wholly merged, each with the share (1 − α) of its
// block that was not merged. The list keeps the SIMD lanes
// full: run over all texels, most of which return at once, the few left each held a whole group
// of lanes.
// Golden model: techniques/birsm/reference.rs `inject_rsm`.

override DIRECTIONAL: bool = false;
override FALLBACK: bool = false;

struct InjectParams {
    volume_min: vec4<f32>,
    volume_inv_size: vec4<f32>,
    // slices: slices N; resolution: slice resolution R; dominant: 1 = dominant injection; rsm_resolution: RSM resolution.
    slices: u32,
    resolution: u32,
    dominant: u32,
    rsm_resolution: u32,
    // x: fixed-point scale (units per stored-flux unit); y: the moments' scale.
    scale: vec4<f32>,
    // xyz: moment-space aspect (size / max size) divided by the moment unit.
    moments: vec4<f32>,
    // x: the texels written per side, R >> L; y: the level L they are
    // (techniques/birsm/mod.rs `injection_level`).
    grid: vec4<u32>,
};

// The RSM (or the merged RSM), a layer per light view: invocation z reads layer z.
@group(0) @binding(0) var rsm_position: texture_2d_array<f32>;
@group(0) @binding(1) var rsm_normal: texture_2d_array<f32>;
@group(0) @binding(2) var rsm_flux: texture_2d_array<f32>;
// One buffer per axis: [sign][slice][v][u][rgb], u32 fixed point.
@group(0) @binding(3) var<storage, read_write> acc_x: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> acc_y: array<atomic<u32>>;
@group(0) @binding(5) var<storage, read_write> acc_z: array<atomic<u32>>;
@group(0) @binding(6) var<storage, read> params_block: InjectParams;
// The parameters, copied at the top of every entry point: lavapipe loads a storage buffer at
// a uniform offset once for all lanes only outside any branch or loop (an early return puts
// the rest of the shader in one), else lane by lane (DEVELOPERS.md).
var<private> params: InjectParams;
// With FALLBACK: reduce.wgsl's merged positions, α in w.
@group(0) @binding(7) var merged: texture_2d_array<f32>;
// With FALLBACK: the blocks not wholly merged (reduce.wgsl `rest`): the indirect dispatch's
// workgroups (x, y, z), their count, then layer · blocks² + block per entry.
@group(0) @binding(8) var<storage, read> rest: array<u32>;

struct Split {
    index: array<u32, 2>,
    weight: array<f32, 2>,
};

// The two cells nearest to normalized coordinate c (centres at (i + ½)/count) and their linear
// weights, clamped to the grid.
fn split(c: f32, count: u32) -> Split {
    let x = c * f32(count) - 0.5;
    let x0 = floor(x);
    let hi = i32(count) - 1;
    var out: Split;
    out.index[0] = u32(clamp(i32(x0), 0, hi));
    out.index[1] = u32(clamp(i32(x0) + 1, 0, hi));
    out.weight[0] = 1.0 - (x - x0);
    out.weight[1] = x - x0;
    return out;
}

// The level-0 split of in-plane coordinate c, its two texels mapped to the level-L texels they
// lie in; where both lie in one, it takes the whole share (weight 1 and 0).
fn split_plane(c: f32) -> Split {
    var out = split(c, params.resolution);
    let shift = params.grid.y;
    out.index[0] = out.index[0] >> shift;
    out.index[1] = out.index[1] >> shift;
    if out.index[0] == out.index[1] {
        out.weight[0] = out.weight[0] + out.weight[1];
        out.weight[1] = 0.0;
    }
    return out;
}

fn add(axis: u32, index: u32, value: u32) {
    switch axis {
        case 0u: {
            atomicAdd(&acc_x[index], value);
        }
        case 1u: {
            atomicAdd(&acc_y[index], value);
        }
        default: {
            atomicAdd(&acc_z[index], value);
        }
    }
}

@compute @workgroup_size(8, 8, 1)
fn cs_inject(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let res = params.rsm_resolution;
    if id.x >= res || id.y >= res {
        return;
    }
    scatter(vec2<i32>(id.xy), id.z);
}

// With FALLBACK: the texels of the listed blocks, four per block, in a grid-stride loop.
@compute @workgroup_size(64)
fn cs_fallback(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) count: vec3<u32>) {
    params = params_block;
    let res = params.rsm_resolution;
    let half = (res + 1u) / 2u;
    let texels = 4u * rest[3];
    for (var i = id.x; i < texels; i += count.x * 64u) {
        let entry = rest[4u + i / 4u];
        let layer = entry / (half * half);
        let block = entry % (half * half);
        let sub = i % 4u;
        let texel = 2u * vec2<u32>(block % half, block / half) + vec2<u32>(sub & 1u, sub >> 1u);
        if texel.x < res && texel.y < res {
            scatter(vec2<i32>(texel), layer);
        }
    }
}

// One RSM texel's (or merged VPL's) scatter.
fn scatter(texel: vec2<i32>, layer: u32) {
    var flux = textureLoad(rsm_flux, texel, layer, 0).rgb;
    if FALLBACK {
        let alpha = textureLoad(merged, texel / 2, layer, 0).w;
        if alpha >= 1.0 {
            return;
        }
        flux *= 1.0 - alpha;
    }
    if max(flux.r, max(flux.g, flux.b)) <= 0.0 {
        return;
    }
    let p = (textureLoad(rsm_position, texel, layer, 0).xyz - params.volume_min.xyz) * params.volume_inv_size.xyz;
    let n = textureLoad(rsm_normal, texel, layer, 0).xyz;
    // Ties go to the first axis (the golden model does the same).
    var dominant = 0u;
    if abs(n.z) > max(abs(n.x), abs(n.y)) {
        dominant = 2u;
    } else if abs(n.y) > abs(n.x) {
        dominant = 1u;
    }
    // One call per axis with the axis a constant: each adds to its own axis' buffer only
    // (lavapipe runs every side of a branch, and `add` chooses the buffer by one).
    scatter_axis(0u, flux, p, n, dominant);
    scatter_axis(1u, flux, p, n, dominant);
    scatter_axis(2u, flux, p, n, dominant);
}

// `scatter`'s share of axis `axis`: normalized position p, normal n, the dominant axis.
fn scatter_axis(axis: u32, flux: vec3<f32>, p: vec3<f32>, n: vec3<f32>, dominant: u32) {
    let slices = params.slices;
    let r = params.grid.x;
    var w = n[axis] * n[axis];
    if params.dominant == 1u {
        w = select(0.0, 1.0, axis == dominant);
    }
    let sign = select(0u, 1u, n[axis] < 0.0);
    // Linear splat over the two nearest slices, bilinear over the four nearest texels: the
    // injected light moves continuously with the VPL (no popping as it crosses a slice).
    let sj = split(p[axis], slices);
    let su = split_plane(p[(axis + 1u) % 3u]);
    let sv = split_plane(p[(axis + 2u) % 3u]);
    // Loops over the shares that exist, not over all eight: lavapipe runs a loop only while a
    // lane is in it, but both sides of a branch always (a skipped share's seven atomics ran
    // masked). No share where the axis takes nothing; one texel per in-plane axis where the
    // level-0 split lies in one level-L texel (three times in four at the default).
    let count_j = select(0u, select(1u, 2u, sj.weight[1] > 0.0), w > 0.0);
    let count_v = select(1u, 2u, sv.weight[1] > 0.0);
    let count_u = select(1u, 2u, su.weight[1] > 0.0);
    let words = select(3u, 7u, DIRECTIONAL);
    for (var a = 0u; a < count_j; a++) {
        let j = select(sj.index[0], sj.index[1], a == 1u);
        let wj = w * select(sj.weight[0], sj.weight[1], a == 1u);
        for (var b = 0u; b < count_v; b++) {
            let v = select(sv.index[0], sv.index[1], b == 1u);
            let wv = wj * select(sv.weight[0], sv.weight[1], b == 1u);
            for (var c = 0u; c < count_u; c++) {
                let u = select(su.index[0], su.index[1], c == 1u);
                let share = wv * select(su.weight[0], su.weight[1], c == 1u);
                // Zero shares add nothing.
                if share <= 0.0 {
                    continue;
                }
                let index = (((sign * slices + j) * r + v) * r + u) * words;
                let value = vec3<u32>(flux * share * params.scale.x + 0.5);
                add(axis, index, value.x);
                add(axis, index + 1u, value.y);
                add(axis, index + 2u, value.z);
                if DIRECTIONAL {
                    let lum = (flux.r + flux.g + flux.b) * share;
                    var centre: vec3<f32>;
                    centre[axis] = (f32(j) + 0.5) / f32(slices);
                    centre[(axis + 1u) % 3u] = (f32(u) + 0.5) / f32(r);
                    centre[(axis + 2u) % 3u] = (f32(v) + 0.5) / f32(r);
                    let o = (p - centre) * params.moments.xyz;
                    let m1 = lum * o * params.scale.y;
                    add(axis, index + 3u, bitcast<u32>(i32(floor(m1.x + 0.5))));
                    add(axis, index + 4u, bitcast<u32>(i32(floor(m1.y + 0.5))));
                    add(axis, index + 5u, bitcast<u32>(i32(floor(m1.z + 0.5))));
                    let ou = o[(axis + 1u) % 3u];
                    let ov = o[(axis + 2u) % 3u];
                    add(axis, index + 6u, u32(lum * (ou * ou + ov * ov) * params.scale.y + 0.5));
                }
            }
        }
    }
}
