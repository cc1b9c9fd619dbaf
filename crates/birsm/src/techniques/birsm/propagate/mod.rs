//! BIRSM propagation transfer (thesis eqs. 3.1–3.2): for each family, every slice sums the light
//! of the T slices behind it, each read at the mip level whose spread matches a Lambertian
//! emitter at that distance (`propagate.wgsl`), into the family's 3D light volume. Transfers
//! that read the same finest level are summed once per node of a grid of twice that level's
//! resolution ([`TransferGroup`]) and interpolated at the volume's texels, which reproduces the
//! direct sum exactly; the cost grows with log T, not T. A group of at most 16 transfers is
//! summed by walkers ([`walk_key`], `cs_walk`), one per sample of its grid: each walks the
//! slices, reads each slice's levels once and adds them to the receivers downstream, instead of
//! once per receiver and transfer; each walker adds the next group's sums to its own, so that
//! group 0's hold all of them ([`walk_keys`]). The plane's-edge terms of every read come from a
//! table computed once per light volume ([`share_table`]). The walkers, and
//! the collection of each axis' groups, are pipelines specialised by override constants to one
//! light volume's groups ([`PropagatePass::pipelines`]): lavapipe runs both sides of every branch, samples a computed
//! mip level lane by lane and keeps arrays read at computed indices in memory (DEVELOPERS.md).
//!
//! With moments (`DIRECTIONAL`) the same kernel spreads them; with occlusion (`OCCLUSION`) each
//! transfer is attenuated by the scene's opacity between its slices ([`OpacityTextures`]).
//!
//! Input: [`SliceImages`] with mips, the per-axis transfer lods, [`TransferPlanes`] (the groups
//! and their intermediate sums), [`OpacityTextures`]. Output: [`LightVolume`].

use super::inject::{SliceImages, FAMILY_NAMES};
use super::opacity::{Opacity, OpacityAxis};
use super::{BirsmSettings, TransferGroup};
use crate::passes::{buffer_entry, dispatch, params_entry, view_entry};
use crate::shaders;

/// Format of the light volume.
pub const VOLUME_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// One V × V × N 3D texture per family: the light arriving at each slice, in (u, v, slice):
/// RGB flux and, with moments, L·σ² in alpha; and with moments a second one per family, the
/// first moments Σ L·q and L.
#[derive(Debug)]
pub struct LightVolume {
    /// In-plane resolution V.
    pub resolution: u32,
    /// Slices N.
    pub slices: u32,
    /// The textures, families 2a + s.
    pub textures: [wgpu::Texture; 6],
    /// Their views.
    pub views: [wgpu::TextureView; 6],
    /// The moment volumes (1 × 1 × 1 placeholders without moments).
    pub moment_textures: [wgpu::Texture; 6],
    /// Their views.
    pub moment_views: [wgpu::TextureView; 6],
}

impl LightVolume {
    /// Allocates the volume for `settings`.
    pub fn new(device: &wgpu::Device, settings: &BirsmSettings) -> Self {
        let (v, n) = (settings.volume_resolution(), settings.slices);
        let (textures, views) = Self::family_textures(device, "birsm_light_volume", v, n);
        let (mv, mn) = if settings.directional { (v, n) } else { (1, 1) };
        let (moment_textures, moment_views) =
            Self::family_textures(device, "birsm_light_volume_moments", mv, mn);
        Self { resolution: v, slices: n, textures, views, moment_textures, moment_views }
    }

    /// Six `v × v × n` 3D volume textures (labels `{label}_px` … `{label}_nz`) and their views.
    pub(crate) fn family_textures(
        device: &wgpu::Device,
        label: &str,
        v: u32,
        n: u32,
    ) -> ([wgpu::Texture; 6], [wgpu::TextureView; 6]) {
        let textures: [wgpu::Texture; 6] = std::array::from_fn(|f| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(&format!("{label}_{}", FAMILY_NAMES[f])),
                size: wgpu::Extent3d { width: v, height: v, depth_or_array_layers: n },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D3,
                format: VOLUME_FORMAT,
                usage: wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        });
        let views = std::array::from_fn(|f| {
            textures[f].create_view(&wgpu::TextureViewDescriptor {
                label: Some(&format!("{label}_{}_view", FAMILY_NAMES[f])),
                ..Default::default()
            })
        });
        (textures, views)
    }
}

/// Format of the opacity textures: τ in f16 (within 0.05 % of it; the CPU model reads the same
/// rounded values), filterable, so that the propagation reads τ with one bilinear sample.
pub const OPACITY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

