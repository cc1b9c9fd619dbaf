//! The frame recipe. [`Renderer::render`] reads top to bottom as the technique's passes, and
//! draws into any `wgpu::TextureView` — an offscreen texture for the CLI and the tests, a
//! swap-chain image for the viewer.

use crate::error::Result;
use crate::gpu::GpuContext;
use crate::gpu_scene::GpuScene;
use crate::passes::composite::{CompositeParams, CompositePass, LINEAR_FORMAT};
use crate::passes::gbuffer::{GBufferPass, GBufferTargets};
use crate::passes::lighting::{LightingParams, LightingPass, DIRECT_FORMAT};
use crate::passes::rsm::{RsmPass, RsmTargets};
use crate::passes::rsm_gather::{LowresTargets, RsmGatherParams, RsmGatherPass, INDIRECT_FORMAT};
use crate::passes::shadow::{ShadowPass, ShadowTargets};
use crate::passes::{Target, READABLE_TARGET};
use crate::scene::{Camera, Light, Scene};
use crate::settings::{validate_size, IndirectOn, RenderSettings, Technique};
use crate::techniques::birsm::gpu::{BirsmPasses, BirsmResources};
use crate::techniques::birsm::opacity::{opacity_resolution, Opacity};
use crate::techniques::birsm::{BirsmSettings, SceneVolume};
use crate::techniques::lpv::gpu::{LpvPasses, LpvResources};
use crate::techniques::lpv::{LpvGrid, LpvSettings};
use crate::techniques::rsm::{sample_pattern, RsmSettings};
use crate::uniforms::{CameraUniform, LightUniform};
use wgpu::util::DeviceExt;

