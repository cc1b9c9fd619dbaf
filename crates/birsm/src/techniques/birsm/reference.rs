//! The BIRSM pipeline in plain Rust: injection, mips, propagation and gather as the shaders do
//! them (same fixed-point injection, same bilinear filtering in the propagation, f16 storage
//! between stages; the GPU gather uses the sampler's trilinear filtering — eight fetches for
//! the tricubic B-spline — whose weights have the hardware's sub-texel precision, where this
//! one is exact). It is the shaders' golden model —
//! the GPU tests compare against it texel for texel — and, being plain code, the place to check
//! the method's physics.
//! Meant for small sizes: it is single-threaded.

use super::opacity::{Opacity, LATERAL_BLOCK};
use super::{
    directional_weight, family, merge_cells, moment_aspect, moment_position, moment_unit, plane_axes,
    transfer_groups, transfer_lod, BirsmSettings, Injection, Receiver, SceneVolume, TransferGroup,
    VolumeFilter, KERNEL_WEIGHTS, LEVEL_SPREAD, MOMENT_SCALE_DIVISOR,
};
use glam::Vec3;
use half::f16;

/// One RSM texel as injection reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vpl {
    /// World position.
    pub position: Vec3,
    /// Unit world normal.
    pub normal: Vec3,
    /// Reflected flux, in the RSM's stored (scaled) units.
    pub flux: Vec3,
}

/// Round to half precision, as a store to an `rgba16float` texture does (up to one ulp: some
/// drivers round toward zero).
pub fn to_f16(v: f32) -> f32 {
    f16::from_f32(v).to_f32()
}

/// The fixed-point scale of injection: the largest that cannot overflow a u32 when all
/// `vpl_count` texels (stored flux ≤ 1 each) land in one slice texel.
pub fn fixed_point_scale(vpl_count: u32) -> f32 {
    ((u32::MAX as f64) / (vpl_count as f64 + 1.0)).floor() as f32
}

/// The slice images of one family: `levels[m]` holds N layers of (R >> (L + m))² texels of C
/// channels, slice level L + m, from the first level L that injection writes
/// ([`super::injection_level`]). Flux stacks (C = 3) hold RGB flux per level-0 texel (scaled
/// units); moment stacks (C = 4) the moment-space first moments Σ L·q (x, y, z) and the in-plane
/// second moment Σ L·(q_u² + q_v²) of the same light, L = r + g + b, per level-0 texel alike.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceStack<const C: usize = 3> {
    /// Slices N.
    pub layers: usize,
    /// The first level L.
    pub first_level: usize,
    /// Level L's resolution, R >> L.
    pub resolution: usize,
    /// Levels L, L + 1, …, finest first.
    pub levels: Vec<Vec<[f32; C]>>,
}

impl<const C: usize> SliceStack<C> {
    fn new(layers: usize, first_level: usize, resolution: usize, mip_levels: usize) -> Self {
        let levels = (0..mip_levels).map(|l| vec![[0.0; C]; layers * (resolution >> l).pow(2)]).collect();
        Self { layers, first_level, resolution, levels }
    }

    /// The last level, log2 R.
    pub fn last_level(&self) -> usize {
        self.first_level + self.levels.len() - 1
    }

    /// Texel (x, y) of `layer` at slice level `level` (≥ L).
    pub fn get(&self, level: usize, layer: usize, x: usize, y: usize) -> [f32; C] {
        let m = level - self.first_level;
        let s = self.resolution >> m;
        self.levels[m][(layer * s + y) * s + x]
    }

    /// Bilinear read at uv ∈ \[0,1\]² of slice level `level` (≥ L), texel centres at (i + ½)/S,
    /// clamped to the edge texels (as the propagation's sampler reads; what spreads past the
    /// plane is taken off by [`kernel_spread`]'s factors).
    pub fn bilinear(&self, level: usize, layer: usize, u: f32, v: f32) -> [f32; C] {
        let s = self.resolution >> (level - self.first_level);
        let c = |t: f32| (t * s as f32 - 0.5).clamp(0.0, s as f32 - 1.0);
        bilinear_grid(s, c(u), c(v), |x, y| self.get(level, layer, x, y))
    }
}

/// Bilinear interpolation at grid coordinates (x, y) — sample (i, j) at (i, j) — of an s × s
/// grid of samples `at(i, j)`, zero outside.
pub fn bilinear_grid<const C: usize>(
    s: usize,
    x: f32,
    y: f32,
    at: impl Fn(usize, usize) -> [f32; C],
) -> [f32; C] {
    let s = s as i32;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let at = |xi: i32, yi: i32| {
        if (0..s).contains(&xi) && (0..s).contains(&yi) {
            at(xi as usize, yi as usize)
        } else {
            [0.0; C]
        }
    };
    let (x0, y0) = (x0 as i32, y0 as i32);
    let (a, b, c, d) = (at(x0, y0), at(x0 + 1, y0), at(x0, y0 + 1), at(x0 + 1, y0 + 1));
    std::array::from_fn(|i| {
        let top = a[i] + (b[i] - a[i]) * fx;
        let bottom = c[i] + (d[i] - c[i]) * fx;
        top + (bottom - top) * fy
    })
}

/// What injection produces: the flux slices of the six families and, with
/// [`BirsmSettings::directional`], their moments.
#[derive(Debug, Clone, PartialEq)]
pub struct Slices {
    /// Flux, families 2a + s.
    pub flux: [SliceStack; 6],
    /// Moments, families 2a + s.
    pub moments: Option<[SliceStack<4>; 6]>,
}

/// The injection mode's weight of normal `n` for `axis`: n_a² (weighted) or 1 for the
/// dominant axis, ties to the first (as inject.wgsl).
fn axis_weight(settings: &BirsmSettings, n: Vec3, axis: usize) -> f32 {
    match settings.injection {
        Injection::Weighted => n[axis] * n[axis],
        Injection::Dominant => {
            let dominant = if n.z.abs() > n.x.abs().max(n.y.abs()) {
                2
            } else if n.y.abs() > n.x.abs() {
                1
            } else {
                0
            };
            (axis == dominant) as u32 as f32
        }
    }
}

/// The cosines between a texel's normal and its block's mean normal over which the merge weight
/// falls from 1 to 0 (reduce.wgsl `FULL_COSINE`, `NO_COSINE`).
pub const MERGE_COSINES: [f32; 2] = [0.99, 0.95];

/// Step 2a, one level of [`BirsmSettings::rsm_block`]'s reduction, as reduce.wgsl: an RSM of
/// `side`² texels (row-major), or the merged VPLs of the level below, reduced to one VPL per 2 × 2 block — flux α·Σ Φ_i at the luminance-weighted mean
/// position and normal — and each texel's weight 1 − α for the rest of its flux. α is
/// min(1, max(0, 2 − 2e)) for the block's extent e in cells of [`merge_cells`] (four texels of
/// the finest slice level the propagation tells apart) times the normals' agreement between [`MERGE_COSINES`].
pub fn reduce_rsm(
    rsm: &[Vpl],
    side: usize,
    volume: &SceneVolume,
    settings: &BirsmSettings,
) -> (Vec<Vpl>, Vec<f32>) {
    assert_eq!(rsm.len(), side * side, "the RSM is side² texels");
    let half = side.div_ceil(2);
    let cells = merge_cells(volume, settings) as f32;
    let inv = volume.size.recip();
    let mut merged = Vec::with_capacity(half * half);
    let mut rest = vec![1.0f32; side * side];
    for by in 0..half {
        for bx in 0..half {
            let texels: Vec<usize> = (0..4)
                .map(|i| (2 * bx + i % 2, 2 * by + i / 2))
                .filter(|&(x, y)| x < side && y < side)
                .map(|(x, y)| y * side + x)
                .filter(|&t| rsm[t].flux.max_element() > 0.0)
                .collect();
            let (mut flux, mut lum, mut position, mut normal) = (Vec3::ZERO, 0.0f32, Vec3::ZERO, Vec3::ZERO);
            let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
            for &t in &texels {
                let v = &rsm[t];
                let l = v.flux.x + v.flux.y + v.flux.z;
                flux += v.flux;
                lum += l;
                position += l * v.position;
                normal += l * v.normal;
                lo = lo.min(v.position);
                hi = hi.max(v.position);
            }
            let (mut alpha, mut mean, mut n_mean) = (0.0, Vec3::ZERO, Vec3::Z);
            if lum > 0.0 && normal.length_squared() > 0.0 {
                mean = position / lum;
                n_mean = normal.normalize();
                let cosine = texels.iter().map(|&t| rsm[t].normal.dot(n_mean)).fold(1.0f32, f32::min);
                let e = ((hi - lo) * inv * cells).max_element();
                let [full, none] = MERGE_COSINES;
                alpha = (2.0 - 2.0 * e).clamp(0.0, 1.0) * ((cosine - none) / (full - none)).clamp(0.0, 1.0);
            }
            for &t in &texels {
                rest[t] = 1.0 - alpha;
            }
            merged.push(Vpl {
                position: mean,
                normal: n_mean.to_array().map(to_f16).into(),
                flux: (flux * alpha).to_array().map(to_f16).into(),
            });
        }
    }
    (merged, rest)
}

/// Step 2 as the GPU does it for an RSM of `side`² texels (row-major): the VPLs of
/// [`merge_rsm`] scattered by [`inject`].
pub fn inject_rsm(rsm: &[Vpl], side: usize, volume: &SceneVolume, settings: &BirsmSettings) -> Slices {
    inject(&merge_rsm(rsm, side, volume, settings), volume, settings, (side * side) as u32)
}

