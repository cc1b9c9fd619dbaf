// Reflective shadow map (Dachsbacher & Stamminger, I3D 2005, §3.1): the scene from the light
// into depth, world position, world normal and reflected flux. Flux per texel is the power the
// texel's surface reflects:
//     directional:  Φ_p = albedo · E⊥ · A⊥        A⊥ = side² of a texel (orthographic)
//     spot:         Φ_p = albedo · I · falloff · ω_p,   ω_p = Δ² / (1 + u² + v²)^{3/2}
// where Δ = 2·tan(half-angle)/res is the texel's side on the image plane at distance 1 and
// (u, v) its position there, so that Σ_p Φ_p is the reflected power (no cosine: the cosine of
// the surface and the 1/cos of its footprint cancel). Alpha holds the texel's world area A_p,
// used by the gather's near-field clamp. One-sided: back faces reflect nothing. Flux is stored
// times the light's flux scale (`Light.shadow2.z`), which the gather divides out.
// The albedo is the material's times its texture, so flux carries the texture's colour;
// alpha-masked texels are cut out. Prepended: shaders/light.wgsl, shaders/scene_vertex.wgsl,
// shaders/material.wgsl.

@group(0) @binding(0) var<storage, read> light_block: Light;

// What the fragments read of the light reaches them as flat varyings beside the scene's vertex
// (the fields of scene_vertex.wgsl's `VertexOut`, the light's, then the material's), copied into `light` by
// `fs_main` (shaders/fullscreen.wgsl says why: lavapipe's fragment loads of a storage buffer).
struct RsmVertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(3) uv: vec2<f32>,
    @location(4) @interpolate(flat) position: vec4<f32>,
    @location(5) @interpolate(flat) direction: vec4<f32>,
    @location(6) @interpolate(flat) color: vec4<f32>,
    @location(7) @interpolate(flat) spot: vec4<f32>,
    @location(8) @interpolate(flat) shadow: vec4<f32>,
    @location(9) @interpolate(flat) shadow2: vec4<f32>,
    @location(10) @interpolate(flat) albedo: vec4<f32>,
    @location(11) @interpolate(flat) texture: vec4<f32>,
};

var<private> light: Light;

fn rsm_vertex(o: VertexOut) -> RsmVertexOut {
    let l = light_block;
    return RsmVertexOut(
        o.clip,
        o.world,
        o.normal,
        o.uv,
        l.position,
        l.direction,
        l.color,
        l.spot,
        l.shadow,
        l.shadow2,
        o.albedo,
        o.texture,
    );
}

struct RsmOut {
    // xyz: world position; w: 1 where geometry was drawn.
    @location(0) position: vec4<f32>,
    @location(1) normal: vec4<f32>,
    // rgb: reflected flux Φ_p; a: world area A_p of the texel.
    @location(2) flux: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> RsmVertexOut {
    return rsm_vertex(scene_vertex(v, light_block.view_proj));
}

// A host renderer's vertex (birsm::gi `HostGeometry`): position and normal only; the draw's
// index (its instance) is its material, UVs are unused (host materials are untextured).
struct HostVertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_host(v: HostVertexIn, @builtin(instance_index) draw: u32) -> RsmVertexOut {
    return rsm_vertex(scene_vertex(VertexIn(v.position, v.normal, draw, vec2<f32>(0.0)), light_block.view_proj));
}

@fragment
fn fs_main(v: RsmVertexOut, @builtin(front_facing) front: bool) -> RsmOut {
    light = Light(mat4x4<f32>(), v.position, v.direction, v.color, v.spot, v.shadow, v.shadow2, vec4<f32>(), array<vec4<f32>, 5>());
    let material = Material(v.albedo, v.texture);
    let colour = material_colour(material, v.uv);
    if material_cut(material, colour.a) {
        discard;
    }
    let n = normalize(v.normal);
    let x = v.world;
    let l = light_dir_from(light, x);
    let cos_surface = dot(n, l);
    var flux = vec3<f32>(0.0);
    var area = 0.0;
    if front && cos_surface > 0.0 {
        let albedo = colour.rgb;
        // Clamp the footprint's 1/cos so that grazing texels get a finite area.
        let inv_cos = 1.0 / max(cos_surface, 0.05);
        if light_is_spot(light) {
            let inv_res = light.shadow2.x;
            let ndc = vec2<f32>(v.clip.x * inv_res * 2.0 - 1.0, 1.0 - v.clip.y * inv_res * 2.0);
            let delta = light.shadow.y;
            let uv = ndc * (0.5 * delta / inv_res);
            let omega = delta * delta / pow(1.0 + dot(uv, uv), 1.5);
            let to_light = light.position.xyz - x;
            let falloff = spot_falloff(light, dot(light.direction.xyz, -l));
            flux = albedo * light.color.rgb * (falloff * omega);
            area = omega * dot(to_light, to_light) * inv_cos;
        } else {
            let side2 = light.shadow.x * light.shadow.x;
            flux = albedo * light.color.rgb * side2;
            area = side2 * inv_cos;
        }
    }
    var out: RsmOut;
    out.position = vec4<f32>(x, 1.0);
    out.normal = vec4<f32>(n, 0.0);
    // Stored scaled (≤ 1) so half floats never overflow; the area is clamped to their range.
    out.flux = vec4<f32>(flux * light.shadow2.z, min(area, 60000.0));
    return out;
}
