//! `birsm`: Bilinear Interpolated Reflective Shadow Maps, the method of the thesis ("Real-time
//! indirect lighting", Yıldız Technical University 2011, chapter 3), as docs/birsm.md makes
//! it precise. Per frame (steps 1–4 skipped while the light and settings are unchanged):
//!
//! 1. **RSM** (thesis §3.1): shared with `rsm`, [`crate::passes::rsm`].
//! 2. **Injection** (thesis §3.3, eqs. 3.3–3.5): the scene's padded box is mapped to \[0,1\]³
//!    ([`SceneVolume`]) and each axis is cut into N world-fixed slices. Every lit RSM texel adds
//!    its flux to slice `floor(p_a·N)` of the families of its normal: `weighted` shares n_a² to
//!    family sign(n_a)·a (six families ±X, ±Y, ±Z), `dominant` (the thesis) gives all of it to the
//!    axis of the largest |n_a|. [`crate::techniques::birsm::inject`].
//! 3. **Mips** (thesis §3.4): a full chain per slice image, each texel's light split linearly
//!    between the two coarser texels nearest to it (which keeps each level's centroid) and
//!    scaled by the share of it that the coarser level's spread keeps in the plane ([`MIP_TAPS`],
//!    [`mip_child_weight`]; docs/birsm.md "The plane's edges"). [`crate::techniques::birsm::mips`].
//! 4. **Propagation transfer** (thesis eqs. 3.1–3.2): slice j of family +a receives
//!    `Σ_{k=1..T} spread(j−k, k)`: source slice j−k read at a fractional mip level chosen from
//!    the distance k·Δ, two neighbouring levels bilinearly upsampled and blended. The level is
//!    derived from the diffuse-emitter kernel (see [`transfer_lod`]). [`crate::techniques::birsm::propagate`].
//!    With [`BirsmSettings::directional`] the slices also carry the moments of their light's
//!    source positions, spread by the same kernel; with [`BirsmSettings::occlusion`] each
//!    transfer is attenuated by the scene's [`opacity`] between its slices.
//! 5. **Ambient cube** (with directional transfer): per cell of an N³ world grid, the
//!    irradiance of the six axis normals, each family weighted by [`directional_weight`].
//!    [`crate::techniques::birsm::birsm_cube`].
//! 6. **Gather** (thesis §3.6, eq. 3.6): per camera pixel, reads of the six family volumes
//!    weighted by max(0, −n·dir_f) (the thesis) or (1 − n·dir_f)/2 ([`Receiver`]), or with
//!    directional transfer of the ambient cube weighted n_a², times albedo/π (tricubic B-spline
//!    by default, trilinear as in the thesis: [`VolumeFilter`]). [`crate::techniques::birsm::birsm_gather`].
//! 7. **Bounces** (with [`BirsmSettings::bounces`] > 1; the thesis' future work): the light of
//!    bounce b, reflected by samples of the scene's surfaces, is injected and propagated again
//!    (steps 2–5 on a coarser volume) as the source of bounce b + 1; the gather reads the sum.
//!    [`bounce`](mod@bounce).
//!
//! [`reference`](mod@reference) is the same computation in plain Rust, the shaders' golden model.
//!
//! The thesis packed its 96 slice images into 8 render targets of 16 tiles and then into one 3D
//! texture (its §3.5, Fig. 3.9) because a 2011 GPU wrote at most 8 targets per pass and had no
//! compute shaders. Here injection scatters with integer atomics, mips and propagation are compute
//! passes, and the propagation writes each family's 3D texture directly as a storage texture. The
//! propagation reads the slices with the sampler's bilinear filter, clamped to the edge, and
//! weighs each read by the share of its spread that the plane holds ([`level_read_factor`]); the gather uses hardware trilinear sampling
//! (one sample instead of eight loads per family: the gather cost 78 → 43 ms at 1280×720 here).
//! The data layout (2D array per family, 3D volume per family) could be fed by fragment passes
//! on a downlevel device that lacks compute.

pub mod birsm_cube;
pub mod birsm_gather;
pub mod bounce;
pub mod gpu;
pub mod inject;
pub mod mips;
pub mod opacity;
pub mod propagate;
pub mod reference;
use crate::error::{Error, Result};
use crate::scene::Aabb;
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// How an RSM texel's flux is split among the slice families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Injection {
    /// Shares n_a² (summing to 1) to the family sign(n_a)·a of every axis a.
    #[default]
    Weighted,
    /// All flux to the axis of the largest |n_a| (the thesis).
    Dominant,
}

crate::ranges::serde_from_str!(Injection, "injection");

/// How much of a family's light a surface receives, by its normal n and the family's direction d.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Receiver {
    /// `max(0, −n·d)` (thesis eq. 3.6): a family's light is a beam along its axis. A floor then
    /// gets nothing from the walls beside it (their light travels along x or z).
    Cosine,
    /// `(1 − n·d)/2`: the irradiance of a plane tilted against a uniform hemisphere of light,
    /// which is what a family's light looks like near the diffuse surfaces that emitted it:
    /// 1 facing the flow, ½ side-on, 0 facing away. The default.
    #[default]
    Hemisphere,
}

crate::ranges::serde_from_str!(Receiver, "receiver weight");

/// How the gather reconstructs the light volume between its texels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VolumeFilter {
    /// Trilinear (the thesis' interpolation between neighbouring slices, eq. 3.6): continuous,
    /// but its slope jumps at every texel and slice centre, which the eye sees as bands (Mach
    /// bands) fixed in the world.
    Trilinear,
    /// Tricubic B-spline: continuous first and second derivatives, so no bands. It smooths as
    /// well as interpolates (a texel's value is spread over ±2 texels with weights 1/6, 2/3,
    /// 1/6 at the texel centres); read with eight trilinear fetches per volume (Sigg & Hadwiger,
    /// "Fast third-order texture filtering", GPU Gems 2, ch. 20). With directional transfer the
    /// ambient cube's dominant axis is read with the B-spline across the axis and linearly along
    /// it (four fetches; along a surface's normal nothing from behind it), its other axes
    /// trilinearly (the cubic part fading out where two axes weigh nearly the same;
    /// shaders/ambient_cube.wgsl `cube_irradiance_cubic`). The default.
    #[default]
    Cubic,
}

crate::ranges::serde_from_str!(VolumeFilter, "volume filter");

impl std::fmt::Display for VolumeFilter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            VolumeFilter::Trilinear => "trilinear",
            VolumeFilter::Cubic => "cubic",
        })
    }
}

/// At what resolution the gather reads the light volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GatherResolution {
    /// Every pixel (the thesis).
    Full,
    /// One pixel of every 2 × 2 block, then a depth- and normal-aware upsample at every pixel
    /// (`birsm_gather.wgsl` `fs_upsample`): the indirect light is smooth, so a quarter of the
    /// reads give nearly the same image; surfaces are kept apart by the plane and normal of each
    /// sample, and the albedo is applied at full resolution. The default.
    #[default]
    Half,
}

crate::ranges::serde_from_str!(GatherResolution, "gather resolution");

impl std::fmt::Display for GatherResolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            GatherResolution::Full => "full",
            GatherResolution::Half => "half",
        })
    }
}

/// Named settings bundles (docs/birsm.md, "Where we differ from the thesis").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// Weighted six-family injection, hemisphere receivers, gather on all pixels, 32 slices of
    /// 128², 32 transfers, directional transfer and occlusion, tricubic gather.
    Default,
    /// The thesis: dominant-axis injection, shadowed pixels only, 32 slices of 256², 12
    /// transfers, RSM 512².
    Thesis,
}

crate::ranges::serde_from_str!(Preset, "preset");

