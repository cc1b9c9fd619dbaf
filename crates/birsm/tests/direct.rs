//! GPU tests of the direct light against closed-form radiometry and the Cornell box.

mod common;

use birsm::scene::{DirectionalLight, Light, PointLight, Scene, SpotLight};
use birsm::{HdrImage, RenderSettings};
use common::*;
use glam::Vec3;
use std::f32::consts::PI;

/// A unit quad in the z = 0 plane facing +z.
fn facing_z(half: f32) -> [Vec3; 4] {
    [
        Vec3::new(-half, -half, 0.0),
        Vec3::new(half, -half, 0.0),
        Vec3::new(half, half, 0.0),
        Vec3::new(-half, half, 0.0),
    ]
}

#[test]
fn directional_quad_radiance_is_albedo_irradiance_over_pi() {
    let gpu = gpu();
    let albedo = Vec3::new(0.5, 0.25, 0.8);
    let irradiance = Vec3::new(3.0, 2.0, 1.0);
    let cam = camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 30.0);
    for (angle_deg, cos) in [(0.0f32, 1.0f32), (60.0, 0.5)] {
        let a = angle_deg.to_radians();
        let direction = Vec3::new(a.sin(), 0.0, -a.cos());
        let light = Light::Directional(DirectionalLight { direction, irradiance });
        let frame =
            render(&gpu, quad_scene(facing_z(1.0), albedo, cam, light), RenderSettings::default(), (64, 64));
        let img = frame.read_linear().unwrap();
        let expected = albedo * irradiance * cos / PI;
        for (x, y) in [(32, 32), (20, 40), (45, 25)] {
            let p = img.get(x, y);
            for c in 0..3 {
                assert!(
                    rel(p[c], expected[c]) < 0.01,
                    "light at {angle_deg}°, pixel ({x},{y}) channel {c}: {} vs {}",
                    p[c],
                    expected[c]
                );
            }
        }
    }
}

/// An 8 × 8 floor at y = 0 facing up, and a camera looking down at it from 2.5.
fn floor_from_above() -> ([Vec3; 4], birsm::Camera) {
    let floor = [
        Vec3::new(-4.0, 0.0, -4.0),
        Vec3::new(-4.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, 4.0),
        Vec3::new(4.0, 0.0, -4.0),
    ];
    (floor, camera(Vec3::new(0.0, 2.5, 0.0), Vec3::ZERO, Vec3::Z, 110.0))
}

/// The floor seen from above, lit by a spot straight down from `height`.
fn spot_floor(height: f32) -> (Scene, SpotLight) {
    let spot = SpotLight {
        position: Vec3::new(0.0, height, 0.0),
        direction: Vec3::NEG_Y,
        intensity: Vec3::new(10.0, 20.0, 5.0),
        cutoff_deg: 40.0,
        beam_width_deg: 25.0,
    };
    let (floor, cam) = floor_from_above();
    (quad_scene(floor, Vec3::splat(0.6), cam, Light::Spot(spot)), spot)
}

#[test]
fn spot_light_follows_inverse_square_and_mitsuba_profile() {
    let gpu = gpu();
    let (scene, spot) = spot_floor(1.0);
    let frame = render(&gpu, scene, RenderSettings::default(), (128, 128));
    let img = frame.read_linear().unwrap();
    let pos = frame.read_positions().unwrap();
    // Pick pixels at chosen angles from the axis: inside the beam, in the linear transition,
    // and beyond the cutoff.
    let mut checked = [0usize; 3];
    for (x, y, p) in pixels(&pos) {
        if p[3] == 0.0 {
            continue;
        }
        let world = Vec3::new(p[0], p[1], p[2]);
        let angle = (world - spot.position).normalize().dot(spot.direction).acos().to_degrees();
        let kind = match angle {
            a if a < 24.0 => 0,
            a if a > 26.0 && a < 39.0 => 1,
            a if a > 41.0 => 2,
            _ => continue,
        };
        let expected = Vec3::splat(0.6) / PI * spot.irradiance_at(world, Vec3::Y);
        let got = img.get(x, y);
        for c in 0..3 {
            if kind == 2 {
                assert_eq!(got[c], 0.0, "beyond the cutoff at {angle:.1}°");
            } else {
                assert!(
                    rel(got[c], expected[c]) < 0.02,
                    "pixel ({x},{y}) at {angle:.1}°, channel {c}: {} vs {}",
                    got[c],
                    expected[c]
                );
            }
        }
        checked[kind] += 1;
    }
    assert!(checked.iter().all(|&n| n > 200), "pixels checked per zone: {checked:?}");
    // The falloff really is linear in angle: halfway through the transition it is 0.5.
    assert!((spot.falloff(32.5f32.to_radians().cos()) - 0.5).abs() < 1e-4);
}

