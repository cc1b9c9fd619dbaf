// LPV propagation (Kaplanyan & Dachsbacher 2010, §3.3; techniques/lpv): each cell gathers from its
// 6 neighbours. For each of the 5 faces of the cell a neighbour sees, the flux through it is
// Δω_f · max(0, I_s(ω_f)), ω_f from the neighbour's centre to the face centre (Δω = 0.4006696846
// sr straight ahead, 0.4234413544 sr for side faces), times the geometry volume's transmittance
// 1 − B(d) at the face between them (when occlusion is on and this is not the first step), and is
// re-emitted from the cell's centre as Φ_f/π · lobe(n_f). The step's result is also added to the
// accumulated grid. Golden model: techniques/lpv/reference.rs `propagate_step`.
// Prepended: shaders/lpv.wgsl.

@group(0) @binding(0) var light_in: texture_3d<f32>;
@group(0) @binding(1) var accum_in: texture_3d<f32>;
@group(0) @binding(2) var geometry: texture_3d<f32>;
@group(0) @binding(3) var geometry_sampler: sampler;
@group(0) @binding(4) var light_out: texture_storage_3d<rgba16float, write>;
@group(0) @binding(5) var accum_out: texture_storage_3d<rgba16float, write>;
@group(0) @binding(6) var<storage, read> params_block: LpvParams;
// The parameters, copied at the top of every entry point: lavapipe loads a storage buffer at
// a uniform offset once for all lanes only outside any branch or loop (an early return puts
// the rest of the shader in one), else lane by lane (DEVELOPERS.md).
var<private> params: LpvParams;

const FRONT_FACE: f32 = 0.4006697;
const SIDE_FACE: f32 = 0.42344135;

fn direction(i: u32) -> vec3<i32> {
    switch i {
        case 0u: { return vec3<i32>(1, 0, 0); }
        case 1u: { return vec3<i32>(-1, 0, 0); }
        case 2u: { return vec3<i32>(0, 1, 0); }
        case 3u: { return vec3<i32>(0, -1, 0); }
        case 4u: { return vec3<i32>(0, 0, 1); }
        default: { return vec3<i32>(0, 0, -1); }
    }
}

fn neighbour(i: u32, c: vec3<i32>, n: i32, occlusion: bool, gv_side: f32, sum_r: ptr<function, vec4<f32>>, sum_g: ptr<function, vec4<f32>>, sum_b: ptr<function, vec4<f32>>) {
    let d = direction(i);
    let s = c - d;
    if any(s < vec3<i32>(0)) || any(s >= vec3<i32>(n)) {
        return;
    }
    let ir = textureLoad(light_in, s, 0);
    let ig = textureLoad(light_in, s + vec3<i32>(n, 0, 0), 0);
    let ib = textureLoad(light_in, s + vec3<i32>(2 * n, 0, 0), 0);
    let dv = vec3<f32>(d);
    var t = 1.0;
    if occlusion {
        // The face between s and c: geometry-volume coordinates s + ½ + ½d (cell centres at
        // integers), texture coordinates (g + ½) / (n + 1): the 4 corners' mean.
        let g = vec3<f32>(s) + 0.5 + 0.5 * dv;
        let b = textureSampleLevel(geometry, geometry_sampler, (g + 0.5) / gv_side, 0.0);
        t = 1.0 - clamp(sh_eval(b, dv), 0.0, 1.0);
    }
    for (var j = 0u; j < 6u; j++) {
        let f = direction(j);
        if all(f == -d) {
            continue;
        }
        let fv = vec3<f32>(f);
        let w = normalize(dv + 0.5 * fv);
        var solid_angle = SIDE_FACE;
        if all(f == d) {
            solid_angle = FRONT_FACE;
        }
        let lobe = sh_lobe(fv) * (LPV_INV_PI * solid_angle * t);
        *sum_r += lobe * max(sh_eval(ir, w), 0.0);
        *sum_g += lobe * max(sh_eval(ig, w), 0.0);
        *sum_b += lobe * max(sh_eval(ib, w), 0.0);
    }
}

@compute @workgroup_size(4, 4, 4)
fn cs_propagate(@builtin(global_invocation_id) id: vec3<u32>) {
    params = params_block;
    let n = i32(params.cells);
    let c = vec3<i32>(id);
    if any(c >= vec3<i32>(n)) {
        return;
    }
    let occlusion = params.occlusion == 1u;
    let gv_side = f32(n + 1);
    var sum_r = vec4<f32>(0.0);
    var sum_g = vec4<f32>(0.0);
    var sum_b = vec4<f32>(0.0);
    neighbour(0u, c, n, occlusion, gv_side, &sum_r, &sum_g, &sum_b);
    neighbour(1u, c, n, occlusion, gv_side, &sum_r, &sum_g, &sum_b);
    neighbour(2u, c, n, occlusion, gv_side, &sum_r, &sum_g, &sum_b);
    neighbour(3u, c, n, occlusion, gv_side, &sum_r, &sum_g, &sum_b);
    neighbour(4u, c, n, occlusion, gv_side, &sum_r, &sum_g, &sum_b);
    neighbour(5u, c, n, occlusion, gv_side, &sum_r, &sum_g, &sum_b);
    let o = vec3<i32>(n, 0, 0);
    textureStore(light_out, c, sum_r);
    textureStore(light_out, c + o, sum_g);
    textureStore(light_out, c + 2 * o, sum_b);
    textureStore(accum_out, c, textureLoad(accum_in, c, 0) + sum_r);
    textureStore(accum_out, c + o, textureLoad(accum_in, c + o, 0) + sum_g);
    textureStore(accum_out, c + 2 * o, textureLoad(accum_in, c + 2 * o, 0) + sum_b);
}
