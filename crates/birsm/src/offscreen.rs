//! Headless rendering: a [`Renderer`] drawing into its own texture, with readback. What the CLI
//! and the tests use; the viewer draws into a window instead.

use crate::error::{Error, Result};
use crate::gpu::GpuContext;
use crate::image_io::{read_hdr, read_hdr16, read_ldr, read_rgba16f_level, HdrImage, LdrImage};
use crate::passes::{Target, READABLE_TARGET};
use crate::renderer::Renderer;
use crate::scene::Scene;
use crate::settings::RenderSettings;
use crate::techniques::birsm::reference::Vpl;

/// Format of the offscreen display image (what PNGs are written from).
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// LPV's grids read back by [`Offscreen::read_lpv`].
#[derive(Debug, Clone)]
pub struct LpvReadback {
    /// The two light grids.
    pub light: [Vec<crate::techniques::lpv::reference::Cell>; 2],
    /// The two accumulated grids.
    pub accum: [Vec<crate::techniques::lpv::reference::Cell>; 2],
    /// The geometry volume.
    pub geometry: Vec<glam::Vec4>,
}

/// A renderer with an offscreen display target, for one scene.
#[derive(Debug)]
pub struct Offscreen {
    gpu: GpuContext,
    /// The scene, whose camera and lights [`Offscreen::render`] uses.
    pub scene: Scene,
    /// The renderer.
    pub renderer: Renderer,
    display: Target,
}

impl Offscreen {
    /// A `size` offscreen renderer for `scene`.
    pub fn new(gpu: &GpuContext, scene: Scene, settings: RenderSettings, size: (u32, u32)) -> Result<Self> {
        let renderer = Renderer::new(gpu, &scene, settings, size, DISPLAY_FORMAT)?;
        let display =
            Target::new(&gpu.device, "birsm_offscreen_display", size, DISPLAY_FORMAT, READABLE_TARGET);
        Ok(Self { gpu: gpu.clone(), scene, renderer, display })
    }

