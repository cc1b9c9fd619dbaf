// Screen-space interpolation of the RSM gather (Dachsbacher & Stamminger 2005, §4): each pixel
// takes the four nearest low-resolution samples; if all four lie on the pixel's surface
// (normals within ~25°, within half a low-resolution pixel's footprint of its tangent plane,
// and within eight footprints of it: surfaces seen at grazing angles stretch the distance) their irradiance is interpolated bilinearly, otherwise the full gather is
// recomputed for that pixel. Alpha is 1 where it was recomputed (a debug view and a statistic).
// Prepended: shaders/fullscreen.wgsl, shaders/light.wgsl, rsm_kernel.wgsl, rsm_gather.wgsl.

@group(2) @binding(0) var lowres_irradiance: texture_2d<f32>;

@fragment
fn fs_interpolate(in: RsmGatherIn) -> @location(0) vec4<f32> {
    frame_params(in);
    let pixel = vec2<i32>(in.clip.xy);
    let position = textureLoad(gbuffer_position, pixel, 0);
    let mask = indirect_mask(pixel);
    if position.w == 0.0 || mask <= 0.0 {
        return vec4<f32>(0.0);
    }
    let x = position.xyz;
    let n = textureLoad(gbuffer_normal, pixel, 0).xyz;
    let albedo = textureLoad(gbuffer_albedo, pixel, 0).rgb;

    let stride = params.lowres.x;
    let low_size = vec2<i32>(textureDimensions(lowres_irradiance));
    let c = (vec2<f32>(pixel) + 0.5) / stride - 0.5;
    let base = vec2<i32>(floor(c));
    let f = c - floor(c);
    let footprint = distance(x, params.camera.xyz) * params.lowres.y * stride;
    var suitable = true;
    var e = vec3<f32>(0.0);
    for (var k = 0; k < 4; k++) {
        let offset = vec2<i32>(k & 1, k >> 1);
        let q = clamp(base + offset, vec2<i32>(0), low_size - vec2<i32>(1));
        let rep = representative(q);
        let pq = textureLoad(gbuffer_position, rep, 0);
        let nq = textureLoad(gbuffer_normal, rep, 0).xyz;
        let d = x - pq.xyz;
        suitable = suitable && pq.w > 0.0 && dot(n, nq) > 0.9 && length(d) < 8.0 * footprint
            && abs(dot(d, n)) < 0.5 * footprint;
        let w = select(1.0 - f.x, f.x, offset.x == 1) * select(1.0 - f.y, f.y, offset.y == 1);
        e += w * textureLoad(lowres_irradiance, q, 0).rgb;
    }
    var recomputed = 0.0;
    if !suitable {
        e = rsm_irradiance(params, x, n);
        recomputed = 1.0;
    }
    return vec4<f32>(albedo * INV_PI * e * mask, recomputed);
}
