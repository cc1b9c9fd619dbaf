//! `birsm`: render scenes with a GI technique, list scenes, describe the GPU.
//!
//! Errors are printed on one line to stderr. Exit codes: 0 success, 1 error, 2 bad command
//! line, 3 no usable GPU adapter (install `mesa-vulkan-drivers`; `scripts/setup.sh` does).

mod bench;
mod soak;

use anyhow::{Context, Result};
use birsm::settings::IndirectOn;
use birsm::settings::MAX_IMAGE_SIDE;
use birsm::techniques::birsm::{GatherResolution, Injection, Preset, Receiver, VolumeFilter};
use birsm::view::ViewFile;
use birsm::{GpuContext, Offscreen, RenderSettings, Scene, Technique, Tonemap};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Exit code when no usable GPU adapter exists.
const EXIT_NO_ADAPTER: u8 = 3;

#[derive(Parser)]
#[command(
    name = "birsm",
    version,
    about = "Real-time one-bounce diffuse GI: BIRSM, RSM, LPV and a direct-light baseline"
)]
#[command(after_help = "Exit codes: 0 ok, 1 error, 2 bad arguments, 3 no usable GPU adapter.\n\
    Backend and adapter: WGPU_BACKEND=vulkan|metal|dx12|gl, WGPU_ADAPTER_NAME=<substring>.")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to a PNG (tone-mapped) and optionally an OpenEXR (linear radiance).
    Render(RenderArgs),
    /// Time every technique in one process (the thesis' Table 6.1), per pass, or sweep a parameter.
    Bench(bench::BenchArgs),
    /// Render with a moving light for minutes; print resident memory and live GPU objects.
    Soak(soak::SoakArgs),
    /// Compare a technique against a Mitsuba 3 reference (tools/reference) and print JSON.
    Compare(CompareArgs),
    /// Write the scene for Mitsuba 3: DIR/scene.xml and DIR/meshes/*.ply.
    ExportMitsuba(ExportArgs),
    /// List the built-in scenes.
    Scenes,
    /// Describe the GPU adapter, backend, driver and the limits birsm uses.
    Info,
}

/// The scene and the image size, shared by `render` and `export-mitsuba`.
#[derive(Args)]
struct SceneArgs {
    /// A built-in scene name (see `birsm scenes`), or a path: a .toml scene file, a .gltf/.glb/.obj
    /// model, or a folder holding one [default: the view file's scene, else cornell].
    #[arg(long)]
    scene: Option<String>,
    /// Image width in pixels [default: the scene's film width, or kept to its aspect].
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE as i64))]
    width: Option<u32>,
    /// Image height in pixels [default: the scene's film height, or kept to its aspect].
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE as i64))]
    height: Option<u32>,
}

impl SceneArgs {
    /// Loads the scene (with a view file's camera and light) and resolves the image size.
    fn load(&self, view: Option<&ViewFile>) -> Result<(Scene, (u32, u32))> {
        let scene = load_scene(self.scene.as_deref(), view)?;
        let size = image_size(&scene, self.width, self.height);
        Ok((scene, size))
    }
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output PNG (tone-mapped, sRGB).
    #[arg(long, short, default_value = "birsm.png")]
    output: PathBuf,
    /// Also write the linear HDR radiance as a 32-bit float OpenEXR file.
    #[arg(long)]
    exr: Option<PathBuf>,
    /// Also write images of intermediate stages next to the output: `indirect` (the indirect
    /// light alone), `slices` (BIRSM's slice images, one row per family), `volume` (a
    /// cross-section of each family's light volume), `lpv` (LPV's accumulated grid across z and
    /// y, and its geometry volume). Repeatable.
    #[arg(long, value_enum)]
    debug: Vec<DebugView>,
    #[command(flatten)]
    settings: SettingsArgs,
}

