//! LPV on the GPU: injection, the geometry volume and propagation steps against the CPU golden
//! model (techniques/lpv/reference.rs), symmetry and energy of a single emitter, colour
//! bleeding in `cornell`, and the static-light cache.

mod common;

use birsm::scene::{DirectionalLight, Light, Material, Mesh, Scene};
use birsm::techniques::lpv::reference::{self, Cell, Surfel};
use birsm::techniques::lpv::{sh, LpvSettings};
use birsm::{RenderSettings, Technique};
use common::*;
use glam::Vec3;

fn lpv(settings: LpvSettings) -> RenderSettings {
    let mut s = RenderSettings { technique: Technique::Lpv, lpv: settings, ..RenderSettings::default() };
    s.rsm.resolution = 128;
    s
}

/// Max |a − b| over every coefficient, and the largest |b|.
fn max_diff(a: &[Cell], b: &[Cell]) -> (f32, f32) {
    let mut diff = 0.0f32;
    let mut max = 0.0f32;
    for (ca, cb) in a.iter().zip(b) {
        for ch in 0..3 {
            diff = diff.max((ca[ch] - cb[ch]).abs().max_element());
            max = max.max(cb[ch].abs().max_element());
        }
    }
    (diff, max)
}

fn assert_close(what: &str, gpu: &[Cell], cpu: &[Cell]) {
    let (diff, max) = max_diff(gpu, cpu);
    assert!(max > 0.0, "{what}: all zero");
    // f16 storage: ~1e-3 relative per value, plus rounding of small values.
    assert!(diff <= 2e-3 * max, "{what}: max difference {diff} against max {max}");
}

#[test]
fn injection_and_propagation_match_the_cpu_reference() {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    let settings = LpvSettings { resolution: 16, iterations: 1, ..LpvSettings::default() };
    let frame = render(&gpu, scene, lpv(settings), (64, 64));
    let l = frame.renderer.lpv_resources().unwrap();
    let grid = l.grid;
    let back = frame.read_lpv().unwrap().unwrap();
    let vpls = frame.read_rsm_vpls().unwrap();
    let injected = reference::inject(&grid, &vpls, reference::fixed_point_scale(128 * 128));
    assert_close("injection", &back.light[0], &injected);
    let stepped = reference::propagate_step(&grid, &back.light[0], None);
    assert_close("one propagation step", &back.light[1], &stepped);
    let accumulated: Vec<Cell> =
        back.light[0].iter().zip(&stepped).map(|(a, b)| std::array::from_fn(|ch| a[ch] + b[ch])).collect();
    assert_close("accumulation", &back.accum[1], &accumulated);
    // The injected flux is the RSM's.
    let rsm_flux: Vec3 =
        vpls.iter().filter(|v| reference::injection_cell(&grid, v).is_some()).map(|v| v.flux).sum();
    let grid_flux = reference::total_flux(&back.light[0]);
    assert!(
        (grid_flux - rsm_flux).abs().max_element() <= 2e-3 * rsm_flux.max_element(),
        "{grid_flux} vs {rsm_flux}"
    );
}

