//! The GPU side of LPV: the light, accumulated and geometry grids, the injection sums, their
//! parameters and bind groups, built for one set of settings (rebuilt when they change) and
//! encoded by the frame recipe in [`crate::Renderer::render`].

use super::reference::{fixed_point_scale, geometry_fixed_point_scale};
use super::{LpvGrid, LpvSettings, VolumeFilter};
use crate::passes::gbuffer::GBufferViews;
use crate::passes::lpv_gather::{LpvGatherParams, LpvGatherPass};
use crate::passes::lpv_inject::{LpvInjectPass, LpvParams, GRID_FORMAT};
use crate::passes::lpv_propagate::LpvPropagatePass;
use crate::passes::rsm::RsmViews;

/// LPV's pipelines, built once.
#[derive(Debug)]
pub struct LpvPasses {
    /// Injection and resolve.
    pub inject: LpvInjectPass,
    /// Propagation.
    pub propagate: LpvPropagatePass,
    /// Gather.
    pub gather: LpvGatherPass,
}

impl LpvPasses {
    /// Builds every LPV pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        Self {
            inject: LpvInjectPass::new(device),
            propagate: LpvPropagatePass::new(device),
            gather: LpvGatherPass::new(device),
        }
    }
}

/// Most camera samples per side injected into the geometry volume (a stride over the pixels
/// keeps the fixed-point sums bounded).
pub const MAX_CAMERA_SAMPLES: u32 = 512;

/// A grid texture and its view.
#[derive(Debug)]
pub struct GridTexture {
    /// The 3D texture.
    pub texture: wgpu::Texture,
    /// Its view.
    pub view: wgpu::TextureView,
}

impl GridTexture {
    fn new(device: &wgpu::Device, label: &str, size: (u32, u32, u32)) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: size.2 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: GRID_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::STORAGE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view =
            texture.create_view(&wgpu::TextureViewDescriptor { label: Some(label), ..Default::default() });
        Self { texture, view }
    }
}

/// LPV's textures, buffers and bind groups for one set of settings.
#[derive(Debug)]
pub struct LpvResources {
    /// The settings these were built for.
    pub settings: LpvSettings,
    /// The RSM resolution they were built for.
    pub rsm_resolution: u32,
    /// The RSM's layers (light views) they were built for.
    pub rsm_layers: u32,
    /// The grid.
    pub grid: LpvGrid,
    /// Light grids, ping-ponged (3n × n × n: channel ch of cell x at x + ch·n).
    pub light: [GridTexture; 2],
    /// Accumulated grids, ping-ponged.
    pub accum: [GridTexture; 2],
    /// The geometry volume, (n + 1)³.
    pub geometry: GridTexture,
    sums: [wgpu::Buffer; 2],
    params: wgpu::Buffer,
    params_first: wgpu::Buffer,
    gather_params: wgpu::Buffer,
    inject_group: wgpu::BindGroup,
    output_group: wgpu::BindGroup,
    /// Iteration 1, iterations 3, 5, … and 2, 4, ….
    propagate_groups: [wgpu::BindGroup; 3],
    gather_frame_group: wgpu::BindGroup,
    gather_grid_group: wgpu::BindGroup,
    camera_samples: (u32, u32),
}

fn uniform(device: &wgpu::Device, label: &str, size: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size as u64,
        usage: crate::passes::PARAMS_USAGE,
        mapped_at_creation: false,
    })
}

impl LpvResources {
    /// Allocates everything for `settings` (validated) over `grid`.
    pub fn new(
        device: &wgpu::Device,
        passes: &LpvPasses,
        settings: &LpvSettings,
        grid: LpvGrid,
        rsm: RsmViews<'_>,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
    ) -> Self {
        let n = grid.n;
        let light =
            std::array::from_fn(|i| GridTexture::new(device, &format!("lpv_light_{i}"), (3 * n, n, n)));
        let accum =
            std::array::from_fn(|i| GridTexture::new(device, &format!("lpv_accum_{i}"), (3 * n, n, n)));
        let geometry = GridTexture::new(device, "lpv_geometry", (n + 1, n + 1, n + 1));
        let cells = (n * n * n) as u64;
        let gv_cells = ((n + 1) * (n + 1) * (n + 1)) as u64;
        let buffer = |label: &str, bytes: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let sums =
            [buffer("lpv_light_sums", cells * 12 * 4), buffer("lpv_geometry_sums", 2 * gv_cells * 4 * 4)];
        let params = uniform(device, "lpv_params", std::mem::size_of::<LpvParams>());
        let params_first = uniform(device, "lpv_params_first_step", std::mem::size_of::<LpvParams>());
        let gather_params = uniform(device, "lpv_gather_params", std::mem::size_of::<LpvGatherParams>());
        let inject_group = passes.inject.bind(device, rsm, gbuffer, &sums[0], &sums[1], &params);
        let output_group = passes.inject.bind_output(device, &light[0].view, &accum[0].view, &geometry.view);
        let p = &passes.propagate;
        // Iteration 1 reads grid 0 without occlusion; odd ones read 0, even ones read 1.
        let step = |from: usize, params: &wgpu::Buffer| {
            let to = 1 - from;
            p.bind(
                device,
                &light[from].view,
                &accum[from].view,
                &geometry.view,
                &light[to].view,
                &accum[to].view,
                params,
            )
        };
        let propagate_groups = [step(0, &params_first), step(0, &params), step(1, &params)];
        // The last iteration writes grid `iterations % 2` (see `result_index`).
        let gather_grid_group =
            passes.gather.bind_grid(device, &accum[(settings.iterations % 2) as usize].view);
        let gather_frame_group = passes.gather.bind_frame(device, gbuffer, direct, &gather_params);
        let (w, h) = gbuffer.size;
        Self {
            settings: settings.clone(),
            rsm_resolution: rsm.resolution,
            rsm_layers: rsm.layers,
            grid,
            light,
            accum,
            geometry,
            sums,
            params,
            params_first,
            gather_params,
            inject_group,
            output_group,
            propagate_groups,
            gather_frame_group,
            gather_grid_group,
            camera_samples: camera_samples(w, h),
        }
    }

