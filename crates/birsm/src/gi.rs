//! birsm as a pass in someone else's wgpu renderer: [`Gi`] takes the host's camera, light,
//! G-buffer and geometry, records the chosen technique's indirect light into the host's command
//! encoder and writes an indirect-radiance texture for the host to add to its direct light.
//! birsm's own [`crate::Renderer`] is such a host. docs/library.md shows an integration and the
//! format of every input.
//!
//! A frame is [`Gi::prepare`] (parameters, and whether the static-light cache holds), then
//! [`Gi::encode_rsm`] (the reflective shadow map: the light's view, whose depth can shadow the
//! host's direct light) and [`Gi::encode_indirect`] (injection, propagation and the gather, after
//! the host's G-buffer is recorded); [`Gi::encode`] does all three.

use crate::error::{Error, Result};
pub use crate::gpu_scene::VertexLayout;
use crate::gpu_scene::{GpuMaterial, GpuScene};
use crate::passes::gbuffer::GBufferViews;
use crate::passes::lighting::DIRECT_FORMAT;
use crate::passes::rsm::{RsmPass, RsmTargets, RsmViews};
use crate::passes::rsm_gather::{RsmGatherPass, INDIRECT_FORMAT};
use crate::passes::{Target, READABLE_TARGET};
use crate::scene::{Aabb, Camera, Light};
use crate::settings::{validate_size, IndirectOn, RenderSettings, Technique};
use crate::techniques::birsm::bounce::bounce_settings;
use crate::techniques::birsm::gpu::{BirsmPasses, BirsmResources};
use crate::techniques::birsm::opacity::{opacity_resolution, Opacity};
use crate::techniques::birsm::{BirsmSettings, GatherResolution, SceneVolume};
use crate::techniques::lpv::gpu::{LpvPasses, LpvResources};
use crate::techniques::lpv::{LpvGrid, LpvSettings};
use crate::techniques::rsm::gpu::RsmResources;
use crate::techniques::rsm::RsmSettings;
use crate::timing::{PassTimer, Recorder, TimingMode};
use crate::uniforms::{CameraUniform, LightUniform, LIGHT_VIEW_STRIDE, MAX_LIGHT_VIEWS};
use glam::{Mat4, Vec3};
use std::sync::Arc;
use wgpu::util::DeviceExt;

/// The most loop iterations a shader invocation may run: lavapipe's gallivm ends every loop of
/// an invocation after 65 535 iterations in all (`LP_MAX_TGSI_LOOP_ITERATIONS`), and what
/// lies past that is lost light (an every-texel RSM gather over twelve 128² views kept 0.35 of
/// it). Passes that loop over the RSM's views are held to it ([`RenderSettings::rsm_reads_per_pixel`]).
pub const MAX_LOOP_ITERATIONS: u64 = 65_535;
/// Format of the texture [`Gi::encode_indirect`] writes: indirect radiance `albedo/π · E` (rgb),
/// alpha 1 where the gather ran. Render-attachment usage.
pub const OUTPUT_FORMAT: wgpu::TextureFormat = INDIRECT_FORMAT;

/// Texels (vec4) per row of [`Gi::light_table`]: one light view's [`LIGHT_VIEW_STRIDE`] bytes.
pub const LIGHT_TABLE_WIDTH: u32 = (LIGHT_VIEW_STRIDE / 16) as u32;

/// The camera as the GI reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GiCamera {
    /// World to clip space (wgpu's clip space: depth 0..1), the matrix the G-buffer was drawn with.
    pub view_proj: Mat4,
    /// Eye position, world space.
    pub position: Vec3,
    /// Vertical field of view in radians (the RSM gather's screen-space interpolation and LPV's
    /// camera surfels size their pixels with it).
    pub fov_y: f32,
}

impl GiCamera {
    /// birsm's [`Camera`] for a `size` frame of a scene with `bounds` (which set its depth range).
    pub fn new(camera: &Camera, size: (u32, u32), bounds: &Aabb) -> Self {
        Self {
            view_proj: camera.view_projection(size.0, size.1, bounds),
            position: camera.position,
            fov_y: camera.fov_y(size.0 as f32 / size.1 as f32),
        }
    }

    /// A pixel's footprint per unit of distance in a frame `height` pixels high,
    /// 2·tan(fov_y/2) / height.
    pub fn pixel_angle(&self, height: u32) -> f32 {
        2.0 * (0.5 * self.fov_y).tan() / height as f32
    }

    fn uniform(&self) -> CameraUniform {
        CameraUniform {
            view_proj: self.view_proj.to_cols_array_2d(),
            position: self.position.extend(1.0).to_array(),
        }
    }
}

/// One draw of a host's geometry: an index range of one diffuse albedo.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Indices to draw (a triangle list).
    pub indices: std::ops::Range<u32>,
    /// Added to every index.
    pub base_vertex: i32,
    /// Linear diffuse albedo, each in 0..=1.
    pub albedo: [f32; 3],
}

/// A host renderer's geometry for the light's view (the RSM): its own buffers, drawn as they
/// are. Surfaces are one-sided, as in birsm's scenes: back faces reflect nothing.
#[derive(Debug, Clone)]
pub struct HostGeometry {
    /// Vertex buffer (`VERTEX` usage) in [`HostGeometry::layout`].
    pub vertices: wgpu::Buffer,
    /// Index buffer (`INDEX` usage), triangle lists.
    pub indices: wgpu::Buffer,
    /// `Uint16` or `Uint32`.
    pub index_format: wgpu::IndexFormat,
    /// Where position and normal are in a vertex.
    pub layout: VertexLayout,
    /// The draws, at most [`MAX_HOST_DRAWS`].
    pub draws: Vec<Draw>,
    /// World bounds of everything drawn: they fit the light's projection and the light volumes.
    pub bounds: Aabb,
    /// Every triangle's corners in world space, for BIRSM's occlusion (its opacity volume is
    /// voxelised from them on the CPU once per slicing); may be empty when occlusion is off.
    pub triangles: Vec<[Vec3; 3]>,
    /// Each triangle's diffuse reflectance (linear RGB), for BIRSM's bounces (they reflect light
    /// from samples of these triangles, `techniques/birsm/bounce`); may be empty with one bounce.
    pub triangle_albedo: Vec<Vec3>,
}

/// Most draws a [`HostGeometry`] may have (one material each).
pub const MAX_HOST_DRAWS: usize = 4096;

