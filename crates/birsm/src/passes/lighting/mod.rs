//! Direct lighting: Lambertian reflection of the scene's lights, each view shadowed by its
//! shadow map with PCF, plus the `direct` technique's ambient term:
//! `L = albedo/π · (Σ_v V_v·E_v + E_ambient)`. The light model is Mitsuba 3's
//! (`shaders/light.wgsl`).
//!
//! Input: the G-buffer, the light views' depth maps (one layer each: the shadow maps or the
//! RSM's depth), the light table (every view, [`crate::gi::Gi::light_table`]), [`LightingParams`].
//! Output: a `Rgba32Float` target of linear radiance with the shadow mask `V` in alpha.

use super::gbuffer::GBufferViews;
use crate::shaders;

/// Format of the direct-light image.
pub const DIRECT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// Mirror of WGSL `LightingParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LightingParams {
    /// Ambient irradiance (rgb), w unused.
    pub ambient: [f32; 4],
}

/// Shades the G-buffer with the direct light.
#[derive(Debug)]
pub struct LightingPass {
    pipeline: wgpu::RenderPipeline,
    /// Layout of group 0.
    pub layout: wgpu::BindGroupLayout,
}

impl LightingPass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[shaders::FULLSCREEN, shaders::LIGHT, include_str!("lighting.wgsl")])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let module = shaders::module(device, "birsm_lighting_shader", Self::source());
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_lighting_bind_group_layout"),
            entries: &[
                super::texture_entry(0, fragment),
                super::texture_entry(1, fragment),
                super::texture_entry(2, fragment),
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: fragment,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 4,
                    visibility: fragment,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
                // Also read by the vertex stage: view 0 as flat varyings (lighting.wgsl).
                super::texture_entry(5, fragment | wgpu::ShaderStages::VERTEX),
                super::params_entry(6, super::FULLSCREEN_PARAMS),
            ],
        });
        let pipeline = super::fullscreen_pipeline(
            device,
            "birsm_lighting_pipeline",
            &module,
            "fs_main",
            &[&layout],
            &[DIRECT_FORMAT],
            &[],
        );
        Self { pipeline, layout }
    }

    /// Bind group over the G-buffer, the light views' depth maps (an array view: shadow maps or
    /// RSM depth) with their comparison sampler, the light buffer and the parameters.
    pub fn bind(
        &self,
        device: &wgpu::Device,
        gbuffer: GBufferViews<'_>,
        shadow_map: &wgpu::TextureView,
        shadow_sampler: &wgpu::Sampler,
        light_table: &wgpu::TextureView,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_lighting_bind_group"),
            layout: &self.layout,
            entries: &[
                super::view_entry(0, gbuffer.position),
                super::view_entry(1, gbuffer.normal),
                super::view_entry(2, gbuffer.albedo),
                super::view_entry(3, shadow_map),
                wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::Sampler(shadow_sampler) },
                super::view_entry(5, light_table),
                super::buffer_entry(6, params),
            ],
        })
    }

    /// Records the fullscreen shading into `out`.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        out: &wgpu::TextureView,
        bind_group: &wgpu::BindGroup,
    ) {
        super::draw_fullscreen(encoder, "birsm_lighting_pass", &self.pipeline, &[bind_group], &[out]);
    }
}
