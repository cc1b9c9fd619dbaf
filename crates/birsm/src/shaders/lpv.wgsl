// LPV grid parameters and 2-band SH helpers (techniques/lpv: Kaplanyan & Dachsbacher 2010).
// SH coefficients are vec4 (c0, cx, cy, cz) of the basis (Y0, Y1·x, Y1·y, Y1·z). A light grid is a
// 3D texture 3n × n × n: colour channel ch of cell (x, y, z) at texel (x + ch·n, y, z).

struct LpvParams {
    // xyz: corner of cell (0, 0, 0); w: cell side.
    grid: vec4<f32>,
    // cells: cells per side n; rsm_resolution: RSM resolution; stride: camera-sample stride; occlusion: flags (1 = occlusion).
    cells: u32,
    rsm_resolution: u32,
    stride: u32,
    occlusion: u32,
    // x: light fixed-point scale; y: geometry fixed-point scale; z: camera pixel footprint per
    // unit depth (2 tan(fov_y / 2) / height); w: unused.
    scales: vec4<f32>,
    // xyz: camera position; w: unused.
    camera: vec4<f32>,
};

const SH_Y0: f32 = 0.2820948;
const SH_Y1: f32 = 0.4886025;
const SH_LOBE0: f32 = 0.8862269;
const SH_LOBE1: f32 = 1.0233267;
const LPV_INV_PI: f32 = 0.31830988618379067;

fn sh_basis(w: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(SH_Y0, SH_Y1 * w);
}

fn sh_lobe(n: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(SH_LOBE0, SH_LOBE1 * n);
}

fn sh_eval(c: vec4<f32>, w: vec3<f32>) -> f32 {
    return dot(c, sh_basis(w));
}
