//! The side panel: scene, technique, preset and every parameter with its range, the light and
//! camera controls, debug views, view files, and a live per-pass time graph.

use crate::camera::{CameraController, CameraMode};
use crate::light::{LightControl, Lights};
use birsm::debug::DebugView;
use birsm::ranges;
use birsm::settings::IndirectOn;
use birsm::techniques::birsm::{GatherResolution, Injection, Preset, Receiver, VolumeFilter};
use birsm::{RenderSettings, Technique, Tonemap};
use egui::{Color32, ComboBox, DragValue, Slider};
use std::collections::VecDeque;
use std::ops::RangeInclusive;
use std::path::PathBuf;

/// What the viewport shows: the final frame, or one of the library's debug views.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// The final tone-mapped frame.
    Final,
    /// An intermediate stage ([`DebugView`]).
    Stage(DebugView),
}

impl View {
    /// Every view, in the order the panel lists them.
    pub const ALL: [View; 10] = [
        View::Final,
        View::Stage(DebugView::Indirect),
        View::Stage(DebugView::Direct),
        View::Stage(DebugView::Albedo),
        View::Stage(DebugView::Normals),
        View::Stage(DebugView::RsmFlux),
        View::Stage(DebugView::RsmNormals),
        View::Stage(DebugView::Slices),
        View::Stage(DebugView::Volume),
        View::Stage(DebugView::Lpv),
    ];

    /// The name scripts use (the debug view's, but `lpv-grid` for LPV's grid, as scripts have
    /// always said).
    pub fn name(self) -> &'static str {
        match self {
            View::Final => "final",
            View::Stage(DebugView::Lpv) => "lpv-grid",
            View::Stage(d) => d.name(),
        }
    }

    /// The view of a script name.
    pub fn from_name(name: &str) -> anyhow::Result<View> {
        View::ALL.iter().copied().find(|v| v.name() == name).ok_or_else(|| {
            let known: Vec<_> = View::ALL.iter().map(|v| v.name()).collect();
            anyhow::anyhow!("unknown debug view '{name}' (available: {})", known.join(", "))
        })
    }
}

/// Per-pass times of one frame.
#[derive(Debug, Clone)]
pub struct FrameTimes {
    /// Wall time since the previous frame, ms.
    pub frame_ms: f64,
    /// Pass name and milliseconds, in frame order (empty when timing is off).
    pub passes: Vec<(&'static str, f64)>,
}

/// What the panel asks the viewer to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Load a built-in scene or a scene file.
    LoadScene(String),
    /// Save the current view file.
    SaveView(PathBuf),
    /// Load a view file (settings, camera, light).
    LoadView(PathBuf),
    /// Save a screenshot of the viewport.
    Screenshot,
    /// Switch vsync.
    SetVsync(bool),
}

/// The panel's state between frames.
#[derive(Debug)]
pub struct PanelState {
    /// The settings being edited (applied to the renderer after each frame's UI).
    pub settings: RenderSettings,
    /// The debug view.
    pub view: View,
    /// Name of the scene on screen.
    pub scene: String,
    /// Scene path typed by the user.
    pub scene_path: String,
    /// View-file path typed by the user.
    pub view_path: String,
    /// The last message (errors in red).
    pub message: Option<(String, bool)>,
    /// Whether per-pass timing is on.
    pub timing: bool,
    /// Recent frames, newest last.
    pub history: VecDeque<FrameTimes>,
    /// Vsync on.
    pub vsync: bool,
    /// How the renderer times passes.
    pub timing_mode: String,
}

/// Frames kept for the graph.
pub const HISTORY: usize = 120;

/// Pass names in frame order, which also fixes their colours in the graph.
const PASS_ORDER: [&str; 16] = birsm::renderer::PASS_NAMES;