/// Settings of the `birsm` technique.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BirsmSettings {
    /// Slices per axis, N. Default 32 (the thesis'); range 8..=128.
    pub slices: u32,
    /// Transfers T: how many slices light travels. Default 32, all of the default's 32 slices
    /// (the thesis used 12): measured against Mitsuba with directional transfer and occlusion on
    /// `cornell`, `room` and a validation scene of our own (`tools/testdata/scenes/
    /// partition.toml`), 32 beats 24 on all three (indirect rel. RMSE 0.44 → 0.35, 1.05 → 0.67,
    /// 1.11 → 0.85; docs/birsm.md). Without the two, 24 was the best compromise: more transfers
    /// washed the colour bleeding out. Range 1..=N.
    pub transfers: u32,
    /// Slice image resolution R (R × R texels per slice, a power of two). Default 128;
    /// range 16..=512, and the injection buffers must fit the device's storage-buffer limit.
    pub slice_resolution: u32,
    /// Injection mode. Default [`Injection::Weighted`].
    pub injection: Injection,
    /// Receiver weighting in the gather. Default [`Receiver::Hemisphere`]; the thesis preset
    /// uses [`Receiver::Cosine`].
    pub receiver: Receiver,
    /// Scale of the indirect light (1 = physical). Default 1; range [0, 100].
    pub intensity: f32,
    /// Reconstruction of the light volume in the gather. Default [`VolumeFilter::Cubic`]; the
    /// thesis preset uses [`VolumeFilter::Trilinear`].
    pub filter: VolumeFilter,
    /// Where the light came from: the slices also carry the flux-weighted first and second
    /// moments of the source positions, propagated with the same kernel, and each family is
    /// weighted by the cosines towards its mean source, blended with the [`Receiver`] weight by
    /// how spread the sources are ([`directional_weight`]; within a few slices of the mean
    /// source, for receivers across the axis, the expected positive part of the sources' offset,
    /// [`near_source_weight`]), into an ambient cube that the gather reads. Default on; the
    /// thesis preset has it off.
    pub directional: bool,
    /// Blocking of propagated light: every transfer is attenuated by the transmittance of the
    /// scene's triangles between source and receiver slice ([`opacity`]). Default on; the thesis
    /// preset has it off.
    pub occlusion: bool,
    /// RSM texels merged per side before injection, B: with 2, each 2 × 2 block of RSM texels
    /// that lies on one surface (within two texels of the finest slice level the propagation
    /// tells apart, [`merge_cells`]; normals within 8°) is injected as
    /// one VPL, its flux at the luminance-weighted mean position and normal, and blocks across
    /// an edge texel by texel, blended between so that a moving light does not make them jump
    /// (`techniques/birsm/inject/reduce.wgsl`): the scatter handles up to a quarter as many VPLs.
    /// With 4 the same is done again to the merged VPLs' 2 × 2 blocks, which fall back to those
    /// VPLs where they do not lie on one surface: up to a sixteenth. Default 4 (measured against
    /// 2 and 1 in docs/birsm.md); 1 (texel by texel), 2 or 4; the thesis preset uses 1.
    pub rsm_block: u32,
    /// The gather's resolution. Default [`GatherResolution::Half`]; the thesis preset uses
    /// [`GatherResolution::Full`].
    pub gather: GatherResolution,
    /// How far in front of its surface a receiver reads the light volume, in cells along its
    /// normal. A surface lies between cells: the cells behind it hold the light of what is behind
    /// it (a solid's inside, a wall's far side, its own light splatted to both neighbouring
    /// slices), which a read at the surface averages in — a block's foot beside a lit floor got
    /// half the light. One cell is the smallest offset at which the cells wholly behind the
    /// surface weigh at most 1/24 of the tricubic B-spline's read (its weight beyond one cell
    /// from its centre) and nothing of the trilinear one's. Default 1; the thesis preset reads
    /// at the surface, 0; range 0..=2. Measured in docs/birsm.md ("Reading in front of the
    /// surface").
    pub lookup_offset: f32,
    /// Own-slice light: a receiving slice also takes half of its own slice's light (transfer
    /// k = 0). Injection splats each source linearly over the two slice centres nearest to it,
    /// so half of what a slice holds lies upstream of its centre, from 0 to 1 slice away: it is
    /// spread by the kernel of half a slice (lod(1) − 1, one level finer than transfer 1's),
    /// weighted [`reference::OWN_SLICE_WEIGHT`] = ½. Without it no receiver takes the light of
    /// its own slice: the light of a lit floor reaches a block's foot beside it only from the
    /// slice below. (Read unspread, as first built, single RSM texels crossing the window's
    /// edge in `room` made a pixel nearby jump by 0.30 of the image maximum at a 0.5° light move.)
    /// Default on; the thesis (transfers k = 1 … T) off. Measured in docs/birsm.md ("The own
    /// slice").
    pub own_slice: bool,
    /// Bounces B of indirect light: with B > 1 the light that bounce b brings to the scene's
    /// surfaces is reflected (albedo/π) from a fixed set of surface samples ([`bounce`]) and
    /// propagated again as the source of bounce b + 1; the gather reads the sum. Needs
    /// [`BirsmSettings::directional`] (the ambient cube). Default 1: what the thesis, RSM and LPV
    /// compute; 2 came within 0.358 / 0.469 of the full light of Mitsuba on `cornell` / `room`
    /// (one bounce 0.606 / 0.793) for 3–8 % more frame time (docs/birsm.md, "More than one
    /// bounce"). Range 1..=4.
    pub bounces: u32,
    /// Near field from the RSM, K: the light volume leaves out its own slice and transfers
    /// k < K, and the gather takes their light from the RSM's VPLs instead — each with the exact
    /// point-to-point kernel (the RSM gather's) times the share of its light the volume's
    /// transfers ≥ K leave out at that receiver (`birsm_gather/near.wgsl`), sampled over a disc
    /// of [`Self::near_radius`] around the receiver's projection into the RSM. The near light
    /// is where the volume errs most (a 32³ grid resolves a corner's light within a slice only
    /// in part), and there it is exact but for visibility. Default 0 (off): it costs the gather
    /// [`Self::near_samples`] RSM reads a pixel per light view; measured in docs/birsm.md ("The
    /// near field from the RSM"). K = 2 with 64 samples measured best; K = 1 with 16 samples is
    /// the cheap setting (a smaller disc, better than the default on every scene measured).
    /// Range 0..=8 and at most T; needs directional transfer and one bounce.
    pub near_field: u32,
    /// VPLs the near field samples per pixel and light view (a spiral rotated per pixel, denser
    /// near the receiver's projection; each sample gives at most its surface's radiosity).
    /// Default 64; range 1..=1024.
    pub near_samples: u32,
    /// With the near field at half resolution ([`GatherResolution::Half`]): average each
    /// sample's near-field light with its 3 × 3 neighbours' on the same surface before the
    /// upsample (`birsm_gather.wgsl` `fs_near_denoise`), so that the nine turns of the sampling
    /// pattern there count as nine times the samples; the ambient cube's light is not averaged.
    /// Default on; a setting of the gather (switching it keeps the light volume). Measured in
    /// docs/birsm.md ("The near field's denoise").
    pub near_denoise: bool,
}

impl Default for BirsmSettings {
    fn default() -> Self {
        Self {
            slices: 32,
            transfers: 32,
            slice_resolution: 128,
            injection: Injection::Weighted,
            receiver: Receiver::Hemisphere,
            intensity: 1.0,
            filter: VolumeFilter::Cubic,
            directional: true,
            occlusion: true,
            rsm_block: 4,
            gather: GatherResolution::Half,
            lookup_offset: 1.0,
            own_slice: true,
            bounces: 1,
            near_field: 0,
            near_samples: 64,
            near_denoise: true,
        }
    }
}

impl BirsmSettings {
    /// The settings the light volume depends on: all but the gather's [`VolumeFilter`],
    /// [`GatherResolution`] and [`BirsmSettings::near_denoise`], and its
    /// [`BirsmSettings::lookup_offset`] where there is one bounce
    /// (the bounces after the first read their sources' light with it), so that switching them
    /// keeps the volume (and the static-light cache).
    pub fn light_part(&self) -> BirsmSettings {
        let lookup_offset = if self.bounces > 1 { self.lookup_offset } else { Self::default().lookup_offset };
        BirsmSettings {
            filter: VolumeFilter::default(),
            gather: GatherResolution::default(),
            lookup_offset,
            near_denoise: Self::default().near_denoise,
            ..self.clone()
        }
    }

    /// Whether the propagation adds the own slice's light: [`Self::own_slice`] where the near
    /// field does not take it.
    pub fn takes_own_slice(&self) -> bool {
        self.own_slice && self.near_field == 0
    }

    /// The first transfer k the light volume sums: 1, or [`Self::near_field`] where the gather
    /// takes the nearer ones from the RSM.
    pub fn first_transfer(&self) -> u32 {
        self.near_field.max(1)
    }

    /// The radius of the near field's sampling disc, in cells: as far sideways as the left-out
    /// transfers reach (6 · [`KERNEL_WIDTH_PER_DISTANCE`] per slice of distance, the own slice's
    /// half a slice), plus the three slices of the share's B-spline support.
    pub fn near_radius(&self) -> f32 {
        6.0 * KERNEL_WIDTH_PER_DISTANCE * (self.near_field as f32 - 1.0).max(0.5) + 3.0
    }

    /// The light volume's in-plane resolution: one texel per slice thickness, N (the transfer
    /// of even k = 1 spreads over about a slice, docs/birsm.md step 4), at most R. Measured: twice as many
    /// texels changed the indirect error on `cornell` by 0.6 % and cost 3.5× the propagation.
    pub fn volume_resolution(&self) -> u32 {
        self.slices.min(self.slice_resolution)
    }

    /// Mip levels of a slice image, down to 1 × 1.
    pub fn mip_levels(&self) -> u32 {
        self.slice_resolution.trailing_zeros() + 1
    }

    /// u32 words per slice texel in the injection buffers: RGB flux, and with
    /// [`BirsmSettings::directional`] the three first moments and the in-plane second moment.
    pub fn injection_words(&self) -> u32 {
        if self.directional {
            7
        } else {
            3
        }
    }

