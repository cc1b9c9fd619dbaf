//! LPV injection (Kaplanyan & Dachsbacher 2010, §3.1–3.2): the RSM's texels into the light grid
//! as SH lobes, and surfels of the RSM and the camera's G-buffer into the geometry volume, with
//! integer atomics (`lpv_inject.wgsl`); then the sums into `rgba16float` 3D textures.
//!
//! Input: [`RsmTargets`], [`GBufferTargets`]. Output: level 0 of the light grid (as the first
//! propagation input and the start of the accumulated grid) and the geometry volume.

use super::gbuffer::GBufferViews;
use super::rsm::RsmViews;
use super::{
    buffer_entry, layers_entry, params_entry, storage_entry_rw, storage_texture_entry, texture_entry,
    view_entry,
};
use crate::shaders;

/// Format of every LPV grid.
pub const GRID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// Mirror of WGSL `LpvParams` (shaders/lpv.wgsl).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LpvParams {
    /// Grid corner, cell side.
    pub grid: [f32; 4],
    /// Cells per side n.
    pub cells: u32,
    /// RSM resolution.
    pub rsm_resolution: u32,
    /// Camera-sample stride.
    pub stride: u32,
    /// 1 = occlusion (geometry volume).
    pub occlusion: u32,
    /// Light and geometry fixed-point scales, camera pixel footprint per unit depth.
    pub scales: [f32; 4],
    /// Camera position.
    pub camera: [f32; 4],
}

/// The injection pipelines.
#[derive(Debug)]
pub struct LpvInjectPass {
    light: wgpu::ComputePipeline,
    geometry_rsm: wgpu::ComputePipeline,
    geometry_camera: wgpu::ComputePipeline,
    resolve_light: wgpu::ComputePipeline,
    resolve_geometry: wgpu::ComputePipeline,
    /// Group 0: inputs, sums, parameters.
    pub layout: wgpu::BindGroupLayout,
    /// Group 1 of the resolves: the output textures.
    pub output_layout: wgpu::BindGroupLayout,
}

impl LpvInjectPass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[shaders::LPV, include_str!("lpv_inject.wgsl")])
    }

    /// Builds the pipelines.
    pub fn new(device: &wgpu::Device) -> Self {
        let module = shaders::module(device, "lpv_inject_shader", Self::source());
        let c = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lpv_inject_bind_group_layout"),
            entries: &[
                layers_entry(0, c),
                layers_entry(1, c),
                layers_entry(2, c),
                texture_entry(3, c),
                texture_entry(4, c),
                storage_entry_rw(5, false),
                storage_entry_rw(6, false),
                params_entry(7, c),
            ],
        });
        let d3 = wgpu::TextureViewDimension::D3;
        let output_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lpv_inject_output_bind_group_layout"),
            entries: &[
                storage_texture_entry(0, d3),
                storage_texture_entry(1, d3),
                storage_texture_entry(2, d3),
            ],
        });
        let one = |entry: &str| {
            super::compute_pipeline(device, &format!("lpv_inject_{entry}_pipeline"), &module, entry, &layout)
        };
        let two = |entry: &str| {
            super::compute_pipeline_with(
                device,
                &format!("lpv_inject_{entry}_pipeline"),
                &module,
                entry,
                &[&layout, &output_layout],
                &[],
            )
        };
        Self {
            light: one("cs_inject_light"),
            geometry_rsm: one("cs_inject_geometry_rsm"),
            geometry_camera: one("cs_inject_geometry_camera"),
            resolve_light: two("cs_resolve_light"),
            resolve_geometry: two("cs_resolve_geometry"),
            layout,
            output_layout,
        }
    }

    /// Group 0.
    pub fn bind(
        &self,
        device: &wgpu::Device,
        rsm: RsmViews<'_>,
        gbuffer: GBufferViews<'_>,
        light_sums: &wgpu::Buffer,
        geometry_sums: &wgpu::Buffer,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lpv_inject_bind_group"),
            layout: &self.layout,
            entries: &[
                view_entry(0, rsm.position),
                view_entry(1, rsm.normal),
                view_entry(2, rsm.flux),
                view_entry(3, gbuffer.position),
                view_entry(4, gbuffer.normal),
                buffer_entry(5, light_sums),
                buffer_entry(6, geometry_sums),
                buffer_entry(7, params),
            ],
        })
    }

    /// Group 1 of the resolves: light grid, accumulated grid, geometry volume (level 0).
    pub fn bind_output(
        &self,
        device: &wgpu::Device,
        light: &wgpu::TextureView,
        accum: &wgpu::TextureView,
        geometry: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lpv_inject_output_bind_group"),
            layout: &self.output_layout,
            entries: &[view_entry(0, light), view_entry(1, accum), view_entry(2, geometry)],
        })
    }

    /// Clears the sums, injects light (and geometry when `occlusion`), and resolves.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        sums: [&wgpu::Buffer; 2],
        n: u32,
        (rsm_resolution, rsm_layers): (u32, u32),
        camera_samples: (u32, u32),
        occlusion: bool,
        group: &wgpu::BindGroup,
        output: &wgpu::BindGroup,
    ) {
        encoder.clear_buffer(sums[0], 0, None);
        encoder.clear_buffer(sums[1], 0, None);
        let rsm_groups = rsm_resolution.div_ceil(8);
        super::dispatch(
            encoder,
            "lpv_inject_light_pass",
            &self.light,
            &[(group, [rsm_groups, rsm_groups, rsm_layers])],
        );
        if occlusion {
            super::dispatch(
                encoder,
                "lpv_inject_geometry_rsm_pass",
                &self.geometry_rsm,
                &[(group, [rsm_groups, rsm_groups, rsm_layers])],
            );
            let (w, h) = camera_samples;
            super::dispatch(
                encoder,
                "lpv_inject_geometry_camera_pass",
                &self.geometry_camera,
                &[(group, [w.div_ceil(8), h.div_ceil(8), 1])],
            );
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("lpv_resolve_pass"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, group, &[]);
        pass.set_bind_group(1, output, &[]);
        pass.set_pipeline(&self.resolve_light);
        let g = n.div_ceil(4);
        pass.dispatch_workgroups(g, g, g);
        if occlusion {
            pass.set_pipeline(&self.resolve_geometry);
            let g = (n + 1).div_ceil(4);
            pass.dispatch_workgroups(g, g, g);
        }
    }
}
