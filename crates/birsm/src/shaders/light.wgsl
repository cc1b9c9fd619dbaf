// The scene's lights: Mitsuba 3's `directional`, `spot` and `point` emitters, and shadow-map
// lookup. A `Light` is one light *view*, one map drawn from a light: the light itself for a
// directional or spot light, one of the six 90° cube faces of a point light (a spot whose
// "cone" is the face's frustum: falloff 1 inside, and the face counts only the points inside
// it, so the six faces together light every point once). The lights' views are one array.
//
// Spot profile (Mitsuba 3 `spot`, src/emitters/spot.cpp): full intensity within `beam_width`
// of the axis, then linear in *angle* down to zero at `cutoff_angle`. Irradiance at a point x
// with normal n:   directional: E = E_perp * max(0, n·(-dir))
//                  spot:        E = I * falloff(angle) * max(0, n·l) / d²
// Shadows: percentage-closer filtering (Reeves et al. 1987) over (2r+1)² hardware 2×2
// comparisons, with a normal offset of a few shadow texels against acne.

struct Light {
    // The view's view-projection (orthographic for directional, perspective for spot and point).
    view_proj: mat4x4<f32>,
    // xyz: spot or point position; w: 0 = directional, 1 = spot, 2 = a point light's cube face.
    position: vec4<f32>,
    // xyz: direction light travels (directional) or spot axis (unit); 0 for point faces.
    direction: vec4<f32>,
    // rgb: irradiance (directional, W/unit²) or intensity (spot, point: W/sr).
    color: vec4<f32>,
    // cos(cutoff), cos(beam_width), cutoff in radians, 1/(cutoff - beam_width) or 0 for a hard
    // edge; (-2, -2, 0, 0) for point faces (falloff 1 everywhere).
    spot: vec4<f32>,
    // World size of one shadow texel at distance d is x + y*d; z: normal offset in texels;
    // w: PCF radius r in texels.
    shadow: vec4<f32>,
    // x: 1 / shadow-map resolution; y: depth bias in NDC; z: RSM flux scale (stored flux =
    // physical flux × z, keeping half floats in range; one scale for every view); w: unused.
    shadow2: vec4<f32>,
    // x: number of views in the frame (the same in every view); y: the light's index in the
    // scene; z: the cube face 0..6 of a point light; w: unused.
    view: vec4<f32>,
    // Padding to 256 bytes, so that each view can be bound alone at its offset.
    pad: array<vec4<f32>, 5>,
};

// Spot lights and point faces: light from a position (falloff by `spot`, 1/d²).
fn light_is_spot(light: Light) -> bool {
    return light.position.w > 0.5;
}

fn light_is_point_face(light: Light) -> bool {
    return light.position.w > 1.5;
}

// Mitsuba's spot falloff for a direction with cosine `cos_theta` to the axis.
fn spot_falloff(light: Light, cos_theta: f32) -> f32 {
    if cos_theta <= light.spot.x {
        return 0.0;
    }
    if cos_theta >= light.spot.y || light.spot.w == 0.0 {
        return 1.0;
    }
    return clamp((light.spot.z - acos(clamp(cos_theta, -1.0, 1.0))) * light.spot.w, 0.0, 1.0);
}

// Unit vector from x towards the light.
fn light_dir_from(light: Light, x: vec3<f32>) -> vec3<f32> {
    if light_is_spot(light) {
        return normalize(light.position.xyz - x);
    }
    return -light.direction.xyz;
}

// Unshadowed irradiance at x with unit normal n (linear RGB).
fn light_irradiance(light: Light, x: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    if light_is_spot(light) {
        let to_light = light.position.xyz - x;
        let d2 = dot(to_light, to_light);
        let l = to_light * inverseSqrt(d2);
        let falloff = spot_falloff(light, dot(light.direction.xyz, -l));
        return light.color.rgb * falloff * max(dot(n, l), 0.0) / d2;
    }
    return light.color.rgb * max(dot(n, -light.direction.xyz), 0.0);
}

// The point the shadow lookup tests for x with normal n: x moved along n by `shadow.z` texels of
// the view's map at x's distance (against acne).
fn shadow_point(light: Light, x: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    var dist = 0.0;
    if light_is_spot(light) {
        dist = length(light.position.xyz - x);
    }
    let texel_world = light.shadow.x + light.shadow.y * dist;
    return x + n * (texel_world * light.shadow.z);
}

// The cube face of a point light holding direction d from it: +x, -x, +y, -y, +z, -z, the
// order of uniforms.rs `CUBE_FACES` (the face's 90° frustum is where its axis dominates), so
// the six faces light each point once and only one face's shadow map is read.
fn cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    var axis = 0u;
    if a.y > a.x && a.y >= a.z {
        axis = 1u;
    } else if a.z > a.x && a.z > a.y {
        axis = 2u;
    }
    return 2u * axis + select(0u, 1u, d[axis] < 0.0);
}

// Fraction of the view's light that reaches x (1 = lit, 0 = shadowed), PCF-filtered, from layer
// `layer` of the shadow maps. Outside the map: 1 (the light's cone or the scene's box ends
// there); a point light's face (the one `cube_face` chose) clamps to its edge.
fn shadow_visibility(
    light: Light,
    shadow_map: texture_depth_2d_array,
    layer: u32,
    shadow_sampler: sampler_comparison,
    x: vec3<f32>,
    n: vec3<f32>,
) -> f32 {
    let p = shadow_point(light, x, n);
    let clip = light.view_proj * vec4<f32>(p, 1.0);
    if clip.w <= 0.0 {
        return 1.0;
    }
    let ndc = clip.xyz / clip.w;
    var uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if light_is_point_face(light) {
        uv = clamp(uv, vec2<f32>(0.0), vec2<f32>(1.0));
    } else if any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0 {
        return 1.0;
    }
    let depth = ndc.z - light.shadow2.y;
    let r = i32(light.shadow.w);
    var sum = 0.0;
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            let offset = vec2<f32>(f32(dx), f32(dy)) * light.shadow2.x;
            sum += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + offset, layer, depth);
        }
    }
    let taps = f32((2 * r + 1) * (2 * r + 1));
    return sum / taps;
}

// View v's view-projection from a light table (gi.rs `Gi::light_table`: a row of 16 texels per
// view, the bytes of `Light`), for passes that read every view at every pixel.
fn table_view_proj(table: texture_2d<f32>, v: u32) -> mat4x4<f32> {
    let row = i32(v);
    return mat4x4<f32>(
        textureLoad(table, vec2<i32>(0, row), 0),
        textureLoad(table, vec2<i32>(1, row), 0),
        textureLoad(table, vec2<i32>(2, row), 0),
        textureLoad(table, vec2<i32>(3, row), 0),
    );
}

// Light view v from a light table: texel i of row v is vec4 i of `Light` (its padding is not
// read).
fn table_light(table: texture_2d<f32>, v: u32) -> Light {
    let row = i32(v);
    var light: Light;
    light.view_proj = table_view_proj(table, v);
    light.position = textureLoad(table, vec2<i32>(4, row), 0);
    light.direction = textureLoad(table, vec2<i32>(5, row), 0);
    light.color = textureLoad(table, vec2<i32>(6, row), 0);
    light.spot = textureLoad(table, vec2<i32>(7, row), 0);
    light.shadow = textureLoad(table, vec2<i32>(8, row), 0);
    light.shadow2 = textureLoad(table, vec2<i32>(9, row), 0);
    light.view = textureLoad(table, vec2<i32>(10, row), 0);
    return light;
}
