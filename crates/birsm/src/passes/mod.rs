//! The passes of the frame recipe, one folder each with its WGSL beside it. A pass owns its
//! pipeline and bind-group layout (made once); the textures it writes live in a `…Targets`
//! struct that is rebuilt only when its size changes.

pub mod composite;
pub mod gbuffer;
pub mod lighting;
pub mod lpv_gather;
pub mod lpv_inject;
pub mod lpv_propagate;
pub mod rsm;
pub mod rsm_gather;
pub mod shadow;

/// A 2D texture and its default view.
#[derive(Debug)]
pub struct Target {
    /// The texture.
    pub texture: wgpu::Texture,
    /// A view of all of it.
    pub view: wgpu::TextureView,
}

impl Target {
    /// A single-mip 2D texture of `width × height`.
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        (width, height): (u32, u32),
        format: wgpu::TextureFormat,
        usage: wgpu::TextureUsages,
    ) -> Self {
        let texture = texture_2d(device, label, (width, height), 1, format, usage);
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some(&format!("{label}_view")),
            ..Default::default()
        });
        Self { texture, view }
    }
}

/// A single-mip 2D texture of `layers` layers.
pub(crate) fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    layers: u32,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: layers },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// A `width × height` single-mip 2D texture of `format` holding `bytes` (rows of texels), and
/// its view: constant tables that shaders read at computed indices, where lavapipe would load a
/// storage buffer lane by lane.
pub(crate) fn data_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    format: wgpu::TextureFormat,
    [width, height]: [u32; 2],
    bytes: &[u8],
) -> wgpu::TextureView {
    let texture = wgpu::util::DeviceExt::create_texture_with_data(
        device,
        queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: width.max(1), height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytes,
    );
    texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some(&format!("{label}_view")),
        ..Default::default()
    })
}

/// A single-mip 2D array texture, one layer per light view (shadow maps, RSMs).
#[derive(Debug)]
pub struct LayeredTarget {
    /// The texture.
    pub texture: wgpu::Texture,
    /// A `D2Array` view of every layer, for the passes that read it.
    pub view: wgpu::TextureView,
    /// A `D2` view of each layer, to render into.
    pub layers: Vec<wgpu::TextureView>,
}

impl LayeredTarget {
    /// `layers` layers of `width × height`.
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        (width, height): (u32, u32),
        layers: u32,
        format: wgpu::TextureFormat,
        usage: wgpu::TextureUsages,
    ) -> Self {
        let texture = texture_2d(device, label, (width, height), layers, format, usage);
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some(&format!("{label}_view")),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let layers = (0..layers)
            .map(|i| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some(&format!("{label}_layer{i}")),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: i,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        Self { texture, view, layers }
    }
}

/// One bind group per light view, `0..views`, of a scene-rasterising pass (`layout` as
/// [`scene_layout`]): view v of the light buffer and the scene's materials.
pub(crate) fn light_view_groups(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    lights: &wgpu::Buffer,
    views: usize,
    scene: &crate::gpu_scene::GpuScene,
) -> Vec<wgpu::BindGroup> {
    (0..views)
        .map(|v| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(&format!("{label}{v}")),
                layout,
                entries: &with_materials(light_view_entry(0, lights, v), scene),
            })
        })
        .collect()
}

/// The light buffer's view `view` alone (`shaders/light.wgsl` `Light`), for the passes that
/// draw one light view.
pub(crate) fn light_view_entry(binding: u32, lights: &wgpu::Buffer, view: usize) -> wgpu::BindGroupEntry<'_> {
    let stride = crate::uniforms::LIGHT_VIEW_STRIDE;
    wgpu::BindGroupEntry {
        binding,
        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: lights,
            offset: view as u64 * stride,
            size: wgpu::BufferSize::new(stride),
        }),
    }
}

/// Usage of a render target that later passes read and tests copy back.
pub const READABLE_TARGET: wgpu::TextureUsages = wgpu::TextureUsages::RENDER_ATTACHMENT
    .union(wgpu::TextureUsages::TEXTURE_BINDING)
    .union(wgpu::TextureUsages::COPY_SRC);

