//! The GPU side of BIRSM: the slice images, the light volume, their parameter buffers and bind
//! groups, built for one set of settings (rebuilt when they change) and encoded by
//! [`crate::gi::Gi::encode_indirect`]: bounce 1's [`LightStages`], the [`Bounces`] after it, the
//! gather.

use super::opacity::Opacity;
use super::reference::{family_irradiance_scale, fixed_point_scale, transfer_lods};
use super::{injection_level, merge_cells, transfer_groups};
use super::{
    moment_aspect, moment_unit, BirsmSettings, GatherResolution, Injection, Receiver, SceneVolume,
    VolumeFilter, MOMENT_SCALE_DIVISOR,
};
use crate::passes::gbuffer::GBufferViews;
use crate::passes::rsm::RsmViews;
use crate::techniques::birsm::birsm_cube::{AmbientCube, AmbientCubePass, CubeParams, CUBE_PAD};
use crate::techniques::birsm::birsm_gather::{BirsmGatherParams, BirsmGatherPass, HalfGroups, HalfTargets};
use crate::techniques::birsm::bounce::{
    bounce_settings, sample_surfaces, BounceParams, BouncePass, SurfelSet, Surfels, MAX_SURFELS,
    SAMPLES_PER_CELL,
};
use crate::techniques::birsm::inject::{
    InjectParams, InjectPass, MergeGroups, MergedRsm, ReduceParams, ResolveParams, SliceImages,
};
use crate::techniques::birsm::mips::MipsPass;
use crate::techniques::birsm::propagate::{
    LightVolume, OpacityTextures, PropagateParams, PropagatePass, Specialised, TransferPlanes,
};
use crate::timing::Recorder;
use bytemuck::Zeroable as _;
use wgpu::util::DeviceExt;

/// The BIRSM passes, built once.
#[derive(Debug)]
pub struct BirsmPasses {
    /// Injection and resolve.
    pub inject: InjectPass,
    /// Mip chains.
    pub mips: MipsPass,
    /// Propagation transfer.
    pub propagate: PropagatePass,
    /// Ambient cube (with directional transfer).
    pub cube: AmbientCubePass,
    /// Gather.
    pub gather: BirsmGatherPass,
    /// Reflection and sums of the bounces after the first.
    pub bounce: BouncePass,
}

impl BirsmPasses {
    /// Builds every pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        Self {
            inject: InjectPass::new(device),
            mips: MipsPass::new(device),
            propagate: PropagatePass::new(device),
            cube: AmbientCubePass::new(device),
            gather: BirsmGatherPass::new(device),
            bounce: BouncePass::new(device),
        }
    }
}

/// The light-dependent stages of one light volume, built for one set of settings: injection of
/// a set of VPLs (the RSM's texels for bounce 1, the surface samples for the bounces after it)
/// → mips → propagation → ambient cube. What the static-light cache keeps.
#[derive(Debug)]
pub struct LightStages {
    /// Slice images with mips.
    pub slices: SliceImages,
    /// The light volume.
    pub light: LightVolume,
    /// The scene's opacity (placeholders without occlusion).
    pub opacity: OpacityTextures,
    /// The propagation's transfer groups and their sums.
    pub planes: TransferPlanes,
    /// The ambient cube, with directional transfer.
    pub cube: Option<AmbientCube>,
    /// The settings these were built for (the slice resolution is the bounces' own).
    settings: BirsmSettings,
    /// Texels per side and layers of the VPL textures injected.
    vpls: (u32, u32),
    /// The cube's parameters per normal, and bind groups.
    cube_work: Option<(wgpu::Buffer, wgpu::BindGroup)>,
    inject_group: wgpu::BindGroup,
    /// The reduction's levels ([`BirsmSettings::rsm_block`] = 2^levels), finest first, and their
    /// bind groups.
    merge: Vec<MergeGroups>,
    resolve_groups: [wgpu::BindGroup; 6],
    mip_groups: [Vec<wgpu::BindGroup>; 6],
    moment_mip_groups: Option<[Vec<wgpu::BindGroup>; 6]>,
    propagate_groups: [[wgpu::BindGroup; 3]; 6],
    special: Specialised,
    // Kept alive for the bind groups.
    _buffers: Vec<wgpu::Buffer>,
}

