// BIRSM ambient cube (with directional transfer): for every cell of an N³ world-aligned grid,
// the irradiance E_b of a receiver whose normal is one of ±X, ±Y, ±Z (all six per invocation,
// from one read of each volume), from the six family volumes read at the cell's centre:
//     E_b = Σ_f scale_f · w(n_b, dir_f, r_f, σ²_f) · L_f,
// w = techniques/birsm/mod.rs `directional_weight`: the mean source point p̄ = M1 / L (moment
// volume) and the sources' in-plane variance σ² (the flux volume's alpha over its L) give
//     w = κ · max(0, -n·r̂) / max(dir·r̂, 0.17) + (1 - κ) · w_receiver · front,
// r = x - p̄ in moment space, κ = 1 / (1 + 0.53·√s + 0.76·s), s = σ² / |r|², front the share
// of the sources in front of the receiver's plane (mod.rs `front_share`); `family_faces`.
// Within NEAR_SOURCE_SLICES of the mean source (along the flow) the four normals across the
// axis take E[(n·(p − x))⁺] / d instead (mod.rs `near_source_weight`, docs/birsm.md "Near the
// sources"), exact for sources on one plane.
// With occlusion each family's light is also attenuated by the surfaces parallel to its axis
// between the cell and its mean source, which the propagation's occlusion cannot see
// (`lateral_depth`; techniques/birsm/opacity.rs `Opacity::lateral_depth`). That attenuation is
// taken once per block of LATERAL_BLOCK³ cells, from the families read at the block's centre
// (their mean over its cells), and holds for all its cells: an eighth of the segments
// (techniques/birsm/opacity.rs `LATERAL_BLOCK`).
// The gather then needs, per pixel, at most three of the six volumes (one per axis, by the sign
// of the normal's component), weighted n_a² (the "ambient cube" basis), instead of flux and
// moments of all six families.
// Golden model: techniques/birsm/reference.rs `ambient_cube`.

struct CubeParams {
    // Irradiance per volume unit, for slices along x, y, z (with the RSM's flux scale).
    family_scale: vec4<f32>,
    // xyz: moment-space aspect (size / max size).
    aspect: vec4<f32>,
    // cells: cells per axis N; hemisphere: receiver weight, 0 = cosine max(0, -n·d),
    // 1 = hemisphere (1 - n·d)/2; cube_pad: P, edge cells repeated on each side of a face's
    // block in the atlas (techniques/birsm/birsm_cube `CUBE_PAD`).
    cells: u32,
    hemisphere: u32,
    cube_pad: u32,
    // 1: occlusion, the lateral attenuation (`lateral_depth`).
    occlusion: u32,
};

// Families 2a + s: light travelling along +a (s = 0) or -a (s = 1).
@group(0) @binding(0) var volume_px: texture_3d<f32>;
@group(0) @binding(1) var volume_nx: texture_3d<f32>;
@group(0) @binding(2) var volume_py: texture_3d<f32>;
@group(0) @binding(3) var volume_ny: texture_3d<f32>;
@group(0) @binding(4) var volume_pz: texture_3d<f32>;
@group(0) @binding(5) var volume_nz: texture_3d<f32>;
@group(0) @binding(6) var volume_sampler: sampler;
@group(0) @binding(7) var moments_px: texture_3d<f32>;
@group(0) @binding(8) var moments_nx: texture_3d<f32>;
@group(0) @binding(9) var moments_py: texture_3d<f32>;
@group(0) @binding(10) var moments_ny: texture_3d<f32>;
@group(0) @binding(11) var moments_pz: texture_3d<f32>;
@group(0) @binding(12) var moments_nz: texture_3d<f32>;
@group(0) @binding(13) var<storage, read> params_block: CubeParams;
// The parameters, copied at the top of every entry point: lavapipe loads a storage buffer at
// a uniform offset once for all lanes only outside any branch or loop (an early return puts
// the rest of the shader in one), else lane by lane (DEVELOPERS.md).
var<private> params: CubeParams;
// The atlas (techniques/birsm/birsm_cube `AmbientCube`): face b's block of N + 2P cells along z.
@group(0) @binding(14) var cube: texture_storage_3d<rgba16float, write>;
// The scene's opacity per axis (techniques/birsm/propagate `OpacityTextures`), read with
// `volume_sampler`, whose mip filter is linear.
@group(0) @binding(15) var opacity_x: texture_2d_array<f32>;
@group(0) @binding(16) var opacity_y: texture_2d_array<f32>;
@group(0) @binding(17) var opacity_z: texture_2d_array<f32>;

