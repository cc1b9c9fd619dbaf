//! What blocks propagated light: the scene's triangles voxelised on the slice grid, as optical
//! depth per slice and mip level, read by the propagation once per transfer
//! (`propagate.wgsl`).
//!
//! Unlike LPV's geometry volume, which is built from what the RSM and the G-buffer happen to see,
//! this one is built from the whole mesh: a block's back face blocks as well as its front.
//!
//! 1. **Coverage.** For slices along axis a, a level-0 cell (one slice thick, one slice-image
//!    texel wide) is crossed by light travelling along a. A surface element of area dA and
//!    normal n inside it hides dA·|n_a| of the cell's cross-section A_cell, so its coverage is
//!    c = Σ A_clip·|n_a| / A_cell, A_clip the area of each triangle clipped to the cell (exact,
//!    so a wall covers its cells fully), clamped to 1. Surfaces are opaque from both sides;
//!    alpha cut-outs count as opaque. Cells are independent: a slanted surface whose crossing
//!    is shared by two cells of a column leaks a little ((1 − c₁)(1 − c₂) > 0).
//! 2. **Transmittance.** t = max(1 − c, [`MIN_TRANSMITTANCE`]); a coarser level's cell holds the
//!    mean of its 2 × 2 children's t (light spread over a wider footprint gets through the gaps),
//!    stored as optical depth τ = −ln t.
//! 3. **Attenuation.** Light reaching a receiver from a source k slices away passes a cone whose
//!    apex is the receiver: at d slices from it, about as wide as the kernel of transfer d
//!    (0.7·dΔ, see `KERNEL_WIDTH_PER_DISTANCE`). So slice j ∓ d is read at transfer d's mip
//!    level, and transfer k is attenuated by exp(−Σ_d τ), d = 3 … k − 2: a running sum over the
//!    transfer loop, one read per transfer. (Reading every slice at transfer k's own, coarsest
//!    level let a wall leak half the light of an emitter right behind it: test
//!    `a_wall_slab_blocks_the_light_behind_it`.)
//!
//! 4. **Lateral attenuation** (with directional transfer, in the ambient cube): surfaces parallel
//!    to a family's axis (|n_a| = 0) block nothing in step 3, yet they stop the light that
//!    spreads sideways; [`Opacity::lateral_depth`] takes them between each cell and its
//!    family's mean source.
//!
//! The sum leaves out the slice next to the source
//! and the two slices next to the receiver ([`SOURCE_MARGIN`], [`RECEIVER_MARGIN`]): injection
//! splats a surface's light over two slices and the tricubic gather reads up to two slices
//! beyond the receiver's, so a surface would otherwise block part of its own light and shadow
//! itself as a receiver.
//!
//! It depends on the geometry and the slicing only, never on the light: built when the scene or
//! the slicing changes, and kept while the light moves. Built on the CPU (it is also the golden
//! model's), at scene load — the scenes here have static geometry.

use super::{plane_axes, BirsmSettings, SceneVolume};
use crate::scene::closed_triangles;
use glam::Vec3;

/// The smallest transmittance of a cell: a wall blocks all but 1/1000 of the light.
pub const MIN_TRANSMITTANCE: f32 = 1e-3;

/// Slices next to the source that do not attenuate a transfer (see the module docs): injection
/// splats a surface's light over the two slices nearest to it.
pub const SOURCE_MARGIN: u32 = 1;

/// Slices next to the receiver that do not attenuate a transfer: the tricubic gather reads up
/// to two slices beyond the one a receiver lies in, so a surface (a wall 0.2 m thick, a block)
/// would otherwise shadow itself. Transfer k is attenuated by slices j ∓ 3 … j ∓ (k − 2), none
/// for k < 5.
pub const RECEIVER_MARGIN: u32 = 2;

/// Optical depth per slice and level for slices along one axis.
#[derive(Debug, Clone, PartialEq)]
pub struct OpacityAxis {
    /// Slices N.
    pub slices: usize,
    /// Finest in-plane resolution R_o = min(R, N rounded up to a power of two): no transfer
    /// reads a finer level ([`opacity_resolution`]).
    pub resolution: usize,
    /// Slice-image level l is opacity level l − `level_offset` (log2(R / R_o)).
    pub level_offset: usize,
    /// `levels[l]` holds N layers of (R_o >> l)² optical depths τ (rounded to f16, as the GPU
    /// stores them), index `(j · S + y) · S + x`.
    pub levels: Vec<Vec<f32>>,
}