#[test]
fn spot_irradiance_falls_with_distance_squared() {
    let gpu = gpu();
    let centre = |height| {
        let frame = render(&gpu, spot_floor(height).0, RenderSettings::default(), (64, 64));
        frame.read_linear().unwrap().get(32, 32)[1]
    };
    // The camera looks at the origin; pixel (32, 32)'s centre is a hair off it, at cos ≈ 1.
    let (near, far) = (centre(1.0), centre(2.0));
    assert!(rel(near / far, 4.0) < 0.02, "ratio {} (near {near}, far {far})", near / far);
    assert!(rel(near, 0.6 / PI * 20.0) < 0.02, "on-axis radiance {near}");
}

fn cornell(settings: RenderSettings, size: u32) -> (Scene, HdrImage, HdrImage, birsm::LdrImage) {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    let frame = render(&gpu, scene.clone(), settings, (size, size));
    (scene, frame.read_linear().unwrap(), frame.read_positions().unwrap(), frame.read_display().unwrap())
}

#[test]
fn cornell_red_wall_is_red_and_block_shadow_is_dark() {
    let (scene, img, pos, _) = cornell(RenderSettings::default(), 256);
    let Light::Spot(spot) = scene.lights[0] else { panic!("cornell has a spot light") };
    let occluders = || scene.meshes.iter();
    let wall = scene.meshes.iter().find(|m| m.name == "red_wall").unwrap();
    let on_red_wall = |w: Vec3| {
        let plane_distance = |k: usize| (w - wall.positions[k]).dot(wall.normals[k]).abs();
        plane_distance(0).min(plane_distance(3)) < 1.0 && w.y > 2.0 && w.y < 546.0 && w.z < 557.0
    };
    let (mut red_wall, mut lit, mut shadowed) = (Vec::new(), Vec::new(), Vec::new());
    for (x, y, p) in pixels(&pos) {
        if p[3] == 0.0 {
            continue;
        }
        let w = Vec3::new(p[0], p[1], p[2]);
        let radiance = img.get(x, y);
        if on_red_wall(w) && radiance[0] > 0.05 {
            red_wall.push(radiance);
        }
        // Floor points well inside the beam: lit or shadowed according to a CPU ray cast,
        // with a 6 mm margin so that PCF-softened edges are left out.
        let in_beam = spot.falloff((w - spot.position).normalize().dot(spot.direction)) == 1.0;
        if w.y.abs() < 0.5 && in_beam && w.x > 10.0 && w.x < 540.0 && w.z > 10.0 && w.z < 550.0 {
            let probes = [Vec3::ZERO, Vec3::X * 6.0, Vec3::X * -6.0, Vec3::Z * 6.0, Vec3::Z * -6.0];
            let blocked: Vec<bool> = probes
                .iter()
                .map(|o| segment_blocked(occluders(), w + *o + Vec3::Y * 0.01, spot.position))
                .collect();
            if blocked.iter().all(|b| *b) {
                shadowed.push(radiance[1]);
            } else if blocked.iter().all(|b| !*b) {
                lit.push(radiance[1]);
            }
        }
    }
    assert!(red_wall.len() > 300, "only {} lit red-wall pixels", red_wall.len());
    for c in &red_wall {
        assert!(c[0] > 5.0 * c[1] && c[0] > 5.0 * c[2], "red wall pixel {c:?} is not red");
    }
    assert!(
        lit.len() > 300 && shadowed.len() > 100,
        "lit {} / shadowed {} floor pixels",
        lit.len(),
        shadowed.len()
    );
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    let (lit, shadowed) = (mean(&lit), mean(&shadowed));
    assert!(lit > 0.1, "lit floor radiance {lit}");
    assert!(shadowed * 20.0 <= lit, "shadowed floor {shadowed} is not 20× darker than lit floor {lit}");
}