// techniques/birsm/mod.rs `MIN_AXIS_COSINE`, `SPREAD_SQRT`, `SPREAD_LINEAR`.
const MIN_AXIS_COSINE: f32 = 0.204;
const SPREAD_SQRT: f32 = 0.53;
const SPREAD_LINEAR: f32 = 0.76;
// techniques/birsm/opacity.rs `LATERAL_MARGIN`, `CONE_DIAMETER_PER_SIGMA`.
const LATERAL_MARGIN: f32 = 1.5;
const CONE_DIAMETER_PER_SIGMA: f32 = 2.828427;
// techniques/birsm/mod.rs `NORMAL_CDF_LOGISTIC`.
const NORMAL_CDF_LOGISTIC: f32 = 1.702;
// techniques/birsm/mod.rs `NEAR_SOURCE_SLICES`, `SPREAD_PLANE_DISTANCE`.
const NEAR_SOURCE_SLICES: vec2<f32> = vec2<f32>(1.0, 3.0);
const SPREAD_PLANE_DISTANCE: f32 = 0.7978846;

// How much of a family's weight near its sources is `positive_part`'s: 1 within
// NEAR_SOURCE_SLICES.x slices (along the flow) of the mean source, 0 beyond .y
// (techniques/birsm/mod.rs `near_source_blend`).
fn near_source_blend(slices: f32) -> f32 {
    return clamp((NEAR_SOURCE_SLICES.y - slices) / (NEAR_SOURCE_SLICES.y - NEAR_SOURCE_SLICES.x), 0.0, 1.0);
}

// E[z⁺] of a normal distribution of mean h and deviation σ: h·Φ(h/σ) + σ·φ(h/σ), Φ the
// logistic of `front_share`, clamped at 0 (techniques/birsm/mod.rs `positive_part`).
fn positive_part(h: vec3<f32>, sigma: f32) -> vec3<f32> {
    let s = max(sigma, 1e-6);
    let z = h / s;
    return max(h / (1.0 + exp(-NORMAL_CDF_LOGISTIC * z)) + s * 0.39894228 * exp(-0.5 * z * z), vec3<f32>(0.0));
}

// One family's light at a cell: flux (rgb) and L·σ², first moments and L.
struct Source {
    light: vec4<f32>,
    moments: vec4<f32>,
};

// One family's volumes read at volume coordinate c (its texture order).
fn source(volume: texture_3d<f32>, moments: texture_3d<f32>, c: vec3<f32>) -> Source {
    return Source(textureSampleLevel(volume, volume_sampler, c, 0.0), textureSampleLevel(moments, volume_sampler, c, 0.0));
}

// The irradiance (volume units) one family's light `s` gives the six axis normals at
// moment-space position q, travelling along `axis` with sign `sign` (±1): `irradiance` for
// n = ±X, ±Y, ±Z at once, as the columns of two matrices (normals +a, column a; normals −a),
// each column that normal's rgb. With the axis and sign literals every dot product with an
// axis normal is a component: one square root, division and κ for the family, not one per
// normal, and no loop for Mesa's unroller to leave rolled (docs/birsm.md "What the light
// costs", item 30).
struct Faces {
    p: mat3x3<f32>,
    n: mat3x3<f32>,
};