/// Bind-group-layout entry of an unfilterable 2D float texture read with `textureLoad`.
pub(crate) fn texture_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    texture_entry_dim(binding, visibility, wgpu::TextureViewDimension::D2, false)
}

/// An unfilterable float `texture_2d_array` (the RSM's layers, one per light view).
pub(crate) fn layers_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    texture_entry_dim(binding, visibility, wgpu::TextureViewDimension::D2Array, false)
}

/// Bind-group-layout entry of a pass's parameter block (camera, light, settings): a read-only
/// storage buffer, `var<storage, read>` in WGSL.
///
/// Not a uniform buffer, on purpose: Mesa's lavapipe up to at least 22.3 (Debian 12's, the
/// driver of every machine without a GPU) "inlines" uniform-buffer values that feed branches
/// and loop bounds — each time a pipeline is bound it compiles a new specialised copy of the
/// shader with LLVM and never frees it. A frame then costs a shader compile per such pipeline
/// and ~1 MB of memory that is never returned (measured: `birsm soak --technique direct`,
/// 160×90, grew 1.2 MB a frame and ran at 126 fps; with storage buffers it stays flat and runs
/// at 312 fps). Storage buffers are not inlined. On GPUs the difference is a few loads per
/// invocation from a buffer that stays in cache. Test: `tests/leak.rs`.
pub(crate) fn params_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    storage_entry(binding, visibility)
}

/// Where a full-screen pass reads its parameter block: its vertex stage, which hands the block to
/// the fragments as flat varyings (`shaders/fullscreen.wgsl`): lavapipe loads a storage buffer
/// lane by lane in a fragment shader, ~3–4 ms per float read in a 1280 × 720 pass.
pub(crate) const FULLSCREEN_PARAMS: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX;

/// Usage of a parameter-block buffer (see [`params_entry`]): written by `queue.write_buffer`.
pub(crate) const PARAMS_USAGE: wgpu::BufferUsages =
    wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_DST);

/// Bind-group-layout entry of a read-only storage buffer.
pub(crate) fn storage_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// Bind-group entry of a texture view.
pub(crate) fn view_entry(binding: u32, view: &wgpu::TextureView) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource: wgpu::BindingResource::TextureView(view) }
}

/// Bind-group entry of a whole buffer.
pub(crate) fn buffer_entry(binding: u32, buffer: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource: buffer.as_entire_binding() }
}

/// A pipeline that rasterises the scene's vertex buffer (`vs_main`, and `fs_main` into
/// `targets` unless there are none: depth only). No culling: one-sided surfaces still occlude,
/// and their back faces are shaded black by the fragment shaders, as in Mitsuba.
pub(crate) fn scene_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    depth: wgpu::DepthStencilState,
    targets: &[wgpu::TextureFormat],
    scene: SceneFeatures,
) -> wgpu::RenderPipeline {
    let vertex = ("vs_main", crate::gpu_scene::Vertex::LAYOUT);
    vertex_pipeline(device, label, module, layout, depth, targets, scene, vertex)
}

/// [`scene_pipeline`] with another vertex entry point and buffer layout (a host renderer's
/// geometry, `crate::gi::HostGeometry`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn vertex_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    depth: wgpu::DepthStencilState,
    targets: &[wgpu::TextureFormat],
    scene: SceneFeatures,
    (entry, buffer): (&str, wgpu::VertexBufferLayout<'_>),
) -> wgpu::RenderPipeline {
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(&format!("{label}_layout")),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    let targets: Vec<_> = targets.iter().map(|f| Some(wgpu::ColorTargetState::from(*f))).collect();
    let constants = [("MATERIAL_TEXTURES", if scene.textured { 1.0 } else { 0.0 })];
    let options = wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() };
    // Depth-only passes need a fragment shader only to cut out alpha-masked texels.
    let fragment = !targets.is_empty() || scene.cutouts;
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(entry),
            compilation_options: options.clone(),
            buffers: &[Some(buffer)],
        },
        primitive: wgpu::PrimitiveState { front_face: wgpu::FrontFace::Ccw, ..Default::default() },
        depth_stencil: Some(depth),
        multisample: Default::default(),
        fragment: fragment.then(|| wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: options,
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

pub use crate::gpu_scene::SceneFeatures;

/// Bind-group-layout entry of a filtering sampler.
pub(crate) fn sampler_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

/// A trilinear, clamp-to-edge sampler (for the light volumes and grids).
pub(crate) fn linear_sampler(device: &wgpu::Device, label: &str) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(label),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    })
}