/// The opacity's finest in-plane resolution for `settings`: the slices' R, but at most N rounded
/// up to a power of two, since the finest level a transfer reads (d = 3, a footprint 0.7·3
/// slices wide) is no finer than one texel per slice unless the box is more than about 2.1
/// times thinner along that axis than across it (there the thin axis reads the opacity's
/// finest level instead, clamped).
pub fn opacity_resolution(settings: &BirsmSettings) -> u32 {
    settings.slice_resolution.min(settings.slices.next_power_of_two())
}

impl OpacityAxis {
    /// τ at opacity level `level`, slice `layer`, texel (x, y).
    pub fn get(&self, level: usize, layer: usize, x: usize, y: usize) -> f32 {
        let s = self.resolution >> level;
        self.levels[level][(layer * s + y) * s + x]
    }

    /// Bilinear read of τ of slice `layer` at slice-image level `level` (finer ones clamped to
    /// the opacity's finest) and uv ∈ \[0,1\]², clamped to the plane's edge.
    pub fn depth(&self, level: usize, layer: usize, u: f32, v: f32) -> f32 {
        self.bilinear(level.saturating_sub(self.level_offset).min(self.levels.len() - 1), layer, u, v)
    }

    /// Bilinear read of τ at opacity level `level` (clamp-to-edge), as the sampler reads it.
    fn bilinear(&self, level: usize, layer: usize, u: f32, v: f32) -> f32 {
        let s = (self.resolution >> level) as i64;
        let (x, y) = (u * s as f32 - 0.5, v * s as f32 - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |xi: i64, yi: i64| {
            self.get(level, layer, xi.clamp(0, s - 1) as usize, yi.clamp(0, s - 1) as usize)
        };
        let (x0, y0) = (x0 as i64, y0 as i64);
        let (a, b, c, d) = (at(x0, y0), at(x0 + 1, y0), at(x0, y0 + 1), at(x0 + 1, y0 + 1));
        let top = a + (b - a) * fx;
        let bottom = c + (d - c) * fx;
        top + (bottom - top) * fy
    }

    /// τ at fractional opacity level `level` (clamped to the levels): the two levels around it
    /// blended by its fraction, as a sampler with a linear mip filter reads them.
    pub fn sample(&self, level: f32, layer: usize, u: f32, v: f32) -> f32 {
        let level = level.clamp(0.0, (self.levels.len() - 1) as f32);
        let lo = level.floor() as usize;
        let hi = (lo + 1).min(self.levels.len() - 1);
        let (a, b) = (self.bilinear(lo, layer, u, v), self.bilinear(hi, layer, u, v));
        a + (b - a) * (level - lo as f32)
    }

    /// Transmittance of slices `lo..=hi` at one slice-image level (1 when the range is empty).
    pub fn transmittance(&self, level: usize, lo: usize, hi: usize, u: f32, v: f32) -> f32 {
        (-(lo..=hi).map(|j| self.depth(level, j, u, v)).sum::<f32>()).exp()
    }

    /// The optical depth that transfer k adds to the running sum into slice `j` at uv: slice
    /// j ∓ d, d = k − 1 − source margin, read at level ⌊lods\[d − 1\]⌋ (clamped to the
    /// coarsest); zero for d ≤ the receiver margin or outside the slices.
    pub fn depth_term(&self, lods: &[f32], j: usize, negative: bool, k: usize, u: f32, v: f32) -> f32 {
        let max_level = self.levels.len() - 1 + self.level_offset;
        let d = k as i64 - 1 - SOURCE_MARGIN as i64;
        if d <= RECEIVER_MARGIN as i64 {
            return 0.0;
        }
        let layer = if negative { j as i64 + d } else { j as i64 - d };
        if !(0..self.slices as i64).contains(&layer) {
            return 0.0;
        }
        let level = (lods[d as usize - 1].floor() as usize).min(max_level);
        self.depth(level, layer as usize, u, v)
    }

    /// The transmittance of transfers k = 1 ..= `lods.len()` into slice `j` at uv: the running
    /// sum of [`Self::depth_term`], all read at uv.
    pub fn transmittances(&self, lods: &[f32], j: usize, negative: bool, u: f32, v: f32) -> Vec<f32> {
        let mut depth = 0.0f32;
        (1..=lods.len())
            .map(|k| {
                depth += self.depth_term(lods, j, negative, k, u, v);
                (-depth).exp()
            })
            .collect()
    }
}

/// Cells at either end of the segment from a cell to a family's mean source that
/// [`Opacity::lateral_depth`] leaves out: the mean source lies on its own surface, and the
/// ambient cube's cell serves receivers up to a cell and a half away (the gather reads one cell in
/// front of a surface, `BirsmSettings::lookup_offset`, with a B-spline half a cell wide), so
/// neither surface may block its own light.
pub const LATERAL_MARGIN: f32 = 1.5;

/// Cells per axis of the blocks that share one lateral attenuation in the ambient cube
/// (birsm_cube.wgsl, reference.rs `ambient_cube`): each family's [`Opacity::lateral_depth`] is
/// taken once per block of 2³ cells, from the families' light read at the block's centre (their
/// mean over its cells) — an eighth of the segments. The cone is wider than a cell beyond its
/// first few cells, so the attenuation varies slowly; measured on five scenes in docs/birsm.md
/// ("The ambient cube's cost"), with 4 and with trilinear interpolation between blocks worse.
pub const LATERAL_BLOCK: u32 = 2;

/// The share of a family's sources that lie beyond a plane across the segment from a cell to
/// their mean, as [`Opacity::lateral_depth`] counts them: the sources as the uniform disk of
/// their spread σ (radius √2·σ, [`CONE_DIAMETER_PER_SIGMA`]), the plane at distance `x` from the
/// mean towards the cell (negative: beyond the mean), both in cells. 1 for a plane more than the
/// disk's radius on the cell's side, ½ through the mean, 0 beyond the disk.
pub fn beyond_share(x: f32, sigma: f32) -> f32 {
    let radius = (0.5 * CONE_DIAMETER_PER_SIGMA * sigma).max(1e-3);
    let u = (x / radius).clamp(-1.0, 1.0);
    1.0 - (u.acos() - u * (1.0 - u * u).max(0.0).sqrt()) / std::f32::consts::PI
}

/// The diameter of [`Opacity::lateral_depth`]'s cone at the source, in standard deviations σ of
/// the sources' in-plane spread: 2√2, the diameter of the uniform disk with that variance
/// (σ² = a²/2 for radius a, both in-plane axes together) — the disks the spread blend κ is
/// derived from (`directional_weight`).
pub const CONE_DIAMETER_PER_SIGMA: f32 = 2.828_427;

/// The opacity of a scene for one slicing: one [`OpacityAxis`] per axis of every surface, and
/// one per family of the surfaces that light travelling that way enters.
#[derive(Debug, Clone, PartialEq)]
pub struct Opacity {
    /// Axes x, y, z: every surface, from both sides (the lateral attenuation's,
    /// [`Self::lateral_depth`]).
    pub axes: [OpacityAxis; 3],
    /// Families 2a + s (s = 1: travelling along −a): what the propagation attenuates that
    /// family's light by. A closed surface ([`closed_triangles`]) counts only where light
    /// travelling that way enters it (n_a < 0 for +a), an open one from both sides: a ray
    /// through a solid block crosses two of its faces but is blocked once. Counted from both
    /// sides, a block hid the square of its coverage's complement where a coarse level covers it
    /// partly ((1 − c)² instead of 1 − c), which darkened the wall behind `room`'s cube well
    /// beyond its penumbra (docs/birsm.md "A closed surface blocks once").
    pub families: [OpacityAxis; 6],
}

impl Opacity {
    /// Voxelises `triangles` (world space) for the slicing of `settings` over `volume`.
    pub fn build(triangles: &[[Vec3; 3]], volume: &SceneVolume, settings: &BirsmSettings) -> Self {
        let (n, r) = (settings.slices as usize, opacity_resolution(settings) as usize);
        let level_offset = (settings.slice_resolution as usize / r).trailing_zeros() as usize;
        let levels = r.trailing_zeros() as usize + 1;
        let closed = closed_triangles(triangles);
        let coverage: Vec<[Vec<f32>; 3]> =
            (0..3).map(|a| coverage(triangles, &closed, volume, a, n, r)).collect();
        let pyramid = |coverage: &[f32]| {
            let mut t: Vec<f32> =
                coverage.iter().map(|c| (1.0 - c.min(1.0)).max(MIN_TRANSMITTANCE)).collect();
            let mut out = Vec::with_capacity(levels);
            for l in 0..levels {
                let s = r >> l;
                if l > 0 {
                    let p = s * 2;
                    t = (0..n * s * s)
                        .map(|i| {
                            let (x, y, j) = (i % s, (i / s) % s, i / (s * s));
                            let at = |dx: usize, dy: usize| t[(j * p + 2 * y + dy) * p + 2 * x + dx];
                            0.25 * (at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1))
                        })
                        .collect();
                }
                // Stored as f16, as the GPU's texture holds it (`OPACITY_FORMAT`), so that the
                // model reads what the propagation reads.
                out.push(t.iter().map(|t| super::reference::to_f16(-t.ln())).collect());
            }
            OpacityAxis { slices: n, resolution: r, level_offset, levels: out }
        };
        let axes = std::array::from_fn(|a| pyramid(&coverage[a][0]));
        let families = std::array::from_fn(|f| pyramid(&coverage[f / 2][1 + f % 2]));
        Self { axes, families }
    }