    /// An upper bound on the bytes of one axis's injection buffer (both signs,
    /// [`Self::injection_words`] u32 each): R² texels a slice; the buffer allocated has the
    /// texels of [`injection_level`], a quarter as many per level.
    pub fn injection_buffer_bytes(&self) -> u64 {
        2 * self.slices as u64 * (self.slice_resolution as u64).pow(2) * self.injection_words() as u64 * 4
    }

    /// An upper bound on the size of one family's atlas of transfer-group sums
    /// (`techniques/birsm/propagate` `TransferPlanes`), texels wide, high and layers: the
    /// groups side by side, the volume's V per side and one node grid of c + 1 for every power
    /// of two c below V; a layer per slice, twice as many with moments.
    pub fn propagation_atlas_size(&self) -> [u32; 3] {
        let v = self.volume_resolution();
        let width = v + (0..v.ilog2() + 1).map(|i| 1u32 << i).filter(|c| *c < v).map(|c| c + 1).sum::<u32>();
        [width, v, self.slices * if self.directional { 2 } else { 1 }]
    }

    /// Checks the ranges and the device's limits.
    pub fn validate(&self, limits: &wgpu::Limits) -> Result<()> {
        use crate::ranges::*;
        let bad = |m: String| Err(Error::InvalidSettings(m));
        if !BIRSM_SLICES.contains(&self.slices) {
            return bad(format!("BIRSM slices {} is not in {}", self.slices, text(&BIRSM_SLICES)));
        }
        if !(1..=self.slices).contains(&self.transfers) {
            return bad(format!(
                "BIRSM transfers {} is not in 1..={} (the slice count)",
                self.transfers, self.slices
            ));
        }
        let r = self.slice_resolution;
        if !BIRSM_SLICE_RESOLUTION.contains(&r) || !r.is_power_of_two() {
            return bad(format!(
                "BIRSM slice resolution {r} is not a power of two in {}",
                text(&BIRSM_SLICE_RESOLUTION)
            ));
        }
        if !BIRSM_RSM_BLOCK.contains(&self.rsm_block) || !self.rsm_block.is_power_of_two() {
            return bad(format!(
                "BIRSM RSM block {} is not a power of two in {}",
                self.rsm_block,
                text(&BIRSM_RSM_BLOCK)
            ));
        }
        if !BIRSM_BOUNCES.contains(&self.bounces) {
            return bad(format!("BIRSM bounces {} is not in {}", self.bounces, text(&BIRSM_BOUNCES)));
        }
        if self.bounces > 1 && !self.directional {
            return bad(format!(
                "BIRSM bounces {} need directional transfer (the ambient cube the bounces are read from)",
                self.bounces
            ));
        }
        if !BIRSM_NEAR_FIELD.contains(&self.near_field) || self.near_field > self.transfers {
            return bad(format!(
                "BIRSM near field {} is not in {} or exceeds the transfers ({})",
                self.near_field,
                text(&BIRSM_NEAR_FIELD),
                self.transfers
            ));
        }
        if self.near_field > 0 && (!self.directional || self.bounces > 1) {
            return bad(format!(
                "BIRSM near field {} needs directional transfer and one bounce (the gather adds it to the \
                 ambient cube; later bounces would miss its light)",
                self.near_field
            ));
        }
        if !BIRSM_NEAR_SAMPLES.contains(&self.near_samples) {
            return bad(format!(
                "BIRSM near-field samples {} is not in {}",
                self.near_samples,
                text(&BIRSM_NEAR_SAMPLES)
            ));
        }
        if !(self.lookup_offset.is_finite() && BIRSM_LOOKUP_OFFSET.contains(&self.lookup_offset)) {
            return bad(format!(
                "BIRSM lookup offset {} is not in {} (cells)",
                self.lookup_offset,
                text(&BIRSM_LOOKUP_OFFSET)
            ));
        }
        if !(self.intensity.is_finite() && INTENSITY.contains(&self.intensity)) {
            return bad(format!("BIRSM intensity {} is not in {}", self.intensity, text(&INTENSITY)));
        }
        let bytes = self.injection_buffer_bytes();
        if bytes > limits.max_storage_buffer_binding_size || bytes > limits.max_buffer_size {
            return bad(format!(
                "BIRSM {} slices of {r}² need {bytes}-byte injection buffers, more than this device's \
                 max_storage_buffer_binding_size ({})",
                self.slices, limits.max_storage_buffer_binding_size
            ));
        }
        let [width, _, layers] = self.propagation_atlas_size();
        if width > limits.max_texture_dimension_2d || layers > limits.max_texture_array_layers {
            return bad(format!(
                "BIRSM {} slices need a {width}-texel-wide atlas of {layers} layers for the propagation, \
                 beyond this device's texture limits ({}, {})",
                self.slices, limits.max_texture_dimension_2d, limits.max_texture_array_layers
            ));
        }
        if self.slices > limits.max_texture_array_layers || r > limits.max_texture_dimension_2d {
            return bad(format!("BIRSM {} slices of {r}² exceed this device's texture limits", self.slices));
        }
        if self.slices.max(self.volume_resolution()) > limits.max_texture_dimension_3d {
            return bad(format!(
                "the BIRSM volume exceeds this device's max_texture_dimension_3d ({})",
                limits.max_texture_dimension_3d
            ));
        }
        Ok(())
    }
}

/// The scene's padded bounding box, mapped to \[0,1\]³ (thesis eq. 4.1), and its slicing. It
/// depends on the scene only, never on the light: slices are fixed in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneVolume {
    /// World position of normalized (0, 0, 0).
    pub min: Vec3,
    /// World size of the box.
    pub size: Vec3,
}

/// Relative padding of the scene box on each side.
pub const VOLUME_PADDING: f32 = 0.01;

impl SceneVolume {
    /// The box around `bounds`, padded by 1 % of its largest side on every side.
    pub fn new(bounds: &Aabb) -> Self {
        let pad = Vec3::splat(bounds.size().max_element() * VOLUME_PADDING);
        Self { min: bounds.min - pad, size: bounds.size() + 2.0 * pad }
    }

    /// Normalized \[0,1\]³ position of a world point.
    pub fn normalize(&self, p: Vec3) -> Vec3 {
        (p - self.min) / self.size
    }

    /// World size of one level-0 texel of a slice image of axis `a`, along its (u, v) axes.
    pub fn texel_size(&self, axis: usize, resolution: u32) -> (f32, f32) {
        let (u, v) = plane_axes(axis);
        (self.size[u] / resolution as f32, self.size[v] / resolution as f32)
    }
}

/// The two in-plane axes (u, v) of slices cut along `axis`: x → (y, z), y → (z, x), z → (x, y).
pub fn plane_axes(axis: usize) -> (usize, usize) {
    ((axis + 1) % 3, (axis + 2) % 3)
}

/// Family index 2a + s of light travelling along axis a, s = 0 for +a and 1 for −a.
pub fn family(axis: usize, negative: bool) -> usize {
    2 * axis + negative as usize
}

/// The transfer kernel: how a mip pyramid spreads the light of an emitter over a plane at
/// distance d.
///
/// An emitter of flux Φ facing a parallel plane at distance d gives E(ρ) = Φd²/(π(d²+ρ²)²),
/// which integrates to Φ, falls to half its maximum at ρ½ = d·√(√2 − 1) ≈ 0.6436·d, and has a
/// long tail: half its energy lies beyond ρ = d. Reading a mip level and upsampling it
/// bilinearly spreads light as a quadratic B-spline. A single B-spline with the same
/// half-maximum radius is 1.7× too bright on the axis and has no tail, so each transfer reads
/// three B-splines one mip level apart, with the weights [`KERNEL_WEIGHTS`]: a non-negative
/// least-squares fit to E(ρ) over ρ ≤ 12d of B-splines of widths [`KERNEL_FIT_WIDTH`]·d·2^i
/// (relative L2 error 3 %, half-maximum radius exact, peak within 3 %), normalised to conserve
/// energy.
///
/// Which level spreads light that wide was measured, not assumed: the pyramid's response to a
/// small emitter (4 × 4 VPLs), averaged over eight positions a texel apart and over transfers
/// 2 … 12 of the kernel test's volume, fitted to E(ρ) by least squares (area-weighted, each
/// distance normalised by its peak; a throwaway fit of the three weights per width). With the
/// mips' linear split ([`MIP_TAPS`]) the fitted weights' relative error is 0.152 / 0.157 /
/// 0.161 / 0.166 at widths 0.6 / 0.7 / 0.8 / 0.95 · d, and these weights' own 0.221 / 0.164 /
/// 0.250 / 0.385: 0.7 is where the fit's weights work best. With 2 × 2 box averages (the mips
/// until 2026-12-22) no weights did better than 0.46 at any width (0.55 with these at 0.95, the
/// width then): a box average places a texel's light at its centre, so the spot jumped with the
/// emitter's position on the coarse texels; the linear split keeps each level's centroid. A
/// level's texel w thus spreads light as the fit's B-spline of [`LEVEL_SPREAD`]·w. The kernel
/// test (`reference::tests::a_small_emitter_spreads_like_lambertian_emitters`) holds energy
/// within 5 % and the half-maximum radius averaged over positions at 0.80–1.04 of the exact one.
/// Consecutive components share mip levels, so a transfer costs four bilinear reads. What of a
/// component spreads past the slice plane is lost (it would have hit the walls there; docs/
/// birsm.md "The plane's edges", [`level_read_factor`]).
pub const KERNEL_WIDTH_PER_DISTANCE: f32 = 0.7;
/// The narrowest component's width (in units of d) of the least-squares fit of the B-spline
/// mixture to E(ρ); [`KERNEL_WIDTH_PER_DISTANCE`] is this, scaled by the measured response.
pub const KERNEL_FIT_WIDTH: f32 = 0.8;
/// Weights of the kernel's components of widths w·2^i (see [`KERNEL_WIDTH_PER_DISTANCE`]).
pub const KERNEL_WEIGHTS: [f32; 3] = [0.2329, 0.4950, 0.2721];

