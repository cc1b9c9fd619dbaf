//! Slice bands on `cornell`'s back wall: the kink ratio (`birsm::compare::kink_ratio`) of the
//! indirect light's profiles down and across the window `CORNELL_BACK_WALL`, per technique and
//! volume filter, and an image of the window's indirect light side by side.
//!
//! `cargo run --release --example bands -- [SIZE] [OUT.png]` (default 1024, no image).

use birsm::compare::{kink_ratio, window_profiles, CORNELL_BACK_WALL};
use birsm::techniques::birsm::VolumeFilter;
use birsm::{GpuContext, HdrImage, Offscreen, RenderSettings, Scene, Technique};

fn crop(img: &HdrImage, window: (f32, f32, f32, f32)) -> HdrImage {
    let (w, h) = (img.width as f32, img.height as f32);
    let (x0, x1, y0, y1) =
        ((window.0 * w) as u32, (window.1 * w) as u32, (window.2 * h) as u32, (window.3 * h) as u32);
    let pixels = (y0..y1).flat_map(|y| (x0..x1).map(move |x| (x, y))).map(|(x, y)| img.get(x, y)).collect();
    HdrImage { width: x1 - x0, height: y1 - y0, pixels }
}

fn main() -> birsm::Result<()> {
    let mut args = std::env::args().skip(1);
    let size: u32 = args.next().map(|s| s.parse().expect("SIZE is a number")).unwrap_or(1024);
    let out = args.next();
    let gpu = GpuContext::new()?;
    let birsm = |filter| {
        let mut s = RenderSettings { technique: Technique::Birsm, ..Default::default() };
        s.birsm.filter = filter;
        s
    };
    let without = |directional, occlusion| {
        let mut s = birsm(VolumeFilter::Cubic);
        s.birsm.directional = directional;
        s.birsm.occlusion = occlusion;
        s
    };
    let rows = [
        ("birsm trilinear", birsm(VolumeFilter::Trilinear)),
        ("birsm cubic", birsm(VolumeFilter::Cubic)),
        ("birsm cubic, no occlusion", without(true, false)),
        ("birsm cubic, not directional", without(false, true)),
        ("birsm cubic, neither", without(false, false)),
        ("rsm", RenderSettings { technique: Technique::Rsm, ..Default::default() }),
        ("lpv trilinear", RenderSettings { technique: Technique::Lpv, ..Default::default() }),
        ("lpv cubic", {
            let mut s = RenderSettings { technique: Technique::Lpv, ..Default::default() };
            s.lpv.filter = VolumeFilter::Cubic;
            s
        }),
    ];
    let mut crops = Vec::new();
    println!(
        "cornell {size}², back wall window {CORNELL_BACK_WALL:?}: kink ratio down / across, mean indirect"
    );
    for (name, settings) in rows {
        let scene = Scene::builtin("cornell")?;
        let mut frame = Offscreen::new(&gpu, scene, settings, (size, size))?;
        frame.render()?;
        let indirect = frame.read_indirect()?;
        let (down, across) = window_profiles(&indirect, CORNELL_BACK_WALL);
        let mean = down.iter().sum::<f64>() / down.len() as f64 / 3.0;
        println!(
            "{name:16} {:6.2} / {:6.2}   {mean:.5}",
            kink_ratio(&down).unwrap_or(f64::NAN),
            kink_ratio(&across).unwrap_or(f64::NAN)
        );
        if name.starts_with("birsm") {
            crops.push(crop(&indirect, CORNELL_BACK_WALL));
        }
    }
    // The committed Mitsuba reference (its resolution, not SIZE).
    if let Ok(reference) = birsm::compare::Reference::load("references/cornell".as_ref()) {
        let (down, across) = window_profiles(&reference.indirect, CORNELL_BACK_WALL);
        println!(
            "{:16} {:6.2} / {:6.2}   ({}², {} spp: its noise bends the profile too)",
            "mitsuba",
            kink_ratio(&down).unwrap_or(f64::NAN),
            kink_ratio(&across).unwrap_or(f64::NAN),
            reference.indirect.width,
            reference.info.spp
        );
    }
    if let Some(path) = out {
        // Each crop scaled to its own maximum, so the bands show whatever the level.
        let images: Vec<_> = crops
            .iter()
            .map(|c| {
                let max = c.pixels.iter().flat_map(|p| p[..3].to_vec()).fold(1e-30f32, f32::max);
                birsm::debug::tone_map(c, 1.0 / max)
            })
            .collect();
        let refs: Vec<_> = images.iter().collect();
        birsm::compare::side_by_side(&refs).write_png(path.as_ref())?;
        println!("wrote {path} (trilinear | cubic)");
    }
    Ok(())
}