/// A host renderer's own reflective shadow map, handed in instead of geometry: the GI then
/// draws no light view and reads these (docs/library.md). The host renders it from the light
/// with [`Gi::light_view_proj`] and writes, per texel, what birsm's RSM pass does
/// (passes/rsm/rsm.wgsl): world position with w = 1 on geometry, unit world normal, and the
/// power the texel's surface reflects, Φ_p = albedo · E⊥ · A⊥ (directional) or
/// albedo · I · falloff · ω_p (spot), times [`Gi::rsm_flux_scale`], with the texel's world area
/// in alpha.
/// The views are `D2Array` views of one layer (one light view: a single directional or spot
/// light; a 2D texture's view with `dimension: Some(D2Array)` will do).
#[derive(Debug, Clone)]
pub struct HostRsm {
    /// World position (xyz), w = 1 on geometry; float-sampled (birsm's: `Rgba32Float`).
    pub position: wgpu::TextureView,
    /// Unit world normal; float-sampled (birsm's: `Rgba16Float`).
    pub normal: wgpu::TextureView,
    /// Reflected flux × the flux scale (rgb), texel area (a); float-sampled (birsm's:
    /// `Rgba16Float`).
    pub flux: wgpu::TextureView,
    /// Width and height of all three, texels: must equal the settings' `rsm.resolution`.
    pub resolution: u32,
    /// World bounds of the scene (the light's projection and the light volumes are fitted to it).
    pub bounds: Aabb,
    /// World triangles for BIRSM's occlusion (may be empty with occlusion off).
    pub triangles: Vec<[Vec3; 3]>,
    /// Each triangle's diffuse reflectance, for BIRSM's bounces (may be empty with one bounce).
    pub triangle_albedo: Vec<Vec3>,
}

/// What the light's view is drawn from.
#[derive(Debug, Clone)]
pub enum LightGeometry {
    /// birsm's own scene upload (materials and textures as the scene has them).
    Scene(Arc<GpuScene>),
    /// A host's buffers.
    Host(HostGeometry),
    /// A host's own RSM: nothing is drawn.
    Rsm(HostRsm),
}

/// The host's frame as the GI reads it.
#[derive(Debug, Clone, Copy)]
pub struct GiFrame<'a> {
    /// The camera's G-buffer.
    pub gbuffer: GBufferViews<'a>,
    /// Direct light with its shadow visibility in alpha (1 lit, 0 shadowed), of the G-buffer's
    /// size, any float format: needed only for [`IndirectOn::Shadowed`] (the thesis' "indirect
    /// light only in shadow").
    pub shadow_mask: Option<&'a wgpu::TextureView>,
}

/// The light's view: drawn by the GI into its own RSM (the pass for the geometry, its bind
/// group, the targets), or a host's RSM, read as it is.
// One per `Gi`: the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum LightView {
    /// `groups[v]` binds light view v (all [`MAX_LIGHT_VIEWS`], built once); `rsm` has a layer
    /// per view of the current lights, and `drawn[v]` is the view layer v was last drawn with
    /// (the per-view static-light cache).
    Drawn {
        geometry: Drawn,
        pass: RsmPass,
        groups: Vec<wgpu::BindGroup>,
        rsm: RsmTargets,
        drawn: Vec<Option<LightUniform>>,
    },
    Host(HostRsm),
}

/// Geometry the GI draws the light's view from.
#[derive(Debug)]
enum Drawn {
    Scene(Arc<GpuScene>),
    Host(HostGeometry),
}

impl LightView {
    fn new(
        device: &wgpu::Device,
        geometry: LightGeometry,
        light: &wgpu::Buffer,
        resolution: u32,
    ) -> Result<Self> {
        let geometry = match geometry {
            LightGeometry::Rsm(host) => {
                check_bounds("host RSM", host.bounds)?;
                return Ok(Self::Host(host));
            }
            LightGeometry::Scene(scene) => Drawn::Scene(scene),
            LightGeometry::Host(host) => Drawn::Host(host),
        };
        let (pass, groups) = match &geometry {
            Drawn::Scene(scene) => {
                let pass = RsmPass::new(device, scene.features);
                let groups = pass.bind(device, light, MAX_LIGHT_VIEWS, scene);
                (pass, groups)
            }
            Drawn::Host(host) => {
                validate_host(host)?;
                let pass = RsmPass::new_host(device, host.layout);
                let materials: Vec<GpuMaterial> = host
                    .draws
                    .iter()
                    .map(|d| GpuMaterial {
                        albedo: [d.albedo[0], d.albedo[1], d.albedo[2], 1.0],
                        texture: [-1.0, 0.0, 0.0, 0.0],
                    })
                    .collect();
                let materials = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("birsm_gi_host_materials"),
                    contents: bytemuck::cast_slice(&materials),
                    usage: wgpu::BufferUsages::STORAGE,
                });
                // Host materials are untextured; the layout still wants a texture array.
                let white = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("birsm_gi_host_no_texture"),
                    size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                });
                let white_view = white.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("birsm_gi_host_no_texture_view"),
                    dimension: Some(wgpu::TextureViewDimension::D2Array),
                    ..Default::default()
                });
                let sampler = crate::passes::linear_sampler(device, "birsm_gi_host_sampler");
                let groups = (0..MAX_LIGHT_VIEWS)
                    .map(|v| {
                        device.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some(&format!("birsm_gi_host_rsm_bind_group{v}")),
                            layout: &pass.layout,
                            entries: &[
                                crate::passes::light_view_entry(0, light, v),
                                wgpu::BindGroupEntry { binding: 1, resource: materials.as_entire_binding() },
                                wgpu::BindGroupEntry {
                                    binding: 2,
                                    resource: wgpu::BindingResource::TextureView(&white_view),
                                },
                                wgpu::BindGroupEntry {
                                    binding: 3,
                                    resource: wgpu::BindingResource::Sampler(&sampler),
                                },
                            ],
                        })
                    })
                    .collect();
                (pass, groups)
            }
        };
        let rsm = RsmTargets::new(device, resolution, 1);
        Ok(Self::Drawn { geometry, pass, groups, rsm, drawn: vec![None] })
    }

    fn bounds(&self) -> Aabb {
        match self {
            Self::Drawn { geometry: Drawn::Scene(s), .. } => s.bounds,
            Self::Drawn { geometry: Drawn::Host(h), .. } => h.bounds,
            Self::Host(r) => r.bounds,
        }
    }

    fn triangles(&self) -> &[[Vec3; 3]] {
        match self {
            Self::Drawn { geometry: Drawn::Scene(s), .. } => &s.triangles,
            Self::Drawn { geometry: Drawn::Host(h), .. } => &h.triangles,
            Self::Host(r) => &r.triangles,
        }
    }

    /// Each of [`LightView::triangles`]' reflectance (may be empty for host geometry).
    fn triangle_albedo(&self) -> &[Vec3] {
        match self {
            Self::Drawn { geometry: Drawn::Scene(s), .. } => &s.triangle_albedo,
            Self::Drawn { geometry: Drawn::Host(h), .. } => &h.triangle_albedo,
            Self::Host(r) => &r.triangle_albedo,
        }
    }

    /// The RSM the techniques read.
    fn views(&self) -> RsmViews<'_> {
        match self {
            Self::Drawn { rsm, .. } => rsm.views(),
            Self::Host(r) => RsmViews {
                position: &r.position,
                normal: &r.normal,
                flux: &r.flux,
                resolution: r.resolution,
                layers: 1,
            },
        }
    }

    /// The GI's own RSM targets (none for a host RSM).
    fn targets(&self) -> Option<&RsmTargets> {
        match self {
            Self::Drawn { rsm, .. } => Some(rsm),
            Self::Host(_) => None,
        }
    }

    /// Checks `settings` against the light view: a host RSM's resolution is fixed.
    fn check(&self, settings: &RenderSettings) -> Result<()> {
        let bounces = settings.technique == Technique::Birsm && settings.birsm.bounces > 1;
        let (triangles, albedo) = (self.triangles().len(), self.triangle_albedo().len());
        match self {
            Self::Host(r) if r.resolution != settings.rsm.resolution => Err(Error::InvalidSettings(format!(
                "the host RSM is {}², the settings' rsm.resolution is {}",
                r.resolution, settings.rsm.resolution
            ))),
            _ if bounces && (triangles == 0 || albedo != triangles) => Err(Error::InvalidSettings(format!(
                "BIRSM bounces {} need the scene's triangles and an albedo for each ({triangles} triangles, \
                 {albedo} albedos)",
                settings.birsm.bounces
            ))),
            _ => Ok(()),
        }
    }

    /// Reallocates the GI's own RSM for `resolution` and `views` layers (nothing for a host
    /// RSM); returns whether it did.
    fn resize(&mut self, device: &wgpu::Device, resolution: u32, views: usize) -> bool {
        if let Self::Drawn { rsm, drawn, .. } = self {
            if rsm.resolution != resolution || rsm.layer_count() as usize != views {
                *rsm = RsmTargets::new(device, resolution, views as u32);
                *drawn = vec![None; views];
                return true;
            }
        }
        false
    }

    /// The views whose layer does not hold `views[v]`: what [`LightView::encode`] draws.
    fn stale(&self, views: &[LightUniform]) -> Vec<bool> {
        match self {
            Self::Drawn { drawn, .. } => {
                views.iter().zip(drawn).map(|(v, d)| d.as_ref() != Some(v)).collect()
            }
            Self::Host(_) => vec![false; views.len()],
        }
    }

    /// Forgets what the layers hold (the geometry moved).
    fn forget(&mut self) {
        if let Self::Drawn { drawn, .. } = self {
            drawn.iter_mut().for_each(|d| *d = None);
        }
    }

    /// Draws the RSM layers of the views `redraw` marks (nothing for a host RSM) and records
    /// that they hold `views`.
    fn encode(&mut self, encoder: &mut wgpu::CommandEncoder, views: &[LightUniform], redraw: &[bool]) {
        let Self::Drawn { geometry, pass, groups, rsm, drawn } = self else { return };
        for (v, view) in views.iter().enumerate().filter(|(v, _)| redraw[*v]) {
            drawn[v] = Some(*view);
        }
        let groups = &groups[..views.len()];
        let redraw = |v: usize| redraw[v];
        match geometry {
            Drawn::Scene(scene) => pass.encode(encoder, |p| scene.draw(p), rsm, groups, redraw),
            Drawn::Host(host) => {
                let draw = |p: &mut wgpu::RenderPass<'_>| {
                    p.set_vertex_buffer(0, host.vertices.slice(..));
                    p.set_index_buffer(host.indices.slice(..), host.index_format);
                    for (i, d) in host.draws.iter().enumerate() {
                        let i = i as u32;
                        p.draw_indexed(d.indices.clone(), d.base_vertex, i..i + 1);
                    }
                };
                pass.encode(encoder, draw, rsm, groups, redraw)
            }
        }
    }
}