fn pass_colour(name: &str) -> Color32 {
    const PALETTE: [Color32; PASS_ORDER.len()] = [
        Color32::from_rgb(120, 120, 120),
        Color32::from_rgb(230, 159, 0),
        Color32::from_rgb(86, 180, 233),
        Color32::from_rgb(0, 158, 115),
        Color32::from_rgb(240, 228, 66),
        Color32::from_rgb(0, 114, 178),
        Color32::from_rgb(213, 94, 0),
        Color32::from_rgb(204, 121, 167),
        Color32::from_rgb(160, 220, 120),
        Color32::from_rgb(190, 140, 90),
        Color32::from_rgb(255, 160, 120),
        Color32::from_rgb(255, 200, 170),
        Color32::from_rgb(150, 110, 230),
        Color32::from_rgb(120, 230, 220),
        Color32::from_rgb(200, 200, 255),
        Color32::from_rgb(255, 220, 180),
    ];
    PASS_ORDER.iter().position(|p| *p == name).map_or(Color32::WHITE, |i| PALETTE[i])
}

/// The powers of two in `range` (a setting's range from `birsm::settings::ranges`).
fn power_of_two_combo(ui: &mut egui::Ui, label: &str, value: &mut u32, range: RangeInclusive<u32>) {
    ComboBox::from_label(label).selected_text(value.to_string()).show_ui(ui, |ui| {
        for o in (0..32).map(|i| 1u32 << i).filter(|o| range.contains(o)) {
            ui.selectable_value(value, o, o.to_string());
        }
    });
}

fn colour_row(ui: &mut egui::Ui, label: &str, colour: &mut [f32; 3]) {
    ui.horizontal(|ui| {
        ui.label(label);
        ui.color_edit_button_rgb(colour);
    });
}

