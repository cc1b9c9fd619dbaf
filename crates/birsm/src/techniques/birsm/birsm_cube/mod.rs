//! BIRSM ambient cube (with directional transfer): the six family volumes, their moments and the
//! directional weights turned, once per light change, into the irradiance of the six axis
//! normals ±X, ±Y, ±Z on an N³ world-aligned grid (`birsm_cube.wgsl`), so that the gather reads
//! at most three volumes a pixel instead of flux and moments of six. It runs with the
//! light-dependent stages and is kept by the static-light cache. With occlusion each family is
//! also attenuated by the surfaces parallel to its axis between the cell and its mean source
//! ([`Opacity::lateral_depth`](super::opacity::Opacity::lateral_depth)), once per block of
//! [`LATERAL_BLOCK`](super::opacity::LATERAL_BLOCK)³ cells.
//!
//! Input: [`LightVolume`] (flux and moments), the scene's opacity. Output: [`AmbientCube`].

use super::propagate::LightVolume;
use crate::passes::{buffer_entry, dispatch, params_entry, texture_entry_dim, view_entry};
use crate::shaders;

/// Replicated edge cells on each side of a face's block along z in the [`AmbientCube`] atlas:
/// the tricubic read reaches two cells beyond the cell it falls in, and the gather clamps its
/// coordinate to one cell outside the grid, so three reproduce clamp-to-edge exactly
/// (birsm_gather.wgsl `cube_coord`).
pub const CUBE_PAD: u32 = 3;

/// The ambient cube: the RGB irradiance of the normals +X, −X, +Y, −Y, +Z, −Z (face 2b + s) on an
/// N³ world grid (x, y, z), stored as one atlas texture of N × N × 6 (N + 2·[`CUBE_PAD`]): face
/// f's cells z = 0..N at depth f·(N + 2P) + P + z, its edge cells repeated P times on each side.
/// One texture lets the gather pick a face by arithmetic instead of a branch between six
/// bindings (a CPU rasteriser runs both sides of a branch that lanes disagree on).
#[derive(Debug)]
pub struct AmbientCube {
    /// Cells per axis N.
    pub size: u32,
    /// The atlas.
    pub texture: wgpu::Texture,
    /// Its view.
    pub view: wgpu::TextureView,
}

impl AmbientCube {
    /// Allocates the atlas of an N³ cube.
    pub fn new(device: &wgpu::Device, label: &str, size: u32) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 * Self::block(size) },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: super::propagate::VOLUME_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::STORAGE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some(&format!("{label}_view")),
            ..Default::default()
        });
        Self { size, texture, view }
    }

    /// Depth of one face's block in the atlas, N + 2·[`CUBE_PAD`].
    pub fn block(size: u32) -> u32 {
        size + 2 * CUBE_PAD
    }
}

/// Mirror of WGSL `CubeParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CubeParams {
    /// Irradiance per volume unit for slices along x, y, z.
    pub family_scale: [f32; 4],
    /// Moment-space aspect.
    pub aspect: [f32; 4],
    /// Cells per axis N.
    pub cells: u32,
    /// Receiver weight: 0 = cosine, 1 = hemisphere.
    pub hemisphere: u32,
    /// Atlas padding P ([`CUBE_PAD`]).
    pub cube_pad: u32,
    /// 1 with occlusion: the lateral attenuation ([`Opacity::lateral_depth`](super::opacity::Opacity::lateral_depth)).
    pub occlusion: u32,
}

/// The ambient-cube pipeline.
#[derive(Debug)]
pub struct AmbientCubePass {
    pipeline: wgpu::ComputePipeline,
    /// Layout: families, sampler, moments, params, output, opacity.
    pub layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

impl AmbientCubePass {
    /// The WGSL.
    pub fn source() -> String {
        shaders::compose(&[include_str!("birsm_cube.wgsl")])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let volume = |i| texture_entry_dim(i, compute, wgpu::TextureViewDimension::D3, true);
        let mut entries: Vec<_> = (0..6).map(volume).collect();
        entries.push(crate::passes::sampler_entry(6, compute));
        entries.extend((7..13).map(volume));
        entries.push(params_entry(13, compute));
        entries.push(crate::passes::storage_texture_entry(14, wgpu::TextureViewDimension::D3));
        entries.extend(
            (15..18).map(|i| texture_entry_dim(i, compute, wgpu::TextureViewDimension::D2Array, true)),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_cube_layout"),
            entries: &entries,
        });
        let module = shaders::module(device, "birsm_cube_shader", Self::source());
        let pipeline =
            crate::passes::compute_pipeline(device, "birsm_cube_pipeline", &module, "cs_cube", &layout);
        // Trilinear within a level, and the opacity's levels blended by the fraction of the
        // level, as the model reads them (the volumes have one level).
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("birsm_cube_sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        Self { pipeline, layout, sampler }
    }

    /// Bind group writing `out` from `light`, with the scene's `opacity` (placeholders without
    /// occlusion).
    pub fn bind(
        &self,
        device: &wgpu::Device,
        light: &LightVolume,
        params: &wgpu::Buffer,
        out: &AmbientCube,
        opacity: &super::propagate::OpacityTextures,
    ) -> wgpu::BindGroup {
        let mut entries: Vec<_> = (0..6).map(|f| view_entry(f as u32, &light.views[f])).collect();
        entries.push(wgpu::BindGroupEntry {
            binding: 6,
            resource: wgpu::BindingResource::Sampler(&self.sampler),
        });
        entries.extend((0..6).map(|f| view_entry(7 + f as u32, &light.moment_views[f])));
        entries.push(buffer_entry(13, params));
        entries.push(view_entry(14, &out.view));
        entries.extend((0..3).map(|a| view_entry(15 + a as u32, &opacity.views[a])));
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_cube_bind_group"),
            layout: &self.layout,
            entries: &entries,
        })
    }

    /// Records the six normals, one dispatch for all.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, out: &AmbientCube, group: &wgpu::BindGroup) {
        // One invocation per block of LATERAL_BLOCK³ cells, 4³ a workgroup; the edge cells also
        // fill the atlas's padding.
        let g = out.size.div_ceil(super::opacity::LATERAL_BLOCK).div_ceil(4);
        dispatch(encoder, "birsm_cube_pass", &self.pipeline, &[(group, [g, g, g])]);
    }
}
