//! Slice bands on `cornell`'s back wall: the kink ratio (`birsm::compare::kink_ratio`) of the
//! indirect light's profiles down and across the window `CORNELL_BACK_WALL`, per technique and
//! volume filter, and an image of the window's indirect light before (the thesis' trilinear
//! reads at every pixel) and after (the default: cubic, half resolution), side by side, each
//! stretched from its own minimum to its maximum so that the bands show.
//!
//! `cargo run --release --example bands -- [SIZE] [OUT.png]` (default 1024, no image).

use birsm::compare::{kink_ratio, window_profiles, CORNELL_BACK_WALL};
use birsm::techniques::birsm::{GatherResolution, VolumeFilter};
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
        ("birsm trilinear, every pixel", {
            let mut s = birsm(VolumeFilter::Trilinear);
            s.birsm.gather = GatherResolution::Full;
            s
        }),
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
            "{name:30} {:6.2} / {:6.2}   {mean:.5}",
            kink_ratio(&down).unwrap_or(f64::NAN),
            kink_ratio(&across).unwrap_or(f64::NAN)
        );
        if name == "birsm trilinear, every pixel" || name == "birsm cubic" {
            crops.push(crop(&indirect, CORNELL_BACK_WALL));
        }
    }
    // The committed Mitsuba reference (its resolution, not SIZE).
    if let Ok(reference) = birsm::compare::Reference::load("references/cornell".as_ref()) {
        let (down, across) = window_profiles(&reference.indirect, CORNELL_BACK_WALL);
        println!(
            "{:30} {:6.2} / {:6.2}   ({}², {} spp: its noise bends the profile too)",
            "mitsuba",
            kink_ratio(&down).unwrap_or(f64::NAN),
            kink_ratio(&across).unwrap_or(f64::NAN),
            reference.indirect.width,
            reference.info.spp
        );
    }
    if let Some(path) = out {
        // Top: each crop stretched from its own minimum to its maximum. Bottom: where the light
        // bends, |second difference| of the luminance down plus across, on one grey scale for
        // both (white = the largest of the pair): a band is a line of it.
        let luminance = |c: &HdrImage, x: u32, y: u32| {
            let p = c.get(x.min(c.width - 1), y.min(c.height - 1));
            p[0] + p[1] + p[2]
        };
        let bends: Vec<Vec<f32>> = crops
            .iter()
            .map(|c| {
                (0..c.height)
                    .flat_map(|y| (0..c.width).map(move |x| (x, y)))
                    .map(|(x, y)| {
                        if x == 0 || y == 0 || x + 1 == c.width || y + 1 == c.height {
                            return 0.0;
                        }
                        let l =
                            |dx: i32, dy: i32| luminance(c, (x as i32 + dx) as u32, (y as i32 + dy) as u32);
                        (l(-1, 0) - 2.0 * l(0, 0) + l(1, 0)).abs()
                            + (l(0, -1) - 2.0 * l(0, 0) + l(0, 1)).abs()
                    })
                    .collect()
            })
            .collect();
        let top = bends.iter().flatten().fold(1e-30f32, |a, &b| a.max(b));
        let mut images: Vec<_> = crops
            .iter()
            .map(|c| {
                let values = c.pixels.iter().flat_map(|p| p[..3].to_vec());
                let (min, max) = values.fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(v), b.max(v)));
                let range = (max - min).max(1e-30);
                let pixels = c.pixels.iter().map(|p| [0, 1, 2, 3].map(|i| (p[i] - min) / range)).collect();
                birsm::debug::tone_map(&HdrImage { pixels, ..*c }, 1.0)
            })
            .collect();
        let row: Vec<_> = images.iter().collect();
        let colour = birsm::compare::side_by_side(&row);
        images = crops
            .iter()
            .zip(&bends)
            .map(|(c, b)| {
                let pixels = b.iter().map(|v| [v / top, v / top, v / top, 1.0]).collect();
                birsm::debug::tone_map(&HdrImage { width: c.width, height: c.height, pixels }, 1.0)
            })
            .collect();
        let row: Vec<_> = images.iter().collect();
        let bend = birsm::compare::side_by_side(&row);
        let mut bytes = colour.bytes;
        bytes.extend_from_slice(&bend.bytes);
        let image = birsm::LdrImage { width: colour.width, height: colour.height * 2, bytes };
        image.write_png(path.as_ref())?;
        println!(
            "wrote {path} (trilinear at every pixel | cubic at half resolution, the default; below: |second difference|)"
        );
    }
    Ok(())
}