fn uniform(device: &wgpu::Device, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytes,
        usage: crate::passes::PARAMS_USAGE,
    })
}

impl LightStages {
    /// Allocates and binds the stages for `settings` (validated) over the scene box `volume`,
    /// injecting `vpls`; `opacity` is the scene's for this slicing, needed with
    /// [`BirsmSettings::occlusion`]. The injection's fixed point holds the flux of
    /// `vpl_bound` VPLs of stored flux 1 ([`fixed_point_scale`]).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        passes: &BirsmPasses,
        opacity: Option<&Opacity>,
        settings: &BirsmSettings,
        volume: SceneVolume,
        vpls: RsmViews<'_>,
        vpl_bound: u32,
    ) -> Self {
        let first_level = injection_level(&volume, settings);
        let slices = SliceImages::new(device, settings, first_level);
        let light = LightVolume::new(device, settings);
        let scene_opacity = opacity.filter(|_| settings.occlusion);
        // The opacity grid's resolution, the slice-image level its level 0 is, and its levels
        // (unused without occlusion).
        let opacity_grid = scene_opacity.map_or([0; 4], |o| {
            let a = &o.axes[0];
            let offset = (settings.slice_resolution / a.resolution as u32).trailing_zeros();
            [a.resolution as u32, offset, a.levels.len() as u32, 0]
        });
        let opacity = OpacityTextures::new(device, queue, scene_opacity);
        let inv = volume.size.recip();
        let scale = fixed_point_scale(vpl_bound);
        let moment_scale = scale / MOMENT_SCALE_DIVISOR;
        let (aspect, unit) = (moment_aspect(&volume), moment_unit(settings));
        let inject_params = InjectParams {
            volume_min: volume.min.extend(0.0).to_array(),
            volume_inv_size: inv.extend(0.0).to_array(),
            slices: settings.slices,
            resolution: settings.slice_resolution,
            dominant: (settings.injection == Injection::Dominant) as u32,
            rsm_resolution: vpls.resolution,
            scale: [scale, moment_scale, 0.0, 0.0],
            moments: (aspect / unit).extend(0.0).to_array(),
            grid: [slices.resolution, first_level, 0, 0],
        };
        let inject_buffer = uniform(device, "birsm_inject_params", bytemuck::bytes_of(&inject_params));
        let resolve_buffers: [wgpu::Buffer; 6] = std::array::from_fn(|f| {
            let p = ResolveParams {
                slices: settings.slices,
                resolution: slices.resolution,
                negative: (f % 2) as u32,
                axis: (f / 2) as u32,
                scale: [scale, moment_scale, unit, 0.25f32.powi(first_level as i32)],
                aspect: aspect.extend(slices.sparse() as u32 as f32).to_array(),
            };
            uniform(device, "birsm_inject_resolve_params", bytemuck::bytes_of(&p))
        });
        let axis_lods: [Vec<f32>; 3] = std::array::from_fn(|a| transfer_lods(&volume, settings, a));
        let axis_groups = std::array::from_fn(|a| transfer_groups(&axis_lods[a], settings));
        let planes = TransferPlanes::new(device, queue, settings, first_level, &axis_lods, &axis_groups);
        let propagate_buffers: [wgpu::Buffer; 6] = std::array::from_fn(|f| {
            let p = PropagateParams {
                axis: (f / 2) as u32,
                negative: (f % 2) as u32,
                slices: settings.slices,
                transfers: settings.transfers,
                sizes: [
                    settings.slice_resolution,
                    settings.volume_resolution(),
                    settings.mip_levels(),
                    planes.walked[f],
                ],
                opacity: opacity_grid,
                groups: planes.families[f],
                images: [
                    first_level,
                    slices.resolution,
                    planes.samples[f],
                    settings.takes_own_slice() as u32,
                ],
            };
            uniform(device, "birsm_propagate_params", bytemuck::bytes_of(&p))
        });
        let vpl_views = [vpls.position, vpls.normal, vpls.flux];
        let mut buffers = vec![];
        // The reduction's levels, finest first: level i merges the 2 × 2 blocks of level i − 1
        // (the RSM for i = 0).
        let levels = settings.rsm_block.trailing_zeros();
        let mut merged: Vec<MergedRsm> = Vec::new();
        for _ in 0..levels {
            let below = merged.last().map_or(vpls.resolution, |m| m.resolution);
            merged.push(MergedRsm::new(device, below, vpls.layers));
        }
        // Without the reduction the scatter's list of unmerged blocks is a placeholder.
        let no_rest = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("birsm_inject_rest_unused"),
            size: 16,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        // The scatter of level i's VPLs reads level i + 1's merge weights and list of blocks
        // not wholly merged (its fallback); the coarsest level's none.
        let above = |i: usize| {
            merged.get(i).map_or((vpls.position, &no_rest), |m: &MergedRsm| (&m.position.view, &m.rest))
        };
        let inject_group = passes.inject.bind_inject(device, vpl_views, &slices, &inject_buffer, above(0));
        let merge_cells = merge_cells(&volume, settings);
        // Level i's reduction and scatter bind groups (they borrow the levels, which the groups
        // then take).
        let bind: Vec<_> = (0..merged.len())
            .map(|i| {
                let below = if i == 0 { vpls } else { merged[i - 1].views(vpls.layers) };
                let p = ReduceParams {
                    volume_min: volume.min.extend(0.0).to_array(),
                    volume_inv_size: inv.extend(0.0).to_array(),
                    rsm_resolution: below.resolution,
                    merge_cells,
                    unused0: 0,
                    unused1: 0,
                };
                let reduce_buffer = uniform(device, "birsm_inject_reduce_params", bytemuck::bytes_of(&p));
                let merged_params = InjectParams { rsm_resolution: merged[i].resolution, ..inject_params };
                let merged_buffer =
                    uniform(device, "birsm_inject_merged_params", bytemuck::bytes_of(&merged_params));
                let reduce = passes.inject.bind_reduce(device, below, &merged[i], &reduce_buffer);
                let m = merged[i].views(vpls.layers);
                let inject = passes.inject.bind_inject(
                    device,
                    [m.position, m.normal, m.flux],
                    &slices,
                    &merged_buffer,
                    above(i + 1),
                );
                buffers.extend([reduce_buffer, merged_buffer]);
                (reduce, inject)
            })
            .collect();
        let merge: Vec<MergeGroups> = bind
            .into_iter()
            .zip(merged)
            .map(|((reduce, inject), rsm)| MergeGroups { rsm, reduce, inject })
            .collect();
        buffers.push(no_rest);
        let resolve_groups =
            std::array::from_fn(|f| passes.inject.bind_resolve(device, &slices, f, &resolve_buffers[f]));
        let mip_groups = passes.mips.bind(device, &slices, &slices.flux);
        let moment_mip_groups =
            settings.directional.then(|| passes.mips.bind(device, &slices, &slices.moments));
        let special = passes.propagate.pipelines(device, &planes, settings.directional, settings.occlusion);
        let propagate_groups = std::array::from_fn(|f| {
            passes.propagate.bind(device, &slices, &propagate_buffers[f], &light, &opacity, &planes, f)
        });
        let cube =
            settings.directional.then(|| AmbientCube::new(device, "birsm_ambient_cube", settings.slices));
        let cube_work = cube.as_ref().map(|c| {
            let buffer = uniform(device, "birsm_cube_params", bytemuck::bytes_of(&CubeParams::zeroed()));
            let group = passes.cube.bind(device, &light, &buffer, c, &opacity);
            (buffer, group)
        });
        buffers.push(inject_buffer);
        buffers.extend(resolve_buffers);
        buffers.extend(propagate_buffers);
        Self {
            slices,
            light,
            opacity,
            planes,
            cube,
            settings: settings.clone(),
            vpls: (vpls.resolution, vpls.layers),
            cube_work,
            inject_group,
            merge,
            resolve_groups,
            mip_groups,
            moment_mip_groups,
            propagate_groups,
            special,
            _buffers: buffers,
        }
    }

    /// The irradiance per volume unit of the families along x, y, z (the RSM's `flux_scale`
    /// divided out).
    fn family_scale(&self, volume: &SceneVolume, flux_scale: f32) -> [f32; 4] {
        let scale = |a| family_irradiance_scale(volume, &self.settings, a, flux_scale);
        [scale(0), scale(1), scale(2), 0.0]
    }

    /// Writes the ambient cube's per-frame parameters (the RSM's flux scale depends on the light).
    fn write_params(&self, queue: &wgpu::Queue, volume: &SceneVolume, flux_scale: f32) {
        if let Some((buffer, _)) = &self.cube_work {
            let c = CubeParams {
                family_scale: self.family_scale(volume, flux_scale),
                aspect: moment_aspect(volume).extend(0.0).to_array(),
                cells: self.settings.slices,
                hemisphere: (self.settings.receiver == Receiver::Hemisphere) as u32,
                cube_pad: CUBE_PAD,
                occlusion: self.settings.occlusion as u32,
            };
            queue.write_buffer(buffer, 0, bytemuck::bytes_of(&c));
        }
    }

    /// Records the injection (clear, scatter, resolve).
    pub fn encode_inject(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        let (inject, merge) = (&self.inject_group, &self.merge);
        passes.inject.encode(encoder, &self.slices, self.vpls, inject, merge, &self.resolve_groups);
    }

    /// Records the mip chains.
    pub fn encode_mips(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        passes.mips.encode(encoder, &self.slices, &self.mip_groups);
        if let Some(groups) = &self.moment_mip_groups {
            passes.mips.encode(encoder, &self.slices, groups);
        }
    }

    /// Records the propagation transfer.
    pub fn encode_propagate(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        let s = &self.settings;
        let groups = &self.propagate_groups;
        let special = &self.special;
        passes.propagate.encode(
            encoder,
            &self.light,
            &self.planes,
            groups,
            special,
            s.directional,
            s.occlusion,
        );
    }

    /// Records the ambient cube (with directional transfer; nothing without).
    pub fn encode_cube(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        if let (Some(cube), Some((_, group))) = (&self.cube, &self.cube_work) {
            passes.cube.encode(encoder, cube, group);
        }
    }
}

