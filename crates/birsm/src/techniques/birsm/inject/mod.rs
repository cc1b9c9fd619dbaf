//! BIRSM injection (thesis §3.3, eqs. 3.3–3.5): scatters the RSM's texels into the slice images of
//! six families (±X, ±Y, ±Z) with integer atomics (`inject.wgsl`), then converts each family's
//! fixed-point sums to `rgba16float` slice images (`resolve.wgsl`): the flux and, with
//! [`BirsmSettings::directional`], the moments of the source positions.
//!
//! With [`BirsmSettings::rsm_block`] = B > 1 the RSM is first reduced, log2 B times over, to one
//! VPL per 2 × 2 block of the level below on one surface (`reduce.wgsl`, [`MergedRsm`]): the
//! scatter reads the coarsest VPLs, and then, level by level down to the RSM's texels, the VPLs
//! of the blocks that were not (all) merged.
//!
//! Input: [`RsmTargets`]. Output: level 0 of [`SliceImages`] (flux and moments).

use super::BirsmSettings;
use crate::passes::rsm::RsmViews;
use crate::passes::{buffer_entry, dispatch, layers_entry, params_entry, view_entry, LayeredTarget};
use crate::shaders;

/// Format of the slice images.
pub const SLICE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// One 2D-array texture per family (layer = slice) with its mip chain.
#[derive(Debug)]
pub struct SliceArray {
    /// The textures, families 2a + s.
    pub textures: [wgpu::Texture; 6],
    /// Views of all levels, for reading.
    pub views: [wgpu::TextureView; 6],
    /// One view per level, for writing (`levels[f][l]`).
    pub levels: [Vec<wgpu::TextureView>; 6],
}

impl SliceArray {
    fn new(device: &wgpu::Device, label: &str, resolution: u32, layers: u32, mips: u32) -> Self {
        let textures: [wgpu::Texture; 6] = std::array::from_fn(|f| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(&format!("{label}_{}", FAMILY_NAMES[f])),
                size: wgpu::Extent3d { width: resolution, height: resolution, depth_or_array_layers: layers },
                mip_level_count: mips,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: SLICE_FORMAT,
                usage: wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        });
        let view = |t: &wgpu::Texture, base: u32, count: Option<u32>| {
            t.create_view(&wgpu::TextureViewDescriptor {
                label: Some(&format!("{label}_view")),
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                base_mip_level: base,
                mip_level_count: count,
                ..Default::default()
            })
        };
        let views = std::array::from_fn(|f| view(&textures[f], 0, None));
        let levels = std::array::from_fn(|f| (0..mips).map(|l| view(&textures[f], l, Some(1))).collect());
        Self { textures, views, levels }
    }
}

/// The slice images of the six families, with their mip chains, and the injection buffers.
#[derive(Debug)]
pub struct SliceImages {
    /// Slices N per family.
    pub slices: u32,
    /// The slice-image level L of the textures' mip 0 ([`super::injection_level`]): mip m is
    /// level L + m, R >> (L + m) texels per side.
    pub first_level: u32,
    /// Mip 0's resolution, R >> L.
    pub resolution: u32,
    /// Mips: levels L … log2 R.
    pub mip_levels: u32,
    /// Whether the moments are injected ([`BirsmSettings::directional`]).
    pub directional: bool,
    /// Fixed-point sums per axis, `[sign][slice][v][u][word]` u32, 3 or 7 words a texel
    /// ([`BirsmSettings::injection_words`]).
    pub accumulators: [wgpu::Buffer; 3],
    /// The flux: (R >> L)² × N per family, mips down to 1 × 1.
    pub flux: SliceArray,
    /// The moments (moment space: Σ L·q in RGB, Σ L·(q_u² + q_v²) in alpha), same shape; a
    /// 1 × 1 placeholder that no shader reads without [`BirsmSettings::directional`].
    pub moments: SliceArray,
    /// Zeros of one family's level 0, copied over it before the resolve, which then writes the
    /// lit texels only ([`Self::sparse`]); `None` where a row (8R bytes) is not a multiple of
    /// wgpu's copy alignment (R < 32).
    pub zeros: Option<wgpu::Buffer>,
}