/// The technique and its settings, shared by `render` and `compare`: the defaults (technique
/// `birsm`), else a view file's settings (`--settings`), then the preset, then each flag given.
#[derive(Args)]
struct SettingsArgs {
    /// A view file (TOML, as `birsm-viewer` saves it; see docs/viewer.md): its settings replace
    /// the defaults, its camera and light the scene's, and its scene is used unless --scene is
    /// given. Flags below override it.
    #[arg(long)]
    settings: Option<PathBuf>,
    /// GI technique [default: birsm].
    #[arg(long, value_parser = parse_setting::<Technique>)]
    technique: Option<Technique>,
    /// Exposure in EV: the PNG shows radiance × 2^EV (the EXR is unaffected) [default: 0].
    #[arg(long, allow_hyphen_values = true)]
    exposure: Option<f32>,
    /// Tone map: clamp (clip to [0,1], as Mitsuba writes PNGs) or aces (filmic roll-off)
    /// [default: clamp].
    #[arg(long, value_parser = parse_setting::<Tonemap>)]
    tonemap: Option<Tonemap>,
    /// Ambient irradiance of the `direct` technique: one value (grey) or R,G,B [default: 0].
    #[arg(long, value_parser = parse_rgb)]
    ambient: Option<[f32; 3]>,
    /// Shadow-map resolution in texels (256..=8192) [default: 2048].
    #[arg(long)]
    shadow_resolution: Option<u32>,
    /// Which pixels get indirect light: all, or shadowed (the thesis: weighted by 1 − visibility)
    /// [default: all].
    #[arg(long, value_parser = parse_setting::<IndirectOn>)]
    indirect_on: Option<IndirectOn>,
    /// RSM resolution in texels (16..=4096); also the shadow map of RSM-based techniques
    /// [default: 512].
    #[arg(long, alias = "rsm-res")]
    rsm_resolution: Option<u32>,
    /// RSM gather: VPL samples per pixel (1..=4096) [default: 400].
    #[arg(long)]
    rsm_samples: Option<u32>,
    /// RSM gather: sampling radius r_max as a fraction of the RSM's width, (0, 2] [default: 1].
    #[arg(long)]
    rsm_radius: Option<f32>,
    /// RSM gather over every texel (exact RSM answer; needs --rsm-resolution ≤ 128).
    #[arg(long)]
    rsm_brute_force: bool,
    /// RSM screen-space interpolation: gather at 1/F resolution, interpolate where possible
    /// (0 = off, 2..=16) [default: 0].
    #[arg(long)]
    rsm_interpolate: Option<u32>,
    /// BIRSM preset: default (weighted, hemisphere receivers, all pixels, 32 slices of 128², 32
    /// transfers, directional, occlusion, cubic) or thesis (dominant, cosine receivers, shadowed
    /// pixels, 32 slices of 256², 12 transfers, RSM 512², none of the three); the flags below
    /// override it.
    #[arg(long, value_parser = parse_setting::<Preset>)]
    preset: Option<Preset>,
    /// BIRSM slices per axis N (8..=128) [default: 32].
    #[arg(long)]
    slices: Option<u32>,
    /// BIRSM transfers T, how many slices light travels (1..=N) [default: 32, at most N; thesis: 12].
    #[arg(long)]
    transfers: Option<u32>,
    /// BIRSM slice image resolution R, a power of two in 16..=512 [default: 128].
    #[arg(long)]
    slice_res: Option<u32>,
    /// BIRSM injection: weighted (n_a² to six families) or dominant (the thesis) [default: weighted].
    #[arg(long, value_parser = parse_setting::<Injection>)]
    injection: Option<Injection>,
    /// BIRSM receiver weight: hemisphere ((1 − n·d)/2) or cosine (max(0, −n·d), the thesis)
    /// [default: hemisphere].
    #[arg(long, value_parser = parse_setting::<Receiver>)]
    receiver: Option<Receiver>,
    /// BIRSM light-volume reconstruction in the gather: cubic (tricubic B-spline, no slice
    /// bands) or trilinear (the thesis) [default: cubic; thesis preset: trilinear].
    #[arg(long, value_parser = parse_setting::<VolumeFilter>)]
    birsm_filter: Option<VolumeFilter>,
    /// BIRSM gather resolution: half (one pixel per 2 × 2 block, then a depth- and normal-aware
    /// upsample) or full [default: half; thesis preset: full].
    #[arg(long, value_parser = parse_setting::<GatherResolution>)]
    birsm_gather: Option<GatherResolution>,
    /// BIRSM directional transfer: on (the slices carry the moments of where their light came
    /// from; the gather weights by the cosines towards it) or off [default: on; thesis: off].
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    birsm_directional: Option<bool>,
    /// BIRSM occlusion of propagated light by the scene's triangles (an opacity volume on the
    /// slice grid): on or off [default: on; thesis: off].
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    birsm_occlusion: Option<bool>,
    /// BIRSM RSM texels merged per side before injection: 4 (4 × 4 blocks on one surface
    /// injected as one VPL, else their 2 × 2 blocks), 2 (2 × 2 blocks) or 1 (texel by texel)
    /// [default: 4; thesis: 1].
    #[arg(long)]
    birsm_rsm_block: Option<u32>,
    /// BIRSM lookup offset: how far in front of its surface a receiver reads the light volume,
    /// in cells along its normal (0..=2) [default: 1; thesis: 0].
    #[arg(long, value_name = "CELLS")]
    birsm_lookup_offset: Option<f32>,
    /// BIRSM own-slice light: each slice also takes half of its own slice's light (transfer
    /// k = 0): on or off [default: on; thesis: off].
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    birsm_own_slice: Option<bool>,
    /// BIRSM near field from the RSM, K (0..=8, at most T): the own slice and transfers k < K
    /// are left out of the light volume and gathered from the RSM's VPLs instead, exact but for
    /// visibility (needs directional transfer, one bounce) [default: 0, off; 2 measured best;
    /// 1 with 16 samples the cheap setting].
    #[arg(long, value_name = "K")]
    birsm_near_field: Option<u32>,
    /// BIRSM near field: VPLs sampled per pixel and light view (1..=1024) [default: 64].
    #[arg(long)]
    birsm_near_samples: Option<u32>,
    /// BIRSM near field's denoise at half resolution: each sample's near light averaged with
    /// its 3 × 3 neighbours' on the same surface before the upsample: on or off [default: on].
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    birsm_near_denoise: Option<bool>,
    /// BIRSM bounces of indirect light, 1..=4: each bounce's light is reflected by the scene's
    /// surfaces and propagated again as the next one's source (needs directional transfer)
    /// [default: 1].
    #[arg(long)]
    bounces: Option<u32>,
    /// BIRSM indirect-light scale, 1 = physical (0..=100) [default: 1].
    #[arg(long)]
    birsm_intensity: Option<f32>,
    /// Shadow PCF radius in texels (0..=4) [default: 1].
    #[arg(long)]
    pcf_radius: Option<u32>,
    /// LPV cells per side of its grid (8..=128) [default: 32].
    #[arg(long)]
    lpv_resolution: Option<u32>,
    /// LPV propagation iterations (0..=128) [default: 8].
    #[arg(long)]
    lpv_iterations: Option<u32>,
    /// LPV fuzzy occlusion by the geometry volume (from the RSM and the camera's G-buffer).
    #[arg(long)]
    lpv_occlusion: bool,
    /// LPV without the damping of self-illumination.
    #[arg(long)]
    lpv_no_damping: bool,
    /// LPV indirect-light scale, 1 = physical (0..=100) [default: 1].
    #[arg(long)]
    lpv_intensity: Option<f32>,
    /// LPV grid reconstruction in the gather: trilinear (the paper's) or cubic (tricubic
    /// B-spline, no bands, 8× the texture reads) [default: trilinear].
    #[arg(long, value_parser = parse_setting::<VolumeFilter>)]
    lpv_filter: Option<VolumeFilter>,
}