    /// Lateral occlusion (the ambient cube, birsm_cube.wgsl `lateral_depth`): the optical depth of
    /// the surfaces parallel to `axis` between a cell at normalized box position `a` and its
    /// family's mean source at `b`, whose in-plane spread is `sigma` (moment space: units of the
    /// box's largest side). The propagation's occlusion sees only surfaces that face the family's
    /// axis (coverage ∝ |n_axis|); a wall parallel to the flow, a partition beside which light
    /// spreads sideways, blocks nothing there. Here every slice of the other two axes that the
    /// segment crosses adds its τ times the share of its thickness crossed, read where the
    /// segment is halfway through it, at the mip level of a cone from the cell (diameter 0) to the
    /// source (diameter [`CONE_DIAMETER_PER_SIGMA`] · σ): spread sources are partly seen past a
    /// blocker, a point source is not. [`LATERAL_MARGIN`] cells at either end are left out. The
    /// two occlusions count different surfaces (by |n_axis| and by the other components), so
    /// their attenuations multiply.
    ///
    /// A slice blocks only the sources that lie beyond it, seen from the cell: of a slice whose
    /// optical depth on the segment is δ, the share f of the sources beyond it ([`beyond_share`],
    /// the uniform disk of the sources' spread around the mean) passes exp(−δ) and the rest all,
    /// so it adds −ln(1 − f + f·exp(−δ)). Far from the mean source on the cell's side f = 1 and
    /// that is δ; a blocker standing among the sources (a block on a lit floor, the mean source
    /// at its foot) hides only part of them.
    pub fn lateral_depth(&self, a: Vec3, b: Vec3, sigma: f32, axis: usize, cells: usize) -> f32 {
        let n = cells as f32;
        let d = (b - a) * n;
        let len = d.abs().max_element();
        if len <= 2.0 * LATERAL_MARGIN {
            return 0.0;
        }
        let t0 = LATERAL_MARGIN / len;
        let per_cell = self.axes[0].resolution as f32 / n;
        let mut tau = 0.0;
        for c in (0..3).filter(|c| *c != axis && d[*c] != 0.0) {
            let (start, end) = (a[c] * n + d[c] * t0, a[c] * n + d[c] * (1.0 - t0));
            let (lo, hi) = (start.min(end), start.max(end));
            let (first, last) = ((lo.floor() as i64).max(0), (hi.ceil() as i64 - 1).min(cells as i64 - 1));
            for i in first..=last {
                let (s0, s1) = (lo.max(i as f32), hi.min(i as f32 + 1.0));
                if s1 <= s0 {
                    continue;
                }
                let t = (0.5 * (s0 + s1) - a[c] * n) / d[c];
                let width = CONE_DIAMETER_PER_SIGMA * sigma * n * t;
                let level = (width * per_cell).max(1.0).log2();
                let p = a + (b - a) * t;
                let (u, v) = plane_axes(c);
                let depth = (s1 - s0) * self.axes[c].sample(level, i as usize, p[u], p[v]);
                let beyond = beyond_share(d[c].signum() * (a[c] * n + d[c] - 0.5 * (s0 + s1)), sigma * n);
                tau -= (1.0 - beyond + beyond * (-depth).exp()).max(1e-30).ln();
            }
        }
        tau
    }
}