/// The VPLs the GPU scatters for an RSM of `side`² texels (row-major) with
/// [`BirsmSettings::rsm_block`] = B: [`reduce_rsm`] applied log2 B times, each time to the
/// merged VPLs of the time before; the last level's merged VPLs, and at every level below the
/// VPLs of the blocks not wholly merged, each with the share 1 − α its block did not take. With
/// B = 1, the texels themselves.
pub fn merge_rsm(rsm: &[Vpl], side: usize, volume: &SceneVolume, settings: &BirsmSettings) -> Vec<Vpl> {
    let mut out = Vec::new();
    let (mut level, mut side) = (rsm.to_vec(), side);
    for _ in 0..settings.rsm_block.trailing_zeros() {
        let (merged, rest) = reduce_rsm(&level, side, volume, settings);
        let unmerged = level.iter().zip(&rest).filter(|(_, r)| **r > 0.0);
        out.extend(unmerged.map(|(v, r)| Vpl { flux: v.flux * *r, ..*v }));
        (level, side) = (merged, side.div_ceil(2));
    }
    out.extend(level);
    out
}

/// Step 2: scatter the VPLs into the six families' slice images at their first level
/// [`super::injection_level`] (and allocate the coarser levels, filled by [`build_mips`]), for
/// an RSM of `rsm_texels` texels (the fixed-point scale): [`inject_at`] that level.
pub fn inject(vpls: &[Vpl], volume: &SceneVolume, settings: &BirsmSettings, rsm_texels: u32) -> Slices {
    inject_at(vpls, volume, settings, rsm_texels, super::injection_level(volume, settings))
}

/// Step 2 into slice images that start at level `first_level`. Each VPL's share of each axis
/// ([`axis_weight`]) is splatted linearly over the two nearest slices and bilinearly over the
/// four nearest level-0 texels (centres at (i + ½)/N and (i + ½)/R); those shares are summed
/// into the level-`first_level` texels they lie in, each holding the mean of its level-0
/// texels (so `first_level` 0, then [`build_mips`], gives the same levels). With
/// [`BirsmSettings::directional`], the share's luminance L = r + g + b also adds L·o and
/// L·(o_u² + o_v²), o its moment-space offset from the centre of the texel it is summed into in
/// units of [`moment_unit`] (fixed point, two's complement for the signed ones), which the
/// resolve turns into absolute moments.
pub fn inject_at(
    vpls: &[Vpl],
    volume: &SceneVolume,
    settings: &BirsmSettings,
    rsm_texels: u32,
    first_level: u32,
) -> Slices {
    let (n, full) = (settings.slices as usize, settings.slice_resolution as usize);
    let (shift, r) = (first_level as usize, full >> first_level);
    let scale = fixed_point_scale(rsm_texels);
    let moment_scale = scale / MOMENT_SCALE_DIVISOR;
    let aspect = moment_aspect(volume);
    let unit = moment_unit(settings);
    let area = 0.25f32.powi(first_level as i32);
    let mut acc = vec![vec![[0u32; 7]; n * r * r]; 6];
    // The two cells nearest to normalized coordinate c of `count` and their linear weights,
    // clamped to the grid (as inject.wgsl `split`).
    let split = |c: f32, count: usize| {
        let x = c * count as f32 - 0.5;
        let x0 = x.floor();
        let clamp = |i: f32| (i as i64).clamp(0, count as i64 - 1) as usize;
        [(clamp(x0), 1.0 - (x - x0)), (clamp(x0 + 1.0), x - x0)]
    };
    // The level-0 split mapped to the first level's texels, merged where both lie in one (as
    // inject.wgsl `split_plane`).
    let split_plane = |c: f32| {
        let [(i0, w0), (i1, w1)] = split(c, full);
        let (i0, i1) = (i0 >> shift, i1 >> shift);
        if i0 == i1 {
            [(i0, w0 + w1), (i1, 0.0)]
        } else {
            [(i0, w0), (i1, w1)]
        }
    };
    for vpl in vpls.iter().filter(|v| v.flux.max_element() > 0.0) {
        let p = volume.normalize(vpl.position);
        for axis in 0..3 {
            let w = axis_weight(settings, vpl.normal, axis);
            if w <= 0.0 {
                continue;
            }
            let share = vpl.flux * w;
            let (u, v) = plane_axes(axis);
            // Linear splat along the slice axis and bilinear in the plane: a VPL's flux moves
            // continuously between texels as the VPL moves, so the light volume does too.
            let f = family(axis, vpl.normal[axis] < 0.0);
            for (j, wj) in split(p[axis], n) {
                for (iv, wv) in split_plane(p[v]) {
                    for (iu, wu) in split_plane(p[u]) {
                        let w = wj * wv * wu;
                        if w <= 0.0 {
                            continue;
                        }
                        let texel = &mut acc[f][(j * r + iv) * r + iu];
                        for (t, flux) in texel.iter_mut().zip(share.to_array()) {
                            *t = t.wrapping_add((flux * w * scale + 0.5) as u32);
                        }
                        if settings.directional {
                            let lum = (share.x + share.y + share.z) * w;
                            let mut centre = Vec3::ZERO;
                            centre[axis] = (j as f32 + 0.5) / n as f32;
                            centre[u] = (iu as f32 + 0.5) / r as f32;
                            centre[v] = (iv as f32 + 0.5) / r as f32;
                            let o = (p - centre) * aspect / unit;
                            for c in 0..3 {
                                let m = ((lum * o[c] * moment_scale + 0.5).floor() as i32) as u32;
                                texel[3 + c] = texel[3 + c].wrapping_add(m);
                            }
                            let m2 = lum * (o[u] * o[u] + o[v] * o[v]) * moment_scale + 0.5;
                            texel[6] = texel[6].wrapping_add(m2 as u32);
                        }
                    }
                }
            }
        }
    }
    let levels = (settings.mip_levels() - first_level) as usize;
    let flux = std::array::from_fn(|f| {
        let mut stack = SliceStack::new(n, shift, r, levels);
        for (out, a) in stack.levels[0].iter_mut().zip(&acc[f]) {
            *out = std::array::from_fn(|c| to_f16(a[c] as f32 / scale * area));
        }
        stack
    });
    let moments = settings.directional.then(|| {
        std::array::from_fn(|f| {
            let (axis, (u, v)) = (f / 2, plane_axes(f / 2));
            let mut stack = SliceStack::<4>::new(n, shift, r, levels);
            for (i, (out, a)) in stack.levels[0].iter_mut().zip(&acc[f]).enumerate() {
                let (iu, iv, j) = (i % r, (i / r) % r, i / (r * r));
                let mut centre = Vec3::ZERO;
                centre[axis] = (j as f32 + 0.5) / n as f32;
                centre[u] = (iu as f32 + 0.5) / r as f32;
                centre[v] = (iv as f32 + 0.5) / r as f32;
                let c = moment_position(volume, centre);
                let lum = (a[0] as f32 + a[1] as f32 + a[2] as f32) / scale;
                let m1 = Vec3::new(a[3] as i32 as f32, a[4] as i32 as f32, a[5] as i32 as f32) / moment_scale;
                let m2 = a[6] as f32 / moment_scale;
                let first = c * lum + m1 * unit;
                let second = lum * (c[u] * c[u] + c[v] * c[v])
                    + 2.0 * unit * (c[u] * m1[u] + c[v] * m1[v])
                    + unit * unit * m2;
                *out = [first.x, first.y, first.z, second].map(|m| to_f16(m * area));
            }
            stack
        })
    });
    Slices { flux, moments }
}

/// Step 3: the mip chains (stored in f16), of the flux and the moments alike (both are sums):
/// the first level's texels times the share their spread keeps in the plane, then each level
/// the linear split of the level above ([`super::MIP_TAPS`], clamped at the edges), each child
/// weighted by [`super::mip_child_weight`].
pub fn build_mips(slices: &mut Slices) {
    let first = slices.flux[0].first_level;
    build_mips_from(slices, first);
}

/// [`build_mips`] of slice images that start at a level finer than the injection level
/// `injection`: 2 × 2 box averages down to it (what injecting there sums, [`inject_at`]), then
/// as [`build_mips`].
pub fn build_mips_from(slices: &mut Slices, injection: usize) {
    // The injection level's texels times the share their spread keeps (resolve.wgsl does it as
    // it writes them); the mips carry it on.
    fn keep<const C: usize>(stack: &mut SliceStack<C>, injection: usize) {
        let m = injection - stack.first_level;
        let r = stack.resolution >> m;
        let keeps: Vec<f32> = (0..r)
            .map(|i| super::plane_share((i as f32 + 0.5) / r as f32, LEVEL_SPREAD / r as f32))
            .collect();
        for (i, t) in stack.levels[m].iter_mut().enumerate() {
            let k = keeps[i % r] * keeps[(i / r) % r];
            *t = t.map(|c| to_f16(c * k));
        }
    }
    fn chain<const C: usize>(stack: &mut SliceStack<C>, injection: usize) {
        if stack.first_level == injection {
            keep(stack, injection);
        }
        for l in 1..stack.levels.len() {
            let s = stack.resolution >> l;
            let level = stack.first_level + l;
            let mut next = vec![[0.0; C]; stack.layers * s * s];
            if level <= injection {
                for (i, out) in next.iter_mut().enumerate() {
                    let (x, y, layer) = (i % s, (i / s) % s, i / (s * s));
                    let c = [(0, 0), (1, 0), (0, 1), (1, 1)]
                        .map(|(dx, dy)| stack.get(level - 1, layer, 2 * x + dx, 2 * y + dy));
                    *out = std::array::from_fn(|k| to_f16(0.25 * (c[0][k] + c[1][k] + c[2][k] + c[3][k])));
                }
                stack.levels[l] = next;
                if level == injection {
                    keep(stack, injection);
                }
                continue;
            }
            // The level above: 2s texels of width w per side; child c's weight per axis.
            let w = 1.0 / (2 * s) as f32;
            let weight: Vec<f32> =
                (0..2 * s).map(|c| super::mip_child_weight((c as f32 + 0.5) * w, w)).collect();
            let tap = |c: usize, i: usize| (2 * c + i).saturating_sub(1).min(2 * s - 1);
            for (i, out) in next.iter_mut().enumerate() {
                let (x, y, layer) = (i % s, (i / s) % s, i / (s * s));
                let mut sum = [0.0f32; C];
                for (j, wj) in super::MIP_TAPS.iter().enumerate() {
                    for (i, wi) in super::MIP_TAPS.iter().enumerate() {
                        let (tx, ty) = (tap(x, i), tap(y, j));
                        let k = wi * wj * weight[tx] * weight[ty];
                        let t = stack.get(level - 1, layer, tx, ty);
                        sum.iter_mut().zip(t).for_each(|(a, b)| *a += k * b);
                    }
                }
                *out = sum.map(to_f16);
            }
            stack.levels[l] = next;
        }
    }
    slices.flux.iter_mut().for_each(|s| chain(s, injection));
    if let Some(m) = &mut slices.moments {
        m.iter_mut().for_each(|s| chain(s, injection));
    }
}

