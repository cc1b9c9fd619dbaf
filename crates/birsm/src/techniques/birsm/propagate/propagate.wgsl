// BIRSM propagation transfer (thesis eqs. 3.1-3.2; docs/birsm.md): slice j of family ±a receives
//     transfer(j) = Σ_{k=1..T} spread(j ∓ k, k),
// the source slice spread like a Lambertian emitter at distance k·Δ: three B-spline components
// of widths 0.8·k·Δ·2^i (mip levels lod(k) + i for 0.7·k·Δ·2^i, each blending two neighbouring
// levels by the fraction of lod(k), as the thesis blends two levels), weighted to follow the
// kernel's long tail; each read (clamped to the edge) times the share of its spread the plane
// holds, in the shape a plane of uniform sources has (`inside`; the light spread past the plane
// is lost, as in the walls there). Derivation: techniques/birsm/mod.rs
// `KERNEL_WIDTH_PER_DISTANCE`, `level_read_factor`; docs/birsm.md "The plane's edges".
// The slices are read with the sampler's bilinear filter (one sample instead of four texel loads
// and their bounds checks; `bilinear`). Its weights are as precise as the device's filtering:
// float on lavapipe, 8 bits of sub-texel position on most GPUs (a read at most 1/512 texel off).
// Two stages, so that the cost does not grow with T (a convolution pyramid): `cs_groups` sums
// each group of transfers whose finest read is the same level on the nodes of a grid of twice
// that level's resolution, (2R >> ⌊lod⌋ + 1)² per slice, where that is coarser than the volume,
// else at the volume's texels (techniques/birsm/mod.rs `transfer_groups`, which shows why that is
// exact) into a buffer;
// `cs_collect` interpolates every group bilinearly at the volume's texels, adds them and
// writes the family's light volume.
// The first groups of at most 16 transfers each (all of the default's) are summed by `cs_walk`
// instead, a pipeline per group specialised to it: one invocation per sample of the group's grid
// walks the slices, reads each slice's levels once and adds them to the receivers downstream of
// it, where `cs_groups` read every source once per receiver and transfer. The same sums in
// another order. The walkers are chained, the last group first: each adds the next group's
// sums, attenuated by its own optical depth, to its own (WALK_CHAIN), so `cs_collect` reads
// group 0 only, and where every group is walked group 0's walker writes the volume
// (WALK_VOLUME) and `cs_collect` does not run.
// With DIRECTIONAL the moment slices are spread by the same kernel, and the volume's alpha gets
// the sources' in-plane variance times luminance, L·σ² = M2 − (M1_u² + M1_v²)/L, a second
// volume the first moments and L. With OCCLUSION transfer k is attenuated by exp(-Σ τ) over the
// slices j ∓ d, d = 3 … k - 2, each read at transfer d's level: the cone from the receiver to
// the source is about that wide there (techniques/birsm/opacity.rs). The part of that sum over
// the group's own transfers is taken at the group's texel centres; the part over the groups
// before it (Δ, their sums' w) at the volume's texels, in `cs_collect`, so that a blocker near
// the receiver keeps its sharp edge.
// Golden model: techniques/birsm/reference.rs `transfer`, `group_plane`, `collect`.

override DIRECTIONAL: bool = false;
override OCCLUSION: bool = false;


struct PropagateParams {
    // axis: axis; negative: 1 = family -axis; slices: slices N; transfers: transfers T.
    axis: u32,
    negative: u32,
    slices: u32,
    transfers: u32,
    // x: slice resolution R; y: volume resolution V; z: mip levels; w: the samples of the
    // groups `cs_walk` sums, which come first (`cs_groups` starts after them).
    sizes: vec4<u32>,
    // x: opacity resolution R_o; y: level offset (slice level l reads opacity level l - y); z: its
    // levels.
    opacity: vec4<u32>,
    // x: transfer groups; y: this axis' first entry in `groups`; z, w: the width and height of
    // the family's atlas of group sums (`planes_out`; not read here, `textureDimensions` has
    // them).
    groups: vec4<u32>,
    // x: the slice images' first level L (their mip 0; techniques/birsm/mod.rs
    // `injection_level`); y: its resolution R >> L; z: the family's group samples P; w: 1 = the
    // receiving slice takes half its own light (`BirsmSettings::own_slice`).
    images: vec4<u32>,
};

// One transfer group: x: cells n, plus 1 << 16 for a grid of (n + 1)² nodes at i / n (else the
// volume's n² texel centres); y: first k; z: last k; w: its first column in the atlas.
// `first`: its first sample within the family's P = Σ side² · N (x), its first column in
// `share_table` (y; zw unused).
struct Group {
    v: vec4<u32>,
    first: vec4<u32>,
};