/// Coverage of the level-0 cells of slices along `axis` (N slices of R × R texels, index
/// `(j · R + v) · R + u`): each triangle is clipped to every cell it crosses (slab by slab,
/// row by row, cell by cell) and adds the clipped area times |n_axis| over the cell's
/// cross-section. Three of them: every triangle's; and for light travelling along +axis and
/// along −axis, the open triangles' and the closed ones (`closed`, [`closed_triangles`]) that
/// such light enters (n_axis < 0 and > 0, the normal by the winding, as the rasterizer's front
/// faces).
fn coverage(
    triangles: &[[Vec3; 3]],
    closed: &[bool],
    volume: &SceneVolume,
    axis: usize,
    n: usize,
    r: usize,
) -> [Vec<f32>; 3] {
    let (u, v) = plane_axes(axis);
    let counts = {
        let mut c = [r; 3];
        c[axis] = n;
        c
    };
    let step = Vec3::from_array(std::array::from_fn(|i| volume.size[i] / counts[i] as f32));
    let cell_area = step[u] * step[v];
    let mut out = [vec![0.0f32; n * r * r], vec![0.0f32; n * r * r], vec![0.0f32; n * r * r]];
    let index_range = |poly: &[Vec3], i: usize| {
        let (lo, hi) = poly.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| (lo.min(p[i]), hi.max(p[i])));
        let cell =
            |x: f32| ((x - volume.min[i]) / step[i]).floor().clamp(0.0, counts[i] as f32 - 1.0) as usize;
        cell(lo)..=cell(hi)
    };
    for (t, tri) in triangles.iter().enumerate() {
        let cross = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        let len = cross.length();
        if !len.is_finite() || len <= 0.0 {
            continue;
        }
        let cosine = (cross[axis] / len).abs();
        if cosine <= 0.0 {
            continue;
        }
        // Which of the three it counts in: all; light along +axis; along −axis.
        let counts_in = [true, !closed[t] || cross[axis] < 0.0, !closed[t] || cross[axis] > 0.0];
        let slab = |poly: &[Vec3], i: usize, k: usize| {
            // The cells at the grid's ends reach to infinity: geometry just outside the padded
            // box (it cannot be, but rounding) still counts.
            let lo = if k == 0 { f32::MIN } else { volume.min[i] + k as f32 * step[i] };
            let hi = if k + 1 == counts[i] { f32::MAX } else { volume.min[i] + (k + 1) as f32 * step[i] };
            clip(&clip(poly, i, lo, true), i, hi, false)
        };
        let tri = tri.to_vec();
        for j in index_range(&tri, axis) {
            let pj = slab(&tri, axis, j);
            if pj.len() < 3 {
                continue;
            }
            for iv in index_range(&pj, v) {
                let pv = slab(&pj, v, iv);
                if pv.len() < 3 {
                    continue;
                }
                for iu in index_range(&pv, u) {
                    let p = slab(&pv, u, iu);
                    if p.len() >= 3 {
                        let c = area(&p) * cosine / cell_area;
                        for (out, _) in out.iter_mut().zip(counts_in).filter(|(_, counts)| *counts) {
                            out[(j * r + iv) * r + iu] += c;
                        }
                    }
                }
            }
        }
    }
    out
}