fn validate_host(host: &HostGeometry) -> Result<()> {
    let bad = |what: String| Err(Error::InvalidSettings(format!("host geometry: {what}")));
    let l = host.layout;
    if host.draws.is_empty() {
        return bad("no draws".into());
    }
    if host.draws.len() > MAX_HOST_DRAWS {
        return bad(format!("{} draws, at most {MAX_HOST_DRAWS}", host.draws.len()));
    }
    if l.stride == 0 || l.stride % 4 != 0 || l.position_offset % 4 != 0 || l.normal_offset % 4 != 0 {
        return bad(format!("vertex stride and offsets must be non-zero multiples of 4 ({l:?})"));
    }
    if l.position_offset + 12 > l.stride || l.normal_offset + 12 > l.stride {
        return bad(format!("position and normal (12 bytes each) must lie within the stride ({l:?})"));
    }
    if let Some(d) = host.draws.iter().find(|d| d.albedo.iter().any(|a| !(0.0..=1.0).contains(a))) {
        return bad(format!("albedo {:?} outside 0..=1", d.albedo));
    }
    check_bounds("host geometry", host.bounds)
}

/// A host's scene bounds must be a box: finite, max > min on every axis.
fn check_bounds(what: &str, b: Aabb) -> Result<()> {
    if !(b.min.is_finite() && b.max.is_finite() && b.max.cmpgt(b.min).all()) {
        return Err(Error::InvalidSettings(format!(
            "{what}: bounds {:?}..{:?} must be finite with max > min on every axis",
            b.min, b.max
        )));
    }
    Ok(())
}

/// What each technique owns; one variant at a time (one per `Gi`: sizes do not matter).
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Resources {
    /// No indirect light.
    Direct,
    Rsm(RsmResources),
    Birsm(BirsmResources),
    Lpv(LpvResources),
}

/// What the light-dependent work (RSM, and BIRSM's injection, mips and propagation) depends on:
/// when it is unchanged, that work is skipped (the static-light cache; docs/birsm.md). The
/// camera is not part of it.
#[derive(Debug, Clone, PartialEq)]
struct LightCacheKey {
    technique: Technique,
    lights: Vec<LightUniform>,
    rsm: RsmSettings,
    birsm: BirsmSettings,
    lpv: LpvSettings,
    /// The camera, where the light-dependent work reads the G-buffer (LPV's occlusion).
    camera: Option<CameraUniform>,
}

/// The host's frame, kept to rebind the techniques when the settings change.
#[derive(Debug)]
struct FrameViews {
    position: wgpu::TextureView,
    normal: wgpu::TextureView,
    albedo: wgpu::TextureView,
    size: (u32, u32),
    /// The host's shadow mask, or a 1×1 placeholder that is never read.
    mask: wgpu::TextureView,
    has_mask: bool,
}

impl FrameViews {
    fn new(device: &wgpu::Device, frame: &GiFrame<'_>) -> Self {
        let g = frame.gbuffer;
        let mask = match frame.shadow_mask {
            Some(v) => v.clone(),
            None => {
                Target::new(device, "birsm_gi_no_shadow_mask", (1, 1), DIRECT_FORMAT, READABLE_TARGET).view
            }
        };
        Self {
            position: g.position.clone(),
            normal: g.normal.clone(),
            albedo: g.albedo.clone(),
            size: g.size,
            mask,
            has_mask: frame.shadow_mask.is_some(),
        }
    }

    fn gbuffer(&self) -> GBufferViews<'_> {
        GBufferViews { position: &self.position, normal: &self.normal, albedo: &self.albedo, size: self.size }
    }
}