/// Group 0 of the volume gathers (BIRSM, LPV): G-buffer position, normal and albedo, the direct
/// image (shadow mask in alpha) and the gather's parameters.
pub(crate) fn gather_frame_layout(device: &wgpu::Device, label: &str) -> wgpu::BindGroupLayout {
    let f = wgpu::ShaderStages::FRAGMENT;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[
            texture_entry(0, f),
            texture_entry(1, f),
            texture_entry(2, f),
            texture_entry(3, f),
            params_entry(4, FULLSCREEN_PARAMS),
        ],
    })
}

/// A bind group of [`gather_frame_layout`].
pub(crate) fn bind_gather_frame(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    gbuffer: gbuffer::GBufferViews<'_>,
    direct: &wgpu::TextureView,
    params: &wgpu::Buffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[
            view_entry(0, gbuffer.position),
            view_entry(1, gbuffer.normal),
            view_entry(2, gbuffer.albedo),
            view_entry(3, direct),
            buffer_entry(4, params),
        ],
    })
}

/// The layout of a scene-rasterising pass (shadow, RSM, G-buffer): its uniform at 0 (seen by
/// `uniform_stages`), then the materials, base-colour textures and their sampler at 1–3
/// (`shaders/material.wgsl`).
pub(crate) fn scene_layout(
    device: &wgpu::Device,
    label: &str,
    uniform_stages: wgpu::ShaderStages,
) -> wgpu::BindGroupLayout {
    let f = wgpu::ShaderStages::FRAGMENT;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[
            params_entry(0, uniform_stages),
            // The materials: read by the vertex stage, handed on flat (shaders/scene_vertex.wgsl).
            storage_entry(1, wgpu::ShaderStages::VERTEX),
            texture_entry_dim(2, f, wgpu::TextureViewDimension::D2Array, true),
            sampler_entry(3, f),
        ],
    })
}

/// `first` followed by the scene's material bindings 1–3.
pub(crate) fn with_materials<'a>(
    first: wgpu::BindGroupEntry<'a>,
    scene: &'a crate::gpu_scene::GpuScene,
) -> [wgpu::BindGroupEntry<'a>; 4] {
    [
        first,
        buffer_entry(1, &scene.materials),
        view_entry(2, &scene.textures_view),
        wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(&scene.sampler) },
    ]
}

/// Draws the scene (`draw` issues its draws) into cleared colour targets and a cleared depth
/// target.
pub(crate) fn draw_scene(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
    draw: impl FnOnce(&mut wgpu::RenderPass<'_>),
    colors: &[&wgpu::TextureView],
    depth: &wgpu::TextureView,
) {
    let colors: Vec<_> = colors.iter().map(|v| cleared(v)).collect();
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &colors,
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[]);
    draw(&mut pass);
}

/// Bind-group-layout entry of a write-only `rgba16float` storage texture.
pub(crate) fn storage_texture_entry(
    binding: u32,
    dimension: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format: wgpu::TextureFormat::Rgba16Float,
            view_dimension: dimension,
        },
        count: None,
    }
}

/// Bind-group-layout entry of an unsigned-integer 2D texture (`texture_2d<u32>`, read with
/// `textureLoad`).
pub(crate) fn uint_texture_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Uint,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// Bind-group-layout entry of a float texture of any dimension, `filterable` when a filtering
/// sampler reads it (else it is read with `textureLoad`).
pub(crate) fn texture_entry_dim(
    binding: u32,
    visibility: wgpu::ShaderStages,
    dimension: wgpu::TextureViewDimension,
    filterable: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: dimension,
            multisampled: false,
        },
        count: None,
    }
}