@group(0) @binding(0) var slices: texture_2d_array<f32>;
// The transfer lods: texel (k - 1, axis). Textures rather than storage buffers here and for
// `groups`: lavapipe loads a storage buffer at a computed index lane by lane.
@group(0) @binding(1) var lods: texture_2d<f32>;
@group(0) @binding(2) var<storage, read> params_block: PropagateParams;
// The parameters, copied at the top of every entry point: lavapipe loads a storage buffer at
// a uniform offset once for all lanes only outside any branch or loop (an early return puts
// the rest of the shader in one), else lane by lane (DEVELOPERS.md).
var<private> params: PropagateParams;
@group(0) @binding(3) var volume: texture_storage_3d<rgba16float, write>;
@group(0) @binding(4) var moment_slices: texture_2d_array<f32>;
@group(0) @binding(5) var moment_volume: texture_storage_3d<rgba16float, write>;
@group(0) @binding(6) var opacity: texture_2d_array<f32>;
// The transfer groups: texel (entry, 0) is `v`, (entry, 1) `first`.
@group(0) @binding(7) var groups: texture_2d<u32>;
// The group sums, an atlas of the groups' sample grids side by side: layer j flux (rgb) and
// the group's optical depth Δ (w) for receiving slice j, with DIRECTIONAL layer N + j the
// moments. Written by `cs_groups` (`planes_out`), read by `cs_collect` (`planes_in`).
@group(0) @binding(8) var planes_out: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(9) var planes_in: texture_2d_array<f32>;
// Bilinear within a level, clamp-to-edge (`bilinear`).
@group(0) @binding(10) var slice_sampler: sampler;
// The plane's-edge terms at every group sample, a factor per axis: column = the group's
// `first.y` + the sample's coordinate, rows 3k + i the share of transfer k's component i (k = 0
// the own slice), rows 3(T + 1) + 2l and + 1 level l's read factor and share
// (techniques/birsm/propagate `share_table`).
@group(0) @binding(11) var share_table: texture_2d<f32>;
// This invocation's columns in `share_table`, for u and v.
var<private> share_columns: vec2<u32>;

struct Texels {
    flux: vec3<f32>,
    moments: vec4<f32>,
};

fn lerp_texels(a: Texels, b: Texels, f: f32) -> Texels {
    var t: Texels;
    t.flux = a.flux + (b.flux - a.flux) * f;
    if DIRECTIONAL {
        t.moments = a.moments + (b.moments - a.moments) * f;
    }
    return t;
}

fn lod_of(k: u32) -> f32 {
    return textureLoad(lods, vec2<u32>(k - 1u, params.axis), 0).r;
}

fn group(entry: u32) -> Group {
    return Group(textureLoad(groups, vec2<u32>(entry, 0u), 0), textureLoad(groups, vec2<u32>(entry, 1u), 0));
}

// A bilinear read of slice level `level` (≥ L), clamped to the edge texels (the sampler's).
fn bilinear(level: u32, layer: i32, uv: vec2<f32>) -> Texels {
    return bilinear_mip(level - params.images.x, layer, uv);
}

// `bilinear` of mip `mip` of the slice images (level L + mip).
fn bilinear_mip(mip: u32, layer: i32, uv: vec2<f32>) -> Texels {
    var t: Texels;
    t.flux = textureSampleLevel(slices, slice_sampler, uv, layer, f32(mip)).rgb;
    if DIRECTIONAL {
        t.moments = textureSampleLevel(moment_slices, slice_sampler, uv, layer, f32(mip));
    }
    return t;
}

// The optical depth τ of slice `layer` at slice level `slice_level` (finer ones clamped to the
// opacity's finest), bilinear with clamp-to-edge: the sampler's read, one sample instead of
// four texel loads.
fn depth(slice_level: u32, layer: i32, uv: vec2<f32>) -> f32 {
    return textureSampleLevel(opacity, slice_sampler, uv, layer, f32(opacity_level(slice_level))).r;
}

// The opacity level read for slice level `slice_level`: level − log2(R / R_o), clamped to the
// opacity's levels.
fn opacity_level(slice_level: u32) -> u32 {
    return min(u32(max(i32(slice_level) - i32(params.opacity.y), 0)), params.opacity.z - 1u);
}

// Slice `source` of transfer k (1-based) into slice j, or -1 outside the slices.
fn source_slice(j: i32, k: i32) -> i32 {
    var source = j - k;
    if params.negative == 1u {
        source = j + k;
    }
    if source < 0 || source >= i32(params.slices) {
        return -1;
    }
    return source;
}