/// The fractional mip level that transfer k (distance k·Δ) reads for the kernel's narrowest
/// component, for slices along `axis`; component i reads `lod + i`. Not clamped: levels beyond
/// the coarsest mean light spread beyond the plane.
pub fn transfer_lod(volume: &SceneVolume, settings: &BirsmSettings, axis: usize, k: u32) -> f32 {
    let (su, sv) = volume.texel_size(axis, settings.slice_resolution);
    let delta = volume.size[axis] / settings.slices as f32;
    let width = KERNEL_WIDTH_PER_DISTANCE * k as f32 * delta;
    (width / (su * sv).sqrt()).log2().max(0.0)
}

/// The cumulative distribution of the quadratic B-spline (unit width, support ±1.5).
pub fn bspline2_cdf(t: f32) -> f32 {
    let t = t.clamp(-1.5, 1.5);
    if t < -0.5 {
        (t + 1.5).powi(3) / 6.0
    } else if t < 0.5 {
        0.5 + t * (0.75 - t * t / 3.0)
    } else {
        1.0 - (1.5 - t).powi(3) / 6.0
    }
}

/// The share of a quadratic B-spline of width `w` centred at `x` that lies in \[0, 1\] (one
/// axis of the plane, normalized).
pub fn plane_share(x: f32, w: f32) -> f32 {
    bspline2_cdf((1.0 - x) / w) - bspline2_cdf(-x / w)
}

/// The integral of [`bspline2_cdf`], H(x) = ∫ F: 0 below −1.5, x above 1.5, H(x) − H(−x) = x.
pub fn bspline2_cdf_integral(x: f32) -> f32 {
    let below = |x: f32| {
        if x <= -1.5 {
            0.0
        } else if x <= -0.5 {
            (x + 1.5).powi(4) / 24.0
        } else {
            13.0 / 64.0 + x * (0.5 + x * (0.375 - x * x / 12.0))
        }
    };
    if x <= 0.0 {
        below(x)
    } else {
        x + below(-x)
    }
}

/// [`plane_share`] averaged over x ∈ \[a, b\].
pub fn mean_plane_share(a: f32, b: f32, w: f32) -> f32 {
    let h = bspline2_cdf_integral;
    w * (h((1.0 - a) / w) - h((1.0 - b) / w) + h(-b / w) - h(-a / w)) / (b - a)
}

/// What the propagation multiplies a bilinear read (clamp-to-edge) of slice level `level`
/// (absolute; any, also beyond the coarsest) at x (one axis) by: the share of the spread
/// around the receiver that lies in the plane, over what the level holds of uniform sources
/// there — the mips scaled each source by the share its spread keeps ([`mip_child_weight`]),
/// so a level's texel holds a uniform plane's light times the mean share over the texel, read
/// bilinearly between texel centres. Uniform sources so get the exact shape; one source a
/// texel its energy. Levels beyond the coarsest read it: its texel's share at the coarsest
/// width.
pub fn level_read_factor(level: f32, resolution: f32, finest: f32, max_level: f32, x: f32) -> f32 {
    let w = LEVEL_SPREAD * level.exp2() / resolution;
    let read = level.clamp(finest, max_level);
    let n = (resolution / read.exp2()).max(1.0);
    let wr = LEVEL_SPREAD / n;
    let t = (x * n - 0.5).clamp(0.0, n - 1.0);
    let i = t.floor().min((n - 2.0).max(0.0));
    let f = t - i;
    let held = |i: f32| mean_plane_share(i / n, (i + 1.0) / n, wr);
    let uniform = if n > 1.0 { held(i) * (1.0 - f) + held(i + 1.0) * f } else { held(0.0) };
    plane_share(x, w) / uniform
}

/// The width of the light a mip level spreads, in units of its texel: the kernel is read at
/// levels for widths [`KERNEL_WIDTH_PER_DISTANCE`] · d, the fit's [`KERNEL_FIT_WIDTH`] · d
/// scaled by the pyramid's narrower response, so a level's texel spreads as the fit's B-spline
/// of KERNEL_FIT_WIDTH / KERNEL_WIDTH_PER_DISTANCE of its width.
pub const LEVEL_SPREAD: f32 = KERNEL_FIT_WIDTH / KERNEL_WIDTH_PER_DISTANCE;

/// The downsampling taps per axis (`mips.wgsl`): a texel's light split linearly between the
/// two coarser texels nearest to it (3/4 to the one it lies in, 1/4 to its neighbour), so each
/// level keeps the light's centroid; clamped at the plane's edges.
pub const MIP_TAPS: [f32; 4] = [0.125, 0.375, 0.375, 0.125];

/// The share of the spread of slice level `level` (its width 2^level / R; fractional levels
/// too) around (u, v) that the plane holds, both axes.
pub fn level_share(level: f32, resolution: f32, u: f32, v: f32) -> f32 {
    let w = LEVEL_SPREAD * level.exp2() / resolution;
    plane_share(u, w) * plane_share(v, w)
}

/// The weight of a child texel at `x` (per axis; centre of a texel of width `w`) in the next
/// coarser level, of width 2w ([`MIP_TAPS`]): its light times the share that stays in the plane
/// when the coarser level spreads it, over the share the finer one kept (the injection level's
/// texels are scaled by their own share as they are written, `resolve.wgsl`).
pub fn mip_child_weight(x: f32, w: f32) -> f32 {
    let w = LEVEL_SPREAD * w;
    plane_share(x, 2.0 * w) / plane_share(x, w)
}

/// Transfers `first ..= last` (1-based k) of one axis whose narrowest component reads the same
/// mip level: the propagation sums them on a coarser grid and interpolates the sum bilinearly
/// to the light volume (a convolution pyramid, docs/birsm.md "What the light costs, and how it
/// was cut"), so its cost does not grow with T.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TransferGroup {
    /// Cells per side of the grid the group is summed on: 2R >> ⌊lod⌋ where that is below the
    /// volume's V, else V.
    pub resolution: u32,
    /// Whether the grid's samples are its `resolution + 1` nodes per side, at i / resolution
    /// (coarse groups), or the volume's texel centres, at (i + ½) / V.
    pub nodes: bool,
    /// First transfer k.
    pub first: u32,
    /// Last transfer k (inclusive).
    pub last: u32,
}

impl TransferGroup {
    /// Samples per side of its grid.
    pub fn side(&self) -> u32 {
        self.resolution + self.nodes as u32
    }

    /// The position in \[0,1\] of sample `i` along a side.
    pub fn sample(&self, i: usize) -> f32 {
        if self.nodes {
            i as f32 / self.resolution as f32
        } else {
            (i as f32 + 0.5) / self.resolution as f32
        }
    }
}

/// The transfer groups of the transfer lods `lods` (k = 1 ..= T, one axis): consecutive
/// transfers of the same [`TransferGroup::resolution`].
///
/// Why nodes at twice the level's resolution: a transfer is a sum of bilinear reads of levels
/// ⌊lod⌋ … ⌊lod⌋ + 3, each piecewise bilinear between its texel centres (clamped to the edge).
/// Every level's texel centres and the plane's edges lie on the nodes of a grid of 2·(R >> ⌊lod⌋)
/// cells, so bilinear interpolation of the group's sum between those nodes reproduces the reads
/// exactly — up to occlusion, whose transmittance is not piecewise bilinear, and the plane's-edge
/// factors ([`level_read_factor`]), which vary smoothly, on the scale of the level's spread. Sampling at the level's own texel centres instead (a first version)
/// resampled the coarser components: it widened a small source's spot, lowered its peak to 0.57
/// of the exact irradiance straight above it (test `directional_receivers_take_their_cosine_share`)
/// and darkened the light near the box's sides.
pub fn transfer_groups(lods: &[f32], settings: &BirsmSettings) -> Vec<TransferGroup> {
    let (r, v) = (settings.slice_resolution, settings.volume_resolution());
    let max_level = settings.mip_levels() - 1;
    let mut groups: Vec<TransferGroup> = Vec::new();
    for (k, lod) in (1u32..).zip(lods).skip(settings.first_transfer() as usize - 1) {
        let cells = (2 * r) >> (lod.floor() as u32).min(max_level);
        let (resolution, nodes) = if cells < v { (cells, true) } else { (v, false) };
        match groups.last_mut() {
            Some(g) if g.resolution == resolution && g.nodes == nodes => g.last = k,
            _ => groups.push(TransferGroup { resolution, nodes, first: k, last: k }),
        }
    }
    groups
}

