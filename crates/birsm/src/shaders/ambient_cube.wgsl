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

// The ambient cube's irradiance along axis a: normal component na, squared weight; tricubic
// (`cubic`) or trilinear, through the trilinear sampler `s`.
fn cube_axis(atlas: texture_3d<f32>, s: sampler, p: vec3<f32>, a: u32, na: f32, cube_pad: u32, cubic: bool) -> vec3<f32> {
    let dims = vec3<f32>(textureDimensions(atlas));
    let c = cube_coord(p, 2u * a + select(0u, 1u, na < 0.0), dims, cube_pad);
    if cubic {
        return na * na * sample_tricubic(atlas, s, cubic_taps(c, dims));
    }
    return na * na * textureSampleLevel(atlas, s, c, 0.0).rgb;
}

// The irradiance of normal n at normalized position p: the axes of weight n_a² ≥
// CUBE_MIN_WEIGHT, read in a loop that runs as many times as a pixel has such axes. (Lavapipe
// runs both sides of every branch, so a branch per axis would read all three; it leaves a loop
// when no lane is left in it, so pixels on axis-aligned faces read one.)
fn cube_irradiance(atlas: texture_3d<f32>, s: sampler, p: vec3<f32>, n: vec3<f32>, cube_pad: u32, cubic: bool) -> vec3<f32> {
    var left = n * n >= vec3<f32>(CUBE_MIN_WEIGHT);
    let count = u32(left.x) + u32(left.y) + u32(left.z);
    var e = vec3<f32>(0.0);
    for (var i = 0u; i < count; i++) {
        let a = select(select(2u, 1u, left.y), 0u, left.x);
        left[a] = false;
        e += cube_axis(atlas, s, p, a, n[a], cube_pad, cubic);
    }
    return e;
}
