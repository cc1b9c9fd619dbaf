//! What BIRSM's RSM reduction (`BirsmSettings::rsm_block`, techniques/birsm/inject/reduce.wgsl)
//! changes in the indirect light: the default's indirect image with `rsm_block` 2 and 4 against
//! the same settings injecting the RSM texel by texel (`rsm_block` 1), relative RMSE and the
//! largest pixel difference over the mean. Needs no reference, so it also runs on scenes
//! without one (Sponza).
//!
//! `cargo run --release --example reduction_error -- SCENE [WIDTH HEIGHT]` (SCENE a built-in
//! name or a scene file; default 640 × 360).

use birsm::{GpuContext, HdrImage, Offscreen, RenderSettings, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let scene_name = args.next().unwrap_or_else(|| "cornell".into());
    let mut size = || args.next().map(|v| v.parse::<u32>()).transpose();
    let size = (size()?.unwrap_or(640), size()?.unwrap_or(360));
    let gpu = GpuContext::new()?;
    let indirect = |block: u32| -> Result<HdrImage, Box<dyn std::error::Error>> {
        let mut s = RenderSettings { technique: birsm::Technique::Birsm, ..Default::default() };
        s.birsm.rsm_block = block;
        let mut frame = Offscreen::new(&gpu, Scene::load(&scene_name)?, s, size)?;
        frame.render()?;
        Ok(frame.read_indirect()?)
    };
    let texels = indirect(1)?;
    let mean = texels.pixels.iter().map(|p| (p[0] + p[1] + p[2]) as f64 / 3.0).sum::<f64>()
        / texels.pixels.len() as f64;
    for block in [2, 4] {
        let reduced = indirect(block)?;
        let worst = reduced
            .pixels
            .iter()
            .zip(&texels.pixels)
            .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0f32, f32::max))
            .fold(0.0f32, f32::max);
        println!(
            "{scene_name} {}×{}: rsm_block {block} against 1: indirect rel. RMSE {:.5}, largest difference {:.4} of the mean",
            size.0,
            size.1,
            reduced.relative_rmse(&texels),
            worst as f64 / mean
        );
    }
    Ok(())
}
