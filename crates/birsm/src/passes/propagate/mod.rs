//! BIRSM propagation transfer (thesis eqs. 3.1–3.2): for each family, every slice sums the light
//! of the T slices behind it, each read at the mip level whose spread matches a Lambertian
//! emitter at that distance (`propagate.wgsl`), into the family's 3D light volume.
//!
//! Input: [`SliceImages`] with mips, the per-axis transfer lods. Output: [`LightVolume`].

use super::inject::{SliceImages, FAMILY_NAMES};
use super::{buffer_entry, dispatch, params_entry, view_entry};
use crate::shaders;
use crate::techniques::birsm::BirsmSettings;

/// Format of the light volume.
pub const VOLUME_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// One V × V × N 3D texture per family: the light arriving at each slice, in (u, v, slice).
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
}

impl LightVolume {
    /// Allocates the volume for `settings`.
    pub fn new(device: &wgpu::Device, settings: &BirsmSettings) -> Self {
        let (v, n) = (settings.volume_resolution(), settings.slices);
        let textures: [wgpu::Texture; 6] = std::array::from_fn(|f| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(&format!("birsm_light_volume_{}", FAMILY_NAMES[f])),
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
        let views = std::array::from_fn(|f| textures[f].create_view(&Default::default()));
        Self { resolution: v, slices: n, textures, views }
    }
}

/// Mirror of WGSL `PropagateParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PropagateParams {
    /// Axis, negative (0/1), N, T.
    pub config: [u32; 4],
    /// R, V, mip levels, offset of the axis' lods.
    pub sizes: [u32; 4],
}

/// The propagation pipeline.
#[derive(Debug)]
pub struct PropagatePass {
    pipeline: wgpu::ComputePipeline,
    /// Layout: slices, lods, params, volume.
    pub layout: wgpu::BindGroupLayout,
}

impl PropagatePass {
    /// The WGSL.
    pub fn source() -> String {
        shaders::compose(&[include_str!("propagate.wgsl")])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_propagate_layout"),
            entries: &[
                super::texture_entry_dim(0, compute, wgpu::TextureViewDimension::D2Array, false),
                super::storage_entry_rw(1, true),
                params_entry(2, compute),
                super::storage_texture_entry(3, wgpu::TextureViewDimension::D3),
            ],
        });
        let module = shaders::module(device, "birsm_propagate_shader", Self::source());
        Self {
            pipeline: super::compute_pipeline(
                device,
                "birsm_propagate_pipeline",
                &module,
                "cs_propagate",
                &layout,
            ),
            layout,
        }
    }

    /// Bind group of family `f`.
    pub fn bind(
        &self,
        device: &wgpu::Device,
        slices: &SliceImages,
        lods: &wgpu::Buffer,
        params: &wgpu::Buffer,
        out: &LightVolume,
        f: usize,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&format!("birsm_propagate_bind_group_{}", FAMILY_NAMES[f])),
            layout: &self.layout,
            entries: &[
                view_entry(0, &slices.views[f]),
                buffer_entry(1, lods),
                buffer_entry(2, params),
                view_entry(3, &out.views[f]),
            ],
        })
    }

    /// Records the transfer of all six families.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        out: &LightVolume,
        groups: &[wgpu::BindGroup; 6],
    ) {
        let (v, n) = (out.resolution.div_ceil(4), out.slices.div_ceil(4));
        let work: Vec<_> = groups.iter().map(|g| (g, [v, v, n])).collect();
        dispatch(encoder, "birsm_propagate_pass", &self.pipeline, &work);
    }
}