// The optical depth of the slices between receiver j and the source of transfer k: the
// running sum's term d = k - 2 (a margin of one slice at the source, two at the receiver),
// read at transfer d's level; zero where there is none.
fn depth_term(j: i32, k: i32, uv: vec2<f32>) -> f32 {
    let d = k - 2;
    if d <= 2 {
        return 0.0;
    }
    var layer = j - d;
    if params.negative == 1u {
        layer = j + d;
    }
    if layer < 0 || layer >= i32(params.slices) {
        return 0.0;
    }
    let level = min(u32(floor(lod_of(u32(d)))), params.sizes.z - 1u);
    return depth(level, layer, uv);
}

// Slice `source` spread by the kernel at transfer lod `lod` (transfer k; 0: the own slice), read at uv: levels ⌊lod⌋ … ⌊lod⌋ + 3
// bilinearly, component i blending levels ⌊lod⌋ + i and + i + 1 by the fraction of lod, times its
// weight (techniques/birsm/mod.rs `KERNEL_WEIGHTS`), each read times its plane's-edge factor
// (`inside`) and the component times `blend_correction`.
// Levels below L are read as L: at the volume's texel centres, where the groups that read them
// sit, that is exact (techniques/birsm/mod.rs `injection_level`). Model: reference.rs
// `kernel_spread`.
fn kernel_spread(k: u32, lod: f32, source: i32, uv: vec2<f32>) -> Texels {
    let max_level = params.sizes.z - 1u;
    let base = floor(lod);
    var reads: array<Texels, 4>;
    for (var i = 0u; i < 4u; i++) {
        reads[i] = bilinear(clamp(u32(max(base, 0.0)) + i, params.images.x, max_level), source, uv);
    }
    var out: Texels;
    let kernel = array<f32, 3>(0.2329, 0.4950, 0.2721);
    for (var i = 0u; i < 3u; i++) {
        let l = max(base, 0.0) + f32(i);
        let corr = blend_correction(3u * k + i, l, lod - base);
        out = add_texels(out, reads[i], kernel[i] * (1.0 - (lod - base)) * inside(l) * corr);
        out = add_texels(out, reads[i + 1u], kernel[i] * (lod - base) * inside(l + 1.0) * corr);
    }
    return out;
}

// The read factors of the levels `factor_lo` … `factor_lo` + FACTOR_LEVELS − 1 at this
// invocation's sample (`fill_factors`; techniques/birsm/mod.rs `level_read_factor`, both axes).
const FACTOR_LEVELS: u32 = 12u;
var<private> factor_lo: u32;
var<private> factors: array<f32, FACTOR_LEVELS>;
// `level_share` of the same levels (for `blend_correction`).
var<private> shares: array<f32, FACTOR_LEVELS>;

// What a read of slice level `level` (clamp-to-edge, any level, also beyond the coarsest) at
// this invocation's sample is multiplied by (techniques/birsm/mod.rs `level_read_factor`).
fn inside(level: f32) -> f32 {
    return factors[min(u32(level) - factor_lo, FACTOR_LEVELS - 1u)];
}

// Row `row` of `share_table` at this invocation's sample: its u factor times its v factor.
fn table_term(row: u32) -> f32 {
    return textureLoad(share_table, vec2<u32>(share_columns.x, row), 0).r
        * textureLoad(share_table, vec2<u32>(share_columns.y, row), 0).r;
}

// Sets this invocation's `share_table` columns (the group's first, `first`, plus its sample
// `c`) and fills `factors` and `shares` for the levels of transfer lods `lod_lo` … `lod_hi`
// (their ⌊lod⌋ … ⌊lod⌋ + 3).
fn fill_factors(lod_lo: f32, lod_hi: f32, first: u32, c: vec2<u32>) {
    share_columns = first + c;
    factor_lo = u32(max(floor(lod_lo), 0.0));
    let hi = min(u32(max(floor(lod_hi), 0.0)) + 3u, factor_lo + FACTOR_LEVELS - 1u);
    let rows = 3u * (params.transfers + 1u);
    for (var l = factor_lo; l <= hi; l++) {
        factors[l - factor_lo] = table_term(rows + 2u * l);
        shares[l - factor_lo] = table_term(rows + 2u * l + 1u);
    }
}

// Blending levels l and l + 1 by `frac` blends their shares; the component's width is
// 2^(l + frac), whose share is row `row` of `share_table`: scaled to it (reference.rs
// `kernel_spread`).
fn blend_correction(row: u32, l: f32, frac: f32) -> f32 {
    let i = min(u32(l) - factor_lo, FACTOR_LEVELS - 2u);
    return table_term(row) / ((1.0 - frac) * shares[i] + frac * shares[i + 1u]);
}