/// The light volume of one family: V × V × N texels. `texels` holds RGB flux and, in alpha,
/// the flux-weighted in-plane variance of its sources times their luminance, L·σ² (0 without
/// [`BirsmSettings::directional`]); `moments` (empty without it) the first moments Σ L·q
/// (x, y, z) and, in alpha, L of the same transfers.
#[derive(Debug, Clone, PartialEq)]
pub struct FamilyVolume {
    /// In-plane resolution V.
    pub resolution: usize,
    /// Slices N.
    pub slices: usize,
    /// Texels, index `(j · V + y) · V + x`.
    pub texels: Vec<[f32; 4]>,
    /// Moments, same indexing, or empty.
    pub moments: Vec<[f32; 4]>,
}

impl FamilyVolume {
    fn dims(&self) -> [i32; 3] {
        [self.resolution as i32, self.resolution as i32, self.slices as i32]
    }

    /// Texel (x, y, slice j).
    pub fn get(&self, x: usize, y: usize, j: usize) -> [f32; 4] {
        self.texels[(j * self.resolution + y) * self.resolution + x]
    }

    /// Trilinear read at (u, v, w) ∈ \[0,1\]³ with clamp-to-edge.
    pub fn trilinear(&self, u: f32, v: f32, w: f32) -> [f32; 4] {
        trilinear(&self.texels, self.dims(), [u, v, w])
    }

    /// Trilinear read of the moments (the ambient cube reads them at texel centres).
    pub fn moments_trilinear(&self, u: f32, v: f32, w: f32) -> [f32; 4] {
        trilinear(&self.moments, self.dims(), [u, v, w])
    }

    /// Tricubic B-spline read at (u, v, w) ∈ \[0,1\]³ with clamp-to-edge: per axis the texels
    /// i−1..i+2 around the position, weighted (1−f)³/6, (4−6f²+3f³)/6, (1+3f+3f²−3f³)/6, f³/6.
    /// The GPU folds these into eight trilinear fetches; this is the exact sum.
    pub fn tricubic(&self, u: f32, v: f32, w: f32) -> [f32; 4] {
        tricubic(&self.texels, self.dims(), [u, v, w])
    }

    /// The B-spline across axis `along` (0, 1, 2 for u, v, w) and linear along it, at (u, v, w)
    /// with clamp-to-edge: the ambient cube's dominant-axis read (shaders/cubic.wgsl
    /// `sample_cubic_across`, four trilinear fetches; this is the exact sum).
    pub fn cubic_across(&self, along: usize, u: f32, v: f32, w: f32) -> [f32; 4] {
        cubic_across(&self.texels, self.dims(), [u, v, w], along)
    }

    /// A read with `filter`.
    pub fn read(&self, filter: VolumeFilter, u: f32, v: f32, w: f32) -> [f32; 4] {
        match filter {
            VolumeFilter::Trilinear => self.trilinear(u, v, w),
            VolumeFilter::Cubic => self.tricubic(u, v, w),
        }
    }
}

/// Tricubic B-spline read of `texels` (dims V × V × N, index `(j · V + y) · V + x`) with
/// clamp-to-edge.
fn tricubic(texels: &[[f32; 4]], dims: [i32; 3], c: [f32; 3]) -> [f32; 4] {
    let pos: [f32; 3] = std::array::from_fn(|i| c[i] * dims[i] as f32 - 0.5);
    let mut out = [0.0; 4];
    for (idx, weight) in bspline_taps(pos, dims) {
        let t = texels[(idx[2] * dims[1] as usize + idx[1]) * dims[0] as usize + idx[0]];
        for i in 0..4 {
            out[i] += weight * t[i];
        }
    }
    out
}

/// B-spline across axis `along`, linear along it: per axis other than `along` the texels
/// i−1..i+2 with [`bspline_weights`], along it i and i+1 with 1 − f and f; clamp-to-edge.
fn cubic_across(texels: &[[f32; 4]], dims: [i32; 3], c: [f32; 3], along: usize) -> [f32; 4] {
    let pos: [f32; 3] = std::array::from_fn(|i| c[i] * dims[i] as f32 - 0.5);
    let base: [i32; 3] = pos.map(|p| p.floor() as i32);
    let taps: [Vec<(i32, f32)>; 3] = std::array::from_fn(|i| {
        let f = pos[i] - base[i] as f32;
        if i == along {
            vec![(base[i], 1.0 - f), (base[i] + 1, f)]
        } else {
            (0..4).map(|k| (base[i] - 1 + k, bspline_weights(f)[k as usize])).collect()
        }
    });
    let mut out = [0.0; 4];
    for &(x, wx) in &taps[0] {
        for &(y, wy) in &taps[1] {
            for &(z, wz) in &taps[2] {
                let idx = [x, y, z].map(|t| t.max(0) as usize);
                let idx: [usize; 3] = std::array::from_fn(|i| idx[i].min(dims[i] as usize - 1));
                let t = texels[(idx[2] * dims[1] as usize + idx[1]) * dims[0] as usize + idx[0]];
                for i in 0..4 {
                    out[i] += wx * wy * wz * t[i];
                }
            }
        }
    }
    out
}

/// Trilinear read of `texels` (dims V × V × N, index `(j · V + y) · V + x`) with clamp-to-edge.
fn trilinear(texels: &[[f32; 4]], dims: [i32; 3], c: [f32; 3]) -> [f32; 4] {
    let pos: [f32; 3] = std::array::from_fn(|i| c[i] * dims[i] as f32 - 0.5);
    let base: [i32; 3] = pos.map(|p| p.floor() as i32);
    let frac: [f32; 3] = std::array::from_fn(|i| pos[i] - base[i] as f32);
    let mut out = [0.0; 4];
    for corner in 0..8 {
        let off = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
        let idx: [usize; 3] = std::array::from_fn(|i| (base[i] + off[i]).clamp(0, dims[i] - 1) as usize);
        let weight: f32 = (0..3).map(|i| if off[i] == 1 { frac[i] } else { 1.0 - frac[i] }).product();
        let t = texels[(idx[2] * dims[1] as usize + idx[1]) * dims[0] as usize + idx[0]];
        for i in 0..4 {
            out[i] += weight * t[i];
        }
    }
    out
}

/// The 64 texels of a tricubic B-spline read at `pos` (texel units, centres at integers), each
/// clamped to `dims`, with their weights: the exact sum the GPU folds into eight fetches.
pub fn bspline_taps(pos: [f32; 3], dims: [i32; 3]) -> impl Iterator<Item = ([usize; 3], f32)> {
    let base: [i32; 3] = pos.map(|p| p.floor() as i32);
    let weights: [[f32; 4]; 3] = std::array::from_fn(|i| bspline_weights(pos[i] - base[i] as f32));
    (0..64).map(move |c| {
        let off = [c % 4, (c / 4) % 4, c / 16];
        let weight: f32 = (0..3).map(|i| weights[i][off[i] as usize]).product();
        let idx: [usize; 3] = std::array::from_fn(|i| (base[i] - 1 + off[i]).clamp(0, dims[i] - 1) as usize);
        (idx, weight)
    })
}

/// The uniform cubic B-spline's weights of texels i−1, i, i+1, i+2 at fraction `f` past i.
pub fn bspline_weights(f: f32) -> [f32; 4] {
    let (f2, f3) = (f * f, f * f * f);
    [
        (1.0 - f).powi(3) / 6.0,
        (4.0 - 6.0 * f2 + 3.0 * f3) / 6.0,
        (1.0 + 3.0 * f + 3.0 * f2 - 3.0 * f3) / 6.0,
        f3 / 6.0,
    ]
}

/// The transfer lods of every k = 1..T for slices along `axis`.
pub fn transfer_lods(volume: &SceneVolume, settings: &BirsmSettings, axis: usize) -> Vec<f32> {
    (1..=settings.transfers).map(|k| transfer_lod(volume, settings, axis, k)).collect()
}

/// The light arriving at slice `j` of a family, at in-plane position (u, v), from transfers
/// k ∈ `ks`: the sum of source slice j ∓ k spread by the kernel (thesis eqs. 3.1–3.2 with the
/// kernel of [`super::KERNEL_WIDTH_PER_DISTANCE`]): levels ⌊lod⌋ … ⌊lod⌋ + 3 bilinearly
/// upsampled, component i blending levels ⌊lod⌋ + i and ⌊lod⌋ + i + 1 by the fraction of `lod`,
/// times its weight, and times (plane / width)² where its width exceeds the coarsest level;
/// transfer k times `transmittance(k)`. The same for flux and moments (C channels).
#[allow(clippy::too_many_arguments)]
pub fn transfer<const C: usize>(
    stack: &SliceStack<C>,
    lods: &[f32],
    ks: std::ops::RangeInclusive<u32>,
    j: usize,
    negative: bool,
    u: f32,
    v: f32,
    transmittance: &dyn Fn(usize) -> f32,
) -> [f32; C] {
    let n = stack.layers as i64;
    let mut sum = [0.0f32; C];
    for k in ks {
        let lod = lods[k as usize - 1];
        let k = k as i64;
        let source = if negative { j as i64 + k } else { j as i64 - k };
        if !(0..n).contains(&source) {
            break;
        }
        let t = transmittance(k as usize);
        // Levels below the first are read as it: exact at the volume's texel centres, where
        // the groups that read them sit (`super::injection_level`).
        let spread = kernel_spread(stack, lod, source as usize, u, v, stack.first_level);
        for c in 0..C {
            sum[c] += t * spread[c];
        }
    }
    sum
}