/// One-bounce diffuse indirect light for a host renderer (see the module docs).
#[derive(Debug)]
pub struct Gi {
    device: wgpu::Device,
    queue: wgpu::Queue,
    settings: RenderSettings,
    light_view: LightView,
    rsm_gather: RsmGatherPass,
    birsm: BirsmPasses,
    lpv: LpvPasses,
    /// The light views' parameter blocks ([`LightUniform`], [`LIGHT_VIEW_STRIDE`] apart).
    light: wgpu::Buffer,
    /// The same blocks as a texture, a row per view ([`Gi::light_table`]).
    light_table: crate::passes::Target,
    last_lights: Vec<LightUniform>,
    /// Which RSM layers this frame redraws (set by `prepare`), and how many the last frame drew.
    rsm_redraw: Vec<bool>,
    rsm_views_drawn: usize,
    resources: Resources,
    frame: FrameViews,
    /// The scene's opacity for BIRSM's occlusion, for the grids it was built on (N slices of
    /// R_o² cells, `opacity::opacity_resolution`; the bounces' coarser one besides): kept while
    /// the light moves and settings change, rebuilt only for another grid.
    opacity_cache: Vec<((u32, u32), Arc<Opacity>)>,
    opacity_builds: u32,
    /// What the light-dependent targets hold, and this frame's key (set by `prepare`).
    light_cache: Option<LightCacheKey>,
    key: Option<LightCacheKey>,
    /// The timer of [`Gi::encode`] (hosts that time passes themselves pass a [`Recorder`]).
    timer: Option<PassTimer>,
    last_passes: Vec<&'static str>,
}