fn family_faces(s: Source, q: vec3<f32>, axis: u32, sign: f32) -> Faces {
    var along = vec3<f32>(0.0);
    along[axis] = sign;
    // n·dir for the normals +a (−a: its negative).
    var fallback_p = max(-along, vec3<f32>(0.0));
    var fallback_n = max(along, vec3<f32>(0.0));
    if params.hemisphere == 1u {
        fallback_p = 0.5 * (vec3<f32>(1.0) - along);
        fallback_n = 0.5 * (vec3<f32>(1.0) + along);
    }
    var w_p = fallback_p;
    var w_n = fallback_n;
    let l = s.light;
    let m = s.moments;
    let lum = l.r + l.g + l.b;
    if m.w > 0.0 && lum > 0.0 {
        let t = q - m.xyz / m.w;
        let len2 = dot(t, t);
        if len2 > 0.0 {
            let spread = max(l.a / lum, 0.0);
            let len = sqrt(len2);
            let r = t / len;
            // The sources' spread along a normal across the axis.
            let sigma_n = sqrt(0.5 * spread);
            let sr = spread / len2;
            let kappa = 1.0 / (1.0 + SPREAD_SQRT * sqrt(sr) + SPREAD_LINEAR * sr);
            let den = max(sign * r[axis], MIN_AXIS_COSINE);
            // front_share: across the axis the sources' spread along the normal; along it 0.
            var off_axis = vec3<f32>(1.0);
            off_axis[axis] = 0.0;
            let across = max(off_axis * sigma_n, vec3<f32>(1e-6));
            let front_p = min(vec3<f32>(1.0), 2.0 / (1.0 + exp(NORMAL_CDF_LOGISTIC * t / across)));
            let front_n = min(vec3<f32>(1.0), 2.0 / (1.0 + exp(-NORMAL_CDF_LOGISTIC * t / across)));
            w_p = kappa * max(-r, vec3<f32>(0.0)) / den + (1.0 - kappa) * fallback_p * front_p;
            w_n = kappa * max(r, vec3<f32>(0.0)) / den + (1.0 - kappa) * fallback_n * front_n;
            // Near the sources, the receivers across the axis take the expected positive part
            // of the sources' offset in front of their plane over their distance along the flow
            // (mod.rs `near_source_weight`), fading out from NEAR_SOURCE_SLICES.x to .y slices.
            let near = near_source_blend(sign * t[axis] * f32(params.cells) / params.aspect[axis]);
            if near > 0.0 {
                let across_axis = near * off_axis;
                let den_near = max(max(sign * t[axis], MIN_AXIS_COSINE * len), SPREAD_PLANE_DISTANCE * sigma_n);
                let most = vec3<f32>(1.0 / MIN_AXIS_COSINE);
                w_p = mix(w_p, min(positive_part(-t, sigma_n) / den_near, most), across_axis);
                w_n = mix(w_n, min(positive_part(t, sigma_n) / den_near, most), across_axis);
            }
        }
    }
    let c = l.rgb;
    return Faces(mat3x3<f32>(c * w_p.x, c * w_p.y, c * w_p.z), mat3x3<f32>(c * w_n.x, c * w_n.y, c * w_n.z));
}

// Face b's value e of `cell` into the atlas: cell z is atlas depth P + z of each face's block;
// the edge cells are also written to the P depths beyond them.
fn store_face(b: u32, cell: vec3<u32>, e: vec3<f32>) {
    let size = params.cells;
    let pad = params.cube_pad;
    let block = b * (size + 2u * pad);
    var lo = block + pad + cell.z;
    var hi = lo;
    if cell.z == 0u {
        lo = block;
    }
    if cell.z == size - 1u {
        hi = block + size + 2u * pad - 1u;
    }
    for (var depth = lo; depth <= hi; depth++) {
        textureStore(cube, vec3<i32>(vec3<u32>(cell.xy, depth)), vec4<f32>(e, 0.0));
    }
}

// τ of slice `layer` of the opacity of axis c at normalized position p (its plane coordinates:
// x reads (y, z), y (z, x), z (x, y)), at fractional opacity level `level`.
fn opacity_read(c: u32, p: vec3<f32>, layer: i32, level: f32) -> f32 {
    if c == 0u {
        return textureSampleLevel(opacity_x, volume_sampler, p.yz, layer, level).r;
    }
    if c == 1u {
        return textureSampleLevel(opacity_y, volume_sampler, p.zx, layer, level).r;
    }
    return textureSampleLevel(opacity_z, volume_sampler, p.xy, layer, level).r;
}

// The share of the sources (the uniform disk of spread σ, radius √2·σ) beyond a plane at
// distance x from their mean towards the cell, both in cells (techniques/birsm/opacity.rs
// `beyond_share`).
fn beyond_share(x: f32, sigma: f32) -> f32 {
    let radius = max(0.5 * CONE_DIAMETER_PER_SIGMA * sigma, 1e-3);
    let u = clamp(x / radius, -1.0, 1.0);
    return 1.0 - (acos(u) - u * sqrt(max(1.0 - u * u, 0.0))) / 3.14159265;
}