/// The bounces after the first ([`BirsmSettings::bounces`] > 1; techniques/birsm/bounce): the
/// surface samples, the light volume their reflected light is propagated in, and the running
/// sums of the bounces' ambient cubes.
#[derive(Debug)]
pub struct Bounces {
    /// The surface samples.
    pub surfels: Surfels,
    /// Their light volume: slice images of the cube's resolution.
    pub stages: LightStages,
    /// Running sums of the cubes, used in turn: bounce b writes `totals[b % 2]` (bounce 2 the
    /// first); the gather reads the last.
    pub totals: Vec<AmbientCube>,
    params: wgpu::Buffer,
    /// Reflection of bounce 1's cube (bounce 2's source), and of the bounces' own (the rest).
    reflect_groups: [wgpu::BindGroup; 2],
    /// Sum groups of bounces 2..=B.
    sum_groups: Vec<wgpu::BindGroup>,
}

impl Bounces {
    /// The samples' spacing: a cell of the bounces' cube (the geometric mean of its sides) over
    /// [`SAMPLES_PER_CELL`].
    pub fn spacing(volume: &SceneVolume, settings: &BirsmSettings) -> f32 {
        let cell = volume.size / bounce_settings(settings).slices as f32;
        (cell.x * cell.y * cell.z).cbrt() / SAMPLES_PER_CELL
    }