// Stage 1: one texel of one transfer group, flattened over the family's P samples (a run of
// invocations shares a group and a slice).
@compute @workgroup_size(64)
fn cs_groups(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) count: vec3<u32>) {
    params = params_block;
    let index = id.x + id.y * count.x * 64u + params.sizes.w;
    if index >= params.images.z {
        return;
    }
    var g = group(params.groups.y);
    for (var i = 1u; i < params.groups.x; i++) {
        let next = group(params.groups.y + i);
        if index < next.first.x {
            break;
        }
        g = next;
    }
    let n = g.v.x & 0xffffu;
    let nodes = (g.v.x >> 16u) == 1u;
    let s = n + select(0u, 1u, nodes);
    let local = index - g.first.x;
    let c = vec2<u32>(local % s, (local / s) % s);
    let i = vec2<f32>(c);
    var uv = (i + 0.5) / f32(n);
    if nodes {
        uv = i / f32(n);
    }
    let layer = local / (s * s);
    let j = i32(layer);
    var lod_lo = lod_of(g.v.y);
    if g.v.y == 1u && params.images.w == 1u {
        lod_lo = lod_lo - 1.0;
    }
    fill_factors(lod_lo, lod_of(g.v.z), g.first.y, c);
    var sum = vec3<f32>(0.0);
    var moments = vec4<f32>(0.0);
    // The optical depth of this group's transfers so far (those before the group attenuate it
    // in `cs_collect`, at the volume's texels).
    var optical_depth = 0.0;
    // The own slice (images.w, techniques/birsm/mod.rs `BirsmSettings::own_slice`): half of its
    // light (reference.rs `OWN_SLICE_WEIGHT`) lies upstream of its centre, 0 to 1 slice away:
    // spread by the kernel of half a slice, lod(1) - 1.
    if g.v.y == 1u && params.images.w == 1u {
        let own = kernel_spread(0u, lod_of(1u) - 1.0, j, uv);
        sum += 0.5 * own.flux;
        if DIRECTIONAL {
            moments += 0.5 * own.moments;
        }
    }
    for (var k = i32(g.v.y); k <= i32(g.v.z); k++) {
        let source = source_slice(j, k);
        if source < 0 {
            break;
        }
        var t = 1.0;
        if OCCLUSION {
            optical_depth += depth_term(j, k, uv);
            t = exp(-optical_depth);
        }
        let spread = kernel_spread(u32(k), lod_of(u32(k)), source, uv);
        sum += t * spread.flux;
        if DIRECTIONAL {
            moments += t * spread.moments;
        }
    }
    // w: the group's whole optical depth Δ_g, for the groups after it.
    let at = vec2<u32>(g.v.w + c.x, c.y);
    textureStore(planes_out, at, layer, vec4<f32>(sum, optical_depth));
    if DIRECTIONAL {
        textureStore(planes_out, at, layer + params.slices, moments);
    }
}

// `cs_walk`'s capacity: receivers in flight (transfers per group), slice-image mips from L on,
// opacity levels (techniques/birsm/propagate `WALK_RING`, `WALK_LEVELS`, `WALK_DEPTHS`; gi.rs
// checks them).
const WALK_RING: u32 = 16u;
const WALK_LEVELS: u32 = 6u;
const WALK_DEPTHS: u32 = 8u;

// One `cs_walk` pipeline per transfer group, specialised by these (techniques/birsm/propagate
// `WalkKey`): the group's index among its axis' groups, its first transfer a and its K
// transfers, whether it takes the own slice and reads mip 0 by loads, the slice mips and the
// opacity levels it reads (none where DEPTH_LO > DEPTH_HI). Lavapipe runs both sides of every
// branch and samples a computed mip level lane by lane: with these constant, every loop below
// runs exactly its reads, every array index is a constant (the arrays stay in registers) and
// every level read is one level for all lanes.
override WALK_INDEX: u32 = 0u;
override WALK_FIRST: u32 = 1u;
override WALK_TRANSFERS: u32 = 1u;
override WALK_OWN: bool = false;
override WALK_EXACT: bool = false;
override WALK_MIP_LO: u32 = 0u;
override WALK_MIP_HI: u32 = 0u;
override WALK_DEPTH_LO: u32 = 1u;
override WALK_DEPTH_HI: u32 = 0u;
// Whether the next group is walked too and was summed before this one: then each receiver's
// sum adds the next group's (which already holds the groups after it) read bilinearly at this
// group's sample, attenuated by this group's optical depth Δ, and Δ becomes the chain's
// (techniques/birsm/propagate `walk_keys`). `cs_collect` then reads this group's sums only.
override WALK_CHAIN: bool = false;
// With WALK_CHAIN: this sample's place in the next group's sums, for the sampler (`cs_walk`).
var<private> chain_at: vec2<f32>;
// Whether this walker's sums are the light volume: group 0 at the volume's texels with every
// group chained into it. It writes the volume (`store_volume`) and `cs_collect` does not run.
override WALK_VOLUME: bool = false;

