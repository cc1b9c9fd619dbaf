//! BIRSM injection (thesis §3.3, eqs. 3.3–3.5): scatters the RSM's texels into the slice images of
//! six families (±X, ±Y, ±Z) with integer atomics (`inject.wgsl`), then converts each family's
//! fixed-point sums to `rgba16float` slice images (`resolve.wgsl`): the flux and, with
//! [`BirsmSettings::directional`], the moments of the source positions.
//!
//! Input: [`RsmTargets`]. Output: level 0 of [`SliceImages`] (flux and moments).

use super::rsm::RsmTargets;
use super::{buffer_entry, dispatch, params_entry, texture_entry, view_entry};
use crate::shaders;
use crate::techniques::birsm::BirsmSettings;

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
                    | wgpu::TextureUsages::COPY_SRC,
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
    /// Level-0 resolution R.
    pub resolution: u32,
    /// Mip levels.
    pub mip_levels: u32,
    /// Whether the moments are injected ([`BirsmSettings::directional`]).
    pub directional: bool,
    /// Fixed-point sums per axis, `[sign][slice][v][u][word]` u32, 3 or 7 words a texel
    /// ([`BirsmSettings::injection_words`]).
    pub accumulators: [wgpu::Buffer; 3],
    /// The flux: R × R × N per family, full mip chain.
    pub flux: SliceArray,
    /// The moments (moment space: Σ L·q in RGB, Σ L·(q_u² + q_v²) in alpha), same shape; a
    /// 1 × 1 placeholder that no shader reads without [`BirsmSettings::directional`].
    pub moments: SliceArray,
}

impl SliceImages {
    /// Allocates the slices for `settings` (validated).
    pub fn new(device: &wgpu::Device, settings: &BirsmSettings) -> Self {
        let (n, r, mips) = (settings.slices, settings.slice_resolution, settings.mip_levels());
        let accumulators = std::array::from_fn(|a| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("birsm_inject_accumulator_{}", ["x", "y", "z"][a])),
                size: settings.injection_buffer_bytes(),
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
        Self {
            slices: n,
            resolution: r,
            mip_levels: mips,
            directional: settings.directional,
            accumulators,
            flux,
            moments,
        }
    }
}

/// Names of the families 2a + s, for labels and debug images.
pub const FAMILY_NAMES: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

/// Mirror of WGSL `InjectParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct InjectParams {
    /// Volume minimum corner.
    pub volume_min: [f32; 4],
    /// 1 / volume size.
    pub volume_inv_size: [f32; 4],
    /// N, R, dominant (0/1), RSM resolution.
    pub config: [u32; 4],
    /// Fixed-point scale, the moments' scale.
    pub scale: [f32; 4],
    /// Moment-space aspect / moment unit.
    pub moments: [f32; 4],
}

/// Mirror of WGSL `ResolveParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ResolveParams {
    /// N, R, sign, axis.
    pub config: [u32; 4],
    /// Fixed-point scale, the moments' scale, the moment unit.
    pub scale: [f32; 4],
    /// Moment-space aspect.
    pub aspect: [f32; 4],
}

/// The injection and resolve pipelines.
#[derive(Debug)]
pub struct InjectPass {
    /// Without and with moments (`DIRECTIONAL`).
    inject: [wgpu::ComputePipeline; 2],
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

    /// The WGSL of the resolve.
    pub fn resolve_source() -> String {
        shaders::compose(&[include_str!("resolve.wgsl")])
    }

    /// Builds the pipelines.
    pub fn new(device: &wgpu::Device) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let inject_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_inject_layout"),
            entries: &[
                texture_entry(0, compute),
                texture_entry(1, compute),
                texture_entry(2, compute),
                super::storage_entry_rw(3, false),
                super::storage_entry_rw(4, false),
                super::storage_entry_rw(5, false),
                params_entry(6, compute),
            ],
        });
        let resolve_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_inject_resolve_layout"),
            entries: &[
                super::storage_entry_rw(0, true),
                super::storage_texture_entry(1, wgpu::TextureViewDimension::D2Array),
                params_entry(2, compute),
                super::storage_texture_entry(3, wgpu::TextureViewDimension::D2Array),
            ],
        });
        let inject_module = shaders::module(device, "birsm_inject_shader", Self::inject_source());
        let resolve_module = shaders::module(device, "birsm_inject_resolve_shader", Self::resolve_source());
        let variants =
            |label: &str, module: &wgpu::ShaderModule, entry: &str, layout: &wgpu::BindGroupLayout| {
                [false, true].map(|on| {
                    let constants = [("DIRECTIONAL", on as u32 as f64)];
                    let label = format!("{label}{}_pipeline", if on { "_directional" } else { "" });
                    super::compute_pipeline_with(device, &label, module, entry, &[layout], &constants)
                })
            };
        Self {
            inject: variants("birsm_inject", &inject_module, "cs_inject", &inject_layout),
            resolve: variants("birsm_inject_resolve", &resolve_module, "cs_resolve", &resolve_layout),
            inject_layout,
            resolve_layout,
        }
    }

    /// Bind group of the scatter.
    pub fn bind_inject(
        &self,
        device: &wgpu::Device,
        rsm: &RsmTargets,
        slices: &SliceImages,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_inject_bind_group"),
            layout: &self.inject_layout,
            entries: &[
                view_entry(0, &rsm.position.view),
                view_entry(1, &rsm.normal.view),
                view_entry(2, &rsm.flux.view),
                buffer_entry(3, &slices.accumulators[0]),
                buffer_entry(4, &slices.accumulators[1]),
                buffer_entry(5, &slices.accumulators[2]),
                buffer_entry(6, params),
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

    /// Clears the sums, scatters the RSM and resolves every family's level 0.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        slices: &SliceImages,
        rsm_resolution: u32,
        inject: &wgpu::BindGroup,
        resolve: &[wgpu::BindGroup; 6],
    ) {
        for buffer in &slices.accumulators {
            encoder.clear_buffer(buffer, 0, None);
        }
        let g = rsm_resolution.div_ceil(8);
        let d = slices.directional as usize;
        dispatch(encoder, "birsm_inject_pass", &self.inject[d], &[(inject, [g, g, 1])]);
        let r = slices.resolution.div_ceil(8);
        let work: Vec<_> = resolve.iter().map(|bg| (bg, [r, r, slices.slices])).collect();
        dispatch(encoder, "birsm_inject_resolve_pass", &self.resolve[d], &work);
    }
}
