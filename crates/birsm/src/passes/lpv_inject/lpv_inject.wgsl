// LPV injection (Kaplanyan & Dachsbacher 2010, §3.1–3.2; techniques/lpv). `cs_inject_light`: every
// lit RSM texel is a Lambertian VPL, Φ/π · lobe(n) in SH, added to the cell of its position moved
// half a cell along n. `cs_inject_geometry_rsm` / `_camera`: surfels of the RSM and of the camera
// G-buffer add their blocking probability min(A/s², 1) · lobe(−n) to the geometry-volume cell
// (centres at the light grid's corners) nearest to them. Integer atomics in fixed point, exact
// and order-independent; `cs_resolve_*` turn the sums into floating-point 3D textures.
// Golden model: techniques/lpv/reference.rs `inject`, `geometry`, `combine_geometry`.
// Prepended: shaders/lpv.wgsl.

// The RSM, a layer per light view: invocation z reads layer z (every view's light goes into
// one grid; their surfels into the RSM's geometry volume).
@group(0) @binding(0) var rsm_position: texture_2d_array<f32>;
@group(0) @binding(1) var rsm_normal: texture_2d_array<f32>;
@group(0) @binding(2) var rsm_flux: texture_2d_array<f32>;
@group(0) @binding(3) var gbuffer_position: texture_2d<f32>;
@group(0) @binding(4) var gbuffer_normal: texture_2d<f32>;
// [cell][channel][coefficient] and [view][cell][coefficient], i32 fixed point.
@group(0) @binding(5) var<storage, read_write> light_sums: array<atomic<i32>>;
@group(0) @binding(6) var<storage, read_write> geometry_sums: array<atomic<i32>>;
@group(0) @binding(7) var<storage, read> params_block: LpvParams;
// The parameters, copied at the top of every entry point: lavapipe loads a storage buffer at
// a uniform offset once for all lanes only outside any branch or loop (an early return puts
// the rest of the shader in one), else lane by lane (DEVELOPERS.md).
var<private> params: LpvParams;

@group(1) @binding(0) var light_out: texture_storage_3d<rgba16float, write>;
@group(1) @binding(1) var accum_out: texture_storage_3d<rgba16float, write>;
@group(1) @binding(2) var geometry_out: texture_storage_3d<rgba16float, write>;

fn add_sh(base: u32, c: vec4<f32>, scale: f32, to_light: bool) {
    let v = vec4<i32>(round(c * scale));
    if to_light {
        atomicAdd(&light_sums[base], v.x);
        atomicAdd(&light_sums[base + 1u], v.y);
        atomicAdd(&light_sums[base + 2u], v.z);
        atomicAdd(&light_sums[base + 3u], v.w);
    } else {
        atomicAdd(&geometry_sums[base], v.x);
        atomicAdd(&geometry_sums[base + 1u], v.y);
        atomicAdd(&geometry_sums[base + 2u], v.z);
        atomicAdd(&geometry_sums[base + 3u], v.w);
    }
}

fn grid_coord(p: vec3<f32>) -> vec3<f32> {
    return (p - params.grid.xyz) / params.grid.w;
}

@compute @workgroup_size(8, 8, 1)
fn cs_inject_light(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let res = params.rsm_resolution;
    if id.x >= res || id.y >= res {
        return;
    }
    let texel = vec2<i32>(id.xy);
    let flux = textureLoad(rsm_flux, texel, id.z, 0).rgb;
    if max(flux.r, max(flux.g, flux.b)) <= 0.0 {
        return;
    }
    let n = textureLoad(rsm_normal, texel, id.z, 0).xyz;
    let x = textureLoad(rsm_position, texel, id.z, 0).xyz;
    let g = floor(grid_coord(x + 0.5 * params.grid.w * n));
    let side = f32(params.cells);
    if any(g < vec3<f32>(0.0)) || any(g >= vec3<f32>(side)) {
        return;
    }
    let c = vec3<u32>(g);
    let cell = (c.z * params.cells + c.y) * params.cells + c.x;
    let lobe = sh_lobe(n) * LPV_INV_PI;
    add_sh(cell * 12u, lobe * flux.r, params.scales.x, true);
    add_sh(cell * 12u + 4u, lobe * flux.g, params.scales.x, true);
    add_sh(cell * 12u + 8u, lobe * flux.b, params.scales.x, true);
}