fn add_texels(a: Texels, b: Texels, w: f32) -> Texels {
    var t: Texels;
    t.flux = a.flux + w * b.flux;
    if DIRECTIONAL {
        t.moments = a.moments + w * b.moments;
    }
    return t;
}

// The weight of slice mip m (level L + m) in `kernel_spread` of transfer k (0: the own slice) at
// lod `lod`, times `scale`: the kernel's components i blend levels ⌊lod⌋ + i and + i + 1 (each clamped to L … the
// coarsest) by the fraction of lod.
fn level_weights(k: u32, lod: f32, scale: f32) -> array<f32, WALK_LEVELS> {
    let max_level = params.sizes.z - 1u;
    let base = floor(lod);
    let frac = lod - base;
    var out: array<f32, WALK_LEVELS>;
    let kernel = array<f32, 3>(0.2329, 0.4950, 0.2721);
    for (var i = 0u; i < 3u; i++) {
        let weight = scale * kernel[i];
        let l = max(base, 0.0) + f32(i);
        let corr = blend_correction(3u * k + i, l, frac);
        let lo = clamp(u32(max(base, 0.0)) + i, params.images.x, max_level) - params.images.x;
        let hi = clamp(u32(max(base, 0.0)) + i + 1u, params.images.x, max_level) - params.images.x;
        for (var m = 0u; m < WALK_LEVELS; m++) {
            out[m] += select(0.0, weight * (1.0 - frac) * inside(l) * corr, m == lo)
                + select(0.0, weight * frac * inside(l + 1.0) * corr, m == hi);
        }
    }
    return out;
}

// The opacity level of transfer d's optical-depth term (`depth_term`, `depth`).
fn depth_mip(d: u32) -> u32 {
    return opacity_level(min(u32(floor(lod_of(d))), params.sizes.z - 1u));
}

// The receivers in flight: entry m holds receiver s ± (a + m) at slice s, flux, moments and the
// optical depth so far.
struct Ring {
    texels: array<Texels, WALK_RING>,
    depth: array<f32, WALK_RING>,
};

// Writes the ring's last entry, receiver `j` (if it is a slice), and shifts the ring by one,
// `entering` its new first entry.
fn walk_shift(ring: ptr<function, Ring>, entering: Texels, at: vec2<u32>, j: i32) {
    let last = WALK_TRANSFERS - 1u;
    if j >= 0 && j < i32(params.slices) {
        walk_store(at, j, (*ring).texels[last], (*ring).depth[last]);
    }
    // (Counting up: a loop lavapipe unrolls.)
    for (var i = 1u; i < WALK_TRANSFERS; i++) {
        (*ring).texels[WALK_TRANSFERS - i] = (*ring).texels[WALK_TRANSFERS - i - 1u];
        (*ring).depth[WALK_TRANSFERS - i] = (*ring).depth[WALK_TRANSFERS - i - 1u];
    }
    (*ring).texels[0] = entering;
    (*ring).depth[0] = 0.0;
}

// Stores receiver j's sum `t` and optical depth Δ at `at`: with WALK_CHAIN plus the next
// group's sums, read at `chain_at` and attenuated by exp(−Δ), and Δ plus the next group's.
fn walk_store(at: vec2<u32>, j: i32, t: Texels, depth: f32) {
    let layers = i32(params.slices);
    var sum = t;
    var chain_depth = depth;
    if WALK_CHAIN {
        let next = textureSampleLevel(planes_in, slice_sampler, chain_at, j, 0.0);
        let transmittance = exp(-depth);
        sum.flux += transmittance * next.rgb;
        chain_depth += next.w;
        if DIRECTIONAL {
            sum.moments += transmittance * textureSampleLevel(planes_in, slice_sampler, chain_at, j + layers, 0.0);
        }
    }
    if WALK_VOLUME {
        // Group 0 is atlas 0's first group (column 0) at the volume's texels: `at` is the texel.
        store_volume(vec3<i32>(vec2<i32>(at), j), sum);
        return;
    }
    textureStore(planes_out, at, j, vec4<f32>(sum.flux, chain_depth));
    if DIRECTIONAL {
        textureStore(planes_out, at, j + layers, sum.moments);
    }
}