#[derive(Args)]
struct CompareArgs {
    /// A built-in scene name, or a path: a .toml scene file, a .gltf/.glb/.obj model, or a folder
    /// [default: the view file's scene, else cornell].
    #[arg(long)]
    scene: Option<String>,
    /// Folder of the Mitsuba reference (direct.exr, full.exr, indirect.exr, reference.json)
    /// [default: references/<scene name>, or references/<scene name>-bounces<B> for birsm with
    /// --bounces B > 1].
    #[arg(long)]
    reference: Option<PathBuf>,
    /// Render at N × N samples per reference pixel and average them, as the reference's box
    /// filter averages over each pixel (1..=8).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=8))]
    supersample: u32,
    /// Also write side-by-side images (birsm | reference | error) into this folder.
    #[arg(long)]
    report: Option<PathBuf>,
    #[command(flatten)]
    settings: SettingsArgs,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum DebugView {
    Indirect,
    Slices,
    Volume,
    Lpv,
}

#[derive(Args)]
struct ExportArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Default samples per pixel (Mitsuba's `spp` parameter overrides it at render time).
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    spp: u32,
    /// Default path depth: 2 = direct light only, 3 = one bounce (`max_depth` overrides it).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=64))]
    max_depth: u32,
    /// Output folder (created).
    #[arg(long, short)]
    output: PathBuf,
}

/// A setting's value from its name (`technique`, `tonemap`, `preset`, …), with the library's
/// message for an unknown one.
fn parse_setting<T: std::str::FromStr<Err = birsm::Error>>(s: &str) -> Result<T, String> {
    s.parse().map_err(|e: birsm::Error| e.to_string().trim_start_matches("invalid settings: ").to_string())
}

fn parse_rgb(s: &str) -> Result<[f32; 3], String> {
    let parts: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>().map_err(|_| format!("'{p}' is not a number")))
        .collect::<Result<_, _>>()?;
    match parts[..] {
        [v] => Ok([v; 3]),
        [r, g, b] => Ok([r, g, b]),
        _ => Err(format!("expected one value or R,G,B, got {} values", parts.len())),
    }
}