/// Slice `source` spread by the kernel at transfer lod `lod`, read at (u, v): levels ⌊lod⌋ …
/// ⌊lod⌋ + 3 (none finer than `finest`) bilinearly, component i blending levels ⌊lod⌋ + i and
/// ⌊lod⌋ + i + 1 by the fraction f of `lod`, times its weight; each read times its
/// [`super::level_read_factor`] (the plane's edges), and both of a component's times the share of
/// its own width, level ⌊lod⌋ + i + f, over the blend of the two levels' shares (blending two
/// levels blends what they lose at the edges, not what the width between them loses).
pub fn kernel_spread<const C: usize>(
    stack: &SliceStack<C>,
    lod: f32,
    source: usize,
    u: f32,
    v: f32,
    finest: usize,
) -> [f32; C] {
    let max_level = stack.last_level();
    let base = lod.floor().max(0.0);
    let frac = lod - lod.floor();
    let reads: [[f32; C]; 4] =
        std::array::from_fn(|i| stack.bilinear((base as usize + i).clamp(finest, max_level), source, u, v));
    let resolution = (stack.resolution << stack.first_level) as f32;
    let factor = |level: f32| {
        let f = |x: f32| super::level_read_factor(level, resolution, finest as f32, max_level as f32, x);
        f(u) * f(v)
    };
    let share = |level: f32| super::level_share(level, resolution, u, v);
    let mut sum = [0.0f32; C];
    for (i, a) in KERNEL_WEIGHTS.iter().enumerate() {
        let l = base + i as f32;
        let blend = share(l + frac) / ((1.0 - frac) * share(l) + frac * share(l + 1.0));
        let (lo, hi) = (a * (1.0 - frac) * factor(l) * blend, a * frac * factor(l + 1.0) * blend);
        for c in 0..C {
            sum[c] += lo * reads[i][c] + hi * reads[i + 1][c];
        }
    }
    sum
}

/// Transfer group `g` summed at its samples ([`TransferGroup::sample`]) for receiving slice `j`:
/// the propagation's first stage. With `depth_term` (occlusion: the optical depth transfer k adds,
/// [`super::opacity::OpacityAxis::depth_term`]), transfer k is attenuated by the running sum
/// over the group's own transfers up to k at the texel's centre, and the second value is that
/// sum over the whole group, Δ_g; the transfers before the group attenuate it in [`collect`],
/// at the volume's texels. With `own` = (w, lod, finest) ([`BirsmSettings::own_slice`]) the group
/// of k = 1 also takes w times slice j's own light spread by the kernel at `lod` (half a slice's:
/// lod(1) − 1), reading no level finer than `finest` (the injection level).
pub fn group_plane<const C: usize>(
    stack: &SliceStack<C>,
    lods: &[f32],
    g: &TransferGroup,
    j: usize,
    negative: bool,
    depth_term: Option<&dyn Fn(usize, f32, f32) -> f32>,
    own: Option<(f32, f32, usize)>,
) -> Vec<([f32; C], f32)> {
    let s = g.side() as usize;
    (0..s * s)
        .map(|i| {
            let (u, v) = (g.sample(i % s), g.sample(i / s));
            let mut depth = 0.0f32;
            let mut t = vec![1.0f32; g.last as usize + 1];
            if let Some(term) = depth_term {
                for k in g.first..=g.last {
                    depth += term(k as usize, u, v);
                    t[k as usize] = (-depth).exp();
                }
            }
            let mut sum = transfer(stack, lods, g.first..=g.last, j, negative, u, v, &|k| t[k]);
            if let (1, Some((w, lod, finest))) = (g.first, own) {
                let here = kernel_spread(stack, lod, j, u, v, finest);
                for (s, h) in sum.iter_mut().zip(here) {
                    *s += w * h;
                }
            }
            (sum, depth)
        })
        .collect()
}

/// Group `g`'s plane ([`group_plane`]) read bilinearly at uv between its samples (nodes, or
/// the volume's texel centres, zero outside): its sum and its optical depth Δ.
fn plane_read<const C: usize>(
    g: &TransferGroup,
    plane: &[([f32; C], f32)],
    u: f32,
    v: f32,
) -> ([f32; C], f32) {
    let s = g.side() as usize;
    // Sample coordinates: nodes at i / n, texel centres at (i + ½) / n (zero outside, as the
    // slices are read); nodes cover the plane.
    let offset = if g.nodes { 0.0 } else { 0.5 };
    let n = g.resolution as f32;
    let (x, y) = (u * n - offset, v * n - offset);
    (
        bilinear_grid(s, x, y, |i, j| plane[j * s + i].0),
        bilinear_grid(s, x, y, |i, j| [plane[j * s + i].1])[0],
    )
}

/// The chained walkers (techniques/birsm/propagate `walk_keys`): from group `chained` − 1 down
/// to 1, group g's plane read at group g − 1's samples, attenuated by exp(−Δ_{g−1}) there, is
/// added to group g − 1's, and its Δ to Δ_{g−1}. Group 0's plane then holds the first `chained`
/// groups, and [`collect`] skips groups 1 … `chained` − 1.
pub fn chain<const C: usize>(groups: &[TransferGroup], planes: &mut [Vec<([f32; C], f32)>], chained: usize) {
    for g in (1..chained).rev() {
        let (to, from) = planes.split_at_mut(g);
        let s = groups[g - 1].side() as usize;
        for (i, (sum, depth)) in to[g - 1].iter_mut().enumerate() {
            let (u, v) = (groups[g - 1].sample(i % s), groups[g - 1].sample(i / s));
            let (next, next_depth) = plane_read(&groups[g], &from[0], u, v);
            let t = (-*depth).exp();
            for (out, r) in sum.iter_mut().zip(next) {
                *out += t * r;
            }
            *depth += next_depth;
        }
    }
}

/// The propagation's second stage at uv: the sum over groups of their planes read bilinearly
/// between their samples ([`plane_read`]), each attenuated by exp(−Σ Δ) of the groups before
/// it; groups 1 … `chained` − 1 are in group 0's plane ([`chain`]) and not read.
pub fn collect<const C: usize>(
    groups: &[TransferGroup],
    planes: &[Vec<([f32; C], f32)>],
    chained: usize,
    u: f32,
    v: f32,
) -> [f32; C] {
    let mut sum = [0.0f32; C];
    let mut depth = 0.0f32;
    for (i, (g, plane)) in groups.iter().zip(planes).enumerate() {
        if i > 0 && i < chained {
            continue;
        }
        let (read, read_depth) = plane_read(g, plane, u, v);
        let t = (-depth).exp();
        for (out, r) in sum.iter_mut().zip(read) {
            *out += t * r;
        }
        depth += read_depth;
    }
    sum
}

/// The share of a slice's own light that it receives ([`BirsmSettings::own_slice`]): half of
/// what injection splats into a slice lies upstream of its centre.
pub const OWN_SLICE_WEIGHT: f32 = 0.5;

/// Step 4: the propagation transfer into each family's V × V × N volume (f16), attenuated by
/// `opacity` when given (with [`BirsmSettings::occlusion`]), with the moments when injected:
/// each [`TransferGroup`] summed at its own resolution ([`group_plane`]), the walked ones
/// chained into the first ([`chain`]), then upsampled and added ([`collect`]).
pub fn propagate(
    slices: &Slices,
    opacity: Option<&Opacity>,
    volume: &SceneVolume,
    settings: &BirsmSettings,
) -> [FamilyVolume; 6] {
    let n = settings.slices as usize;
    let res = settings.volume_resolution() as usize;
    std::array::from_fn(|f| {
        let (axis, negative) = (f / 2, f % 2 == 1);
        let (pu, pv) = plane_axes(axis);
        let lods = transfer_lods(volume, settings, axis);
        let groups = transfer_groups(&lods, settings);
        let first_level = super::injection_level(volume, settings);
        let chained = super::propagate::chained_groups(&groups, &lods, first_level, settings);
        let mut texels = vec![[0.0; 4]; res * res * n];
        let mut moments = vec![[0.0; 4]; if slices.moments.is_some() { res * res * n } else { 0 }];
        for j in 0..n {
            let term = |k: usize, u: f32, v: f32| {
                opacity.map_or(0.0, |o| {
                    o.families[2 * axis + negative as usize].depth_term(&lods, j, negative, k, u, v)
                })
            };
            let term: Option<&dyn Fn(usize, f32, f32) -> f32> = opacity.map(|_| &term as _);
            let own =
                settings.takes_own_slice().then(|| (OWN_SLICE_WEIGHT, lods[0] - 1.0, first_level as usize));
            let mut flux_planes: Vec<_> = groups
                .iter()
                .map(|g| group_plane(&slices.flux[f], &lods, g, j, negative, term, own))
                .collect();
            chain(&groups, &mut flux_planes, chained);
            let moment_planes: Option<Vec<_>> = slices.moments.as_ref().map(|m| {
                let mut planes: Vec<_> =
                    groups.iter().map(|g| group_plane(&m[f], &lods, g, j, negative, term, own)).collect();
                chain(&groups, &mut planes, chained);
                planes
            });
            for y in 0..res {
                for x in 0..res {
                    let (u, v) = ((x as f32 + 0.5) / res as f32, (y as f32 + 0.5) / res as f32);
                    let flux = collect(&groups, &flux_planes, chained, u, v);
                    let i = (j * res + y) * res + x;
                    let mut spread = 0.0;
                    if let Some(planes) = &moment_planes {
                        let m = collect(&groups, planes, chained, u, v);
                        let lum = flux[0] + flux[1] + flux[2];
                        if lum > 0.0 {
                            spread = (m[3] - (m[pu] * m[pu] + m[pv] * m[pv]) / lum).max(0.0);
                        }
                        moments[i] = [m[0], m[1], m[2], lum].map(to_f16);
                    }
                    texels[i] = [flux[0], flux[1], flux[2], spread].map(to_f16);
                }
            }
        }
        FamilyVolume { resolution: res, slices: n, texels, moments }
    })
}

