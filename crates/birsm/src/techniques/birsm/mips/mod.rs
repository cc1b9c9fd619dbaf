//! BIRSM mip chains (thesis §3.4), level by level, for all slices of every family (`mips.wgsl`),
//! flux and moments alike: each texel's light split linearly between the two coarser texels
//! nearest to it, per axis ([`super::MIP_TAPS`]: each level keeps the light's centroid, where a
//! 2 × 2 box average put it at the coarse texel's centre), times the share the coarser level's
//! spread keeps in the plane over the finer one's ([`super::mip_child_weight`]; docs/birsm.md
//! "The plane's edges"). Slice texels hold flux per level-0 texel.
//!
//! Input and output: [`SliceImages`] (level 0 → all levels).

use super::inject::{SliceArray, SliceImages, FAMILY_NAMES};
use crate::passes::{dispatch, view_entry};
use crate::shaders;

/// The downsampling pipeline.
#[derive(Debug)]
pub struct MipsPass {
    pipeline: wgpu::ComputePipeline,
    /// Layout: source level (read), destination level (storage), the bilinear sampler.
    pub layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

impl MipsPass {
    /// The WGSL.
    pub fn source() -> String {
        shaders::compose(&[include_str!("mips.wgsl")])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_mips_layout"),
            entries: &[
                crate::passes::texture_entry_dim(
                    0,
                    wgpu::ShaderStages::COMPUTE,
                    wgpu::TextureViewDimension::D2Array,
                    true,
                ),
                crate::passes::storage_texture_entry(1, wgpu::TextureViewDimension::D2Array),
                crate::passes::sampler_entry(2, wgpu::ShaderStages::COMPUTE),
                crate::passes::storage_entry(3, wgpu::ShaderStages::COMPUTE),
            ],
        });
        let module = shaders::module(device, "birsm_mips_shader", Self::source());
        Self {
            pipeline: crate::passes::compute_pipeline(
                device,
                "birsm_mips_pipeline",
                &module,
                "cs_downsample",
                &layout,
            ),
            layout,
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("birsm_mips_sampler"),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                ..Default::default()
            }),
        }
    }

    /// Bind groups `[family][level − 1]` writing level `level` from `level − 1` of `array`
    /// (the flux or the moments of `slices`).
    pub fn bind(
        &self,
        device: &wgpu::Device,
        slices: &SliceImages,
        array: &SliceArray,
    ) -> [Vec<wgpu::BindGroup>; 6] {
        // Per level written, its source level's child weights per texel index (one axis).
        let weights: Vec<wgpu::Buffer> = (1..slices.mip_levels as usize)
            .map(|l| {
                let size = (slices.resolution >> (l - 1)).max(1) as usize;
                let w = 1.0 / size as f32;
                let weights: Vec<f32> =
                    (0..size).map(|t| super::mip_child_weight((t as f32 + 0.5) * w, w)).collect();
                wgpu::util::DeviceExt::create_buffer_init(
                    device,
                    &wgpu::util::BufferInitDescriptor {
                        label: Some(&format!("birsm_mips_child_weights_{l}")),
                        contents: bytemuck::cast_slice(&weights),
                        usage: wgpu::BufferUsages::STORAGE,
                    },
                )
            })
            .collect();
        std::array::from_fn(|f| {
            (1..slices.mip_levels as usize)
                .map(|l| {
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some(&format!("birsm_mips_bind_group_{}_{l}", FAMILY_NAMES[f])),
                        layout: &self.layout,
                        entries: &[
                            view_entry(0, &array.levels[f][l - 1]),
                            view_entry(1, &array.levels[f][l]),
                            wgpu::BindGroupEntry {
                                binding: 2,
                                resource: wgpu::BindingResource::Sampler(&self.sampler),
                            },
                            crate::passes::buffer_entry(3, &weights[l - 1]),
                        ],
                    })
                })
                .collect()
        })
    }

    /// Records the whole chain, one compute pass per level (each reads the previous one).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        slices: &SliceImages,
        groups: &[Vec<wgpu::BindGroup>; 6],
    ) {
        for l in 1..slices.mip_levels as usize {
            let s = (slices.resolution >> l).max(1).div_ceil(8);
            let work: Vec<_> = groups.iter().map(|g| (&g[l - 1], [s, s, slices.slices])).collect();
            dispatch(encoder, "birsm_mips_pass", &self.pipeline, &work);
        }
    }
}
