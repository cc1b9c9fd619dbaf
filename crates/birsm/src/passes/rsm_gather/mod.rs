//! RSM gather: per camera pixel, the irradiance from the reflective shadow map's texels as
//! diffuse emitters (Dachsbacher & Stamminger 2005, eq. 1), sampled with the paper's pattern or
//! summed over every texel (brute force), optionally at low resolution with the paper's
//! screen-space interpolation. See [`crate::techniques::rsm`] for where we follow the paper and
//! where we differ.
//!
//! Input: [`GBufferTargets`], the direct image (for the shadow mask), [`RsmTargets`], the
//! sample pattern. Output: indirect radiance `albedo/π · E` (rgb), alpha 1 where the full gather
//! ran (0 where it was interpolated).

use super::gbuffer::GBufferViews;
use super::rsm::RsmViews;
use super::{params_entry, texture_entry, Target, READABLE_TARGET};
use crate::shaders;

/// Format of the indirect image and of the low-resolution irradiance.
pub const INDIRECT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// Samples per row of the sample-pattern texture (`[du, dv, weight, 0]` per texel, sample i at
/// (i mod PATTERN_ROW, i / PATTERN_ROW); WGSL `PATTERN_ROW` in `rsm_kernel.wgsl`).
pub const PATTERN_ROW: u32 = 64;

/// Mirror of WGSL `RsmGatherParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct RsmGatherParams {
    /// Samples per pixel.
    pub samples: u32,
    /// 1 = every texel (brute force).
    pub brute_force: u32,
    /// RSM resolution.
    pub resolution: u32,
    /// 1 = shadowed pixels only.
    pub shadowed: u32,
    /// Stride f, pixel angle 2·tan(fov_y/2)/height, width, height.
    pub lowres: [f32; 4],
    /// Camera position.
    pub camera: [f32; 4],
}

/// The low-resolution irradiance of the screen-space interpolation.
#[derive(Debug)]
pub struct LowresTargets {
    /// Interpolation factor f.
    pub factor: u32,
    /// Irradiance at ⌈size/f⌉.
    pub irradiance: Target,
}

impl LowresTargets {
    /// Allocates the low-resolution target for a `size` frame.
    pub fn new(device: &wgpu::Device, size: (u32, u32), factor: u32) -> Self {
        let low = (size.0.div_ceil(factor), size.1.div_ceil(factor));
        Self {
            factor,
            irradiance: Target::new(device, "birsm_rsm_gather_lowres", low, INDIRECT_FORMAT, READABLE_TARGET),
        }
    }
}

/// The three pipelines of the gather.
#[derive(Debug)]
pub struct RsmGatherPass {
    full: wgpu::RenderPipeline,
    lowres: wgpu::RenderPipeline,
    interpolate: wgpu::RenderPipeline,
    /// Group 0: G-buffer, direct image, light, params.
    pub frame_layout: wgpu::BindGroupLayout,
    /// Group 1: the RSM and the sample pattern.
    pub rsm_layout: wgpu::BindGroupLayout,
    /// Group 2: the low-resolution irradiance.
    pub lowres_layout: wgpu::BindGroupLayout,
}

impl RsmGatherPass {
    /// The composed WGSL (one module, three entry points).
    pub fn source() -> String {
        shaders::compose(&[
            shaders::FULLSCREEN,
            shaders::LIGHT,
            shaders::VPL,
            include_str!("rsm_kernel.wgsl"),
            include_str!("rsm_gather.wgsl"),
            include_str!("rsm_interpolate.wgsl"),
        ])
    }

    /// Builds the pipelines.
    pub fn new(device: &wgpu::Device) -> Self {
        let module = shaders::module(device, "birsm_rsm_gather_shader", Self::source());
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_rsm_gather_frame_layout"),
            entries: &[
                texture_entry(0, fragment),
                texture_entry(1, fragment),
                texture_entry(2, fragment),
                texture_entry(3, fragment),
                params_entry(4, fragment),
                params_entry(5, super::FULLSCREEN_PARAMS),
            ],
        });
        let rsm_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_rsm_gather_rsm_layout"),
            entries: &[
                super::layers_entry(0, fragment),
                super::layers_entry(1, fragment),
                super::layers_entry(2, fragment),
                texture_entry(3, fragment),
            ],
        });
        let lowres_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_rsm_gather_lowres_layout"),
            entries: &[texture_entry(0, fragment)],
        });
        let pipeline = |label: &str, entry: &str, layouts: &[&wgpu::BindGroupLayout]| {
            super::fullscreen_pipeline(device, label, &module, entry, layouts, &[INDIRECT_FORMAT], &[])
        };
        let two = [&frame_layout, &rsm_layout];
        let three = [&frame_layout, &rsm_layout, &lowres_layout];
        Self {
            full: pipeline("birsm_rsm_gather_pipeline", "fs_main", &two),
            lowres: pipeline("birsm_rsm_gather_lowres_pipeline", "fs_lowres", &two),
            interpolate: pipeline("birsm_rsm_gather_interpolate_pipeline", "fs_interpolate", &three),
            frame_layout,
            rsm_layout,
            lowres_layout,
        }
    }

    /// Bind group 0 over the frame's G-buffer and direct image.
    pub fn bind_frame(
        &self,
        device: &wgpu::Device,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
        light: &wgpu::Buffer,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_rsm_gather_frame_bind_group"),
            layout: &self.frame_layout,
            entries: &[
                super::view_entry(0, gbuffer.position),
                super::view_entry(1, gbuffer.normal),
                super::view_entry(2, gbuffer.albedo),
                super::view_entry(3, direct),
                super::buffer_entry(4, light),
                super::buffer_entry(5, params),
            ],
        })
    }

    /// Bind group 1 over the RSM and the sample pattern.
    pub fn bind_rsm(
        &self,
        device: &wgpu::Device,
        rsm: RsmViews<'_>,
        pattern: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_rsm_gather_rsm_bind_group"),
            layout: &self.rsm_layout,
            entries: &[
                super::view_entry(0, rsm.position),
                super::view_entry(1, rsm.normal),
                super::view_entry(2, rsm.flux),
                super::view_entry(3, pattern),
            ],
        })
    }

    /// Bind group 2 over the low-resolution irradiance.
    pub fn bind_lowres(&self, device: &wgpu::Device, lowres: &LowresTargets) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_rsm_gather_lowres_bind_group"),
            layout: &self.lowres_layout,
            entries: &[super::view_entry(0, &lowres.irradiance.view)],
        })
    }

    /// Records the gather into `out`: directly, or (with `lowres`) the low-resolution gather
    /// followed by the interpolation.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        out: &wgpu::TextureView,
        frame: &wgpu::BindGroup,
        rsm: &wgpu::BindGroup,
        lowres: Option<(&LowresTargets, &wgpu::BindGroup)>,
    ) {
        match lowres {
            None => {
                super::draw_fullscreen(encoder, "birsm_rsm_gather_pass", &self.full, &[frame, rsm], &[out])
            }
            Some((targets, group)) => {
                let low = &targets.irradiance.view;
                super::draw_fullscreen(
                    encoder,
                    "birsm_rsm_gather_lowres_pass",
                    &self.lowres,
                    &[frame, rsm],
                    &[low],
                );
                let groups = [frame, rsm, group];
                super::draw_fullscreen(
                    encoder,
                    "birsm_rsm_gather_interpolate_pass",
                    &self.interpolate,
                    &groups,
                    &[out],
                );
            }
        }
    }
}