// The optical depth of the surfaces parallel to `axis` on the segment from the cell at `a` to
// the mean source at `b` (normalized box coordinates), LATERAL_MARGIN cells from either end
// left out: every slice of the two other axes the segment crosses, times the share of its
// thickness crossed, read where the segment is halfway through it at the level of a cone whose
// diameter grows from 0 at the cell to CONE_DIAMETER_PER_SIGMA · σ at the source, each
// slice blocking only the share of the sources beyond it: −ln(1 − f + f·exp(−δ))
// (techniques/birsm/opacity.rs `Opacity::lateral_depth`).
fn lateral_depth(a: vec3<f32>, b: vec3<f32>, sigma: f32, axis: u32) -> f32 {
    let n = f32(params.cells);
    let d = (b - a) * n;
    let len = max(abs(d.x), max(abs(d.y), abs(d.z)));
    if len <= 2.0 * LATERAL_MARGIN {
        return 0.0;
    }
    // One call per axis c with c a constant, so that each reads its own opacity texture only
    // (lavapipe runs every side of a branch).
    return lateral_axis_depth(0u, a, b, d, len, sigma, axis) + lateral_axis_depth(1u, a, b, d, len, sigma, axis)
        + lateral_axis_depth(2u, a, b, d, len, sigma, axis);
}

// `lateral_depth`'s part through the slices of axis c (d = (b − a) · N, len its largest part).
fn lateral_axis_depth(c: u32, a: vec3<f32>, b: vec3<f32>, d: vec3<f32>, len: f32, sigma: f32, axis: u32) -> f32 {
    if c == axis || d[c] == 0.0 {
        return 0.0;
    }
    let n = f32(params.cells);
    let t0 = LATERAL_MARGIN / len;
    let per_cell = f32(textureDimensions(opacity_x).x) / n;
    let max_level = f32(textureNumLevels(opacity_x) - 1u);
    var tau = 0.0;
    let ac = a[c] * n;
    let start = ac + d[c] * t0;
    let end = ac + d[c] * (1.0 - t0);
    let lo = min(start, end);
    let hi = max(start, end);
    for (var i = max(i32(floor(lo)), 0); i <= min(i32(ceil(hi)) - 1, i32(params.cells) - 1); i++) {
        let s0 = max(lo, f32(i));
        let s1 = min(hi, f32(i + 1));
        if s1 <= s0 {
            continue;
        }
        let t = (0.5 * (s0 + s1) - ac) / d[c];
        let width = CONE_DIAMETER_PER_SIGMA * sigma * n * t;
        let level = clamp(log2(max(width * per_cell, 1.0)), 0.0, max_level);
        // Only the share of the sources beyond the slice is blocked (`beyond_share`).
        let depth = (s1 - s0) * opacity_read(c, a + (b - a) * t, i, level);
        let beyond = beyond_share(sign(d[c]) * (ac + d[c] - 0.5 * (s0 + s1)), sigma * n);
        tau -= log(max(1.0 - beyond + beyond * exp(-depth), 1e-30));
    }
    return tau;
}

// The transmittance of family light (travelling along `axis`) between moment-space q and the
// mean source of light `s`, through the surfaces parallel to the axis.
fn lateral_transmittance(s: Source, q: vec3<f32>, axis: u32) -> f32 {
    let m = s.moments;
    let lum = s.light.r + s.light.g + s.light.b;
    if m.w <= 0.0 || lum <= 0.0 {
        return 1.0;
    }
    let sigma = sqrt(max(s.light.a / lum, 0.0));
    let here = q / params.aspect.xyz + vec3<f32>(0.5);
    let mean = m.xyz / m.w / params.aspect.xyz + vec3<f32>(0.5);
    return exp(-lateral_depth(here, mean, sigma, axis));
}

// techniques/birsm/opacity.rs `LATERAL_BLOCK`: cells per axis of a block (gi.rs checks it).
const LATERAL_BLOCK: u32 = 2u;