impl SliceImages {
    /// Whether level 0 is zeroed by a copy and the resolve skips empty texels.
    pub fn sparse(&self) -> bool {
        self.zeros.is_some()
    }
}

impl SliceImages {
    /// Allocates the slices for `settings` (validated), from level `first_level` up
    /// ([`super::injection_level`]).
    pub fn new(device: &wgpu::Device, settings: &BirsmSettings, first_level: u32) -> Self {
        let n = settings.slices;
        let (r, mips) = (settings.slice_resolution >> first_level, settings.mip_levels() - first_level);
        let accumulators = std::array::from_fn(|a| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("birsm_inject_accumulator_{}", ["x", "y", "z"][a])),
                size: settings.injection_buffer_bytes() >> (2 * first_level),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        let flux = SliceArray::new(device, "birsm_slices", r, n, mips);
        let moments = if settings.directional {
            SliceArray::new(device, "birsm_slice_moments", r, n, mips)
        } else {
            SliceArray::new(device, "birsm_slice_moments_unused", 1, 1, 1)
        };
        let row = 8 * r;
        let zeros = (row % wgpu::COPY_BYTES_PER_ROW_ALIGNMENT == 0).then(|| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("birsm_slice_zeros"),
                size: u64::from(row) * u64::from(r) * u64::from(n),
                usage: wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        });
        Self {
            slices: n,
            first_level,
            resolution: r,
            mip_levels: mips,
            directional: settings.directional,
            accumulators,
            flux,
            moments,
            zeros,
        }
    }
}

/// Names of the families 2a + s, for labels and debug images.
pub const FAMILY_NAMES: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

/// A set of VPLs (the RSM, or the level of merged VPLs below) reduced to one VPL per 2 × 2 block
/// (`reduce.wgsl`): ⌈res/2⌉² texels of world position with the merge weight α in w
/// (`rgba32float`), normal and flux α·Σ Φ (`rgba16float`).
#[derive(Debug)]
pub struct MergedRsm {
    /// Texels per side.
    pub resolution: u32,
    /// Position, α (a layer per light view, as the RSM's).
    pub position: LayeredTarget,
    /// Normal.
    pub normal: LayeredTarget,
    /// Flux.
    pub flux: LayeredTarget,
    /// The blocks not wholly merged: the fallback's indirect dispatch (x, y, z), their count,
    /// then one u32 per block (`reduce.wgsl` `rest`).
    pub rest: wgpu::Buffer,
}

impl MergedRsm {
    /// Allocates the reduction of `rsm_resolution`² VPLs in `layers` layers.
    pub fn new(device: &wgpu::Device, rsm_resolution: u32, layers: u32) -> Self {
        let r = rsm_resolution.div_ceil(2);
        let usage = wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::COPY_SRC;
        let target = |label: &str, format| LayeredTarget::new(device, label, (r, r), layers, format, usage);
        Self {
            resolution: r,
            position: target("birsm_merged_rsm_position", wgpu::TextureFormat::Rgba32Float),
            normal: target("birsm_merged_rsm_normal", wgpu::TextureFormat::Rgba16Float),
            flux: target("birsm_merged_rsm_flux", wgpu::TextureFormat::Rgba16Float),
            rest: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("birsm_merged_rsm_rest"),
                size: 4 * (4 + u64::from(r) * u64::from(r) * u64::from(layers)),
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::INDIRECT
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
        }
    }

    /// Its VPLs, as the next level's reduction and the scatter read them.
    pub fn views(&self, layers: u32) -> RsmViews<'_> {
        RsmViews {
            position: &self.position.view,
            normal: &self.normal.view,
            flux: &self.flux.view,
            resolution: self.resolution,
            layers,
        }
    }
}

