//! Wall-clock time per frame of each technique, measured in one process on one device, frames
//! interleaved (A B C … A B C …) so that a drifting machine hurts every row alike. The light
//! turns by 0.1° every frame, except in the static row, so the BIRSM cache cannot hide work.
//! The thesis' Table 6.1 on this machine; a precursor of `birsm bench` (which adds per-pass GPU
//! timestamps). Each frame is waited for before the next.
//!
//! `cargo run --release --example frame_times -- [scene] [frames] [WxH ...]`

use birsm::scene::Light;
use birsm::techniques::birsm::{BirsmSettings, Preset};
use birsm::{GpuContext, Offscreen, RenderSettings, Scene, Technique};
use std::time::Instant;

fn turn(light: &mut Light, degrees: f32) {
    let q = glam::Quat::from_rotation_y(degrees.to_radians());
    match light {
        Light::Directional(d) => d.direction = q * d.direction,
        Light::Spot(s) => s.direction = q * s.direction,
    }
}

fn main() -> Result<(), birsm::Error> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(args.get(1).map(String::as_str).unwrap_or("cornell"))?;
    let frames: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
    let sizes: Vec<(u32, u32)> = if args.len() > 3 {
        args[3..]
            .iter()
            .filter_map(|s| s.split_once('x').and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?))))
            .collect()
    } else {
        vec![(512, 512), (1280, 720)]
    };
    let gpu = GpuContext::new()?;
    println!(
        "{} ({:?}), scene {}, {frames} frames after 2 warm-up",
        gpu.info.name, gpu.info.backend, scene.name
    );
    let with = |technique| RenderSettings { technique, ..Default::default() };
    let birsm_thesis_t = RenderSettings {
        birsm: BirsmSettings { transfers: 12, ..Default::default() },
        ..with(Technique::Birsm)
    };
    let rows: Vec<(&str, RenderSettings, bool)> = vec![
        ("direct", with(Technique::Direct), true),
        ("rsm (400 samples)", with(Technique::Rsm), true),
        ("birsm default (32 slices, 32 transfers, direction, occlusion)", with(Technique::Birsm), true),
        ("birsm (32 slices, 12 transfers)", birsm_thesis_t.clone(), true),
        ("birsm static light (cache)", with(Technique::Birsm), false),
        (
            "birsm 8 slices",
            RenderSettings {
                birsm: BirsmSettings { slices: 8, transfers: 8, ..Default::default() },
                ..with(Technique::Birsm)
            },
            true,
        ),
        ("birsm thesis preset", with(Technique::Birsm).with_preset(Preset::Thesis), true),
    ];
    for size in sizes {
        println!("\n{}×{}\n| row | median ms | FPS | ratio vs rsm |\n|---|---|---|---|", size.0, size.1);
        let mut state: Vec<(&str, Offscreen, bool, Vec<f64>)> = rows
            .iter()
            .map(|(name, settings, moving)| {
                Offscreen::new(&gpu, scene.clone(), settings.clone(), size)
                    .map(|o| (*name, o, *moving, Vec::new()))
            })
            .collect::<Result<_, _>>()?;
        for i in 0..frames + 2 {
            for (_, frame, moving, times) in state.iter_mut() {
                if *moving {
                    turn(&mut frame.scene.light, if i % 2 == 0 { 0.1 } else { -0.1 });
                }
                let start = Instant::now();
                frame.render()?;
                if i >= 2 {
                    times.push(start.elapsed().as_secs_f64() * 1e3);
                }
            }
        }
        let median = |t: &mut Vec<f64>| {
            t.sort_by(f64::total_cmp);
            t[t.len() / 2]
        };
        let mut medians: Vec<(&str, f64)> = state.iter_mut().map(|(n, _, _, t)| (*n, median(t))).collect();
        let rsm = medians.iter().find(|(n, _)| n.starts_with("rsm")).map(|m| m.1).unwrap_or(1.0);
        for (name, ms) in medians.drain(..) {
            println!("| {name} | {ms:.1} | {:.2} | {:.2}× |", 1000.0 / ms, rsm / ms);
        }
    }
    Ok(())
}
