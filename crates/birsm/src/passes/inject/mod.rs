//! BIRSM injection (thesis §3.3, eqs. 3.3–3.5): scatters the RSM's texels into the slice images of
//! six families (±X, ±Y, ±Z) with integer atomics (`inject.wgsl`), then converts each family's
//! fixed-point sums to `rgba16float` slice images (`resolve.wgsl`).
//!
//! Input: [`RsmTargets`]. Output: level 0 of [`SliceImages`].

use super::rsm::RsmTargets;
use super::{buffer_entry, dispatch, params_entry, texture_entry, view_entry};
use crate::shaders;
use crate::techniques::birsm::BirsmSettings;

/// Format of the slice images.
pub const SLICE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The slice images of the six families, with their mip chains, and the injection buffers.
#[derive(Debug)]
pub struct SliceImages {
    /// Slices N per family.
    pub slices: u32,
    /// Level-0 resolution R.
    pub resolution: u32,
    /// Mip levels.
    pub mip_levels: u32,
    /// Fixed-point sums per axis, `[sign][slice][v][u][rgb]` u32.
    pub accumulators: [wgpu::Buffer; 3],
    /// One R × R × N 2D-array texture per family 2a + s, full mip chain.
    pub textures: [wgpu::Texture; 6],
    /// Views of all levels, for reading.
    pub views: [wgpu::TextureView; 6],
    /// One view per level, for writing (`levels[f][l]`).
    pub levels: [Vec<wgpu::TextureView>; 6],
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
        let textures: [wgpu::Texture; 6] = std::array::from_fn(|f| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(&format!("birsm_slices_{}", FAMILY_NAMES[f])),
                size: wgpu::Extent3d { width: r, height: r, depth_or_array_layers: n },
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
                label: Some("birsm_slices_view"),
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                base_mip_level: base,
                mip_level_count: count,
                ..Default::default()
            })
        };
        let views = std::array::from_fn(|f| view(&textures[f], 0, None));
        let levels = std::array::from_fn(|f| (0..mips).map(|l| view(&textures[f], l, Some(1))).collect());
        Self { slices: n, resolution: r, mip_levels: mips, accumulators, textures, views, levels }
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
    /// Fixed-point scale.
    pub scale: [f32; 4],
}

/// Mirror of WGSL `ResolveParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ResolveParams {
    /// N, R, sign, unused.
    pub config: [u32; 4],
    /// Fixed-point scale.
    pub scale: [f32; 4],
}

/// The injection and resolve pipelines.
#[derive(Debug)]
pub struct InjectPass {
    inject: wgpu::ComputePipeline,
    resolve: wgpu::ComputePipeline,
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
            ],
        });
        let inject_module = shaders::module(device, "birsm_inject_shader", Self::inject_source());
        let resolve_module = shaders::module(device, "birsm_inject_resolve_shader", Self::resolve_source());
        Self {
            inject: super::compute_pipeline(
                device,
                "birsm_inject_pipeline",
                &inject_module,
                "cs_inject",
                &inject_layout,
            ),
            resolve: super::compute_pipeline(
                device,
                "birsm_inject_resolve_pipeline",
                &resolve_module,
                "cs_resolve",
                &resolve_layout,
            ),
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
                view_entry(1, &slices.levels[f][0]),
                buffer_entry(2, params),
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
        dispatch(encoder, "birsm_inject_pass", &self.inject, &[(inject, [g, g, 1])]);
        let r = slices.resolution.div_ceil(8);
        let work: Vec<_> = resolve.iter().map(|bg| (bg, [r, r, slices.slices])).collect();
        dispatch(encoder, "birsm_inject_resolve_pass", &self.resolve, &work);
    }
}