/// Mirror of WGSL `ReduceParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ReduceParams {
    /// Volume minimum corner.
    pub volume_min: [f32; 4],
    /// 1 / volume size.
    pub volume_inv_size: [f32; 4],
    /// RSM resolution.
    pub rsm_resolution: u32,
    /// Cells per axis within whose half-texel a 2 × 2 block counts as one surface (`merge_cells`).
    pub merge_cells: u32,
    /// Unused.
    pub unused0: u32,
    /// Unused.
    pub unused1: u32,
}

/// One level of the 2 × 2 reduction: its output and bind groups — the reduction itself, and the
/// scatter of its VPLs (of all of them at the coarsest level; else, as the fallback of the level
/// above, of those its blocks did not wholly merge).
#[derive(Debug)]
pub struct MergeGroups {
    /// What `reduce.wgsl` writes.
    pub rsm: MergedRsm,
    /// `reduce.wgsl`.
    pub reduce: wgpu::BindGroup,
    /// `inject.wgsl` over [`Self::rsm`].
    pub inject: wgpu::BindGroup,
}

/// Mirror of WGSL `InjectParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct InjectParams {
    /// Volume minimum corner.
    pub volume_min: [f32; 4],
    /// 1 / volume size.
    pub volume_inv_size: [f32; 4],
    /// Slices N.
    pub slices: u32,
    /// Slice resolution R (level 0, which each VPL is splatted over).
    pub resolution: u32,
    /// 1 = dominant-axis injection (the thesis).
    pub dominant: u32,
    /// Resolution of the RSM (or of the merged RSM) read.
    pub rsm_resolution: u32,
    /// Fixed-point scale, the moments' scale.
    pub scale: [f32; 4],
    /// Moment-space aspect / moment unit.
    pub moments: [f32; 4],
    /// The texels written: [R >> L, L ([`super::injection_level`]), 0, 0].
    pub grid: [u32; 4],
}

/// Mirror of WGSL `ResolveParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ResolveParams {
    /// Slices N.
    pub slices: u32,
    /// The slice images' finest resolution, R >> L.
    pub resolution: u32,
    /// 1 = the family travels along −a.
    pub negative: u32,
    /// Axis a of the family.
    pub axis: u32,
    /// Fixed-point scale, the moments' scale, the moment unit, 4^−L (a level-L texel holds the
    /// mean of its level-0 texels).
    pub scale: [f32; 4],
    /// Moment-space aspect; w: 1 when level 0 is zeroed by a copy and empty texels are skipped.
    pub aspect: [f32; 4],
}

/// The injection and resolve pipelines.
#[derive(Debug)]
pub struct InjectPass {
    /// Without and with moments (`DIRECTIONAL`).
    inject: [wgpu::ComputePipeline; 2],
    /// The same with `FALLBACK` (the texels' unmerged shares).
    fallback: [wgpu::ComputePipeline; 2],
    /// The 2 × 2 reduction.
    reduce: wgpu::ComputePipeline,
    /// Layout of the reduction.
    pub reduce_layout: wgpu::BindGroupLayout,
    /// Without and with moments.
    resolve: [wgpu::ComputePipeline; 2],
    /// Layout of the injection.
    pub inject_layout: wgpu::BindGroupLayout,
    /// Layout of the resolve.
    pub resolve_layout: wgpu::BindGroupLayout,
}

impl InjectPass {
    /// The WGSL of the scatter.
    pub fn inject_source() -> String {
        shaders::compose(&[include_str!("inject.wgsl")])
    }

    /// The WGSL of the reduction.
    pub fn reduce_source() -> String {
        shaders::compose(&[include_str!("reduce.wgsl")])
    }

    /// The WGSL of the resolve.
    pub fn resolve_source() -> String {
        shaders::compose(&[shaders::PLANE_SHARE, include_str!("resolve.wgsl")])
    }

