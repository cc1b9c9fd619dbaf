//! The window: a winit event loop that renders the library's frame recipe into an offscreen
//! image ([`birsm::Offscreen`], the same code path as the CLI), shows it in egui's central panel
//! beside the side panel, and presents through a wgpu surface.

use crate::camera::{CameraController, CameraMode};
use crate::light::{LightControl, Lights};
use crate::panel::{Action, FrameTimes, PanelState, View, HISTORY};
use crate::script::{set_setting, Command, Script};
use anyhow::{bail, Context, Result};
use birsm::scene::file::{CameraDesc, LightDesc};
use birsm::view::ViewFile;
use birsm::{GpuContext, LdrImage, Offscreen, RenderSettings, Scene};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

/// What the command line asked for.
#[derive(Debug)]
pub struct Options {
    /// Scene name or path.
    pub scene: String,
    /// Settings to start with.
    pub settings: RenderSettings,
    /// A view file's camera and light, applied to the first scene.
    pub view: Option<ViewFile>,
    /// Window inner size, physical pixels.
    pub size: (u32, u32),
    /// Vsync at start.
    pub vsync: bool,
    /// Script to run.
    pub script: Option<Script>,
    /// Quit after this many frames.
    pub frames: Option<u64>,
    /// Save the last frame here on exit.
    pub screenshot: Option<PathBuf>,
}