/// The scene's opacity on the GPU: R × R × N [`OPACITY_FORMAT`] 2D arrays (layer = slice) with
/// mips, the optical depths τ of [`Opacity`]: per axis every surface ([`Opacity::axes`], the
/// ambient cube's lateral attenuation) and per family what its light enters
/// ([`Opacity::families`], the propagation's).
#[derive(Debug)]
pub struct OpacityTextures {
    /// Axes x, y, z.
    pub textures: [wgpu::Texture; 3],
    /// Their views, all levels.
    pub views: [wgpu::TextureView; 3],
    /// Families 2a + s.
    pub family_textures: [wgpu::Texture; 6],
    /// Their views, all levels.
    pub family_views: [wgpu::TextureView; 6],
}

impl OpacityTextures {
    /// Uploads `opacity`, or 1 × 1 placeholders that no shader reads when `None`.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, opacity: Option<&Opacity>) -> Self {
        let axes = ["x", "y", "z"];
        let textures: [wgpu::Texture; 3] = std::array::from_fn(|a| {
            opacity_texture(device, queue, &format!("birsm_opacity_{}", axes[a]), opacity.map(|o| &o.axes[a]))
        });
        let family_textures: [wgpu::Texture; 6] = std::array::from_fn(|f| {
            let label = format!("birsm_opacity_{}", FAMILY_NAMES[f]);
            opacity_texture(device, queue, &label, opacity.map(|o| &o.families[f]))
        });
        let view = |t: &wgpu::Texture| {
            t.create_view(&wgpu::TextureViewDescriptor {
                label: Some("birsm_opacity_view"),
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            })
        };
        let views = std::array::from_fn(|a| view(&textures[a]));
        let family_views = std::array::from_fn(|f| view(&family_textures[f]));
        Self { textures, views, family_textures, family_views }
    }
}

/// One [`OpacityAxis`] uploaded, or a 1 × 1 placeholder for `None`.
fn opacity_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    axis: Option<&OpacityAxis>,
) -> wgpu::Texture {
    let (r, n, mips) = match axis {
        Some(axis) => (axis.resolution as u32, axis.slices as u32, axis.levels.len() as u32),
        None => (1, 1, 1),
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: r, height: r, depth_or_array_layers: n },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: OPACITY_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    if let Some(axis) = axis {
        for (l, level) in axis.levels.iter().enumerate() {
            let s = r >> l;
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: l as u32,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                bytemuck::cast_slice(&level.iter().map(|&t| half::f16::from_f32(t)).collect::<Vec<_>>()),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(2 * s),
                    rows_per_image: Some(s),
                },
                wgpu::Extent3d { width: s, height: s, depth_or_array_layers: n },
            );
        }
    }
    texture
}

/// Format of the atlas of transfer-group sums: half floats, which every device filters, so the
/// second stage reads the coarse groups between their nodes with the sampler.
pub const PLANES_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The transfer groups of the three axes and the atlas their sums go to, between the two
/// stages of the propagation.
#[derive(Debug)]
pub struct TransferPlanes {
    /// The groups of all axes, a texel each in row 0: (cells | node grid << 16, first k, last
    /// k, the group's first column in the atlas), and in row 1: (its first sample in the
    /// family's P, its first column in [`Self::shares`], 0, 0). Like [`Self::lods`] a texture, not a storage buffer: lavapipe loads
    /// a storage buffer at a computed index lane by lane.
    pub table: wgpu::TextureView,
    /// The transfer lods of every k, a row per axis.
    pub lods: wgpu::TextureView,
    /// The plane's-edge factors and shares at every group sample ([`share_table`]).
    pub shares: wgpu::TextureView,
    /// The group sums, two 2D array textures per family: the groups' sample grids side by
    /// side, layer j the flux and Δ of receiving slice j, layer N + j its moments (with
    /// moments); together within [`BirsmSettings::propagation_atlas_size`]. Atlas 1 holds the
    /// odd walked groups, atlas 0 the others: a chained walker ([`walk_keys`]) reads the next
    /// group's sums from the one it does not write. Textures, not storage buffers: lavapipe
    /// loads a storage buffer at a per-invocation index lane by lane.
    pub atlases: [[wgpu::Texture; 2]; 6],
    /// Their views, written by the first stage.
    pub views: [[wgpu::TextureView; 2]; 6],
    /// Per family: [groups, first table entry, atlas 0's width, its height].
    pub families: [[u32; 4]; 6],
    /// Per family: its group samples P = Σ side² · N, an invocation each in the first stage.
    pub samples: [u32; 6],
    /// Per axis: the walker of each group `cs_walk` sums (the first ones), and its grid side.
    pub walks: [Vec<(WalkKey, u32)>; 3],
    /// Per family: the samples of the groups `cs_walk` sums, which `cs_groups` skips.
    pub walked: [u32; 6],
    /// Per axis: bit i set where its group i lies on nodes.
    pub nodes: [u32; 3],
}

