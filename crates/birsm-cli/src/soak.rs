//! `birsm soak`: render with a moving light for minutes and watch what the process holds.
//!
//! What a user runs to check a machine, a driver or a build for leaks: every `--every` seconds
//! it prints the frame count, resident memory and the device's live objects
//! ([`birsm::memory::LiveObjects`]); at the end the first reading after warm-up (minute 1, or the
//! first report when the run is shorter), the last one, and what changed between them. Exit
//! status 1 when `--max-growth` is given and resident memory grew by more than that, or when
//! live objects changed after warm-up.

use anyhow::{bail, Context, Result};
use birsm::memory::{resident_bytes, LiveObjects};
use birsm::scene::Light;
use birsm::view::ViewFile;
use birsm::{GpuContext, Offscreen, RenderSettings, Technique};
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct SoakArgs {
    /// How long to render, in minutes (fractions allowed, up to a day).
    #[arg(long, default_value_t = 10.0)]
    minutes: f64,
    /// Stop after this many frames instead (whichever comes first).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    frames: Option<u64>,
    /// GI technique [default: birsm, or the view file's].
    #[arg(long, value_parser = super::parse_setting::<Technique>)]
    technique: Option<Technique>,
    /// A built-in scene name, or a path: a .toml scene file, a .gltf/.glb/.obj model, or a folder
    /// [default: the view file's scene, else cornell].
    #[arg(long)]
    scene: Option<String>,
    /// A view file (as `birsm-viewer` saves it): its settings, camera and light.
    #[arg(long)]
    settings: Option<std::path::PathBuf>,
    /// Image width.
    #[arg(long, default_value_t = 320, value_parser = clap::value_parser!(u32).range(1..=birsm::settings::MAX_IMAGE_SIDE as i64))]
    width: u32,
    /// Image height.
    #[arg(long, default_value_t = 180, value_parser = clap::value_parser!(u32).range(1..=birsm::settings::MAX_IMAGE_SIDE as i64))]
    height: u32,
    /// Seconds between reports.
    #[arg(long, default_value_t = 30.0)]
    every: f64,
    /// Degrees the light turns about the vertical per frame (0 = still: the static-light cache
    /// then skips the light-dependent passes).
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    turn: f32,
    /// Time every pass each frame, as `birsm bench` does (exercises the timing path too).
    #[arg(long)]
    timing: bool,
    /// Fail (exit 1) when resident memory at the end exceeds that after warm-up by more than
    /// this many percent.
    #[arg(long)]
    max_growth: Option<f64>,
}

/// Turns a sun about the vertical, or swings a spot's aim, by `degrees` per call.
fn turn(light: &mut Light, degrees: f32, frame: u64) {
    match light {
        Light::Directional(d) => {
            d.direction = glam::Quat::from_rotation_y(degrees.to_radians()) * d.direction
        }
        Light::Spot(s) => {
            // Back and forth over ±10° so the spot keeps lighting the scene.
            let phase = (frame as f32 * degrees).rem_euclid(40.0);
            let sign = if phase < 20.0 { 1.0 } else { -1.0 };
            s.direction = glam::Quat::from_rotation_y(sign * degrees.to_radians()) * s.direction;
        }
        Light::Point(p) => {
            // Back and forth along x by a millimetre-scale step (its own units).
            let phase = (frame as f32 * degrees).rem_euclid(40.0);
            p.position.x += if phase < 20.0 { degrees } else { -degrees };
        }
    }
}

struct Reading {
    seconds: f64,
    frames: u64,
    resident: Option<u64>,
    objects: LiveObjects,
}

fn mb(bytes: Option<u64>) -> String {
    bytes.map(|b| format!("{:.1} MB", b as f64 / 1e6)).unwrap_or_else(|| "n/a".into())
}

fn print(r: &Reading) {
    println!(
        "soak: {:7.1} s  frame {:6}  resident {:>10}  {}",
        r.seconds,
        r.frames,
        mb(r.resident),
        r.objects.summary()
    );
}