impl PanelState {
    /// The panel's contents.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        camera: &mut CameraController,
        lights: &mut Lights,
        bounds: birsm::scene::Aabb,
        actions: &mut Vec<Action>,
    ) {
        egui::ScrollArea::vertical().show(ui, |ui| {
            self.fps_and_graph(ui);
            ui.separator();
            self.scene_section(ui, actions);
            egui::CollapsingHeader::new("Technique").default_open(true).show(ui, |ui| self.technique(ui));
            egui::CollapsingHeader::new("Light").default_open(true).show(ui, |ui| lights_section(ui, lights, bounds));
            egui::CollapsingHeader::new("Camera").default_open(false).show(ui, |ui| camera_section(ui, camera));
            if self.settings.technique.uses_rsm() {
                egui::CollapsingHeader::new("RSM").default_open(self.settings.technique == Technique::Rsm).show(ui, |ui| self.rsm(ui));
            }
            if self.settings.technique == Technique::Birsm {
                egui::CollapsingHeader::new("BIRSM").default_open(true).show(ui, |ui| self.birsm(ui));
            }
            if self.settings.technique == Technique::Lpv {
                egui::CollapsingHeader::new("LPV").default_open(true).show(ui, |ui| self.lpv(ui));
            }
            egui::CollapsingHeader::new("Shadow and direct light").default_open(false).show(ui, |ui| self.shadow(ui));
            egui::CollapsingHeader::new("View files and screenshots").default_open(false).show(ui, |ui| {
                ui.label("A view file holds the settings, camera and light; `birsm render --settings FILE` renders it.");
                ui.text_edit_singleline(&mut self.view_path);
                ui.horizontal(|ui| {
                    if ui.button("Save view").clicked() {
                        actions.push(Action::SaveView(PathBuf::from(&self.view_path)));
                    }
                    if ui.button("Load view").clicked() {
                        actions.push(Action::LoadView(PathBuf::from(&self.view_path)));
                    }
                });
                if ui.button("Screenshot (F12)").clicked() {
                    actions.push(Action::Screenshot);
                }
                if ui.checkbox(&mut self.vsync, "vsync").changed() {
                    actions.push(Action::SetVsync(self.vsync));
                }
            });
            if let Some((text, error)) = &self.message {
                ui.separator();
                let colour = if *error { Color32::from_rgb(255, 110, 110) } else { ui.visuals().text_color() };
                ui.colored_label(colour, text);
            }
        });
    }

    fn fps_and_graph(&mut self, ui: &mut egui::Ui) {
        let n = self.history.len().max(1) as f64;
        let mean_frame = self.history.iter().map(|f| f.frame_ms).sum::<f64>() / n;
        let fps = if mean_frame > 0.0 { 1000.0 / mean_frame } else { 0.0 };
        ui.heading(format!("{fps:.1} FPS  ({mean_frame:.1} ms)"));
        ui.checkbox(&mut self.timing, "per-pass times").on_hover_text(format!(
            "{}; on a CPU adapter each pass is submitted and waited for alone, which costs a little",
            self.timing_mode
        ));
        if !self.timing {
            return;
        }
        let width = ui.available_width();
        let (response, painter) = ui.allocate_painter(egui::vec2(width, 90.0), egui::Sense::hover());
        let rect = response.rect;
        painter.rect_filled(rect, 2.0, Color32::from_gray(20));
        let max = self.history.iter().map(|f| f.passes.iter().map(|p| p.1).sum::<f64>()).fold(1e-3, f64::max);
        let bar = rect.width() / HISTORY as f32;
        for (i, frame) in self.history.iter().enumerate() {
            let x = rect.left() + (i + HISTORY - self.history.len()) as f32 * bar;
            let mut y = rect.bottom();
            for (name, ms) in &frame.passes {
                let h = (*ms / max) as f32 * rect.height();
                let r = egui::Rect::from_min_max(egui::pos2(x, y - h), egui::pos2(x + bar.max(1.0), y));
                painter.rect_filled(r, 0.0, pass_colour(name));
                y -= h;
            }
        }
        painter.text(
            rect.left_top() + egui::vec2(4.0, 2.0),
            egui::Align2::LEFT_TOP,
            format!("{max:.1} ms"),
            egui::FontId::monospace(11.0),
            Color32::LIGHT_GRAY,
        );
        // Mean per pass over the frames that ran it.
        let mut rows: Vec<(&'static str, f64, usize)> = Vec::new();
        for frame in &self.history {
            for (name, ms) in &frame.passes {
                match rows.iter_mut().find(|r| r.0 == *name) {
                    Some(r) => {
                        r.1 += ms;
                        r.2 += 1;
                    }
                    None => rows.push((name, *ms, 1)),
                }
            }
        }
        rows.sort_by_key(|r| PASS_ORDER.iter().position(|p| *p == r.0).unwrap_or(usize::MAX));
        egui::Grid::new("pass_times").num_columns(2).show(ui, |ui| {
            for (name, total, count) in rows {
                ui.colored_label(pass_colour(name), name);
                ui.monospace(format!("{:7.2} ms", total / count as f64));
                ui.end_row();
            }
        });
    }

    fn scene_section(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        ui.horizontal(|ui| {
            ui.label("Scene");
            ComboBox::from_id_salt("scene").selected_text(self.scene.clone()).show_ui(ui, |ui| {
                for (name, about, _) in birsm::scene::BUILTIN_SCENES {
                    if ui.selectable_label(self.scene == *name, *name).on_hover_text(*about).clicked() {
                        actions.push(Action::LoadScene(name.to_string()));
                    }
                }
            });
        });
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.scene_path).desired_width(220.0))
                .on_hover_text("path of a .toml scene file");
            if ui.button("Open").clicked() {
                actions.push(Action::LoadScene(self.scene_path.clone()));
            }
        });
    }

    fn technique(&mut self, ui: &mut egui::Ui) {
        let s = &mut self.settings;
        ui.horizontal(|ui| {
            for t in Technique::ALL {
                ui.selectable_value(&mut s.technique, *t, t.name());
            }
        });
        ui.horizontal(|ui| {
            ui.label("preset");
            if ui.button("default").clicked() {
                *s = s.clone().with_preset(Preset::Default);
            }
            if ui.button("thesis").clicked() {
                *s = s.clone().with_preset(Preset::Thesis);
            }
        });
        ui.add(Slider::new(&mut s.exposure, ranges::EXPOSURE).text("exposure (EV)"));
        ComboBox::from_label("tone map").selected_text(format!("{:?}", s.tonemap).to_lowercase()).show_ui(
            ui,
            |ui| {
                ui.selectable_value(&mut s.tonemap, Tonemap::Clamp, "clamp");
                ui.selectable_value(&mut s.tonemap, Tonemap::Aces, "aces");
            },
        );
        ComboBox::from_label("indirect on")
            .selected_text(format!("{:?}", s.indirect_on).to_lowercase())
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut s.indirect_on, IndirectOn::All, "all");
                ui.selectable_value(&mut s.indirect_on, IndirectOn::Shadowed, "shadowed");
            });
        ComboBox::from_label("view").selected_text(self.view.name()).show_ui(ui, |ui| {
            for v in View::ALL {
                ui.selectable_value(&mut self.view, v, v.name());
            }
        });
    }

    fn rsm(&mut self, ui: &mut egui::Ui) {
        let r = &mut self.settings.rsm;
        power_of_two_combo(ui, "resolution (texels)", &mut r.resolution, ranges::RSM_RESOLUTION);
        ui.add(Slider::new(&mut r.samples, ranges::RSM_SAMPLES).logarithmic(true).text("samples per pixel"));
        ui.add(Slider::new(&mut r.radius, ranges::RSM_RADIUS).text("radius r_max (of RSM width)"));
        ui.checkbox(&mut r.brute_force, "brute force (every texel; resolution ≤ 128)");
        // 0 is off, 1 is no interpolation at all and refused: a checkbox and 2..=16.
        let mut interpolate = r.interpolate != 0;
        ui.checkbox(&mut interpolate, "screen-space interpolation");
        if interpolate {
            r.interpolate = r.interpolate.max(*ranges::RSM_INTERPOLATE.start());
            ui.add(Slider::new(&mut r.interpolate, ranges::RSM_INTERPOLATE).text("interpolation factor"));
        } else {
            r.interpolate = 0;
        }
    }

    fn birsm(&mut self, ui: &mut egui::Ui) {
        let b = &mut self.settings.birsm;
        ui.add(Slider::new(&mut b.slices, ranges::BIRSM_SLICES).text("slices N"));
        let n = b.slices;
        ui.add(Slider::new(&mut b.transfers, 1..=n).text("transfers T"));
        power_of_two_combo(ui, "slice resolution R", &mut b.slice_resolution, ranges::BIRSM_SLICE_RESOLUTION);
        ComboBox::from_label("injection").selected_text(format!("{:?}", b.injection).to_lowercase()).show_ui(
            ui,
            |ui| {
                ui.selectable_value(&mut b.injection, Injection::Weighted, "weighted");
                ui.selectable_value(&mut b.injection, Injection::Dominant, "dominant");
            },
        );
        ComboBox::from_label("receiver").selected_text(format!("{:?}", b.receiver).to_lowercase()).show_ui(
            ui,
            |ui| {
                ui.selectable_value(&mut b.receiver, Receiver::Hemisphere, "hemisphere");
                ui.selectable_value(&mut b.receiver, Receiver::Cosine, "cosine");
            },
        );
        filter_combo(ui, "volume filter", &mut b.filter);
        ComboBox::from_label("gather resolution").selected_text(b.gather.to_string()).show_ui(ui, |ui| {
            ui.selectable_value(&mut b.gather, GatherResolution::Half, "half (upsampled)");
            ui.selectable_value(&mut b.gather, GatherResolution::Full, "full");
        });
        ui.checkbox(&mut b.directional, "directional (where the light came from)");
        ui.checkbox(&mut b.occlusion, "occlusion of propagated light");
        ui.checkbox(&mut b.own_slice, "own slice (half a slice's own light)");
        ui.add(
            Slider::new(&mut b.lookup_offset, ranges::BIRSM_LOOKUP_OFFSET)
                .text("lookup offset (cells in front of the surface)"),
        );
        // The bounces after the first are read from the ambient cube of directional transfer.
        if !b.directional {
            b.bounces = 1;
        }
        ui.add_enabled(
            b.directional,
            Slider::new(&mut b.bounces, ranges::BIRSM_BOUNCES).text("bounces (needs directional)"),
        );
        // The near field is added to the ambient cube of one bounce.
        if !b.directional || b.bounces > 1 {
            b.near_field = 0;
        }
        b.near_field = b.near_field.min(b.transfers);
        ui.add_enabled(
            b.directional && b.bounces == 1,
            Slider::new(&mut b.near_field, ranges::BIRSM_NEAR_FIELD)
                .text("near field from the RSM, K (0 = off; directional, one bounce)"),
        );
        ui.add_enabled(
            b.near_field > 0,
            Slider::new(&mut b.near_samples, ranges::BIRSM_NEAR_SAMPLES)
                .logarithmic(true)
                .text("near-field samples per light view"),
        );
        ui.add_enabled(
            b.near_field > 0 && b.gather == GatherResolution::Half,
            egui::Checkbox::new(&mut b.near_denoise, "near-field denoise (3×3, half resolution)"),
        );
        power_of_two_combo(ui, "RSM block (4 = merge 4×4 texels)", &mut b.rsm_block, ranges::BIRSM_RSM_BLOCK);
        ui.add(Slider::new(&mut b.intensity, ranges::INTENSITY).logarithmic(true).text("intensity"));
    }

    fn lpv(&mut self, ui: &mut egui::Ui) {
        let l = &mut self.settings.lpv;
        ui.add(Slider::new(&mut l.resolution, ranges::LPV_RESOLUTION).text("grid cells per side"));
        ui.add(Slider::new(&mut l.iterations, ranges::LPV_ITERATIONS).text("propagation iterations"));
        ui.checkbox(&mut l.occlusion, "fuzzy occlusion (geometry volume)");
        ui.checkbox(&mut l.damping, "damp self-illumination");
        filter_combo(ui, "grid filter", &mut l.filter);
        ui.add(Slider::new(&mut l.intensity, ranges::INTENSITY).logarithmic(true).text("intensity"));
    }

    fn shadow(&mut self, ui: &mut egui::Ui) {
        let s = &mut self.settings;
        power_of_two_combo(ui, "shadow map (direct)", &mut s.shadow.resolution, ranges::SHADOW_RESOLUTION);
        ui.add(Slider::new(&mut s.shadow.pcf_radius, ranges::PCF_RADIUS).text("PCF radius"));
        ui.add(
            Slider::new(&mut s.shadow.normal_offset, ranges::NORMAL_OFFSET).text("normal offset (texels)"),
        );
        colour_row(ui, "ambient (direct technique)", &mut s.direct.ambient);
    }
}