/// The most transfers of a group `cs_walk` sums (propagate.wgsl `WALK_RING`).
pub const WALK_RING: u32 = 16;

/// The slice-image mips `cs_walk` can read: levels L … L + 5 (propagate.wgsl `WALK_LEVELS`).
pub const WALK_LEVELS: u32 = 6;

/// The opacity levels `cs_walk` can read (propagate.wgsl `WALK_DEPTHS`).
pub const WALK_DEPTHS: u32 = 8;

/// A `cs_walk` pipeline's specialisation (propagate.wgsl's `WALK_*` overrides): one transfer
/// group's place, transfers and reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct WalkKey {
    /// The group's index among its axis' groups.
    pub index: u32,
    /// Its first transfer a.
    pub first: u32,
    /// Its transfers K (≤ [`WALK_RING`]).
    pub transfers: u32,
    /// Whether it takes the own slice ([`BirsmSettings::own_slice`], a = 1).
    pub own: bool,
    /// Whether mip 0 has the grid's resolution, so that its reads at the texel centres are loads.
    pub exact: bool,
    /// The slice mips it reads (level L + mip), first and last.
    pub mips: [u32; 2],
    /// The opacity levels it reads, first and last (first > last: none).
    pub depths: [u32; 2],
    /// Whether the next group is walked too: its walker runs first, and this one adds its sums
    /// to its own ([`walk_keys`]).
    pub chain: bool,
    /// Whether its sums are the light volume (group 0 at the volume's texels, every group
    /// chained into it): it writes the volume, and `cs_collect` does not run.
    pub volume: bool,
}

/// The walker of group `index` of an axis' groups (of the transfer lods `lods`, slice images
/// from level `first_level` on, R >> L texels per side), or `None` where `cs_groups` sums it:
/// more transfers than [`WALK_RING`], or slice reads beyond L + [`WALK_LEVELS`] − 1 (levels
/// ⌊lod(k)⌋ … ⌊lod(k)⌋ + 3 of each transfer k, ⌊lod(1) − 1⌋ for the own slice, clamped to
/// L … the coarsest), or opacity reads beyond [`WALK_DEPTHS`] − 1. As propagate.wgsl computes
/// the same levels from the same lods.
pub fn walk_key(
    groups: &[TransferGroup],
    index: usize,
    lods: &[f32],
    first_level: u32,
    settings: &BirsmSettings,
) -> Option<WalkKey> {
    let g = groups[index];
    let max_level = settings.mip_levels() - 1;
    let floor = |lod: f32| lod.floor().max(0.0) as u32;
    let lod = |k: u32| lods[k as usize - 1];
    let own = g.first == 1 && settings.takes_own_slice();
    let first_lod = if own { lod(1) - 1.0 } else { lod(g.first) };
    let lo = slice_mip(first_lod, 0, first_level, max_level);
    let hi = slice_mip(lod(g.last), 3, first_level, max_level);
    let mut depths = [1, 0];
    if settings.occlusion {
        let opacity = super::opacity::opacity_resolution(settings);
        let (offset, levels) =
            ((settings.slice_resolution / opacity).trailing_zeros(), opacity.trailing_zeros() + 1);
        let mip = |d: u32| (floor(lod(d)).min(max_level).saturating_sub(offset)).min(levels - 1);
        let terms: Vec<u32> = (g.first.max(5)..=g.last).map(|k| mip(k - 2)).collect();
        if let (Some(&a), Some(&b)) = (terms.iter().min(), terms.iter().max()) {
            depths = [a, b];
        }
    }
    let transfers = g.last - g.first + 1;
    let exact = !g.nodes && settings.slice_resolution >> first_level == g.resolution;
    let fits =
        transfers <= WALK_RING && hi < WALK_LEVELS && (depths[0] > depths[1] || depths[1] < WALK_DEPTHS);
    fits.then_some(WalkKey {
        index: index as u32,
        first: g.first,
        transfers,
        own,
        exact,
        mips: [lo, hi],
        depths,
        chain: false,
        volume: false,
    })
}