/// The RSM reduction's cell count per unit of the normalized box: a quarter of the texels per
/// side of the finest slice level the propagation tells apart, R >> [`injection_level`] (32 at
/// the default: level 1, which transfer 1 reads, is read only where it equals level 2), so a
/// block merges wholly while it lies within two of those texels, and not at all beyond four.
/// Merging a block's texels into their luminance-weighted mean moves no light (first moments
/// are kept); what it loses is the block's spread, second order in its extent. Measured
/// (docs/birsm.md "What the light costs", item 33): against a merge within half a texel (R >>
/// L), the default's indirect light deviates from texel-by-texel injection by 0.0029 / 0.0079
/// / 0.0134 rel. RMSE on `cornell` / `room` / Sponza instead of 0.0026 / 0.0072 / 0.0066, its
/// error against Mitsuba moves in the fourth digit on five scenes, and injection on Sponza,
/// whose high sun grazes long RSM texels across its walls, takes about a quarter less time.
pub fn merge_cells(volume: &SceneVolume, settings: &BirsmSettings) -> u32 {
    ((settings.slice_resolution >> injection_level(volume, settings)) / 4).max(1)
}

/// The finest mip level any transfer reads: min over the axes of ⌊lod_a(1)⌋, but none finer
/// than L_V − 1 (L_V = ⌊log2(R / V)⌋): the light volume holds V texels per side, and a level
/// finer than half its texel carries nothing it can keep. (Along a box's short axis transfer 1
/// asks for finer: on `room` and Sponza level 0, which made injection, mips and propagation
/// work on 16 times the texels for no light the volume keeps — 750 and 1100 ms frames in a
/// throwaway run, 164 and 269 before.)
fn finest_level(volume: &SceneVolume, settings: &BirsmSettings) -> u32 {
    let finest = (0..3).map(|a| transfer_lod(volume, settings, a, 1).floor() as u32).min().unwrap_or(0);
    let volume_level = (settings.slice_resolution / settings.volume_resolution()).ilog2();
    finest.max(volume_level.saturating_sub(1)).min(settings.mip_levels() - 1)
}

/// The slice-image level L that injection writes directly: the slice images hold levels
/// L … log2 R only (R >> L texels per side at their finest), because the propagation reads
/// nothing finer. Two reasons, both exact:
/// - no transfer reads a level below the finest one, [`finest_level`];
/// - the transfer groups at the volume's texels (`resolution` V, [`transfer_groups`]) read at
///   the V² texel centres, and there a bilinear read of level L_V − 1 (L_V = log2(R / V), V a
///   power of two) falls exactly between 2 × 2 texels: it *is* level L_V's box average. Coarser
///   groups read levels above L_V + 1. So where the finest level is L_V − 1, the images start
///   at L_V (`propagate.wgsl` reads level max(l, L)).
///
/// Injection still splats each VPL bilinearly over level 0's texels (the light moves
/// continuously); it only sums those shares into the level-L texels they fall in
/// (`inject.wgsl`), which reproduces level 0's box-filtered mips. With the default's R = 128
/// and N = 32, L = 2: 32² texels instead of 128², and a VPL's in-plane splat reaches one texel
/// of level 2 per axis three times in four, so it adds about 1.6 texels' sums instead of 4.
pub fn injection_level(volume: &SceneVolume, settings: &BirsmSettings) -> u32 {
    let finest = finest_level(volume, settings);
    let v = settings.volume_resolution();
    let volume_level = (settings.slice_resolution / v).trailing_zeros();
    if v.is_power_of_two() && finest + 1 == volume_level {
        volume_level
    } else {
        finest
    }
}

/// Moments are kept in *moment space*: the scene box centred on the origin and scaled by its
/// largest side, so that distances are isotropic (a box is rarely a cube) and coordinates lie
/// in \[−½, ½\]. This is that scale per axis, `size / max(size)`.
pub fn moment_aspect(volume: &SceneVolume) -> Vec3 {
    volume.size / volume.size.max_element()
}

/// The moment-space position of normalized box coordinates `p` ∈ \[0,1\]³.
pub fn moment_position(volume: &SceneVolume, p: Vec3) -> Vec3 {
    (p - Vec3::splat(0.5)) * moment_aspect(volume)
}

/// Injection accumulates the moments relative to the centre of the slice texel a share lands
/// in, in units of this length (moment space): 1 / min(N, R), the larger of a texel's and a
/// slice's extent, so every offset is at most 1 in magnitude and the fixed-point sums keep
/// their precision (absolute positions squared would cancel in the variance).
pub fn moment_unit(settings: &BirsmSettings) -> f32 {
    1.0 / settings.slices.min(settings.slice_resolution) as f32
}

/// The injection's fixed-point scale for moments is the flux's divided by this: a share's
/// luminance (r + g + b ≤ 3) times an offset (≤ 1) or a squared in-plane offset (≤ 2) stays
/// below 32 times its flux, so the sums cannot overflow (signed ones included).
pub const MOMENT_SCALE_DIVISOR: f32 = 32.0;

/// The smallest cosine between a family's axis and the direction from its mean source to a
/// receiver that [`directional_weight`] divides by. Light of transfer k reaches at most
/// 1.5 · 4 · 0.8 · kΔ = 4.8 kΔ sideways (the widest kernel component's B-spline support: width
/// 4 · [`KERNEL_FIT_WIDTH`] · kΔ, see [`KERNEL_WIDTH_PER_DISTANCE`]) over an axial distance kΔ,
/// so no single source — and hence no mean of sources — lies at a smaller cosine than
/// 1/√(1 + 4.8²) ≈ 0.204 unless it came from within the receiver's own slice. (0.17 with the
/// box-averaged mips' reach, 5.7 kΔ; the indirect error moved in the fourth digit.)
pub const MIN_AXIS_COSINE: f32 = 0.204;

/// The cubic B-spline (support ±2).
pub fn bspline3(x: f32) -> f32 {
    let a = x.abs();
    if a < 1.0 {
        2.0 / 3.0 - a * a + 0.5 * a * a * a
    } else {
        (2.0 - a).max(0.0).powi(3) / 6.0
    }
}

/// The quintic B-spline (support ±3): the cubic one convolved with the linear one (a hat).
pub fn bspline5(x: f32) -> f32 {
    let a = x.abs();
    let p = |b: f32| b.max(0.0).powi(5);
    (p(3.0 - a) - 6.0 * p(2.0 - a) + 15.0 * p(1.0 - a)) / 120.0
}

/// C(t) = Σ_{m ≥ 0} B(t − m): the share of a VPL's light at read distance D (slices, along its
/// family's direction) that a light volume summing transfers k ≥ K carries, at t = D − K
/// (`birsm_gather/near.wgsl`). Injection splats a VPL linearly over the two slice centres around it
/// and the gather reads the ambient cube with the cubic B-spline across the receiver's dominant
/// axis and linearly along it, so transfer k takes B(D − k) of it: B the quintic B-spline across
/// (`quintic`), the cubic one along. 0 for t ≤ −3, 1 for t ≥ 3.
pub fn far_share(t: f32, quintic: bool) -> f32 {
    let b = |x: f32| if quintic { bspline5(x) } else { bspline3(x) };
    (0..7).map(|m| b(t - m as f32)).sum()
}

