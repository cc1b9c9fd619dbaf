//! The scene's geometry and materials in GPU buffers, uploaded once and shared by every pass
//! that rasterises it (shadow, G-buffer, and later the RSM).

use crate::error::{Error, Result};
use crate::gpu::GpuContext;
use crate::scene::{Aabb, Scene};
use wgpu::util::DeviceExt;

/// One vertex as the rasterising passes read it.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// World position.
    pub position: [f32; 3],
    /// Unit world normal.
    pub normal: [f32; 3],
    /// Index into the material buffer.
    pub material: u32,
    /// Texture coordinates (0 where the mesh has none).
    pub uv: [f32; 2],
}

impl Vertex {
    /// Layout with position at location 0, normal at 1, material at 2, UV at 3.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Uint32, 3 => Float32x2],
    };
}

/// What of the material model a scene uses, so that its pipelines skip the rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SceneFeatures {
    /// Some material has a texture.
    pub textured: bool,
    /// Some material is alpha-masked.
    pub cutouts: bool,
}

/// Where a host renderer's vertex buffer (`crate::gi::HostGeometry`) holds each vertex's world position and unit world normal, both
/// `Float32x3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VertexLayout {
    /// Bytes from one vertex to the next.
    pub stride: u64,
    /// Byte offset of the position in a vertex.
    pub position_offset: u64,
    /// Byte offset of the normal in a vertex.
    pub normal_offset: u64,
}

/// One material as `shaders/material.wgsl` reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuMaterial {
    /// Linear albedo factor, opacity factor.
    pub albedo: [f32; 4],
    /// Texture layer (−1: none), alpha cut-off (0: opaque), unused, unused.
    pub texture: [f32; 4],
}

/// Largest side of a layer of the base-colour texture array; bigger textures are downsampled.
pub const MAX_TEXTURE_LAYER_SIDE: u32 = 1024;
/// Most bytes the base-colour texture array may take (with its mips); its layers shrink to fit.
pub const MAX_TEXTURE_ARRAY_BYTES: u64 = 1 << 30;

/// The scene on the GPU: all meshes in one vertex and one index buffer (a single draw), and the
/// material albedos in a storage buffer.
#[derive(Debug)]
pub struct GpuScene {
    /// Vertices of all meshes.
    pub vertices: wgpu::Buffer,
    /// Triangle-list indices, `u32`.
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// `array<Material>` ([`GpuMaterial`]), one per material.
    pub materials: wgpu::Buffer,
    /// The base-colour textures, one layer each, resampled to one square size, with mips
    /// (a single white texel when the scene has none).
    pub textures: wgpu::Texture,
    /// A `D2Array` view of [`GpuScene::textures`].
    pub textures_view: wgpu::TextureView,
    /// Trilinear, repeating sampler of the textures.
    pub sampler: wgpu::Sampler,
    /// World bounding box.
    pub bounds: Aabb,
    /// Whether the scene has textures and cut-outs (its pipelines skip what it lacks).
    pub features: SceneFeatures,
    /// Every triangle's corners, world space: what BIRSM's opacity volume is voxelised from
    /// (`techniques/birsm/opacity.rs`).
    pub triangles: Vec<[glam::Vec3; 3]>,
    /// Every triangle's diffuse reflectance ([`Scene::triangle_albedo`]): what BIRSM's bounces
    /// reflect with (`techniques/birsm/bounce`).
    pub triangle_albedo: Vec<glam::Vec3>,
}