    #[allow(clippy::too_many_arguments)]
    fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        passes: &BirsmPasses,
        opacity: Option<&Opacity>,
        settings: &BirsmSettings,
        volume: SceneVolume,
        first: &AmbientCube,
        set: &SurfelSet,
        rsm_vpls: u32,
    ) -> Self {
        let surfels = Surfels::new(device, queue, set);
        // A bounce reflects less than the light it received, which is at most about the RSM's
        // flux: the fixed point holds four times that.
        let bound = rsm_vpls.saturating_mul(4);
        let stages = LightStages::new(
            device,
            queue,
            passes,
            opacity,
            &bounce_settings(settings),
            volume,
            surfels.vpls(),
            bound,
        );
        let own = stages.cube.as_ref().expect("bounces need directional transfer (validated)");
        let b = settings.bounces;
        // The sums on bounce 1's grid.
        let totals: Vec<_> = (0..(b - 1).min(2))
            .map(|i| AmbientCube::new(device, &format!("birsm_bounce_total{i}"), first.size))
            .collect();
        let params = uniform(device, "birsm_bounce_params", bytemuck::bytes_of(&BounceParams::zeroed()));
        let reflect_groups =
            [first, own].map(|c| passes.bounce.bind_reflect(device, &surfels, &c.view, &params));
        let sum_groups = (2..=b)
            .map(|k| {
                let input = if k == 2 { first } else { &totals[(k as usize - 1) % 2] };
                passes.bounce.bind_sum(device, &input.view, &own.view, &totals[k as usize % 2].view)
            })
            .collect();
        Self { surfels, stages, totals, params, reflect_groups, sum_groups }
    }

    /// The cube the gather reads: the sum of all bounces.
    fn total(&self) -> &AmbientCube {
        &self.totals[(self.sum_groups.len() + 1) % 2]
    }
}