/// Every pass the frame recipe can run, in frame order, by the name
/// [`Renderer::last_frame_passes`] and the per-pass timings use.
pub const PASS_NAMES: [&str; 14] = [
    "shadow",
    "rsm",
    "gbuffer",
    "lighting",
    "rsm_gather",
    "inject",
    "mips",
    "propagate",
    "birsm_cube",
    "birsm_gather",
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

/// The uniform buffers, written once per frame.
#[derive(Debug)]
struct Uniforms {
    camera: wgpu::Buffer,
    light: wgpu::Buffer,
    lighting: wgpu::Buffer,
    rsm_gather: wgpu::Buffer,
    composite: wgpu::Buffer,
}

/// Bind groups, rebuilt when the views they hold change.
#[derive(Debug)]
struct BindGroups {
    shadow: wgpu::BindGroup,
    rsm: wgpu::BindGroup,
    gbuffer: wgpu::BindGroup,
    lighting: wgpu::BindGroup,
    rsm_gather_frame: wgpu::BindGroup,
    rsm_gather_rsm: wgpu::BindGroup,
    rsm_gather_lowres: Option<wgpu::BindGroup>,
    composite: wgpu::BindGroup,
}

/// The passes, built once.
#[derive(Debug)]
struct Passes {
    shadow: ShadowPass,
    rsm: RsmPass,
    gbuffer: GBufferPass,
    lighting: LightingPass,
    rsm_gather: RsmGatherPass,
    birsm: BirsmPasses,
    lpv: LpvPasses,
    composite: CompositePass,
}

/// What the light-dependent work (RSM, and BIRSM's injection, mips and propagation) depends on:
/// when it is unchanged, that work is skipped (SPEC §2.7). The camera is not part of it.
#[derive(Debug, Clone, PartialEq)]
struct LightCacheKey {
    technique: Technique,
    light: LightUniform,
    rsm: RsmSettings,
    birsm: BirsmSettings,
    lpv: LpvSettings,
    /// The camera, where the light-dependent work reads the G-buffer (LPV's occlusion).
    camera: Option<CameraUniform>,
}

/// Renders frames of one scene with one set of settings (both changeable).
#[derive(Debug)]
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    settings: RenderSettings,
    scene: GpuScene,
    passes: Passes,
    shadow: ShadowTargets,
    rsm: RsmTargets,
    rsm_pattern: wgpu::Buffer,
    lowres: Option<LowresTargets>,
    targets: FrameTargets,
    uniforms: Uniforms,
    bind_groups: BindGroups,
    /// The light uniform of the last frame.
    last_light: LightUniform,
    /// BIRSM's slices and volume, allocated while the technique is `birsm`.
    birsm: Option<BirsmResources>,
    /// The scene's opacity for BIRSM's occlusion, for the grid it was built on (N slices of
    /// R_o² cells, `opacity::opacity_resolution`): kept while the light moves and settings
    /// change, rebuilt only for another grid.
    opacity_cache: Option<((u32, u32), std::sync::Arc<Opacity>)>,
    /// How many times the opacity was built (see [`Renderer::opacity_builds`]).
    opacity_builds: u32,
    /// LPV's grids, allocated while the technique is `lpv`.
    lpv: Option<LpvResources>,
    /// What the light-dependent targets currently hold.
    light_cache: Option<LightCacheKey>,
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
        let scene = GpuScene::upload(gpu, scene)?;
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
            light: uniform("birsm_light_uniform", size_of::<LightUniform>()),
            lighting: uniform("birsm_lighting_params", size_of::<LightingParams>()),
            rsm_gather: uniform("birsm_rsm_gather_params", size_of::<RsmGatherParams>()),
            composite: uniform("birsm_composite_params", size_of::<CompositeParams>()),
        };
        let passes = Passes {
            shadow: ShadowPass::new(&device, scene.features),
            rsm: RsmPass::new(&device, scene.features),
            gbuffer: GBufferPass::new(&device, scene.features),
            lighting: LightingPass::new(&device),
            rsm_gather: RsmGatherPass::new(&device),
            birsm: BirsmPasses::new(&device),
            lpv: LpvPasses::new(&device),
            composite: CompositePass::new(&device, display_format),
        };
        let shadow = ShadowTargets::new(&device, settings.shadow.resolution);
        let rsm = RsmTargets::new(&device, settings.rsm.resolution);
        let rsm_pattern = pattern_buffer(&device, &settings);
        let lowres = lowres_targets(&device, size, &settings);
        let targets = FrameTargets::new(&device, size);
        let bind_groups = BindGroups {
            shadow: passes.shadow.bind(&device, &uniforms.light, &scene),
            rsm: passes.rsm.bind(&device, &uniforms.light, &scene),
            gbuffer: passes.gbuffer.bind(&device, &uniforms.camera, &scene),
            lighting: bind_lighting(&device, &passes, &settings, &targets, &shadow, &rsm, &uniforms),
            rsm_gather_frame: passes.rsm_gather.bind_frame(
                &device,
                &targets.gbuffer,
                &targets.direct.view,
                &uniforms.light,
                &uniforms.rsm_gather,
            ),
            rsm_gather_rsm: passes.rsm_gather.bind_rsm(&device, &rsm, &rsm_pattern),
            rsm_gather_lowres: lowres.as_ref().map(|l| passes.rsm_gather.bind_lowres(&device, l)),
            composite: passes.composite.bind(
                &device,
                &targets.direct.view,
                &targets.indirect.view,
                &uniforms.composite,
            ),
        };
        let mut renderer = Self {
            device,
            queue: gpu.queue.clone(),
            settings,
            scene,
            passes,
            shadow,
            rsm,
            rsm_pattern,
            lowres,
            targets,
            uniforms,
            bind_groups,
            last_light: bytemuck::Zeroable::zeroed(),
            birsm: None,
            opacity_cache: None,
            opacity_builds: 0,
            lpv: None,
            light_cache: None,
            last_passes: Vec::new(),
            timer: None,
        };
        renderer.ensure_birsm();
        renderer.ensure_lpv();
        Ok(renderer)
    }

    /// Allocates BIRSM's resources when the technique needs them and they do not match the
    /// settings; frees them otherwise.
    fn ensure_birsm(&mut self) {
        let s = &self.settings;
        if s.technique != Technique::Birsm {
            self.birsm = None;
            return;
        }
        let current = self.birsm.as_ref().is_some_and(|b| {
            b.settings.light_part() == s.birsm.light_part() && b.rsm_resolution == s.rsm.resolution
        });
        if !current {
            self.birsm = None;
            let volume = SceneVolume::new(&self.scene.bounds);
            let opacity = s.birsm.occlusion.then(|| {
                let key = (s.birsm.slices, opacity_resolution(&s.birsm));
                match &self.opacity_cache {
                    Some((k, o)) if *k == key => o.clone(),
                    _ => {
                        let o = std::sync::Arc::new(Opacity::build(&self.scene.triangles, &volume, &s.birsm));
                        self.opacity_cache = Some((key, o.clone()));
                        self.opacity_builds += 1;
                        o
                    }
                }
            });
            let s = &self.settings;
            self.birsm = Some(BirsmResources::new(
                &self.device,
                &self.queue,
                &self.passes.birsm,
                opacity.as_deref(),
                &s.birsm,
                volume,
                &self.rsm,
                &self.targets.gbuffer,
                &self.targets.direct.view,
            ));
            self.light_cache = None;
        }
    }

    /// Allocates LPV's resources when the technique needs them and they do not match the
    /// settings; frees them otherwise.
    fn ensure_lpv(&mut self) {
        let s = &self.settings;
        if s.technique != Technique::Lpv {
            self.lpv = None;
            return;
        }
        let current = self.lpv.as_ref().is_some_and(|l| {
            l.settings.light_part() == s.lpv.light_part() && l.rsm_resolution == s.rsm.resolution
        });
        if !current {
            self.lpv = None;
            self.lpv = Some(LpvResources::new(
                &self.device,
                &self.passes.lpv,
                &s.lpv,
                LpvGrid::new(&self.scene.bounds, s.lpv.resolution),
                &self.rsm,
                &self.targets.gbuffer,
                &self.targets.direct.view,
            ));
            self.light_cache = None;
        }
    }

    /// LPV's grids, while the technique is `lpv`.
    pub fn lpv_resources(&self) -> Option<&LpvResources> {
        self.lpv.as_ref()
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
        self.opacity_builds
    }

    /// BIRSM's slice images and light volume, while the technique is `birsm`.
    pub fn birsm_resources(&self) -> Option<&BirsmResources> {
        self.birsm.as_ref()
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
    pub fn rsm_targets(&self) -> &RsmTargets {
        &self.rsm
    }

    /// The factor the last frame's RSM stored flux with (stored = physical × factor).
    pub fn rsm_flux_scale(&self) -> f32 {
        self.last_light.flux_scale()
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
        let old = std::mem::replace(&mut self.settings, settings);
        let s = &self.settings;
        if s.shadow.resolution != old.shadow.resolution {
            self.shadow = ShadowTargets::new(&self.device, s.shadow.resolution);
        }
        if s.rsm.resolution != old.rsm.resolution {
            self.rsm = RsmTargets::new(&self.device, s.rsm.resolution);
            // BIRSM's and LPV's injections read the old RSM.
            self.birsm = None;
            self.lpv = None;
        }
        // The static-light cache stays valid when only gather-side settings changed (the volume
        // filter, exposure, …): its key holds everything the light-dependent passes read.
        if (s.rsm.samples, s.rsm.radius, s.rsm.resolution)
            != (old.rsm.samples, old.rsm.radius, old.rsm.resolution)
        {
            self.rsm_pattern = pattern_buffer(&self.device, s);
        }
        if s.rsm.interpolate != old.rsm.interpolate {
            self.lowres = lowres_targets(&self.device, self.targets.size, s);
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
        self.targets = FrameTargets::new(&self.device, size);
        self.lowres = lowres_targets(&self.device, size, &self.settings);
        self.rebind();
        if let Some(b) = &mut self.birsm {
            b.rebind_frame(
                &self.device,
                &self.passes.birsm,
                &self.targets.gbuffer,
                &self.targets.direct.view,
            );
        }
        if let Some(l) = &mut self.lpv {
            l.rebind_frame(
                &self.device,
                &self.passes.lpv,
                &self.rsm,
                &self.targets.gbuffer,
                &self.targets.direct.view,
            );
        }
        self.light_cache = None;
        Ok(())
    }

    /// Rebuilds the bind groups that hold size- or settings-dependent views.
    fn rebind(&mut self) {
        let (d, p, u, t) = (&self.device, &self.passes, &self.uniforms, &self.targets);
        let bg = &mut self.bind_groups;
        bg.lighting = bind_lighting(d, p, &self.settings, t, &self.shadow, &self.rsm, u);
        bg.rsm_gather_frame = p.rsm_gather.bind_frame(d, &t.gbuffer, &t.direct.view, &u.light, &u.rsm_gather);
        bg.rsm_gather_rsm = p.rsm_gather.bind_rsm(d, &self.rsm, &self.rsm_pattern);
        bg.rsm_gather_lowres = self.lowres.as_ref().map(|l| p.rsm_gather.bind_lowres(d, l));
        bg.composite = p.composite.bind(d, &t.direct.view, &t.indirect.view, &u.composite);
        self.ensure_birsm();
        self.ensure_lpv();
    }

    fn write_uniforms(&mut self, camera: &Camera, light: &Light) {
        let s = &self.settings;
        let bounds = self.scene.bounds;
        let size = self.targets.size;
        let q = &self.queue;
        let write = |buffer: &wgpu::Buffer, bytes: &[u8]| q.write_buffer(buffer, 0, bytes);
        write(&self.uniforms.camera, bytemuck::bytes_of(&CameraUniform::new(camera, size, &bounds)));
        let light_uniform = LightUniform::new(light, &bounds, s.shadow_map_resolution(), &s.shadow);
        write(&self.uniforms.light, bytemuck::bytes_of(&light_uniform));
        self.last_light = light_uniform;
        let ambient = if s.technique == Technique::Direct { s.direct.ambient } else { [0.0; 3] };
        let lighting = LightingParams { ambient: [ambient[0], ambient[1], ambient[2], 0.0] };
        write(&self.uniforms.lighting, bytemuck::bytes_of(&lighting));
        let aspect = size.0 as f32 / size.1 as f32;
        let gather = RsmGatherParams {
            config: [
                s.rsm.samples,
                s.rsm.brute_force as u32,
                s.rsm.resolution,
                (s.indirect_on == IndirectOn::Shadowed) as u32,
            ],
            lowres: [
                s.rsm.interpolate.max(1) as f32,
                2.0 * (camera.fov_y(aspect) * 0.5).tan() / size.1 as f32,
                size.0 as f32,
                size.1 as f32,
            ],
            camera: camera.position.extend(1.0).to_array(),
        };
        write(&self.uniforms.rsm_gather, bytemuck::bytes_of(&gather));
        let composite = CompositeParams::new(s, self.passes.composite.format);
        write(&self.uniforms.composite, bytemuck::bytes_of(&composite));
    }

    /// Renders one frame seen by `camera` and lit by `light` into `display`, a view of a
    /// texture of the frame's size in the format given to [`Renderer::new`]. Submits the work.
    pub fn render(&mut self, display: &wgpu::TextureView, camera: &Camera, light: &Light) {
        self.write_uniforms(camera, light);
        let technique = self.settings.technique;
        let lpv_occlusion = technique == Technique::Lpv && self.settings.lpv.occlusion;
        let key = LightCacheKey {
            technique,
            light: self.last_light,
            rsm: self.settings.rsm.clone(),
            birsm: self.settings.birsm.light_part(),
            lpv: self.settings.lpv.light_part(),
            camera: lpv_occlusion.then(|| CameraUniform::new(camera, self.targets.size, &self.scene.bounds)),
        };
        let light_cached = technique.uses_rsm() && self.light_cache.as_ref() == Some(&key);
        if let Some(b) = &self.birsm {
            b.write_gather_params(
                &self.queue,
                self.last_light.flux_scale(),
                self.settings.indirect_on == IndirectOn::Shadowed,
            );
        }
        if let Some(l) = &self.lpv {
            l.write_params(
                &self.queue,
                camera,
                self.targets.size,
                self.last_light.flux_scale(),
                self.settings.indirect_on == IndirectOn::Shadowed,
            );
        }
        let (p, t, bg) = (&self.passes, &self.targets, &self.bind_groups);
        let mut ran: Vec<&'static str> = Vec::new();
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("birsm_frame_encoder") });
        let mut timer = self.timer.as_mut();
        if let Some(timer) = timer.as_mut() {
            timer.begin(&mut encoder);
        }
        let (device, queue) = (&self.device, &self.queue);
        // Records that `pass` ran, and its end time when timing.
        let mut done = |encoder: &mut wgpu::CommandEncoder, pass: &'static str| {
            ran.push(pass);
            if let Some(timer) = timer.as_mut() {
                timer.mark(device, queue, encoder, pass);
            }
        };

        // 1. Light view: the shadow map, or the reflective shadow map (whose depth then
        //    shadows the direct light) unless the static-light cache still holds it.
        if !technique.uses_rsm() {
            encoder.push_debug_group("birsm_shadow");
            p.shadow.encode(&mut encoder, &self.scene, &self.shadow, &bg.shadow);
            encoder.pop_debug_group();
            done(&mut encoder, "shadow");
        } else if !light_cached {
            encoder.push_debug_group("birsm_rsm");
            p.rsm.encode(&mut encoder, &self.scene, &self.rsm, &bg.rsm);
            encoder.pop_debug_group();
            done(&mut encoder, "rsm");
        }

        // 2. G-buffer: position, normal, albedo per camera pixel.
        encoder.push_debug_group("birsm_gbuffer");
        p.gbuffer.encode(&mut encoder, &self.scene, &t.gbuffer, &bg.gbuffer);
        encoder.pop_debug_group();
        done(&mut encoder, "gbuffer");

        // 3. Direct light: Lambert × shadow (PCF) × spot profile, plus `direct`'s ambient term.
        encoder.push_debug_group("birsm_lighting");
        p.lighting.encode(&mut encoder, &t.direct.view, &bg.lighting);
        encoder.pop_debug_group();
        done(&mut encoder, "lighting");

        // 4. Indirect light of the technique.
        match technique {
            Technique::Direct => {}
            Technique::Rsm => {
                encoder.push_debug_group("birsm_rsm_gather");
                let lowres = self.lowres.as_ref().zip(bg.rsm_gather_lowres.as_ref());
                p.rsm_gather.encode(
                    &mut encoder,
                    &t.indirect.view,
                    &bg.rsm_gather_frame,
                    &bg.rsm_gather_rsm,
                    lowres,
                );
                encoder.pop_debug_group();
                done(&mut encoder, "rsm_gather");
            }
            Technique::Birsm => {
                let b = self.birsm.as_ref().expect("BIRSM resources exist while the technique is birsm");
                // 4a–d. Injection → mips → propagation (→ ambient cube, with directional
                //       transfer), unless the light is unchanged.
                if !light_cached {
                    b.encode_inject(&mut encoder, &p.birsm);
                    done(&mut encoder, "inject");
                    b.encode_mips(&mut encoder, &p.birsm);
                    done(&mut encoder, "mips");
                    b.encode_propagate(&mut encoder, &p.birsm);
                    done(&mut encoder, "propagate");
                    if b.cube.is_some() {
                        b.encode_cube(&mut encoder, &p.birsm);
                        done(&mut encoder, "birsm_cube");
                    }
                }
                // 4e. Gather from the light volume (or the ambient cube).
                encoder.push_debug_group("birsm_gather");
                b.encode_gather(&mut encoder, &p.birsm, &t.indirect.view, self.settings.birsm.filter);
                encoder.pop_debug_group();
                done(&mut encoder, "birsm_gather");
            }
            Technique::Lpv => {
                let l = self.lpv.as_ref().expect("LPV resources exist while the technique is lpv");
                // 4a–b. Injection (and the geometry volume) → propagation, unless the light (and,
                //       with occlusion, the camera) is unchanged.
                if !light_cached {
                    l.encode_inject(&mut encoder, &p.lpv);
                    done(&mut encoder, "lpv_inject");
                    l.encode_propagate(&mut encoder, &p.lpv);
                    done(&mut encoder, "lpv_propagate");
                }
                // 4c. Gather from the accumulated grid.
                encoder.push_debug_group("lpv_gather");
                l.encode_gather(&mut encoder, &p.lpv, &t.indirect.view, self.settings.lpv.filter);
                encoder.pop_debug_group();
                done(&mut encoder, "lpv_gather");
            }
        }

        // 5. Composite: direct + indirect into the linear image, tone mapped into `display`.
        encoder.push_debug_group("birsm_composite");
        p.composite.encode(&mut encoder, display, &t.linear.view, &bg.composite);
        encoder.pop_debug_group();
        done(&mut encoder, "composite");
        if let Some(timer) = &self.timer {
            timer.resolve(&mut encoder);
        }

        self.queue.submit([encoder.finish()]);
        self.light_cache = technique.uses_rsm().then_some(key);
        self.last_passes = ran;
    }
}

