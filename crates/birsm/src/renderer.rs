//! The frame recipe. [`Renderer::render`] reads top to bottom as the technique's passes, and
//! draws into any `wgpu::TextureView` — an offscreen texture for the CLI and the tests, a
//! swap-chain image for the viewer.

use crate::error::Result;
use crate::gi::{Gi, GiCamera, GiFrame, LightGeometry};
use crate::gpu::GpuContext;
use crate::gpu_scene::GpuScene;
use crate::passes::composite::{CompositeParams, CompositePass, LINEAR_FORMAT};
use crate::passes::gbuffer::{GBufferPass, GBufferTargets};
use crate::passes::lighting::{LightingParams, LightingPass, DIRECT_FORMAT};
use crate::passes::rsm::RsmTargets;
use crate::passes::rsm_gather::INDIRECT_FORMAT;
use crate::passes::shadow::{ShadowPass, ShadowTargets};
use crate::passes::{Target, READABLE_TARGET};
use crate::scene::{Camera, Light, Scene};
use crate::settings::{validate_size, RenderSettings, Technique};
use crate::techniques::birsm::gpu::BirsmResources;
use crate::techniques::lpv::gpu::LpvResources;
use crate::timing::Recorder;
use crate::uniforms::CameraUniform;
use std::sync::Arc;

/// Every pass the frame recipe can run, in frame order, by the name
/// [`Renderer::last_frame_passes`] and the per-pass timings use.
pub const PASS_NAMES: [&str; 16] = [
    "shadow",
    "rsm",
    "gbuffer",
    "lighting",
    "rsm_gather",
    "inject",
    "mips",
    "propagate",
    "birsm_cube",
    "bounce",
    "birsm_gather",
    "birsm_upsample",
    "lpv_inject",
    "lpv_propagate",
    "lpv_gather",
    "composite",
];

/// Textures whose size is the frame's.
#[derive(Debug)]
pub struct FrameTargets {
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// The camera's G-buffer.
    pub gbuffer: GBufferTargets,
    /// Direct radiance, shadow visibility in alpha.
    pub direct: Target,
    /// Indirect radiance (rgb) of techniques that compute it; alpha: 1 where fully gathered.
    pub indirect: Target,
    /// The final linear radiance, direct + indirect (what EXR output and metrics read).
    pub linear: Target,
}

impl FrameTargets {
    fn new(device: &wgpu::Device, size: (u32, u32)) -> Self {
        Self {
            size,
            gbuffer: GBufferTargets::new(device, size),
            direct: Target::new(device, "birsm_direct", size, DIRECT_FORMAT, READABLE_TARGET),
            indirect: Target::new(device, "birsm_indirect", size, INDIRECT_FORMAT, READABLE_TARGET),
            linear: Target::new(device, "birsm_linear", size, LINEAR_FORMAT, READABLE_TARGET),
        }
    }
}

/// The parameter blocks the host side of the frame writes once per frame (the light's is the
/// GI's, [`Gi::light_buffer`]).
#[derive(Debug)]
struct Uniforms {
    camera: wgpu::Buffer,
    lighting: wgpu::Buffer,
    composite: wgpu::Buffer,
}

/// Bind groups, rebuilt when the views they hold change.
#[derive(Debug)]
struct BindGroups {
    /// One per light view (all [`crate::uniforms::MAX_LIGHT_VIEWS`], built once).
    shadow: Vec<wgpu::BindGroup>,
    gbuffer: wgpu::BindGroup,
    lighting: wgpu::BindGroup,
    composite: wgpu::BindGroup,
}

/// The host side's passes, built once (the GI builds its own).
#[derive(Debug)]
struct Passes {
    shadow: ShadowPass,
    gbuffer: GBufferPass,
    lighting: LightingPass,
    composite: CompositePass,
}

