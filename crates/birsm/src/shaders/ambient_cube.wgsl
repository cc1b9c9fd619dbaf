// Reading BIRSM's ambient cube (techniques/birsm/birsm_cube `AmbientCube`): the irradiance of a
// receiver at normalized position p with unit normal n is E = Σ_a n_a² · E_{sign(n_a)·a}(p), one
// to three reads of one atlas texture (face 2a + s's N³ block at depth (2a + s)(N + 2P) + P, P
// edge cells repeated on each side), the face chosen by arithmetic, not by a branch. Shared by
// the gather (techniques/birsm/birsm_gather) and the bounces (techniques/birsm/bounce).
// Needs shaders/cubic.wgsl before it. Golden model: techniques/birsm/reference.rs `gather`.

// Normal components whose square is below this are not read (≤ 0.1 % of the light): G-buffer
// normals of axis-aligned faces are off by rounding, which would otherwise read all three axes.
// techniques/birsm/reference.rs `CUBE_MIN_WEIGHT`.
const CUBE_MIN_WEIGHT: f32 = 1e-3;

// Where face `face`'s block of the atlas holds normalized position p. Along z the position is
// clamped to one cell beyond the grid (texel coordinate -1 ..= N), where every read — tricubic
// reaches two cells further — still lands on the block's repeated edge cells and so equals the
// clamp-to-edge read of a face of its own (techniques/birsm/reference.rs `gather`).
fn cube_coord(p: vec3<f32>, face: u32, dims: vec3<f32>, cube_pad: u32) -> vec3<f32> {
    let n = dims.x;
    let pad = f32(cube_pad);
    let z = clamp(p.z * n, -0.5, n + 0.5) + pad + f32(face) * (n + 2.0 * pad);
    return vec3<f32>(p.xy, z / dims.z);
}

// Where a receiver at normalized position p with unit normal n reads a volume of `cells` cells
// per axis: `offset` cells in front of its surface along n (techniques/birsm/mod.rs
// `BirsmSettings::lookup_offset`; reference.rs `gather`).
fn in_front(p: vec3<f32>, n: vec3<f32>, offset: f32, cells: u32) -> vec3<f32> {
    return p + n * (offset / f32(cells));
}

// The ambient cube's irradiance along axis a: normal component na, squared weight; trilinear,
// through the trilinear sampler `s`, or (`across`) the B-spline across a and linear along it
// (`sample_cubic_across`, for the dominant axis of `cube_irradiance_cubic`).
fn cube_axis(atlas: texture_3d<f32>, s: sampler, p: vec3<f32>, a: u32, na: f32, cube_pad: u32, across: bool) -> vec3<f32> {
    let dims = vec3<f32>(textureDimensions(atlas));
    let c = cube_coord(p, 2u * a + select(0u, 1u, na < 0.0), dims, cube_pad);
    if across {
        return na * na * sample_cubic_across(atlas, s, c, cubic_taps(c, dims), a);
    }
    return na * na * textureSampleLevel(atlas, s, c, 0.0).rgb;
}

// The trilinear irradiance of normal n at normalized position p: the axes of weight n_a² ≥
// CUBE_MIN_WEIGHT, read in a loop that runs as many times as a pixel has such axes. (Lavapipe
// runs both sides of every branch, so a branch per axis would read all three; it leaves a loop
// when no lane is left in it, so pixels on axis-aligned faces read one.) The cubic filter reads
// in `cube_irradiance_cubic`.
fn cube_irradiance(atlas: texture_3d<f32>, s: sampler, p: vec3<f32>, n: vec3<f32>, cube_pad: u32) -> vec3<f32> {
    var left = n * n >= vec3<f32>(CUBE_MIN_WEIGHT);
    let count = u32(left.x) + u32(left.y) + u32(left.z);
    var e = vec3<f32>(0.0);
    for (var i = 0u; i < count; i++) {
        let a = select(select(2u, 1u, left.y), 0u, left.x);
        left[a] = false;
        e += cube_axis(atlas, s, p, a, n[a], cube_pad, false);
    }
    return e;
}

// Where the dominant axis's cubic correction fades out: over the last CUBE_FADE of the gap
// between the largest and the second-largest n_a² (reference.rs `CUBE_FADE`).
const CUBE_FADE: f32 = 0.25;

// The cubic filter's irradiance of normal n at p: γ · n_d² · C_d for the dominant axis d, plus
// every other axis of weight n_a² ≥ CUBE_MIN_WEIGHT read trilinearly, and the dominant one
// trilinearly too with weight 1 − γ, γ = clamp((n_d² − n_m²) / CUBE_FADE, 0, 1), n_m² the
// second-largest weight. C_d is the B-spline across d and linear along it: a surface facing d
// lies in the plane of the other two axes, where the B-spline leaves no bands, and along its
// normal the linear read reaches one cell, not two: one cell in front of the surface
// (`BirsmSettings::lookup_offset`) it takes nothing from the cells wholly behind it, where the
// B-spline took up to 1/24. And it costs four fetches, not eight (docs/birsm.md "What the
// light costs", item 28). A face-on surface reads its dominant face so, and a tilted one too
// (γ = 1) with its other faces trilinear; where two axes weigh nearly the same the B-spline
// fades, so that the image stays continuous where the dominant axis changes. The trilinear
// reads run in a loop as many times as the pixel has them (`cube_irradiance`): none on a
// face-on surface, where reading all three axes in a straight line and subtracting the
// dominant one's again had cost three fetches of seven (item 29).
fn cube_irradiance_cubic(atlas: texture_3d<f32>, s: sampler, p: vec3<f32>, n: vec3<f32>, cube_pad: u32) -> vec3<f32> {
    let on = n * n >= vec3<f32>(CUBE_MIN_WEIGHT);
    let w = select(vec3<f32>(0.0), n * n, on);
    let d = select(select(2u, 1u, w.y >= w.z), 0u, w.x >= w.y && w.x >= w.z);
    let second = max(min(w.x, w.y), min(max(w.x, w.y), w.z));
    let gamma = clamp((w[d] - second) / CUBE_FADE, 0.0, 1.0);
    let cd = cube_axis(atlas, s, p, d, n[d], cube_pad, true);
    var left = on;
    left[d] = on[d] && gamma < 1.0;
    let count = u32(left.x) + u32(left.y) + u32(left.z);
    var e = gamma * cd;
    for (var i = 0u; i < count; i++) {
        let a = select(select(2u, 1u, left.y), 0u, left.x);
        left[a] = false;
        e += select(1.0, 1.0 - gamma, a == d) * cube_axis(atlas, s, p, a, n[a], cube_pad, false);
    }
    return e;
}