fn inject_surfel(view: u32, x: vec3<f32>, n: vec3<f32>, area: f32) {
    let side = params.cells + 1u;
    let g = floor(grid_coord(x) + 0.5);
    if any(g < vec3<f32>(0.0)) || any(g >= vec3<f32>(f32(side))) {
        return;
    }
    let c = vec3<u32>(g);
    let cell = (c.z * side + c.y) * side + c.x;
    let s2 = params.grid.w * params.grid.w;
    let lobe = sh_lobe(-n) * min(area / s2, 1.0);
    add_sh((view * side * side * side + cell) * 4u, lobe, params.scales.y, false);
}

@compute @workgroup_size(8, 8, 1)
fn cs_inject_geometry_rsm(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let res = params.rsm_resolution;
    if id.x >= res || id.y >= res {
        return;
    }
    let texel = vec2<i32>(id.xy);
    let position = textureLoad(rsm_position, texel, id.z, 0);
    if position.w == 0.0 {
        return;
    }
    // The RSM's alpha holds the texel's world area (rsm.wgsl), 0 where unlit.
    let area = textureLoad(rsm_flux, texel, id.z, 0).a;
    if area <= 0.0 {
        return;
    }
    inject_surfel(0u, position.xyz, textureLoad(rsm_normal, texel, id.z, 0).xyz, area);
}

@compute @workgroup_size(8, 8, 1)
fn cs_inject_geometry_camera(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let size = vec2<u32>(textureDimensions(gbuffer_position));
    let stride = params.stride;
    let pixel = id.xy * stride + vec2<u32>(stride / 2u);
    if pixel.x >= size.x || pixel.y >= size.y {
        return;
    }
    let position = textureLoad(gbuffer_position, vec2<i32>(pixel), 0);
    if position.w == 0.0 {
        return;
    }
    let n = textureLoad(gbuffer_normal, vec2<i32>(pixel), 0).xyz;
    let to_eye = params.camera.xyz - position.xyz;
    let d = length(to_eye);
    // A sample stands for stride² pixels, each of footprint (d · 2 tan(fov/2) / H)² / cos.
    let side = d * params.scales.z * f32(stride);
    let inv_cos = 1.0 / max(abs(dot(n, to_eye / d)), 0.05);
    inject_surfel(1u, position.xyz, n, side * side * inv_cos);
}

@compute @workgroup_size(4, 4, 4)
fn cs_resolve_light(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let n = params.cells;
    if any(id >= vec3<u32>(n)) {
        return;
    }
    let cell = (id.z * n + id.y) * n + id.x;
    for (var ch = 0u; ch < 3u; ch++) {
        let base = cell * 12u + ch * 4u;
        let v = vec4<f32>(
            f32(atomicLoad(&light_sums[base])),
            f32(atomicLoad(&light_sums[base + 1u])),
            f32(atomicLoad(&light_sums[base + 2u])),
            f32(atomicLoad(&light_sums[base + 3u])),
        ) / params.scales.x;
        let texel = vec3<i32>(i32(id.x + ch * n), i32(id.y), i32(id.z));
        textureStore(light_out, texel, v);
        textureStore(accum_out, texel, v);
    }
}

@compute @workgroup_size(4, 4, 4)
fn cs_resolve_geometry(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let side = params.cells + 1u;
    if any(id >= vec3<u32>(side)) {
        return;
    }
    let cell = (id.z * side + id.y) * side + id.x;
    var best = vec4<f32>(0.0);
    for (var view = 0u; view < 2u; view++) {
        let base = (view * side * side * side + cell) * 4u;
        let v = vec4<f32>(
            f32(atomicLoad(&geometry_sums[base])),
            f32(atomicLoad(&geometry_sums[base + 1u])),
            f32(atomicLoad(&geometry_sums[base + 2u])),
            f32(atomicLoad(&geometry_sums[base + 3u])),
        ) / params.scales.y;
        if v.x > best.x {
            best = v;
        }
    }
    textureStore(geometry_out, vec3<i32>(id), best);
}
