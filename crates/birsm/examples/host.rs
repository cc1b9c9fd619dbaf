//! A small wgpu renderer of its own — its own vertex format, G-buffer pass, direct light and
//! composite — that adds birsm's indirect light through the GI interface (`birsm::gi`), the way
//! an engine would (docs/library.md). It renders `cornell` and reports how far its images are
//! from `birsm render`'s of the same view; `tests/birsm.rs` holds it to that.
//!
//! `cargo run --release --example host -- [TECHNIQUE] [OUT.png]` (default `birsm`, no image).

use birsm::gi::{Draw, Gi, GiCamera, GiFrame, HostGeometry, LightGeometry, VertexLayout, OUTPUT_FORMAT};
use birsm::passes::gbuffer::GBufferViews;
use birsm::scene::Light;
use birsm::timing::Recorder;
use birsm::{GpuContext, HdrImage, LdrImage, RenderSettings, Scene};
use wgpu::util::DeviceExt;

/// The host's vertex: not birsm's layout (normal first, an albedo between, padding).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct HostVertex {
    normal: [f32; 3],
    albedo: [f32; 3],
    position: [f32; 3],
    _pad: f32,
}

/// The host's per-frame block: camera, and a light of its own description.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    light_view_proj: [[f32; 4]; 4],
    /// xyz: spot position (or -direction for a directional light); w: 1 spot, 0 directional.
    light_position: [f32; 4],
    /// xyz: spot axis; w: cutoff angle (radians).
    light_axis: [f32; 4],
    /// rgb: intensity (spot, W/sr) or irradiance (directional); w: the fully lit beam's angle.
    light_color: [f32; 4],
}

const SHADER: &str = r#"
struct Frame {
    view_proj: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    light_position: vec4<f32>,
    light_axis: vec4<f32>,
    light_color: vec4<f32>,
};
@group(0) @binding(0) var<uniform> frame: Frame;

struct VsIn { @location(0) normal: vec3<f32>, @location(1) albedo: vec3<f32>, @location(2) position: vec3<f32> };
struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo: vec3<f32>,
};
struct GBufferOut {
    @location(0) position: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) albedo: vec4<f32>,
};

@vertex
fn vs_gbuffer(v: VsIn) -> VsOut {
    return VsOut(frame.view_proj * vec4<f32>(v.position, 1.0), v.position, v.normal, v.albedo);
}

// One-sided surfaces: back faces reflect nothing (as birsm's G-buffer).
@fragment
fn fs_gbuffer(v: VsOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let albedo = select(vec3<f32>(0.0), v.albedo, front);
    return GBufferOut(vec4<f32>(v.world, 1.0), vec4<f32>(normalize(v.normal), 0.0), vec4<f32>(albedo, 1.0));
}

@group(1) @binding(0) var g_position: texture_2d<f32>;
@group(1) @binding(1) var g_normal: texture_2d<f32>;
@group(1) @binding(2) var g_albedo: texture_2d<f32>;
@group(1) @binding(3) var indirect: texture_2d<f32>;
@group(1) @binding(4) var shadow_map: texture_depth_2d;
@group(1) @binding(5) var shadow_sampler: sampler_comparison;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// Direct light (Lambert, the spot's linear falloff, one shadow comparison in the GI's RSM depth) plus the
// GI's indirect radiance, in linear radiance.
@fragment
fn fs_composite(@builtin(position) clip: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<i32>(clip.xy);
    let p = textureLoad(g_position, px, 0);
    if p.w == 0.0 {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let n = textureLoad(g_normal, px, 0).xyz;
    let albedo = textureLoad(g_albedo, px, 0).rgb;
    var l = frame.light_position.xyz;
    var e = frame.light_color.rgb;
    if frame.light_position.w > 0.5 {
        let to_light = frame.light_position.xyz - p.xyz;
        l = normalize(to_light);
        // Full intensity within the beam, then linear in angle to zero at the cutoff.
        let angle = acos(clamp(dot(-l, frame.light_axis.xyz), -1.0, 1.0));
        let edge = max(frame.light_axis.w - frame.light_color.w, 1e-6);
        e *= clamp((frame.light_axis.w - angle) / edge, 0.0, 1.0) / dot(to_light, to_light);
    }
    let cos_n = max(dot(n, l), 0.0);
    let s = frame.light_view_proj * vec4<f32>(p.xyz + n * 0.002 * length(p.xyz - frame.light_position.xyz), 1.0);
    let ndc = s.xyz / s.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let lit = textureSampleCompareLevel(shadow_map, shadow_sampler, uv, ndc.z - 0.0005);
    let direct = albedo / 3.14159265 * e * cos_n * lit;
    return vec4<f32>(direct + textureLoad(indirect, px, 0).rgb, 1.0);
}
"#;

/// What the host renders: the GI's output and the final linear image.
pub struct HostImages {
    /// The GI's indirect radiance.
    pub indirect: HdrImage,
    /// Direct + indirect, linear.
    pub linear: HdrImage,
}

fn target(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

fn view(t: &wgpu::Texture) -> wgpu::TextureView {
    t.create_view(&Default::default())
}

fn attachment(v: &wgpu::TextureView) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view: v,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            store: wgpu::StoreOp::Store,
        },
    })
}