/// Converts a family volume's value (scaled flux per level-0 texel) to irradiance, for slices
/// along `axis`: divide by the texel's world area and the RSM's flux scale.
pub fn family_irradiance_scale(
    volume: &SceneVolume,
    settings: &BirsmSettings,
    axis: usize,
    flux_scale: f32,
) -> f32 {
    let (su, sv) = volume.texel_size(axis, settings.slice_resolution);
    settings.intensity / (su * sv * flux_scale)
}

/// The receiver weight of family light along `dir` for normal `n` ([`Receiver`]).
fn receiver_weight(settings: &BirsmSettings, n: Vec3, dir: Vec3) -> f32 {
    match settings.receiver {
        Receiver::Cosine => (-n.dot(dir)).max(0.0),
        Receiver::Hemisphere => 0.5 * (1.0 - n.dot(dir)),
    }
}

/// The direction of family 2a + s.
fn family_direction(f: usize) -> Vec3 {
    let mut dir = Vec3::ZERO;
    dir[f / 2] = if f % 2 == 1 { -1.0 } else { 1.0 };
    dir
}

/// Step 4b (with directional transfer): the ambient cube, the irradiance of the six axis
/// normals +X, −X, +Y, −Y, +Z, −Z (index 2b + s) at the centres of an N³ world-aligned grid
/// (index `(z · N + y) · N + x`), each family read trilinearly at the centre and weighted by
/// [`directional_weight`] (techniques/birsm/birsm_cube); with `opacity` (occlusion) each family
/// attenuated by [`Opacity::lateral_depth`] towards its mean source, once per block of
/// [`LATERAL_BLOCK`]³ cells from the families read at the block's centre.
pub fn ambient_cube(
    volumes: &[FamilyVolume; 6],
    volume: &SceneVolume,
    settings: &BirsmSettings,
    flux_scale: f32,
    opacity: Option<&Opacity>,
) -> [FamilyVolume; 6] {
    let n = settings.slices as usize;
    let aspect = moment_aspect(volume);
    // The lateral transmittance of the six families per block of LATERAL_BLOCK³ cells (index
    // `(z · B + y) · B + x`), from their light read at the block's centre.
    let (block, blocks) = (LATERAL_BLOCK as usize, n.div_ceil(LATERAL_BLOCK as usize));
    let lateral: Vec<[f32; 6]> = (0..blocks * blocks * blocks)
        .map(|i| {
            let centre =
                Vec3::from_array([i % blocks, (i / blocks) % blocks, i / (blocks * blocks)].map(|b| {
                    let first = b * block;
                    0.5 * (first + (first + block - 1).min(n - 1)) as f32 + 0.5
                })) / n as f32;
            let here = moment_position(volume, centre) / aspect + Vec3::splat(0.5);
            std::array::from_fn(|f| {
                let (axis, (u, v)) = (f / 2, plane_axes(f / 2));
                let l = volumes[f].trilinear(centre[u], centre[v], centre[axis]);
                let m = volumes[f].moments_trilinear(centre[u], centre[v], centre[axis]);
                let lum = l[0] + l[1] + l[2];
                match opacity {
                    Some(o) if m[3] > 0.0 && lum > 0.0 => {
                        let sigma = (l[3] / lum).max(0.0).sqrt();
                        let to = Vec3::new(m[0], m[1], m[2]) / m[3] / aspect + Vec3::splat(0.5);
                        (-o.lateral_depth(here, to, sigma, axis, n)).exp()
                    }
                    _ => 1.0,
                }
            })
        })
        .collect();
    let block_of = |i: usize| {
        let [x, y, z] = [i % n, (i / n) % n, i / (n * n)].map(|c| c / block);
        (z * blocks + y) * blocks + x
    };
    std::array::from_fn(|b| {
        let mut normal = Vec3::ZERO;
        normal[b / 2] = if b % 2 == 1 { -1.0 } else { 1.0 };
        let texels = (0..n * n * n)
            .map(|i| {
                let cell = Vec3::new((i % n) as f32, ((i / n) % n) as f32, (i / (n * n)) as f32);
                let p = (cell + Vec3::splat(0.5)) / n as f32;
                let q = moment_position(volume, p);
                let visible = lateral[block_of(i)];
                let mut e = Vec3::ZERO;
                for (f, fv) in volumes.iter().enumerate() {
                    let (axis, dir) = (f / 2, family_direction(f));
                    let (u, v) = plane_axes(axis);
                    let l = fv.trilinear(p[u], p[v], p[axis]);
                    let m = fv.moments_trilinear(p[u], p[v], p[axis]);
                    let fallback = receiver_weight(settings, normal, dir);
                    let lum = l[0] + l[1] + l[2];
                    let mut w = fallback;
                    if m[3] > 0.0 && lum > 0.0 {
                        let mean = Vec3::new(m[0], m[1], m[2]) / m[3];
                        w = directional_weight(
                            normal,
                            dir,
                            q - mean,
                            l[3] / lum,
                            fallback,
                            aspect[axis] / n as f32,
                        );
                    }
                    e += Vec3::new(l[0], l[1], l[2])
                        * (visible[f] * w * family_irradiance_scale(volume, settings, axis, flux_scale));
                }
                [e.x, e.y, e.z, 0.0].map(to_f16)
            })
            .collect();
        FamilyVolume { resolution: n, slices: n, texels, moments: Vec::new() }
    })
}

/// Normal components whose square is below this do not read the ambient cube (≤ 0.1 % of the
/// light): G-buffer normals of axis-aligned faces are off by rounding, which would otherwise
/// read all three axes (birsm_gather.wgsl).
pub const CUBE_MIN_WEIGHT: f32 = 1e-3;

/// With the cubic filter, the dominant axis's cubic correction fades out over the last
/// `CUBE_FADE` of the gap between the largest and the second-largest n_a²
/// (shaders/ambient_cube.wgsl `cube_irradiance_cubic`).
pub const CUBE_FADE: f32 = 0.25;