    /// Builds the pipelines.
    pub fn new(device: &wgpu::Device) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let inject_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_inject_layout"),
            entries: &[
                layers_entry(0, compute),
                layers_entry(1, compute),
                layers_entry(2, compute),
                crate::passes::storage_entry_rw(3, false),
                crate::passes::storage_entry_rw(4, false),
                crate::passes::storage_entry_rw(5, false),
                params_entry(6, compute),
                layers_entry(7, compute),
                crate::passes::storage_entry_rw(8, true),
            ],
        });
        let storage = |binding, format| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: compute,
            ty: wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format,
                view_dimension: wgpu::TextureViewDimension::D2Array,
            },
            count: None,
        };
        let reduce_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_inject_reduce_layout"),
            entries: &[
                layers_entry(0, compute),
                layers_entry(1, compute),
                layers_entry(2, compute),
                params_entry(3, compute),
                storage(4, wgpu::TextureFormat::Rgba32Float),
                storage(5, wgpu::TextureFormat::Rgba16Float),
                storage(6, wgpu::TextureFormat::Rgba16Float),
                crate::passes::storage_entry_rw(7, false),
            ],
        });
        let resolve_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_inject_resolve_layout"),
            entries: &[
                crate::passes::storage_entry_rw(0, true),
                crate::passes::storage_texture_entry(1, wgpu::TextureViewDimension::D2Array),
                params_entry(2, compute),
                crate::passes::storage_texture_entry(3, wgpu::TextureViewDimension::D2Array),
            ],
        });
        let inject_module = shaders::module(device, "birsm_inject_shader", Self::inject_source());
        let resolve_module = shaders::module(device, "birsm_inject_resolve_shader", Self::resolve_source());
        let reduce_module = shaders::module(device, "birsm_inject_reduce_shader", Self::reduce_source());
        let variants = |label: &str,
                        module: &wgpu::ShaderModule,
                        entry: &str,
                        layout: &wgpu::BindGroupLayout,
                        extra: &[(&str, f64)]| {
            [false, true].map(|on| {
                let mut constants = vec![("DIRECTIONAL", on as u32 as f64)];
                constants.extend_from_slice(extra);
                let label = format!("{label}{}_pipeline", if on { "_directional" } else { "" });
                crate::passes::compute_pipeline_with(device, &label, module, entry, &[layout], &constants)
            })
        };
        let reduce = crate::passes::compute_pipeline_with(
            device,
            "birsm_inject_reduce_pipeline",
            &reduce_module,
            "cs_reduce",
            &[&reduce_layout],
            &[],
        );
        Self {
            inject: variants("birsm_inject", &inject_module, "cs_inject", &inject_layout, &[]),
            fallback: variants(
                "birsm_inject_fallback",
                &inject_module,
                "cs_fallback",
                &inject_layout,
                &[("FALLBACK", 1.0)],
            ),
            reduce,
            reduce_layout,
            resolve: variants("birsm_inject_resolve", &resolve_module, "cs_resolve", &resolve_layout, &[]),
            inject_layout,
            resolve_layout,
        }
    }

    /// Bind group of the scatter of the VPLs (position, normal, flux) `vpls`; `merged` is
    /// [`MergedRsm::position`] and `rest` [`MergedRsm::rest`] with the reduction (any 2D-array
    /// float texture and storage buffer without).
    pub fn bind_inject(
        &self,
        device: &wgpu::Device,
        vpls: [&wgpu::TextureView; 3],
        slices: &SliceImages,
        params: &wgpu::Buffer,
        (merged, rest): (&wgpu::TextureView, &wgpu::Buffer),
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_inject_bind_group"),
            layout: &self.inject_layout,
            entries: &[
                view_entry(0, vpls[0]),
                view_entry(1, vpls[1]),
                view_entry(2, vpls[2]),
                buffer_entry(3, &slices.accumulators[0]),
                buffer_entry(4, &slices.accumulators[1]),
                buffer_entry(5, &slices.accumulators[2]),
                buffer_entry(6, params),
                view_entry(7, merged),
                buffer_entry(8, rest),
            ],
        })
    }

    /// Bind group of the reduction of `rsm` into `merged`.
    pub fn bind_reduce(
        &self,
        device: &wgpu::Device,
        rsm: RsmViews<'_>,
        merged: &MergedRsm,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_inject_reduce_bind_group"),
            layout: &self.reduce_layout,
            entries: &[
                view_entry(0, rsm.position),
                view_entry(1, rsm.normal),
                view_entry(2, rsm.flux),
                buffer_entry(3, params),
                view_entry(4, &merged.position.view),
                view_entry(5, &merged.normal.view),
                view_entry(6, &merged.flux.view),
                buffer_entry(7, &merged.rest),
            ],
        })
    }

    /// Bind group of family `f`'s resolve.
    pub fn bind_resolve(
        &self,
        device: &wgpu::Device,
        slices: &SliceImages,
        f: usize,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&format!("birsm_inject_resolve_bind_group_{}", FAMILY_NAMES[f])),
            layout: &self.resolve_layout,
            entries: &[
                buffer_entry(0, &slices.accumulators[f / 2]),
                view_entry(1, &slices.flux.levels[f][0]),
                buffer_entry(2, params),
                view_entry(3, &slices.moments.levels[f][0]),
            ],
        })
    }

    /// Clears the sums, scatters the RSM (reduced first by each of `merge` in turn, [`MergeGroups`])
    /// and resolves every family's level 0.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        slices: &SliceImages,
        (rsm_resolution, layers): (u32, u32),
        inject: &wgpu::BindGroup,
        merge: &[MergeGroups],
        resolve: &[wgpu::BindGroup; 6],
    ) {
        for buffer in &slices.accumulators {
            encoder.clear_buffer(buffer, 0, None);
        }
        let g = rsm_resolution.div_ceil(8);
        let d = slices.directional as usize;
        match merge.last() {
            None => dispatch(encoder, "birsm_inject_pass", &self.inject[d], &[(inject, [g, g, layers])]),
            Some(top) => {
                for m in merge {
                    let h = m.rsm.resolution.div_ceil(8);
                    // The list's dispatch and count; its entries are overwritten.
                    encoder.clear_buffer(&m.rsm.rest, 0, Some(16));
                    dispatch(
                        encoder,
                        "birsm_inject_reduce_pass",
                        &self.reduce,
                        &[(&m.reduce, [h, h, layers])],
                    );
                }
                let h = top.rsm.resolution.div_ceil(8);
                dispatch(
                    encoder,
                    "birsm_inject_merged_pass",
                    &self.inject[d],
                    &[(&top.inject, [h, h, layers])],
                );
                // Down the levels: the VPLs below each level's blocks not wholly merged, with
                // the share their block did not take.
                for (i, m) in merge.iter().enumerate().rev() {
                    let below = if i == 0 { inject } else { &merge[i - 1].inject };
                    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some("birsm_inject_fallback_pass"),
                        timestamp_writes: None,
                    });
                    pass.set_pipeline(&self.fallback[d]);
                    pass.set_bind_group(0, below, &[]);
                    pass.dispatch_workgroups_indirect(&m.rsm.rest, 0);
                }
            }
        }
        if let Some(zeros) = &slices.zeros {
            let (r, n) = (slices.resolution, slices.slices);
            let arrays: &[&SliceArray] =
                if slices.directional { &[&slices.flux, &slices.moments] } else { &[&slices.flux] };
            for texture in arrays.iter().flat_map(|a| &a.textures) {
                encoder.copy_buffer_to_texture(
                    wgpu::TexelCopyBufferInfo {
                        buffer: zeros,
                        layout: wgpu::TexelCopyBufferLayout {
                            offset: 0,
                            bytes_per_row: Some(8 * r),
                            rows_per_image: Some(r),
                        },
                    },
                    texture.as_image_copy(),
                    wgpu::Extent3d { width: r, height: r, depth_or_array_layers: n },
                );
            }
        }
        let r = slices.resolution.div_ceil(8);
        let work: Vec<_> = resolve.iter().map(|bg| (bg, [r, r, slices.slices])).collect();
        dispatch(encoder, "birsm_inject_resolve_pass", &self.resolve[d], &work);
    }
}