// The centre of block `block`'s cells (normalized): LATERAL_BLOCK cells per axis, fewer where
// the grid ends.
fn block_centre(block: vec3<u32>, size: u32) -> vec3<f32> {
    let first = vec3<f32>(LATERAL_BLOCK * block);
    let last = vec3<f32>(min(LATERAL_BLOCK * block + LATERAL_BLOCK - 1u, vec3<u32>(size - 1u)));
    return (0.5 * (first + last) + 0.5) / f32(size);
}

// Slices along x read (y, z, x); along y (z, x, y); along z (x, y, z).
fn sources_at(p: vec3<f32>) -> array<Source, 6> {
    return array<Source, 6>(
        source(volume_px, moments_px, p.yzx),
        source(volume_nx, moments_nx, p.yzx),
        source(volume_py, moments_py, p.zxy),
        source(volume_ny, moments_ny, p.zxy),
        source(volume_pz, moments_pz, p.xyz),
        source(volume_nz, moments_nz, p.xyz),
    );
}

// One invocation per block of LATERAL_BLOCK³ cells: the lateral attenuation of its six
// families, then its cells' six normals.
@compute @workgroup_size(4, 4, 4)
fn cs_cube(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let size = params.cells;
    let blocks = (size + LATERAL_BLOCK - 1u) / LATERAL_BLOCK;
    if any(id >= vec3<u32>(blocks, blocks, blocks)) {
        return;
    }
    var visible = array<f32, 6>(1.0, 1.0, 1.0, 1.0, 1.0, 1.0);
    if params.occlusion == 1u {
        let pb = block_centre(id, size);
        let qb = (pb - vec3<f32>(0.5)) * params.aspect.xyz;
        let mean = sources_at(pb);
        // Written out, the axis a literal: each family's segment reads the opacity of the two
        // other axes only.
        visible = array<f32, 6>(
            lateral_transmittance(mean[0], qb, 0u),
            lateral_transmittance(mean[1], qb, 0u),
            lateral_transmittance(mean[2], qb, 1u),
            lateral_transmittance(mean[3], qb, 1u),
            lateral_transmittance(mean[4], qb, 2u),
            lateral_transmittance(mean[5], qb, 2u),
        );
    }
    for (var k = 0u; k < LATERAL_BLOCK * LATERAL_BLOCK * LATERAL_BLOCK; k++) {
        let local = vec3<u32>(k % LATERAL_BLOCK, (k / LATERAL_BLOCK) % LATERAL_BLOCK, k / (LATERAL_BLOCK * LATERAL_BLOCK));
        let cell = LATERAL_BLOCK * id + local;
        if any(cell >= vec3<u32>(size, size, size)) {
            continue;
        }
        let p = (vec3<f32>(cell) + 0.5) / f32(size);
        let q = (p - vec3<f32>(0.5)) * params.aspect.xyz;
        let sources = sources_at(p);
        let scale = params.family_scale;
        var e: Faces;
        let f0 = family_faces(sources[0], q, 0u, 1.0);
        let f1 = family_faces(sources[1], q, 0u, -1.0);
        let f2 = family_faces(sources[2], q, 1u, 1.0);
        let f3 = family_faces(sources[3], q, 1u, -1.0);
        let f4 = family_faces(sources[4], q, 2u, 1.0);
        let f5 = family_faces(sources[5], q, 2u, -1.0);
        let kp = vec3<f32>(visible[0], visible[2], visible[4]) * scale.xyz;
        let kn = vec3<f32>(visible[1], visible[3], visible[5]) * scale.xyz;
        e.p = kp.x * f0.p + kn.x * f1.p + kp.y * f2.p + kn.y * f3.p + kp.z * f4.p + kn.z * f5.p;
        e.n = kp.x * f0.n + kn.x * f1.n + kp.y * f2.n + kn.y * f3.n + kp.z * f4.n + kn.z * f5.n;
        // Faces 2a (normal +a) and 2a + 1 (−a).
        store_face(0u, cell, e.p[0]);
        store_face(1u, cell, e.n[0]);
        store_face(2u, cell, e.p[1]);
        store_face(3u, cell, e.n[1]);
        store_face(4u, cell, e.p[2]);
        store_face(5u, cell, e.n[2]);
    }
}
