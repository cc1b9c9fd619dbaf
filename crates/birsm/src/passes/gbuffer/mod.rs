//! G-buffer: the camera's view of the scene as world position, world normal and albedo per
//! pixel, plus depth (deferred shading, Saito & Takahashi 1990). Every later pass — direct
//! light, the RSM and BIRSM gathers, LPV — is a post-process over it.
//!
//! Input: [`GpuScene`], the camera uniform. Output: [`GBufferTargets`].

use crate::gpu_scene::GpuScene;
use crate::shaders;

/// World position (xyz) and coverage (w = 1 where geometry is).
pub const POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// World normal.
pub const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Albedo in half floats: 8-bit unorm would cost up to 3% on dark albedos like 0.065.
pub const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Depth.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The G-buffer's textures, all of the frame's size.
#[derive(Debug)]
pub struct GBufferTargets {
    /// World position, `w` = 1 on geometry, 0 on background.
    pub position: super::Target,
    /// Unit world normal.
    pub normal: super::Target,
    /// Diffuse albedo (0 on back faces).
    pub albedo: super::Target,
    /// Depth buffer.
    pub depth: super::Target,
}

impl GBufferTargets {
    /// Allocates the targets for a `size` frame.
    pub fn new(device: &wgpu::Device, size: (u32, u32)) -> Self {
        let t = |label, format| super::Target::new(device, label, size, format, super::READABLE_TARGET);
        Self {
            position: t("birsm_gbuffer_position", POSITION_FORMAT),
            normal: t("birsm_gbuffer_normal", NORMAL_FORMAT),
            albedo: t("birsm_gbuffer_albedo", ALBEDO_FORMAT),
            depth: super::Target::new(
                device,
                "birsm_gbuffer_depth",
                size,
                DEPTH_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            ),
        }
    }
}

/// The camera's G-buffer as the passes after it read it: views of birsm's own
/// [`GBufferTargets`] ([`GBufferTargets::views`]) or of a host renderer's textures (`birsm::gi`).
/// Each is read with `textureLoad` at the pixel, so any format whose sample type is float will do
/// (unfilterable included); birsm's own are [`POSITION_FORMAT`], [`NORMAL_FORMAT`],
/// [`ALBEDO_FORMAT`].
#[derive(Debug, Clone, Copy)]
pub struct GBufferViews<'a> {
    /// World position (xyz); w = 1 where geometry is, 0 on background (not lit).
    pub position: &'a wgpu::TextureView,
    /// Unit world normal (xyz).
    pub normal: &'a wgpu::TextureView,
    /// Linear diffuse albedo (rgb); 0 where a surface reflects nothing (back faces).
    pub albedo: &'a wgpu::TextureView,
    /// Width and height in pixels, the same for all three.
    pub size: (u32, u32),
}

impl GBufferTargets {
    /// Views of the targets, for the passes that read them.
    pub fn views(&self) -> GBufferViews<'_> {
        GBufferViews {
            position: &self.position.view,
            normal: &self.normal.view,
            albedo: &self.albedo.view,
            size: (self.position.texture.width(), self.position.texture.height()),
        }
    }
}

/// Renders the G-buffer.
#[derive(Debug)]
pub struct GBufferPass {
    pipeline: wgpu::RenderPipeline,
    /// Layout of group 0: camera uniform, material buffer.
    pub layout: wgpu::BindGroupLayout,
}

impl GBufferPass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[
            shaders::CAMERA,
            shaders::SCENE_VERTEX,
            shaders::MATERIAL,
            include_str!("gbuffer.wgsl"),
        ])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device, scene: super::SceneFeatures) -> Self {
        let module = shaders::module(device, "birsm_gbuffer_shader", Self::source());
        let layout =
            super::scene_layout(device, "birsm_gbuffer_bind_group_layout", wgpu::ShaderStages::VERTEX);
        let depth = wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        };
        let pipeline = super::scene_pipeline(
            device,
            "birsm_gbuffer_pipeline",
            &module,
            &layout,
            depth,
            &[POSITION_FORMAT, NORMAL_FORMAT, ALBEDO_FORMAT],
            scene,
        );
        Self { pipeline, layout }
    }

    /// Bind group for the camera uniform and the scene's materials.
    pub fn bind(&self, device: &wgpu::Device, camera: &wgpu::Buffer, scene: &GpuScene) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_gbuffer_bind_group"),
            layout: &self.layout,
            entries: &super::with_materials(super::buffer_entry(0, camera), scene),
        })
    }

    /// Records the G-buffer render.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        out: &GBufferTargets,
        bind_group: &wgpu::BindGroup,
    ) {
        let colors = [&out.position.view, &out.normal.view, &out.albedo.view];
        super::draw_scene(
            encoder,
            "birsm_gbuffer_pass",
            &self.pipeline,
            bind_group,
            |pass| scene.draw(pass),
            &colors,
            &out.depth.view,
        );
    }
}