/// Runs the viewer until the window closes, the script quits or `--frames` have passed.
pub fn run(options: Options) -> Result<()> {
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow::anyhow!(
            "cannot open a window ({e}): no display? Set DISPLAY or WAYLAND_DISPLAY, or run under xvfb-run"
        )
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App { options, viewer: None, error: None };
    event_loop.run_app(&mut app).context("event loop")?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct App {
    options: Options,
    viewer: Option<Viewer>,
    error: Option<anyhow::Error>,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.viewer.is_some() {
            return;
        }
        match Viewer::new(event_loop, &mut self.options) {
            Ok(v) => self.viewer = Some(v),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(viewer) = self.viewer.as_mut() else { return };
        let result = viewer.window_event(&event);
        let quit = match result {
            Ok(quit) => quit,
            Err(e) => {
                self.error = Some(e);
                true
            }
        };
        if quit {
            if self.error.is_none() {
                if let Some(path) = &self.options.screenshot {
                    if let Err(e) = viewer.save_screenshot(path) {
                        self.error = Some(e);
                    }
                }
            }
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(v) = &self.viewer {
            v.window.request_redraw();
        }
    }
}

/// A screenshot request, served after the frame it was asked in.
#[derive(Debug)]
enum Shot {
    View(PathBuf),
    Window(PathBuf),
}

struct Viewer {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: GpuContext,
    frame: Offscreen,
    camera: CameraController,
    lights: Lights,
    panel: PanelState,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    scene_texture: egui::TextureId,
    debug_image: Option<(LdrImage, egui::TextureHandle)>,
    script: Option<Script>,
    /// A scripted resize waiting for the window: (width, height, frames waited).
    pending_resize: Option<(u32, u32, u32)>,
    shots: Vec<Shot>,
    frames: u64,
    max_frames: Option<u64>,
    last_frame: Instant,
    /// Frame time sum (ms) and count since the last scripted `stats`.
    stats: (f64, u32),
    /// Whether the renderer's per-pass timer is on (it follows the panel's checkbox).
    timing_on: bool,
    quit: bool,
}

fn install_fonts(ctx: &egui::Context) {
    use egui::{FontData, FontDefinitions, FontFamily};
    let mut fonts = FontDefinitions::empty();
    for (name, bytes) in [
        ("Ubuntu-Light", epaint_default_fonts::UBUNTU_LIGHT),
        ("Hack", epaint_default_fonts::HACK_REGULAR),
        ("egui-icons", epaint_default_fonts::EGUI_ICONS),
    ] {
        fonts.font_data.insert(name.to_owned(), Arc::new(FontData::from_static(bytes)));
    }
    let family =
        |first: &[&str]| first.iter().chain(&["egui-icons"]).map(|s| s.to_string()).collect::<Vec<_>>();
    fonts.families.insert(FontFamily::Proportional, family(&["Ubuntu-Light"]));
    fonts.families.insert(FontFamily::Monospace, family(&["Hack", "Ubuntu-Light"]));
    ctx.set_fonts(fonts);
}

fn load_scene(name: &str, view: Option<&ViewFile>) -> Result<Scene> {
    let mut scene = Scene::load(name)?;
    if let Some(v) = view {
        v.apply_to(&mut scene)?;
    }
    Ok(scene)
}

/// Width of the side panel in points.
const PANEL_WIDTH: f32 = 330.0;

impl Viewer {
    fn new(event_loop: &ActiveEventLoop, options: &mut Options) -> Result<Self> {
        let scene = load_scene(&options.scene, options.view.as_ref())?;
        let attributes = Window::default_attributes()
            .with_title(format!("birsm-viewer — {}", scene.name))
            .with_inner_size(winit::dpi::PhysicalSize::new(options.size.0, options.size.1));
        let window = Arc::new(event_loop.create_window(attributes).context("creating the window")?);
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let surface = instance.create_surface(window.clone()).context("creating the window's surface")?;
        let gpu = pollster::block_on(GpuContext::for_surface(instance, backends, &surface))?;
        log::info!("adapter: {} ({:?})", gpu.info.name, gpu.info.backend);
        let caps = surface.get_capabilities(&gpu.adapter);
        let format =
            egui_wgpu::preferred_framebuffer_format(&caps.formats).context("choosing the surface format")?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: present_mode(options.vsync),
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes.first().copied().unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
        };
        if size.width > 0 && size.height > 0 {
            surface.configure(&gpu.device, &config);
        }
        let initial = viewport_size(size.width, size.height, window.scale_factor() as f32);
        let mut frame = Offscreen::new(&gpu, scene.clone(), options.settings.clone(), initial)?;
        let timing_mode = birsm::timing::TimingMode::best_for(&gpu.device, &gpu.info);
        frame.renderer.set_timing(Some(timing_mode));

        let egui_ctx = egui::Context::default();
        install_fonts(&egui_ctx);
        let max_side = gpu.device.limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        let mut egui_renderer =
            egui_wgpu::Renderer::new(&gpu.device, format, egui_wgpu::RendererOptions::default());
        let scene_texture = egui_renderer.register_native_texture(
            &gpu.device,
            &frame.display().view,
            wgpu::FilterMode::Linear,
        );
        let bounds = scene.bounds();
        let panel = PanelState {
            settings: options.settings.clone(),
            view: View::Final,
            scene: scene.name.clone(),
            scene_path: String::new(),
            view_path: "view.toml".into(),
            message: Some((format!("{} ({:?})", gpu.info.name, gpu.info.backend), false)),
            timing: true,
            history: Default::default(),
            vsync: options.vsync,
            timing_mode: match timing_mode {
                birsm::timing::TimingMode::Gpu => "GPU timestamps".into(),
                birsm::timing::TimingMode::CpuPerPass => "CPU clock, one submission per pass".into(),
            },
        };
        Ok(Viewer {
            camera: CameraController::new(scene.camera, bounds.size().length()),
            lights: Lights::new(&scene.lights),
            window,
            surface,
            config,
            gpu,
            frame,
            panel,
            egui_ctx,
            egui_state,
            egui_renderer,
            scene_texture,
            debug_image: None,
            script: options.script.take(),
            pending_resize: None,
            shots: Vec::new(),
            frames: 0,
            max_frames: options.frames,
            last_frame: Instant::now(),
            stats: (0.0, 0),
            timing_on: true,
            quit: false,
        })
    }

    /// Handles one window event; `Ok(true)` means quit.
    fn window_event(&mut self, event: &WindowEvent) -> Result<bool> {
        let response = self.egui_state.on_window_event(&self.window, event);
        match event {
            WindowEvent::CloseRequested => return Ok(true),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                self.config.width = size.width;
                self.config.height = size.height;
                self.surface.configure(&self.gpu.device, &self.config);
            }
            WindowEvent::KeyboardInput { event, .. } if !response.consumed => {
                use winit::keyboard::{KeyCode, PhysicalKey};
                if event.state.is_pressed() && event.physical_key == PhysicalKey::Code(KeyCode::F12) {
                    self.shots.push(Shot::View(screenshot_name()));
                }
            }
            WindowEvent::RedrawRequested => {
                self.redraw()?;
                return Ok(self.quit);
            }
            _ => {}
        }
        Ok(false)
    }

    fn redraw(&mut self) -> Result<()> {
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f64();
        self.last_frame = now;
        self.run_script()?;
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            // Minimised: nothing to draw into.
            return Ok(());
        }

        // 1. The panel and the viewport's input.
        let raw = self.egui_state.take_egui_input(&self.window);
        let mut actions = Vec::new();
        let mut wanted = None;
        let shown = match &self.debug_image {
            Some((img, handle)) if self.panel.view != View::Final => {
                (handle.id(), egui::vec2(img.width as f32, img.height as f32))
            }
            _ => {
                let (w, h) = self.frame.renderer.size();
                (self.scene_texture, egui::vec2(w as f32, h as f32))
            }
        };
        let bounds = self.frame.scene.bounds();
        let (panel, camera, lights) = (&mut self.panel, &mut self.camera, &mut self.lights);
        let ctx = self.egui_ctx.clone();
        let output = ctx.run_ui(raw, |ui| {
            egui::Panel::left("birsm_panel").exact_size(PANEL_WIDTH).show(ui, |ui| {
                panel.show(ui, camera, lights, bounds, &mut actions);
            });
            egui::CentralPanel::no_frame().show(ui, |ui| {
                let rect = ui.available_rect_before_wrap();
                let ppp = ui.ctx().pixels_per_point();
                wanted = Some((
                    (rect.width() * ppp).round().max(1.0) as u32,
                    (rect.height() * ppp).round().max(1.0) as u32,
                ));
                // Debug images keep their aspect; the live frame fills the viewport.
                let draw = if panel.view == View::Final {
                    rect
                } else {
                    let s = (rect.width() / shown.1.x).min(rect.height() / shown.1.y);
                    egui::Rect::from_center_size(rect.center(), shown.1 * s)
                };
                let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
                ui.painter().image(
                    shown.0,
                    draw,
                    egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                    egui::Color32::WHITE,
                );
                camera_input(ui, &response, camera, rect.height() * ppp, dt as f32);
            });
        });
        self.egui_state.handle_platform_output(&self.window, output.platform_output.clone());
        for action in actions {
            self.act(action);
        }

        // 2. Settings, size, light.
        if &self.panel.settings != self.frame.renderer.settings() {
            if let Err(e) = self.frame.renderer.set_settings(self.panel.settings.clone()) {
                self.panel.message = Some((e.to_string(), true));
                self.panel.settings = self.frame.renderer.settings().clone();
            }
        }
        if let Some(size) = wanted {
            if size != self.frame.renderer.size() {
                self.frame.resize(size)?;
                self.egui_renderer.update_egui_texture_from_wgpu_texture(
                    &self.gpu.device,
                    &self.frame.display().view,
                    wgpu::FilterMode::Linear,
                    self.scene_texture,
                );
            }
        }
        self.lights.update(dt as f32);
        if self.panel.timing != self.timing_on {
            self.apply_timing();
        }

        // 3. The frame recipe, into the offscreen display image.
        let (camera, lights) = (self.camera.camera(), self.lights.lights());
        self.frame.scene.camera = camera;
        self.frame.submit(&camera, &lights)?;
        self.frame.scene.lights = lights;
        let passes = if self.panel.timing {
            self.frame.renderer.last_frame_pass_times()?.unwrap_or_default()
        } else {
            Vec::new()
        };
        self.panel.history.push_back(FrameTimes { frame_ms: dt * 1000.0, passes });
        self.stats = (self.stats.0 + dt * 1000.0, self.stats.1 + 1);
        while self.panel.history.len() > HISTORY {
            self.panel.history.pop_front();
        }
        if self.panel.view != View::Final {
            self.update_debug_image()?;
        }

        // 4. egui on top, into the window (and into a capture texture when asked).
        let window_shots: Vec<PathBuf> = self
            .shots
            .iter()
            .filter_map(|s| if let Shot::Window(p) = s { Some(p.clone()) } else { None })
            .collect();
        self.present(output, &window_shots)?;
        let shots = std::mem::take(&mut self.shots);
        for shot in shots {
            if let Shot::View(path) = shot {
                self.save_screenshot(&path)?;
                self.panel.message = Some((format!("saved {}", path.display()), false));
            }
        }
        self.frames += 1;
        if self.max_frames.is_some_and(|n| self.frames >= n) {
            self.quit = true;
        }
        Ok(())
    }

    fn present(&mut self, output: egui::FullOutput, window_shots: &[PathBuf]) -> Result<()> {
        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                self.free_textures(&output);
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.surface.configure(&self.gpu.device, &self.config);
                self.free_textures(&output);
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                // Recreate the surface from the window; the device is fine.
                self.surface = self
                    .gpu
                    .instance
                    .create_surface(self.window.clone())
                    .context("recreating the surface")?;
                self.surface.configure(&self.gpu.device, &self.config);
                self.free_textures(&output);
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Validation => bail!("the surface reported a validation error"),
        };
        let gpu = self.gpu.clone();
        let (device, queue) = (&gpu.device, &gpu.queue);
        let ppp = output.pixels_per_point;
        let jobs = self.egui_ctx.tessellate(output.shapes, ppp);
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                self.egui_renderer.update_texture(device, queue, *id, delta);
            }
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: ppp,
        };
        let mut encoder = device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("viewer_egui_encoder") });
        let extra = self.egui_renderer.update_buffers(device, queue, &mut encoder, &jobs, &screen);
        let view = surface_texture.texture.create_view(&wgpu::TextureViewDescriptor::default());
        let capture = (!window_shots.is_empty()).then(|| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("viewer_window_capture"),
                size: wgpu::Extent3d {
                    width: self.config.width,
                    height: self.config.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: self.config.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        });
        let capture_view = capture.as_ref().map(|t| t.create_view(&wgpu::TextureViewDescriptor::default()));
        for target in std::iter::once(&view).chain(capture_view.as_ref()) {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("viewer_egui_pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.egui_renderer.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        self.window.pre_present_notify();
        queue.present(surface_texture);
        self.free_textures_delta(&output.textures_delta);
        if let Some(texture) = &capture {
            let mut bytes = birsm::image_io::read_texture(device, queue, texture)?;
            if matches!(
                self.config.format,
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
            ) {
                for px in bytes.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
            }
            let image = LdrImage { width: texture.width(), height: texture.height(), bytes };
            for path in window_shots {
                image.write_png(path)?;
            }
        }
        Ok(())
    }

    fn free_textures(&mut self, output: &egui::FullOutput) {
        self.free_textures_delta(&output.textures_delta);
    }

    fn free_textures_delta(&mut self, delta: &egui::TexturesDelta) {
        for id in &delta.free {
            self.egui_renderer.free_texture(id);
        }
    }

    /// Turns the renderer's per-pass timer on or off as the panel says (a new timer allocates its
    /// query buffers, so only when that changes).
    fn apply_timing(&mut self) {
        let mode =
            self.panel.timing.then(|| birsm::timing::TimingMode::best_for(&self.gpu.device, &self.gpu.info));
        self.timing_on = self.frame.renderer.set_timing(mode);
        // A device that cannot time passes leaves the checkbox off.
        self.panel.timing = self.timing_on;
    }

    /// Reads back what the debug view shows and uploads it for egui.
    fn update_debug_image(&mut self) -> Result<()> {
        let View::Stage(view) = self.panel.view else { return Ok(()) };
        let image = match birsm::debug::debug_image(&self.frame, view) {
            Ok(image) => image,
            // A view the technique has nothing for: say so and go back to the frame.
            Err(birsm::Error::InvalidSettings(m)) => {
                self.panel.message = Some((m, true));
                self.panel.view = View::Final;
                return Ok(());
            }
            Err(e) => return Err(e.into()),
        };
        let color = egui::ColorImage::from_rgba_unmultiplied(
            [image.width as usize, image.height as usize],
            &image.bytes,
        );
        let options = egui::TextureOptions::LINEAR;
        match &mut self.debug_image {
            Some((img, handle)) => {
                handle.set(color, options);
                *img = image;
            }
            None => {
                let handle = self.egui_ctx.load_texture("viewer_debug_view", color, options);
                self.debug_image = Some((image, handle));
            }
        }
        Ok(())
    }

    /// Saves what the viewport shows (the last frame, or the debug image) as a PNG.
    fn save_screenshot(&mut self, path: &Path) -> Result<()> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
        }
        self.gpu.device.poll(wgpu::PollType::wait_indefinitely()).context("waiting for the GPU")?;
        match (&self.debug_image, self.panel.view) {
            (Some((img, _)), v) if v != View::Final => img.write_png(path)?,
            _ => self.frame.read_display()?.write_png(path)?,
        }
        log::info!("saved {}", path.display());
        Ok(())
    }

    fn act(&mut self, action: Action) {
        let result = match action {
            Action::LoadScene(name) => self.load_scene(&name, None),
            Action::SaveView(path) => {
                self.view_file().save(&path).map_err(Into::into).map(|_| format!("saved {}", path.display()))
            }
            Action::LoadView(path) => ViewFile::load(&path).map_err(Into::into).and_then(|v| {
                let scene = v.scene.clone().unwrap_or_else(|| self.panel.scene.clone());
                self.load_scene(&scene, Some(&v))
            }),
            Action::Screenshot => {
                let path = screenshot_name();
                self.shots.push(Shot::View(path.clone()));
                Ok(format!("saving {}", path.display()))
            }
            Action::SetVsync(on) => {
                self.config.present_mode = present_mode(on);
                self.surface.configure(&self.gpu.device, &self.config);
                Ok(format!("vsync {}", if on { "on" } else { "off" }))
            }
        };
        self.panel.message = Some(match result {
            Ok(m) => (m, false),
            Err(e) => (format!("{e:#}"), true),
        });
    }

    /// Replaces the scene (and, from a view file, the settings, camera and light).
    fn load_scene(&mut self, name: &str, view: Option<&ViewFile>) -> Result<String> {
        let scene = load_scene(name, view)?;
        let settings = view.map_or_else(|| self.panel.settings.clone(), |v| v.settings.clone());
        let size = self.frame.renderer.size();
        self.frame = Offscreen::new(&self.gpu, scene.clone(), settings.clone(), size)?;
        self.apply_timing();
        self.egui_renderer.update_egui_texture_from_wgpu_texture(
            &self.gpu.device,
            &self.frame.display().view,
            wgpu::FilterMode::Linear,
            self.scene_texture,
        );
        self.panel.settings = settings;
        self.panel.scene = scene.name.clone();
        self.camera = CameraController::new(scene.camera, scene.bounds().size().length());
        self.lights = Lights::new(&scene.lights);
        self.window.set_title(&format!("birsm-viewer — {}", scene.name));
        Ok(format!("loaded {} ({} triangles)", scene.name, scene.triangle_count()))
    }

    /// The current view as a view file.
    fn view_file(&self) -> ViewFile {
        let scene = if birsm::scene::BUILTIN_SCENES.iter().any(|(n, _, _)| *n == self.panel.scene) {
            self.panel.scene.clone()
        } else if !self.panel.scene_path.is_empty() {
            self.panel.scene_path.clone()
        } else {
            self.panel.scene.clone()
        };
        ViewFile {
            scene: Some(scene),
            settings: self.frame.renderer.settings().clone(),
            camera: Some(CameraDesc::from_camera(&self.camera.camera())),
            light: None,
            lights: self.lights.lights().iter().map(LightDesc::from_light).collect(),
        }
    }

    /// Runs this frame's script commands.
    fn run_script(&mut self) -> Result<()> {
        if let Some((w, h, waited)) = self.pending_resize {
            let size = self.window.inner_size();
            if (size.width, size.height) == (w, h) {
                self.pending_resize = None;
            } else if waited > 300 {
                bail!("the window did not take the size {w}×{h} (it is {}×{})", size.width, size.height);
            } else {
                self.pending_resize = Some((w, h, waited + 1));
                return Ok(());
            }
        }
        let Some(script) = self.script.as_mut() else { return Ok(()) };
        let commands = script.this_frame();
        let finished = script.finished();
        for (line, command) in commands {
            self.run_command(command).with_context(|| format!("script line {line}"))?;
        }
        if finished && self.pending_resize.is_none() && self.max_frames.is_none() {
            // A script that does not quit leaves the window open for a person.
            self.script = None;
        }
        Ok(())
    }

    fn run_command(&mut self, command: Command) -> Result<()> {
        fn spot(light: &mut LightControl) -> Result<&mut crate::light::Spot> {
            match light {
                LightControl::Spot(s) => Ok(s),
                other => Err(anyhow::anyhow!("the edited light is a {}, not a spot light", other.kind())),
            }
        }
        fn sun(light: &mut LightControl) -> Result<&mut crate::light::Sun> {
            match light {
                LightControl::Sun(s) => Ok(s),
                other => Err(anyhow::anyhow!("the edited light is a {}, not a sun", other.kind())),
            }
        }
        match command {
            Command::Set { key, value } => {
                let s = set_setting(&self.panel.settings, &key, &value)?;
                self.frame.renderer.set_settings(s.clone())?;
                self.panel.settings = s;
            }
            Command::Preset(p) => {
                let s = self.panel.settings.clone().with_preset(p);
                self.frame.renderer.set_settings(s.clone())?;
                self.panel.settings = s;
            }
            Command::Debug(v) => self.panel.view = v,
            Command::Time(t) => sun(self.lights.selected_mut())?.time_h = t.rem_euclid(24.0),
            Command::Animate(on) => sun(self.lights.selected_mut())?.animate = on,
            Command::SelectLight(n) => {
                if n >= self.lights.controls.len() {
                    bail!("`light {}`: the scene has {} lights", n + 1, self.lights.controls.len());
                }
                self.lights.selected = n;
            }
            Command::LightStrength(s) => match self.lights.selected_mut() {
                LightControl::Sun(l) => l.strength = s,
                LightControl::Spot(l) => l.strength = s,
                LightControl::Point(l) => l.strength = s,
            },
            Command::SpotPosition(p) => spot(self.lights.selected_mut())?.position = glam::Vec3::from(p),
            Command::LightPosition(p) => match self.lights.selected_mut() {
                LightControl::Spot(l) => l.position = glam::Vec3::from(p),
                LightControl::Point(l) => l.position = glam::Vec3::from(p),
                LightControl::Sun(_) => bail!("the edited light is a sun: it has no position"),
            },
            Command::SpotAim { azimuth_deg, elevation_deg } => {
                let s = spot(self.lights.selected_mut())?;
                s.azimuth_deg = azimuth_deg;
                s.elevation_deg = elevation_deg;
            }
            Command::Orbit { dx, dy } => {
                let mode = self.camera.mode;
                self.camera.mode = CameraMode::Orbit;
                self.camera.rotate(dx, dy);
                self.camera.mode = mode;
            }
            Command::CameraReset => self.camera.reset(),
            Command::Resize { width, height } => {
                let _ = self.window.request_inner_size(winit::dpi::PhysicalSize::new(width, height));
                self.pending_resize = Some((width, height, 0));
            }
            Command::Frames(_) => {}
            Command::Screenshot(p) => self.shots.push(Shot::View(p)),
            Command::ScreenshotWindow(p) => self.shots.push(Shot::Window(p)),
            Command::SaveView(p) => self.view_file().save(&p)?,
            Command::Timing(on) => self.panel.timing = on,
            Command::Stats => {
                let (sum, n) = std::mem::take(&mut self.stats);
                let ms = sum / n.max(1) as f64;
                let (w, h) = self.frame.renderer.size();
                println!(
                    "stats: {} {w}×{h}: {:.2} FPS ({ms:.1} ms per frame over {n} frames, per-pass timing {})",
                    self.frame.renderer.settings().technique,
                    1000.0 / ms.max(1e-9),
                    if self.panel.timing { "on" } else { "off" }
                );
            }
            Command::Memory => {
                // What earlier frames released is only reclaimed once the device has caught up.
                self.gpu.device.poll(wgpu::PollType::wait_indefinitely()).context("waiting for the GPU")?;
                let resident = birsm::memory::resident_bytes().map_or(-1.0, |b| b as f64 / 1e6);
                let objects = birsm::memory::LiveObjects::of(&self.gpu.device);
                println!("memory: frame {} resident {resident:.1} MB; {}", self.frames, objects.summary());
            }
            Command::Quit => self.quit = true,
        }
        Ok(())
    }
}

