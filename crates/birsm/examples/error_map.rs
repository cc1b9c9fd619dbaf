//! Where a technique's indirect light differs from the committed Mitsuba reference: the ratio of
//! its mean indirect radiance to the reference's, overall and per block of an 8 × 8 grid over
//! the image (rows top to bottom), with the indirect relative RMSE.
//!
//! `cargo run --release --example error_map -- SCENE [key=value …]` (SCENE a built-in name or
//! a scene file), keys `technique`,
//! `directional`, `occlusion` (on|off), `transfers`, `slices`, `near` (the near field's K), `samples` (its samples), `denoise` (on|off: its denoise), `supersample` (N × N samples a pixel, default 1),
//! `rsm` (RSM resolution), `brute` (on|off: RSM brute force), `filter`, `receiver`,
//! e.g. `error_map -- room directional=off occlusion=off`. The reference is
//! `references/<the scene's name>`.

use birsm::compare::{compare, Reference};
use birsm::{GpuContext, RenderSettings, Scene};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let scene_name = args.next().unwrap_or_else(|| "cornell".into());
    let mut s = RenderSettings { technique: birsm::Technique::Birsm, ..Default::default() };
    let mut supersample = 1;
    for arg in args {
        let (key, value) = arg.split_once('=').ok_or_else(|| format!("'{arg}' is not key=value"))?;
        let on = || match value {
            "on" => Ok(true),
            "off" => Ok(false),
            _ => Err(format!("{key}: '{value}' is neither on nor off")),
        };
        match key {
            "technique" => s.technique = value.parse()?,
            "directional" => s.birsm.directional = on()?,
            "occlusion" => s.birsm.occlusion = on()?,
            "transfers" => s.birsm.transfers = value.parse()?,
            "slices" => s.birsm.slices = value.parse()?,
            "near" => s.birsm.near_field = value.parse()?,
            "samples" => s.birsm.near_samples = value.parse()?,
            "denoise" => s.birsm.near_denoise = on()?,
            "supersample" => supersample = value.parse()?,
            "rsm" => s.rsm.resolution = value.parse()?,
            "brute" => s.rsm.brute_force = on()?,
            "filter" => s.birsm.filter = value.parse()?,
            "receiver" => s.birsm.receiver = serde_json::from_value(serde_json::Value::String(value.into()))?,
            _ => return Err(format!("unknown key '{key}'").into()),
        }
    }
    let gpu = GpuContext::new()?;
    let scene = Scene::load(&scene_name)?;
    let reference = Reference::load(&Path::new("references").join(&scene.name))?;
    let (figures, images) = compare(&gpu, &scene, &s, &reference, supersample)?;
    let (ours, theirs) = (&images.indirect, &reference.indirect);
    let (w, h) = (ours.width as usize, ours.height as usize);
    let sum = |img: &birsm::HdrImage, x0: usize, x1: usize, y0: usize, y1: usize| {
        let mut total = 0.0f64;
        for y in y0..y1 {
            for x in x0..x1 {
                let p = img.get(x as u32, y as u32);
                total += (p[0] + p[1] + p[2]) as f64;
            }
        }
        total
    };
    println!(
        "{scene_name}: indirect rel. RMSE {:.3}, shadowed {:.3}, FLIP {:.4}; mean indirect / reference {:.3}",
        figures.indirect_rel_rmse,
        figures.indirect_rel_rmse_shadowed,
        figures.final_flip,
        sum(ours, 0, w, 0, h) / sum(theirs, 0, w, 0, h)
    );
    let sq = |x0: usize, x1: usize, y0: usize, y1: usize| {
        let mut total = 0.0f64;
        for y in y0..y1 {
            for x in x0..x1 {
                let (a, b) = (ours.get(x as u32, y as u32), theirs.get(x as u32, y as u32));
                total += (0..3).map(|c| ((a[c] - b[c]) as f64).powi(2)).sum::<f64>();
            }
        }
        total
    };
    let grid = 8;
    println!("per block: ours / reference (reference's share of the total ‰) [share of the squared error ‰]");
    let total = sum(theirs, 0, w, 0, h);
    for by in 0..grid {
        let mut line = String::new();
        for bx in 0..grid {
            let (x0, x1, y0, y1) = (bx * w / grid, (bx + 1) * w / grid, by * h / grid, (by + 1) * h / grid);
            let r = sum(theirs, x0, x1, y0, y1);
            line += &format!(
                "{:5.2}({:3.0})[{:3.0}] ",
                sum(ours, x0, x1, y0, y1) / r.max(1e-12),
                1000.0 * r / total,
                1000.0 * sq(x0, x1, y0, y1) / sq(0, w, 0, h)
            );
        }
        println!("{line}");
    }
    let mut worst: Vec<(f64, usize, usize)> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| (sq(x, x + 1, y, y + 1), x, y))
        .collect();
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    let total_sq = sq(0, w, 0, h);
    let five: Vec<String> = worst
        .iter()
        .take(5)
        .map(|&(e, x, y)| {
            let (a, b) = (ours.get(x as u32, y as u32), theirs.get(x as u32, y as u32));
            format!(
                "({x}, {y}) {:.0}‰ ours {:.3} reference {:.3}",
                1000.0 * e / total_sq,
                a[0] + a[1] + a[2],
                b[0] + b[1] + b[2]
            )
        })
        .collect();
    println!("worst pixels (share of the squared error): {}", five.join("; "));
    Ok(())
}