/// [`far_share`] as the near field's shader evaluates it (`birsm_gather/near.wgsl`
/// `far_share_quintic`, `far_share_cubic`): with t = i + u, i = ⌊t⌋, the B(t − m) that can be
/// nonzero are the uniform B-spline's basis weights of u for m = i − 2 … i + 3 (quintic; cubic
/// m = i − 1 … i + 2, [`reference::bspline_weights`]), and C sums those with m ≥ 0. A
/// polynomial in u per unit interval, with no table to read: the shader's samples took half
/// their time in three table reads.
pub fn far_share_basis(t: f32, quintic: bool) -> f32 {
    let reach = if quintic { 3.0 } else { 2.0 };
    let tc = t.clamp(-reach, reach);
    let i = tc.floor();
    let u = tc - i;
    let (weights, first) = if quintic {
        let (u2, u3) = (u * u, u * u * u);
        let (u4, u5) = (u2 * u2, u2 * u3);
        let b = [
            (1.0 - u).powi(5),
            26.0 - 50.0 * u + 20.0 * u2 + 20.0 * u3 - 20.0 * u4 + 5.0 * u5,
            66.0 - 60.0 * u2 + 30.0 * u4 - 10.0 * u5,
            26.0 + 50.0 * u + 20.0 * u2 - 20.0 * u3 - 20.0 * u4 + 10.0 * u5,
            1.0 + 5.0 * u + 10.0 * u2 + 10.0 * u3 + 5.0 * u4 - 5.0 * u5,
            u5,
        ];
        (b.map(|w| w / 120.0).to_vec(), i - 2.0)
    } else {
        (reference::bspline_weights(u).to_vec(), i - 1.0)
    };
    weights.iter().enumerate().filter(|&(j, _)| first + j as f32 >= 0.0).map(|(_, w)| w).sum()
}

/// The share of a VPL's exact light that the near field ([`BirsmSettings::near_field`] K) takes:
/// 1 − Σ_a n_a² C(D_a − K), D_a the receiver's read position minus the VPL's along axis a in
/// slices, times the sign of n_a (the family the VPL's light travels in), C = [`far_share`],
/// quintic but along `linear_axis` (the receiver's dominant one). What the volume's transfers ≥ K do not
/// carry: the own slice's and transfers < K's light, and what no transfer carried (a VPL less than a
/// slice upstream is half in the receiver's own slice, which took only half of it).
pub fn near_share(d_slices: Vec3, normal: Vec3, first: u32, linear_axis: usize) -> f32 {
    let d = d_slices * normal.signum();
    1.0 - (0..3)
        .map(|a| normal[a] * normal[a] * far_share(d[a] - first as f32, a != linear_axis))
        .sum::<f32>()
}

/// How much of family light travelling along `dir` a receiver with normal `n` takes, relative
/// to a receiver facing the flow (which is what the volume holds: the Lambertian kernel is
/// the irradiance of a plane parallel to the emitter).
///
/// `to_receiver` = x − p̄, from the flux-weighted mean source point to the receiver, and
/// `spread` the flux-weighted in-plane variance σ² of the sources (moment space). For a single
/// source the exact ratio is max(0, −n·r̂) / (dir·r̂): its own cosine at the receiver over the
/// parallel plane's. Sources spread widely around the receiver's axis act like a uniform
/// plane, for which the `fallback` (the [`Receiver`] weight, (1 − n·dir)/2 by default) is
/// exact. The two are blended by κ(s), s = σ² / |r|², the way dominant-direction lightmaps blend
/// by the length of their mean vector: κ(s) = 1 / (1 + [`SPREAD_SQRT`]·√s + [`SPREAD_LINEAR`]·s).
///
/// κ is derived, not tuned to a scene: for a uniform disk of radius a at distance d below a
/// receiver (the sources' mean straight below), the kernel-weighted variance gives s(a/d), and
/// the exact irradiance of a receiver perpendicular to the disk, over the facing one's, must
/// equal (1 − κ)·½. From a/d = 0.1 to 5.7 (the kernel's reach) κ(s) needs 0.96, 0.90, 0.80,
/// 0.64, 0.52, 0.44, 0.33, 0.20 at s = 0.005, 0.031, 0.116, 0.386, 0.70, 1.01, 1.56, 2.62; the
/// formula gives 0.96, 0.89, 0.79, 0.62, 0.51, 0.43, 0.33, 0.26 (test
/// `the_spread_blend_follows_uniform_disks`). Without it (κ = |r| / √(|r|² + σ²)) a wall beside
/// a large lit floor got half the light it should.
///
/// The spread part is the fallback times [`front_share`]: a plane of sources lies half in front
/// of a receiver perpendicular to it wherever the receiver stands, but a finite spread whose mean
/// lies behind the receiver's plane does not light it (a block's top beside its own sunlit side).
///
/// Near the sources (the mean source within [`NEAR_SOURCE_SLICES`] of the receiver along the
/// flow, `slice` the thickness of a slice in moment space), the receivers across the axis take
/// [`near_source_weight`] instead, blended by [`near_source_blend`] and weighted by
/// 1 − (n·dir)² (the cube's six normals: all of it across the axis, none along it).
pub fn directional_weight(
    n: Vec3,
    dir: Vec3,
    to_receiver: Vec3,
    spread: f32,
    fallback: f32,
    slice: f32,
) -> f32 {
    let len2 = to_receiver.length_squared();
    if len2 <= 0.0 {
        return fallback;
    }
    let r = to_receiver / len2.sqrt();
    let kappa = spread_blend(spread.max(0.0) / len2);
    let point = (-n.dot(r)).max(0.0) / dir.dot(r).max(MIN_AXIS_COSINE);
    let far = kappa * point + (1.0 - kappa) * fallback * front_share(n, dir, to_receiver, spread);
    let c = n.dot(dir);
    let near = near_source_blend(dir.dot(to_receiver) / slice) * (1.0 - c * c);
    if near <= 0.0 {
        return far;
    }
    far + near * (near_source_weight(n, dir, to_receiver, spread) - far)
}

/// Where [`near_source_weight`] holds: within `NEAR_SOURCE_SLICES.0` slices (along the flow)
/// of the mean source fully, fading out linearly to none at `.1`.
///
/// Why only there: that weight is linear in the mean source's offset, so it needs the mean to
/// be right, and the mean is what the pyramid's kernel makes of the sources. Measured on
/// exact probes (`cargo run --release --example perpendicular_probe`: a uniformly lit floor, the
/// receivers on a wall standing on it, the CPU golden model against the exact weighted
/// moments), the mean source's offset from the wall is within 6 % of the exact up to 3.5
/// slices above the floor and 9–16 % too far from it at 5–10 slices, where the kernel's tail
/// is heavier than the Lambertian one (at 9.6 slices 1.15–1.26 × at 1.25–1.75 d, 1.1–1.9 ×
/// beyond 2 d: the coarse levels), which pulls the mean outward. The κ-blend of
/// [`directional_weight`] errs the other way (it underestimates sources lying all in front),
/// and there the two errors cancel; near the sources neither is there.
pub const NEAR_SOURCE_SLICES: (f32, f32) = (1.0, 3.0);

/// [`NEAR_SOURCE_SLICES`]' blend at a mean source `slices` slices upstream of the receiver.
pub fn near_source_blend(slices: f32) -> f32 {
    let (full, none) = NEAR_SOURCE_SLICES;
    ((none - slices) / (none - full)).clamp(0.0, 1.0)
}

/// The weight of family light for a receiver with normal n near its sources: the expected
/// positive part of the sources' offset in front of the receiver's plane over their distance
/// along the flow, E[(n·(p − x))⁺] / d.
///
/// Exact for sources on one plane at distance d: each source gives the facing receiver
/// Φ cos θ_e · d / (π r³) and the receiver with normal n ⊥ dir Φ cos θ_e · (n·(p − x))⁺ / (π r³),
/// so with the volume's weights (the facing receiver's) the ratio is the weighted mean of
/// (n·(p − x))⁺ / d. Sources all in front give h / d (h = n·(p̄ − x), the mean's offset), a
/// plane of sources all around ½. Of the distribution only the mean and the in-plane spread
/// are known: taken as normal, E[z⁺] = h·Φ(h/σ_n) + σ_n·φ(h/σ_n) ([`positive_part`], σ_n as in
/// [`front_share`]). Against the exact ratio (kernel-weighted, a receiver at unit height): a
/// uniform disk under it 0.175–0.400 for 0.182–0.369 (radius 1–4), a disk half beside it 0.337
/// for 0.329, a half-plane in front of it (depth 1, 2, 4) 0.433 / 0.656 / 0.860 for 0.402 /
/// 0.597 / 0.760 (the κ-blend: 0.434 / 0.553 / 0.612). The distance is bounded below by
/// [`MIN_AXIS_COSINE`]·|r| as the point term's is, and by [`SPREAD_PLANE_DISTANCE`]·σ_n: sources
/// spread at least as wide as a lit plane's weighted spread give at most a plane's ½ (without
/// the bound the own slice's wide, near light took `room` from 0.38 to 0.79 against Mitsuba).
/// At most 1 / [`MIN_AXIS_COSINE`], the point term's largest ratio.
pub fn near_source_weight(n: Vec3, dir: Vec3, to_receiver: Vec3, spread: f32) -> f32 {
    let c = n.dot(dir);
    let sigma_n = (1.0 - c * c).max(0.0).sqrt() * (0.5 * spread.max(0.0)).sqrt();
    let distance =
        dir.dot(to_receiver).max(MIN_AXIS_COSINE * to_receiver.length()).max(SPREAD_PLANE_DISTANCE * sigma_n);
    if distance <= 0.0 {
        return 0.0;
    }
    (positive_part(-n.dot(to_receiver), sigma_n) / distance).min(1.0 / MIN_AXIS_COSINE)
}

