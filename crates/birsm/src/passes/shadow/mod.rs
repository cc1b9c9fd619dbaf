//! Shadow maps: scene depth from each light view (Williams 1978), orthographic fitted to the
//! scene for a directional light, perspective over the cone for a spot light, six 90° cube
//! faces for a point light ([`crate::uniforms::LightProjection`]). The lighting pass reads them
//! with PCF.
//!
//! Input: [`GpuScene`], the light buffer (one bind group per view). Output: [`ShadowTargets`]
//! (a `Depth32Float` array, a layer per view, and its comparison sampler).

use crate::gpu_scene::GpuScene;
use crate::shaders;

/// Depth format of the shadow map.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Depth state of every light-view render (shadow map, RSM), with the slope-scaled bias
/// against acne.
pub(crate) fn depth_state() -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: SHADOW_FORMAT,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::LessEqual),
        stencil: Default::default(),
        bias: wgpu::DepthBiasState { constant: 2, slope_scale: 1.5, clamp: 0.0 },
    }
}

/// The shadow maps and the sampler that reads them.
#[derive(Debug)]
pub struct ShadowTargets {
    /// Width and height in texels.
    pub resolution: u32,
    /// The depth texture, one layer per light view.
    pub depth: super::LayeredTarget,
    /// `LessEqual` comparison sampler with bilinear filtering (hardware 2×2 PCF).
    pub sampler: wgpu::Sampler,
}

impl ShadowTargets {
    /// Allocates `views` shadow maps of `resolution²`.
    pub fn new(device: &wgpu::Device, resolution: u32, views: u32) -> Self {
        let depth = super::LayeredTarget::new(
            device,
            "birsm_shadow_depth",
            (resolution, resolution),
            views,
            SHADOW_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("birsm_shadow_sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        Self { resolution, depth, sampler }
    }
}

/// Renders the shadow map.
#[derive(Debug)]
pub struct ShadowPass {
    pipeline: wgpu::RenderPipeline,
    /// Layout of group 0: the light uniform.
    pub layout: wgpu::BindGroupLayout,
}

impl ShadowPass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[
            shaders::LIGHT,
            shaders::SCENE_VERTEX,
            shaders::MATERIAL,
            include_str!("shadow.wgsl"),
        ])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device, scene: super::SceneFeatures) -> Self {
        let module = shaders::module(device, "birsm_shadow_shader", Self::source());
        let layout =
            super::scene_layout(device, "birsm_shadow_bind_group_layout", wgpu::ShaderStages::VERTEX);
        let pipeline = super::scene_pipeline(
            device,
            "birsm_shadow_pipeline",
            &module,
            &layout,
            depth_state(),
            &[],
            scene,
        );
        Self { pipeline, layout }
    }

    /// Bind groups for each of `views` light views of the light buffer and the scene's
    /// materials (for cut-outs).
    pub fn bind(
        &self,
        device: &wgpu::Device,
        lights: &wgpu::Buffer,
        views: usize,
        scene: &GpuScene,
    ) -> Vec<wgpu::BindGroup> {
        super::light_view_groups(device, "birsm_shadow_bind_group", &self.layout, lights, views, scene)
    }

    /// Records the depth render from each light view (`bind_groups[v]` into layer v).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        out: &ShadowTargets,
        bind_groups: &[wgpu::BindGroup],
    ) {
        for (group, layer) in bind_groups.iter().zip(&out.depth.layers) {
            super::draw_scene(
                encoder,
                "birsm_shadow_pass",
                &self.pipeline,
                group,
                |pass| scene.draw(pass),
                &[],
                layer,
            );
        }
    }
}
