//! GPU tests of the reflective shadow map and the `rsm` technique.

mod common;

use birsm::scene::{DirectionalLight, Light, Scene, SpotLight};
use birsm::settings::IndirectOn;
use birsm::techniques::rsm::RsmSettings;
use birsm::{HdrImage, RenderSettings, Technique};
use common::*;
use glam::Vec3;
use std::f32::consts::PI;

fn rsm_settings(rsm: RsmSettings) -> RenderSettings {
    RenderSettings { technique: Technique::Rsm, rsm, ..Default::default() }
}

fn flux_sum(img: &HdrImage) -> Vec3 {
    img.pixels.iter().fold(Vec3::ZERO, |s, p| s + Vec3::new(p[0], p[1], p[2]))
}

fn floor(half: f32) -> [Vec3; 4] {
    [
        Vec3::new(-half, 0.0, -half),
        Vec3::new(-half, 0.0, half),
        Vec3::new(half, 0.0, half),
        Vec3::new(half, 0.0, -half),
    ]
}

fn top_view() -> birsm::Camera {
    camera(Vec3::new(0.0, 3.0, 0.0), Vec3::ZERO, Vec3::Z, 90.0)
}

#[test]
fn rsm_flux_sums_to_reflected_power_under_a_directional_light() {
    let gpu = gpu();
    let albedo = Vec3::new(0.5, 0.3, 0.8);
    let irradiance = Vec3::new(2.0, 1.0, 4.0);
    for angle_deg in [0.0f32, 50.0] {
        let a = angle_deg.to_radians();
        let light =
            Light::Directional(DirectionalLight { direction: Vec3::new(a.sin(), -a.cos(), 0.0), irradiance });
        let scene = quad_scene(floor(2.0), albedo, top_view(), light);
        let frame = render(&gpu, scene, rsm_settings(RsmSettings::default()), (32, 32));
        let sum = flux_sum(&frame.read_rsm_flux().unwrap());
        // Power reaching a 4 m × 4 m floor: E⊥ · area · cosθ; the floor reflects albedo of it.
        let exact = albedo * irradiance * 16.0 * a.cos();
        for c in 0..3 {
            assert!(rel(sum[c], exact[c]) < 0.02, "{angle_deg}°, channel {c}: {} vs {}", sum[c], exact[c]);
        }
    }
}

#[test]
fn rsm_flux_sums_to_reflected_power_under_a_spot_light() {
    let gpu = gpu();
    let albedo = Vec3::new(0.6, 0.4, 0.2);
    let spot = SpotLight {
        position: Vec3::new(0.3, 1.0, -0.2),
        direction: Vec3::NEG_Y,
        intensity: Vec3::new(10.0, 20.0, 30.0),
        cutoff_deg: 40.0,
        beam_width_deg: 25.0,
    };
    let scene = quad_scene(floor(4.0), albedo, top_view(), Light::Spot(spot));
    let frame = render(&gpu, scene, rsm_settings(RsmSettings::default()), (32, 32));
    let sum = flux_sum(&frame.read_rsm_flux().unwrap());
    // The floor intercepts the whole cone: power = I · ∫ falloff dω = I · 2π ∫ falloff(θ) sinθ dθ.
    let steps = 100_000;
    let cutoff = spot.cutoff_deg.to_radians();
    let solid_angle: f64 = (0..steps)
        .map(|i| {
            let theta = (i as f64 + 0.5) / steps as f64 * cutoff as f64;
            spot.falloff(theta.cos() as f32) as f64 * theta.sin() * (cutoff as f64 / steps as f64)
        })
        .sum::<f64>()
        * std::f64::consts::TAU;
    let exact = albedo * spot.intensity * solid_angle as f32;
    for c in 0..3 {
        assert!(rel(sum[c], exact[c]) < 0.02, "channel {c}: {} vs {}", sum[c], exact[c]);
    }
}

fn cornell_indirect(rsm: RsmSettings, size: u32) -> (Scene, HdrImage, HdrImage, HdrImage) {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    let frame = render(&gpu, scene.clone(), rsm_settings(rsm), (size, size));
    (scene, frame.read_indirect().unwrap(), frame.read_positions().unwrap(), frame.read_linear().unwrap())
}

