//! The CPU golden model of LPV (see the module above): injection, geometry volume, one
//! propagation step and the gather, written plainly and doing what the shaders do (the same
//! fixed point, the same face geometry). The GPU results are tested against it.

use super::sh;
use super::{LpvGrid, VolumeFilter, DIRECTIONS};
use crate::techniques::birsm::reference::Vpl;
use glam::{Vec3, Vec4};
use std::f32::consts::PI;

/// SH intensity of one cell: one `[c₀, c_x, c_y, c_z]` per colour channel.
pub type Cell = [Vec4; 3];

/// Largest |coefficient| one VPL of stored flux ≤ 1 adds: √(π/3)/π.
const MAX_COEFFICIENT: f64 = 0.33;

/// Fixed-point units per unit of SH coefficient, for `vpls` VPLs of stored flux ≤ 1: the sum of
/// all of them into one cell cannot overflow an `i32`.
pub fn fixed_point_scale(vpls: u32) -> f32 {
    ((i32::MAX as f64) / ((vpls as f64 + 1.0) * MAX_COEFFICIENT)).floor() as f32
}

/// Fixed-point units per unit of blocking probability, for `surfels` surfels (each coefficient
/// at most √(π/3) ≈ 1.02).
pub fn geometry_fixed_point_scale(surfels: u32) -> f32 {
    ((i32::MAX as f64) / ((surfels as f64 + 1.0) * 1.1)).floor() as f32
}

/// The SH lobe a VPL of flux `phi` (one channel) and normal `n` injects: Φ/π · lobe(n).
pub fn vpl_lobe(phi: f32, n: Vec3) -> Vec4 {
    sh::lobe(n) * (phi / PI)
}

/// The cell a VPL is injected into: its position moved half a cell along its normal.
pub fn injection_cell(grid: &LpvGrid, vpl: &Vpl) -> Option<[u32; 3]> {
    grid.cell_of(vpl.position + 0.5 * grid.cell * vpl.normal)
}

/// Injection: the SH intensity of every cell, in the RSM's stored flux units, through the
/// same fixed point as the GPU (rounded per VPL and coefficient).
pub fn inject(grid: &LpvGrid, vpls: &[Vpl], scale: f32) -> Vec<Cell> {
    let mut acc = vec![[[0i64; 4]; 3]; grid.cells()];
    for v in vpls {
        if v.flux.max_element() <= 0.0 {
            continue;
        }
        let Some(c) = injection_cell(grid, v) else { continue };
        let cell = &mut acc[grid.index(c)];
        for (ch, sums) in cell.iter_mut().enumerate() {
            let lobe = vpl_lobe(v.flux[ch], v.normal);
            for (k, sum) in sums.iter_mut().enumerate() {
                *sum += (lobe[k] * scale).round() as i64;
            }
        }
    }
    acc.iter()
        .map(|c| std::array::from_fn(|ch| Vec4::from_array(std::array::from_fn(|k| c[ch][k] as f32 / scale))))
        .collect()
}

/// A surfel for the geometry volume: position, unit normal, area (scene units²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surfel {
    /// World position.
    pub position: Vec3,
    /// Unit normal.
    pub normal: Vec3,
    /// Area.
    pub area: f32,
}

/// Cells per side of the geometry volume (its centres are the light grid's cell corners).
pub fn geometry_side(grid: &LpvGrid) -> u32 {
    grid.n + 1
}

/// The blocking-probability SH of one surfel: min(A/s², 1) · lobe(−n).
pub fn surfel_lobe(grid: &LpvGrid, s: &Surfel) -> Vec4 {
    sh::lobe(-s.normal) * (s.area / (grid.cell * grid.cell)).min(1.0)
}

/// The geometry volume of one view's surfels, `(n + 1)³` cells, through the fixed point.
pub fn geometry(grid: &LpvGrid, surfels: &[Surfel], scale: f32) -> Vec<Vec4> {
    let side = geometry_side(grid);
    let mut acc = vec![[0i64; 4]; (side * side * side) as usize];
    for s in surfels {
        let g = (grid.to_grid(s.position) + 0.5).floor();
        if g.cmplt(Vec3::ZERO).any() || g.cmpge(Vec3::splat(side as f32)).any() {
            continue;
        }
        let i = ((g.z as u32 * side + g.y as u32) * side + g.x as u32) as usize;
        let lobe = surfel_lobe(grid, s);
        for k in 0..4 {
            acc[i][k] += (lobe[k] * scale).round() as i64;
        }
    }
    acc.iter().map(|c| Vec4::from_array(std::array::from_fn(|k| c[k] as f32 / scale))).collect()
}