/// Bind-group-layout entry of a storage buffer, read-only or read-write.
pub(crate) fn storage_entry_rw(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A compute pipeline over one bind group.
pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    entry: &str,
    layout: &wgpu::BindGroupLayout,
) -> wgpu::ComputePipeline {
    compute_pipeline_with(device, label, module, entry, &[layout], &[])
}

/// A compute pipeline over several bind groups (group i = `layouts[i]`) with values for the
/// module's `override` constants (a pipeline per combination: a CPU driver runs both sides of a branch, a constant
/// one is folded away).
pub(crate) fn compute_pipeline_with(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    entry: &str,
    layouts: &[&wgpu::BindGroupLayout],
    constants: &[(&str, f64)],
) -> wgpu::ComputePipeline {
    let layouts: Vec<_> = layouts.iter().map(|l| Some(*l)).collect();
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(&format!("{label}_layout")),
        bind_group_layouts: &layouts,
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
        cache: None,
    })
}

/// Records one compute dispatch per bind group, `groups[i]` workgroups for `bind_groups[i]`.
pub(crate) fn dispatch(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::ComputePipeline,
    work: &[(&wgpu::BindGroup, [u32; 3])],
) {
    let mut pass = encoder
        .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(label), timestamp_writes: None });
    pass.set_pipeline(pipeline);
    for (bind_group, [x, y, z]) in work {
        pass.set_bind_group(0, *bind_group, &[]);
        pass.dispatch_workgroups(*x, *y, *z);
    }
}

/// A fullscreen-triangle render pipeline (`vs_main` of `shaders/fullscreen.wgsl`, fragment
/// entry `entry`) over the bind groups `layouts`, writing `targets`, with values for the
/// fragment stage's `override` constants.
pub(crate) fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    entry: &str,
    layouts: &[&wgpu::BindGroupLayout],
    targets: &[wgpu::TextureFormat],
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    let layouts: Vec<_> = layouts.iter().map(|l| Some(*l)).collect();
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(&format!("{label}_layout")),
        bind_group_layouts: &layouts,
        immediate_size: 0,
    });
    let targets: Vec<_> = targets.iter().map(|f| Some(wgpu::ColorTargetState::from(*f))).collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
            targets: &targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The two pipelines of a volume gather into the indirect image, one per reconstruction:
/// `[trilinear, cubic]` from the entry points `{prefix}_trilinear` and `{prefix}_cubic` of
/// `module`.
pub(crate) fn filter_pipelines(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    prefix: &str,
    layouts: &[&wgpu::BindGroupLayout],
) -> [wgpu::RenderPipeline; 2] {
    ["trilinear", "cubic"].map(|filter| {
        let label = format!("{label}_{filter}_pipeline");
        let format = rsm_gather::INDIRECT_FORMAT;
        fullscreen_pipeline(device, &label, module, &format!("{prefix}_{filter}"), layouts, &[format], &[])
    })
}

/// Draws the fullscreen triangle into cleared `targets` with `bind_groups` at groups 0, 1, ….
pub(crate) fn draw_fullscreen(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    pipeline: &wgpu::RenderPipeline,
    bind_groups: &[&wgpu::BindGroup],
    targets: &[&wgpu::TextureView],
) {
    let attachments: Vec<_> = targets.iter().map(|v| cleared(v)).collect();
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &attachments,
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(pipeline);
    for (i, group) in bind_groups.iter().enumerate() {
        pass.set_bind_group(i as u32, *group, &[]);
    }
    pass.draw(0..3, 0..1);
}

/// A colour attachment that is cleared to zero and stored.
pub(crate) fn cleared(view: &wgpu::TextureView) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            store: wgpu::StoreOp::Store,
        },
    })
}

/// Clears `view` to zero (a render pass that draws nothing).
pub(crate) fn clear(encoder: &mut wgpu::CommandEncoder, label: &str, view: &wgpu::TextureView) {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[cleared(view)],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
}