/// The part of convex polygon `poly` with coordinate `i` ≥ `value` (`keep_above`) or ≤ it.
fn clip(poly: &[Vec3], i: usize, value: f32, keep_above: bool) -> Vec<Vec3> {
    let inside = |p: &Vec3| if keep_above { p[i] >= value } else { p[i] <= value };
    let mut out = Vec::with_capacity(poly.len() + 2);
    for (k, a) in poly.iter().enumerate() {
        let b = &poly[(k + 1) % poly.len()];
        if inside(a) {
            out.push(*a);
        }
        if inside(a) != inside(b) {
            let t = (value - a[i]) / (b[i] - a[i]);
            out.push(*a + (*b - *a) * t);
        }
    }
    out
}

/// Area of a planar convex polygon.
fn area(poly: &[Vec3]) -> f32 {
    let mut sum = Vec3::ZERO;
    for k in 1..poly.len() - 1 {
        sum += (poly[k] - poly[0]).cross(poly[k + 1] - poly[0]);
    }
    0.5 * sum.length()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(z: f32, lo: f32, hi: f32) -> [[Vec3; 3]; 2] {
        let (a, b, c, d) =
            (Vec3::new(lo, lo, z), Vec3::new(hi, lo, z), Vec3::new(hi, hi, z), Vec3::new(lo, hi, z));
        [[a, b, c], [a, c, d]]
    }

    /// The share beyond a plane of a uniform disk of radius √2·σ: all of it for a plane on the
    /// cell's side of the whole disk, half through its centre, none beyond it, and for a plane
    /// at x = R/2 the disk's area beyond that chord, 1 − (π/3 − √3/4)/π.
    #[test]
    fn a_slice_blocks_the_sources_beyond_it() {
        let sigma = 2.0;
        let radius = std::f32::consts::SQRT_2 * sigma;
        assert!((beyond_share(radius * 1.01, sigma) - 1.0).abs() < 1e-6);
        assert!((beyond_share(0.0, sigma) - 0.5).abs() < 1e-6);
        assert!(beyond_share(-radius * 1.01, sigma).abs() < 1e-6);
        let chord = 1.0 - (std::f32::consts::FRAC_PI_3 - 3f32.sqrt() / 4.0) / std::f32::consts::PI;
        assert!((beyond_share(0.5 * radius, sigma) - chord).abs() < 1e-5);
        let mut last = 0.0;
        for i in -20..=20 {
            let f = beyond_share(0.1 * i as f32 * radius, sigma);
            assert!(f >= last - 1e-6, "not monotone at {i}");
            last = f;
        }
        // A point source (σ → 0): every plane before it blocks it wholly.
        assert!((beyond_share(0.01, 0.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_wall_blocks_what_crosses_it_and_nothing_else() {
        let volume = SceneVolume { min: Vec3::ZERO, size: Vec3::ONE };
        let settings = BirsmSettings { slices: 16, slice_resolution: 32, ..Default::default() };
        // A wall across z = 0.52 covering x, y ∈ [0.25, 0.75].
        let o = Opacity::build(&quad(0.52, 0.25, 0.75), &volume, &settings);
        let z = &o.axes[2];
        let wall = (0.52f32 * 16.0) as i64;
        for level in [0usize, 2] {
            let through = z.transmittance(level, 0, 15, 0.5, 0.5);
            assert!(through < 2.0 * MIN_TRANSMITTANCE, "level {level}: {through}");
            assert!((z.transmittance(level, 0, wall as usize - 1, 0.5, 0.5) - 1.0).abs() < 1e-5);
            assert!((z.transmittance(level, wall as usize + 1, 15, 0.5, 0.5) - 1.0).abs() < 1e-5);
        }
        assert!((z.transmittance(0, 0, 15, 0.1, 0.1) - 1.0).abs() < 1e-5, "beside the wall");
        // Level 4 (2² texels): the wall covers a quarter of each; through the texel centre at
        // uv 0.25, three quarters get through.
        let coarse = z.transmittance(4, 0, 15, 0.25, 0.25);
        assert!((coarse - 0.75).abs() < 0.01, "coarse: {coarse}");
        // Light along x and y runs parallel to the wall: nothing blocked.
        for a in [0, 1] {
            assert!((o.axes[a].transmittance(0, 0, 15, 0.5, 0.5) - 1.0).abs() < 1e-5, "axis {a}");
        }
    }

    #[test]
    fn a_tilted_plane_blocks_along_the_axes_it_faces() {
        let volume = SceneVolume { min: Vec3::ZERO, size: Vec3::ONE };
        let settings = BirsmSettings { slices: 16, slice_resolution: 32, ..Default::default() };
        // A plane through the box centre, its normal 60° from z and 30° from x, parallel to y.
        let n = Vec3::new(3f32.sqrt() / 2.0, 0.0, 0.5);
        let t = n.cross(Vec3::Y);
        let c = Vec3::splat(0.5);
        let corner = |a: f32, b: f32| c + t * a + Vec3::Y * b;
        let tris = [
            [corner(-2.0, -2.0), corner(2.0, -2.0), corner(2.0, 2.0)],
            [corner(-2.0, -2.0), corner(2.0, 2.0), corner(-2.0, 2.0)],
        ];
        let o = Opacity::build(&tris, &volume, &settings);
        // Columns along z and along x cross it (through the centre); it blocks most of their
        // light (cells are treated as independent, so a slanted surface leaks a little).
        let z = o.axes[2].transmittance(0, 0, 15, 0.5, 0.5);
        let x = o.axes[0].transmittance(0, 0, 15, 0.4, 0.5);
        assert!(z < 0.4 && x < 0.4, "along z {z}, along x {x}");
        // Light along y runs in the plane: nothing blocked.
        assert!((o.axes[1].transmittance(0, 0, 15, 0.5, 0.5) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn transfers_are_attenuated_by_the_slices_between_less_the_margins() {
        let volume = SceneVolume { min: Vec3::ZERO, size: Vec3::ONE };
        let settings =
            BirsmSettings { slices: 16, slice_resolution: 32, transfers: 16, ..Default::default() };
        // A wall filling slice 5 of the z axis.
        let o = Opacity::build(&quad(5.5 / 16.0, -1.0, 2.0), &volume, &settings);
        let lods = crate::techniques::birsm::reference::transfer_lods(&volume, &settings, 2);
        // Into slice 10 (+z): the wall is 5 slices back, so transfers k ≥ 7 (d = 5 ≤ k − 2) are
        // blocked, k ≤ 6 are not.
        let t = o.axes[2].transmittances(&lods, 10, false, 0.5, 0.5);
        assert!(t[..6].iter().all(|t| (t - 1.0).abs() < 1e-5), "{t:?}");
        assert!(t[6..].iter().all(|t| *t < 2.0 * MIN_TRANSMITTANCE), "{t:?}");
        // Into slices 6 and 7: the wall is within the receiver's margin, never blocks.
        let t = o.axes[2].transmittances(&lods, 6, false, 0.5, 0.5);
        assert!(t.iter().all(|t| (t - 1.0).abs() < 1e-5), "{t:?}");
        let t = o.axes[2].transmittances(&lods, 7, false, 0.5, 0.5);
        assert!(t.iter().all(|t| (t - 1.0).abs() < 1e-5), "{t:?}");
        // Into slice 1 from above (−z): the wall at d = 4.
        let t = o.axes[2].transmittances(&lods, 1, true, 0.5, 0.5);
        assert!(t[..5].iter().all(|t| (t - 1.0).abs() < 1e-5) && t[5] < 0.01, "{t:?}");
    }

    /// The 12 triangles of an axis-aligned box, wound outwards (as `scene::shapes` makes them).
    fn cube(lo: Vec3, hi: Vec3) -> Vec<[Vec3; 3]> {
        let mut tris = Vec::new();
        for axis in 0..3 {
            let (u, v) = plane_axes(axis);
            for (side, normal_sign) in [(lo[axis], -1.0f32), (hi[axis], 1.0)] {
                let corner = |a: f32, b: f32| {
                    let mut p = Vec3::ZERO;
                    p[axis] = side;
                    p[u] = a;
                    p[v] = b;
                    p
                };
                let (a, b, c, d) =
                    (corner(lo[u], lo[v]), corner(hi[u], lo[v]), corner(hi[u], hi[v]), corner(lo[u], hi[v]));
                // plane_axes(axis) = (u, v) with u × v = +axis: counter-clockwise faces +axis.
                if normal_sign > 0.0 {
                    tris.extend([[a, b, c], [a, c, d]]);
                } else {
                    tris.extend([[a, c, b], [a, d, c]]);
                }
            }
        }
        tris
    }

    #[test]
    fn closed_surfaces_are_told_from_open_ones() {
        let mut tris = cube(Vec3::splat(0.3), Vec3::splat(0.6));
        for t in &tris {
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            assert!(n.dot(t[0] - Vec3::splat(0.45)) > 0.0, "not wound outwards: {t:?}");
        }
        tris.extend(quad(0.9, 0.1, 0.4));
        let closed = closed_triangles(&tris);
        assert!(closed[..12].iter().all(|c| *c), "the cube: {closed:?}");
        assert!(!closed[12] && !closed[13], "the quad: {closed:?}");
        // One face missing (a box open at the bottom) or one turned over: open.
        assert!(closed_triangles(&tris[2..12]).iter().all(|c| !c));
        let mut flipped = tris[..12].to_vec();
        flipped[0].swap(1, 2);
        flipped[1].swap(1, 2);
        assert!(closed_triangles(&flipped).iter().all(|c| !c));
        // Two boxes that share an edge (a wall on a floor): both closed.
        let mut touching = tris[..12].to_vec();
        touching.extend(cube(Vec3::new(0.6, 0.3, 0.3), Vec3::new(0.9, 0.6, 0.6)));
        assert!(closed_triangles(&touching).iter().all(|c| *c));
        // A degenerate triangle is open and leaves its neighbours' closedness alone.
        let mut with_sliver = tris[..12].to_vec();
        with_sliver.push([Vec3::splat(0.3), Vec3::splat(0.3), Vec3::splat(0.6)]);
        assert_eq!(closed_triangles(&with_sliver), [vec![true; 12], vec![false]].concat());
    }

    /// A solid block whose outline covers half of a coarse texel passes half of the light
    /// along every family there (once: not the quarter two faces would pass), and a closed
    /// block still blocks each family fully where it covers the column; an open wall blocks
    /// both families.
    #[test]
    fn a_closed_block_blocks_once_and_an_open_wall_both_ways() {
        let volume = SceneVolume { min: Vec3::ZERO, size: Vec3::ONE };
        let settings = BirsmSettings { slices: 16, slice_resolution: 32, ..Default::default() };
        // x ∈ [0.5, 1], y ∈ [0, 1], z ∈ [0.3, 0.7]: at level 5 (1 texel), half of it.
        let block = cube(Vec3::new(0.5, -0.1, 0.3), Vec3::new(1.1, 1.1, 0.7));
        let o = Opacity::build(&block, &volume, &settings);
        for f in [4, 5] {
            let z = &o.families[f];
            let half = z.transmittance(5, 0, 15, 0.5, 0.5);
            assert!((half - 0.5).abs() < 0.02, "family {f}: {half}");
            assert!(z.transmittance(0, 0, 15, 0.75, 0.5) < 2.0 * MIN_TRANSMITTANCE, "family {f}");
            assert!((z.transmittance(0, 0, 15, 0.25, 0.5) - 1.0).abs() < 1e-5, "family {f}");
        }
        // Along +z it enters at z = 0.3, along −z at 0.7.
        let (enter, exit) = ((0.3f32 * 16.0) as usize, (0.7f32 * 16.0) as usize);
        assert!((o.families[4].transmittance(0, enter + 1, 15, 0.75, 0.5) - 1.0).abs() < 1e-5);
        assert!(o.families[4].transmittance(0, enter, enter, 0.75, 0.5) < 2.0 * MIN_TRANSMITTANCE);
        assert!(o.families[5].transmittance(0, exit, exit, 0.75, 0.5) < 2.0 * MIN_TRANSMITTANCE);
        assert!((o.families[5].transmittance(0, 0, exit - 1, 0.75, 0.5) - 1.0).abs() < 1e-5);
        // Every surface, both sides (the lateral attenuation's): the quarter.
        let both = o.axes[2].transmittance(5, 0, 15, 0.5, 0.5);
        assert!((both - 0.25).abs() < 0.02, "both sides: {both}");
        // An open wall blocks both families.
        let wall = Opacity::build(&quad(0.52, -1.0, 2.0), &volume, &settings);
        for f in [4, 5] {
            assert!(wall.families[f].transmittance(0, 0, 15, 0.5, 0.5) < 2.0 * MIN_TRANSMITTANCE);
        }
    }
}