/// Mouse and keys over the viewport move the camera.
fn camera_input(
    ui: &egui::Ui,
    response: &egui::Response,
    camera: &mut CameraController,
    height_px: f32,
    dt: f32,
) {
    let ppp = ui.ctx().pixels_per_point();
    let delta = response.drag_delta() * ppp;
    let (shift, scroll) = ui.input(|i| (i.modifiers.shift, i.smooth_scroll_delta.y));
    if response.dragged_by(egui::PointerButton::Middle)
        || (shift && response.dragged_by(egui::PointerButton::Primary))
    {
        camera.pan(delta.x, delta.y, height_px);
    } else if response.dragged_by(egui::PointerButton::Primary)
        || response.dragged_by(egui::PointerButton::Secondary)
    {
        camera.rotate(delta.x, delta.y);
    }
    if response.hovered() && scroll != 0.0 {
        camera.zoom(scroll / 50.0);
    }
    if camera.mode == CameraMode::Fly && !ui.ctx().egui_wants_keyboard_input() {
        use egui::Key;
        let dir = ui.input(|i| {
            let k = |key: Key| if i.key_down(key) { 1.0 } else { 0.0 };
            glam::Vec3::new(k(Key::D) - k(Key::A), k(Key::E) - k(Key::Q), k(Key::W) - k(Key::S))
        });
        if dir != glam::Vec3::ZERO {
            camera.fly(dir * if shift { 4.0 } else { 1.0 }, dt);
        }
    }
}

/// The frame size for a window of `width × height` physical pixels with the panel beside it.
fn viewport_size(width: u32, height: u32, scale: f32) -> (u32, u32) {
    let panel = (PANEL_WIDTH * scale).round() as u32;
    (width.saturating_sub(panel).max(1), height.max(1))
}

fn present_mode(vsync: bool) -> wgpu::PresentMode {
    if vsync {
        wgpu::PresentMode::AutoVsync
    } else {
        wgpu::PresentMode::AutoNoVsync
    }
}

/// `birsm-<seconds since epoch>.png` in the working folder.
fn screenshot_name() -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_millis())
        .unwrap_or(0);
    PathBuf::from(format!("birsm-{secs}.png"))
}
