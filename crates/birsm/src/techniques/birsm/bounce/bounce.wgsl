// BIRSM bounces (docs/birsm.md "More than one bounce"): the light that bounce b brought to each
// surface sample — the irradiance E of its ambient cube at the sample's position and normal,
// read as the gather reads it (trilinearly, so that the gather's filter setting does not change
// the light volume) — reflected diffusely: the sample's flux is Φ = albedo · area · E (a
// Lambertian surface reflects albedo · E per unit area), in the RSM's stored units, which the
// injection of bounce b + 1 reads like an RSM of one layer (techniques/birsm/inject).
// Prepended: shaders/cubic.wgsl, shaders/ambient_cube.wgsl.

struct BounceParams {
    volume_min: vec4<f32>,
    volume_inv_size: vec4<f32>,
    // x: stored flux per unit of albedo · area · cube irradiance (the RSM's flux scale over the
    // indirect light's intensity, which the cube carries).
    scale: vec4<f32>,
    // width: samples per side of the sample textures; cube_pad: P, the atlas's edge cells
    // (techniques/birsm/birsm_cube `CUBE_PAD`).
    width: u32,
    cube_pad: u32,
    // How far in front of its surface a sample reads the cube, in cells along its normal
    // (techniques/birsm/mod.rs `BirsmSettings::lookup_offset`).
    lookup_offset: f32,
    unused: u32,
};

// The samples (techniques/birsm/bounce `Surfels`): position (w = 1 on a sample), unit normal,
// albedo · area (rgb).
@group(0) @binding(0) var surfel_position: texture_2d_array<f32>;
@group(0) @binding(1) var surfel_normal: texture_2d_array<f32>;
@group(0) @binding(2) var surfel_reflectance: texture_2d_array<f32>;
// The previous bounce's ambient cube, and its trilinear sampler.
@group(0) @binding(3) var cube_atlas: texture_3d<f32>;
@group(0) @binding(4) var cube_sampler: sampler;
@group(0) @binding(5) var<storage, read> params_block: BounceParams;
// The parameters, copied at the top of every entry point: lavapipe loads a storage buffer at
// a uniform offset once for all lanes only outside any branch or loop (an early return puts
// the rest of the shader in one), else lane by lane (DEVELOPERS.md).
var<private> params: BounceParams;
@group(0) @binding(6) var surfel_flux: texture_storage_2d_array<rgba32float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_reflect(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    if id.x >= params.width || id.y >= params.width {
        return;
    }
    let texel = vec2<i32>(id.xy);
    let position = textureLoad(surfel_position, texel, 0, 0);
    var flux = vec3<f32>(0.0);
    if position.w != 0.0 {
        let p = (position.xyz - params.volume_min.xyz) * params.volume_inv_size.xyz;
        let n = textureLoad(surfel_normal, texel, 0, 0).xyz;
        let at = in_front(p, n, params.lookup_offset, textureDimensions(cube_atlas).x);
        let e = cube_irradiance(cube_atlas, cube_sampler, at, n, params.cube_pad);
        flux = textureLoad(surfel_reflectance, texel, 0, 0).rgb * e * params.scale.x;
    }
    textureStore(surfel_flux, texel, 0, vec4<f32>(flux, 0.0));
}
