//! Composite: sums the technique's radiance images into the final linear image and tone maps
//! it for display, `c = T(L·2^EV)` with `T` = clamp or ACES, then sRGB encoding.
//!
//! Input: the direct and indirect images, [`CompositeParams`]. Output: the caller's display view (any
//! 8-bit RGBA/BGRA format, sRGB or not) and the linear `Rgba32Float` image used for EXR output.

use crate::shaders;

/// Format of the linear output image.
pub const LINEAR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// Mirror of WGSL `CompositeParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CompositeParams {
    /// 2^EV, tone map (0 clamp, 1 ACES), encode sRGB in the shader (0/1), add the indirect
    /// image (0/1).
    pub exposure: [f32; 4],
}

impl CompositeParams {
    /// Exposure `ev` (stops), the ACES curve (else clamp), whether an indirect image is added,
    /// writing to a target of `format`.
    pub fn new(ev: f32, aces: bool, indirect: bool, format: wgpu::TextureFormat) -> Self {
        let encode = if format.is_srgb() { 0.0 } else { 1.0 };
        Self { exposure: [ev.exp2(), aces as u32 as f32, encode, indirect as u32 as f32] }
    }
}

/// Tone maps into the display target.
#[derive(Debug)]
pub struct CompositePass {
    pipeline: wgpu::RenderPipeline,
    /// Layout of group 0.
    pub layout: wgpu::BindGroupLayout,
    /// The display format the pipeline writes.
    pub format: wgpu::TextureFormat,
}

impl CompositePass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[shaders::FULLSCREEN, include_str!("composite.wgsl")])
    }

    /// Builds the pipeline for a display target of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = shaders::module(device, "birsm_composite_shader", Self::source());
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_composite_bind_group_layout"),
            entries: &[
                super::texture_entry(0, fragment),
                super::texture_entry(1, fragment),
                super::params_entry(2, super::FULLSCREEN_PARAMS),
            ],
        });
        let pipeline = super::fullscreen_pipeline(
            device,
            "birsm_composite_pipeline",
            &module,
            "fs_main",
            &[&layout],
            &[format, LINEAR_FORMAT],
            &[],
        );
        Self { pipeline, layout, format }
    }

    /// Bind group over the direct and indirect images and the parameters.
    pub fn bind(
        &self,
        device: &wgpu::Device,
        direct: &wgpu::TextureView,
        indirect: &wgpu::TextureView,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_composite_bind_group"),
            layout: &self.layout,
            entries: &[
                super::view_entry(0, direct),
                super::view_entry(1, indirect),
                super::buffer_entry(2, params),
            ],
        })
    }

    /// Records the composite into `display` and `linear`.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        display: &wgpu::TextureView,
        linear: &wgpu::TextureView,
        bind_group: &wgpu::BindGroup,
    ) {
        super::draw_fullscreen(
            encoder,
            "birsm_composite_pass",
            &self.pipeline,
            &[bind_group],
            &[display, linear],
        );
    }
}
