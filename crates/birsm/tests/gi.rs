//! The GI interface (`birsm::gi`) as a host renderer uses it: examples/host.rs — a renderer with
//! its own vertex format, G-buffer and composite — must get the indirect light `birsm render`
//! gets, for every technique; bad host input is refused with an error, not a panic.

mod common;

#[path = "../examples/host.rs"]
#[allow(dead_code)]
mod host;

use birsm::gi::{Draw, Gi, GiCamera, GiFrame, HostGeometry, LightGeometry, VertexLayout};
use birsm::settings::IndirectOn;
use birsm::{Error, RenderSettings, Scene, Technique};
use common::*;

#[test]
fn a_host_renderer_gets_the_indirect_light_of_birsm_render() {
    let gpu = gpu();
    let size = (128, 128);
    for technique in [Technique::Rsm, Technique::Birsm, Technique::Lpv] {
        let scene = Scene::builtin("cornell").unwrap();
        let settings = RenderSettings { technique, ..Default::default() };
        let ours = host::render_host(&gpu, &scene, &settings, size).unwrap();
        let frame = render(&gpu, scene, settings, size);
        let (indirect, linear) = (frame.read_indirect().unwrap(), frame.read_linear().unwrap());
        let mean = indirect.pixels.iter().map(|p| (p[0] + p[1] + p[2]) as f64).sum::<f64>()
            / indirect.pixels.len() as f64;
        assert!(mean > 1e-3, "{technique}: `birsm render` has no indirect light to compare ({mean})");
        // The same G-buffer, RSM and passes: equal but for rounding (measured: bit-exact).
        let e = ours.indirect.relative_rmse(&indirect);
        assert!(e <= 1e-3, "{technique}: the host's indirect light is {e} rel. RMSE from birsm's");
        // The host's own direct light (one hard shadow comparison, no PCF): measured 0.055–0.061
        // at 256².
        let e = ours.linear.relative_rmse(&linear);
        assert!(e <= 0.12, "{technique}: the host's final image is {e} rel. RMSE from birsm's");
    }
}

fn host_geometry(gpu: &birsm::GpuContext, draws: Vec<Draw>, layout: VertexLayout) -> HostGeometry {
    let buffer = |usage| {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("test_buffer"),
            size: 1024,
            usage,
            mapped_at_creation: false,
        })
    };
    let scene = Scene::builtin("cornell").unwrap();
    HostGeometry {
        vertices: buffer(wgpu::BufferUsages::VERTEX),
        indices: buffer(wgpu::BufferUsages::INDEX),
        index_format: wgpu::IndexFormat::Uint32,
        layout,
        draws,
        bounds: scene.bounds(),
        triangles: Vec::new(),
        triangle_albedo: Vec::new(),
    }
}