fn frame_uniform(camera: &GiCamera, gi: &Gi, light: &Light) -> FrameUniform {
    let (position, axis, color) = match light {
        Light::Spot(s) => (
            s.position.extend(1.0),
            s.direction.extend(s.cutoff_deg.to_radians()),
            s.intensity.extend(s.beam_width_deg.to_radians()),
        ),
        Light::Directional(d) => {
            ((-d.direction).extend(0.0), d.direction.extend(0.0), d.irradiance.extend(0.0))
        }
        Light::Point(_) => (glam::Vec4::ZERO, glam::Vec4::ZERO, glam::Vec4::ZERO), // refused in render_host
    };
    FrameUniform {
        view_proj: camera.view_proj.to_cols_array_2d(),
        light_view_proj: gi.light_view_proj().to_cols_array_2d(),
        light_position: position.to_array(),
        light_axis: axis.to_array(),
        light_color: color.to_array(),
    }
}

/// Renders `scene`'s view at `size` with the host's passes and `settings`' technique.
pub fn render_host(
    gpu: &GpuContext,
    scene: &Scene,
    settings: &RenderSettings,
    size: (u32, u32),
) -> birsm::Result<HostImages> {
    if scene.lights.len() != 1 || matches!(scene.lights[0], Light::Point(_)) {
        return Err(birsm::Error::InvalidSettings(
            "this example host shades one directional or spot light".into(),
        ));
    }
    let (device, queue) = (&gpu.device, &gpu.queue);
    // The host's geometry, one draw per mesh.
    let (mut vertices, mut indices, mut draws) = (Vec::new(), Vec::new(), Vec::new());
    for mesh in &scene.meshes {
        let albedo = scene.materials[mesh.material].albedo.to_array();
        let base = vertices.len() as u32;
        vertices.extend(mesh.positions.iter().zip(&mesh.normals).map(|(p, n)| HostVertex {
            normal: n.to_array(),
            albedo,
            position: p.to_array(),
            _pad: 0.0,
        }));
        let first = indices.len() as u32;
        indices.extend(mesh.indices.iter().map(|i| base + i));
        draws.push(Draw { indices: first..indices.len() as u32, base_vertex: 0, albedo });
    }
    let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("host_vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("host_indices"),
        contents: bytemuck::cast_slice(&indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    let geometry = HostGeometry {
        vertices: vertex_buffer.clone(),
        indices: index_buffer.clone(),
        index_format: wgpu::IndexFormat::Uint32,
        layout: VertexLayout { stride: 40, position_offset: 24, normal_offset: 0 },
        draws,
        bounds: scene.bounds(),
        triangles: scene.triangles(),
        triangle_albedo: scene.triangle_albedo(),
    };

    // The host's targets: its G-buffer in formats the GI reads, and the GI's output.
    let position = target(device, "host_position", size, wgpu::TextureFormat::Rgba32Float);
    let normal = target(device, "host_normal", size, wgpu::TextureFormat::Rgba16Float);
    let albedo = target(device, "host_albedo", size, wgpu::TextureFormat::Rgba16Float);
    let depth = target(device, "host_depth", size, wgpu::TextureFormat::Depth32Float);
    let indirect = target(device, "host_indirect", size, OUTPUT_FORMAT);
    let linear = target(device, "host_linear", size, wgpu::TextureFormat::Rgba32Float);
    let (position_v, normal_v, albedo_v, depth_v) =
        (view(&position), view(&normal), view(&albedo), view(&depth));
    let (indirect_v, linear_v) = (view(&indirect), view(&linear));

    let gbuffer = GBufferViews { position: &position_v, normal: &normal_v, albedo: &albedo_v, size };
    let frame = GiFrame { gbuffer, shadow_mask: None };
    let mut gi = Gi::new(device, queue, settings, LightGeometry::Host(geometry), frame)?;

    // The host's pipelines.
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("host_shader"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("host_frame"),
        size: std::mem::size_of::<FrameUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let gbuffer_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("host_gbuffer_pipeline"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_gbuffer"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 40,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3],
            })],
        },
        primitive: Default::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_gbuffer"),
            compilation_options: Default::default(),
            targets: &[
                Some(wgpu::TextureFormat::Rgba32Float.into()),
                Some(wgpu::TextureFormat::Rgba16Float.into()),
                Some(wgpu::TextureFormat::Rgba16Float.into()),
            ],
        }),
        multiview_mask: None,
        cache: None,
    });
    let composite_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("host_composite_pipeline"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_fullscreen"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_composite"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::TextureFormat::Rgba32Float.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    let gbuffer_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("host_gbuffer_group"),
        layout: &gbuffer_pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: frame_buffer.as_entire_binding() }],
    });
    let composite_frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("host_composite_frame_group"),
        layout: &composite_pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: frame_buffer.as_entire_binding() }],
    });
    // The GI draws the light's view from our geometry, so its RSM depth is our shadow map.
    let shadow_map = gi.rsm().ok_or_else(|| birsm::Error::InvalidSettings("the GI drew no RSM".into()))?;
    let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("host_shadow_sampler"),
        compare: Some(wgpu::CompareFunction::LessEqual),
        ..Default::default()
    });
    let composite_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("host_composite_group"),
        layout: &composite_pipeline.get_bind_group_layout(1),
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&position_v) },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&normal_v) },
            wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&albedo_v) },
            wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&indirect_v) },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: wgpu::BindingResource::TextureView(&shadow_map.depth.layers[0]),
            },
            wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::Sampler(&shadow_sampler) },
        ],
    });

    // One frame: the GI's parameters, the light's view, the host's G-buffer, the GI's indirect
    // light, the host's composite.
    let camera = GiCamera::new(&scene.camera, size, &scene.bounds());
    gi.prepare(&camera, &scene.lights)?;
    queue.write_buffer(&frame_buffer, 0, bytemuck::bytes_of(&frame_uniform(&camera, &gi, &scene.lights[0])));
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("host_frame") });
    let mut rec = Recorder::new(device, queue, &mut encoder, None);
    gi.encode_rsm(&mut rec);
    rec.pass("gbuffer", |encoder| {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("host_gbuffer_pass"),
            color_attachments: &[attachment(&position_v), attachment(&normal_v), attachment(&albedo_v)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_v,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&gbuffer_pipeline);
        pass.set_bind_group(0, &gbuffer_group, &[]);
        pass.set_vertex_buffer(0, vertex_buffer.slice(..));
        pass.set_index_buffer(index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..indices.len() as u32, 0, 0..1);
    });
    gi.encode_indirect(&mut rec, &indirect_v);
    rec.pass("composite", |encoder| {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("host_composite_pass"),
            color_attachments: &[attachment(&linear_v)],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&composite_pipeline);
        pass.set_bind_group(0, &composite_frame_group, &[]);
        pass.set_bind_group(1, &composite_group, &[]);
        pass.draw(0..3, 0..1);
    });
    rec.finish();
    queue.submit([encoder.finish()]);
    Ok(HostImages {
        indirect: birsm::image_io::read_hdr(device, queue, &indirect)?,
        linear: birsm::image_io::read_hdr(device, queue, &linear)?,
    })
}