/// Per cell, whichever of two views' geometry volumes has the larger DC term.
pub fn combine_geometry(a: &[Vec4], b: &[Vec4]) -> Vec<Vec4> {
    a.iter().zip(b).map(|(a, b)| if b.x > a.x { *b } else { *a }).collect()
}

/// The geometry volume trilinearly at geometry-index coordinates `g` (cell centres at integers),
/// clamped to its edge.
pub fn sample_geometry(grid: &LpvGrid, gv: &[Vec4], g: Vec3) -> Vec4 {
    let side = geometry_side(grid) as i32;
    let g = g.clamp(Vec3::ZERO, Vec3::splat((side - 1) as f32));
    let base = g.floor();
    let mut out = Vec4::ZERO;
    for (o, w) in trilinear_corners(g - base) {
        let c = [0, 1, 2].map(|a| (base[a] as i32 + o[a]).min(side - 1));
        out += gv[((c[2] * side + c[1]) * side + c[0]) as usize] * w;
    }
    out
}

/// The 8 corners of a trilinear lookup at fraction `f` and their non-zero weights.
fn trilinear_corners(f: Vec3) -> impl Iterator<Item = ([i32; 3], f32)> {
    (0..8).filter_map(move |corner: i32| {
        let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
        let w = (0..3).map(|a| if o[a] == 1 { f[a] } else { 1.0 - f[a] }).product::<f32>();
        (w != 0.0).then_some((o, w))
    })
}

/// Transmittance 1 − B(d) of the geometry volume at the face between cell `s` and its
/// neighbour along `d`.
pub fn transmittance(grid: &LpvGrid, gv: &[Vec4], s: [u32; 3], d: [i32; 3]) -> f32 {
    let dv = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
    let g = Vec3::new(s[0] as f32, s[1] as f32, s[2] as f32) + 0.5 + 0.5 * dv;
    1.0 - sh::eval(sample_geometry(grid, gv, g), dv).clamp(0.0, 1.0)
}

/// One propagation step: every cell gathers from its 6 neighbours through its faces (the
/// module docs), with the geometry volume's transmittance when given.
pub fn propagate_step(grid: &LpvGrid, src: &[Cell], gv: Option<&[Vec4]>) -> Vec<Cell> {
    let n = grid.n as i32;
    let mut out = vec![[Vec4::ZERO; 3]; grid.cells()];
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let mut sum = [Vec4::ZERO; 3];
                for d in DIRECTIONS {
                    let s = [x - d[0], y - d[1], z - d[2]];
                    if s.iter().any(|&v| v < 0 || v >= n) {
                        continue;
                    }
                    let s = s.map(|v| v as u32);
                    let source = &src[grid.index(s)];
                    let t = gv.map_or(1.0, |gv| transmittance(grid, gv, s, d));
                    let dv = Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
                    for f in DIRECTIONS {
                        if f == [-d[0], -d[1], -d[2]] {
                            continue;
                        }
                        let fv = Vec3::new(f[0] as f32, f[1] as f32, f[2] as f32);
                        let w = (dv + 0.5 * fv).normalize();
                        let solid_angle = if f == d { sh::FRONT_FACE } else { sh::SIDE_FACE };
                        let lobe = sh::lobe(fv) / PI;
                        for ch in 0..3 {
                            let flux = solid_angle * sh::eval(source[ch], w).max(0.0) * t;
                            sum[ch] += lobe * flux;
                        }
                    }
                }
                out[grid.index([x as u32, y as u32, z as u32])] = sum;
            }
        }
    }
    out
}

/// Total flux of a grid per channel: Σ ∫ I dω.
pub fn total_flux(cells: &[Cell]) -> Vec3 {
    cells.iter().fold(Vec3::ZERO, |acc, c| {
        acc + Vec3::new(sh::integral(c[0]), sh::integral(c[1]), sh::integral(c[2]))
    })
}