// Ring entry m's step at one slice: its receiver's optical depth grows by its transfer's term
// (the one of `tau`'s levels that is `d`, where the slice two beyond the source lies in the
// volume: `occluded`), and it adds the slice's cached mips, weighted by `w` and the
// transmittance. Called with m a literal, one line per entry, each under a condition that is a
// constant (m < K): Mesa's unroller leaves a loop rolled past a size limit (its count times its
// body), and then the ring, indexed by the loop's counter, lived in memory, lane by lane (as on
// `room`'s first group on y: 7 transfers × 5 mips). Written out, `room`'s propagation took 53–57 ms
// instead of 93–100 (docs/birsm.md "What the light costs", item 19).
fn walk_entry(
    m: u32,
    ring: ptr<function, Ring>,
    cache: ptr<function, array<Texels, WALK_LEVELS>>,
    tau: ptr<function, array<f32, WALK_DEPTHS>>,
    d: u32,
    w: array<f32, WALK_LEVELS>,
    occluded: bool,
) {
    var transmittance = 1.0;
    if occluded {
        for (var q = WALK_DEPTH_LO; q <= WALK_DEPTH_HI; q++) {
            (*ring).depth[m] += select(0.0, (*tau)[q], q == d);
        }
        transmittance = exp(-(*ring).depth[m]);
    }
    for (var l = WALK_MIP_LO; l <= WALK_MIP_HI; l++) {
        (*ring).texels[m] = add_texels((*ring).texels[m], (*cache)[l], transmittance * w[l]);
    }
}

