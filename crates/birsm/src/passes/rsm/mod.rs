//! Reflective shadow map (Dachsbacher & Stamminger 2005, §3.1): one render from each light view
//! into depth, world position, world normal and reflected flux, a layer per view. Its depth is
//! also the shadow map of the direct light for RSM-based techniques; BIRSM and LPV inject its
//! texels, every layer into one volume.
//!
//! Input: [`GpuScene`], the light buffer (projections fitted like the shadow maps').
//! Output: [`RsmTargets`]. Flux per texel is derived in `rsm.wgsl` so that the texels' sum is the
//! power the lit surfaces reflect, for directional, spot and point lights alike.

use super::{LayeredTarget, READABLE_TARGET};
use crate::gpu_scene::GpuScene;
use crate::shaders;

/// World position (xyz), coverage (w).
pub const POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// World normal.
pub const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Reflected flux (rgb) and world area (a). Half floats keep the three targets within the
/// 32 bytes per sample that WebGPU guarantees.
pub const FLUX_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The RSM's textures, `resolution²` each, one layer per light view.
#[derive(Debug)]
pub struct RsmTargets {
    /// Width and height in texels.
    pub resolution: u32,
    /// Depth, also the shadow maps.
    pub depth: LayeredTarget,
    /// Comparison sampler for shadow lookups into `depth`.
    pub shadow_sampler: wgpu::Sampler,
    /// World position, `w` = 1 on geometry.
    pub position: LayeredTarget,
    /// World normal.
    pub normal: LayeredTarget,
    /// Reflected flux Φ_p (rgb) and texel world area A_p (a).
    pub flux: LayeredTarget,
}

impl RsmTargets {
    /// Allocates `views` layers of `resolution²`.
    pub fn new(device: &wgpu::Device, resolution: u32, views: u32) -> Self {
        let size = (resolution, resolution);
        let shadow = super::shadow::ShadowTargets::new(device, resolution, views);
        let target = |label, format| LayeredTarget::new(device, label, size, views, format, READABLE_TARGET);
        Self {
            resolution,
            depth: shadow.depth,
            shadow_sampler: shadow.sampler,
            position: target("birsm_rsm_position", POSITION_FORMAT),
            normal: target("birsm_rsm_normal", NORMAL_FORMAT),
            flux: target("birsm_rsm_flux", FLUX_FORMAT),
        }
    }

    /// How many light views (layers) it holds.
    pub fn layer_count(&self) -> u32 {
        self.depth.layers.len() as u32
    }
}

/// The reflective shadow map as the passes after it read it: views of birsm's own
/// [`RsmTargets`] ([`RsmTargets::views`]) or of a host renderer's (`crate::gi::HostRsm`).
/// `D2Array` views, a layer per light view, read with `textureLoad`; formats as
/// [`POSITION_FORMAT`], [`NORMAL_FORMAT`], [`FLUX_FORMAT`] (any float-sampled format will do).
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
    /// Layers (light views).
    pub layers: u32,
}

impl RsmTargets {
    /// Views of the targets, for the passes that read them.
    pub fn views(&self) -> RsmViews<'_> {
        RsmViews {
            position: &self.position.view,
            normal: &self.normal.view,
            flux: &self.flux.view,
            resolution: self.resolution,
            layers: self.layer_count(),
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

    /// Bind groups for each of `views` light views of the light buffer and the scene's
    /// materials.
    pub fn bind(
        &self,
        device: &wgpu::Device,
        lights: &wgpu::Buffer,
        views: usize,
        scene: &GpuScene,
    ) -> Vec<wgpu::BindGroup> {
        super::light_view_groups(device, "birsm_rsm_bind_group", &self.layout, lights, views, scene)
    }

    /// Records the RSM render of the views `redraw` names (`bind_groups[v]` into layer v);
    /// `draw` issues the geometry's draws.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        draw: impl Fn(&mut wgpu::RenderPass<'_>),
        out: &RsmTargets,
        bind_groups: &[wgpu::BindGroup],
        redraw: impl Fn(usize) -> bool,
    ) {
        for (v, group) in bind_groups.iter().enumerate().filter(|(v, _)| redraw(*v)) {
            let colors = [&out.position.layers[v], &out.normal.layers[v], &out.flux.layers[v]];
            super::draw_scene(
                encoder,
                "birsm_rsm_pass",
                &self.pipeline,
                group,
                &draw,
                &colors,
                &out.depth.layers[v],
            );
        }
    }
}