/// The slice mip (level L + mip, L = `first_level`) that transfer lod `lod` reads for its level
/// ⌊lod⌋ + `plus`, clamped to L … `max_level` (as propagate.wgsl `level_weights`).
fn slice_mip(lod: f32, plus: u32, first_level: u32, max_level: u32) -> u32 {
    (lod.floor().max(0.0) as u32 + plus).clamp(first_level, max_level) - first_level
}

/// The walkers of an axis' groups (of the transfer lods `lods`, slice images from level
/// `first_level` on): [`walk_key`] of the first groups, as long as each has one (`cs_groups`
/// sums the rest), chained.
///
/// Chained: the walkers run from the last to the first, and each adds the next group's sums,
/// read bilinearly at its own samples and attenuated by its own optical depth Δ, to its sums
/// (propagate.wgsl `walk_store`; model: reference.rs `chain`). Group g + 1's grid is coarser by a
/// power of two, so its nodes are nodes of g's grid and its bilinear sum is reproduced exactly
/// between g's; `cs_collect` then reads group 0 only, instead of every group at every volume
/// texel (on `cornell`'s 32 transfers, four groups: the collection took about 5 ms, 1.5 for
/// group 0 alone, in a throwaway build), and where group 0 lies at the volume's texels and every
/// group is walked, group 0's walker writes the volume itself and there is no collection
/// ([`WalkKey::volume`]). What moves is where the
/// transmittance of the groups from 1 on is taken: exp(−Δ_g) at group g's samples, then
/// interpolated, where the collection interpolated Δ_g and took the exponential at each volume
/// texel. Group 0's, the nearest slices', is still taken at the volume's texels.
///
/// (A first version also let group 1's walker add group 0's part of the coarse mips, where
/// group 0 had no optical depth: exact while every level was piecewise bilinear between group
/// 1's nodes. The plane's-edge factors of each read (`super::level_read_factor`) are not, so
/// it is not done; with occlusion, transfer 5, which has optical depth, lies in group 0 anyway.)
pub fn walk_keys(
    groups: &[TransferGroup],
    lods: &[f32],
    first_level: u32,
    settings: &BirsmSettings,
) -> Vec<WalkKey> {
    let mut keys: Vec<WalkKey> =
        (0..groups.len()).map_while(|i| walk_key(groups, i, lods, first_level, settings)).collect();
    let chained = keys.len();
    for key in &mut keys[..chained.saturating_sub(1)] {
        key.chain = true;
    }
    if let Some(zero) = keys.first_mut() {
        zero.volume = chained == groups.len() && !groups[0].nodes;
    }
    keys
}

/// The groups of an axis that `cs_collect` finds in group 0's sums ([`walk_keys`]): the walked
/// ones, at least 1.
pub fn chained_groups(
    groups: &[TransferGroup],
    lods: &[f32],
    first_level: u32,
    settings: &BirsmSettings,
) -> usize {
    walk_keys(groups, lods, first_level, settings).len().max(1)
}

/// A `width × height × layers` atlas of group sums ([`PLANES_FORMAT`]) and its 2D-array view.
fn planes_texture(
    device: &wgpu::Device,
    label: &str,
    [width, height, layers]: [u32; 3],
) -> (wgpu::Texture, wgpu::TextureView) {
    let usage = wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING;
    let texture = crate::passes::texture_2d(device, label, (width, height), layers, PLANES_FORMAT, usage);
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some(&format!("{label}_view")),
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
    (texture, view)
}