impl GpuScene {
    /// Validates `scene` and uploads it.
    pub fn upload(gpu: &GpuContext, scene: &Scene) -> Result<Self> {
        scene.validate()?;
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        for mesh in &scene.meshes {
            let base = vertices.len() as u32;
            vertices.extend(mesh.positions.iter().zip(&mesh.normals).enumerate().map(|(i, (p, n))| Vertex {
                position: p.to_array(),
                normal: n.to_array(),
                material: mesh.material as u32,
                uv: mesh.uvs.get(i).map_or([0.0; 2], |uv| uv.to_array()),
            }));
            indices.extend(mesh.indices.iter().map(|i| base + i));
        }
        let mut materials: Vec<GpuMaterial> = scene
            .materials
            .iter()
            .map(|m| GpuMaterial {
                albedo: m.albedo.extend(m.alpha).to_array(),
                texture: [m.texture.map_or(-1.0, |t| t as f32), m.alpha_cutoff.unwrap_or(0.0), 0.0, 0.0],
            })
            .collect();
        if materials.is_empty() {
            materials.push(GpuMaterial { albedo: [0.0; 4], texture: [-1.0, 0.0, 0.0, 0.0] });
        }
        let limits = gpu.device.limits();
        let bytes = (vertices.len() * std::mem::size_of::<Vertex>()).max(indices.len() * 4) as u64;
        if bytes > limits.max_buffer_size {
            return Err(Error::InvalidSettings(format!(
                "the scene needs a {bytes}-byte buffer, more than this device's max_buffer_size ({})",
                limits.max_buffer_size
            )));
        }
        let device = &gpu.device;
        let textures = upload_textures(gpu, &scene.textures)?;
        let triangles = scene.triangles();
        Ok(Self {
            triangles,
            triangle_albedo: scene.triangle_albedo(),
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("birsm_scene_vertices"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("birsm_scene_indices"),
                contents: bytemuck::cast_slice(&indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: indices.len() as u32,
            materials: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("birsm_scene_materials"),
                contents: bytemuck::cast_slice(&materials),
                usage: wgpu::BufferUsages::STORAGE,
            }),
            textures_view: textures.create_view(&wgpu::TextureViewDescriptor {
                label: Some("birsm_scene_textures_view"),
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            }),
            textures,
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("birsm_scene_texture_sampler"),
                address_mode_u: wgpu::AddressMode::Repeat,
                address_mode_v: wgpu::AddressMode::Repeat,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..Default::default()
            }),
            bounds: scene.bounds(),
            features: SceneFeatures {
                textured: !scene.textures.is_empty(),
                cutouts: scene.materials.iter().any(|m| m.alpha_cutoff.is_some()),
            },
        })
    }

    /// Binds the buffers and issues the one draw.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }
}

/// The side every texture is resampled to: the largest texture's, rounded up to a power of two,
/// at most [`MAX_TEXTURE_LAYER_SIDE`] and the device's limit, halved until the array fits
/// [`MAX_TEXTURE_ARRAY_BYTES`].
pub fn texture_layer_side(textures: &[crate::scene::Texture], max_side: u32) -> u32 {
    let largest = textures.iter().map(|t| t.width.max(t.height)).max().unwrap_or(1);
    let mut side = largest.next_power_of_two().min(MAX_TEXTURE_LAYER_SIDE).min(max_side).max(1);
    let bytes = |side: u32| side as u64 * side as u64 * 4 * 4 / 3 * textures.len().max(1) as u64;
    while side > 1 && bytes(side) > MAX_TEXTURE_ARRAY_BYTES {
        side /= 2;
    }
    side
}

fn upload_textures(gpu: &GpuContext, textures: &[crate::scene::Texture]) -> Result<wgpu::Texture> {
    let limits = gpu.device.limits();
    let layers = textures.len().max(1) as u32;
    if layers > limits.max_texture_array_layers {
        return Err(Error::InvalidSettings(format!(
            "the scene has {layers} textures, more than this device's max_texture_array_layers ({})",
            limits.max_texture_array_layers
        )));
    }
    let side =
        if textures.is_empty() { 1 } else { texture_layer_side(textures, limits.max_texture_dimension_2d) };
    let mips = side.ilog2() + 1;
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("birsm_scene_textures"),
        size: wgpu::Extent3d { width: side, height: side, depth_or_array_layers: layers },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let write = |layer: u32, mip: u32, img: &image::RgbaImage| {
        gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: mip,
                origin: wgpu::Origin3d { x: 0, y: 0, z: layer },
                aspect: wgpu::TextureAspect::All,
            },
            img.as_raw(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * img.width()),
                rows_per_image: None,
            },
            wgpu::Extent3d { width: img.width(), height: img.height(), depth_or_array_layers: 1 },
        );
    };
    if textures.is_empty() {
        write(0, 0, &image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4])));
    }
    for (layer, t) in textures.iter().enumerate() {
        let source = image::RgbaImage::from_raw(t.width, t.height, t.rgba.clone()).ok_or_else(|| {
            Error::InvalidSettings(format!("texture '{}' has the wrong number of bytes", t.name))
        })?;
        // Resampled in sRGB space, like most engines' mip generation.
        let mut level = image::imageops::resize(&source, side, side, image::imageops::FilterType::Triangle);
        for mip in 0..mips {
            write(layer as u32, mip, &level);
            let next = (level.width() / 2).max(1);
            level = image::imageops::resize(&level, next, next, image::imageops::FilterType::Triangle);
        }
    }
    Ok(texture)
}