fn main() -> ExitCode {
    // Single-threaded here: nothing else reads the environment yet.
    birsm::gpu::ensure_runtime_dir();
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind::*;
            if matches!(e.kind(), DisplayHelp | DisplayVersion | DisplayHelpOnMissingArgumentOrSubcommand) {
                let _ = e.print();
                return if e.kind() == DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One line: clap's first line names the argument and the problem.
            let rendered = e.render().to_string();
            let line = rendered.lines().find(|l| !l.trim().is_empty()).unwrap_or("error: bad arguments");
            eprintln!("{}", line.trim());
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            let no_adapter =
                e.chain().any(|c| c.downcast_ref::<birsm::Error>().is_some_and(|e| e.is_no_adapter()));
            ExitCode::from(if no_adapter { EXIT_NO_ADAPTER } else { 1 })
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => render(args),
        Command::Bench(args) => bench::run(args),
        Command::Soak(args) => soak::run(args),
        Command::Compare(args) => compare(args),
        Command::ExportMitsuba(args) => {
            let (scene, (width, height)) = args.scene.load(None)?;
            let options = birsm::export::mitsuba::MitsubaExport {
                width,
                height,
                spp: args.spp,
                max_depth: args.max_depth,
            };
            let path = birsm::export::mitsuba::export(&scene, &options, &args.output)?;
            println!(
                "wrote {} ({} meshes, {}×{}, unit {})",
                path.display(),
                scene.meshes.len(),
                width,
                height,
                scene.unit
            );
            Ok(())
        }
        Command::Scenes => {
            for (name, about, _) in birsm::scene::BUILTIN_SCENES {
                println!("{name:10} {about}");
            }
            Ok(())
        }
        Command::Info => {
            let gpu = GpuContext::new()?;
            print!("{}", gpu.describe());
            Ok(())
        }
    }
}

/// Writes one debug view next to `output` (`name-<view>.png`) and returns its path.
fn debug_image(frame: &Offscreen, view: DebugView, output: &std::path::Path) -> Result<PathBuf> {
    let stem = output.file_stem().and_then(|s| s.to_str()).unwrap_or("birsm");
    let view = match view {
        DebugView::Indirect => birsm::debug::DebugView::Indirect,
        DebugView::Slices => birsm::debug::DebugView::Slices,
        DebugView::Volume => birsm::debug::DebugView::Volume,
        DebugView::Lpv => birsm::debug::DebugView::Lpv,
    };
    let image = birsm::debug::debug_image(frame, view)?;
    let path = output.with_file_name(format!("{stem}-{}.png", view.name()));
    image.write_png(&path)?;
    Ok(path)
}