/// Step 5: indirect irradiance at world point `x` with unit normal `n` (thesis eq. 3.6): the
/// families weighted by the [`Receiver`] weight or, with directional transfer, the ambient
/// `cube` ([`ambient_cube`], required then) weighted n_a² by the sign of each n_a.
pub fn gather(
    volumes: &[FamilyVolume; 6],
    cube: Option<&[FamilyVolume; 6]>,
    volume: &SceneVolume,
    settings: &BirsmSettings,
    flux_scale: f32,
    x: Vec3,
    n: Vec3,
) -> Vec3 {
    // In front of the surface by `lookup_offset` cells of the N³ grid.
    let p = volume.normalize(x) + n * (settings.lookup_offset / settings.slices as f32);
    if settings.directional {
        let cube = cube.expect("the ambient cube, with directional transfer");
        let face = |a: usize| &cube[2 * a + (n[a] < 0.0) as usize];
        let w = Vec3::from_array(std::array::from_fn(|a| {
            if n[a] * n[a] >= CUBE_MIN_WEIGHT {
                n[a] * n[a]
            } else {
                0.0
            }
        }));
        let read = |a: usize| Vec3::from_slice(&face(a).trilinear(p.x, p.y, p.z)[..3]) * (n[a] * n[a]);
        let trilinear: [Vec3; 3] = std::array::from_fn(|a| if w[a] > 0.0 { read(a) } else { Vec3::ZERO });
        let mut e = trilinear[0] + trilinear[1] + trilinear[2];
        if settings.filter == VolumeFilter::Cubic {
            // shaders/ambient_cube.wgsl `cube_irradiance_cubic`: the dominant axis's correction
            // (the B-spline across it, linear along it), faded out where the second-largest
            // weight comes near it.
            let d = if w.x >= w.y && w.x >= w.z {
                0
            } else if w.y >= w.z {
                1
            } else {
                2
            };
            let second = w.x.min(w.y).max(w.x.max(w.y).min(w.z));
            let gamma = ((w[d] - second) / CUBE_FADE).clamp(0.0, 1.0);
            let across = Vec3::from_slice(&face(d).cubic_across(d, p.x, p.y, p.z)[..3]) * (n[d] * n[d]);
            e += gamma * (across - trilinear[d]);
        }
        return e;
    }
    let mut e = Vec3::ZERO;
    for (f, fv) in volumes.iter().enumerate() {
        let (axis, dir) = (f / 2, family_direction(f));
        let w = receiver_weight(settings, n, dir);
        if w == 0.0 {
            continue;
        }
        let (u, v) = plane_axes(axis);
        let l = fv.read(settings.filter, p[u], p[v], p[axis]);
        e += Vec3::new(l[0], l[1], l[2]) * (w * family_irradiance_scale(volume, settings, axis, flux_scale));
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::PI;

    fn unit_volume() -> SceneVolume {
        SceneVolume { min: Vec3::ZERO, size: Vec3::ONE }
    }

    /// The exact irradiance (red channel) of point emitters `vpls` at `x` with normal `n`, no
    /// occlusion: Σ Φ cos θ_e cos θ_r / (π r²).
    fn exact_irradiance(vpls: &[Vpl], x: Vec3, n: Vec3) -> f32 {
        vpls.iter()
            .map(|e| {
                let d = x - e.position;
                let r2 = d.length_squared();
                let r = d / r2.sqrt();
                e.flux.x * e.normal.dot(r).max(0.0) * (-n.dot(r)).max(0.0) / (PI * r2)
            })
            .sum::<f32>()
    }

    /// 8 × 8 VPLs of total flux 1 facing up on the floor (half a slice of 32 up), from (x0, z0),
    /// `step` apart.
    fn floor_patch(x0: f32, z0: f32, step: f32) -> Vec<Vpl> {
        (0..64)
            .map(|i| Vpl {
                position: Vec3::new(x0 + (i % 8) as f32 * step, 0.5 / 32.0, z0 + (i / 8) as f32 * step),
                normal: Vec3::Y,
                flux: Vec3::splat(1.0 / 64.0),
            })
            .collect()
    }

    /// The opacity of one quadrilateral (two triangles) `[a, b, c, d]`.
    fn quad_opacity([a, b, c, d]: [Vec3; 4], volume: &SceneVolume, s: &BirsmSettings) -> Opacity {
        Opacity::build(&[[a, b, c], [a, c, d]], volume, s)
    }

    /// `n` VPLs spread over the unit box, with normals and fluxes of every kind.
    fn scattered_vpls(n: usize) -> Vec<Vpl> {
        (0..n)
            .map(|i| {
                let t = i as f32 * 0.618;
                Vpl {
                    position: Vec3::new(t.fract(), (t * 1.7).fract(), (t * 2.3).fract()),
                    normal: Vec3::new(t.sin(), t.cos(), (t * 0.3).sin()).normalize(),
                    flux: Vec3::new(0.5, 0.25, 0.125) * (1.0 + t.fract()),
                }
            })
            .collect()
    }

    #[test]
    fn the_cubic_reconstruction_is_smooth_and_keeps_what_it_smooths() {
        let w = bspline_weights(0.3);
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6, "weights sum to 1: {w:?}");
        // A constant volume stays constant, a linear ramp stays linear away from the edges.
        let (res, slices) = (8usize, 8usize);
        let ramp = FamilyVolume {
            resolution: res,
            slices,
            texels: (0..res * res * slices).map(|i| [(i % res) as f32, 1.0, 0.0, 0.0]).collect(),
            moments: Vec::new(),
        };
        for u in [0.3, 0.41, 0.5, 0.66] {
            let c = ramp.tricubic(u, 0.5, 0.5);
            assert!((c[1] - 1.0).abs() < 1e-5);
            assert!((c[0] - (u * res as f32 - 0.5)).abs() < 1e-4, "ramp at {u}: {}", c[0]);
        }
        // One bright texel: trilinear's slope jumps at the texel centres, the cubic's does not.
        let mut spike = FamilyVolume {
            resolution: res,
            slices,
            texels: vec![[0.0; 4]; res * res * slices],
            moments: Vec::new(),
        };
        let centre = (4 * res + 4) * res + 4;
        spike.texels[centre] = [1.0; 4];
        let kink = |read: &dyn Fn(f32) -> f32| {
            // Second differences across the texel centre at u = 4.5 / 8, compared with those just
            // beside it: large for a kink, the same size for a smooth curve.
            let h = 0.02 / res as f32;
            let at = |u: f32| read(u);
            let d2 = |u: f32| (at(u + h) - 2.0 * at(u) + at(u - h)) / (h * h);
            let (centre_u, beside) = (4.5 / res as f32, 4.5 / res as f32 + 0.1 / res as f32);
            d2(centre_u).abs() / d2(beside).abs().max(1e-6)
        };
        let v = 4.5 / res as f32;
        let tri = kink(&|u| spike.trilinear(u, v, v)[0]);
        let cub = kink(&|u| spike.tricubic(u, v, v)[0]);
        assert!(tri > 100.0, "trilinear kinks at the texel centre ({tri})");
        assert!(cub < 1.5, "the cubic bends smoothly there ({cub})");
    }

    /// The ambient cube's dominant-axis read: the B-spline across the axis (smooth there, a
    /// constant along the axis gives the tricubic read), linear along it (a kink at the texel
    /// centres, and nothing from beyond the two nearest texels).
    #[test]
    fn the_read_across_an_axis_is_cubic_across_and_linear_along_it() {
        let res = 8usize;
        let volume = |f: &dyn Fn(usize, usize, usize) -> f32| FamilyVolume {
            resolution: res,
            slices: res,
            texels: (0..res * res * res)
                .map(|i| [f(i % res, (i / res) % res, i / (res * res)), 1.0, 0.0, 0.0])
                .collect(),
            moments: Vec::new(),
        };
        // Constant along z (varying in x and y): the same as the tricubic read for along = 2.
        let bumpy = volume(&|x, y, _| ((x * 7 + y * 3) % 5) as f32);
        for (u, v, w) in [(0.3, 0.41, 0.5), (0.66, 0.2, 0.9), (0.05, 0.95, 0.5)] {
            let (a, b) = (bumpy.cubic_across(2, u, v, w), bumpy.tricubic(u, v, w));
            assert!((a[0] - b[0]).abs() < 1e-4 && (a[1] - 1.0).abs() < 1e-5, "{a:?} vs {b:?}");
        }
        // One bright texel at (4, 4, 4): across the axis (x, along = 2) smooth, along it (z)
        // linear: a kink at the texel centre, and zero two texels away.
        let mut spike = volume(&|_, _, _| 0.0);
        spike.texels[(4 * res + 4) * res + 4] = [1.0; 4];
        let c = 4.5 / res as f32;
        let h = 0.02 / res as f32;
        let kink = |read: &dyn Fn(f32) -> f32| {
            let d2 = |t: f32| (read(t + h) - 2.0 * read(t) + read(t - h)) / (h * h);
            d2(c).abs() / d2(c + 0.1 / res as f32).abs().max(1e-6)
        };
        assert!(kink(&|t| spike.cubic_across(2, t, c, c)[0]) < 1.5, "smooth across the axis");
        let along = |t: f32| spike.cubic_across(2, c, c, t)[0];
        assert!(kink(&along) > 100.0, "linear along the axis");
        assert_eq!(along(5.5 / res as f32), 0.0, "nothing from beyond the nearest texels");
        assert!(spike.tricubic(c, c, 5.5 / res as f32)[0] > 0.0, "where the B-spline reaches");
    }

    /// Injecting at [`super::super::injection_level`] gives the slice levels and the light
    /// volume that injecting at level 0, box-averaging down to it and mip-mapping from there
    /// gives (to f16 rounding; [`build_mips_from`]): on a cube box and a flat one, where level
    /// L_V − 1 collapses onto L_V, and with a slice count that is no power of two, where the
    /// images start at the finest level read.
    #[test]
    fn injecting_at_the_first_level_read_changes_nothing() {
        let vpls = scattered_vpls(600);
        let base = BirsmSettings { occlusion: false, ..Default::default() };
        let flat = SceneVolume { min: Vec3::ZERO, size: Vec3::new(2.0, 1.0, 2.0) };
        let cases = [
            (
                unit_volume(),
                BirsmSettings { slices: 16, transfers: 16, slice_resolution: 64, ..base.clone() },
                2,
            ),
            (flat, BirsmSettings { slices: 16, transfers: 16, slice_resolution: 128, ..base.clone() }, 3),
            (unit_volume(), BirsmSettings { slices: 24, transfers: 24, slice_resolution: 128, ..base }, 1),
        ];
        // Channels from `loose` on are differences of nearly equal sums (the volume's L·σ²),
        // which amplify the f16 rounding of their inputs (as in the GPU's golden-model test).
        fn close<const C: usize>(what: &str, a: &[[f32; C]], b: &[[f32; C]], loose: usize) {
            assert_eq!(a.len(), b.len(), "{what}");
            for c in 0..C {
                let max =
                    a.iter().map(|t| t[c].abs()).fold(0.0, f32::max) * if c >= loose { 30.0 } else { 1.0 };
                for (i, (x, y)) in a.iter().zip(b).enumerate() {
                    let tolerance = 4e-3 * x[c].abs() + 2e-3 * max + 1e-6;
                    assert!(
                        (x[c] - y[c]).abs() <= tolerance,
                        "{what} texel {i} channel {c}: {} vs {}",
                        x[c],
                        y[c]
                    );
                }
            }
        }
        for (volume, settings, level) in cases {
            let l = super::super::injection_level(&volume, &settings);
            assert_eq!(l, level, "{settings:?}");
            let mut fine = inject_at(&vpls, &volume, &settings, 4096, 0);
            build_mips_from(&mut fine, l as usize);
            let mut coarse = inject(&vpls, &volume, &settings, 4096);
            build_mips(&mut coarse);
            let l = l as usize;
            for f in 0..6 {
                assert_eq!(coarse.flux[f].levels.len() + l, fine.flux[f].levels.len());
                for m in 0..coarse.flux[f].levels.len() {
                    let what = format!("{settings:?} family {f} level {}", l + m);
                    close(&what, &fine.flux[f].levels[l + m], &coarse.flux[f].levels[m], 3);
                    let (a, b) = (&fine.moments.as_ref().unwrap()[f], &coarse.moments.as_ref().unwrap()[f]);
                    close(&format!("{what} moments"), &a.levels[l + m], &b.levels[m], 4);
                }
            }
            // The propagation reads no level finer than L (`kernel_spread`'s `finest`): from L on,
            // the same light volume.
            fn from_level<const C: usize>(stack: &mut SliceStack<C>, l: usize) {
                stack.levels.drain(..l - stack.first_level);
                stack.resolution >>= l - stack.first_level;
                stack.first_level = l;
            }
            fine.flux.iter_mut().for_each(|s| from_level(s, l));
            fine.moments.iter_mut().flatten().for_each(|s| from_level(s, l));
            let (a, b) =
                (propagate(&fine, None, &volume, &settings), propagate(&coarse, None, &volume, &settings));
            for f in 0..6 {
                close(&format!("{settings:?} volume {f}"), &a[f].texels[..], &b[f].texels[..], 3);
                close(&format!("{settings:?} volume moments {f}"), &a[f].moments[..], &b[f].moments[..], 4);
            }
        }
    }

    /// Injection keeps the RSM's flux, and every mip level holds what of it its spread keeps in
    /// the plane: Σ Φ · share(p) over the VPLs' shares, the share of a B-spline of
    /// [`LEVEL_SPREAD`] times the level's texel width around each VPL's position that lies in
    /// the plane ([`super::super::plane_share`]) — for VPLs away from the edges, all of it.
    #[test]
    fn injection_conserves_flux_and_every_level_keeps_its_share() {
        let volume = unit_volume();
        let settings = BirsmSettings { slices: 8, transfers: 4, slice_resolution: 16, ..Default::default() };
        let vpls = scattered_vpls(500);
        for injection in [Injection::Weighted, Injection::Dominant] {
            let s = BirsmSettings { injection, ..settings.clone() };
            let mut stacks = inject(&vpls, &volume, &s, 64 * 64);
            build_mips(&mut stacks);
            let first = stacks.flux[0].first_level;
            for level in first..s.mip_levels() as usize {
                let texels_per_level0 = 4f32.powi(level as i32);
                let sum: Vec3 = stacks
                    .flux
                    .iter()
                    .flat_map(|st| st.levels[level - first].iter())
                    .map(|t| Vec3::from(*t) * texels_per_level0)
                    .sum();
                let w = LEVEL_SPREAD * (level as f32).exp2() / s.slice_resolution as f32;
                let s = &s;
                let kept: Vec3 = vpls
                    .iter()
                    .flat_map(|vpl| {
                        let p = volume.normalize(vpl.position);
                        (0..3).map(move |axis| {
                            let (u, v) = plane_axes(axis);
                            vpl.flux
                                * axis_weight(s, vpl.normal, axis)
                                * super::super::plane_share(p[u], w)
                                * super::super::plane_share(p[v], w)
                        })
                    })
                    .sum();
                // The mips apply each child's share at its centre, level by level: close, not exact,
                // and least so at the 1 × 1 level.
                let tolerance = if level + 1 < s.mip_levels() as usize { 0.02 } else { 0.06 };
                assert!(
                    (sum / kept - Vec3::ONE).abs().max_element() < tolerance,
                    "level {level}: {sum} vs {kept}"
                );
            }
        }
    }

    /// A small emitter on the floor of a unit box, receivers around it: with moments, each gets
    /// its own cosine's share of the light (within a stated factor of the exact irradiance of
    /// the emitter), where the hemisphere weight gives every vertical receiver half of a facing
    /// one's.
    #[test]
    fn directional_receivers_take_their_cosine_share() {
        let volume = unit_volume();
        let base = BirsmSettings {
            slices: 32,
            transfers: 32,
            slice_resolution: 64,
            occlusion: false,
            filter: VolumeFilter::Trilinear,
            ..Default::default()
        };
        // 4 × 4 VPLs, 1/64 of the box wide, facing up, at the centre of the floor.
        let vpls: Vec<Vpl> = (0..16)
            .map(|i| Vpl {
                position: Vec3::new(
                    0.5 + ((i % 4) as f32 - 1.5) / 256.0,
                    0.5 / 32.0,
                    0.5 + ((i / 4) as f32 - 1.5) / 256.0,
                ),
                normal: Vec3::Y,
                flux: Vec3::splat(1.0 / 16.0),
            })
            .collect();
        let exact = |x: Vec3, n: Vec3| exact_irradiance(&vpls, x, n);
        let run = |directional: bool| {
            let s = BirsmSettings { directional, ..base.clone() };
            let mut slices = inject(&vpls, &volume, &s, 16);
            build_mips(&mut slices);
            let volumes = propagate(&slices, None, &volume, &s);
            let cube = s.directional.then(|| ambient_cube(&volumes, &volume, &s, 1.0, None));
            move |x: Vec3, n: Vec3| gather(&volumes, cube.as_ref(), &volume, &s, 1.0, x, n).x
        };
        let (with, without) = (run(true), run(false));
        // Straight above, facing down; beside the beam, vertical; off to the side at 45°.
        let above = Vec3::new(0.5, 0.5, 0.5);
        let side = Vec3::new(0.8, 0.3, 0.5);
        let cases = [
            ("above, facing down", above, -Vec3::Y),
            ("side, facing the emitter", side, Vec3::new(-0.3, -0.28, 0.0).normalize()),
            ("side, facing down", side, -Vec3::Y),
        ];
        for (what, x, n) in cases {
            let (e, w) = (exact(x, n), with(x, n));
            eprintln!("{what}: exact {e:.4}, directional {w:.4}, hemisphere {:.4}", without(x, n));
            assert!((0.6..1.6).contains(&(w / e)), "{what}: directional {w} vs exact {e}");
        }
        // Straight above the emitter a vertical receiver sees it edge-on: (almost) nothing,
        // where the hemisphere weight gives it half of what a facing one gets.
        let facing = with(above, -Vec3::Y);
        let edge_on = with(above, Vec3::X);
        assert!(edge_on < 0.15 * facing, "edge-on {edge_on} vs facing {facing}");
        assert!(without(above, Vec3::X) > 0.4 * without(above, -Vec3::Y));
    }

    /// A block's face beside a lit floor, where the floor's light ends at the block: read at the
    /// surface, the tricubic read averages in the dark cells behind the face (the block's
    /// inside); one cell in front of it (`lookup_offset`, the default) it gets the floor's light.
    #[test]
    fn a_face_beside_a_lit_floor_reads_the_light_in_front_of_it() {
        let volume = unit_volume();
        let base = BirsmSettings {
            slices: 32,
            transfers: 32,
            slice_resolution: 64,
            occlusion: false,
            ..Default::default()
        };
        // 16 × 16 VPLs facing up on the floor from x = 0.1 to the face at x = 0.5, z 0.3..0.7.
        let vpls: Vec<Vpl> = (0..256)
            .map(|i| Vpl {
                position: Vec3::new(
                    0.1 + ((i % 16) as f32 + 0.5) * 0.4 / 16.0,
                    0.5 / 32.0,
                    0.3 + ((i / 16) as f32 + 0.5) * 0.4 / 16.0,
                ),
                normal: Vec3::Y,
                flux: Vec3::splat(1.0 / 256.0),
            })
            .collect();
        let exact = |x: Vec3, n: Vec3| exact_irradiance(&vpls, x, n);
        let run = |lookup_offset: f32, own_slice: bool| {
            let s = BirsmSettings { lookup_offset, own_slice, ..base.clone() };
            let mut slices = inject(&vpls, &volume, &s, 16);
            build_mips(&mut slices);
            let volumes = propagate(&slices, None, &volume, &s);
            let cube = ambient_cube(&volumes, &volume, &s, 1.0, None);
            move |x: Vec3, n: Vec3| gather(&volumes, Some(&cube), &volume, &s, 1.0, x, n).x
        };
        let (at, in_front) = (run(0.0, false), run(1.0, false));
        for y in [1.5f32, 2.5, 4.0] {
            let x = Vec3::new(0.5, y / 32.0, 0.5);
            let (e, a, f) = (exact(x, -Vec3::X), at(x, -Vec3::X), in_front(x, -Vec3::X));
            eprintln!("face, {y} slices up: exact {e:.4}, at the surface {a:.4}, one cell in front {f:.4}");
            // Measured: 0.71 → 0.88, 0.96 → 1.07, 0.91 → 0.97 of the exact irradiance (0.59 →
            // 0.70, 0.85 → 0.94, 0.89 → 0.94 before the near-source weight, mod.rs
            // `near_source_weight`).
            assert!(
                f > a && (0.65..1.35).contains(&(f / e)),
                "{y} slices up: {f} in front, {a} at, exact {e}"
            );
        }
        let foot = Vec3::new(0.5, 1.5 / 32.0, 0.5);
        assert!(at(foot, -Vec3::X) < 0.75 * exact(foot, -Vec3::X));
        // With the own slice's light (the default) the foot gets the floor's light of its own
        // slice too: 0.99 of the exact irradiance (measured; 0.82 before the near-source
        // weight), 0.88 without.
        let own = run(1.0, true)(foot, -Vec3::X) / exact(foot, -Vec3::X);
        assert!((0.76..1.2).contains(&own), "own slice: {own} of the exact");
    }

    /// Behind a wall slab an emitter's receiver gets almost nothing with occlusion, all of it
    /// without; beside the slab the light is unchanged.
    #[test]
    fn a_wall_slab_blocks_the_light_behind_it() {
        use super::super::opacity::Opacity;
        let volume = unit_volume();
        let s = BirsmSettings {
            slices: 32,
            transfers: 32,
            slice_resolution: 64,
            filter: VolumeFilter::Trilinear,
            ..Default::default()
        };
        let vpls = floor_patch(0.3, 0.45, 1.0 / 64.0);
        // A horizontal slab at y = 0.4 over x, z ∈ [0.1, 0.6] × [0.2, 0.8].
        let slab = quad_opacity(
            [
                Vec3::new(0.1, 0.4, 0.2),
                Vec3::new(0.6, 0.4, 0.2),
                Vec3::new(0.6, 0.4, 0.8),
                Vec3::new(0.1, 0.4, 0.8),
            ],
            &volume,
            &s,
        );
        let empty = Opacity::build(&[], &volume, &s);
        let mut slices = inject(&vpls, &volume, &s, 64);
        build_mips(&mut slices);
        let light = |o: Option<&Opacity>, x: Vec3| {
            let volumes = propagate(&slices, o, &volume, &s);
            let cube = ambient_cube(&volumes, &volume, &s, 1.0, None);
            gather(&volumes, Some(&cube), &volume, &s, 1.0, x, -Vec3::Y).x
        };
        let behind = Vec3::new(0.35, 0.7, 0.5);
        let open = light(Some(&empty), behind);
        let blocked = light(Some(&slab), behind);
        assert!(open > 0.0);
        assert!(blocked < 0.05 * open, "behind the slab: {blocked} of {open}");
        assert_eq!(light(None, behind), open, "no opacity: as without the slab");
        // Beside it (x = 0.85, above floor outside the slab's shadow column) nearly unchanged.
        let beside = Vec3::new(0.85, 0.7, 0.5);
        let (o, b) = (light(Some(&empty), beside), light(Some(&slab), beside));
        assert!(b > 0.6 * o, "beside the slab: {b} of {o}");
    }

    /// A wall parallel to the flow (a partition standing on a lit floor) blocks the light that
    /// spreads sideways past it: the propagation's occlusion cannot see it (it has no area
    /// facing the family's axis), the ambient cube's lateral attenuation does.
    #[test]
    fn a_partition_blocks_the_light_spreading_past_it() {
        let volume = unit_volume();
        let s = BirsmSettings { slices: 32, transfers: 32, slice_resolution: 64, ..Default::default() };
        // 8 × 8 VPLs facing up on the floor at x 0.2..0.34, z 0.43..0.57.
        let vpls = floor_patch(0.2, 0.43, 1.0 / 50.0);
        // The partition: the plane x = 0.5, y 0..0.6, across the box in z.
        let wall = quad_opacity(
            [
                Vec3::new(0.5, 0.0, 0.0),
                Vec3::new(0.5, 0.6, 0.0),
                Vec3::new(0.5, 0.6, 1.0),
                Vec3::new(0.5, 0.0, 1.0),
            ],
            &volume,
            &s,
        );
        let empty = Opacity::build(&[], &volume, &s);
        let mut slices = inject(&vpls, &volume, &s, 64);
        build_mips(&mut slices);
        let light = |o: &Opacity, lateral: bool, x: Vec3| {
            let volumes = propagate(&slices, Some(o), &volume, &s);
            let cube = ambient_cube(&volumes, &volume, &s, 1.0, lateral.then_some(o));
            gather(&volumes, Some(&cube), &volume, &s, 1.0, x, -Vec3::X).x
        };
        // Beyond the wall, facing back towards the emitter: the straight line to it crosses the
        // wall at a height of about 0.17.
        let beyond = Vec3::new(0.7, 0.3, 0.5);
        let open = light(&empty, true, beyond);
        let (blocked, unseen) = (light(&wall, true, beyond), light(&wall, false, beyond));
        eprintln!("beyond the partition: open {open:.4}, lateral {blocked:.4}, axial only {unseen:.4}");
        assert!(open > 0.0);
        assert!(unseen > 0.9 * open, "the propagation's occlusion alone: {unseen} of {open}");
        assert!(blocked < 0.2 * open, "behind the partition: {blocked} of {open}");
        // On the emitter's side of the wall nothing changes.
        let near = Vec3::new(0.45, 0.3, 0.5);
        let (o, w) = (light(&empty, true, near), light(&wall, true, near));
        assert!(w > 0.9 * o, "before the partition: {w} of {o}");
    }

    /// The plane's edges (docs/birsm.md "The plane's edges"): a closed room [0.05, 0.95]³ whose
    /// floor emits uniformly lights its ceiling as evenly as the exact irradiance does, and as
    /// brightly within 10 %. The irradiance of a plane facing the floor falls towards the walls
    /// (less of the floor in view); a pyramid that places a coarse texel's light at its centre
    /// and loses what spreads past the plane from there put it in the middle instead: 0.97 of
    /// the exact at the ceiling's corners, 1.26 at its centre.
    #[test]
    fn a_uniformly_lit_floor_lights_the_ceiling_evenly() {
        let volume = unit_volume();
        let s = BirsmSettings::default();
        let (lo, hi) = (0.05f32, 0.95f32);
        let n = 96;
        let step = (hi - lo) / n as f32;
        let vpls: Vec<Vpl> = (0..n * n)
            .map(|i| Vpl {
                position: Vec3::new(
                    lo + step * ((i % n) as f32 + 0.5),
                    lo + 0.005,
                    lo + step * ((i / n) as f32 + 0.5),
                ),
                normal: Vec3::Y,
                flux: Vec3::splat(step * step),
            })
            .collect();
        let mut slices = inject(&vpls, &volume, &s, 128);
        build_mips(&mut slices);
        let volumes = propagate(&slices, None, &volume, &s);
        let cube = ambient_cube(&volumes, &volume, &s, 1.0, None);
        let ratios: Vec<f32> = (0..16)
            .map(|i| {
                let t = |j: usize| lo + (hi - lo) * (j as f32 + 0.5) / 4.0;
                let x = Vec3::new(t(i % 4), hi - 0.001, t(i / 4));
                gather(&volumes, Some(&cube), &volume, &s, 1.0, x, -Vec3::Y).x
                    / exact_irradiance(&vpls, x, -Vec3::Y)
            })
            .collect();
        let (min, max) = ratios.iter().fold((f32::MAX, 0.0f32), |(a, b), r| (a.min(*r), b.max(*r)));
        eprintln!("ceiling / exact: {min:.3} … {max:.3}");
        assert!(max / min < 1.05, "unevenly lit: {ratios:?}");
        assert!(min > 0.9 && max < 1.1, "{ratios:?}");
    }

    /// The kernel test (docs/birsm.md, "Where we differ from the thesis"): a small emitter (a square of 4 × 4 VPLs at level-0 texel
    /// centres, two slices wide) in the middle of a slice plane 128 slices wide, propagated over
    /// T = 12 slices. At
    /// each distance the energy on the plane and the half-maximum radius of the spot match the
    /// exact irradiance of those emitters, Σ Φ_i d²/(π(d² + ρ_i²)²). A pyramid's spot depends on
    /// where the emitter sits on its coarse texels, so the radius is averaged over eight
    /// positions a level-0 texel apart (the worst single position is printed).
    #[test]
    fn a_small_emitter_spreads_like_lambertian_emitters() {
        let volume = unit_volume();
        let settings = BirsmSettings {
            slices: 128,
            transfers: 12,
            slice_resolution: 256,
            directional: false,
            ..Default::default()
        };
        let texel = 1.0 / 256.0;
        let (fine, m) = (2048, 128);
        let half_max_radius = |profile: &[f32]| {
            let peak = profile.iter().cloned().fold(0.0, f32::max);
            0.5 * profile.iter().filter(|e| **e >= 0.5 * peak).count() as f32 / profile.len() as f32
        };
        let lods = transfer_lods(&volume, &settings, 2);
        let groups = transfer_groups(&lods, &settings);
        // The test covers groups summed below the volume's resolution.
        assert!(groups.iter().filter(|g| g.resolution < 128).count() >= 2, "{groups:?}");
        let scale = family_irradiance_scale(&volume, &settings, 2, 1.0);
        let delta = 1.0 / 128.0;
        let positions = 8;
        let mut ratios = vec![(0.0f32, 0.0f32, f32::MAX, 0.0f32); 12];
        for shift in 0..positions {
            let centre = 0.5 + shift as f32 * texel;
            let vpls: Vec<Vpl> = (0..16)
                .map(|i| Vpl {
                    position: Vec3::new(
                        centre + ((i % 4) as f32 - 1.5) * texel,
                        centre + ((i / 4) as f32 - 1.5) * texel,
                        0.5 / 128.0,
                    ),
                    normal: Vec3::Z,
                    flux: Vec3::splat(1.0 / 16.0),
                })
                .collect();
            let mut stacks = inject(&vpls, &volume, &settings, 16);
            build_mips(&mut stacks);
            let stack = &stacks.flux[family(2, false)];
            for k in 1..=12usize {
                let d = k as f32 * delta;
                // As the propagation computes it: each group at its resolution, upsampled.
                let planes: Vec<_> =
                    groups.iter().map(|g| group_plane(stack, &lods, g, k, false, None, None)).collect();
                let birsm = |u: f32, v: f32| collect(&groups, &planes, 1, u, v)[0] * scale;
                let exact = |u: f32, v: f32| {
                    vpls.iter()
                        .map(|e| {
                            let rho2 = (u - e.position.x).powi(2) + (v - e.position.y).powi(2);
                            e.flux.x * d * d / (PI * (d * d + rho2).powi(2))
                        })
                        .sum::<f32>()
                };
                let line = |f: &dyn Fn(f32, f32) -> f32| -> Vec<f32> {
                    (0..fine).map(|i| f((i as f32 + 0.5) / fine as f32, centre)).collect()
                };
                let plane = |f: &dyn Fn(f32, f32) -> f32| -> f32 {
                    (0..m * m)
                        .map(|i| f(((i % m) as f32 + 0.5) / m as f32, ((i / m) as f32 + 0.5) / m as f32))
                        .sum::<f32>()
                        / (m * m) as f32
                };
                let energy = plane(&birsm) / plane(&exact);
                let radius = half_max_radius(&line(&birsm)) / half_max_radius(&line(&exact));
                let r = &mut ratios[k - 1];
                *r = (
                    r.0 + energy / positions as f32,
                    r.1 + radius / positions as f32,
                    r.2.min(radius),
                    r.3.max(radius),
                );
            }
        }
        let mut failures: Vec<usize> = Vec::new();
        for (k, (energy, radius, lo, hi)) in (1..).zip(&ratios) {
            eprintln!("k = {k:2}: energy / exact {energy:.3}, half-max radius / exact {radius:.3} (single positions {lo:.2}..{hi:.2})");
            if (energy - 1.0).abs() >= 0.10 || (radius - 1.0).abs() >= 0.25 {
                failures.push(k);
            }
        }
        assert!(failures.is_empty(), "energy or width off at k = {failures:?} (see the table above)");
    }
}
