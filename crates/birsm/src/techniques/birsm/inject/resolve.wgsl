// BIRSM injection, second half: converts one family's fixed-point sums to floating-point slice
// images (level L, the first of their mip chain): flux per level-0 texel, in the RSM's stored units, and with
// DIRECTIONAL the absolute moment-space moments of the same light (techniques/birsm/mod.rs
// `moment_position`): M1 = L·c + h·m1 and M2 = L·(c_u² + c_v²) + 2h·(c_u·m1_u + c_v·m1_v) + h²·m2,
// c the texel's centre, h the moment unit, m1 and m2 the sums relative to the centre.
// Where sums are zero the moments are too (every share adds flux), so with level 0 zeroed by a
// copy beforehand only lit texels are written: most are empty, and stores are the cost.
// Golden model: techniques/birsm/reference.rs `inject`.

override DIRECTIONAL: bool = false;

struct ResolveParams {
    // slices: slices N; resolution: the images' finest resolution R >> L; negative: sign (0 = +axis, 1 = -axis); axis: axis.
    slices: u32,
    resolution: u32,
    negative: u32,
    axis: u32,
    // x: fixed-point scale; y: the moments' scale; z: the moment unit h; w: 4^-L (a level-L
    // texel holds the mean of the level-0 texels it covers, as the mips do).
    scale: vec4<f32>,
    // xyz: moment-space aspect (size / max size); w: 1 = level 0 is zeroed, skip empty texels.
    aspect: vec4<f32>,
};

@group(0) @binding(0) var<storage, read> acc: array<u32>;
@group(0) @binding(1) var slices_out: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(2) var<storage, read> params_block: ResolveParams;
// The parameters, copied at the top of every entry point: lavapipe loads a storage buffer at
// a uniform offset once for all lanes only outside any branch or loop (an early return puts
// the rest of the shader in one), else lane by lane (DEVELOPERS.md).
var<private> params: ResolveParams;
@group(0) @binding(3) var moments_out: texture_storage_2d_array<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_resolve(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let slices = params.slices;
    let r = params.resolution;
    if id.x >= r || id.y >= r || id.z >= slices {
        return;
    }
    let words = select(3u, 7u, DIRECTIONAL);
    let index = (((params.negative * slices + id.z) * r + id.y) * r + id.x) * words;
    let sums = vec3<f32>(f32(acc[index]), f32(acc[index + 1u]), f32(acc[index + 2u]));
    // Level 0 was zeroed by a copy (sparse): only lit texels are written.
    if params.aspect.w == 1.0 && sums.x + sums.y + sums.z == 0.0 {
        return;
    }
    // Each texel times the share its spread keeps in the plane (mod.rs `mip_child_weight`: the
    // mips carry it on), so a level holds what of its light the plane keeps.
    let area = params.scale.w * texel_share((vec2<f32>(id.xy) + 0.5) / f32(r), 1.0 / f32(r));
    let value = sums / params.scale.x * area;
    textureStore(slices_out, vec2<i32>(id.xy), i32(id.z), vec4<f32>(value, 0.0));
    if DIRECTIONAL {
        let axis = params.axis;
        let u = (axis + 1u) % 3u;
        let v = (axis + 2u) % 3u;
        var centre: vec3<f32>;
        centre[axis] = (f32(id.z) + 0.5) / f32(slices);
        centre[u] = (f32(id.x) + 0.5) / f32(r);
        centre[v] = (f32(id.y) + 0.5) / f32(r);
        let c = (centre - vec3<f32>(0.5)) * params.aspect.xyz;
        let lum = (sums.x + sums.y + sums.z) / params.scale.x;
        let m1 = vec3<f32>(
            f32(bitcast<i32>(acc[index + 3u])),
            f32(bitcast<i32>(acc[index + 4u])),
            f32(bitcast<i32>(acc[index + 5u])),
        ) / params.scale.y;
        let m2 = f32(acc[index + 6u]) / params.scale.y;
        let h = params.scale.z;
        let first = c * lum + m1 * h;
        let second = lum * (c[u] * c[u] + c[v] * c[v]) + 2.0 * h * (c[u] * m1[u] + c[v] * m1[v]) + h * h * m2;
        textureStore(moments_out, vec2<i32>(id.xy), i32(id.z), vec4<f32>(first, second) * area);
    }
}