/// The grid trilinearly at world point `p` (cell centres at i + ½), clamped to the grid, as the
/// GPU's hardware filtering reads it.
pub fn sample(grid: &LpvGrid, cells: &[Cell], p: Vec3) -> Cell {
    let n = grid.n as i32;
    let g = (grid.to_grid(p) - 0.5).clamp(Vec3::ZERO, Vec3::splat((n - 1) as f32));
    let base = g.floor();
    let mut out = [Vec4::ZERO; 3];
    for (o, w) in trilinear_corners(g - base) {
        let c = [0, 1, 2].map(|a| (base[a] as i32 + o[a]).min(n - 1) as u32);
        let cell = &cells[grid.index(c)];
        for (o, v) in out.iter_mut().zip(cell) {
            *o += *v * w;
        }
    }
    out
}

/// The grid at world point `p` with the tricubic B-spline (the position clamped to the grid as
/// [`sample`] does, the texels i−1..i+2 around it clamped to the grid): the exact sum that the
/// GPU folds into eight trilinear fetches.
pub fn sample_cubic(grid: &LpvGrid, cells: &[Cell], p: Vec3) -> Cell {
    let n = grid.n as i32;
    let g = (grid.to_grid(p) - 0.5).clamp(Vec3::ZERO, Vec3::splat((n - 1) as f32));
    let mut out = [Vec4::ZERO; 3];
    for (idx, weight) in crate::techniques::birsm::reference::bspline_taps(g.to_array(), [n; 3]) {
        let cell = &cells[grid.index(idx.map(|i| i as u32))];
        for (o, v) in out.iter_mut().zip(cell) {
            *o += *v * weight;
        }
    }
    out
}

/// [`sample`] or [`sample_cubic`], by `filter`.
pub fn sample_with(grid: &LpvGrid, cells: &[Cell], p: Vec3, filter: VolumeFilter) -> Cell {
    match filter {
        VolumeFilter::Trilinear => sample(grid, cells, p),
        VolumeFilter::Cubic => sample_cubic(grid, cells, p),
    }
}

/// Irradiance (stored flux units per unit²) onto a surface at `x` with normal `n` from the
/// accumulated grid read with `filter`: half a cell in front, damped when `damping` (the
/// module docs).
pub fn gather(grid: &LpvGrid, accum: &[Cell], x: Vec3, n: Vec3, damping: bool, filter: VolumeFilter) -> Vec3 {
    let near = sample_with(grid, accum, x + 0.5 * grid.cell * n, filter);
    let inv_area = 1.0 / (grid.cell * grid.cell);
    let e = Vec3::from_array(std::array::from_fn(|ch| {
        let c = near[ch];
        (sh::LOBE0 * c.x - sh::LOBE1 * Vec3::new(c.y, c.z, c.w).dot(n)).max(0.0) * inv_area
    }));
    e * if damping { damping_factor(grid, accum, x, n, &near, filter) } else { 1.0 }
}

