//! Quality against a ground truth rendered by Mitsuba 3 (`tools/reference`): every quality claim
//! becomes a number. birsm renders the reference's scene at N × N samples per pixel and averages
//! them (the reference's box filter averages over each pixel's area), then measures:
//!
//! - the direct image against Mitsuba's `max_depth = 2` render: the alignment check;
//! - the indirect image against render(max_depth 3) − render(max_depth 2), over the pixels that
//!   see geometry and over the shadowed ones;
//! - the final linear image against the `max_depth = 3` render, and the mean FLIP (Andersson et
//!   al. 2020, crate `nv-flip`) of the two tone-mapped with the same settings.
//!
//! Relative RMSE is RMSE / mean of the reference over the same pixels, the measure the
//! reference's own noise is given in, so the two can be read side by side.

use crate::error::{Error, Result};
use crate::gpu::GpuContext;
use crate::image_io::{HdrImage, LdrImage};
use crate::offscreen::Offscreen;
use crate::scene::Scene;
use crate::settings::RenderSettings;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The noise of a reference's images (relative RMSE between two seeds / √2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceNoise {
    /// Of the direct image.
    pub direct: f64,
    /// Of the direct + indirect image.
    pub full: f64,
    /// Of the indirect image.
    pub indirect: f64,
}

/// `reference.json`, written by `tools/reference/render.py`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceInfo {
    /// Renderer, version, variant.
    pub renderer: String,
    /// Samples per pixel.
    pub spp: u32,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The images' own noise.
    pub noise: ReferenceNoise,
    /// Bounces B of indirect light in `full` (`max_depth` 2 + B); 1 where the file predates it.
    #[serde(default = "one_bounce")]
    pub bounces: u32,
}

fn one_bounce() -> u32 {
    1
}

/// A reference: the three linear images and their description.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// `max_depth = 2`.
    pub direct: HdrImage,
    /// `max_depth = 2 + B` (3: one bounce).
    pub full: HdrImage,
    /// Their difference.
    pub indirect: HdrImage,
    /// `reference.json`.
    pub info: ReferenceInfo,
}

impl Reference {
    /// Loads `dir/{direct,full,indirect}.exr` and `dir/reference.json`.
    pub fn load(dir: &Path) -> Result<Reference> {
        let json = dir.join("reference.json");
        let text = std::fs::read_to_string(&json)
            .map_err(|e| Error::ReadImage { path: json.clone(), message: e.to_string() })?;
        let info: ReferenceInfo = serde_json::from_str(&text)
            .map_err(|e| Error::ReadImage { path: json.clone(), message: e.to_string() })?;
        let read = |name: &str| HdrImage::read_exr(&dir.join(name));
        let r = Reference {
            direct: read("direct.exr")?,
            full: read("full.exr")?,
            indirect: read("indirect.exr")?,
            info,
        };
        for img in [&r.direct, &r.full, &r.indirect] {
            if (img.width, img.height) != (r.info.width, r.info.height) {
                return Err(Error::ReadImage {
                    path: dir.to_path_buf(),
                    message: format!(
                        "images are {}×{}, reference.json says {}×{}",
                        img.width, img.height, r.info.width, r.info.height
                    ),
                });
            }
        }
        Ok(r)
    }
}

/// The figures of one comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Relative RMSE of birsm's direct image against the reference's.
    pub direct_rel_rmse: f64,
    /// The same away from edges (the alignment check): pixels where the reference's direct
    /// image jumps by more than 10 % of its mean to a neighbour are left out, since 4 × 4
    /// supersampling and Mitsuba's exact pixel integral differ there.
    pub direct_rel_rmse_interior: f64,
    /// Edge pixels left out of `direct_rel_rmse_interior`.
    pub edge_pixels: usize,
    /// Relative RMSE of the indirect image over the pixels that see geometry.
    pub indirect_rel_rmse: f64,
    /// Relative RMSE of the indirect image over the shadowed pixels.
    pub indirect_rel_rmse_shadowed: f64,
    /// Relative RMSE of the final linear image.
    pub final_rel_rmse: f64,
    /// Mean FLIP of the tone-mapped final images (0 = identical, 1 = opposite).
    pub final_flip: f64,
    /// The reference's own noise, for scale.
    pub reference_noise: ReferenceNoise,
    /// Pixels that see geometry (all samples), and of those the shadowed ones.
    pub pixels: usize,
    /// Shadowed pixels among them (no direct light in any sample).
    pub shadowed_pixels: usize,
}

