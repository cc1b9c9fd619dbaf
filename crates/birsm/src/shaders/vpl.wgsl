// One VPL's irradiance (Dachsbacher & Stamminger 2005, eq. 1, with the 1/π of a Lambertian
// emitter and a near-field clamp, the on-axis irradiance of a disc of the texel's area): at x
// with normal n, from a VPL at xp with normal np, stored flux Φ (rgb) and texel area A (a),
// standing for `weight` texels: weight · Φ cosθ_p cosθ_x / (π d² + A). Shared by the RSM gather
// (passes/rsm_gather/rsm_kernel.wgsl) and BIRSM's near field (techniques/birsm/birsm_gather/near.wgsl).

const VPL_PI: f32 = 3.141592653589793;

fn vpl_kernel(x: vec3<f32>, n: vec3<f32>, xp: vec3<f32>, np: vec3<f32>, flux: vec4<f32>, weight: f32) -> vec3<f32> {
    let d = x - xp;
    let d2 = max(dot(d, d), 1e-30);
    let cosines = max(dot(np, d), 0.0) * max(-dot(n, d), 0.0) / d2;
    return flux.rgb * (weight * cosines / (VPL_PI * d2 + flux.a));
}