    /// Renders a frame with the scene's camera and lights and waits for it.
    pub fn render(&mut self) -> Result<()> {
        let camera = self.scene.camera;
        self.renderer.render(&self.display.view, &camera, &self.scene.lights)?;
        self.gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| crate::Error::Readback(e.to_string()))?;
        Ok(())
    }

    /// Renders a frame seen by `camera`, lit by `lights` (not the scene's), and submits it
    /// without waiting: the viewer's per-frame call.
    pub fn submit(&mut self, camera: &crate::scene::Camera, lights: &[crate::scene::Light]) -> Result<()> {
        self.renderer.render(&self.display.view, camera, lights)
    }

    /// Changes the frame size (display image and every frame target); a no-op when unchanged.
    pub fn resize(&mut self, size: (u32, u32)) -> Result<()> {
        if size == self.renderer.size() {
            return Ok(());
        }
        self.renderer.resize(size)?;
        self.display =
            Target::new(&self.gpu.device, "birsm_offscreen_display", size, DISPLAY_FORMAT, READABLE_TARGET);
        Ok(())
    }

    /// The display image: [`DISPLAY_FORMAT`], the frame's size, usable as a texture binding.
    pub fn display(&self) -> &Target {
        &self.display
    }

    /// The tone-mapped sRGB image of the last frame.
    pub fn read_display(&self) -> Result<LdrImage> {
        read_ldr(&self.gpu.device, &self.gpu.queue, &self.display.texture)
    }

    /// The linear radiance of the last frame.
    pub fn read_linear(&self) -> Result<HdrImage> {
        read_hdr(&self.gpu.device, &self.gpu.queue, &self.renderer.targets().linear.texture)
    }

    /// The G-buffer's world positions of the last frame (`w` = 1 on geometry).
    pub fn read_positions(&self) -> Result<HdrImage> {
        read_hdr(&self.gpu.device, &self.gpu.queue, &self.renderer.targets().gbuffer.position.texture)
    }

    /// The G-buffer's world normals of the last frame.
    pub fn read_normals(&self) -> Result<HdrImage> {
        read_hdr16(&self.gpu.device, &self.gpu.queue, &self.renderer.targets().gbuffer.normal.texture)
    }

    /// The G-buffer's albedos of the last frame.
    pub fn read_albedo(&self) -> Result<HdrImage> {
        read_hdr16(&self.gpu.device, &self.gpu.queue, &self.renderer.targets().gbuffer.albedo.texture)
    }

    /// The indirect radiance of the last frame (zero for `direct`).
    pub fn read_indirect(&self) -> Result<HdrImage> {
        read_hdr(&self.gpu.device, &self.gpu.queue, &self.renderer.targets().indirect.texture)
    }

    fn rsm(&self) -> Result<&crate::passes::rsm::RsmTargets> {
        self.renderer.rsm_targets().ok_or_else(|| Error::Readback("the renderer draws no RSM".into()))
    }

    /// The RSM's reflected flux (rgb, physical units) and texel areas (a) of the last frame.
    pub fn read_rsm_flux(&self) -> Result<HdrImage> {
        let mut img = read_hdr16(&self.gpu.device, &self.gpu.queue, &self.rsm()?.flux.texture)?;
        let unscale = 1.0 / self.renderer.rsm_flux_scale();
        for p in &mut img.pixels {
            for c in &mut p[..3] {
                *c *= unscale;
            }
        }
        Ok(img)
    }

    /// The flux (rgb, physical units) that BIRSM's surface samples reflected in the last bounce
    /// of the last frame (`None` with one bounce or another technique): with B bounces, the
    /// light of bounce B − 1 that bounce B propagated (techniques/birsm/bounce).
    pub fn read_birsm_bounce_flux(&self) -> Result<Option<Vec<glam::Vec3>>> {
        let Some(b) = self.renderer.birsm_resources().and_then(|b| b.bounces.as_ref()) else {
            return Ok(None);
        };
        let img = read_hdr(&self.gpu.device, &self.gpu.queue, &b.surfels.flux.texture)?;
        let unscale = 1.0 / self.renderer.rsm_flux_scale();
        Ok(Some(img.pixels.iter().map(|p| glam::Vec3::new(p[0], p[1], p[2]) * unscale).collect()))
    }

    /// The last frame's RSM texels as BIRSM injection reads them (flux in stored units).
    pub fn read_rsm_vpls(&self) -> Result<Vec<Vpl>> {
        let rsm = self.rsm()?;
        let (d, q) = (&self.gpu.device, &self.gpu.queue);
        let position = read_hdr(d, q, &rsm.position.texture)?;
        let normal = read_hdr16(d, q, &rsm.normal.texture)?;
        let flux = read_hdr16(d, q, &rsm.flux.texture)?;
        let v = |p: &[f32; 4]| glam::Vec3::new(p[0], p[1], p[2]);
        Ok((0..position.pixels.len())
            .map(|i| Vpl {
                position: v(&position.pixels[i]),
                normal: v(&normal.pixels[i]),
                flux: v(&flux.pixels[i]),
            })
            .collect())
    }

    /// BIRSM's slice images at slice level `level`, per family (`None` unless the technique is
    /// birsm); an error below the images' first level
    /// ([`crate::techniques::birsm::injection_level`], [`Self::birsm_first_slice_level`]).
    pub fn read_birsm_slices(&self, level: u32) -> Result<Option<[Vec<[f32; 4]>; 6]>> {
        let Some(b) = self.renderer.birsm_resources() else { return Ok(None) };
        let mip = self.slice_mip(level)?;
        self.read_families(&b.stages.slices.flux.textures, mip, b.stages.slices.slices).map(Some)
    }

    /// The first slice level BIRSM's slice images hold (`None` unless the technique is birsm):
    /// levels below it are never read, so never made.
    pub fn birsm_first_slice_level(&self) -> Option<u32> {
        self.renderer.birsm_resources().map(|b| b.stages.slices.first_level)
    }

    /// The texture mip of slice level `level`.
    fn slice_mip(&self, level: u32) -> Result<u32> {
        let first = self.birsm_first_slice_level().unwrap_or(0);
        level.checked_sub(first).ok_or_else(|| {
            Error::Readback(format!(
                "slice level {level} is not made: the slice images start at level {first}"
            ))
        })
    }

    /// BIRSM's moment slice images at slice level `level`, per family (`None` unless the
    /// technique is birsm with [`crate::techniques::birsm::BirsmSettings::directional`]), as
    /// [`Self::read_birsm_slices`].
    pub fn read_birsm_slice_moments(&self, level: u32) -> Result<Option<[Vec<[f32; 4]>; 6]>> {
        let Some(b) = self.renderer.birsm_resources().filter(|b| b.settings.directional) else {
            return Ok(None);
        };
        let mip = self.slice_mip(level)?;
        self.read_families(&b.stages.slices.moments.textures, mip, b.stages.slices.slices).map(Some)
    }

    /// BIRSM's moment volumes per family, like [`Self::read_birsm_volume`] (`None` without
    /// moments).
    pub fn read_birsm_volume_moments(&self) -> Result<Option<[Vec<[f32; 4]>; 6]>> {
        let Some(b) = self.renderer.birsm_resources().filter(|b| b.settings.directional) else {
            return Ok(None);
        };
        self.read_families(&b.stages.light.moment_textures, 0, b.stages.light.slices).map(Some)
    }

    /// BIRSM's light volume per family, texels `(slice · V + y) · V + x`.
    pub fn read_birsm_volume(&self) -> Result<Option<[Vec<[f32; 4]>; 6]>> {
        let Some(b) = self.renderer.birsm_resources() else { return Ok(None) };
        self.read_families(&b.stages.light.textures, 0, b.stages.light.slices).map(Some)
    }

    /// The six families' `rgba16float` textures at mip `level`, `layers` layers (or depth
    /// slices) each.
    fn read_families(
        &self,
        textures: &[wgpu::Texture],
        level: u32,
        layers: u32,
    ) -> Result<[Vec<[f32; 4]>; 6]> {
        let mut out: [Vec<[f32; 4]>; 6] = Default::default();
        for (f, texture) in textures.iter().enumerate() {
            out[f] = read_rgba16f_level(&self.gpu.device, &self.gpu.queue, texture, level, layers)?;
        }
        Ok(out)
    }

    /// LPV's grids after the last frame (`None` unless the technique is lpv): the two light
    /// grids and the two accumulated grids (ping-ponged; the last iteration wrote index
    /// `iterations % 2`), as cells `(z·n + y)·n + x`, and the geometry volume, `(n + 1)³`.
    pub fn read_lpv(&self) -> Result<Option<LpvReadback>> {
        use crate::techniques::lpv::reference::Cell;
        let Some(l) = self.renderer.lpv_resources() else { return Ok(None) };
        let n = l.grid.n as usize;
        let (d, q) = (&self.gpu.device, &self.gpu.queue);
        let grid = |t: &wgpu::Texture| -> Result<Vec<Cell>> {
            let texels = read_rgba16f_level(d, q, t, 0, n as u32)?;
            Ok((0..n * n * n)
                .map(|i| {
                    let (x, yz) = (i % n, i / n);
                    std::array::from_fn(|ch| glam::Vec4::from_array(texels[yz * 3 * n + ch * n + x]))
                })
                .collect())
        };
        Ok(Some(LpvReadback {
            light: [grid(&l.light[0].texture)?, grid(&l.light[1].texture)?],
            accum: [grid(&l.accum[0].texture)?, grid(&l.accum[1].texture)?],
            geometry: read_rgba16f_level(d, q, &l.geometry.texture, 0, n as u32 + 1)?
                .into_iter()
                .map(glam::Vec4::from_array)
                .collect(),
        }))
    }

    /// The direct-light image of the last frame (shadow mask in alpha).
    pub fn read_direct(&self) -> Result<HdrImage> {
        read_hdr(&self.gpu.device, &self.gpu.queue, &self.renderer.targets().direct.texture)
    }
}