/// birsm's images at the reference's resolution, for reports.
#[derive(Debug, Clone)]
pub struct ComparedImages {
    /// Final linear image.
    pub linear: HdrImage,
    /// Indirect image.
    pub indirect: HdrImage,
    /// Final tone-mapped image, reference tone-mapped the same way, FLIP error map.
    pub display: (LdrImage, LdrImage, LdrImage),
}

fn box_downsample(img: &HdrImage, s: u32) -> HdrImage {
    let (w, h) = (img.width / s, img.height / s);
    let n = (s * s) as f32;
    let pixels = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let mut sum = [0.0f32; 4];
            for dy in 0..s {
                for dx in 0..s {
                    let p = img.get(x * s + dx, y * s + dy);
                    for c in 0..4 {
                        sum[c] += p[c];
                    }
                }
            }
            sum.map(|v| v / n)
        })
        .collect();
    HdrImage { width: w, height: h, pixels }
}

/// RMSE over the masked pixels (RGB), relative to the reference's mean there.
fn rel_rmse(a: &HdrImage, reference: &HdrImage, mask: &[bool]) -> f64 {
    let (mut err, mut sum, mut n) = (0.0f64, 0.0f64, 0usize);
    for ((p, q), m) in a.pixels.iter().zip(&reference.pixels).zip(mask) {
        if *m {
            for c in 0..3 {
                err += (p[c] as f64 - q[c] as f64).powi(2);
                sum += q[c] as f64;
                n += 1;
            }
        }
    }
    if n == 0 || sum <= 0.0 {
        return 0.0;
    }
    (err / n as f64).sqrt() / (sum / n as f64)
}

/// Pixels whose 4-neighbours all differ from them by at most 10 % of the image mean (RGB sum).
fn interior_mask(img: &HdrImage) -> Vec<bool> {
    let lum = |x: u32, y: u32| {
        let p = img.get(x, y);
        p[0] + p[1] + p[2]
    };
    let mean = img.pixels.iter().map(|p| p[0] + p[1] + p[2]).sum::<f32>() / img.pixels.len().max(1) as f32;
    let (w, h) = (img.width, img.height);
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let v = lum(x, y);
            [(x.wrapping_sub(1), y), (x + 1, y), (x, y.wrapping_sub(1)), (x, y + 1)]
                .iter()
                .filter(|(nx, ny)| *nx < w && *ny < h)
                .all(|(nx, ny)| (lum(*nx, *ny) - v).abs() <= 0.1 * mean)
        })
        .collect()
}

/// The display transform of `settings` (exposure, tone map, sRGB) on the CPU, as the composite
/// pass does it, for the reference.
pub fn tone_map(img: &HdrImage, settings: &RenderSettings) -> LdrImage {
    let scale = settings.exposure.exp2();
    let aces = |x: f32| ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0);
    let map = |v: f32| {
        let e = (v * scale).max(0.0);
        let t = match settings.tonemap {
            crate::Tonemap::Clamp => e.min(1.0),
            crate::Tonemap::Aces => aces(e),
        };
        let s = if t <= 0.0031308 { 12.92 * t } else { 1.055 * t.powf(1.0 / 2.4) - 0.055 };
        (s * 255.0 + 0.5) as u8
    };
    let bytes = img.pixels.iter().flat_map(|p| [map(p[0]), map(p[1]), map(p[2]), 255]).collect();
    LdrImage { width: img.width, height: img.height, bytes }
}

