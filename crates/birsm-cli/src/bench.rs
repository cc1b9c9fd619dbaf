//! `birsm bench`: the thesis' Table 6.1 side by side, per-pass GPU time, and how cost grows.
//!
//! All rows run in one process, on one device, same scene, camera and resolution, interleaved
//! frame by frame (A B C … A B C …) so a drifting machine hurts every row alike. The light turns
//! by ±0.1° every measured frame except in the static row, so the BIRSM cache cannot hide work.
//! Per-pass times come from GPU timestamps written between the passes where the adapter has
//! them (lavapipe does); otherwise only the CPU wall time per frame is reported.

use anyhow::{Context, Result};
use birsm::scene::Light;
use birsm::techniques::birsm::{BirsmSettings, GatherResolution, Preset, VolumeFilter};
use birsm::techniques::lpv::LpvSettings;
use birsm::{GpuContext, Offscreen, RenderSettings, Scene, Technique};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct BenchArgs {
    /// A built-in scene name, or a path: a .toml scene file, a .gltf/.glb/.obj model, or a folder.
    #[arg(long, default_value = birsm::scene::DEFAULT_SCENE)]
    scene: String,
    /// Image width [default: 1280, or 320 with --quick].
    #[arg(long)]
    width: Option<u32>,
    /// Image height [default: 720, or 180 with --quick].
    #[arg(long)]
    height: Option<u32>,
    /// Measured frames per row, after 2 warm-up frames [default: 20, or 2 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=10000))]
    frames: Option<u32>,
    /// A fast smoke run: small image, few frames, small sweep sizes.
    #[arg(long)]
    quick: bool,
    /// Write the results as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the results as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Write the markdown table (with the command and the machine) to this file.
    #[arg(long)]
    markdown: Option<PathBuf>,
    /// Chart of the rows' frame times, or of the sweep, as PNG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Instead of the rows: ms per frame of direct, rsm and birsm over slices (8/16/32/64),
    /// transfers (4/8/16/32) or resolution (256², 512², 1280×720, 1920×1080); or of direct,
    /// rsm, birsm (default) and lpv over lights (1/2/4/8 copies of the scene's first light,
    /// turned about the scene's vertical axis, all moving).
    #[arg(long, value_enum)]
    sweep: Option<Sweep>,
    /// Only these rows of the table (comma-separated names, e.g. `rsm,birsm-default`), or with
    /// --sweep only these of its techniques (`direct`, `rsm`, `birsm`, with lights `lpv`; the
    /// × RSM column needs `rsm`) [default: all].
    #[arg(long, value_delimiter = ',')]
    rows: Vec<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sweep {
    Slices,
    Transfers,
    Resolution,
    Lights,
}

/// `n` copies of the scene's first light for `--sweep lights`: copy k turned by 360°·k/n about
/// the vertical through the centre of `bounds` (position and aim), each with 1/n of its
/// strength, so the scene's total power stays the same.
fn spread_lights(first: Light, bounds: &birsm::scene::Aabb, n: u32) -> Vec<Light> {
    let c = bounds.center();
    (0..n)
        .map(|k| {
            let q = glam::Quat::from_rotation_y((360.0 * k as f32 / n as f32).to_radians());
            let around = |p: glam::Vec3| c + q * (p - c);
            let f = 1.0 / n as f32;
            match first {
                Light::Directional(mut d) => {
                    d.direction = q * d.direction;
                    d.irradiance *= f;
                    Light::Directional(d)
                }
                Light::Spot(mut s) => {
                    (s.position, s.direction, s.intensity) =
                        (around(s.position), q * s.direction, s.intensity * f);
                    Light::Spot(s)
                }
                Light::Point(mut p) => {
                    (p.position, p.intensity) = (around(p.position), p.intensity * f);
                    Light::Point(p)
                }
            }
        })
        .collect()
}

#[derive(Serialize)]
struct Adapter {
    name: String,
    backend: String,
    driver: String,
}

#[derive(Serialize, Clone)]
struct Row {
    name: String,
    technique: String,
    settings: RenderSettings,
    median_ms: f64,
    p95_ms: f64,
    fps: f64,
    ratio_vs_rsm: f64,
    /// Median over the frames of the technique's own passes' sum (every pass but
    /// [`SHARED_PASSES`]), ms; `None` without per-pass times.
    gi_ms: Option<f64>,
    /// Median GPU ms per pass (empty without timestamps); passes a row skips are absent.
    passes_ms: BTreeMap<String, f64>,
    /// Sweep parameter value, when sweeping.
    #[serde(skip_serializing_if = "Option::is_none")]
    sweep_value: Option<String>,
}

#[derive(Serialize)]
struct Report {
    adapter: Adapter,
    scene: String,
    width: u32,
    height: u32,
    frames: u32,
    timing: &'static str,
    mesa_shader_cache_warm: Option<bool>,
    command: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    sweep: Option<Sweep>,
    rows: Vec<Row>,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Whether Mesa's on-disk shader cache already has entries (a warm cache halves lavapipe's
/// pipeline creation); `None` when it is not a Mesa driver.
fn mesa_cache_warm(driver: &str) -> Option<bool> {
    if !driver.to_lowercase().contains("mesa") && !driver.to_lowercase().contains("llvmpipe") {
        return None;
    }
    let dir = std::env::var_os("MESA_SHADER_CACHE_DIR")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/mesa_shader_cache")))?;
    Some(std::fs::read_dir(dir).map(|mut d| d.next().is_some()).unwrap_or(false))
}

/// The rows of the thesis' table (and ours).
fn table_rows() -> Vec<(&'static str, RenderSettings, bool)> {
    let with = |technique| RenderSettings { technique, ..Default::default() };
    let birsm = |b: BirsmSettings| RenderSettings { birsm: b, ..with(Technique::Birsm) };
    // The thesis' method on our injection and kernel: no directional transfer, no occlusion,
    // read at the surface, transfers k = 1 … T only.
    let plain = BirsmSettings {
        directional: false,
        occlusion: false,
        lookup_offset: 0.0,
        own_slice: false,
        ..Default::default()
    };
    let thesis_t = BirsmSettings { transfers: 12, ..plain.clone() };
    vec![
        ("direct", with(Technique::Direct), true),
        ("rsm", with(Technique::Rsm), true),
        ("birsm", birsm(thesis_t.clone()), true),
        ("birsm-static", birsm(thesis_t), false),
        ("birsm-8", birsm(BirsmSettings { slices: 8, transfers: 8, ..plain.clone() }), true),
        ("birsm-thesis", with(Technique::Birsm).with_preset(Preset::Thesis), true),
        ("birsm-previous", birsm(BirsmSettings { transfers: 24, ..plain.clone() }), true),
        // The previous default as it gathered then: trilinear, at every pixel.
        (
            "birsm-previous-gather",
            birsm(BirsmSettings {
                transfers: 24,
                filter: VolumeFilter::Trilinear,
                gather: GatherResolution::Full,
                ..plain.clone()
            }),
            true,
        ),
        ("birsm-plain", birsm(plain.clone()), true),
        ("birsm-directional", birsm(BirsmSettings { occlusion: false, ..Default::default() }), true),
        ("birsm-occlusion", birsm(BirsmSettings { directional: false, ..Default::default() }), true),
        ("birsm-default", with(Technique::Birsm), true),
        ("birsm-default-static", with(Technique::Birsm), false),
        ("birsm-near", birsm(BirsmSettings { near_field: 2, ..Default::default() }), true),
        ("birsm-near-static", birsm(BirsmSettings { near_field: 2, ..Default::default() }), false),
        // The near field's cheap setting (docs/birsm.md "The near field from the RSM"): K = 1,
        // 16 samples.
        (
            "birsm-near-cheap",
            birsm(BirsmSettings { near_field: 1, near_samples: 16, ..Default::default() }),
            true,
        ),
        (
            "birsm-near-cheap-static",
            birsm(BirsmSettings { near_field: 1, near_samples: 16, ..Default::default() }),
            false,
        ),
        ("birsm-bounces2", birsm(BirsmSettings { bounces: 2, ..Default::default() }), true),
        ("birsm-bounces2-static", birsm(BirsmSettings { bounces: 2, ..Default::default() }), false),
        ("birsm-bounces3", birsm(BirsmSettings { bounces: 3, ..Default::default() }), true),
        ("birsm-bounces4", birsm(BirsmSettings { bounces: 4, ..Default::default() }), true),
        ("birsm-texels", birsm(BirsmSettings { rsm_block: 1, ..Default::default() }), true),
        ("birsm-full", birsm(BirsmSettings { gather: GatherResolution::Full, ..Default::default() }), true),
        (
            "birsm-trilinear",
            birsm(BirsmSettings { filter: VolumeFilter::Trilinear, ..Default::default() }),
            true,
        ),
        ("lpv", with(Technique::Lpv), true),
        (
            "lpv-occlusion",
            RenderSettings {
                lpv: LpvSettings { occlusion: true, ..Default::default() },
                ..with(Technique::Lpv)
            },
            true,
        ),
        ("lpv-static", with(Technique::Lpv), false),
        (
            "lpv-cubic",
            RenderSettings {
                lpv: LpvSettings { filter: VolumeFilter::Cubic, ..Default::default() },
                ..with(Technique::Lpv)
            },
            true,
        ),
    ]
}

struct Measured {
    wall: Vec<f64>,
    /// Per frame, the sum of the passes not in [`SHARED_PASSES`].
    gi: Vec<f64>,
    passes: BTreeMap<&'static str, Vec<f64>>,
}

/// Fisher–Yates shuffle of `items` by a xorshift generator seeded with `seed`: the same order
/// for the same seed in every run.
fn shuffle<T>(items: &mut [T], seed: u32) {
    let mut x = 0x9e37_79b9u32 ^ seed.wrapping_mul(0x85eb_ca6b);
    for i in (1..items.len()).rev() {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        items.swap(i, x as usize % (i + 1));
    }
}

/// Measures `rows` interleaved at `size`; returns rows in order.
fn measure(
    gpu: &GpuContext,
    scene: &Scene,
    rows: &[(String, RenderSettings, bool)],
    size: (u32, u32),
    frames: u32,
    progress: &indicatif::ProgressBar,
) -> Result<(Vec<Row>, bool)> {
    let mut state = Vec::new();
    let mut timestamps = true;
    let mut cpu_passes = false;
    for (name, settings, _) in rows {
        let mut o = Offscreen::new(gpu, scene.clone(), settings.clone(), size)
            .with_context(|| format!("setting up row {name}"))?;
        let mode = birsm::timing::TimingMode::best_for(&gpu.device, &gpu.info);
        timestamps &= o.renderer.set_timing(Some(mode)) && mode == birsm::timing::TimingMode::Gpu;
        cpu_passes |= mode == birsm::timing::TimingMode::CpuPerPass;
        state.push((o, Measured { wall: vec![], gi: vec![], passes: BTreeMap::new() }));
    }
    for i in 0..frames + 2 {
        // Each frame runs the rows in another order (a fixed shuffle per frame), so that no
        // row is always last or always follows the same one: the machine's speed after a long
        // row such as RSM's is not that after a short one, and runs on this machine have shown
        // one row slower in all its passes, passes that do not depend on its settings included.
        let mut order: Vec<_> = rows.iter().zip(state.iter_mut()).collect();
        shuffle(&mut order, i);
        for ((_, _, moving), (frame, m)) in order {
            if *moving {
                // Every light moves: the worst case for the per-light RSM cache.
                let (bounds, degrees) = (frame.scene.bounds(), if i % 2 == 0 { 0.1 } else { -0.1 });
                frame.scene.lights.iter_mut().for_each(|l| *l = l.turned(degrees, &bounds));
            }
            let start = Instant::now();
            frame.render()?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            if i >= 2 {
                m.wall.push(ms);
                if let Some(times) = frame.renderer.last_frame_pass_times()? {
                    // + 0.0: an empty sum is -0.0.
                    let own: f64 =
                        times.iter().filter(|(p, _)| !SHARED_PASSES.contains(p)).map(|(_, t)| t).sum();
                    m.gi.push(own + 0.0);
                    for (pass, t) in times {
                        m.passes.entry(pass).or_default().push(t);
                    }
                }
            }
            progress.inc(1);
        }
    }
    let mut out = Vec::new();
    for ((name, settings, _), (_, mut m)) in rows.iter().zip(state) {
        m.wall.sort_by(f64::total_cmp);
        let median = percentile(&m.wall, 0.5);
        m.gi.sort_by(f64::total_cmp);
        let gi_ms = (!m.gi.is_empty()).then(|| percentile(&m.gi, 0.5));
        let passes_ms = m
            .passes
            .iter_mut()
            .map(|(k, v)| {
                v.sort_by(f64::total_cmp);
                (k.to_string(), percentile(v, 0.5))
            })
            .collect();
        out.push(Row {
            name: name.clone(),
            technique: settings.technique.to_string(),
            settings: settings.clone(),
            median_ms: median,
            p95_ms: percentile(&m.wall, 0.95),
            fps: 1000.0 / median,
            ratio_vs_rsm: 0.0,
            gi_ms,
            passes_ms,
            sweep_value: None,
        });
    }
    let rsm = out.iter().find(|r| r.name == "rsm").map(|r| r.median_ms);
    for r in &mut out {
        r.ratio_vs_rsm = rsm.map(|rsm| rsm / r.median_ms).unwrap_or(f64::NAN);
    }
    let _ = cpu_passes;
    Ok((out, timestamps))
}

pub fn run(args: BenchArgs) -> Result<()> {
    let scene = Scene::load(&args.scene)?;
    let size = (
        args.width.unwrap_or(if args.quick { 320 } else { 1280 }),
        args.height.unwrap_or(if args.quick { 180 } else { 720 }),
    );
    let frames = args.frames.unwrap_or(if args.quick { 2 } else { 20 });
    let gpu = GpuContext::new()?;
    let warm = mesa_cache_warm(&format!("{} {}", gpu.info.driver, gpu.info.driver_info));
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let mut rows_out = Vec::new();
    let mut timestamps = true;
    match args.sweep {
        None => {
            let all = table_rows();
            if let Some(unknown) = args.rows.iter().find(|r| !all.iter().any(|(n, _, _)| n == r)) {
                let names: Vec<_> = all.iter().map(|(n, _, _)| *n).collect();
                anyhow::bail!("unknown bench row '{unknown}' (the rows are {})", names.join(", "));
            }
            let rows: Vec<_> = all
                .into_iter()
                .filter(|(n, _, _)| args.rows.is_empty() || args.rows.iter().any(|r| r == n))
                .map(|(n, s, m)| (n.to_string(), s, m))
                .collect();
            let bar = indicatif::ProgressBar::new(((frames + 2) as usize * rows.len()) as u64);
            let (r, t) = measure(&gpu, &scene, &rows, size, frames, &bar)?;
            bar.finish_and_clear();
            rows_out = r;
            timestamps = t;
        }
        Some(sweep) => {
            let values: Vec<(String, Option<u32>, (u32, u32))> = match sweep {
                Sweep::Slices => [8, 16, 32, 64].iter().map(|n| (n.to_string(), Some(*n), size)).collect(),
                Sweep::Transfers => [4, 8, 16, 32].iter().map(|n| (n.to_string(), Some(*n), size)).collect(),
                Sweep::Lights => {
                    let counts: &[u32] = if args.quick { &[1, 2] } else { &[1, 2, 4, 8] };
                    counts.iter().map(|n| (n.to_string(), Some(*n), size)).collect()
                }
                Sweep::Resolution => {
                    let sizes: &[(u32, u32)] = if args.quick {
                        &[(64, 64), (128, 128)]
                    } else {
                        &[(256, 256), (512, 512), (1280, 720), (1920, 1080)]
                    };
                    sizes.iter().map(|s| (format!("{}x{}", s.0, s.1), None, *s)).collect()
                }
            };
            let swept: &[&str] = if sweep == Sweep::Lights {
                &["direct", "rsm", "birsm", "lpv"]
            } else {
                &["direct", "rsm", "birsm"]
            };
            if let Some(unknown) = args.rows.iter().find(|r| !swept.contains(&r.as_str())) {
                anyhow::bail!("unknown row '{unknown}' for this sweep (its rows are {})", swept.join(", "));
            }
            let techniques =
                swept.iter().filter(|n| args.rows.is_empty() || args.rows.iter().any(|r| r == *n)).count()
                    as u32;
            let bar = indicatif::ProgressBar::new(((frames + 2) * techniques) as u64 * values.len() as u64);
            let mut batches = Vec::new();
            for (label, n, at) in values {
                let mut swept = scene.clone();
                let mut b = BirsmSettings::default();
                match (sweep, n) {
                    (Sweep::Slices, Some(n)) => {
                        b.slices = n;
                        b.transfers = n.min(12);
                    }
                    (Sweep::Transfers, Some(n)) => b.transfers = n,
                    // Lights: the default BIRSM (the one a user gets), the scene's first light
                    // spread n times.
                    (Sweep::Lights, Some(n)) => {
                        swept.lights = spread_lights(scene.lights[0], &scene.bounds(), n)
                    }
                    _ => b.transfers = 12,
                }
                let mut rows = vec![
                    (
                        "direct".to_string(),
                        RenderSettings { technique: Technique::Direct, ..Default::default() },
                        true,
                    ),
                    (
                        "rsm".to_string(),
                        RenderSettings { technique: Technique::Rsm, ..Default::default() },
                        true,
                    ),
                    (
                        "birsm".to_string(),
                        RenderSettings { technique: Technique::Birsm, birsm: b, ..Default::default() },
                        true,
                    ),
                ];
                if sweep == Sweep::Lights {
                    let lpv = RenderSettings { technique: Technique::Lpv, ..Default::default() };
                    rows.push(("lpv".to_string(), lpv, true));
                }
                rows.retain(|(name, _, _)| args.rows.is_empty() || args.rows.contains(name));
                batches.push((label, swept, rows, at));
            }
            // Slices and transfers change only BIRSM's settings: all their rows run interleaved
            // in one measurement, so that every value sees the same phases of a machine whose
            // speed drifts (by up to 2× within minutes on the 2-core development machine). The
            // lights and sizes change the scene or the frame: one measurement per value.
            if matches!(sweep, Sweep::Slices | Sweep::Transfers) {
                let labels: Vec<String> =
                    batches.iter().flat_map(|(l, _, rows, _)| rows.iter().map(move |_| l.clone())).collect();
                let rows: Vec<_> = batches.iter().flat_map(|(_, _, rows, _)| rows.iter().cloned()).collect();
                let (mut r, t) = measure(&gpu, &scene, &rows, size, frames, &bar)?;
                timestamps &= t;
                for (row, label) in r.iter_mut().zip(labels) {
                    row.sweep_value = Some(label);
                }
                // Each value's ratios against its own rsm row.
                let rsm: Vec<_> = r
                    .iter()
                    .filter(|x| x.name == "rsm")
                    .map(|x| (x.sweep_value.clone(), x.median_ms))
                    .collect();
                for row in &mut r {
                    let own = rsm.iter().find(|(v, _)| *v == row.sweep_value).map(|(_, ms)| *ms);
                    row.ratio_vs_rsm = own.map(|ms| ms / row.median_ms).unwrap_or(f64::NAN);
                }
                rows_out.extend(r);
            } else {
                for (label, swept, rows, at) in batches {
                    let (mut r, t) = measure(&gpu, &swept, &rows, at, frames, &bar)?;
                    timestamps &= t;
                    for row in &mut r {
                        row.sweep_value = Some(label.clone());
                    }
                    rows_out.extend(r);
                }
            }
            bar.finish_and_clear();
        }
    }
    let report = Report {
        adapter: Adapter {
            name: gpu.info.name.clone(),
            backend: format!("{:?}", gpu.info.backend),
            driver: format!("{} {}", gpu.info.driver, gpu.info.driver_info).trim().to_string(),
        },
        scene: scene.name.clone(),
        width: size.0,
        height: size.1,
        frames,
        timing: if timestamps {
            "GPU timestamps per pass; CPU wall time per frame"
        } else {
            "per pass: each pass submitted alone and waited for, CPU clock (a CPU adapter, where that is exact, or no timestamps); per frame: CPU wall time of the frame so split"
        },
        mesa_shader_cache_warm: warm,
        command,
        sweep: args.sweep,
        rows: rows_out,
    };
    let markdown = markdown(&report);
    println!("{markdown}");
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&report)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.csv {
        std::fs::write(path, csv(&report)).with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.markdown {
        std::fs::write(path, &markdown).with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.plot {
        plot(&report, path).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

const PASSES: [&str; 16] = birsm::renderer::PASS_NAMES;

/// The passes every technique's frame has alike (the light views' shadow map or RSM, the
/// G-buffer, direct lighting, the composite): the rest are the GI technique's own, summed per
/// frame as a row's "GI ms", which compares techniques without the noise of the passes they
/// share.
const SHARED_PASSES: [&str; 5] = ["shadow", "rsm", "gbuffer", "lighting", "composite"];

fn markdown(r: &Report) -> String {
    let mut s = format!(
        "# birsm bench\n\n`{}`\n\nAdapter: {} ({}, {}). Scene `{}`, {}×{}, {} measured frames per row after 2 \
         warm-up, rows interleaved (in a shuffled order each frame), light turning ±0.1° per frame except the `-static` rows. Timing: {}. Mesa \
         shader cache warm: {}.\n\n",
        r.command,
        r.adapter.name,
        r.adapter.backend,
        r.adapter.driver,
        r.scene,
        r.width,
        r.height,
        r.frames,
        r.timing,
        r.mesa_shader_cache_warm.map(|w| if w { "yes" } else { "no" }).unwrap_or("n/a")
    );
    let passes: Vec<&str> =
        PASSES.iter().copied().filter(|p| r.rows.iter().any(|row| row.passes_ms.contains_key(*p))).collect();
    s += "| row | ";
    if r.sweep.is_some() {
        s += "value | ";
    }
    s += "median ms | p95 ms | FPS | × RSM | GI ms |";
    for p in &passes {
        s += &format!(" {p} |");
    }
    s += "\n|---|";
    s += &"---|".repeat(5 + passes.len() + r.sweep.is_some() as usize);
    s += "\n";
    for row in &r.rows {
        s += &format!("| {} | ", row.name);
        if let Some(v) = &row.sweep_value {
            s += &format!("{v} | ");
        }
        // No rsm row (`--rows` without it): no ratio.
        let ratio =
            if row.ratio_vs_rsm.is_finite() { format!("{:.2}", row.ratio_vs_rsm) } else { "–".into() };
        let gi = row.gi_ms.map(|t| format!("{t:.1}")).unwrap_or("–".into());
        s += &format!("{:.1} | {:.1} | {:.2} | {ratio} | {gi} |", row.median_ms, row.p95_ms, row.fps);
        for p in &passes {
            s += &row.passes_ms.get(*p).map(|t| format!(" {t:.1} |")).unwrap_or(" – |".into());
        }
        s += "\n";
    }
    s
}

fn csv(r: &Report) -> String {
    let mut s = String::from("name,technique,sweep_value,median_ms,p95_ms,fps,ratio_vs_rsm,gi_ms");
    for p in PASSES {
        s += &format!(",{p}_ms");
    }
    s += "\n";
    for row in &r.rows {
        s += &format!(
            "{},{},{},{:.4},{:.4},{:.4},{:.4},{}",
            row.name,
            row.technique,
            row.sweep_value.clone().unwrap_or_default(),
            row.median_ms,
            row.p95_ms,
            row.fps,
            row.ratio_vs_rsm,
            row.gi_ms.map(|t| format!("{t:.4}")).unwrap_or_default()
        );
        for p in PASSES {
            s += &row.passes_ms.get(p).map(|t| format!(",{t:.4}")).unwrap_or(",".into());
        }
        s += "\n";
    }
    s
}

/// A font for the chart's labels, from the usual system folders.
fn font() -> Result<&'static [u8]> {
    for path in [
        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/TTF/DejaVuSans.ttf",
        "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
        "/System/Library/Fonts/Supplemental/Arial.ttf",
        "C:\\Windows\\Fonts\\arial.ttf",
    ] {
        if let Ok(bytes) = std::fs::read(path) {
            return Ok(Box::leak(bytes.into_boxed_slice()));
        }
    }
    anyhow::bail!("no TrueType font found for the chart's labels (install fonts-dejavu-core)")
}

fn plot(r: &Report, path: &std::path::Path) -> Result<()> {
    use plotters::prelude::*;
    plotters::style::register_font("sans-serif", FontStyle::Normal, font()?)
        .map_err(|_| anyhow::anyhow!("the chart font could not be loaded"))?;
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    match r.sweep {
        None => {
            let max = r.rows.iter().map(|row| row.median_ms).fold(1.0, f64::max) * 1.1;
            let mut chart = ChartBuilder::on(&root)
                .caption(format!("ms per frame, {} {}×{}", r.scene, r.width, r.height), ("sans-serif", 22))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d((0..r.rows.len()).into_segmented(), 0.0..max)?;
            let names: Vec<String> = r.rows.iter().map(|row| row.name.clone()).collect();
            chart
                .configure_mesh()
                .x_label_formatter(&|x| match x {
                    SegmentValue::CenterOf(i) => names.get(*i).cloned().unwrap_or_default(),
                    _ => String::new(),
                })
                .y_desc("ms")
                .draw()?;
            chart.draw_series(r.rows.iter().enumerate().map(|(i, row)| {
                Rectangle::new(
                    [(SegmentValue::Exact(i), 0.0), (SegmentValue::Exact(i + 1), row.median_ms)],
                    BLUE.mix(0.6).filled(),
                )
            }))?;
        }
        Some(_) => {
            let values: Vec<String> = {
                let mut v: Vec<String> = vec![];
                for row in &r.rows {
                    let x = row.sweep_value.clone().unwrap_or_default();
                    if !v.contains(&x) {
                        v.push(x);
                    }
                }
                v
            };
            // A log scale: the rows differ by orders of magnitude (RSM against the rest).
            let max = r.rows.iter().map(|row| row.median_ms).fold(1.0, f64::max) * 1.5;
            let min = r.rows.iter().map(|row| row.median_ms).fold(max, f64::min).max(0.1) / 1.5;
            let over =
                r.sweep.and_then(|s| serde_json::to_value(s).ok()).and_then(|v| v.as_str().map(String::from));
            let mut chart = ChartBuilder::on(&root)
                .caption(
                    format!(
                        "ms per frame over {}, {} {}×{}",
                        over.unwrap_or_default(),
                        r.scene,
                        r.width,
                        r.height
                    ),
                    ("sans-serif", 22),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0..values.len().max(2) - 1, (min..max).log_scale())?;
            chart
                .configure_mesh()
                .x_labels(values.len())
                .x_label_formatter(&|x| values.get(*x).cloned().unwrap_or_default())
                .y_desc("ms")
                .draw()?;
            for (name, color) in [("direct", BLACK), ("rsm", RED), ("birsm", BLUE), ("lpv", GREEN)] {
                let points: Vec<(usize, f64)> = r
                    .rows
                    .iter()
                    .filter(|row| row.name == name)
                    .map(|row| {
                        (
                            values.iter().position(|v| Some(v) == row.sweep_value.as_ref()).unwrap_or(0),
                            row.median_ms,
                        )
                    })
                    .collect();
                if points.is_empty() {
                    continue;
                }
                chart
                    .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))?
                    .label(name)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                chart.draw_series(points.iter().map(|p| Circle::new(*p, 4, color.filled())))?;
            }
            chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        }
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::shuffle;

    #[test]
    fn every_frame_shuffles_the_rows_alike_in_every_run() {
        let order = |seed| {
            let mut rows: Vec<u32> = (0..12).collect();
            shuffle(&mut rows, seed);
            rows
        };
        let mut sorted = order(3);
        sorted.sort();
        assert_eq!(sorted, (0..12).collect::<Vec<_>>(), "a permutation");
        assert_eq!(order(3), order(3), "the same order for the same frame");
        // The last row differs between frames.
        let last: std::collections::HashSet<u32> = (0..7).map(|i| *order(i).last().unwrap()).collect();
        assert!(last.len() >= 4, "{last:?}");
    }
}