/// Everything BIRSM allocates for one set of settings.
#[derive(Debug)]
pub struct BirsmResources {
    /// The settings these were built for.
    pub settings: BirsmSettings,
    /// RSM resolution they were built for.
    pub rsm_resolution: u32,
    /// RSM layers (light views) they were built for.
    pub rsm_layers: u32,
    /// The scene's normalized box.
    pub volume: SceneVolume,
    /// Bounce 1's light-dependent stages, fed by the RSM.
    pub stages: LightStages,
    /// With more than one bounce: the bounces after the first.
    pub bounces: Option<Bounces>,
    gather_params: wgpu::Buffer,
    gather_volume_group: wgpu::BindGroup,
    gather_frame_group: wgpu::BindGroup,
    /// The gather's group over the RSM for the near field ([`BirsmSettings::near_field`] > 0).
    near: Option<wgpu::BindGroup>,
    /// The half-resolution irradiance ([`GatherResolution::Half`]) and the upsample's group;
    /// allocated either way (a sixteenth of the frame's targets), since the gather resolution can
    /// change without reallocating the light volume.
    half: (HalfTargets, HalfGroups),
}

/// The scene's surfaces, for the bounces: triangles and their albedo.
pub type Surfaces<'a> = (&'a [[glam::Vec3; 3]], &'a [glam::Vec3]);