fn rgb8(img: &LdrImage) -> Vec<u8> {
    img.bytes.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// Renders `scene` with `settings` at the reference's size × `supersample` and compares.
pub fn compare(
    gpu: &GpuContext,
    scene: &Scene,
    settings: &RenderSettings,
    reference: &Reference,
    supersample: u32,
) -> Result<(Comparison, ComparedImages)> {
    let (w, h) = (reference.info.width, reference.info.height);
    let size = (w * supersample, h * supersample);
    let mut frame = Offscreen::new(gpu, scene.clone(), settings.clone(), size)?;
    frame.render()?;
    let down = |img: HdrImage| box_downsample(&img, supersample);
    let linear = down(frame.read_linear()?);
    let direct = down(frame.read_direct()?);
    let indirect = down(frame.read_indirect()?);
    let coverage = down(frame.read_positions()?);
    // Geometry in every sample; shadowed: no direct light in any sample (direct alpha is how
    // directly lit a sample is).
    let geometry: Vec<bool> = coverage.pixels.iter().map(|p| p[3] >= 1.0 - 1e-6).collect();
    let shadowed: Vec<bool> = geometry.iter().zip(&direct.pixels).map(|(g, d)| *g && d[3] <= 1e-6).collect();
    let all = vec![true; geometry.len()];
    let interior = interior_mask(&reference.direct);
    let ours_display = tone_map(&linear, settings);
    let ref_display = tone_map(&reference.full, settings);
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb8(&ref_display)),
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb8(&ours_display)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let flip = nv_flip::FlipPool::from_image(&error).mean() as f64;
    let heat = error.apply_color_lut(&nv_flip::magma_lut());
    let heat = LdrImage {
        width: w,
        height: h,
        bytes: heat.to_vec().chunks(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect(),
    };
    let comparison = Comparison {
        direct_rel_rmse: rel_rmse(&direct, &reference.direct, &all),
        direct_rel_rmse_interior: rel_rmse(&direct, &reference.direct, &interior),
        edge_pixels: interior.iter().filter(|i| !**i).count(),
        indirect_rel_rmse: rel_rmse(&indirect, &reference.indirect, &geometry),
        indirect_rel_rmse_shadowed: rel_rmse(&indirect, &reference.indirect, &shadowed),
        final_rel_rmse: rel_rmse(&linear, &reference.full, &all),
        final_flip: flip,
        reference_noise: reference.info.noise,
        pixels: geometry.iter().filter(|g| **g).count(),
        shadowed_pixels: shadowed.iter().filter(|s| **s).count(),
    };
    Ok((comparison, ComparedImages { linear, indirect, display: (ours_display, ref_display, heat) }))
}

/// Places images side by side (same height).
pub fn side_by_side(images: &[&LdrImage]) -> LdrImage {
    let h = images.iter().map(|i| i.height).max().unwrap_or(0);
    let w: u32 = images.iter().map(|i| i.width).sum();
    let mut bytes = vec![0u8; (w * h * 4) as usize];
    let mut x0 = 0;
    for img in images {
        for y in 0..img.height {
            let src = &img.bytes[(y * img.width * 4) as usize..((y + 1) * img.width * 4) as usize];
            let at = ((y * w + x0) * 4) as usize;
            bytes[at..at + src.len()].copy_from_slice(src);
        }
        x0 += img.width;
    }
    LdrImage { width: w, height: h, bytes }
}

/// The window of `cornell`'s back wall where slice bands show (right of the tall block): rows
/// 25–40 % and columns 56–76 % of the image, as fractions `(x0, x1, y0, y1)`.
pub const CORNELL_BACK_WALL: (f32, f32, f32, f32) = (0.56, 0.76, 0.25, 0.40);

/// How sharply a profile bends at its worst point against its average bend: max / mean of
/// |second difference|. A piecewise-linear profile (trilinear reconstruction) has all its bend
/// at the kinks, so the ratio is about the number of samples between kinks or more; a smooth
/// curve bends everywhere alike and scores a few (Mitsuba's 256² reference of the window: 2.9 /
/// 2.2, `cargo run --release --example bands`). `None` for
/// fewer than 3 samples or a straight profile.
pub fn kink_ratio(profile: &[f64]) -> Option<f64> {
    let d2: Vec<f64> = profile.windows(3).map(|w| (w[0] - 2.0 * w[1] + w[2]).abs()).collect();
    let mean = d2.iter().sum::<f64>() / d2.len().max(1) as f64;
    (!d2.is_empty() && mean > 0.0).then(|| d2.iter().cloned().fold(0.0, f64::max) / mean)
}

/// The mean (r + g + b) profiles of `img` inside `window` (fractions, as
/// [`CORNELL_BACK_WALL`]): down (one value per row, averaged over the window's columns) and
/// across (one per column, averaged over its rows).
pub fn window_profiles(img: &HdrImage, window: (f32, f32, f32, f32)) -> (Vec<f64>, Vec<f64>) {
    let (w, h) = (img.width as f32, img.height as f32);
    let (x0, x1) = ((window.0 * w) as u32, (window.1 * w) as u32);
    let (y0, y1) = ((window.2 * h) as u32, (window.3 * h) as u32);
    let value = |x: u32, y: u32| {
        let p = img.get(x, y);
        (p[0] + p[1] + p[2]) as f64
    };
    let down = (y0..y1).map(|y| (x0..x1).map(|x| value(x, y)).sum::<f64>() / (x1 - x0) as f64).collect();
    let across = (x0..x1).map(|x| (y0..y1).map(|y| value(x, y)).sum::<f64>() / (y1 - y0) as f64).collect();
    (down, across)
}