/// √(2/π): at h = 0 the normal distribution's E[z⁺] is σ/√(2π), which is a plane's ½ of the
/// facing weight at d = √(2/π)·σ ([`near_source_weight`]).
pub const SPREAD_PLANE_DISTANCE: f32 = 0.797_884_6;

/// E[z⁺] of a normal distribution of mean h and deviation σ: h·Φ(h/σ) + σ·φ(h/σ), Φ as the
/// logistic of [`front_share`] (whose tail is heavier than Φ's, so far behind the plane the
/// sum dips below 0: clamped).
pub fn positive_part(h: f32, sigma: f32) -> f32 {
    let s = sigma.max(1e-6);
    let z = h / s;
    (h / (1.0 + (-NORMAL_CDF_LOGISTIC * z).exp()) + s * 0.398_942_3 * (-0.5 * z * z).exp()).max(0.0)
}

/// How much of the hemisphere weight of [`directional_weight`] the sources in front of the
/// receiver's plane earn: min(1, 2·Φ(h / σ_n)), Φ the normal distribution.
///
/// The sources of a family's light lie upstream of the receiver, spread in the plane across
/// the axis with variance σ² (`spread`, both in-plane axes together, so σ²/2 along each). A
/// receiver with normal n sees those with n·(p − x) > 0. Taking them as normally distributed
/// about their mean p̄, that fraction is Φ(h / σ_n), h = n·(p̄ − x) = −n·`to_receiver`, σ_n =
/// |n − (n·dir)·dir|·σ/√2 the spread along the receiver's normal. Where the mean lies in the
/// receiver's plane (h = 0) this is ½, which the hemisphere weight (1 − n·dir)/2 already is
/// for a perpendicular receiver, so the share is 2Φ, capped at 1: it only takes light away, from
/// receivers whose plane the sources lie behind. A head-on receiver (σ_n = 0) keeps all of it;
/// one facing away from all its sources none. Φ is the logistic 1/(1 + e^(−1.702·x)), within
/// 0.01 of the normal distribution.
pub fn front_share(n: Vec3, dir: Vec3, to_receiver: Vec3, spread: f32) -> f32 {
    let c = n.dot(dir);
    let across = (1.0 - c * c).max(0.0).sqrt() * (0.5 * spread.max(0.0)).sqrt();
    let ahead = -n.dot(to_receiver) / across.max(1e-6);
    (2.0 / (1.0 + (-NORMAL_CDF_LOGISTIC * ahead).exp())).min(1.0)
}

/// The logistic approximation of the normal distribution, Φ(x) ≈ 1 / (1 + e^(−1.702·x)).
pub const NORMAL_CDF_LOGISTIC: f32 = 1.702;

/// κ(s) of [`directional_weight`].
pub fn spread_blend(s: f32) -> f32 {
    1.0 / (1.0 + SPREAD_SQRT * s.sqrt() + SPREAD_LINEAR * s)
}