#[test]
fn sampled_gather_converges_to_the_brute_force() {
    // A radius of 1.5 map widths covers the whole map from anywhere, so the sampled sum
    // estimates exactly what the brute force sums.
    let base = RsmSettings { resolution: 64, radius: 1.5, ..Default::default() };
    let (_, exact, _, _) = cornell_indirect(RsmSettings { brute_force: true, ..base.clone() }, 64);
    let errors: Vec<f32> = [100, 400, 1600]
        .iter()
        .map(|&samples| {
            cornell_indirect(RsmSettings { samples, ..base.clone() }, 64).1.relative_rmse(&exact) as f32
        })
        .collect();
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "errors {errors:?} do not fall");
    assert!(errors[2] < 0.05 && errors[2] < 0.5 * errors[0], "errors {errors:?}");
}

#[test]
fn no_indirect_light_where_the_light_reaches_nothing() {
    let gpu = gpu();
    // The spot points up, away from the only geometry.
    let spot = SpotLight {
        position: Vec3::new(0.0, 1.0, 0.0),
        direction: Vec3::Y,
        intensity: Vec3::splat(100.0),
        cutoff_deg: 30.0,
        beam_width_deg: 20.0,
    };
    let scene = quad_scene(floor(2.0), Vec3::splat(0.7), top_view(), Light::Spot(spot));
    let frame = render(&gpu, scene, rsm_settings(RsmSettings::default()), (64, 64));
    assert!(frame.read_indirect().unwrap().pixels.iter().all(|p| p[..3] == [0.0; 3]));
    assert!(frame.read_rsm_flux().unwrap().pixels.iter().all(|p| p[..3] == [0.0; 3]));
}

#[test]
fn cornell_floor_bleeds_red_near_the_red_wall_and_green_near_the_green_wall() {
    let (_, indirect, pos, linear) = cornell_indirect(RsmSettings::default(), 128);
    assert!(indirect.pixels.iter().chain(&linear.pixels).flatten().all(|v| v.is_finite()), "NaN/Inf");
    let (mut near_red, mut near_green) = (Vec3::ZERO, Vec3::ZERO);
    for (x, y, p) in pixels(&pos) {
        if p[3] == 0.0 || p[1].abs() > 0.5 {
            continue;
        }
        let e = indirect.get(x, y);
        let e = Vec3::new(e[0], e[1], e[2]);
        if p[0] > 470.0 {
            near_red += e;
        } else if p[0] < 80.0 {
            near_green += e;
        }
    }
    let redness = |c: Vec3| c.x / c.y;
    assert!(near_red.length() > 0.0 && near_green.length() > 0.0);
    assert!(
        redness(near_red) > 1.2 * redness(near_green),
        "floor near the red wall {near_red} is not redder than near the green wall {near_green}"
    );
    assert!(near_green.y / near_green.x > near_red.y / near_red.x, "no green bleeding");
}

#[test]
fn shadowed_floor_gets_indirect_light() {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    let frame = render(&gpu, scene, rsm_settings(RsmSettings::default()), (128, 128));
    let (direct, indirect, pos) =
        (frame.read_direct().unwrap(), frame.read_indirect().unwrap(), frame.read_positions().unwrap());
    let shadowed: Vec<f32> = pixels(&pos)
        .filter(|(x, y, p)| p[3] > 0.0 && p[1].abs() < 0.5 && direct.get(*x, *y)[3] == 0.0)
        .map(|(x, y, _)| indirect.get(x, y)[1])
        .collect();
    assert!(shadowed.len() > 100, "{} shadowed floor pixels", shadowed.len());
    assert!(shadowed.iter().all(|g| *g > 0.0), "a shadowed floor pixel got no indirect light");
}

#[test]
fn shadowed_mode_lights_only_shadows() {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    let all = render(&gpu, scene.clone(), rsm_settings(RsmSettings::default()), (96, 96));
    let settings =
        RenderSettings { indirect_on: IndirectOn::Shadowed, ..rsm_settings(RsmSettings::default()) };
    let shadowed = render(&gpu, scene, settings, (96, 96));
    let direct = all.read_direct().unwrap();
    let (a, s) = (all.read_indirect().unwrap(), shadowed.read_indirect().unwrap());
    let (mut lit, mut dark) = (0, 0);
    for (x, y, d) in pixels(&direct) {
        let (pa, ps) = (a.get(x, y), s.get(x, y));
        if d[3] == 1.0 {
            assert_eq!(ps[..3], [0.0; 3], "a fully lit pixel got indirect light");
            lit += 1;
        } else if d[3] == 0.0 {
            assert_eq!(ps[..3], pa[..3], "a fully shadowed pixel differs between modes");
            dark += 1;
        }
    }
    assert!(lit > 500 && dark > 500, "lit {lit}, shadowed {dark}");
}