#[test]
fn the_geometry_volume_and_an_occluded_step_match_the_cpu_reference() {
    let gpu = gpu();
    let scene = Scene::builtin("room").unwrap();
    let settings = LpvSettings { resolution: 16, iterations: 2, occlusion: true, ..LpvSettings::default() };
    let size = (48, 36);
    let frame = render(&gpu, scene, lpv(settings), size);
    let grid = frame.renderer.lpv_resources().unwrap().grid;
    let back = frame.read_lpv().unwrap().unwrap();
    // RSM surfels: the flux target's alpha is the texel's area.
    let rsm = frame.read_rsm_vpls().unwrap();
    let flux = frame.read_rsm_flux().unwrap();
    let positions = frame.read_positions().unwrap();
    let normals = frame.read_normals().unwrap();
    let rsm_surfels: Vec<Surfel> = rsm
        .iter()
        .zip(&flux.pixels)
        .filter(|(_, f)| f[3] > 0.0)
        .map(|(v, f)| Surfel { position: v.position, normal: v.normal, area: f[3] })
        .collect();
    // Camera surfels: every pixel (the frame is small enough for stride 1).
    let cam = frame.scene.camera;
    let footprint = 2.0 * (0.5 * cam.fov_y(size.0 as f32 / size.1 as f32)).tan() / size.1 as f32;
    let camera_surfels: Vec<Surfel> = positions
        .pixels
        .iter()
        .zip(&normals.pixels)
        .filter(|(p, _)| p[3] > 0.0)
        .map(|(p, n)| {
            let (x, n) = (Vec3::new(p[0], p[1], p[2]), Vec3::new(n[0], n[1], n[2]));
            let to_eye = cam.position - x;
            let d = to_eye.length();
            let side = d * footprint;
            Surfel { position: x, normal: n, area: side * side / n.dot(to_eye / d).abs().max(0.05) }
        })
        .collect();
    let scale = reference::geometry_fixed_point_scale((128 * 128).max(size.0 * size.1));
    let gv = reference::combine_geometry(
        &reference::geometry(&grid, &rsm_surfels, scale),
        &reference::geometry(&grid, &camera_surfels, scale),
    );
    let gpu_gv: Vec<Cell> = back.geometry.iter().map(|c| [*c; 3]).collect();
    let cpu_gv: Vec<Cell> = gv.iter().map(|c| [*c; 3]).collect();
    assert_close("geometry volume", &gpu_gv, &cpu_gv);
    // Iteration 2 (the first with occlusion) from the GPU's iteration-1 grid.
    let stepped = reference::propagate_step(&grid, &back.light[1], Some(&back.geometry));
    assert_close("occluded step", &back.light[0], &stepped);
    let open = reference::propagate_step(&grid, &back.light[1], None);
    let (blocked, free) = (reference::total_flux(&stepped).x, reference::total_flux(&open).x);
    assert!(blocked < 0.97 * free, "the room's walls block part of the light: {blocked} vs {free}");
}

/// A scene with one lit surface: a 4 cm patch facing up at the centre of a 2 m box whose other
/// faces the light cannot light (walls edge-on to it, a floor seen from behind).
fn single_emitter() -> Scene {
    let quad = |name: &str, c: [Vec3; 4], material: usize| {
        let n = (c[1] - c[0]).cross(c[2] - c[0]).normalize();
        Mesh {
            name: name.into(),
            positions: c.to_vec(),
            normals: vec![n; 4],
            uvs: vec![],
            indices: vec![0, 1, 2, 0, 2, 3],
            material,
        }
    };
    let v = Vec3::new;
    let y = 0.004;
    let e = 0.02;
    let meshes = vec![
        quad("patch", [v(-e, y, e), v(e, y, e), v(e, y, -e), v(-e, y, -e)], 0),
        // The floor faces down, so the light (travelling down) sees its back.
        quad("floor", [v(-1.0, -1.0, -1.0), v(1.0, -1.0, -1.0), v(1.0, -1.0, 1.0), v(-1.0, -1.0, 1.0)], 1),
        quad("wall+x", [v(1.0, -1.0, -1.0), v(1.0, 1.0, -1.0), v(1.0, 1.0, 1.0), v(1.0, -1.0, 1.0)], 1),
        quad("wall-x", [v(-1.0, -1.0, 1.0), v(-1.0, 1.0, 1.0), v(-1.0, 1.0, -1.0), v(-1.0, -1.0, -1.0)], 1),
    ];
    Scene {
        name: "single-emitter".into(),
        unit: "m".into(),
        materials: vec![
            Material::diffuse("patch", Vec3::splat(0.8)),
            Material::diffuse("grey", Vec3::splat(0.5)),
        ],
        textures: vec![],
        meshes,
        lights: vec![Light::Directional(DirectionalLight {
            direction: -Vec3::Y,
            irradiance: Vec3::splat(10.0),
        })],
        camera: camera(v(0.0, 0.5, 3.0), Vec3::ZERO, Vec3::Y, 40.0),
        film: birsm::scene::Film { width: 32, height: 32 },
    }
}