/// Trilinear or tricubic reconstruction of a light volume.
fn filter_combo(ui: &mut egui::Ui, label: &str, filter: &mut VolumeFilter) {
    ComboBox::from_label(label).selected_text(filter.to_string()).show_ui(ui, |ui| {
        ui.selectable_value(filter, VolumeFilter::Cubic, "cubic");
        ui.selectable_value(filter, VolumeFilter::Trilinear, "trilinear");
    });
}

/// With several lights, a choice of the one to edit, then its controls.
fn lights_section(ui: &mut egui::Ui, lights: &mut Lights, bounds: birsm::scene::Aabb) {
    if lights.controls.len() > 1 {
        let label = |i: usize, c: &LightControl| format!("light {} ({})", i + 1, c.kind());
        egui::ComboBox::from_label("edit")
            .selected_text(label(lights.selected, &lights.controls[lights.selected]))
            .show_ui(ui, |ui| {
                for i in 0..lights.controls.len() {
                    let text = label(i, &lights.controls[i]);
                    ui.selectable_value(&mut lights.selected, i, text);
                }
            });
    }
    light_section(ui, lights.selected_mut(), bounds);
}

fn light_section(ui: &mut egui::Ui, light: &mut LightControl, bounds: birsm::scene::Aabb) {
    match light {
        LightControl::Sun(s) => {
            ui.add(Slider::new(&mut s.time_h, 0.0..=24.0).text("time of day (h)"));
            ui.horizontal(|ui| {
                ui.checkbox(&mut s.animate, "animate");
                ui.add(DragValue::new(&mut s.hours_per_second).range(0.01..=24.0).speed(0.05).suffix(" h/s"));
            });
            ui.add(Slider::new(&mut s.noon_elevation_deg, 1.0..=90.0).text("noon elevation (°)"));
            ui.add(Slider::new(&mut s.noon_azimuth_deg, -180.0..=180.0).text("noon azimuth (°)"));
            ui.add(Slider::new(&mut s.strength, 0.01..=100.0).logarithmic(true).text("strength"));
            colour_row(ui, "colour", &mut s.colour);
        }
        LightControl::Spot(s) => {
            let size = bounds.size().max_element();
            let (lo, hi) = (bounds.min - 0.25 * size, bounds.max + 0.25 * size);
            ui.add(Slider::new(&mut s.position.x, lo.x..=hi.x).text("x"));
            ui.add(Slider::new(&mut s.position.y, lo.y..=hi.y).text("y"));
            ui.add(Slider::new(&mut s.position.z, lo.z..=hi.z).text("z"));
            ui.add(Slider::new(&mut s.azimuth_deg, -180.0..=180.0).text("aim azimuth (°)"));
            ui.add(Slider::new(&mut s.elevation_deg, -90.0..=90.0).text("aim elevation (°)"));
            ui.add(Slider::new(&mut s.cutoff_deg, 1.0..=85.0).text("cone half-angle (°)"));
            ui.add(Slider::new(&mut s.strength, 0.01..=100.0).logarithmic(true).text("strength"));
            colour_row(ui, "colour", &mut s.colour);
        }
        LightControl::Point(p) => {
            let size = bounds.size().max_element();
            let (lo, hi) = (bounds.min - 0.25 * size, bounds.max + 0.25 * size);
            ui.add(Slider::new(&mut p.position.x, lo.x..=hi.x).text("x"));
            ui.add(Slider::new(&mut p.position.y, lo.y..=hi.y).text("y"));
            ui.add(Slider::new(&mut p.position.z, lo.z..=hi.z).text("z"));
            ui.add(Slider::new(&mut p.strength, 0.01..=100.0).logarithmic(true).text("strength"));
            colour_row(ui, "colour", &mut p.colour);
        }
    }
}

fn camera_section(ui: &mut egui::Ui, camera: &mut CameraController) {
    ui.horizontal(|ui| {
        ui.selectable_value(&mut camera.mode, CameraMode::Orbit, "orbit");
        ui.selectable_value(&mut camera.mode, CameraMode::Fly, "fly");
        if ui.button("reset").clicked() {
            camera.reset();
        }
    });
    let step = 0.01 * camera.speed.max(1e-3);
    ui.add(DragValue::new(&mut camera.speed).speed(step).prefix("fly speed ").suffix(" /s"));
    ui.label(match camera.mode {
        CameraMode::Orbit => "drag: turn · shift/middle drag: pan · scroll: zoom",
        CameraMode::Fly => "drag: look · W/A/S/D: move · Q/E: down/up · shift: 4× faster",
    });
}