pub fn run(args: SoakArgs) -> Result<()> {
    if !(args.minutes > 0.0 && args.minutes <= 1440.0) {
        bail!("--minutes must be in (0, 1440], got {}", args.minutes);
    }
    if !(args.every > 0.0 && args.every.is_finite()) {
        bail!("--every must be a positive number of seconds, got {}", args.every);
    }
    if !args.turn.is_finite() || args.turn.abs() > 90.0 {
        bail!("--turn must be in [-90, 90] degrees per frame, got {}", args.turn);
    }
    let view = args.settings.as_deref().map(ViewFile::load).transpose().context("reading --settings")?;
    let scene = super::load_scene(args.scene.as_deref(), view.as_ref())?;
    let mut settings = match &view {
        Some(v) => v.settings.clone(),
        None => RenderSettings { technique: Technique::Birsm, ..Default::default() },
    };
    if let Some(t) = args.technique {
        settings.technique = t;
    }
    let technique = settings.technique;
    let gpu = GpuContext::new()?;
    let mut frame = Offscreen::new(&gpu, scene, settings, (args.width, args.height))?;
    if args.timing {
        let mode = birsm::timing::TimingMode::best_for(&gpu.device, &gpu.info);
        frame.renderer.set_timing(Some(mode));
    }
    let objects = LiveObjects::of(&gpu.device);
    if !objects.counted() {
        bail!("this build does not count wgpu objects (wgpu's `counters` feature is off)");
    }
    println!(
        "soak: {} on {} ({}×{}), {} for {} min, light turning {}°/frame, on {} ({:?})",
        technique,
        frame.scene.name,
        args.width,
        args.height,
        if args.timing { "timed per pass" } else { "untimed" },
        args.minutes,
        args.turn,
        gpu.info.name,
        gpu.info.backend
    );
    let total = Duration::from_secs_f64(args.minutes * 60.0);
    let every = Duration::from_secs_f64(args.every);
    // Warm-up: a minute, a tenth of a shorter run, or a fifth of --frames.
    let warm_up = Duration::from_secs_f64((args.minutes * 6.0).min(60.0));
    let start = Instant::now();
    let mut next_report = Duration::ZERO;
    let mut frames = 0u64;
    let mut first: Option<Reading> = None;
    let reading = |frames: u64| Reading {
        seconds: start.elapsed().as_secs_f64(),
        frames,
        resident: resident_bytes(),
        objects: LiveObjects::of(&gpu.device),
    };
    loop {
        let elapsed = start.elapsed();
        if elapsed >= total || args.frames.is_some_and(|f| frames >= f) {
            break;
        }
        frame.scene.lights.iter_mut().for_each(|l| turn(l, args.turn, frames));
        frame.render().context("rendering")?;
        if args.timing {
            frame.renderer.last_frame_pass_times()?;
        }
        frames += 1;
        let elapsed = start.elapsed();
        let warmed = elapsed >= warm_up || args.frames.is_some_and(|f| frames >= (f / 5).max(1));
        if first.is_none() && warmed {
            let r = reading(frames);
            print(&r);
            first = Some(r);
            next_report = elapsed + every;
        } else if elapsed >= next_report {
            print(&reading(frames));
            next_report = elapsed + every;
        }
    }
    let last = reading(frames);
    print(&last);
    let Some(first) = first else {
        bail!("the run ended during warm-up ({frames} frames): give more --minutes or --frames");
    };
    let changed = first.objects.differences(&last.objects);
    let growth = match (first.resident, last.resident) {
        (Some(a), Some(b)) => Some((b as f64 / a as f64 - 1.0) * 100.0),
        _ => None,
    };
    println!(
        "soak: {frames} frames in {:.1} s ({:.1} fps); resident {} at {:.0} s → {} at {:.0} s ({}); live objects {}",
        last.seconds,
        frames as f64 / last.seconds.max(1e-9),
        mb(first.resident),
        first.seconds,
        mb(last.resident),
        last.seconds,
        growth.map(|g| format!("{g:+.1} %")).unwrap_or_else(|| "n/a".into()),
        if changed.is_empty() { "unchanged".to_string() } else { format!("changed: {changed}") }
    );
    if !changed.is_empty() {
        bail!("live wgpu objects changed after warm-up: {changed}");
    }
    if let (Some(limit), Some(g)) = (args.max_growth, growth) {
        if g > limit {
            bail!("resident memory grew {g:.1} % after warm-up (limit {limit} %)");
        }
    }
    Ok(())
}