#[test]
fn a_single_emitter_propagates_symmetrically_and_keeps_its_energy_as_the_scheme_says() {
    let gpu = gpu();
    // 31 cells: the patch lies inside the centre cell (15) in x and z. One iteration: index 0
    // keeps the injected grid, index 1 holds the step.
    let run = |iterations: u32| {
        let mut s = lpv(LpvSettings { resolution: 31, iterations, ..LpvSettings::default() });
        s.rsm.resolution = 512;
        let frame = render(&gpu, single_emitter(), s, (32, 32));
        let back = frame.read_lpv().unwrap().unwrap();
        (frame, back)
    };
    let (frame, one) = run(1);
    let grid = frame.renderer.lpv_resources().unwrap().grid;
    let injected = &one.light[0];
    let lit: Vec<_> = injected.iter().enumerate().filter(|(_, c)| c[0].x != 0.0).map(|(i, _)| i).collect();
    assert_eq!(lit.len(), 1, "the patch injects into one cell");
    let source = lit[0];
    let (sx, sy, sz) = (source % 31, (source / 31) % 31, source / 961);
    assert_eq!((sx, sz), (15, 15));
    // After 3 steps (the odd steps land in index 1) mirror-image cells hold equal energy, and so
    // do cells turned by 90° about the normal (+y).
    let (_, three) = run(3);
    let step3 = &three.light[1];
    let energy = |x: i32, y: i32, z: i32| sh::integral(step3[((z * 31 + y) * 31 + x) as usize][0]);
    let (sx, sy, sz) = (sx as i32, sy as i32, sz as i32);
    let mut compared = 0;
    for (dx, dy, dz) in [(1, 0, 0), (2, 1, 0), (3, 0, 0), (1, 1, 1), (2, 0, 1), (1, -2, 0), (0, 1, 2)] {
        let y = sy + dy;
        let a = energy(sx + dx, y, sz + dz);
        let mirrored = energy(sx - dx, y, sz - dz);
        let turned = energy(sx + dz, y, sz - dx);
        if a.abs() > 0.0 {
            compared += 1;
            assert!((a - mirrored).abs() <= 0.01 * a.abs(), "({dx},{dy},{dz}): {a} vs mirrored {mirrored}");
            assert!((a - turned).abs() <= 0.01 * a.abs(), "({dx},{dy},{dz}): {a} vs turned {turned}");
        }
    }
    assert!(compared >= 4, "only {compared} non-zero mirror pairs");
    // Energy: the injection holds the patch's RSM flux; one step keeps what the scheme
    // keeps for a clamped-cosine lobe (its SH has a negative back half, clamped at the faces),
    // the same on the GPU as on the CPU.
    let rsm_flux: f32 = frame.read_rsm_vpls().unwrap().iter().map(|v| v.flux.x).sum();
    let injected_flux = reference::total_flux(injected).x;
    assert!(
        rsm_flux > 0.0 && (injected_flux - rsm_flux).abs() < 2e-3 * rsm_flux,
        "injected {injected_flux}, RSM {rsm_flux}"
    );
    let gpu_ratio = reference::total_flux(&one.light[1]).x / injected_flux;
    let cpu_ratio =
        reference::total_flux(&reference::propagate_step(&grid, injected, None)).x / injected_flux;
    assert!((gpu_ratio - cpu_ratio).abs() < 0.01 * cpu_ratio, "one step: GPU {gpu_ratio}, CPU {cpu_ratio}");
    assert!((0.95..1.25).contains(&cpu_ratio), "one step keeps {cpu_ratio} of the flux");
}