impl Gi {
    /// Builds the passes and the technique's resources for `settings` (validated against the
    /// device's limits), drawing the light's view from `geometry`, for the host's `frame`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        settings: &RenderSettings,
        geometry: LightGeometry,
        frame: GiFrame<'_>,
    ) -> Result<Self> {
        let limits = device.limits();
        settings.validate(&limits)?;
        validate_frame(settings, &frame, &limits)?;
        crate::gpu::creating(device, "the GI's passes and resources", || {
            Self::create(device, queue, settings, geometry, frame)
        })?
    }

    fn create(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        settings: &RenderSettings,
        geometry: LightGeometry,
        frame: GiFrame<'_>,
    ) -> Result<Self> {
        let light = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("birsm_light_uniform"),
            size: MAX_LIGHT_VIEWS as u64 * LIGHT_VIEW_STRIDE,
            usage: crate::passes::PARAMS_USAGE,
            mapped_at_creation: false,
        });
        let light_table = crate::passes::Target::new(
            device,
            "birsm_light_table",
            (LIGHT_TABLE_WIDTH, MAX_LIGHT_VIEWS as u32),
            wgpu::TextureFormat::Rgba32Float,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        let light_view = LightView::new(device, geometry, &light, settings.rsm.resolution)?;
        light_view.check(settings)?;
        let mut gi = Self {
            device: device.clone(),
            queue: queue.clone(),
            settings: settings.clone(),
            light_view,
            rsm_gather: RsmGatherPass::new(device),
            birsm: BirsmPasses::new(device),
            lpv: LpvPasses::new(device),
            light,
            light_table,
            last_lights: vec![bytemuck::Zeroable::zeroed()],
            rsm_redraw: vec![true],
            rsm_views_drawn: 0,
            resources: Resources::Direct,
            frame: FrameViews::new(device, &frame),
            opacity_cache: Vec::new(),
            opacity_builds: 0,
            light_cache: None,
            key: None,
            timer: None,
            last_passes: Vec::new(),
        };
        gi.ensure_resources(false);
        Ok(gi)
    }

    /// Changes settings; reallocates only what depends on what changed. The static-light cache
    /// stays valid when only gather-side settings changed (the volume filter, …).
    /// When the GPU cannot allocate what they need, the previous settings are restored and
    /// [`Error::Allocation`] returned.
    pub fn set_settings(&mut self, settings: &RenderSettings) -> Result<()> {
        settings.validate(&self.device.limits())?;
        if !self.frame.has_mask && settings.indirect_on == IndirectOn::Shadowed {
            return Err(no_mask());
        }
        self.light_view.check(settings)?;
        let (device, old) = (self.device.clone(), self.settings.clone());
        let result = crate::gpu::creating(&device, "the GI's resources for these settings", || {
            self.apply_settings(settings)
        });
        if result.is_err() {
            let _ = crate::gpu::creating(&device, "the previous settings' resources", || {
                self.apply_settings(&old)
            });
        }
        result
    }

    fn apply_settings(&mut self, settings: &RenderSettings) {
        self.settings = settings.clone();
        let rsm_changed =
            self.light_view.resize(&self.device, settings.rsm.resolution, self.last_lights.len());
        self.ensure_resources(rsm_changed);
    }

    /// Rebinds to the host's new frame (after a resize, or new G-buffer textures).
    pub fn set_frame(&mut self, frame: GiFrame<'_>) -> Result<()> {
        validate_frame(&self.settings, &frame, &self.device.limits())?;
        let device = self.device.clone();
        crate::gpu::creating(&device, "the GI's bindings to the frame", || self.bind_frame(frame))
    }

    fn bind_frame(&mut self, frame: GiFrame<'_>) {
        self.frame = FrameViews::new(&self.device, &frame);
        let (d, g, mask) = (&self.device, self.frame.gbuffer(), &self.frame.mask);
        match &mut self.resources {
            Resources::Direct => {}
            Resources::Rsm(r) => {
                *r = RsmResources::new(
                    d,
                    &self.queue,
                    &self.rsm_gather,
                    &self.settings.rsm,
                    self.light_view.views(),
                    &self.light,
                    g,
                    mask,
                )
            }
            Resources::Birsm(b) => b.rebind_frame(d, &self.birsm, g, mask),
            Resources::Lpv(l) => l.rebind_frame(d, &self.lpv, self.light_view.views(), g, mask),
        }
        self.light_cache = None;
    }

    /// Forgets the static-light cache: call when the geometry moved (the GI cannot see that).
    pub fn invalidate_light(&mut self) {
        self.light_cache = None;
        self.light_view.forget();
    }

    /// Allocates the technique's resources when they do not match the settings (or the RSM was
    /// reallocated), frees the other techniques'.
    fn ensure_resources(&mut self, rsm_changed: bool) {
        let s = &self.settings;
        let current = !rsm_changed
            && match (&self.resources, s.technique) {
                (Resources::Direct, Technique::Direct) => true,
                (Resources::Rsm(r), Technique::Rsm) => r.settings == s.rsm,
                (Resources::Birsm(b), Technique::Birsm) => b.settings.light_part() == s.birsm.light_part(),
                (Resources::Lpv(l), Technique::Lpv) => l.settings.light_part() == s.lpv.light_part(),
                _ => false,
            };
        if current {
            // They differ at most in the gather's settings, which the kept resources read from
            // their own copy (the lookup offset, the near field's denoise).
            match &mut self.resources {
                Resources::Birsm(b) => b.settings = s.birsm.clone(),
                Resources::Lpv(l) => l.settings = s.lpv.clone(),
                _ => {}
            }
            return;
        }
        // Free the old resources before allocating the new ones.
        self.resources = Resources::Direct;
        self.light_cache = None;
        let (d, g, mask) = (&self.device, self.frame.gbuffer(), &self.frame.mask);
        self.resources = match s.technique {
            Technique::Direct => Resources::Direct,
            Technique::Rsm => Resources::Rsm(RsmResources::new(
                d,
                &self.queue,
                &self.rsm_gather,
                &s.rsm,
                self.light_view.views(),
                &self.light,
                g,
                mask,
            )),
            Technique::Birsm => {
                let volume = SceneVolume::new(&self.light_view.bounds());
                let bounce_grid = (s.birsm.bounces > 1).then(|| bounce_settings(&s.birsm));
                // The grids occlusion needs: bounce 1's, and the bounces' (often the same).
                let grids: Vec<_> = [Some(&s.birsm), bounce_grid.as_ref()].into_iter().flatten().collect();
                let mut opacities = Vec::new();
                for b in grids.iter().filter(|b| b.occlusion) {
                    let key = (b.slices, opacity_resolution(b));
                    let cached = self.opacity_cache.iter().find(|(k, _)| *k == key).map(|(_, o)| o.clone());
                    opacities.push(cached.unwrap_or_else(|| {
                        let o = Arc::new(Opacity::build(self.light_view.triangles(), &volume, b));
                        // One grid per slicing at most is kept besides the current ones.
                        self.opacity_cache.truncate(2);
                        self.opacity_cache.insert(0, (key, o.clone()));
                        self.opacity_builds += 1;
                        o
                    }));
                }
                Resources::Birsm(BirsmResources::new(
                    d,
                    &self.queue,
                    &self.birsm,
                    [opacities.first().map(|o| &**o), opacities.last().map(|o| &**o)],
                    &s.birsm,
                    volume,
                    self.light_view.views(),
                    (self.light_view.triangles(), self.light_view.triangle_albedo()),
                    g,
                    mask,
                    &self.light_table.view,
                ))
            }
            Technique::Lpv => Resources::Lpv(LpvResources::new(
                d,
                &self.lpv,
                &s.lpv,
                LpvGrid::new(&self.light_view.bounds(), s.lpv.resolution),
                self.light_view.views(),
                g,
                mask,
            )),
        };
    }

    /// Writes this frame's parameters (the lights', the technique's) and decides whether the
    /// static-light cache holds. Call once a frame before the `encode_*` calls. `lights`: 1..=
    /// [`crate::scene::MAX_LIGHTS`] (with a host RSM, one light of one view). A new number of
    /// light views reallocates the RSM and rebinds the technique; an error leaves the last
    /// frame's lights in place.
    pub fn prepare(&mut self, camera: &GiCamera, lights: &[Light]) -> Result<()> {
        let bounds = self.light_view.bounds();
        let count = crate::uniforms::view_count(lights);
        if lights.is_empty() || lights.len() > crate::scene::MAX_LIGHTS {
            return Err(Error::InvalidSettings(format!(
                "{} lights; 1..={} are supported",
                lights.len(),
                crate::scene::MAX_LIGHTS
            )));
        }
        if let LightView::Host(_) = self.light_view {
            if count != 1 {
                return Err(Error::InvalidSettings(format!(
                    "a host RSM holds one light view; these lights have {count} (a point light has six)"
                )));
            }
        }
        let reads = self.settings.rsm_reads_per_pixel(count);
        if reads > MAX_LOOP_ITERATIONS {
            return Err(Error::InvalidSettings(format!(
                "these settings read {reads} RSM texels a pixel over {count} light views; at most \
                 {MAX_LOOP_ITERATIONS} (lavapipe ends a shader's loops after that many iterations in all, \
                 and a GPU's driver would time out): fewer samples or a smaller brute-force RSM"
            )));
        }
        if count != self.last_lights.len() {
            let device = self.device.clone();
            crate::gpu::creating(&device, "the RSM's layers for these lights", || {
                let changed = self.light_view.resize(&self.device, self.settings.rsm.resolution, count);
                self.last_lights = vec![bytemuck::Zeroable::zeroed(); count];
                self.ensure_resources(changed);
            })?;
        }
        let s = &self.settings;
        let views = LightUniform::views(lights, &bounds, s.shadow_map_resolution(), &s.shadow);
        self.queue.write_buffer(&self.light, 0, bytemuck::cast_slice(&views));
        self.queue.write_texture(
            self.light_table.texture.as_image_copy(),
            bytemuck::cast_slice(&views),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(LIGHT_VIEW_STRIDE as u32),
                rows_per_image: None,
            },
            wgpu::Extent3d { width: LIGHT_TABLE_WIDTH, height: views.len() as u32, depth_or_array_layers: 1 },
        );
        let shadowed = s.indirect_on == IndirectOn::Shadowed;
        let (flux_scale, size) = (views[0].flux_scale(), self.frame.size);
        let (eye, pixel_angle) = (camera.position, camera.pixel_angle(size.1));
        match &self.resources {
            Resources::Direct => {}
            Resources::Rsm(r) => r.write_params(&self.queue, eye, pixel_angle, size, shadowed),
            Resources::Birsm(b) => b.write_gather_params(&self.queue, flux_scale, shadowed, eye, pixel_angle),
            Resources::Lpv(l) => l.write_params(&self.queue, eye, pixel_angle, size, flux_scale, shadowed),
        }
        let lpv_occlusion = s.technique == Technique::Lpv && s.lpv.occlusion;
        self.key = Some(LightCacheKey {
            technique: s.technique,
            lights: views.clone(),
            rsm: s.rsm.clone(),
            birsm: s.birsm.light_part(),
            lpv: s.lpv.light_part(),
            camera: lpv_occlusion.then(|| camera.uniform()),
        });
        self.rsm_redraw = self.light_view.stale(&views);
        self.last_lights = views;
        Ok(())
    }

    /// Whether this frame (after [`Gi::prepare`]) reuses the light-dependent work of the last.
    pub fn light_cached(&self) -> bool {
        self.settings.technique.uses_rsm() && self.key.is_some() && self.light_cache == self.key
    }

    /// Records the light's views: the reflective shadow map's layers whose light moved (all of
    /// them after a settings or geometry change), unless the technique needs none. Its depth
    /// ([`Gi::rsm`]) can then shadow the host's direct light.
    pub fn encode_rsm(&mut self, rec: &mut Recorder<'_>) {
        self.rsm_views_drawn = 0;
        let drawn = self.light_view.targets().is_some();
        if drawn && self.settings.technique.uses_rsm() && self.rsm_redraw.contains(&true) {
            let (views, redraw) = (&self.last_lights, &self.rsm_redraw);
            let light_view = &mut self.light_view;
            rec.pass("rsm", |e| light_view.encode(e, views, redraw));
            self.rsm_views_drawn = redraw.iter().filter(|r| **r).count();
        }
    }

    /// How many RSM layers (light views) the last [`Gi::encode_rsm`] drew: 0 when the lights
    /// stood still, one light's views when only it moved.
    pub fn rsm_views_drawn(&self) -> usize {
        self.rsm_views_drawn
    }

    /// Records the technique's light-dependent passes (unless cached) and its gather into `out`
    /// ([`OUTPUT_FORMAT`], the G-buffer's size). The G-buffer (and shadow mask) must be recorded
    /// before. With `direct`, `out` is cleared to zero.
    pub fn encode_indirect(&mut self, rec: &mut Recorder<'_>, out: &wgpu::TextureView) {
        let cached = self.light_cached();
        let filter = (self.settings.birsm.filter, self.settings.lpv.filter);
        let resolution = self.settings.birsm.gather;
        match &self.resources {
            Resources::Direct => rec.untimed(|e| crate::passes::clear(e, "birsm_gi_clear", out)),
            Resources::Rsm(r) => rec.pass("rsm_gather", |e| r.encode_gather(e, &self.rsm_gather, out)),
            Resources::Birsm(b) => {
                // Injection → mips → propagation (→ ambient cube, with directional transfer), and
                // the same for the bounces after the first.
                if !cached {
                    b.encode_light(rec, &self.birsm);
                    if b.bounces.is_some() {
                        rec.pass("bounce", |e| b.encode_bounces(e, &self.birsm));
                    }
                }
                // Gather from the light volume (or the ambient cube).
                rec.pass("birsm_gather", |e| b.encode_gather(e, &self.birsm, out, filter.0, resolution));
                if resolution == GatherResolution::Half {
                    rec.pass("birsm_upsample", |e| b.encode_upsample(e, &self.birsm, out));
                }
            }
            Resources::Lpv(l) => {
                // Injection (and the geometry volume) → propagation.
                if !cached {
                    rec.pass("lpv_inject", |e| l.encode_inject(e, &self.lpv));
                    rec.pass("lpv_propagate", |e| l.encode_propagate(e, &self.lpv));
                }
                rec.pass("lpv_gather", |e| l.encode_gather(e, &self.lpv, out, filter.1));
            }
        }
        if self.settings.technique.uses_rsm() {
            self.light_cache = self.key.clone();
        }
    }

    /// The whole frame for a host: [`Gi::prepare`], [`Gi::encode_rsm`] and
    /// [`Gi::encode_indirect`] into `encoder`, timed when [`Gi::set_timing`] is on. Record the
    /// G-buffer (and shadow mask) into `encoder` first, or submit them before.
    pub fn encode(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        camera: &GiCamera,
        lights: &[Light],
        out: &wgpu::TextureView,
    ) -> Result<()> {
        self.prepare(camera, lights)?;
        let (device, queue) = (self.device.clone(), self.queue.clone());
        let mut timer = self.timer.take();
        let mut rec = Recorder::new(&device, &queue, encoder, timer.as_mut());
        self.encode_rsm(&mut rec);
        self.encode_indirect(&mut rec, out);
        self.last_passes = rec.finish();
        self.timer = timer;
        Ok(())
    }

    /// Turns per-pass timing of [`Gi::encode`] on (in `mode`) or off; returns whether it is on.
    pub fn set_timing(&mut self, mode: Option<TimingMode>) -> bool {
        self.timer = mode.and_then(|m| PassTimer::new(&self.device, &self.queue, m));
        self.timer.is_some()
    }

    /// Milliseconds per pass of the last [`Gi::encode`] (waits for it), when timing is on.
    pub fn last_pass_times(&self) -> Result<Option<Vec<(&'static str, f64)>>> {
        self.timer.as_ref().map(|t| t.read(&self.device)).transpose()
    }

    /// The passes the last [`Gi::encode`] ran, in order.
    pub fn last_passes(&self) -> &[&'static str] {
        &self.last_passes
    }

    /// The current settings.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The reflective shadow map the GI draws (its depth is the light's shadow map); none with
    /// a host's own RSM ([`LightGeometry::Rsm`]).
    pub fn rsm(&self) -> Option<&RsmTargets> {
        self.light_view.targets()
    }

    /// The light views' parameter blocks (`shaders/light.wgsl` `array<Light>`, one per
    /// [`LIGHT_VIEW_STRIDE`] bytes), written by [`Gi::prepare`].
    pub fn light_buffer(&self) -> &wgpu::Buffer {
        &self.light
    }

    /// The same blocks as an `Rgba32Float` texture, [`LIGHT_TABLE_WIDTH`] texels a row, a row
    /// per light view (`passes/lighting/lighting.wgsl` `light_view`). A full-screen pass that
    /// reads every view at every pixel reads it here: lavapipe loads a storage buffer at a
    /// per-pixel index lane by lane with bounds checks; read from the buffer, the direct light's
    /// pass took 228–237 ms on `cornell` against 87–107 ms from this texture (docs/bench.md).
    pub fn light_table(&self) -> &wgpu::TextureView {
        &self.light_table.view
    }

    /// The light views of the last [`Gi::prepare`], in the order of the RSM's layers.
    pub fn light_views(&self) -> &[LightUniform] {
        &self.last_lights
    }

    /// World to the first light view's clip space of the last [`Gi::prepare`]: the projection
    /// of the RSM's depth, for a host that shadows its direct light with it (compare the
    /// fragment's `z`; no depth bias is applied) or draws its own RSM.
    pub fn light_view_proj(&self) -> Mat4 {
        Mat4::from_cols_array_2d(&self.last_lights[0].view_proj)
    }

    /// The factor the last frame's RSM stored flux with (stored = physical × factor), the same
    /// for every light view.
    pub fn rsm_flux_scale(&self) -> f32 {
        self.last_lights[0].flux_scale()
    }

    /// The world bounds the light and the volumes are fitted to.
    pub fn bounds(&self) -> Aabb {
        self.light_view.bounds()
    }

    /// BIRSM's slice images and light volume, while the technique is `birsm`.
    pub fn birsm_resources(&self) -> Option<&BirsmResources> {
        match &self.resources {
            Resources::Birsm(b) => Some(b),
            _ => None,
        }
    }

    /// LPV's grids, while the technique is `lpv`.
    pub fn lpv_resources(&self) -> Option<&LpvResources> {
        match &self.resources {
            Resources::Lpv(l) => Some(l),
            _ => None,
        }
    }

    /// How many times BIRSM's opacity volume has been voxelised: once per grid (N, R_o) in a
    /// row, never for a light move or another setting.
    pub fn opacity_builds(&self) -> u32 {
        self.opacity_builds
    }
}