#[test]
fn bad_host_input_is_an_error() {
    let gpu = gpu();
    let targets = |format| {
        let t = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("test_target"),
            size: wgpu::Extent3d { width: 16, height: 16, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        t.create_view(&Default::default())
    };
    let (p, n, a) = (
        targets(wgpu::TextureFormat::Rgba32Float),
        targets(wgpu::TextureFormat::Rgba16Float),
        targets(wgpu::TextureFormat::Rgba16Float),
    );
    let gbuffer =
        birsm::passes::gbuffer::GBufferViews { position: &p, normal: &n, albedo: &a, size: (16, 16) };
    let frame = GiFrame { gbuffer, shadow_mask: None };
    let layout = VertexLayout { stride: 24, position_offset: 0, normal_offset: 12 };
    let draw = Draw { indices: 0..3, base_vertex: 0, albedo: [0.5; 3] };
    let settings = RenderSettings { technique: Technique::Birsm, ..Default::default() };
    let expect_err = |geometry: HostGeometry, settings: &RenderSettings, what: &str| match Gi::new(
        &gpu.device,
        &gpu.queue,
        settings,
        LightGeometry::Host(geometry),
        frame,
    ) {
        Err(Error::InvalidSettings(m)) => assert!(m.contains(what), "message {m:?} should name {what:?}"),
        other => panic!("expected an error naming {what:?}, got {other:?}"),
    };
    expect_err(host_geometry(&gpu, vec![], layout), &settings, "no draws");
    let bad_layout = VertexLayout { stride: 20, position_offset: 0, normal_offset: 12 };
    expect_err(host_geometry(&gpu, vec![draw.clone()], bad_layout), &settings, "stride");
    let bright = Draw { albedo: [1.5, 0.5, 0.5], ..draw.clone() };
    expect_err(host_geometry(&gpu, vec![bright], layout), &settings, "albedo");
    let shadowed = RenderSettings { indirect_on: IndirectOn::Shadowed, ..settings.clone() };
    expect_err(host_geometry(&gpu, vec![draw.clone()], layout), &shadowed, "shadow mask");
    // Bounces reflect from the triangles: without them (or their albedo) more than one is refused.
    let mut bounces = settings.clone();
    bounces.birsm.bounces = 2;
    expect_err(host_geometry(&gpu, vec![draw.clone()], layout), &bounces, "an albedo for each");
    // A G-buffer texture that cannot be sampled: wgpu's validation error is an Error, not a panic.
    let unsampled = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("test_unsampled"),
        size: wgpu::Extent3d { width: 16, height: 16, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let unsampled = unsampled.create_view(&Default::default());
    let bad_frame = GiFrame {
        gbuffer: birsm::passes::gbuffer::GBufferViews { normal: &unsampled, ..gbuffer },
        shadow_mask: None,
    };
    let geometry = LightGeometry::Host(host_geometry(&gpu, vec![draw.clone()], layout));
    match Gi::new(&gpu.device, &gpu.queue, &settings, geometry, bad_frame) {
        Err(Error::Allocation { message, .. }) => {
            assert!(message.contains("TEXTURE_BINDING") || message.contains("usage"), "{message}")
        }
        other => panic!("expected an allocation error, got {other:?}"),
    }
    // Good input builds, and a second frame with the same light reuses the light's work.
    let mut gi = Gi::new(
        &gpu.device,
        &gpu.queue,
        &settings,
        LightGeometry::Host(host_geometry(&gpu, vec![draw], layout)),
        frame,
    )
    .unwrap();
    let scene = Scene::builtin("cornell").unwrap();
    let camera = GiCamera::new(&scene.camera, (16, 16), &scene.bounds());
    let out = targets(birsm::gi::OUTPUT_FORMAT);
    for frame in 0..2 {
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        gi.encode(&mut encoder, &camera, &scene.lights, &out).unwrap();
        gpu.queue.submit([encoder.finish()]);
        let expected: &[&str] = if frame == 0 {
            &["rsm", "inject", "mips", "propagate", "birsm_cube", "birsm_gather", "birsm_upsample"]
        } else {
            &["birsm_gather", "birsm_upsample"]
        };
        assert_eq!(gi.last_passes(), expected, "frame {frame}");
    }
    gi.invalidate_light();
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    gi.encode(&mut encoder, &camera, &scene.lights, &out).unwrap();
    gpu.queue.submit([encoder.finish()]);
    assert_eq!(gi.last_passes()[0], "rsm", "invalidate_light forgets the cache");
    assert!(gi.set_settings(&RenderSettings { indirect_on: IndirectOn::Shadowed, ..settings }).is_err());
}

/// A host that renders its own RSM hands it in (`LightGeometry::Rsm`): given the RSM and
/// G-buffer `birsm render` drew, the GI reads back the same indirect light, for every technique.
#[test]
fn a_host_rsm_gives_the_indirect_light_of_the_rsm_it_holds() {
    use birsm::gi::HostRsm;
    use birsm::passes::{Target, READABLE_TARGET};
    let gpu = gpu();
    let size = (96, 96);
    for technique in [Technique::Rsm, Technique::Birsm, Technique::Lpv] {
        let scene = Scene::builtin("cornell").unwrap();
        let (bounds, triangles, triangle_albedo, camera, light) =
            (scene.bounds(), scene.triangles(), scene.triangle_albedo(), scene.camera, scene.lights.clone());
        let settings = RenderSettings { technique, ..Default::default() };
        let frame = render(&gpu, scene, settings.clone(), size);
        let expected = frame.read_indirect().unwrap();
        let r = &frame.renderer;
        let rsm = r.rsm_targets().unwrap();
        let host = HostRsm {
            position: rsm.position.view.clone(),
            normal: rsm.normal.view.clone(),
            flux: rsm.flux.view.clone(),
            resolution: rsm.resolution,
            bounds,
            triangles,
            triangle_albedo,
        };
        let gi_frame =
            GiFrame { gbuffer: r.targets().gbuffer.views(), shadow_mask: Some(&r.targets().direct.view) };
        let mut gi =
            Gi::new(&gpu.device, &gpu.queue, &settings, LightGeometry::Rsm(host.clone()), gi_frame).unwrap();
        assert!(gi.rsm().is_none(), "the GI draws no RSM of its own");
        let out = Target::new(&gpu.device, "test_out", size, birsm::gi::OUTPUT_FORMAT, READABLE_TARGET);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        gi.encode(&mut encoder, &GiCamera::new(&camera, size, &bounds), &light, &out.view).unwrap();
        gpu.queue.submit([encoder.finish()]);
        assert!(!gi.last_passes().contains(&"rsm"), "{technique}: {:?}", gi.last_passes());
        let got = birsm::image_io::read_hdr(&gpu.device, &gpu.queue, &out.texture).unwrap();
        let e = got.relative_rmse(&expected);
        assert!(e <= 1e-3, "{technique}: indirect from the host's RSM is {e} rel. RMSE from birsm's");
        // Its resolution is fixed: settings that ask for another are refused.
        let other = RenderSettings {
            rsm: birsm::techniques::rsm::RsmSettings { resolution: 256, ..settings.rsm.clone() },
            ..settings
        };
        let e = gi.set_settings(&other).unwrap_err().to_string();
        assert!(e.contains("host RSM"), "{e}");
    }
}

/// A surface of albedo 0 reflects nothing: with every triangle's albedo 0 for the bounces, two
/// bounces give the light of one, bit for bit; with the scene's albedo they add light.
#[test]
fn bounces_off_black_surfaces_add_nothing() {
    use birsm::passes::{Target, READABLE_TARGET};
    let gpu = gpu();
    let size = (64, 64);
    let scene = Scene::builtin("cornell").unwrap();
    let settings = RenderSettings { technique: Technique::Birsm, ..Default::default() };
    let frame = render(&gpu, scene.clone(), settings.clone(), size);
    let r = &frame.renderer;
    let indirect = |albedo: Option<glam::Vec3>, bounces: u32| {
        let mut uploaded = birsm::gpu_scene::GpuScene::upload(&gpu, &scene).unwrap();
        if let Some(a) = albedo {
            uploaded.triangle_albedo.iter_mut().for_each(|t| *t = a);
        }
        let mut s = settings.clone();
        s.birsm.bounces = bounces;
        let gi_frame =
            GiFrame { gbuffer: r.targets().gbuffer.views(), shadow_mask: Some(&r.targets().direct.view) };
        let geometry = LightGeometry::Scene(std::sync::Arc::new(uploaded));
        let mut gi = Gi::new(&gpu.device, &gpu.queue, &s, geometry, gi_frame).unwrap();
        let out = Target::new(&gpu.device, "test_out", size, birsm::gi::OUTPUT_FORMAT, READABLE_TARGET);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        let camera = GiCamera::new(&scene.camera, size, &scene.bounds());
        gi.encode(&mut encoder, &camera, &scene.lights, &out.view).unwrap();
        gpu.queue.submit([encoder.finish()]);
        assert_eq!(gi.last_passes().contains(&"bounce"), bounces > 1, "{:?}", gi.last_passes());
        birsm::image_io::read_hdr(&gpu.device, &gpu.queue, &out.texture).unwrap()
    };
    let one = indirect(None, 1);
    assert_eq!(one.pixels, indirect(Some(glam::Vec3::ZERO), 2).pixels, "black surfaces reflected light");
    let two = indirect(None, 2);
    let sum = |i: &birsm::HdrImage| i.pixels.iter().map(|p| p[0] as f64).sum::<f64>();
    assert!(sum(&two) > 1.1 * sum(&one), "a second bounce adds light: {} vs {}", sum(&two), sum(&one));
}