impl BirsmResources {
    /// Allocates and binds everything for `settings` (validated) over the scene box `volume`;
    /// `opacity` is the scene's for this slicing and for the bounces' ([`bounce_settings`]),
    /// needed with [`BirsmSettings::occlusion`]; `surfaces` are sampled for the bounces
    /// ([`BirsmSettings::bounces`] > 1).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        passes: &BirsmPasses,
        opacity: [Option<&Opacity>; 2],
        settings: &BirsmSettings,
        volume: SceneVolume,
        rsm: RsmViews<'_>,
        surfaces: Surfaces<'_>,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
        light_table: &wgpu::TextureView,
    ) -> Self {
        let rsm_vpls = rsm.resolution * rsm.resolution * rsm.layers;
        let stages = LightStages::new(device, queue, passes, opacity[0], settings, volume, rsm, rsm_vpls);
        let bounces = (settings.bounces > 1).then(|| {
            let first = stages.cube.as_ref().expect("bounces need directional transfer (validated)");
            let set =
                sample_surfaces(surfaces.0, surfaces.1, Bounces::spacing(&volume, settings), MAX_SURFELS);
            Bounces::new(device, queue, passes, opacity[1], settings, volume, first, &set, rsm_vpls)
        });
        let gather_params =
            uniform(device, "birsm_gather_params", bytemuck::bytes_of(&BirsmGatherParams::zeroed()));
        // With directional transfer the gather reads the ambient cube (the sum of the bounces'),
        // else the families.
        let gather_volume_group = match (&bounces, &stages.cube) {
            (Some(b), _) => passes.gather.bind_cube(device, &b.total().view),
            (None, Some(c)) => passes.gather.bind_cube(device, &c.view),
            (None, None) => passes.gather.bind_volume(device, &stages.light.views),
        };
        let gather_frame_group = passes.gather.bind_frame(device, gbuffer, direct, &gather_params);
        let half = half_target(device, passes, gbuffer.size, settings.near_field > 0);
        let near = (settings.near_field > 0).then(|| passes.gather.bind_near(device, &rsm, light_table));
        Self {
            near,
            settings: settings.clone(),
            rsm_resolution: rsm.resolution,
            rsm_layers: rsm.layers,
            volume,
            stages,
            bounces,
            gather_params,
            gather_volume_group,
            gather_frame_group,
            half,
        }
    }

    /// Rebinds the gather to new frame targets (after a resize).
    pub fn rebind_frame(
        &mut self,
        device: &wgpu::Device,
        passes: &BirsmPasses,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
    ) {
        self.gather_frame_group = passes.gather.bind_frame(device, gbuffer, direct, &self.gather_params);
        self.half = half_target(device, passes, gbuffer.size, self.settings.near_field > 0);
    }

    /// Writes the gather's (and the ambient cubes' and bounces') per-frame parameters: the RSM's
    /// flux scale depends on the light.
    ///
    /// `camera` is the eye's position and `pixel_angle` a pixel's footprint per unit of distance,
    /// 2·tan(fov_y/2) / height (the half-resolution upsample's tolerance).
    pub fn write_gather_params(
        &self,
        queue: &wgpu::Queue,
        flux_scale: f32,
        shadowed: bool,
        camera: glam::Vec3,
        pixel_angle: f32,
    ) {
        let p = BirsmGatherParams {
            volume_min: self.volume.min.extend(0.0).to_array(),
            volume_inv_size: self.volume.size.recip().extend(0.0).to_array(),
            family_scale: self.stages.family_scale(&self.volume, flux_scale),
            shadowed: shadowed as u32,
            hemisphere: (self.settings.receiver == Receiver::Hemisphere) as u32,
            cube_pad: CUBE_PAD,
            lookup_offset: self.settings.lookup_offset,
            camera: camera.extend(pixel_angle).to_array(),
            near: [
                if self.near.is_some() { self.settings.first_transfer() as f32 } else { 0.0 },
                self.settings.near_samples as f32,
                self.settings.near_radius() * self.volume.size.max_element() / self.settings.slices as f32,
                if flux_scale > 0.0 { self.settings.intensity / flux_scale } else { 0.0 },
            ],
        };
        queue.write_buffer(&self.gather_params, 0, bytemuck::bytes_of(&p));
        self.stages.write_params(queue, &self.volume, flux_scale);
        if let Some(b) = &self.bounces {
            b.stages.write_params(queue, &self.volume, flux_scale);
            // The cubes hold intensity × irradiance; a bounce's source is the physical light.
            let intensity = self.settings.intensity;
            let scale = if intensity > 0.0 { flux_scale / intensity } else { 0.0 };
            let p = BounceParams {
                volume_min: self.volume.min.extend(0.0).to_array(),
                volume_inv_size: self.volume.size.recip().extend(0.0).to_array(),
                scale: [scale, 0.0, 0.0, 0.0],
                width: b.surfels.width,
                cube_pad: CUBE_PAD,
                lookup_offset: self.settings.lookup_offset,
                unused: 0,
            };
            queue.write_buffer(&b.params, 0, bytemuck::bytes_of(&p));
        }
    }

    /// Records bounce 1's light-dependent stages: injection, mips, propagation and ambient cube.
    pub fn encode_light(&self, rec: &mut Recorder<'_>, passes: &BirsmPasses) {
        let s = &self.stages;
        rec.pass("inject", |e| s.encode_inject(e, passes));
        rec.pass("mips", |e| s.encode_mips(e, passes));
        rec.pass("propagate", |e| s.encode_propagate(e, passes));
        if s.cube.is_some() {
            rec.pass("birsm_cube", |e| s.encode_cube(e, passes));
        }
    }

    /// Records the bounces after the first (nothing with one bounce): per bounce, reflection of
    /// the last bounce's light by the surface samples, its injection, mips, propagation and
    /// ambient cube, and the running sum.
    pub fn encode_bounces(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        let Some(b) = &self.bounces else { return };
        for (i, sum) in b.sum_groups.iter().enumerate() {
            passes.bounce.encode_reflect(encoder, &b.surfels, &b.reflect_groups[(i > 0) as usize]);
            b.stages.encode_inject(encoder, passes);
            b.stages.encode_mips(encoder, passes);
            b.stages.encode_propagate(encoder, passes);
            b.stages.encode_cube(encoder, passes);
            passes.bounce.encode_sum(encoder, b.totals[0].texture.size(), sum);
        }
    }

    /// Records the gather into `out` (at half resolution: into the half-resolution targets,
    /// for [`Self::encode_upsample`]).
    pub fn encode_gather(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        passes: &BirsmPasses,
        out: &wgpu::TextureView,
        filter: VolumeFilter,
        resolution: GatherResolution,
    ) {
        let cubic = filter == VolumeFilter::Cubic;
        let (frame, volume) = (&self.gather_frame_group, &self.gather_volume_group);
        let half = (resolution == GatherResolution::Half).then_some(&self.half.0);
        passes.gather.encode(
            encoder,
            out,
            frame,
            volume,
            cubic,
            self.stages.cube.is_some(),
            half,
            self.near.as_ref(),
            self.denoises(),
        );
    }

    /// Whether the half-resolution gather writes the near field apart and the upsample
    /// denoises it first ([`BirsmSettings::near_denoise`](super::BirsmSettings::near_denoise)).
    fn denoises(&self) -> bool {
        self.near.is_some() && self.settings.near_denoise
    }

    /// Records the upsample of a half-resolution gather into `out`.
    pub fn encode_upsample(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        passes: &BirsmPasses,
        out: &wgpu::TextureView,
    ) {
        let denoise = self.denoises();
        passes.gather.encode_upsample(
            encoder,
            out,
            &self.gather_frame_group,
            &self.half.0,
            &self.half.1,
            denoise,
        );
    }
}

/// The half-resolution targets, ⌈size/2⌉, and their upsample group.
fn half_target(
    device: &wgpu::Device,
    passes: &BirsmPasses,
    size: (u32, u32),
    near: bool,
) -> (HalfTargets, HalfGroups) {
    let targets = HalfTargets::new(device, size, near);
    let group = passes.gather.bind_half(device, &targets);
    (targets, group)
}