/// The damping factor: DC intensity one and a half cells out over half a cell out, where it
/// falls.
pub fn damping_factor(
    grid: &LpvGrid,
    accum: &[Cell],
    x: Vec3,
    n: Vec3,
    near: &Cell,
    filter: VolumeFilter,
) -> f32 {
    let far = sample_with(grid, accum, x + 1.5 * grid.cell * n, filter);
    let dc = |c: &Cell| c[0].x + c[1].x + c[2].x;
    let (a, b) = (dc(near), dc(&far));
    if a > 0.0 && b < a {
        (b / a).max(0.0)
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Aabb;

    fn grid(n: u32) -> LpvGrid {
        LpvGrid::new(&Aabb { min: Vec3::ZERO, max: Vec3::splat(1.0) }, n)
    }

    fn centre_vpl(g: &LpvGrid, normal: Vec3) -> Vpl {
        let c = g.min + Vec3::splat((g.n / 2) as f32 + 0.5) * g.cell - 0.5 * g.cell * normal;
        Vpl { position: c, normal, flux: Vec3::new(0.5, 0.25, 0.125) }
    }

    #[test]
    fn face_solid_angles_cover_the_sphere() {
        let total = 6.0 * (sh::FRONT_FACE + 4.0 * sh::SIDE_FACE);
        assert!((total / (4.0 * PI) - 1.0).abs() < 2e-4, "{total}");
        // The solid angle of a unit square at distance 1.5 seen face-on, and of a side face.
        let square = |d: f64| 4.0 * (1.0 / (2.0 * d * (4.0 * d * d + 2.0).sqrt())).atan();
        assert!((square(1.5) - sh::FRONT_FACE as f64).abs() < 1e-6);
    }

    #[test]
    fn a_lambertian_vpl_keeps_its_flux_in_sh() {
        let n = Vec3::new(0.3, -0.8, 0.52).normalize();
        assert!((sh::integral(vpl_lobe(2.0, n)) - 2.0).abs() < 1e-5);
        // SH(1) of the clamped cosine is 0.75 on its axis and −0.25 against it.
        assert!((sh::eval(sh::lobe(n), n) - 0.75).abs() < 1e-4);
        assert!((sh::eval(sh::lobe(n), -n) + 0.25).abs() < 1e-4);
    }

    #[test]
    fn an_isotropic_cell_passes_on_all_its_flux_and_a_lobe_most_of_it() {
        let g = grid(9);
        let mut cells = vec![[Vec4::ZERO; 3]; g.cells()];
        cells[g.index([4, 4, 4])] = [Vec4::new(1.0, 0.0, 0.0, 0.0); 3];
        let before = total_flux(&cells);
        let after = total_flux(&propagate_step(&g, &cells, None));
        assert!((after.x / before.x - 1.0).abs() < 1e-3, "{before} -> {after}");
        // A clamped-cosine lobe: its SH evaluation is negative behind it, clamped per face.
        let vpl = centre_vpl(&g, Vec3::Y);
        let injected = inject(&g, &[vpl], fixed_point_scale(1));
        let ratio = total_flux(&propagate_step(&g, &injected, None)).x / total_flux(&injected).x;
        assert!((0.9..1.3).contains(&ratio), "{ratio}");
    }

    #[test]
    fn propagation_is_mirror_symmetric_about_the_vpl() {
        let g = grid(11);
        let vpl = centre_vpl(&g, Vec3::Y);
        let mut cells = inject(&g, &[vpl], fixed_point_scale(1));
        for _ in 0..3 {
            cells = propagate_step(&g, &cells, None);
        }
        // After an odd number of steps light sits at odd Manhattan distances from the source.
        let energy = |c: [u32; 3]| sh::integral(cells[g.index(c)][0]);
        for (a, b) in [([3, 6, 5], [7, 6, 5]), ([5, 6, 3], [5, 6, 7]), ([4, 5, 5], [6, 5, 5])] {
            let (ea, eb) = (energy(a), energy(b));
            assert!(ea > 0.0 && (ea - eb).abs() <= 1e-5 * ea.abs(), "{a:?} {ea} vs {b:?} {eb}");
        }
        // And light goes up, along the normal, more than down.
        assert!(energy([5, 8, 5]) > 4.0 * energy([5, 2, 5]).max(1e-9));
    }

    #[test]
    fn a_blocking_wall_in_the_geometry_volume_stops_light() {
        let g = grid(9);
        let vpl = centre_vpl(&g, Vec3::Y);
        let injected = inject(&g, &[vpl], fixed_point_scale(1));
        // A wall facing down (normal -y) across the face above the VPL's cell.
        let wall_y = g.min.y + 5.0 * g.cell;
        let surfels: Vec<Surfel> = (0..40)
            .flat_map(|i| (0..40).map(move |j| (i, j)))
            .map(|(i, j)| Surfel {
                position: Vec3::new(
                    g.min.x + i as f32 * 0.25 * g.cell,
                    wall_y,
                    g.min.z + j as f32 * 0.25 * g.cell,
                ),
                normal: -Vec3::Y,
                area: 0.0625 * g.cell * g.cell,
            })
            .collect();
        let gv = geometry(&g, &surfels, geometry_fixed_point_scale(surfels.len() as u32));
        let open = propagate_step(&g, &injected, None);
        let blocked = propagate_step(&g, &injected, Some(&gv));
        let above = g.index([4, 5, 4]);
        assert!(sh::integral(open[above][0]) > 0.0);
        // One wall of area s² per cell face blocks B = 0.75 (the L1 lobe's peak): fuzzy, as in the paper.
        let kept = sh::integral(blocked[above][0]) / sh::integral(open[above][0]);
        assert!((0.2..0.3).contains(&kept), "{kept}");
    }
}
