//! Images of intermediate stages, for people: the indirect light alone, BIRSM's slice images and
//! light volume (what the thesis shows in its Figs. 3.6–3.11). Values are scaled so that the
//! brightest texel is white and shown with a square-root curve, since their range is wide.

use crate::image_io::{HdrImage, LdrImage};

fn srgb8(v: f32) -> u8 {
    let c = v.clamp(0.0, 1.0);
    let e = if c <= 0.0031308 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (e * 255.0 + 0.5) as u8
}

/// `img` × `scale`, clipped, sRGB encoded.
pub fn tone_map(img: &HdrImage, scale: f32) -> LdrImage {
    let bytes = img
        .pixels
        .iter()
        .flat_map(|p| [srgb8(p[0] * scale), srgb8(p[1] * scale), srgb8(p[2] * scale), 255])
        .collect();
    LdrImage { width: img.width, height: img.height, bytes }
}

fn normalised(texels: impl Iterator<Item = [f32; 4]> + Clone) -> impl Fn([f32; 4]) -> [u8; 4] {
    let max = texels.flat_map(|t| [t[0], t[1], t[2]]).fold(0.0f32, f32::max).max(1e-30);
    move |t: [f32; 4]| {
        let f = |v: f32| ((v / max).max(0.0).sqrt() * 255.0 + 0.5) as u8;
        [f(t[0]), f(t[1]), f(t[2]), 255]
    }
}

/// One row per family (+X, −X, +Y, −Y, +Z, −Z), each scaled to its own maximum, one `size`²
/// tile per slice.
pub fn slice_montage(stacks: &[Vec<[f32; 4]>; 6], slices: u32, size: u32) -> LdrImage {
    let (w, h) = (slices * size, 6 * size);
    let mut bytes = vec![0u8; (w * h * 4) as usize];
    for (f, stack) in stacks.iter().enumerate() {
        let map = normalised(stack.iter().copied());
        for j in 0..slices {
            for y in 0..size {
                for x in 0..size {
                    let t = stack[((j * size + y) * size + x) as usize];
                    let (px, py) = (j * size + x, f as u32 * size + y);
                    let i = ((py * w + px) * 4) as usize;
                    bytes[i..i + 4].copy_from_slice(&map(t));
                }
            }
        }
    }
    LdrImage { width: w, height: h, bytes }
}

/// For each family, the V × V cross-section through the middle slice of its light volume, side
/// by side.
pub fn volume_sections(volumes: &[Vec<[f32; 4]>; 6], resolution: u32, slices: u32) -> LdrImage {
    let (v, mid) = (resolution, slices / 2);
    let (w, h) = (6 * v, v);
    let section = |f: usize, x: u32, y: u32| volumes[f][((mid * v + y) * v + x) as usize];
    let map = normalised(
        (0..6).flat_map(|f| (0..v * v).map(move |i| (f, i % v, i / v))).map(|(f, x, y)| section(f, x, y)),
    );
    let mut bytes = vec![0u8; (w * h * 4) as usize];
    for f in 0..6 {
        for y in 0..v {
            for x in 0..v {
                let i = ((y * w + f as u32 * v + x) * 4) as usize;
                bytes[i..i + 4].copy_from_slice(&map(section(f, x, y)));
            }
        }
    }
    LdrImage { width: w, height: h, bytes }
}

/// LPV's grids as images, side by side: the accumulated light's DC term (per channel, so
/// colour shows) on the middle slice across z, then across y, then the geometry volume's
/// blocking DC term on its middle slice across z (grey). Each panel is scaled to its maximum.
pub fn lpv_sections(
    accum: &[crate::techniques::lpv::reference::Cell],
    geometry: &[glam::Vec4],
    n: u32,
) -> LdrImage {
    let n = n as usize;
    let g = n + 1;
    let dc = |c: &crate::techniques::lpv::reference::Cell| {
        [c[0].x.max(0.0), c[1].x.max(0.0), c[2].x.max(0.0), 1.0]
    };
    let across_z: Vec<[f32; 4]> =
        (0..n * n).map(|i| dc(&accum[((n / 2) * n + (n - 1 - i / n)) * n + i % n])).collect();
    let across_y: Vec<[f32; 4]> =
        (0..n * n).map(|i| dc(&accum[((n - 1 - i / n) * n + n / 2) * n + i % n])).collect();
    let blocking: Vec<[f32; 4]> = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, n - 1 - i / n);
            let v = geometry[((g / 2) * g + y) * g + x].x.max(0.0);
            [v, v, v, 1.0]
        })
        .collect();
    let panels = [across_z, across_y, blocking];
    let (w, h) = (3 * n, n);
    let mut bytes = vec![0u8; w * h * 4];
    for (k, panel) in panels.iter().enumerate() {
        let map = normalised(panel.iter().copied());
        for y in 0..n {
            for x in 0..n {
                let i = (y * w + k * n + x) * 4;
                bytes[i..i + 4].copy_from_slice(&map(panel[y * n + x]));
            }
        }
    }
    LdrImage { width: w as u32, height: h as u32, bytes }
}

/// The RSM's layers (one per light view, read one below the other, `width` square each) laid
/// out in a grid of ⌈√layers⌉ columns, row by row; unused cells black.
fn layer_grid(img: HdrImage) -> HdrImage {
    let side = img.width as usize;
    let layers = img.pixels.len() / (side * side).max(1);
    let cols = (1..).find(|c| c * c >= layers).unwrap_or(1);
    let rows = layers.div_ceil(cols);
    let (w, h) = (cols * side, rows * side);
    let mut pixels = vec![[0.0; 4]; w * h];
    for (i, p) in img.pixels.iter().enumerate() {
        let (layer, y, x) = (i / (side * side), (i / side) % side, i % side);
        let (gx, gy) = ((layer % cols) * side + x, (layer / cols) * side + y);
        pixels[gy * w + gx] = *p;
    }
    HdrImage { width: w as u32, height: h as u32, pixels }
}