#[test]
fn cornell_exr_is_finite_and_renders_are_bit_identical() {
    let (_, a, _, a_ldr) = cornell(RenderSettings::default(), 128);
    let (_, b, _, b_ldr) = cornell(RenderSettings::default(), 128);
    assert_eq!(a_ldr.bytes, b_ldr.bytes, "display images differ");
    let bits = |img: &HdrImage| img.pixels.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b), "linear images differ");

    let dir = std::env::temp_dir().join(format!("birsm-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cornell.exr");
    a.write_exr(&path).unwrap();
    let back = HdrImage::read_exr(&path).unwrap();
    assert_eq!((back.width, back.height), (128, 128));
    assert!(back.pixels.iter().flatten().all(|v| v.is_finite()), "NaN or Inf in the EXR");
    for (p, q) in back.pixels.iter().zip(&a.pixels) {
        assert_eq!(&p[..3], &q[..3], "EXR round trip changed a value");
    }
    assert!(back.pixels.iter().any(|p| p[0] > 0.1), "the EXR is black");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ambient_lifts_shadows_by_albedo_times_ambient_over_pi() {
    let mut settings = RenderSettings::default();
    settings.direct.ambient = [0.5, 0.5, 0.5];
    let (scene, with, pos, _) = cornell(settings, 128);
    let (_, without, _, _) = cornell(RenderSettings::default(), 128);
    let white = scene.materials.iter().find(|m| m.name == "white").unwrap().albedo;
    // The ceiling gets no direct light: there it is exactly albedo/π · ambient.
    let mut n = 0;
    for (x, y, p) in pixels(&pos) {
        if p[3] != 0.0 && p[1] > 548.0 {
            assert_eq!(without.get(x, y)[0], 0.0);
            assert!(rel(with.get(x, y)[0], white.x * 0.5 / PI) < 0.01);
            n += 1;
        }
    }
    assert!(n > 100, "{n} ceiling pixels");
}

#[test]
fn room_is_mostly_in_shadow() {
    let gpu = gpu();
    let frame = render(&gpu, Scene::builtin("room").unwrap(), RenderSettings::default(), (160, 120));
    let direct = frame.read_direct().unwrap();
    let pos = frame.read_positions().unwrap();
    let geometry: Vec<_> = pixels(&pos).filter(|p| p.2[3] > 0.0).map(|(x, y, _)| direct.get(x, y)).collect();
    let lit = geometry.iter().filter(|d| d[3] > 0.5).count();
    let fraction = lit as f32 / geometry.len() as f32;
    assert!(geometry.len() as u32 > 160 * 100, "the camera sees mostly geometry");
    assert!(fraction > 0.02 && fraction < 0.3, "directly lit fraction {fraction}");
}

/// The guarantee every GPU test relies on: a wgpu validation error panics (wgpu's default
/// uncaptured-error handler), so it fails the test instead of passing silently.
#[test]
#[should_panic(expected = "wgpu error")]
fn a_validation_error_fails_the_test() {
    let gpu = gpu();
    // MAP_READ may only be combined with COPY_DST: a validation error.
    let _ = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("birsm_test_invalid_buffer"),
        size: 16,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
}

/// A point light 1 above the floor: E = I cosθ / d² everywhere, also far off the vertical
/// (θ up to ~75°), where the floor is seen by the point light's side faces, and with no seam
/// between its cube faces.
#[test]
fn point_light_follows_inverse_square_through_every_cube_face() {
    let gpu = gpu();
    let point = PointLight { position: Vec3::new(0.3, 1.0, -0.2), intensity: Vec3::new(10.0, 20.0, 5.0) };
    let (floor, cam) = floor_from_above();
    let scene = quad_scene(floor, Vec3::splat(0.6), cam, Light::Point(point));
    let frame = render(&gpu, scene, RenderSettings::default(), (128, 128));
    let (img, pos) = (frame.read_linear().unwrap(), frame.read_positions().unwrap());
    let (mut worst, mut far) = (0.0f32, 0);
    for (x, y, p) in pixels(&pos) {
        if p[3] == 0.0 {
            continue;
        }
        let world = Vec3::new(p[0], p[1], p[2]);
        let expected = Vec3::splat(0.6) / PI * point.irradiance_at(world, Vec3::Y);
        let got = img.get(x, y);
        for c in 0..3 {
            worst = worst.max(rel(got[c], expected[c]));
        }
        far += ((world - point.position).normalize().dot(Vec3::NEG_Y) < 45f32.to_radians().cos()) as usize;
    }
    assert!(far > 1000, "the side faces light {far} pixels");
    assert!(worst < 0.01, "worst relative error {worst}");
}

/// Light adds: the direct image of `cornell-lamp` (a spot and a point light) is the sum of
/// the images of each light alone, and each alone differs from the pair.
#[test]
fn two_lights_light_the_sum_of_each_alone() {
    let gpu = gpu();
    let both = Scene::builtin("cornell-lamp").unwrap();
    assert_eq!(both.lights.len(), 2);
    assert!(matches!(both.lights[1], Light::Point(_)), "cornell-lamp adds a point light");
    let image = |lights: Vec<Light>| {
        let scene = Scene { lights, ..both.clone() };
        render(&gpu, scene, RenderSettings::default(), (64, 64)).read_linear().unwrap()
    };
    let (ab, a, b) = (image(both.lights.clone()), image(vec![both.lights[0]]), image(vec![both.lights[1]]));
    let sum = HdrImage {
        pixels: a.pixels.iter().zip(&b.pixels).map(|(p, q)| std::array::from_fn(|c| p[c] + q[c])).collect(),
        ..a.clone()
    };
    assert!(sum.relative_rmse(&ab) < 1e-4, "sum of each alone vs both: {}", sum.relative_rmse(&ab));
    assert!(a.relative_rmse(&ab) > 0.1 && b.relative_rmse(&ab) > 0.1, "each light matters");
}