/// The lighting pass reads the depth map of the light view the technique renders.
fn bind_lighting(
    device: &wgpu::Device,
    passes: &Passes,
    settings: &RenderSettings,
    targets: &FrameTargets,
    shadow: &ShadowTargets,
    rsm: &RsmTargets,
    uniforms: &Uniforms,
) -> wgpu::BindGroup {
    let (view, sampler) = if settings.technique.uses_rsm() {
        (&rsm.depth.view, &rsm.shadow_sampler)
    } else {
        (&shadow.depth.view, &shadow.sampler)
    };
    passes.lighting.bind(device, &targets.gbuffer, view, sampler, &uniforms.light, &uniforms.lighting)
}

fn pattern_buffer(device: &wgpu::Device, settings: &RenderSettings) -> wgpu::Buffer {
    let r = &settings.rsm;
    let pattern = sample_pattern(r.samples, r.radius, r.resolution);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("birsm_rsm_gather_pattern"),
        contents: bytemuck::cast_slice(&pattern),
        usage: wgpu::BufferUsages::STORAGE,
    })
}

fn lowres_targets(
    device: &wgpu::Device,
    size: (u32, u32),
    settings: &RenderSettings,
) -> Option<LowresTargets> {
    (settings.rsm.interpolate >= 2).then(|| LowresTargets::new(device, size, settings.rsm.interpolate))
}