impl TransferPlanes {
    /// Lays out and allocates the sums of `groups` (one list per axis, of the transfer lods
    /// `lods`) for `settings`, the slice images starting at level `first_level`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        settings: &BirsmSettings,
        first_level: u32,
        lods: &[Vec<f32>; 3],
        groups: &[Vec<TransferGroup>; 3],
    ) -> Self {
        let layers = settings.propagation_atlas_size()[2];
        let mut table: Vec<[[u32; 4]; 2]> = Vec::new();
        let mut families = [[0u32; 4]; 6];
        let mut samples = [0u32; 6];
        let mut walks: [Vec<(WalkKey, u32)>; 3] = Default::default();
        let mut walked = [0u32; 6];
        // Per family, the two atlases' width and height.
        let mut sizes = [[[1u32; 2]; 2]; 6];
        // The groups' first columns in the share table ([`share_table`], the same order).
        let mut columns = 0u32;
        for (a, axis) in groups.iter().enumerate() {
            let first_entry = table.len() as u32;
            let mut size = [[0u32; 2]; 2];
            let mut sample = 0u32;
            // The walked groups are the first ones (`cs_groups` starts after their samples).
            let keys = walk_keys(axis, &lods[a], first_level, settings);
            for (i, g) in axis.iter().enumerate() {
                if let Some(key) = keys.get(i) {
                    walks[a].push((*key, g.side()));
                    walked[2 * a] += g.side() * g.side() * settings.slices;
                }
                let atlas = &mut size[if i < keys.len() { i % 2 } else { 0 }];
                // x: cells, and 1 << 16 for a node grid; w: its column in its atlas.
                table.push([
                    [g.resolution | (g.nodes as u32) << 16, g.first, g.last, atlas[0]],
                    [sample, columns, 0, 0],
                ]);
                columns += g.side();
                atlas[0] += g.side();
                atlas[1] = atlas[1].max(g.side());
                sample += g.side() * g.side() * settings.slices;
            }
            let size = size.map(|s| s.map(|x| x.max(1)));
            sizes[2 * a] = size;
            sizes[2 * a + 1] = size;
            let [width, height] = size[0];
            // Both families of an axis share its table entries.
            families[2 * a] = [axis.len() as u32, first_entry, width, height];
            families[2 * a + 1] = families[2 * a];
            samples[2 * a] = sample;
            samples[2 * a + 1] = sample;
            walked[2 * a + 1] = walked[2 * a];
        }
        let texels: Vec<[u32; 4]> = table.iter().map(|e| e[0]).chain(table.iter().map(|e| e[1])).collect();
        let table = crate::passes::data_texture(
            device,
            queue,
            "birsm_propagate_groups",
            wgpu::TextureFormat::Rgba32Uint,
            [table.len() as u32, 2],
            bytemuck::cast_slice(&texels),
        );
        let (width, height, values) = share_table(settings, first_level, lods, groups);
        let shares = crate::passes::data_texture(
            device,
            queue,
            "birsm_propagate_shares",
            wgpu::TextureFormat::R32Float,
            [width, height],
            bytemuck::cast_slice(&values),
        );
        let lods: Vec<f32> = lods.concat();
        let lods = crate::passes::data_texture(
            device,
            queue,
            "birsm_propagate_lods",
            wgpu::TextureFormat::R32Float,
            [settings.transfers, 3],
            bytemuck::cast_slice(&lods),
        );
        let atlas = |f: usize, i: usize| {
            let label = format!("birsm_propagate_planes_{}_{i}", FAMILY_NAMES[f]);
            planes_texture(device, &label, [sizes[f][i][0], sizes[f][i][1], layers])
        };
        let made: [[_; 2]; 6] = std::array::from_fn(|f| [atlas(f, 0), atlas(f, 1)]);
        let views = std::array::from_fn(|f| [made[f][0].1.clone(), made[f][1].1.clone()]);
        let atlases = made.map(|[(a, _), (b, _)]| [a, b]);
        let nodes =
            std::array::from_fn(|a| groups[a].iter().enumerate().map(|(i, g)| (g.nodes as u32) << i).sum());
        Self { table, lods, shares, atlases, views, families, samples, walks, walked, nodes }
    }
}

/// The plane's-edge terms of the kernel's reads at every group sample, computed once per light
/// volume instead of by every invocation (propagate.wgsl `fill_factors`, `blend_correction`;
/// model: reference.rs `kernel_spread`). Each term is a product of one factor per axis, so the
/// table holds a column per sample coordinate of every group (the axes' groups in order; a
/// group's first column is its table entry's `first.y`), read at the sample's u and v columns:
/// - rows 3k + i, k = 0 … T (k = 0: the own slice, lod(1) − 1), i = 0 … 2: the share of component
///   i's own width, level ⌊lod(k)⌋ + i + frac (`super::plane_share`);
/// - rows 3(T + 1) + 2l and + 1, l = 0 … ⌊max lod⌋ + 3: level l's read factor
///   (`super::level_read_factor`) and its share.
///
/// Returns width, height and the row-major values. Before, every invocation computed these
/// from B-splines, 6 per transfer: the propagation grew with T (12.4 → 23.4 ms from T = 4 to 32
/// on `cornell`, docs/bench.md).
pub fn share_table(
    settings: &BirsmSettings,
    first_level: u32,
    lods: &[Vec<f32>; 3],
    groups: &[Vec<TransferGroup>; 3],
) -> (u32, u32, Vec<f32>) {
    let resolution = settings.slice_resolution as f32;
    let max_level = (settings.mip_levels() - 1) as f32;
    let transfers = settings.transfers as usize;
    let lod = |a: usize, k: usize| if k == 0 { lods[a][0] - 1.0 } else { lods[a][k - 1] };
    let top = (0..3)
        .flat_map(|a| (0..=transfers).map(move |k| (a, k)))
        .map(|(a, k)| lod(a, k).floor().max(0.0) as usize)
        .max()
        .unwrap_or(0);
    let levels = top + 4;
    let height = 3 * (transfers + 1) + 2 * levels;
    let mut columns: Vec<Vec<f32>> = Vec::new();
    for (a, axis) in groups.iter().enumerate() {
        for g in axis {
            for c in 0..g.side() as usize {
                let x = g.sample(c);
                let mut column = Vec::with_capacity(height);
                for k in 0..=transfers {
                    let (lod, base) = (lod(a, k), lod(a, k).floor().max(0.0));
                    let frac = lod - lod.floor();
                    for i in 0..3 {
                        let w = super::LEVEL_SPREAD * (base + i as f32 + frac).exp2() / resolution;
                        column.push(super::plane_share(x, w));
                    }
                }
                for l in 0..levels {
                    let l = l as f32;
                    column.push(super::level_read_factor(l, resolution, first_level as f32, max_level, x));
                    column.push(super::plane_share(x, super::LEVEL_SPREAD * l.exp2() / resolution));
                }
                columns.push(column);
            }
        }
    }
    let width = columns.len().max(1);
    let mut values = vec![0.0f32; width * height];
    for (c, column) in columns.iter().enumerate() {
        for (r, value) in column.iter().enumerate() {
            values[r * width + c] = *value;
        }
    }
    (width as u32, height as u32, values)
}

