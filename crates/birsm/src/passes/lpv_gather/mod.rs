//! LPV gather (Kaplanyan & Dachsbacher 2010, §3.4): per camera pixel, irradiance from the
//! accumulated grid's SH, read trilinearly half a cell in front of the surface, with the damping
//! against self-illumination (`lpv_gather.wgsl`).
//!
//! Input: [`GBufferTargets`], the direct image (shadow mask), the accumulated grid. Output: the
//! indirect radiance target.

use super::gbuffer::GBufferViews;
use super::{texture_entry_dim, view_entry};
use crate::shaders;

/// Mirror of WGSL `LpvGatherParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LpvGatherParams {
    /// Grid corner, cell side.
    pub grid: [f32; 4],
    /// Cells per side n.
    pub cells: u32,
    /// 1 = shadowed pixels only.
    pub shadowed: u32,
    /// 1 = damp self-illumination.
    pub damping: u32,
    /// Unused.
    pub unused: u32,
    /// Intensity / RSM flux scale, unused ×3.
    pub scale: [f32; 4],
}

/// The gather pipeline.
#[derive(Debug)]
pub struct LpvGatherPass {
    /// Trilinear (`fs_trilinear`) and tricubic (`fs_cubic`) reads of the grid.
    pipelines: [wgpu::RenderPipeline; 2],
    /// Group 0: the frame.
    pub frame_layout: wgpu::BindGroupLayout,
    /// Group 1: the accumulated grid.
    pub grid_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

impl LpvGatherPass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[
            shaders::FULLSCREEN,
            shaders::LPV,
            shaders::CUBIC,
            include_str!("lpv_gather.wgsl"),
        ])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let module = shaders::module(device, "lpv_gather_shader", Self::source());
        let f = wgpu::ShaderStages::FRAGMENT;
        let frame_layout = super::gather_frame_layout(device, "lpv_gather_frame_bind_group_layout");
        let grid_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lpv_gather_grid_bind_group_layout"),
            entries: &[
                texture_entry_dim(0, f, wgpu::TextureViewDimension::D3, true),
                super::sampler_entry(1, f),
            ],
        });
        let pipelines =
            super::filter_pipelines(device, "lpv_gather", &module, "fs", &[&frame_layout, &grid_layout]);
        let sampler = super::linear_sampler(device, "lpv_gather_grid_sampler");
        Self { pipelines, frame_layout, grid_layout, sampler }
    }

    /// Group 0 over the frame.
    pub fn bind_frame(
        &self,
        device: &wgpu::Device,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        super::bind_gather_frame(
            device,
            "lpv_gather_frame_bind_group",
            &self.frame_layout,
            gbuffer,
            direct,
            params,
        )
    }

    /// Group 1 over the accumulated grid.
    pub fn bind_grid(&self, device: &wgpu::Device, accum: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lpv_gather_grid_bind_group"),
            layout: &self.grid_layout,
            entries: &[
                view_entry(0, accum),
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&self.sampler) },
            ],
        })
    }

    /// Records the gather into `out`, with the tricubic reconstruction when `cubic`.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        out: &wgpu::TextureView,
        frame: &wgpu::BindGroup,
        grid: &wgpu::BindGroup,
        cubic: bool,
    ) {
        let pipeline = &self.pipelines[cubic as usize];
        super::draw_fullscreen(encoder, "lpv_gather_pass", pipeline, &[frame, grid], &[out]);
    }
}