    /// Rebinds what reads the frame's targets after a resize.
    pub fn rebind_frame(
        &mut self,
        device: &wgpu::Device,
        passes: &LpvPasses,
        rsm: RsmViews<'_>,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
    ) {
        self.inject_group =
            passes.inject.bind(device, rsm, gbuffer, &self.sums[0], &self.sums[1], &self.params);
        self.gather_frame_group = passes.gather.bind_frame(device, gbuffer, direct, &self.gather_params);
        self.camera_samples = camera_samples(gbuffer.size.0, gbuffer.size.1);
    }

    /// Writes this frame's parameters: the camera (for the geometry volume's camera surfels), the
    /// RSM's flux scale and the `shadowed` mode.
    pub fn write_params(
        &self,
        queue: &wgpu::Queue,
        camera_position: glam::Vec3,
        pixel_angle: f32,
        size: (u32, u32),
        flux_scale: f32,
        shadowed: bool,
    ) {
        let g = &self.grid;
        let stride = stride(size.0, size.1);
        let texels = self.rsm_resolution * self.rsm_resolution * self.rsm_layers;
        let surfels = texels.max(self.camera_samples.0 * self.camera_samples.1);
        let mut p = LpvParams {
            grid: g.min.extend(g.cell).to_array(),
            cells: g.n,
            rsm_resolution: self.rsm_resolution,
            stride,
            occlusion: self.settings.occlusion as u32,
            scales: [fixed_point_scale(texels), geometry_fixed_point_scale(surfels), pixel_angle, 0.0],
            camera: camera_position.extend(1.0).to_array(),
        };
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        p.occlusion = 0;
        queue.write_buffer(&self.params_first, 0, bytemuck::bytes_of(&p));
        let gather = LpvGatherParams {
            grid: g.min.extend(g.cell).to_array(),
            cells: g.n,
            shadowed: shadowed as u32,
            damping: self.settings.damping as u32,
            unused: 0,
            scale: [self.settings.intensity / flux_scale, 0.0, 0.0, 0.0],
        };
        queue.write_buffer(&self.gather_params, 0, bytemuck::bytes_of(&gather));
    }

    /// Injection (light; geometry when occlusion is on) and resolve.
    pub fn encode_inject(&self, encoder: &mut wgpu::CommandEncoder, passes: &LpvPasses) {
        passes.inject.encode(
            encoder,
            [&self.sums[0], &self.sums[1]],
            self.grid.n,
            (self.rsm_resolution, self.rsm_layers),
            self.camera_samples,
            self.settings.occlusion,
            &self.inject_group,
            &self.output_group,
        );
    }

    /// The propagation iterations.
    pub fn encode_propagate(&self, encoder: &mut wgpu::CommandEncoder, passes: &LpvPasses) {
        if self.settings.iterations == 0 {
            return;
        }
        let groups: Vec<&wgpu::BindGroup> = (1..=self.settings.iterations)
            .map(|k| match k {
                1 => &self.propagate_groups[0],
                k if k % 2 == 1 => &self.propagate_groups[1],
                _ => &self.propagate_groups[2],
            })
            .collect();
        passes.propagate.encode(encoder, self.grid.n, &groups);
    }

    /// The gather into `out`.
    pub fn encode_gather(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        passes: &LpvPasses,
        out: &wgpu::TextureView,
        filter: VolumeFilter,
    ) {
        let cubic = filter == VolumeFilter::Cubic;
        passes.gather.encode(encoder, out, &self.gather_frame_group, &self.gather_grid_group, cubic);
    }

    /// Which of the two accumulated grids ([`LpvResources::accum`]) the last iteration wrote,
    /// and the gather reads.
    pub fn result_index(&self) -> usize {
        (self.settings.iterations % 2) as usize
    }
}

fn stride(w: u32, h: u32) -> u32 {
    w.max(h).div_ceil(MAX_CAMERA_SAMPLES).max(1)
}

fn camera_samples(w: u32, h: u32) -> (u32, u32) {
    let s = stride(w, h);
    (w.div_ceil(s), h.div_ceil(s))
}
