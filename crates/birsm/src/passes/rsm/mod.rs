//! Reflective shadow map (Dachsbacher & Stamminger 2005, §3.1): one render from the light into
//! depth, world position, world normal and reflected flux. Its depth is also the shadow map of
//! the direct light for RSM-based techniques; BIRSM and LPV inject its texels.
//!
//! Input: [`GpuScene`], the light uniform (projection fitted like the shadow map's).
//! Output: [`RsmTargets`]. Flux per texel is derived in `rsm.wgsl` so that the texels' sum is the
//! power the lit surfaces reflect, for directional and spot lights alike.

use super::{Target, READABLE_TARGET};
use crate::gpu_scene::GpuScene;
use crate::shaders;

/// World position (xyz), coverage (w).
pub const POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// World normal.
pub const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Reflected flux (rgb) and world area (a). Half floats keep the three targets within the
/// 32 bytes per sample that WebGPU guarantees.
pub const FLUX_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The RSM's textures, `resolution²` each.
#[derive(Debug)]
pub struct RsmTargets {
    /// Width and height in texels.
    pub resolution: u32,
    /// Depth, also the shadow map.
    pub depth: Target,
    /// Comparison sampler for shadow lookups into `depth`.
    pub shadow_sampler: wgpu::Sampler,
    /// World position, `w` = 1 on geometry.
    pub position: Target,
    /// World normal.
    pub normal: Target,
    /// Reflected flux Φ_p (rgb) and texel world area A_p (a).
    pub flux: Target,
}

impl RsmTargets {
    /// Allocates a `resolution²` RSM.
    pub fn new(device: &wgpu::Device, resolution: u32) -> Self {
        let size = (resolution, resolution);
        let shadow = super::shadow::ShadowTargets::new(device, resolution);
        Self {
            resolution,
            depth: shadow.depth,
            shadow_sampler: shadow.sampler,
            position: Target::new(device, "birsm_rsm_position", size, POSITION_FORMAT, READABLE_TARGET),
            normal: Target::new(device, "birsm_rsm_normal", size, NORMAL_FORMAT, READABLE_TARGET),
            flux: Target::new(device, "birsm_rsm_flux", size, FLUX_FORMAT, READABLE_TARGET),
        }
    }
}

/// The reflective shadow map as the passes after it read it: views of birsm's own
/// [`RsmTargets`] ([`RsmTargets::views`]) or of a host renderer's (`crate::gi::HostRsm`).
/// Read with `textureLoad`; formats as [`POSITION_FORMAT`], [`NORMAL_FORMAT`], [`FLUX_FORMAT`]
/// (any float-sampled format will do).
#[derive(Debug, Clone, Copy)]
pub struct RsmViews<'a> {
    /// World position (xyz), w = 1 where geometry was drawn.
    pub position: &'a wgpu::TextureView,
    /// Unit world normal.
    pub normal: &'a wgpu::TextureView,
    /// Reflected flux Φ_p × the light's flux scale (rgb), texel world area A_p (a).
    pub flux: &'a wgpu::TextureView,
    /// Width and height in texels.
    pub resolution: u32,
}

impl RsmTargets {
    /// Views of the targets, for the passes that read them.
    pub fn views(&self) -> RsmViews<'_> {
        RsmViews {
            position: &self.position.view,
            normal: &self.normal.view,
            flux: &self.flux.view,
            resolution: self.resolution,
        }
    }
}

/// Renders the RSM.
#[derive(Debug)]
pub struct RsmPass {
    pipeline: wgpu::RenderPipeline,
    /// Layout of group 0: light uniform, materials.
    pub layout: wgpu::BindGroupLayout,
}

impl RsmPass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[
            shaders::LIGHT,
            shaders::SCENE_VERTEX,
            shaders::MATERIAL,
            include_str!("rsm.wgsl"),
        ])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device, scene: super::SceneFeatures) -> Self {
        let module = shaders::module(device, "birsm_rsm_shader", Self::source());
        let layout =
            super::scene_layout(device, "birsm_rsm_bind_group_layout", wgpu::ShaderStages::VERTEX_FRAGMENT);
        let pipeline = super::scene_pipeline(
            device,
            "birsm_rsm_pipeline",
            &module,
            &layout,
            super::shadow::depth_state(),
            &[POSITION_FORMAT, NORMAL_FORMAT, FLUX_FORMAT],
            scene,
        );
        Self { pipeline, layout }
    }

    /// The same pass over a host renderer's geometry (`crate::gi::HostGeometry`): position and
    /// normal at the offsets of `layout`, the albedo of draw i in material i (`vs_host`).
    pub fn new_host(device: &wgpu::Device, layout: crate::gpu_scene::VertexLayout) -> Self {
        let module = shaders::module(device, "birsm_rsm_host_shader", Self::source());
        let bind_layout = super::scene_layout(
            device,
            "birsm_rsm_host_bind_group_layout",
            wgpu::ShaderStages::VERTEX_FRAGMENT,
        );
        let attributes = [
            wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x3,
                offset: layout.position_offset,
                shader_location: 0,
            },
            wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x3,
                offset: layout.normal_offset,
                shader_location: 1,
            },
        ];
        let buffer = wgpu::VertexBufferLayout {
            array_stride: layout.stride,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        };
        let pipeline = super::vertex_pipeline(
            device,
            "birsm_rsm_host_pipeline",
            &module,
            &bind_layout,
            super::shadow::depth_state(),
            &[POSITION_FORMAT, NORMAL_FORMAT, FLUX_FORMAT],
            super::SceneFeatures { textured: false, cutouts: false },
            ("vs_host", buffer),
        );
        Self { pipeline, layout: bind_layout }
    }

    /// Bind group for the light uniform and the scene's materials.
    pub fn bind(&self, device: &wgpu::Device, light: &wgpu::Buffer, scene: &GpuScene) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_rsm_bind_group"),
            layout: &self.layout,
            entries: &super::with_materials(super::buffer_entry(0, light), scene),
        })
    }

    /// Records the RSM render; `draw` issues the geometry's draws.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        draw: impl FnOnce(&mut wgpu::RenderPass<'_>),
        out: &RsmTargets,
        bind_group: &wgpu::BindGroup,
    ) {
        let colors = [&out.position.view, &out.normal.view, &out.flux.view];
        super::draw_scene(
            encoder,
            "birsm_rsm_pass",
            &self.pipeline,
            bind_group,
            draw,
            &colors,
            &out.depth.view,
        );
    }
}