fn no_mask() -> Error {
    Error::InvalidSettings(
        "indirect light on shadowed pixels only needs a shadow mask (GiFrame::shadow_mask)".into(),
    )
}

fn validate_frame(settings: &RenderSettings, frame: &GiFrame<'_>, limits: &wgpu::Limits) -> Result<()> {
    validate_size(frame.gbuffer.size.0, frame.gbuffer.size.1, limits)?;
    if frame.shadow_mask.is_none() && settings.indirect_on == IndirectOn::Shadowed {
        return Err(no_mask());
    }
    Ok(())
}

/// Every WGSL module the GI and the renderer build pipelines from, as `(label, source)`: the
/// tests validate exactly what the GPU compiles.
pub fn shader_modules() -> Vec<(&'static str, String)> {
    use crate::passes::*;
    use crate::techniques::birsm::*;
    vec![
        ("birsm_shadow", shadow::ShadowPass::source()),
        ("birsm_gbuffer", gbuffer::GBufferPass::source()),
        ("birsm_lighting", lighting::LightingPass::source()),
        ("birsm_composite", composite::CompositePass::source()),
        ("birsm_rsm", rsm::RsmPass::source()),
        ("birsm_rsm_gather", rsm_gather::RsmGatherPass::source()),
        ("birsm_inject", inject::InjectPass::inject_source()),
        ("birsm_inject_reduce", inject::InjectPass::reduce_source()),
        ("birsm_inject_resolve", inject::InjectPass::resolve_source()),
        ("birsm_mips", mips::MipsPass::source()),
        ("birsm_propagate", propagate::PropagatePass::source()),
        ("birsm_cube", birsm_cube::AmbientCubePass::source()),
        ("birsm_gather", birsm_gather::BirsmGatherPass::source()),
        ("birsm_bounce_reflect", bounce::BouncePass::reflect_source()),
        ("birsm_bounce_sum", bounce::BouncePass::sum_source()),
        ("lpv_inject", lpv_inject::LpvInjectPass::source()),
        ("lpv_propagate", lpv_propagate::LpvPropagatePass::source()),
        ("lpv_gather", lpv_gather::LpvGatherPass::source()),
    ]
}