/// Coefficient of √s in κ(s) ([`directional_weight`]): fitted to the uniform-disk family at
/// s = 0.031 and s = 1.
pub const SPREAD_SQRT: f32 = 0.53;
/// Coefficient of s in κ(s).
pub const SPREAD_LINEAR: f32 = 0.76;

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel's mixture of B-splines follows E(ρ) = d²/(π(d²+ρ²)²) (d = 1), evaluated here
    /// independently of the mip pyramid.
    #[test]
    fn kernel_mixture_follows_the_lambertian_kernel() {
        let b1 = |x: f32, w: f32| {
            let t = x.abs() / w;
            (if t <= 0.5 {
                0.75 - t * t
            } else if t <= 1.5 {
                0.5 * (1.5 - t).powi(2)
            } else {
                0.0
            }) / w
        };
        let mix = |x: f32, y: f32| {
            KERNEL_WEIGHTS
                .iter()
                .enumerate()
                .map(|(i, a)| {
                    let w = KERNEL_FIT_WIDTH * 2f32.powi(i as i32);
                    a * b1(x, w) * b1(y, w)
                })
                .sum::<f32>()
        };
        let exact = |x: f32, y: f32| 1.0 / (std::f32::consts::PI * (1.0 + x * x + y * y).powi(2));
        assert!((KERNEL_WEIGHTS.iter().sum::<f32>() - 1.0).abs() < 1e-3);
        assert!((mix(0.0, 0.0) / exact(0.0, 0.0) - 1.0).abs() < 0.05, "peak");
        for rho in [0.5f32, 1.0, 2.0] {
            assert!(
                (mix(rho, 0.0) / exact(rho, 0.0) - 1.0).abs() < 0.15,
                "rho {rho}: {} vs {}",
                mix(rho, 0.0),
                exact(rho, 0.0)
            );
        }
    }

    /// κ(s) against the uniform-disk sources it is derived from (see [`directional_weight`]):
    /// computed here by integrating the kernel-weighted variance and the perpendicular
    /// receiver's irradiance over disks of radius a (distance 1).
    #[test]
    fn the_spread_blend_follows_uniform_disks() {
        for a in [0.25f64, 0.5, 1.0, 2.0, 3.0, 5.7] {
            let steps = 20000;
            let (mut weight, mut second, mut perpendicular) = (0.0, 0.0, 0.0);
            for i in 0..steps {
                let rho = (i as f64 + 0.5) / steps as f64 * a;
                let k = 1.0 / (1.0 + rho * rho).powi(2);
                weight += k * rho;
                second += k * rho.powi(3);
                perpendicular += rho * rho / (1.0 + rho * rho).powi(2);
            }
            let s = second / weight;
            let ratio = perpendicular / weight / std::f64::consts::PI;
            let needed = 1.0 - 2.0 * ratio;
            let got = spread_blend(s as f32) as f64;
            assert!((got - needed).abs() < 0.07, "a = {a}: s = {s:.3}, κ {got:.3}, needed {needed:.3}");
        }
        assert_eq!(spread_blend(0.0), 1.0);
    }

    /// The hemisphere weight is kept where the sources' mean lies in a perpendicular receiver's
    /// plane, taken away where it lies behind, by the normal distribution of the spread.
    #[test]
    fn sources_behind_the_receivers_plane_do_not_light_it() {
        // Light travelling +Z; σ² = 0.02 in the plane, so σ_n = 0.1 along a perpendicular normal.
        let (dir, spread) = (Vec3::Z, 0.02);
        let at = |h: f32| Vec3::new(0.0, -h, 0.2);
        // A receiver facing +Y at the sources' height, 1σ_n above them, 3σ_n above them.
        assert!((front_share(Vec3::Y, dir, at(0.0), spread) - 1.0).abs() < 1e-6);
        assert!((front_share(Vec3::Y, dir, at(-0.1), spread) - 2.0 * 0.1587).abs() < 0.02);
        assert!(front_share(Vec3::Y, dir, at(-0.3), spread) < 0.02);
        // Below them they lie in front of it: the hemisphere weight, never more.
        assert_eq!(front_share(Vec3::Y, dir, at(0.3), spread), 1.0);
        // Head-on it takes all of them, wherever their mean; facing away none.
        assert_eq!(front_share(-dir, dir, at(-0.3), spread), 1.0);
        assert!(front_share(dir, dir, at(0.0), spread) < 1e-6);
        // In the whole weight: above the sources only the point-like part is left, which is 0 there.
        // (Far from the sources: slices of 0.01, the mean 20 slices upstream.)
        let level = directional_weight(Vec3::Y, dir, at(0.0), spread, 0.5, 0.01);
        let above = directional_weight(Vec3::Y, dir, at(-0.3), spread, 0.5, 0.01);
        assert!(level > 0.1 && above < 0.02 * level, "level {level}, above {above}");
        // Near them (slices of 1), the same.
        let level = directional_weight(Vec3::Y, dir, at(0.0), spread, 0.5, 1.0);
        let above = directional_weight(Vec3::Y, dir, at(-0.3), spread, 0.5, 1.0);
        assert!(level > 0.1 && above < 0.02 * level, "near: level {level}, above {above}");
    }

    /// Near its sources a receiver across the axis takes E[(n·(p − x))⁺] / d, which for sources
    /// on one plane is the exact ratio of its irradiance to the facing receiver's: held against
    /// that ratio computed from discrete sources with the facing receiver's weights, for disks
    /// under the receiver and half-planes in front of it; and the weight blends to the far one
    /// between `NEAR_SOURCE_SLICES`.
    #[test]
    fn near_the_sources_a_receiver_takes_the_positive_part_of_their_offset() {
        // Receiver at the origin, normal +X, light travelling +Y from sources at y = −1.
        let (n, dir) = (Vec3::X, Vec3::Y);
        let case = |inside: &dyn Fn(f32, f32) -> bool, x0: f32, x1: f32, z: f32| {
            let (mut wsum, mut m1, mut m2, mut perp) = (0.0f64, Vec3::ZERO, 0.0f64, 0.0f64);
            let steps = 400;
            for i in 0..steps {
                for j in 0..steps {
                    let x = x0 + (x1 - x0) * (i as f32 + 0.5) / steps as f32;
                    let zz = -z + 2.0 * z * (j as f32 + 0.5) / steps as f32;
                    if !inside(x, zz) {
                        continue;
                    }
                    let r2 = (x * x + 1.0 + zz * zz) as f64;
                    // The facing receiver's weight (cos θ_e cos θ_r / r²) and the perpendicular one's.
                    let w = 1.0 / (r2 * r2);
                    wsum += w;
                    m1 += Vec3::new(x, -1.0, zz) * w as f32;
                    m2 += w * (x * x + zz * zz) as f64;
                    perp += (x.max(0.0) as f64) / (r2 * r2);
                }
            }
            let mean = m1 / wsum as f32;
            let spread = (m2 / wsum) as f32 - (mean.x * mean.x + mean.z * mean.z);
            (near_source_weight(n, dir, -mean, spread), (perp / wsum) as f32)
        };
        let disk = |c: f32, a: f32| case(&|x, z| (x - c).powi(2) + z * z <= a * a, c - a, c + a, a);
        let half = |depth: f32| case(&|_, _| true, 0.0, depth, depth);
        for (name, (ours, exact), tolerance) in [
            ("disk r = 1 under it", disk(0.0, 1.0), 0.06),
            ("disk r = 2 under it", disk(0.0, 2.0), 0.06),
            ("disk r = 1 half beside it", disk(0.5, 1.0), 0.06),
            ("disk r = 0.25 beside it", disk(0.25, 0.25), 0.03),
            ("half-plane, depth 1", half(1.0), 0.10),
            ("half-plane, depth 2", half(2.0), 0.12),
        ] {
            assert!((ours / exact - 1.0).abs() < tolerance, "{name}: {ours} for the exact {exact}");
        }
        // Sources all in front, close together: h / d.
        let spread = 2.0 * 0.02f32.powi(2);
        let w = near_source_weight(n, dir, Vec3::new(-0.4, 0.5, 0.0), spread);
        assert!((w - 0.8).abs() < 0.005, "{w}");
        // The blend: all of it within the first bound, none beyond the second, half between;
        // the facing receiver keeps the far weight.
        let to = Vec3::new(-0.4, 0.5, 0.0);
        let far = directional_weight(n, dir, to, spread, 0.5, 0.01);
        let (full, none) = NEAR_SOURCE_SLICES;
        let at = |slices: f32| directional_weight(n, dir, to, spread, 0.5, 0.5 / slices);
        assert!((at(0.5 * full) - w).abs() < 1e-6);
        assert!((at(none + 0.5) - far).abs() < 1e-6);
        assert!((at(0.5 * (full + none)) - 0.5 * (w + far)).abs() < 1e-5);
        assert!(
            (directional_weight(-dir, dir, to, spread, 1.0, 1.0)
                - directional_weight(-dir, dir, to, spread, 1.0, 0.01))
            .abs()
                < 1e-6
        );
    }

    #[test]
    fn volume_is_padded_and_light_independent() {
        let b = Aabb { min: Vec3::ZERO, max: Vec3::new(2.0, 1.0, 4.0) };
        let v = SceneVolume::new(&b);
        let n = v.normalize(b.min);
        assert!(n.min_element() > 0.0 && n.max_element() < 0.04);
        let n = v.normalize(b.max);
        assert!(n.min_element() > 0.96 && n.max_element() < 1.0);
        assert_eq!(plane_axes(0), (1, 2));
        assert_eq!(plane_axes(1), (2, 0));
        assert_eq!(plane_axes(2), (0, 1));
    }

    #[test]
    fn transfer_lod_grows_by_one_per_doubling_of_distance() {
        let b = Aabb { min: Vec3::ZERO, max: Vec3::ONE };
        let v = SceneVolume::new(&b);
        let s = BirsmSettings::default();
        let l1 = transfer_lod(&v, &s, 0, 1);
        let l2 = transfer_lod(&v, &s, 0, 2);
        let l4 = transfer_lod(&v, &s, 0, 4);
        assert!((l2 - l1 - 1.0).abs() < 1e-5 && (l4 - l2 - 1.0).abs() < 1e-5);
        // 128² slices, 32 slices: a slice is 4 texels thick, k = 1 reads log2(3.2).
        assert!((l1 - (4.0f32 * KERNEL_WIDTH_PER_DISTANCE).log2()).abs() < 1e-4);
    }

    #[test]
    fn the_propagation_atlas_bound_holds_for_any_box() {
        // Every family's group sums fit the atlas bound, for boxes of any aspect (the lods differ per
        // axis) and sizes whose V is not a power of two.
        for (slices, r) in [(32u32, 128u32), (24, 64), (128, 128), (17, 512), (8, 16)] {
            let s = BirsmSettings { slices, transfers: slices, slice_resolution: r, ..Default::default() };
            for size in [Vec3::ONE, Vec3::new(4.0, 1.0, 0.25), Vec3::new(0.1, 3.0, 1.0)] {
                let volume = SceneVolume { min: Vec3::ZERO, size };
                for axis in 0..3 {
                    let lods = reference::transfer_lods(&volume, &s, axis);
                    let groups = transfer_groups(&lods, &s);
                    let width: u32 = groups.iter().map(|g| g.side()).sum();
                    let height = groups.iter().map(|g| g.side()).max().unwrap();
                    let [w, h, _] = s.propagation_atlas_size();
                    assert!(width <= w && height <= h, "{slices} slices of {r}², {size}, axis {axis}");
                }
            }
        }
    }

    #[test]
    fn settings_ranges() {
        let limits = wgpu::Limits::default();
        assert!(BirsmSettings::default().validate(&limits).is_ok());
        for s in [
            BirsmSettings { slices: 4, ..Default::default() },
            BirsmSettings { transfers: 40, ..Default::default() },
            BirsmSettings { slice_resolution: 100, ..Default::default() },
            BirsmSettings { slices: 128, slice_resolution: 512, ..Default::default() },
            // The near field: at most T, with directional transfer and one bounce.
            BirsmSettings { near_field: 4, transfers: 3, ..Default::default() },
            BirsmSettings { near_field: 1, bounces: 2, ..Default::default() },
            BirsmSettings { near_field: 1, directional: false, ..Default::default() },
        ] {
            assert!(s.validate(&limits).is_err(), "{s:?}");
        }
    }

    /// The far share C sums the B-spline's shifts: 0 behind, 1 far downstream, C(t) − C(t − 1) =
    /// B(t); the near share of a VPL facing the receiver's family is 1 − C(D − K), all of its light
    /// a slice upstream of a K = 1 volume's first transfer, none beyond K + 3; the shader's
    /// piecewise form of C is the same function.
    #[test]
    fn the_near_share_is_what_the_far_transfers_leave() {
        for quintic in [true, false] {
            let b = |x: f32| if quintic { bspline5(x) } else { bspline3(x) };
            assert!(far_share(-3.0, quintic).abs() < 1e-6 && (far_share(3.0, quintic) - 1.0).abs() < 1e-6);
            let mut last = 0.0;
            for i in 0..=60 {
                let t = -3.0 + 0.1 * i as f32;
                let c = far_share(t, quintic);
                assert!(c >= last - 1e-6, "C not monotone at {t}");
                assert!(
                    (c - far_share(t - 1.0, quintic) - b(t)).abs() < 1e-5,
                    "C(t) − C(t − 1) ≠ B(t) at {t}"
                );
                last = c;
            }
        }
        assert!((bspline5(0.0) - 0.55).abs() < 1e-6 && (bspline5(1.0) - 26.0 / 120.0).abs() < 1e-6);
        let up = |d: f32, k: u32| near_share(Vec3::new(0.0, d, 0.0), Vec3::Y, k, 1);
        assert!((up(-3.0, 1) - 1.0).abs() < 1e-6 && up(4.0, 1).abs() < 1e-6 && up(5.0, 2).abs() < 1e-6);
        assert!((up(0.0, 1) - (1.0 - far_share(-1.0, false))).abs() < 1e-6);
        // A VPL facing −y: its light travels down, so a receiver above it is upstream.
        assert!((near_share(Vec3::new(0.0, 4.0, 0.0), -Vec3::Y, 1, 0) - 1.0).abs() < 1e-6);
        // The shader's piecewise form is the same function, beyond the support too.
        for i in -400..=400 {
            let t = 0.01 * i as f32 + 0.003;
            for quintic in [true, false] {
                let (a, b) = (far_share_basis(t, quintic), far_share(t, quintic));
                assert!((a - b).abs() < 2e-6, "far_share_basis({t}, {quintic}) = {a}, far_share {b}");
            }
        }
    }
}
