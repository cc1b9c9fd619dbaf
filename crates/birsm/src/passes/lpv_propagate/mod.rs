//! LPV propagation (Kaplanyan & Dachsbacher 2010, §3.3): one compute dispatch per iteration,
//! each cell gathering from its 6 neighbours through its faces (`lpv_propagate.wgsl`), ping-
//! ponging between two light grids and two accumulated grids.
//!
//! Input: the injected light grid, the geometry volume. Output: the accumulated grid.

use super::{buffer_entry, params_entry, storage_texture_entry, texture_entry_dim, view_entry};
use crate::shaders;

/// The propagation pipeline.
#[derive(Debug)]
pub struct LpvPropagatePass {
    pipeline: wgpu::ComputePipeline,
    /// Its bind-group layout.
    pub layout: wgpu::BindGroupLayout,
    /// Trilinear, clamping sampler of the geometry volume.
    pub sampler: wgpu::Sampler,
}

impl LpvPropagatePass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[shaders::LPV, include_str!("lpv_propagate.wgsl")])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let module = shaders::module(device, "lpv_propagate_shader", Self::source());
        let c = wgpu::ShaderStages::COMPUTE;
        let d3 = wgpu::TextureViewDimension::D3;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lpv_propagate_bind_group_layout"),
            entries: &[
                texture_entry_dim(0, c, d3, false),
                texture_entry_dim(1, c, d3, false),
                texture_entry_dim(2, c, d3, true),
                super::sampler_entry(3, c),
                storage_texture_entry(4, d3),
                storage_texture_entry(5, d3),
                params_entry(6, c),
            ],
        });
        let pipeline =
            super::compute_pipeline(device, "lpv_propagate_pipeline", &module, "cs_propagate", &layout);
        let sampler = super::linear_sampler(device, "lpv_propagate_geometry_sampler");
        Self { pipeline, layout, sampler }
    }

    /// One iteration's bind group: `light_in` → `light_out`, `accum_in` + it → `accum_out`.
    #[allow(clippy::too_many_arguments)]
    pub fn bind(
        &self,
        device: &wgpu::Device,
        light_in: &wgpu::TextureView,
        accum_in: &wgpu::TextureView,
        geometry: &wgpu::TextureView,
        light_out: &wgpu::TextureView,
        accum_out: &wgpu::TextureView,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lpv_propagate_bind_group"),
            layout: &self.layout,
            entries: &[
                view_entry(0, light_in),
                view_entry(1, accum_in),
                view_entry(2, geometry),
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                view_entry(4, light_out),
                view_entry(5, accum_out),
                buffer_entry(6, params),
            ],
        })
    }

    /// Records `groups.len()` iterations over an `n`³ grid.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, n: u32, groups: &[&wgpu::BindGroup]) {
        let g = n.div_ceil(4);
        let work: Vec<_> = groups.iter().map(|b| (*b, [g, g, g])).collect();
        super::dispatch(encoder, "lpv_propagate_pass", &self.pipeline, &work);
    }
}