// Stage 1 for a group of at most WALK_RING transfers a … b whose reads fit the arrays
// (techniques/birsm/propagate `walk_key`): one invocation per sample of the group's grid walks
// the slices against the family's direction of travel. Slice s is read once, at the group's
// levels, and adds transfer k to receiver s ± k for every k of the group, where `cs_groups` read
// each source once per receiver and transfer. The receivers in flight are a shift register
// (`Ring`): at slice s, entry m holds receiver s ± (a + m), for which slice s is transfer
// k = a + m, and whose optical depth grows by one term a slice (transfer k's: the slice two
// beyond s, s ± 2, at transfer k − 2's level), as in `cs_groups`. The same sums in another order.
// Workgroups of one row of 8 (one SIMD batch on lavapipe): a coarse group's grid is small (9² or
// 5² samples), and lavapipe runs a workgroup on one thread, so 8 × 8 left its one full
// workgroup walking the slices on one core while the other idled.
@compute @workgroup_size(8, 1, 1)
fn cs_walk(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let g = group(params.groups.y + WALK_INDEX);
    let n = g.v.x & 0xffffu;
    let nodes = (g.v.x >> 16u) == 1u;
    let side = n + select(0u, 1u, nodes);
    // The grid's samples in rows of 8 invocations, row-major over the whole grid (not a
    // workgroup row per grid row, which left 7 of 24 lanes idle on a 17-node side, 37 of 72
    // on a 9-node one).
    if id.x >= side * side {
        return;
    }
    let c = vec2<u32>(id.x % side, id.x / side);
    var uv = (vec2<f32>(c) + 0.5) / f32(n);
    if nodes {
        uv = vec2<f32>(c) / f32(n);
    }
    if WALK_CHAIN {
        // The next group lies on nodes (only the first group can be at the volume's texels):
        // node i at column w + i, and uv · n lies in [0, n], so both taps are its own nodes.
        let next = group(params.groups.y + WALK_INDEX + 1u).v;
        let size = vec2<f32>(textureDimensions(planes_in));
        chain_at = (vec2<f32>(f32(next.w), 0.0) + uv * f32(next.x & 0xffffu) + 0.5) / size;
    }
    let layers = i32(params.slices);
    // Direction of travel: receiver j = s + step · k.
    let step = select(1, -1, params.negative == 1u);
    var lod_lo = lod_of(WALK_FIRST);
    if WALK_OWN {
        lod_lo = lod_lo - 1.0;
    }
    fill_factors(lod_lo, lod_of(WALK_FIRST + WALK_TRANSFERS - 1u), g.first.y, c);
    var weights: array<array<f32, WALK_LEVELS>, WALK_RING>;
    var depth_of: array<u32, WALK_RING>;
    for (var m = 0u; m < WALK_TRANSFERS; m++) {
        let k = WALK_FIRST + m;
        weights[m] = level_weights(k, lod_of(k), 1.0);
        // Transfer k's optical-depth term, none for k ≤ 4 (`depth_term`).
        depth_of[m] = WALK_DEPTHS;
        if k > 4u {
            depth_of[m] = depth_mip(k - 2u);
        }
    }
    // The own slice (as in `cs_groups`): half of slice s's light, spread by the kernel of half a
    // slice, goes to receiver s itself, the next to enter the ring.
    var own_weights: array<f32, WALK_LEVELS>;
    if WALK_OWN {
        own_weights = level_weights(0u, lod_of(1u) - 1.0, 0.5);
    }
    let at = vec2<u32>(g.v.w + c.x, c.y);
    // Receivers before a − 1, which no slice reaches: zero (and the chain's).
    for (var i = 0; i + 1 < i32(WALK_FIRST) && i < layers; i++) {
        let j = select(i, layers - 1 - i, params.negative == 1u);
        walk_store(at, j, Texels(), 0.0);
    }
    var ring: Ring;
    // Receiver s ± (a + K − 1) is complete after slice s: the walk, then K positions beyond it.
    let reach = i32(WALK_FIRST + WALK_TRANSFERS - 1u) * step;
    for (var t = 0; t < layers; t++) {
        let s = select(layers - 1 - t, t, params.negative == 1u);
        var cache: array<Texels, WALK_LEVELS>;
        for (var m = WALK_MIP_LO; m <= WALK_MIP_HI; m++) {
            if WALK_EXACT && m == 0u {
                // At the texel centres of a mip of the volume's resolution the bilinear read
                // is the texel: a load.
                cache[0].flux = textureLoad(slices, c, s, 0).rgb;
                if DIRECTIONAL {
                    cache[0].moments = textureLoad(moment_slices, c, s, 0);
                }
            } else {
                cache[m] = bilinear_mip(m, s, uv);
            }
        }
        let layer = s + 2 * step;
        let occluded = OCCLUSION && WALK_DEPTH_LO <= WALK_DEPTH_HI && layer >= 0 && layer < layers;
        var tau: array<f32, WALK_DEPTHS>;
        if occluded {
            for (var q = WALK_DEPTH_LO; q <= WALK_DEPTH_HI; q++) {
                tau[q] = textureSampleLevel(opacity, slice_sampler, uv, layer, f32(q)).r;
            }
        }
        // Each entry of the ring, written out (`walk_entry`; see there why).
        if 0u < WALK_TRANSFERS { walk_entry(0u, &ring, &cache, &tau, depth_of[0], weights[0], occluded); }
        if 1u < WALK_TRANSFERS { walk_entry(1u, &ring, &cache, &tau, depth_of[1], weights[1], occluded); }
        if 2u < WALK_TRANSFERS { walk_entry(2u, &ring, &cache, &tau, depth_of[2], weights[2], occluded); }
        if 3u < WALK_TRANSFERS { walk_entry(3u, &ring, &cache, &tau, depth_of[3], weights[3], occluded); }
        if 4u < WALK_TRANSFERS { walk_entry(4u, &ring, &cache, &tau, depth_of[4], weights[4], occluded); }
        if 5u < WALK_TRANSFERS { walk_entry(5u, &ring, &cache, &tau, depth_of[5], weights[5], occluded); }
        if 6u < WALK_TRANSFERS { walk_entry(6u, &ring, &cache, &tau, depth_of[6], weights[6], occluded); }
        if 7u < WALK_TRANSFERS { walk_entry(7u, &ring, &cache, &tau, depth_of[7], weights[7], occluded); }
        if 8u < WALK_TRANSFERS { walk_entry(8u, &ring, &cache, &tau, depth_of[8], weights[8], occluded); }
        if 9u < WALK_TRANSFERS { walk_entry(9u, &ring, &cache, &tau, depth_of[9], weights[9], occluded); }
        if 10u < WALK_TRANSFERS { walk_entry(10u, &ring, &cache, &tau, depth_of[10], weights[10], occluded); }
        if 11u < WALK_TRANSFERS { walk_entry(11u, &ring, &cache, &tau, depth_of[11], weights[11], occluded); }
        if 12u < WALK_TRANSFERS { walk_entry(12u, &ring, &cache, &tau, depth_of[12], weights[12], occluded); }
        if 13u < WALK_TRANSFERS { walk_entry(13u, &ring, &cache, &tau, depth_of[13], weights[13], occluded); }
        if 14u < WALK_TRANSFERS { walk_entry(14u, &ring, &cache, &tau, depth_of[14], weights[14], occluded); }
        if 15u < WALK_TRANSFERS { walk_entry(15u, &ring, &cache, &tau, depth_of[15], weights[15], occluded); }
        var entering: Texels;
        if WALK_OWN {
            for (var l = WALK_MIP_LO; l <= WALK_MIP_HI; l++) {
                entering = add_texels(entering, cache[l], own_weights[l]);
            }
        }
        walk_shift(&ring, entering, at, s + reach);
    }
    for (var t = layers; t < layers + i32(WALK_TRANSFERS); t++) {
        let s = select(layers - 1 - t, t, params.negative == 1u);
        walk_shift(&ring, Texels(), at, s + reach);
    }
}