impl SettingsArgs {
    /// The view file, if one was given.
    fn view(&self) -> Result<Option<ViewFile>> {
        self.settings.as_deref().map(|p| ViewFile::load(p).context("reading --settings")).transpose()
    }

    /// The settings: the defaults (technique `birsm`) or the view file's, then the preset, then
    /// every flag given.
    fn to_settings(&self, view: Option<&ViewFile>) -> RenderSettings {
        let args = self;
        let mut settings = match view {
            Some(v) => v.settings.clone(),
            None => RenderSettings { technique: Technique::Birsm, ..RenderSettings::default() },
        };
        if let Some(preset) = args.preset {
            settings = settings.with_preset(preset);
        }
        let s = &mut settings;
        set(&mut s.technique, args.technique);
        set(&mut s.exposure, args.exposure);
        set(&mut s.tonemap, args.tonemap);
        set(&mut s.direct.ambient, args.ambient);
        set(&mut s.shadow.resolution, args.shadow_resolution);
        set(&mut s.shadow.pcf_radius, args.pcf_radius);
        set(&mut s.indirect_on, args.indirect_on);
        let r = &mut s.rsm;
        set(&mut r.resolution, args.rsm_resolution);
        set(&mut r.samples, args.rsm_samples);
        set(&mut r.radius, args.rsm_radius);
        r.brute_force |= args.rsm_brute_force;
        set(&mut r.interpolate, args.rsm_interpolate);
        let b = &mut s.birsm;
        set(&mut b.slices, args.slices);
        // Fewer slices than the transfers: light travels through all of them.
        b.transfers = args.transfers.unwrap_or(b.transfers.min(b.slices));
        set(&mut b.slice_resolution, args.slice_res);
        set(&mut b.injection, args.injection);
        set(&mut b.receiver, args.receiver);
        set(&mut b.filter, args.birsm_filter);
        set(&mut b.gather, args.birsm_gather);
        set(&mut b.directional, args.birsm_directional);
        set(&mut b.occlusion, args.birsm_occlusion);
        set(&mut b.rsm_block, args.birsm_rsm_block);
        set(&mut b.lookup_offset, args.birsm_lookup_offset);
        set(&mut b.own_slice, args.birsm_own_slice);
        set(&mut b.near_field, args.birsm_near_field);
        set(&mut b.near_samples, args.birsm_near_samples);
        set(&mut b.near_denoise, args.birsm_near_denoise);
        set(&mut b.bounces, args.bounces);
        set(&mut b.intensity, args.birsm_intensity);
        let l = &mut s.lpv;
        set(&mut l.resolution, args.lpv_resolution);
        set(&mut l.iterations, args.lpv_iterations);
        l.occlusion |= args.lpv_occlusion;
        l.damping &= !args.lpv_no_damping;
        set(&mut l.intensity, args.lpv_intensity);
        set(&mut l.filter, args.lpv_filter);
        settings
    }
}

/// `on` or `off`.
fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("'{s}' is neither on nor off")),
    }
}

/// Overrides `field` with `value` when the flag was given.
fn set<T>(field: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *field = v;
    }
}

/// Loads `--scene`, else the view file's scene, else the default, and applies the view file's
/// camera and light.
fn load_scene(scene: Option<&str>, view: Option<&ViewFile>) -> Result<Scene> {
    let name = scene.or(view.and_then(|v| v.scene.as_deref())).unwrap_or(birsm::scene::DEFAULT_SCENE);
    let mut scene = Scene::load(name)?;
    if let Some(v) = view {
        v.apply_to(&mut scene).context("applying --settings")?;
    }
    Ok(scene)
}