/// Mirror of WGSL `PropagateParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PropagateParams {
    /// Axis a of the family.
    pub axis: u32,
    /// 1 = the family travels along −a.
    pub negative: u32,
    /// Slices N.
    pub slices: u32,
    /// Transfers T.
    pub transfers: u32,
    /// R, V, mip levels, and the samples of the walked groups, which `cs_groups` skips
    /// ([`TransferPlanes::walked`]).
    pub sizes: [u32; 4],
    /// Opacity: resolution R_o, level offset log2(R / R_o), its levels.
    pub opacity: [u32; 4],
    /// Transfer groups, first table entry, atlas width and height
    /// ([`TransferPlanes::families`]).
    pub groups: [u32; 4],
    /// The slice images: their first level L, its resolution R >> L ([`SliceImages`]); the
    /// family's group samples P ([`TransferPlanes::samples`]); 1 with
    /// [`BirsmSettings::own_slice`].
    pub images: [u32; 4],
}

/// The most specialised pipelines [`PropagatePass`] keeps for reuse (a light volume of the default
/// makes about a dozen).
const SPECIAL_CACHE: usize = 64;

/// The pipelines specialised to one light volume's transfer groups ([`PropagatePass::pipelines`]).
#[derive(Debug)]
pub struct Specialised {
    /// Per axis, per group `cs_walk` sums: its pipeline and grid side.
    pub walks: [Vec<(wgpu::ComputePipeline, u32)>; 3],
    /// Per axis: `cs_collect` for its groups.
    pub collect: [wgpu::ComputePipeline; 3],
}

/// What a specialised pipeline is made for: a walker, or the collection of an axis' groups
/// (their count and the bit mask of those on nodes); and the variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum SpecialKey {
    Walk(WalkKey),
    /// Groups, the mask of those on nodes, the chained ones.
    Collect(u32, u32, u32),
}

/// The propagation pipelines.
#[derive(Debug)]
pub struct PropagatePass {
    /// Stage 1 (group sums), index 2 · directional + occlusion: each combination its own.
    groups: [wgpu::ComputePipeline; 4],
    /// The module of all three stages.
    module: wgpu::ShaderModule,
    /// Stage 1 by walkers (`cs_walk`), a pipeline per [`WalkKey`] and variant, and stage 2 per
    /// axis' groups and variant: made when a light volume first needs them.
    special: std::sync::Mutex<std::collections::HashMap<(SpecialKey, usize), wgpu::ComputePipeline>>,
    /// Layout: slices, lods, params, volume.
    pub layout: wgpu::BindGroupLayout,
    /// What a stage does not use in place of the planes: the other binding must hold a texture,
    /// and one texture cannot be bound for writing and reading at once.
    unused_write: wgpu::TextureView,
    /// Bilinear within a level (the level is chosen exactly), clamp-to-edge.
    sampler: wgpu::Sampler,
}