/// A preview: linear radiance clamped to 1, sRGB-encoded.
fn to_png(img: &HdrImage) -> LdrImage {
    let srgb = |v: f32| {
        let v = v.clamp(0.0, 1.0);
        let s = if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
        (s * 255.0 + 0.5) as u8
    };
    let bytes = img.pixels.iter().flat_map(|p| [srgb(p[0]), srgb(p[1]), srgb(p[2]), 255]).collect();
    LdrImage { width: img.width, height: img.height, bytes }
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let technique: birsm::Technique = args.next().as_deref().unwrap_or("birsm").parse()?;
    let out = args.next();
    let gpu = GpuContext::new()?;
    let scene = Scene::builtin("cornell")?;
    let size = (256, 256);
    let settings = RenderSettings { technique, ..Default::default() };
    let host = render_host(&gpu, &scene, &settings, size)?;
    let mut own = birsm::Offscreen::new(&gpu, scene, settings, size)?;
    own.render()?;
    let (indirect, linear) = (own.read_indirect()?, own.read_linear()?);
    println!(
        "{technique} at {}x{}: host vs `birsm render`, rel. RMSE: indirect {:.2e}, final {:.3}",
        size.0,
        size.1,
        host.indirect.relative_rmse(&indirect),
        host.linear.relative_rmse(&linear)
    );
    if let Some(out) = out {
        to_png(&host.linear).write_png(out.as_ref())?;
    }
    Ok(())
}
