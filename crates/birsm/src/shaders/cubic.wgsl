// The tricubic B-spline read with eight trilinear fetches (Sigg & Hadwiger, "Fast third-order
// texture filtering", GPU Gems 2, ch. 20), shared by the volume gathers. Golden model:
// techniques/birsm/reference.rs `FamilyVolume::tricubic` and `bspline_weights`.
//
// Where and with what weights to fetch a volume so that eight trilinear reads make a tricubic
// B-spline (Sigg & Hadwiger 2005): per axis, the four B-spline weights w0..w3 of texels
// i-1..i+2 are folded into two linear reads, between i-1 and i at i - 0.5 + w1/(w0+w1) and
// between i+1 and i+2 at i + 1.5 + w3/(w2+w3) (texel units), with weights w0+w1 and w2+w3.
struct CubicTaps {
    at0: vec3<f32>,
    at1: vec3<f32>,
    g0: vec3<f32>,
    g1: vec3<f32>,
};

fn cubic_taps(c: vec3<f32>, size: vec3<f32>) -> CubicTaps {
    let x = c * size - 0.5;
    let i = floor(x);
    let f = x - i;
    let f2 = f * f;
    let f3 = f2 * f;
    let one = vec3<f32>(1.0);
    let w0 = (one - f) * (one - f) * (one - f) / 6.0;
    let w1 = (4.0 - 6.0 * f2 + 3.0 * f3) / 6.0;
    let w2 = (1.0 + 3.0 * f + 3.0 * f2 - 3.0 * f3) / 6.0;
    let w3 = f3 / 6.0;
    var t: CubicTaps;
    t.g0 = w0 + w1;
    t.g1 = w2 + w3;
    t.at0 = (i - 0.5 + w1 / t.g0) / size;
    t.at1 = (i + 1.5 + w3 / t.g1) / size;
    return t;
}


// Fetch i of the eight (0..8; bits 0, 1, 2 pick the second tap along x, y, z): where to read,
// in the coordinates `cubic_taps` was given, and with what weight. Σ_i weight · fetch(corner)
// is the tricubic B-spline.
fn cubic_corner(t: CubicTaps, i: u32) -> vec3<f32> {
    return select(t.at0, t.at1, vec3<bool>((i & 1u) != 0u, (i & 2u) != 0u, (i & 4u) != 0u));
}

fn cubic_weight(t: CubicTaps, i: u32) -> f32 {
    let g = select(t.g0, t.g1, vec3<bool>((i & 1u) != 0u, (i & 2u) != 0u, (i & 4u) != 0u));
    return g.x * g.y * g.z;
}

// The tricubic B-spline of `volume`'s rgb at the taps `t`, read with the trilinear sampler `s`.
fn sample_tricubic(volume: texture_3d<f32>, s: sampler, t: CubicTaps) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < 8u; i++) {
        sum += cubic_weight(t, i) * textureSampleLevel(volume, s, cubic_corner(t, i), 0.0).rgb;
    }
    return sum;
}

// The B-spline of `volume`'s rgb across axis `a` and linear along it, at volume coordinate c
// with the taps `t` of c: four trilinear fetches, each at c's own coordinate along a (the
// sampler interpolates linearly there) and at the taps along the two other axes. Golden model:
// techniques/birsm/reference.rs `FamilyVolume::cubic_across`.
fn sample_cubic_across(volume: texture_3d<f32>, s: sampler, c: vec3<f32>, t: CubicTaps, a: u32) -> vec3<f32> {
    let along = vec3<bool>(a == 0u, a == 1u, a == 2u);
    let at0 = select(t.at0, c, along);
    let at1 = select(t.at1, c, along);
    let g0 = select(t.g0, vec3<f32>(1.0), along);
    let g1 = select(t.g1, vec3<f32>(0.0), along);
    // u, v: the two axes other than a.
    let u = select(0u, 1u, a == 0u);
    let v = select(2u, 1u, a == 2u);
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < 4u; i++) {
        var at = c;
        at[u] = select(at0[u], at1[u], (i & 1u) != 0u);
        at[v] = select(at0[v], at1[v], (i & 2u) != 0u);
        let w = select(g0[u], g1[u], (i & 1u) != 0u) * select(g0[v], g1[v], (i & 2u) != 0u);
        sum += w * textureSampleLevel(volume, s, at, 0.0).rgb;
    }
    return sum;
}