impl PropagatePass {
    /// The WGSL.
    pub fn source() -> String {
        shaders::compose(&[shaders::PLANE_SHARE, include_str!("propagate.wgsl")])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_propagate_layout"),
            entries: &[
                crate::passes::texture_entry_dim(0, compute, wgpu::TextureViewDimension::D2Array, true),
                crate::passes::texture_entry_dim(1, compute, wgpu::TextureViewDimension::D2, false),
                params_entry(2, compute),
                crate::passes::storage_texture_entry(3, wgpu::TextureViewDimension::D3),
                crate::passes::texture_entry_dim(4, compute, wgpu::TextureViewDimension::D2Array, true),
                crate::passes::storage_texture_entry(5, wgpu::TextureViewDimension::D3),
                crate::passes::texture_entry_dim(6, compute, wgpu::TextureViewDimension::D2Array, true),
                crate::passes::uint_texture_entry(7, compute),
                wgpu::BindGroupLayoutEntry {
                    binding: 8,
                    visibility: compute,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format: PLANES_FORMAT,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                    },
                    count: None,
                },
                crate::passes::texture_entry_dim(9, compute, wgpu::TextureViewDimension::D2Array, true),
                crate::passes::sampler_entry(10, compute),
                crate::passes::texture_entry_dim(11, compute, wgpu::TextureViewDimension::D2, false),
            ],
        });
        let unused_write = planes_texture(device, "birsm_propagate_planes_unused_write", [1, 1, 1]).1;
        let module = shaders::module(device, "birsm_propagate_shader", Self::source());
        let pipelines = |module: &wgpu::ShaderModule, entry: &str| -> [wgpu::ComputePipeline; 4] {
            std::array::from_fn(|i| {
                let (directional, occlusion) = (i / 2 == 1, i % 2 == 1);
                let constants =
                    [("DIRECTIONAL", directional as u32 as f64), ("OCCLUSION", occlusion as u32 as f64)];
                let label =
                    format!("birsm_propagate_{entry}_directional_{directional}_occlusion_{occlusion}");
                crate::passes::compute_pipeline_with(device, &label, module, entry, &[&layout], &constants)
            })
        };
        Self {
            groups: pipelines(&module, "cs_groups"),
            special: Default::default(),
            module,
            layout,
            unused_write,
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("birsm_propagate_slice_sampler"),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Nearest,
                ..Default::default()
            }),
        }
    }

    /// Bind groups of family `f`: for the first stage writing atlas 0 (reading atlas 1, the
    /// chained walkers' next group) and writing atlas 1 (reading atlas 0), and for the second
    /// (reading atlas 0).
    #[allow(clippy::too_many_arguments)]
    pub fn bind(
        &self,
        device: &wgpu::Device,
        slices: &SliceImages,
        params: &wgpu::Buffer,
        out: &LightVolume,
        opacity: &OpacityTextures,
        planes: &TransferPlanes,
        f: usize,
    ) -> [wgpu::BindGroup; 3] {
        let stage = |stage: usize, write: &wgpu::TextureView, read: &wgpu::TextureView| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(&format!("birsm_propagate_bind_group_{}_stage_{stage}", FAMILY_NAMES[f])),
                layout: &self.layout,
                entries: &[
                    view_entry(0, &slices.flux.views[f]),
                    view_entry(1, &planes.lods),
                    buffer_entry(2, params),
                    view_entry(3, &out.views[f]),
                    view_entry(4, &slices.moments.views[f]),
                    view_entry(5, &out.moment_views[f]),
                    view_entry(6, &opacity.family_views[f]),
                    view_entry(7, &planes.table),
                    view_entry(8, write),
                    view_entry(9, read),
                    wgpu::BindGroupEntry {
                        binding: 10,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                    view_entry(11, &planes.shares),
                ],
            })
        };
        let [even, odd] = &planes.views[f];
        [stage(1, even, odd), stage(1, odd, even), stage(2, &self.unused_write, even)]
    }

    /// The pipelines specialised to `planes` for the variant `directional`, `occlusion`, each
    /// made once per key and variant.
    pub fn pipelines(
        &self,
        device: &wgpu::Device,
        planes: &TransferPlanes,
        directional: bool,
        occlusion: bool,
    ) -> Specialised {
        let variant = 2 * directional as usize + occlusion as usize;
        let mut cache = self.special.lock().unwrap_or_else(|e| e.into_inner());
        // Bounded: a session that visits many scenes and settings starts over (the light
        // volumes in use hold their own handles).
        if cache.len() > SPECIAL_CACHE {
            cache.clear();
        }
        let flag = |b: bool| b as u32 as f64;
        let mut get = |key: SpecialKey| {
            cache
                .entry((key, variant))
                .or_insert_with(|| {
                    let mut constants =
                        vec![("DIRECTIONAL", flag(directional)), ("OCCLUSION", flag(occlusion))];
                    let (entry, label) = match key {
                        SpecialKey::Walk(k) => {
                            constants.extend([
                                ("WALK_INDEX", k.index as f64),
                                ("WALK_FIRST", k.first as f64),
                                ("WALK_TRANSFERS", k.transfers as f64),
                                ("WALK_OWN", flag(k.own)),
                                ("WALK_EXACT", flag(k.exact)),
                                ("WALK_MIP_LO", k.mips[0] as f64),
                                ("WALK_MIP_HI", k.mips[1] as f64),
                                ("WALK_DEPTH_LO", k.depths[0] as f64),
                                ("WALK_DEPTH_HI", k.depths[1] as f64),
                                ("WALK_CHAIN", flag(k.chain)),
                                ("WALK_VOLUME", flag(k.volume)),
                            ]);
                            ("cs_walk", format!("birsm_propagate_walk_{}_{}_{variant}", k.first, k.transfers))
                        }
                        SpecialKey::Collect(groups, nodes, chained) => {
                            constants.extend([
                                ("COLLECT_GROUPS", groups as f64),
                                ("COLLECT_NODES", nodes as f64),
                                ("COLLECT_CHAINED", chained as f64),
                            ]);
                            let label =
                                format!("birsm_propagate_collect_{groups}_{nodes}_{chained}_{variant}");
                            ("cs_collect", label)
                        }
                    };
                    let layouts = [&self.layout];
                    crate::passes::compute_pipeline_with(
                        device,
                        &label,
                        &self.module,
                        entry,
                        &layouts,
                        &constants,
                    )
                })
                .clone()
        };
        let walks = std::array::from_fn(|a| {
            planes.walks[a].iter().map(|(key, side)| (get(SpecialKey::Walk(*key)), *side)).collect()
        });
        let collect = std::array::from_fn(|a| {
            // The walked groups are chained into group 0 (`chained_groups`).
            let chained = planes.walks[a].len().max(1) as u32;
            get(SpecialKey::Collect(planes.families[2 * a][0], planes.nodes[a], chained))
        });
        Specialised { walks, collect }
    }

    /// Records the transfer of all six families, with moments and occlusion as asked: the group
    /// sums, then their collection into the volume.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        out: &LightVolume,
        planes: &TransferPlanes,
        groups: &[[wgpu::BindGroup; 3]; 6],
        special: &Specialised,
        directional: bool,
        occlusion: bool,
    ) {
        let variant = 2 * directional as usize + occlusion as usize;
        let work: Vec<_> = groups
            .iter()
            .zip(planes.samples.iter().zip(&planes.walked))
            .filter(|(_, (samples, walked))| samples > walked)
            .map(|(g, (samples, walked))| {
                // One invocation per group sample after the walked ones, in rows of at most
                // 65535 workgroups.
                let workgroups = (samples - walked).div_ceil(64);
                let x = workgroups.min(65535);
                (&g[0], [x, workgroups.div_ceil(x), 1])
            })
            .collect();
        if !work.is_empty() {
            dispatch(encoder, "birsm_propagate_groups_pass", &self.groups[variant], &work);
        }
        // Each walker over both families of its axis, the last group first (a chained walker
        // reads the next group's sums), group i writing atlas i mod 2.
        let work: Vec<_> = special
            .walks
            .iter()
            .enumerate()
            .flat_map(|(a, axis)| {
                axis.iter()
                    .enumerate()
                    .rev()
                    .flat_map(move |(i, w)| [(2 * a, i % 2, w), (2 * a + 1, i % 2, w)])
            })
            .collect();
        if !work.is_empty() {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("birsm_propagate_walk_pass"),
                timestamp_writes: None,
            });
            for (f, atlas, (pipeline, side)) in work {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &groups[f][atlas], &[]);
                pass.dispatch_workgroups((side * side).div_ceil(8), 1, 1);
            }
        }
        let v = out.resolution.div_ceil(8);
        let n = out.slices;
        // The axes whose walker 0 wrote the volume need no collection.
        let collected: Vec<_> = groups
            .iter()
            .enumerate()
            .filter(|(f, _)| !planes.walks[f / 2].first().is_some_and(|(key, _)| key.volume))
            .collect();
        if collected.is_empty() {
            return;
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("birsm_propagate_collect_pass"),
            timestamp_writes: None,
        });
        for (f, g) in collected {
            pass.set_pipeline(&special.collect[f / 2]);
            pass.set_bind_group(0, &g[2], &[]);
            pass.dispatch_workgroups(v, v, n);
        }
    }
}