#[test]
fn lpv_bleeds_the_walls_colours_and_caches_a_static_light() {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    let mut frame = render(&gpu, scene, lpv(LpvSettings::default()), (96, 96));
    let indirect = frame.read_indirect().unwrap();
    let positions = frame.read_positions().unwrap();
    let (mut red, mut green) = (Vec3::ZERO, Vec3::ZERO);
    for (i, p) in positions.pixels.iter().enumerate() {
        let q = indirect.pixels[i];
        if p[3] > 0.0 && p[1] < 5.0 {
            // Floor within 60 mm of the red (x = 552.8) or green (x = 0) wall.
            if p[0] > 490.0 {
                red += Vec3::new(q[0], q[1], q[2]);
            } else if p[0] < 60.0 {
                green += Vec3::new(q[0], q[1], q[2]);
            }
        }
    }
    // The spot lights the red wall far more than the green one (RSM measures r/g 3.4 and 0.94
    // there), and the floor's own light dilutes both; the red wall's colour shows.
    let (by_red, by_green) = (red.x / red.y, green.x / green.y);
    assert!(by_red > 1.3 && red.x > 1.3 * red.z, "floor by the red wall: {red}");
    assert!(by_red > 1.3 * by_green, "r/g by the red wall {by_red}, by the green wall {by_green}");
    // A second frame with the same light skips injection and propagation.
    frame.render().unwrap();
    assert_eq!(frame.renderer.last_frame_passes(), ["gbuffer", "lighting", "lpv_gather", "composite"]);
    // With occlusion the geometry volume reads the camera: moving it reruns them.
    let mut s = frame.renderer.settings().clone();
    s.lpv.occlusion = true;
    frame.renderer.set_settings(s).unwrap();
    frame.render().unwrap();
    frame.render().unwrap();
    assert!(!frame.renderer.last_frame_passes().contains(&"lpv_inject"));
    frame.scene.camera.position.x += 10.0;
    frame.render().unwrap();
    assert!(frame.renderer.last_frame_passes().contains(&"lpv_inject"));
}

#[test]
fn lpv_settings_out_of_range_are_refused() {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    for bad in [
        LpvSettings { resolution: 4, ..LpvSettings::default() },
        LpvSettings { iterations: 500, ..LpvSettings::default() },
        LpvSettings { intensity: f32::NAN, ..LpvSettings::default() },
    ] {
        let e = birsm::Offscreen::new(&gpu, scene.clone(), lpv(bad), (16, 16)).unwrap_err().to_string();
        assert!(e.contains("LPV"), "{e}");
    }
}

/// The GPU gather equals the golden model's on the same accumulated grid, pixel for pixel, with
/// each grid filter (trilinear, the paper's, and the tricubic B-spline).
#[test]
fn the_gather_matches_the_cpu_reference_with_either_filter() {
    use birsm::techniques::lpv::VolumeFilter;
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    let base = LpvSettings { resolution: 16, iterations: 4, ..LpvSettings::default() };
    let mut frame = render(&gpu, scene, lpv(base.clone()), (48, 48));
    for filter in [VolumeFilter::Trilinear, VolumeFilter::Cubic] {
        let settings = LpvSettings { filter, ..base.clone() };
        frame.renderer.set_settings(lpv(settings.clone())).unwrap();
        frame.render().unwrap();
        let l = frame.renderer.lpv_resources().unwrap();
        let (grid, index) = (l.grid, l.result_index());
        let accum = &frame.read_lpv().unwrap().unwrap().accum[index];
        let (pos, normals) = (frame.read_positions().unwrap(), frame.read_normals().unwrap());
        let (albedos, indirect) = (frame.read_albedo().unwrap(), frame.read_indirect().unwrap());
        let scale = settings.intensity / frame.renderer.rsm_flux_scale();
        let max = indirect.pixels.iter().map(|p| p[0].max(p[1]).max(p[2])).fold(0.0, f32::max);
        assert!(max > 0.0, "{filter}: no indirect light");
        let mut checked = 0;
        for (x, y, p) in pixels(&pos) {
            if p[3] == 0.0 {
                continue;
            }
            let (n, a) = (normals.get(x, y), albedos.get(x, y));
            let e = reference::gather(
                &grid,
                accum,
                Vec3::new(p[0], p[1], p[2]),
                Vec3::new(n[0], n[1], n[2]),
                settings.damping,
                filter,
            );
            let expected = Vec3::new(a[0], a[1], a[2]) * e * scale / std::f32::consts::PI;
            let got = indirect.get(x, y);
            for i in 0..3 {
                assert!(
                    (got[i] - expected[i]).abs() <= 5e-3 * expected[i].abs() + 2e-3 * max,
                    "{filter}: pixel ({x},{y}) channel {i}: GPU {} vs CPU {}",
                    got[i],
                    expected[i]
                );
            }
            checked += 1;
        }
        assert!(checked > 1000, "{filter}: {checked} pixels");
    }
}