/// A view of an intermediate stage of the last frame, as `birsm render --debug` writes it and
/// the viewer shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DebugView {
    /// The indirect light alone, at the frame's exposure.
    Indirect,
    /// The direct light alone, at the frame's exposure.
    Direct,
    /// G-buffer albedo.
    Albedo,
    /// G-buffer normals, mapped from [-1, 1] to [0, 1].
    Normals,
    /// The RSM's reflected flux, scaled to its maximum.
    RsmFlux,
    /// The RSM's normals.
    RsmNormals,
    /// BIRSM's slice images (level 2, or their first level where that is coarser), one row per
    /// family ([`slice_montage`]).
    Slices,
    /// A cross-section of each family's BIRSM light volume ([`volume_sections`]).
    Volume,
    /// LPV's accumulated grid and geometry volume ([`lpv_sections`]).
    Lpv,
}

impl DebugView {
    /// Its name in messages.
    pub fn name(self) -> &'static str {
        match self {
            DebugView::Indirect => "indirect",
            DebugView::Direct => "direct",
            DebugView::Albedo => "albedo",
            DebugView::Normals => "normals",
            DebugView::RsmFlux => "rsm-flux",
            DebugView::RsmNormals => "rsm-normals",
            DebugView::Slices => "slices",
            DebugView::Volume => "volume",
            DebugView::Lpv => "lpv",
        }
    }
}

/// The image of `view` of `frame`'s last render; an error naming the technique a view needs
/// when the frame's technique has nothing to show.
pub fn debug_image(frame: &crate::offscreen::Offscreen, view: DebugView) -> crate::error::Result<LdrImage> {
    let settings = frame.renderer.settings();
    let exposure = settings.exposure.exp2();
    let needs = |technique: &str| {
        crate::error::Error::InvalidSettings(format!(
            "the {} view needs the {technique} technique",
            view.name()
        ))
    };
    let unit = |mut img: HdrImage| {
        for p in &mut img.pixels {
            for c in &mut p[..3] {
                *c = (*c * 0.5 + 0.5).powf(2.2);
            }
        }
        tone_map(&img, 1.0)
    };
    Ok(match view {
        DebugView::Indirect => tone_map(&frame.read_indirect()?, exposure),
        DebugView::Direct => tone_map(&frame.read_direct()?, exposure),
        DebugView::Albedo => tone_map(&frame.read_albedo()?, 1.0),
        DebugView::Normals => unit(frame.read_normals()?),
        DebugView::RsmFlux | DebugView::RsmNormals if !settings.technique.uses_rsm() => {
            return Err(needs("rsm, birsm or lpv"))
        }
        DebugView::RsmFlux => {
            let img = layer_grid(frame.read_rsm_flux()?);
            let max = img.pixels.iter().flat_map(|p| [p[0], p[1], p[2]]).fold(1e-30f32, f32::max);
            tone_map(&img, 1.0 / max)
        }
        DebugView::RsmNormals => {
            let res = settings.rsm.resolution;
            let pixels: Vec<[f32; 4]> =
                frame.read_rsm_vpls()?.iter().map(|v| v.normal.extend(1.0).to_array()).collect();
            let height = pixels.len() as u32 / res;
            unit(layer_grid(HdrImage { width: res, height, pixels }))
        }
        DebugView::Slices => {
            // Level 2, or the images' first level where that is coarser.
            let level = frame.birsm_first_slice_level().unwrap_or(0).max(2);
            let (Some(stacks), Some(b)) = (frame.read_birsm_slices(level)?, frame.renderer.birsm_resources())
            else {
                return Err(needs("birsm"));
            };
            slice_montage(&stacks, b.stages.slices.slices, (b.settings.slice_resolution >> level).max(1))
        }
        DebugView::Volume => {
            let (Some(volume), Some(b)) = (frame.read_birsm_volume()?, frame.renderer.birsm_resources())
            else {
                return Err(needs("birsm"));
            };
            volume_sections(&volume, b.stages.light.resolution, b.stages.light.slices)
        }
        DebugView::Lpv => {
            let (Some(grids), Some(l)) = (frame.read_lpv()?, frame.renderer.lpv_resources()) else {
                return Err(needs("lpv"));
            };
            lpv_sections(&grids.accum[l.result_index()], &grids.geometry, l.grid.n)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seven 2 × 2 layers (a spot and a point light's six faces) land in a 3 × 3 grid, row by
    /// row, each texel where its layer's cell puts it; the two unused cells stay black.
    #[test]
    fn rsm_layers_are_laid_out_in_a_grid() {
        let pixels = (0..7 * 4).map(|i| [i as f32, 0.0, 0.0, 1.0]).collect();
        let grid = layer_grid(HdrImage { width: 2, height: 14, pixels });
        assert_eq!((grid.width, grid.height), (6, 6));
        // Layer 4 (the grid's centre), its texel (x 1, y 0) = index 4·4 + 1.
        assert_eq!(grid.get(3, 2)[0], 17.0);
        // Layer 6 starts row 3; cells 7 and 8 are empty.
        assert_eq!(grid.get(0, 4)[0], 24.0);
        assert_eq!(grid.get(5, 5), [0.0; 4]);
        let one = layer_grid(HdrImage { width: 2, height: 2, pixels: vec![[1.0; 4]; 4] });
        assert_eq!((one.width, one.height), (2, 2), "one layer stays as it is");
    }
}