// A group sample: flux, moments and the group's optical depth Δ.
struct Sample {
    texels: Texels,
    depth: f32,
};

// Sample c of slice j of a group at the volume's texels (c is the volume texel itself, so it
// always lies in the group's grid; the coarse groups are read by the sampler in `cs_collect`).
fn plane_sample(g: vec4<u32>, c: vec2<u32>, j: u32) -> Sample {
    var t: Sample;
    let at = vec2<u32>(g.w + c.x, c.y);
    let flux = textureLoad(planes_in, at, j, 0);
    t.texels.flux = flux.rgb;
    t.depth = flux.w;
    if DIRECTIONAL {
        t.texels.moments = textureLoad(planes_in, at, j + params.slices, 0);
    }
    return t;
}

// Stage 2: the sum of every group's bilinear read between its samples at a volume texel, each
// attenuated by the optical depth Δ of the groups before it. The volume's own texel centres
// (fine groups) are read directly; nodes (coarse groups) cover the plane. The first
// COLLECT_CHAINED groups are chained by their walkers (WALK_CHAIN): group 0's sums hold them all,
// its Δ theirs, and groups 1 … COLLECT_CHAINED − 1 are not read.
// One pipeline per axis, specialised by its groups (techniques/birsm/propagate
// `PropagatePass::pipelines`): their count, which of them lie on nodes (bit i for group i) and
// the chained ones, so that the loop runs each group's own read only (lavapipe runs both sides
// of a branch).
override COLLECT_GROUPS: u32 = 1u;
override COLLECT_NODES: u32 = 0u;
override COLLECT_CHAINED: u32 = 1u;

@compute @workgroup_size(8, 8, 1)
fn cs_collect(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let v = params.sizes.y;
    if id.x >= v || id.y >= v || id.z >= params.slices {
        return;
    }
    let uv = (vec2<f32>(id.xy) + 0.5) / f32(v);
    var sum: Texels;
    // Σ Δ of the groups before: the optical depth of the slices their transfers crossed.
    var optical_depth = 0.0;
    for (var i = 0u; i < COLLECT_GROUPS; i++) {
        if i > 0u && i < COLLECT_CHAINED {
            continue;
        }
        let g = textureLoad(groups, vec2<u32>(params.groups.y + i, 0u), 0);
        let n = g.x & 0xffffu;
        var c: Sample;
        if ((COLLECT_NODES >> i) & 1u) == 0u {
            c = plane_sample(g, id.xy, id.z);
        } else {
            // Bilinear between the group's nodes, by the sampler: node i sits at atlas column
            // g.w + i, and uv·n lies in [0, n], so both taps are the group's own nodes.
            let size = vec2<f32>(textureDimensions(planes_in));
            let at = (vec2<f32>(f32(g.w), 0.0) + uv * f32(n) + 0.5) / size;
            let flux = textureSampleLevel(planes_in, slice_sampler, at, id.z, 0.0);
            c.texels.flux = flux.rgb;
            c.depth = flux.w;
            if DIRECTIONAL {
                c.texels.moments = textureSampleLevel(planes_in, slice_sampler, at, id.z + params.slices, 0.0);
            }
        }
        let t = exp(-optical_depth);
        sum.flux += t * c.texels.flux;
        if DIRECTIONAL {
            sum.moments += t * c.texels.moments;
        }
        if OCCLUSION {
            optical_depth += c.depth;
        }
    }
    store_volume(vec3<i32>(id), sum);
}

// Writes the light arriving at volume texel `at`: flux and, with DIRECTIONAL, the sources'
// in-plane variance times luminance (alpha) and the first moments and luminance.
fn store_volume(at: vec3<i32>, sum: Texels) {
    var spread = 0.0;
    if DIRECTIONAL {
        let lum = sum.flux.x + sum.flux.y + sum.flux.z;
        let axis = params.axis;
        let mu = sum.moments[(axis + 1u) % 3u];
        let mv = sum.moments[(axis + 2u) % 3u];
        if lum > 0.0 {
            spread = max(sum.moments.w - (mu * mu + mv * mv) / lum, 0.0);
        }
        textureStore(moment_volume, at, vec4<f32>(sum.moments.xyz, lum));
    }
    textureStore(volume, at, vec4<f32>(sum.flux, spread));
}