#[cfg(test)]
mod tests {
    use crate::shaders::*;

    /// Every module parses and validates with naga, no GPU needed, with the capabilities
    /// every adapter birsm accepts has: WebGPU-compliant ones (`gpu.rs`), whose downlevel
    /// flags include `SHADER_F16_IN_F32` (`pack2x16float`, the half-resolution gather's samples).
    #[test]
    fn every_wgsl_module_validates() {
        for (label, source) in super::shader_modules() {
            let module = naga::front::wgsl::parse_str(&source)
                .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(&source)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default() | naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32,
            )
            .validate(&module)
            .unwrap_or_else(|e| panic!("{label}: {e:?}"));
        }
    }

    /// No module reads a uniform buffer: parameter blocks are read-only storage buffers, which
    /// lavapipe does not recompile and leak a shader for at every bind (`passes::params_entry`).
    #[test]
    fn no_module_uses_uniform_buffers() {
        for (label, source) in super::shader_modules() {
            let module = naga::front::wgsl::parse_str(&source).unwrap();
            for (_, var) in module.global_variables.iter() {
                assert_ne!(
                    var.space,
                    naga::AddressSpace::Uniform,
                    "{label}: `{}` is a uniform buffer; bind it with passes::params_entry as var<storage, read>",
                    var.name.as_deref().unwrap_or("?")
                );
            }
        }
    }

    /// Parameter blocks (storage-buffer structs) are read where lavapipe reads them once for all
    /// lanes: never by a fragment stage (the vertex stage hands them on as flat varyings,
    /// shaders/fullscreen.wgsl), and in a compute entry point only by its first statement, the
    /// copy into a private variable, before any branch or loop (passes::FULLSCREEN_PARAMS;
    /// DEVELOPERS.md). A read anywhere else cost 0.6 ms per float in BIRSM's collection stage.
    #[test]
    fn parameter_blocks_are_read_once_for_all_lanes() {
        use naga::{Expression, Handle, Statement};
        // The functions a body calls, transitively.
        fn calls(module: &naga::Module, block: &naga::Block, out: &mut Vec<Handle<naga::Function>>) {
            for s in block.iter() {
                match s {
                    Statement::Call { function, .. } if !out.contains(function) => {
                        out.push(*function);
                        calls(module, &module.functions[*function].body, out);
                    }
                    Statement::Block(b) => calls(module, b, out),
                    Statement::If { accept, reject, .. } => {
                        calls(module, accept, out);
                        calls(module, reject, out);
                    }
                    Statement::Loop { body, continuing, .. } => {
                        calls(module, body, out);
                        calls(module, continuing, out);
                    }
                    Statement::Switch { cases, .. } => cases.iter().for_each(|c| calls(module, &c.body, out)),
                    _ => {}
                }
            }
        }
        for (label, source) in super::shader_modules() {
            let module = naga::front::wgsl::parse_str(&source).unwrap();
            let blocks: Vec<Handle<naga::GlobalVariable>> = module
                .global_variables
                .iter()
                .filter(|(_, v)| {
                    matches!(v.space, naga::AddressSpace::Storage { .. })
                        && matches!(module.types[v.ty].inner, naga::TypeInner::Struct { .. })
                })
                .map(|(h, _)| h)
                .collect();
            let reads = |f: &naga::Function| {
                f.expressions
                    .iter()
                    .filter(|(_, e)| matches!(e, Expression::GlobalVariable(g) if blocks.contains(g)))
                    .count()
            };
            for entry in &module.entry_points {
                let mut called = Vec::new();
                calls(&module, &entry.function.body, &mut called);
                let name = format!("{label} `{}`", entry.name);
                // Vertex stages run three to a few thousand times a draw: read as they like.
                if entry.stage == naga::ShaderStage::Vertex {
                    continue;
                }
                for f in &called {
                    assert_eq!(
                        reads(&module.functions[*f]),
                        0,
                        "{name} calls a function that reads a parameter block"
                    );
                }
                let own = reads(&entry.function);
                match entry.stage {
                    naga::ShaderStage::Fragment => assert_eq!(own, 0, "{name} reads a parameter block"),
                    naga::ShaderStage::Compute if own > 0 => {
                        assert_eq!(own, 1, "{name} reads its parameter block more than once");
                        let first = entry.function.body.iter().find(|s| !matches!(s, Statement::Emit(_)));
                        let copied = match first {
                            Some(Statement::Store { value, .. }) => matches!(
                                entry.function.expressions[*value],
                                Expression::Load { pointer } if matches!(entry.function.expressions[pointer], Expression::GlobalVariable(g) if blocks.contains(&g))
                            ),
                            _ => false,
                        };
                        assert!(copied, "{name}: the first statement must copy the parameter block");
                    }
                    _ => {}
                }
            }
        }
    }

    /// The shared pieces are not dead weight: each is used by some module.
    #[test]
    fn all_modules_cover_every_pass_file() {
        let all: String = super::shader_modules().into_iter().map(|(_, s)| s).collect();
        for piece in [FULLSCREEN, LIGHT, CAMERA, SCENE_VERTEX, CUBIC] {
            assert!(all.contains(piece));
        }
    }

    /// Every parameter block's Rust mirror has the size and field offsets naga gives the WGSL
    /// struct, field by field and by name, in every module that declares it.
    #[test]
    fn rust_mirrors_match_the_wgsl_layouts() {
        use crate::gpu_scene::GpuMaterial;
        use crate::passes::{composite::*, lighting::*, lpv_gather::*, lpv_inject::*, rsm_gather::*};
        use crate::techniques::birsm::{birsm_cube::*, birsm_gather::*, bounce::*, inject::*, propagate::*};
        use crate::uniforms::{CameraUniform, LightUniform};
        macro_rules! mirror {
            ($wgsl:literal, $rust:ty, [$($field:ident),* $(,)?]) => {
                ($wgsl, std::mem::size_of::<$rust>(), vec![$((stringify!($field), std::mem::offset_of!($rust, $field))),*])
            };
        }
        let mirrors = [
            mirror!("Camera", CameraUniform, [view_proj, position]),
            mirror!(
                "Light",
                LightUniform,
                [view_proj, position, direction, color, spot, shadow, shadow2, view, pad]
            ),
            mirror!("Material", GpuMaterial, [albedo, texture]),
            mirror!("LightingParams", LightingParams, [ambient]),
            mirror!(
                "RsmGatherParams",
                RsmGatherParams,
                [samples, brute_force, resolution, shadowed, lowres, camera]
            ),
            mirror!("CompositeParams", CompositeParams, [exposure]),
            mirror!(
                "ReduceParams",
                ReduceParams,
                [volume_min, volume_inv_size, rsm_resolution, merge_cells, unused0, unused1]
            ),
            mirror!(
                "InjectParams",
                InjectParams,
                [
                    volume_min,
                    volume_inv_size,
                    slices,
                    resolution,
                    dominant,
                    rsm_resolution,
                    scale,
                    moments,
                    grid
                ]
            ),
            mirror!("ResolveParams", ResolveParams, [slices, resolution, negative, axis, scale, aspect]),
            mirror!(
                "PropagateParams",
                PropagateParams,
                [axis, negative, slices, transfers, sizes, opacity, groups, images]
            ),
            mirror!("CubeParams", CubeParams, [family_scale, aspect, cells, hemisphere, cube_pad, occlusion]),
            mirror!(
                "BirsmGatherParams",
                BirsmGatherParams,
                [
                    volume_min,
                    volume_inv_size,
                    family_scale,
                    shadowed,
                    hemisphere,
                    cube_pad,
                    lookup_offset,
                    camera,
                    near
                ]
            ),
            mirror!(
                "BounceParams",
                BounceParams,
                [volume_min, volume_inv_size, scale, width, cube_pad, lookup_offset, unused]
            ),
            mirror!("LpvParams", LpvParams, [grid, cells, rsm_resolution, stride, occlusion, scales, camera]),
            mirror!("LpvGatherParams", LpvGatherParams, [grid, cells, shadowed, damping, unused, scale]),
        ];
        // Every struct documented as a mirror is checked here.
        let names: Vec<&str> = mirrors.iter().map(|m| m.0).collect();
        let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut stack = vec![src];
        while let Some(dir) = stack.pop() {
            for e in std::fs::read_dir(dir).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    let text = std::fs::read_to_string(&p).unwrap();
                    // (Spelled in two parts so that this line is not a match itself.)
                    let needle = ["Mirror of", " WGSL `"].concat();
                    for (i, _) in text.match_indices(&needle) {
                        let name = text[i + needle.len()..].split('`').next().unwrap();
                        assert!(
                            names.contains(&name),
                            "{}: WGSL {name}'s mirror is not checked here",
                            p.display()
                        );
                    }
                }
            }
        }
        let modules: Vec<_> = super::shader_modules()
            .into_iter()
            .map(|(l, s)| (l, naga::front::wgsl::parse_str(&s).unwrap()))
            .collect();
        for (name, size, fields) in mirrors {
            let mut seen = 0;
            for (label, module) in &modules {
                let Some((_, ty)) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)) else {
                    continue;
                };
                let naga::TypeInner::Struct { members, span } = &ty.inner else {
                    panic!("{label}: {name} is not a struct")
                };
                assert_eq!(
                    *span as usize, size,
                    "{label}: WGSL {name} is {span} bytes, its Rust mirror {size}"
                );
                let wgsl: Vec<_> =
                    members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize)).collect();
                let rust: Vec<_> = fields.iter().map(|(f, o)| (f.to_string(), *o)).collect();
                assert_eq!(wgsl, rust, "{label}: {name}'s fields (name, offset), WGSL vs Rust");
                seen += 1;
            }
            assert!(seen > 0, "no module declares {name}");
        }
    }

    /// Constants that a shader repeats from Rust (array sizes, loop bounds) have Rust's values.
    #[test]
    fn wgsl_constants_match_rust() {
        use crate::techniques::birsm::{opacity::LATERAL_BLOCK, propagate::*};
        let modules: Vec<_> = super::shader_modules()
            .into_iter()
            .map(|(l, s)| (l, naga::front::wgsl::parse_str(&s).unwrap()))
            .collect();
        // A module's constant `name`: its literal.
        let literal = |label: &str, name: &str| -> naga::Literal {
            let (_, m) =
                modules.iter().find(|(l, _)| *l == label).unwrap_or_else(|| panic!("no module {label}"));
            let (_, c) = m
                .constants
                .iter()
                .find(|(_, c)| c.name.as_deref() == Some(name))
                .unwrap_or_else(|| panic!("{label}: no const {name}"));
            match m.global_expressions[c.init] {
                naga::Expression::Literal(l) => l,
                ref e => panic!("{label}: {name} is {e:?}, not a literal"),
            }
        };
        let value = |label: &str, name: &str| match literal(label, name) {
            naga::Literal::U32(v) => v,
            l => panic!("{label}: {name} is {l:?}, not a u32"),
        };
        let float = |label: &str, name: &str| match literal(label, name) {
            naga::Literal::F32(v) => v,
            l => panic!("{label}: {name} is {l:?}, not an f32"),
        };
        for label in ["birsm_propagate", "birsm_inject_resolve"] {
            let spread = float(label, "LEVEL_SPREAD");
            assert!((spread - crate::techniques::birsm::LEVEL_SPREAD).abs() < 1e-6, "{label}: {spread}");
        }
        assert_eq!(value("birsm_cube", "LATERAL_BLOCK"), LATERAL_BLOCK);
        assert_eq!(value("birsm_propagate", "WALK_LEVELS"), WALK_LEVELS);
        assert_eq!(value("birsm_propagate", "WALK_DEPTHS"), WALK_DEPTHS);
        assert_eq!(value("birsm_propagate", "WALK_RING"), WALK_RING);
    }
}