/// Renders frames of one scene with one set of settings (both changeable): birsm's own host of
/// the GI interface ([`Gi`]) — its G-buffer, direct light and composite around the technique.
#[derive(Debug)]
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    settings: RenderSettings,
    scene: Arc<GpuScene>,
    passes: Passes,
    shadow: ShadowTargets,
    targets: FrameTargets,
    uniforms: Uniforms,
    bind_groups: BindGroups,
    /// The technique: RSM, light volumes, gathers.
    gi: Gi,
    /// The passes the last frame ran, in order.
    last_passes: Vec<&'static str>,
    /// GPU timestamps between passes, when enabled.
    timer: Option<crate::timing::PassTimer>,
}

impl Renderer {
    /// Uploads `scene`, builds every pipeline and allocates targets for a `size` frame whose
    /// display image has `display_format` (e.g. `Rgba8UnormSrgb`).
    pub fn new(
        gpu: &GpuContext,
        scene: &Scene,
        settings: RenderSettings,
        size: (u32, u32),
        display_format: wgpu::TextureFormat,
    ) -> Result<Self> {
        let device = gpu.device.clone();
        let limits = device.limits();
        settings.validate(&limits)?;
        validate_size(size.0, size.1, &limits)?;
        let scene = Arc::new(GpuScene::upload(gpu, scene)?);
        let uniform = |label: &str, size: usize| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage: crate::passes::PARAMS_USAGE,
                mapped_at_creation: false,
            })
        };
        use std::mem::size_of;
        let uniforms = Uniforms {
            camera: uniform("birsm_camera_uniform", size_of::<CameraUniform>()),
            lighting: uniform("birsm_lighting_params", size_of::<LightingParams>()),
            composite: uniform("birsm_composite_params", size_of::<CompositeParams>()),
        };
        let passes = Passes {
            shadow: ShadowPass::new(&device, scene.features),
            gbuffer: GBufferPass::new(&device, scene.features),
            lighting: LightingPass::new(&device),
            composite: CompositePass::new(&device, display_format),
        };
        let (shadow, targets) = crate::gpu::creating(&device, "the frame's targets", || {
            (ShadowTargets::new(&device, settings.shadow.resolution, 1), FrameTargets::new(&device, size))
        })?;
        let gi = Gi::new(
            &device,
            &gpu.queue,
            &settings,
            LightGeometry::Scene(scene.clone()),
            GiFrame { gbuffer: targets.gbuffer.views(), shadow_mask: Some(&targets.direct.view) },
        )?;
        let bind_groups = BindGroups {
            shadow: passes.shadow.bind(&device, gi.light_buffer(), crate::uniforms::MAX_LIGHT_VIEWS, &scene),
            gbuffer: passes.gbuffer.bind(&device, &uniforms.camera, &scene),
            lighting: bind_lighting(&device, &passes, &settings, &targets, &shadow, &gi, &uniforms),
            composite: passes.composite.bind(
                &device,
                &targets.direct.view,
                &targets.indirect.view,
                &uniforms.composite,
            ),
        };
        Ok(Self {
            device,
            queue: gpu.queue.clone(),
            settings,
            scene,
            passes,
            shadow,
            targets,
            uniforms,
            bind_groups,
            gi,
            last_passes: Vec::new(),
            timer: None,
        })
    }

    /// The GI interface this renderer hosts (the technique's resources, its RSM).
    pub fn gi(&self) -> &Gi {
        &self.gi
    }

    /// LPV's grids, while the technique is `lpv`.
    pub fn lpv_resources(&self) -> Option<&LpvResources> {
        self.gi.lpv_resources()
    }

    /// The passes the last frame ran, in order (`"rsm"`, `"inject"`, `"gbuffer"`, …): how a
    /// caller sees the static-light cache at work.
    pub fn last_frame_passes(&self) -> &[&'static str] {
        &self.last_passes
    }

    /// Turns per-pass timing on (in `mode`) or off (`None`); returns whether it is on.
    pub fn set_timing(&mut self, mode: Option<crate::timing::TimingMode>) -> bool {
        self.timer = mode.and_then(|m| crate::timing::PassTimer::new(&self.device, &self.queue, m));
        self.timer.is_some()
    }

    /// Milliseconds per pass of the last frame (waits for it), when timing is on.
    pub fn last_frame_pass_times(&self) -> Result<Option<Vec<(&'static str, f64)>>> {
        self.timer.as_ref().map(|t| t.read(&self.device)).transpose()
    }

    /// How many times BIRSM's opacity volume has been voxelised from the scene: once per grid
    /// (N, R_o) in a row, never for a light move or another setting.
    pub fn opacity_builds(&self) -> u32 {
        self.gi.opacity_builds()
    }

    /// BIRSM's slice images and light volume, while the technique is `birsm`.
    pub fn birsm_resources(&self) -> Option<&BirsmResources> {
        self.gi.birsm_resources()
    }

    /// The current settings.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The frame's targets (G-buffer, direct, indirect and linear images) of the last frame.
    pub fn targets(&self) -> &FrameTargets {
        &self.targets
    }

    /// The reflective shadow map of the last frame of an RSM-based technique.
    pub fn rsm_targets(&self) -> Option<&RsmTargets> {
        self.gi.rsm()
    }

    /// The factor the last frame's RSM stored flux with (stored = physical × factor).
    pub fn rsm_flux_scale(&self) -> f32 {
        self.gi.rsm_flux_scale()
    }

    /// The frame size.
    pub fn size(&self) -> (u32, u32) {
        self.targets.size
    }

    /// The scene's bounds, as used for the camera's depth range and the light's fit.
    pub fn scene_bounds(&self) -> crate::scene::Aabb {
        self.scene.bounds
    }

    /// Changes settings; reallocates only what depends on what changed.
    pub fn set_settings(&mut self, settings: RenderSettings) -> Result<()> {
        settings.validate(&self.device.limits())?;
        self.gi.set_settings(&settings)?;
        let old = std::mem::replace(&mut self.settings, settings);
        if self.settings.shadow.resolution != old.shadow.resolution {
            let (resolution, views) =
                (self.settings.shadow.resolution, self.shadow.depth.layers.len() as u32);
            self.shadow = crate::gpu::creating(&self.device, "the shadow maps", || {
                ShadowTargets::new(&self.device, resolution, views)
            })?;
        }
        self.rebind();
        Ok(())
    }

    /// Changes the frame size; a no-op when it is unchanged.
    pub fn resize(&mut self, size: (u32, u32)) -> Result<()> {
        if size == self.targets.size {
            return Ok(());
        }
        validate_size(size.0, size.1, &self.device.limits())?;
        self.targets = crate::gpu::creating(&self.device, "the frame's targets", || {
            FrameTargets::new(&self.device, size)
        })?;
        let t = &self.targets;
        self.gi.set_frame(GiFrame { gbuffer: t.gbuffer.views(), shadow_mask: Some(&t.direct.view) })?;
        self.rebind();
        Ok(())
    }

    /// Rebuilds the bind groups that hold size- or settings-dependent views.
    fn rebind(&mut self) {
        let (d, p, u, t) = (&self.device, &self.passes, &self.uniforms, &self.targets);
        let bg = &mut self.bind_groups;
        bg.lighting = bind_lighting(d, p, &self.settings, t, &self.shadow, &self.gi, u);
        bg.composite = p.composite.bind(d, &t.direct.view, &t.indirect.view, &u.composite);
    }

    fn write_uniforms(&mut self, camera: &Camera) {
        let s = &self.settings;
        let q = &self.queue;
        let write = |buffer: &wgpu::Buffer, bytes: &[u8]| q.write_buffer(buffer, 0, bytes);
        let uniform = CameraUniform::new(camera, self.targets.size, &self.scene.bounds);
        write(&self.uniforms.camera, bytemuck::bytes_of(&uniform));
        let ambient = if s.technique == Technique::Direct { s.direct.ambient } else { [0.0; 3] };
        let lighting = LightingParams { ambient: [ambient[0], ambient[1], ambient[2], 0.0] };
        write(&self.uniforms.lighting, bytemuck::bytes_of(&lighting));
        let (aces, indirect) =
            (s.tonemap == crate::settings::Tonemap::Aces, s.technique != Technique::Direct);
        let composite = CompositeParams::new(s.exposure, aces, indirect, self.passes.composite.format);
        write(&self.uniforms.composite, bytemuck::bytes_of(&composite));
    }

    /// Renders one frame seen by `camera` and lit by `lights` (1..=[`crate::scene::MAX_LIGHTS`])
    /// into `display`, a view of a texture of the frame's size in the format given to
    /// [`Renderer::new`]. Submits the work. A new number of light views reallocates the shadow
    /// maps and the RSM (an error when the GPU cannot hold them; nothing is rendered then).
    pub fn render(&mut self, display: &wgpu::TextureView, camera: &Camera, lights: &[Light]) -> Result<()> {
        self.write_uniforms(camera);
        let before = self.gi.rsm().map(|r| r.depth.texture.clone());
        self.gi.prepare(&GiCamera::new(camera, self.targets.size, &self.scene.bounds), lights)?;
        let views = crate::uniforms::view_count(lights) as u32;
        let mut rebind = before != self.gi.rsm().map(|r| r.depth.texture.clone());
        // The shadow maps are `direct`'s (RSM-based techniques shadow with the RSM's depth):
        // one layer per view while it is the technique, else left as they are.
        let uses_rsm = self.settings.technique.uses_rsm();
        if !uses_rsm && self.shadow.depth.layers.len() as u32 != views {
            let resolution = self.settings.shadow.resolution;
            self.shadow = crate::gpu::creating(&self.device, "the shadow maps", || {
                ShadowTargets::new(&self.device, resolution, views)
            })?;
            rebind = true;
        }
        if rebind {
            self.rebind();
        }
        let (p, t, bg) = (&self.passes, &self.targets, &self.bind_groups);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("birsm_frame_encoder") });
        let mut rec = Recorder::new(&self.device, &self.queue, &mut encoder, self.timer.as_mut());

        // 1. Light view: the shadow map, or the GI's reflective shadow map (whose depth then
        //    shadows the direct light) unless the static-light cache still holds it.
        if self.settings.technique.uses_rsm() {
            self.gi.encode_rsm(&mut rec);
        } else {
            let groups = &bg.shadow[..views as usize];
            rec.pass("shadow", |e| p.shadow.encode(e, &self.scene, &self.shadow, groups));
        }
        // 2. G-buffer: position, normal, albedo per camera pixel.
        rec.pass("gbuffer", |e| p.gbuffer.encode(e, &self.scene, &t.gbuffer, &bg.gbuffer));
        // 3. Direct light: Lambert × shadow (PCF) × spot profile, plus `direct`'s ambient term.
        rec.pass("lighting", |e| p.lighting.encode(e, &t.direct.view, &bg.lighting));
        // 4. Indirect light of the technique (birsm::gi): its light-dependent passes unless the
        //    light is unchanged, then its gather.
        self.gi.encode_indirect(&mut rec, &t.indirect.view);
        // 5. Composite: direct + indirect into the linear image, tone mapped into `display`.
        rec.pass("composite", |e| p.composite.encode(e, display, &t.linear.view, &bg.composite));

        self.last_passes = rec.finish();
        self.queue.submit([encoder.finish()]);
        Ok(())
    }
}

/// The lighting pass reads the depth map of the light view the technique renders.
fn bind_lighting(
    device: &wgpu::Device,
    passes: &Passes,
    settings: &RenderSettings,
    targets: &FrameTargets,
    shadow: &ShadowTargets,
    gi: &Gi,
    uniforms: &Uniforms,
) -> wgpu::BindGroup {
    // The GI draws the RSM for birsm's own scene (`LightGeometry::Scene`), so it is there.
    let (view, sampler) = match gi.rsm().filter(|_| settings.technique.uses_rsm()) {
        Some(rsm) => (&rsm.depth.view, &rsm.shadow_sampler),
        None => (&shadow.depth.view, &shadow.sampler),
    };
    passes.lighting.bind(device, targets.gbuffer.views(), view, sampler, gi.light_table(), &uniforms.lighting)
}