#[test]
fn screen_space_interpolation_is_close_to_the_full_gather() {
    let (_, full, _, _) = cornell_indirect(RsmSettings::default(), 256);
    let (_, fast, _, _) = cornell_indirect(RsmSettings { interpolate: 4, ..Default::default() }, 256);
    let error = fast.relative_rmse(&full);
    eprintln!("interpolation: rel. RMSE {error}");
    let geometry = fast.pixels.iter().filter(|p| p[0] + p[1] + p[2] > 0.0).count();
    let recomputed = fast.pixels.iter().filter(|p| p[3] == 1.0).count();
    let fraction = recomputed as f32 / geometry as f32;
    assert!(error < 0.05, "interpolated vs full gather: rel. RMSE {error}");
    eprintln!("interpolation: rel. RMSE {error}, recomputed fraction {fraction}");
    assert!(fraction > 0.01 && fraction < 0.6, "recomputed fraction {fraction}");
}

#[test]
fn invalid_rsm_settings_are_refused() {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    for (rsm, needle) in [
        (RsmSettings { brute_force: true, ..Default::default() }, "brute-force"),
        (RsmSettings { samples: 0, ..Default::default() }, "samples"),
        (RsmSettings { radius: 0.0, ..Default::default() }, "radius"),
        (RsmSettings { interpolate: 1, ..Default::default() }, "interpolation"),
        (RsmSettings { resolution: 100_000, ..Default::default() }, "resolution"),
    ] {
        let err = birsm::Offscreen::new(&gpu, scene.clone(), rsm_settings(rsm), (8, 8)).unwrap_err();
        assert!(err.to_string().contains(needle), "{err}");
    }
    let _ = PI;
}

/// Flux is stored scaled, so lights far brighter than half floats can hold (in a scene's own
/// units) give the same image, scaled, instead of Inf.
#[test]
fn indirect_light_is_linear_in_intensity_even_beyond_half_float_range() {
    let gpu = gpu();
    let mut scene = Scene::builtin("cornell").unwrap();
    let small =
        render(&gpu, scene.clone(), rsm_settings(RsmSettings::default()), (48, 48)).read_indirect().unwrap();
    let Light::Spot(spot) = &mut scene.lights[0] else { panic!() };
    spot.intensity *= 1e9;
    let big = render(&gpu, scene, rsm_settings(RsmSettings::default()), (48, 48)).read_indirect().unwrap();
    let mut checked = 0;
    for (p, q) in small.pixels.iter().zip(&big.pixels) {
        for c in 0..3 {
            assert!(q[c].is_finite());
            if p[c] > 1e-3 {
                assert!(rel(q[c] / 1e9, p[c]) < 1e-3, "{} vs {}", q[c] / 1e9, p[c]);
                checked += 1;
            }
        }
    }
    assert!(checked > 1000);
}

/// A point light inside a closed box of inward faces: all its 4π·I reaches the walls, so its
/// six-face RSM's flux sums to albedo · 4π · I — each direction counted once, whatever face
/// holds it.
#[test]
fn rsm_flux_sums_to_reflected_power_under_a_point_light() {
    let gpu = gpu();
    let scene = closed_box(Vec3::new(0.6, 0.4, 0.2), Vec3::new(10.0, 20.0, 30.0), 0.8, 90.0);
    let frame = render(&gpu, scene, rsm_settings(RsmSettings::default()), (32, 32));
    let flux = frame.read_rsm_flux().unwrap();
    assert_eq!(flux.height, 6 * flux.width, "six faces, one layer each");
    let sum = flux_sum(&flux);
    let exact = Vec3::new(0.6, 0.4, 0.2) * Vec3::new(10.0, 20.0, 30.0) * 4.0 * PI;
    for c in 0..3 {
        assert!(rel(sum[c], exact[c]) < 0.02, "channel {c}: {} vs {}", sum[c], exact[c]);
    }
}