fn compare(args: CompareArgs) -> Result<()> {
    let view = args.settings.view()?;
    let scene = load_scene(args.scene.as_deref(), view.as_ref())?;
    let settings = args.settings.to_settings(view.as_ref());
    let bounces = if settings.technique == Technique::Birsm { settings.birsm.bounces } else { 1 };
    let dir = args.reference.clone().unwrap_or_else(|| {
        let name = if bounces > 1 { format!("{}-bounces{bounces}", scene.name) } else { scene.name.clone() };
        PathBuf::from("references").join(name)
    });
    let reference = birsm::compare::Reference::load(&dir).with_context(|| {
        format!(
            "loading the reference of '{}' from {} (make one with tools/reference)",
            scene.name,
            dir.display()
        )
    })?;
    let gpu = GpuContext::new()?;
    let (figures, images) = birsm::compare::compare(&gpu, &scene, &settings, &reference, args.supersample)?;
    if let Some(report) = &args.report {
        std::fs::create_dir_all(report).with_context(|| format!("creating {}", report.display()))?;
        let preset = match args.settings.preset {
            Some(Preset::Thesis) => "-thesis",
            _ => "",
        };
        let name = format!("{}-{}{preset}", scene.name, settings.technique);
        let (ours, theirs, flip) = &images.display;
        birsm::compare::side_by_side(&[ours, theirs, flip])
            .write_png(&report.join(format!("{name}-final.png")))?;
        // The indirect light alone, 4× brighter: birsm | reference | |difference|.
        let diff = birsm::HdrImage {
            width: images.indirect.width,
            height: images.indirect.height,
            pixels: images
                .indirect
                .pixels
                .iter()
                .zip(&reference.indirect.pixels)
                .map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs(), (a[2] - b[2]).abs(), 1.0])
                .collect(),
        };
        let bright = |img: &birsm::HdrImage| birsm::debug::tone_map(img, 4.0 * settings.exposure.exp2());
        birsm::compare::side_by_side(&[
            &bright(&images.indirect),
            &bright(&reference.indirect),
            &bright(&diff),
        ])
        .write_png(&report.join(format!("{name}-indirect.png")))?;
    }
    let json = serde_json::json!({
        "scene": scene.name,
        "technique": settings.technique.to_string(),
        "settings": settings,
        "reference": dir.display().to_string(),
        "reference_spp": reference.info.spp,
        "width": reference.info.width,
        "height": reference.info.height,
        "supersample": args.supersample,
        "figures": figures,
    });
    println!("{}", serde_json::to_string_pretty(&json)?);
    Ok(())
}

/// The image size from the flags, defaulting to the scene's film and keeping its aspect when
/// only one side is given.
fn image_size(scene: &Scene, width: Option<u32>, height: Option<u32>) -> (u32, u32) {
    let film = scene.film;
    let aspect = film.width as f64 / film.height as f64;
    match (width, height) {
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => (w, ((w as f64 / aspect).round() as u32).max(1)),
        (None, Some(h)) => (((h as f64 * aspect).round() as u32).max(1), h),
        (None, None) => (film.width, film.height),
    }
}

fn render(args: RenderArgs) -> Result<()> {
    let start = Instant::now();
    let view = args.settings.view()?;
    let (scene, size) = args.scene.load(view.as_ref())?;
    let settings = args.settings.to_settings(view.as_ref());
    let loaded =
        format!("{} triangles loaded in {:.2} s", scene.triangle_count(), start.elapsed().as_secs_f64());

    let gpu = GpuContext::new()?;
    let name = scene.name.clone();
    let technique = settings.technique;
    let mut frame = Offscreen::new(&gpu, scene, settings, size)?;
    frame.render()?;
    frame.read_display()?.write_png(&args.output).with_context(|| format!("rendering {name}"))?;
    if let Some(exr) = &args.exr {
        frame.read_linear()?.write_exr(exr)?;
    }
    let mut wrote = args.output.display().to_string();
    if let Some(exr) = &args.exr {
        wrote += &format!(" and {}", exr.display());
    }
    for view in &args.debug {
        let path = debug_image(&frame, *view, &args.output)?;
        wrote += &format!(", {}", path.display());
    }
    println!(
        "wrote {wrote} ({name}, {technique}, {}×{}; {loaded}) in {:.2} s on {} ({:?})",
        size.0,
        size.1,
        start.elapsed().as_secs_f64(),
        gpu.info.name,
        gpu.info.backend
    );
    Ok(())
}
