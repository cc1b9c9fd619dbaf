//! Reading textures back from the GPU and writing them as PNG (display) and OpenEXR (linear).

use crate::error::{Error, Result};
use std::path::Path;

/// A linear RGBA image in `f32`, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct HdrImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` pixels, row-major.
    pub pixels: Vec<[f32; 4]>,
}

impl HdrImage {
    /// The pixel at column `x`, row `y`.
    pub fn get(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Relative RMSE of the RGB channels against `reference`: √(Σ(a − r)²) / √(Σ r²).
    pub fn relative_rmse(&self, reference: &HdrImage) -> f64 {
        let (mut err, mut norm) = (0.0f64, 0.0f64);
        for (p, q) in self.pixels.iter().zip(&reference.pixels) {
            for c in 0..3 {
                err += (p[c] as f64 - q[c] as f64).powi(2);
                norm += (q[c] as f64).powi(2);
            }
        }
        (err / norm).sqrt()
    }

    /// Writes RGB as a 32-bit float OpenEXR file.
    pub fn write_exr(&self, path: &Path) -> Result<()> {
        let (w, h) = (self.width as usize, self.height as usize);
        exr::prelude::write_rgb_file(path, w, h, |x, y| {
            let p = self.pixels[y * w + x];
            (p[0], p[1], p[2])
        })
        .map_err(|e| Error::WriteImage { path: path.to_path_buf(), message: e.to_string() })
    }
}

/// An 8-bit RGBA display image, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct LdrImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes, row-major RGBA.
    pub bytes: Vec<u8>,
}

impl LdrImage {
    /// The pixel at column `x`, row `y`.
    pub fn get(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [self.bytes[i], self.bytes[i + 1], self.bytes[i + 2], self.bytes[i + 3]]
    }

    /// Writes a PNG.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        image::save_buffer(path, &self.bytes, self.width, self.height, image::ExtendedColorType::Rgba8)
            .map_err(|e| Error::WriteImage { path: path.to_path_buf(), message: e.to_string() })
    }
}

/// Copies mip 0 of a 2D texture to the CPU, tightly packed (no row padding). Blocks.
pub fn read_texture(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Result<Vec<u8>> {
    read_texture_level(device, queue, texture, 0, 1)
}

/// Copies one mip level of a texture — `layers` array layers, or the depth slices of a 3D
/// texture — to the CPU, tightly packed, layer after layer. Blocks.
pub fn read_texture_level(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    mip: u32,
    layers: u32,
) -> Result<Vec<u8>> {
    let (width, height) = ((texture.width() >> mip).max(1), (texture.height() >> mip).max(1));
    let texel = texture
        .format()
        .block_copy_size(Some(wgpu::TextureAspect::All))
        .ok_or_else(|| Error::Readback(format!("format {:?} cannot be copied", texture.format())))?;
    let row = width * texel;
    let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("birsm_readback_buffer"),
        size: padded as u64 * height as u64 * layers as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("birsm_readback_encoder") });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: mip,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d { width, height, depth_or_array_layers: layers },
    );
    queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| Error::Readback(e.to_string()))?;
    rx.recv().map_err(|e| Error::Readback(e.to_string()))?.map_err(|e| Error::Readback(e.to_string()))?;
    let mapped = buffer.slice(..).get_mapped_range().map_err(|e| Error::Readback(e.to_string()))?;
    let mut out = Vec::with_capacity((row * height * layers) as usize);
    for y in 0..(height * layers) as usize {
        out.extend_from_slice(&mapped[y * padded as usize..][..row as usize]);
    }
    drop(mapped);
    buffer.unmap();
    Ok(out)
}

/// Reads one mip level of an `Rgba16Float` texture with `layers` layers (or 3D slices) as
/// `[f32; 4]` texels, layer after layer.
pub fn read_rgba16f_level(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    mip: u32,
    layers: u32,
) -> Result<Vec<[f32; 4]>> {
    if texture.format() != wgpu::TextureFormat::Rgba16Float {
        return Err(Error::Readback(format!("needs Rgba16Float, not {:?}", texture.format())));
    }
    let bytes = read_texture_level(device, queue, texture, mip, layers)?;
    let halves: Vec<half::f16> = bytemuck::pod_collect_to_vec(&bytes);
    Ok(halves.chunks(4).map(|c| [c[0].to_f32(), c[1].to_f32(), c[2].to_f32(), c[3].to_f32()]).collect())
}

/// Array layers of a 2D texture (1 for other dimensions' mip 0 reads of one slice).
fn layers_2d(texture: &wgpu::Texture) -> u32 {
    match texture.dimension() {
        wgpu::TextureDimension::D2 => texture.depth_or_array_layers(),
        _ => 1,
    }
}

/// Reads an `Rgba32Float` 2D texture; the layers of an array texture one below the other (an
/// image `layers` times as tall).
pub fn read_hdr(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Result<HdrImage> {
    if texture.format() != wgpu::TextureFormat::Rgba32Float {
        return Err(Error::Readback(format!("read_hdr needs Rgba32Float, not {:?}", texture.format())));
    }
    let layers = layers_2d(texture);
    let bytes = read_texture_level(device, queue, texture, 0, layers)?;
    Ok(HdrImage {
        width: texture.width(),
        height: texture.height() * layers,
        pixels: bytemuck::pod_collect_to_vec(&bytes),
    })
}

/// Reads an `Rgba16Float` 2D texture, widened to `f32`; layers as [`read_hdr`].
pub fn read_hdr16(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Result<HdrImage> {
    let layers = layers_2d(texture);
    let pixels = read_rgba16f_level(device, queue, texture, 0, layers)?;
    Ok(HdrImage { width: texture.width(), height: texture.height() * layers, pixels })
}

/// Reads an 8-bit RGBA texture (`Rgba8Unorm` or `Rgba8UnormSrgb`).
pub fn read_ldr(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Result<LdrImage> {
    use wgpu::TextureFormat::*;
    if !matches!(texture.format(), Rgba8Unorm | Rgba8UnormSrgb) {
        return Err(Error::Readback(format!("read_ldr needs Rgba8Unorm(Srgb), not {:?}", texture.format())));
    }
    let bytes = read_texture(device, queue, texture)?;
    Ok(LdrImage { width: texture.width(), height: texture.height(), bytes })
}

impl HdrImage {
    /// Reads the first RGBA layer of an OpenEXR file (alpha 1 where absent).
    pub fn read_exr(path: &Path) -> Result<HdrImage> {
        let image = exr::prelude::read_first_rgba_layer_from_file(
            path,
            |size, _| HdrImage {
                width: size.0 as u32,
                height: size.1 as u32,
                pixels: vec![[0.0; 4]; size.0 * size.1],
            },
            |img: &mut HdrImage, pos, (r, g, b, a): (f32, f32, f32, f32)| {
                let i = pos.1 * img.width as usize + pos.0;
                img.pixels[i] = [r, g, b, a];
            },
        )
        .map_err(|e| Error::ReadImage { path: path.to_path_buf(), message: e.to_string() })?;
        Ok(image.layer_data.channel_data.pixels)
    }
}
