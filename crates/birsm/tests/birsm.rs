//! GPU tests of the `birsm` technique: energy, the golden model, the static-light cache, colour
//! bleeding, smoothness under a moving light, presets.

mod common;

use birsm::scene::{Light, Scene};
use birsm::settings::IndirectOn;
use birsm::techniques::birsm::opacity::Opacity;
use birsm::techniques::birsm::propagate::walk_keys;
use birsm::techniques::birsm::reference::{self, FamilyVolume};
use birsm::techniques::birsm::{
    transfer_groups, BirsmSettings, GatherResolution, Injection, Preset, SceneVolume, VolumeFilter,
    LEVEL_SPREAD,
};
use birsm::techniques::rsm::RsmSettings;
use birsm::{HdrImage, Offscreen, RenderSettings, Technique};
use common::*;
use glam::Vec3;

fn birsm_settings(birsm: BirsmSettings, rsm_resolution: u32) -> RenderSettings {
    RenderSettings {
        technique: Technique::Birsm,
        birsm,
        rsm: RsmSettings { resolution: rsm_resolution, ..Default::default() },
        ..Default::default()
    }
}

fn small() -> BirsmSettings {
    BirsmSettings { slices: 16, transfers: 8, slice_resolution: 32, ..Default::default() }
}

#[test]
fn injection_conserves_the_rsm_flux() {
    let gpu = gpu();
    for (scene, injection) in [("cornell", Injection::Weighted), ("room", Injection::Dominant)] {
        let scene = Scene::builtin(scene).unwrap();
        let settings = birsm_settings(BirsmSettings { injection, ..small() }, 128);
        let frame = render(&gpu, scene, settings, (32, 32));
        let rsm_total: Vec3 = frame.read_rsm_vpls().unwrap().iter().map(|v| v.flux).sum();
        // The images' first level holds the mean of its level-0 texels, each times the share
        // of it that its spread keeps in the plane (`plane_share`).
        let first = frame.birsm_first_slice_level().unwrap();
        let slices = frame.read_birsm_slices(first).unwrap().unwrap();
        let r = (small().slice_resolution >> first) as usize;
        let keeps: Vec<f32> = (0..r)
            .map(|i| {
                birsm::techniques::birsm::plane_share((i as f32 + 0.5) / r as f32, LEVEL_SPREAD / r as f32)
            })
            .collect();
        let slice_total: Vec3 = slices
            .iter()
            .flat_map(|family| family.iter().enumerate())
            .map(|(i, t)| Vec3::new(t[0], t[1], t[2]) / (keeps[i % r] * keeps[(i / r) % r]))
            .sum::<Vec3>()
            * 4f32.powi(first as i32);
        assert!(rsm_total.min_element() > 1.0, "the RSM is dark: {rsm_total}");
        let err = (slice_total / rsm_total - Vec3::ONE).abs().max_element();
        assert!(err < 0.005, "{injection:?}: slices {slice_total} vs RSM {rsm_total}");
    }
}

/// The GPU's slices, volume and gather equal the golden model run on the same RSM, with the
/// default's moments and occlusion.
#[test]
fn gpu_matches_the_golden_model() {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    // All 16 transfers at R = 64: two coarse transfer groups, every group summed by walkers
    // (`cs_walk`) and chained, group 0 (transfers 1–5) writing the volume. Then 64 slices and transfers at R = 32, whose group 0 has optical
    // depth and whose last two groups, of 23 and 19 transfers, `cs_groups` sums (the collection
    // reads them and the chained group 0). The model gathers at every pixel (the half-resolution upsample
    // is held to this full gather by `the_half_resolution_gather_matches_the_full_one`).
    let full = BirsmSettings { gather: GatherResolution::Full, ..small() };
    let walked = BirsmSettings { transfers: 16, slice_resolution: 64, ..full.clone() };
    let grouped = BirsmSettings { slices: 64, transfers: 64, ..full };
    // The near field's light volume (`near_field` 2): no own slice, transfers from k = 2 on.
    let near = BirsmSettings { near_field: 2, ..walked.clone() };
    for (settings, all_walked) in [
        (birsm_settings(walked, 64), true),
        (birsm_settings(grouped, 64), false),
        (birsm_settings(near, 64), true),
    ] {
        assert!(settings.birsm.directional && settings.birsm.occlusion);
        let frame = render(&gpu, scene.clone(), settings.clone(), (48, 48));
        let vpls = frame.read_rsm_vpls().unwrap();
        let volume = SceneVolume::new(&scene.bounds());
        let b = &settings.birsm;
        // The propagation's coarse transfer groups are part of what is compared.
        let lods = reference::transfer_lods(&volume, b, 0);
        let groups = transfer_groups(&lods, b);
        assert!(groups.iter().filter(|g| g.resolution < b.volume_resolution()).count() >= 2, "{groups:?}");
        assert_eq!(groups[0].first, b.near_field.max(1), "{groups:?}");
        let first = birsm::techniques::birsm::injection_level(&volume, b);
        let walks = walk_keys(&groups, &lods, first, b);
        assert_eq!(walks.len() == groups.len(), all_walked, "{walks:?} of {groups:?} walked");
        // The walkers are chained (each adds the next group's sums); with every group walked,
        // group 0's writes the volume and there is no collection, else the collection reads
        // group 0 and the groups `cs_groups` summed.
        assert!(walks.len() >= 2 && walks[..walks.len() - 1].iter().all(|k| k.chain), "{walks:?}");
        assert_eq!(walks[0].volume, all_walked, "{walks:?}");
        // Each walker runs its own group's transfers.
        for (w, g) in walks.iter().zip(&groups) {
            assert_eq!((w.first, w.transfers), (g.first, g.last + 1 - g.first), "{walks:?}");
        }
        // Both halves of each level of the reduction (4 × 4: two levels of 2 × 2) are part of it:
        // merged blocks and VPLs injected alone.
        assert_eq!(b.rsm_block, 4);
        let (mut level, mut side) = (vpls.clone(), 64);
        for l in 0..2 {
            let (next, rest) = reference::reduce_rsm(&level, side, &volume, b);
            let lit: Vec<f32> = rest
                .iter()
                .zip(&level)
                .filter(|(_, v)| v.flux.max_element() > 0.0)
                .map(|(r, _)| *r)
                .collect();
            let merged = lit.iter().filter(|r| **r == 0.0).count();
            let alone = lit.iter().filter(|r| **r == 1.0).count();
            assert!(
                merged > 0 && alone > 0,
                "level {l}: {merged} of {} lit VPLs merged, {alone} alone",
                lit.len()
            );
            (level, side) = (next, side / 2);
        }
        let mut stacks = reference::inject_rsm(&vpls, 64, &volume, b);
        reference::build_mips(&mut stacks);
        // Relative, plus a little of the channel's largest value, plus three f16 subnormal steps.
        // Each mip level rounds to f16 again: slice level `first + m` gets m × 2^-10 more
        // (`extra_rounding`, which the f16 steps after the mips set too).
        let extra_rounding = std::cell::Cell::new(0.0f32);
        let close = |gpu: f32, cpu: f32, scale: f32| {
            (gpu - cpu).abs() <= (2e-3 + extra_rounding.get()) * cpu.abs() + 1e-3 * scale + 1.8e-7
        };
        // The volume's spread, a difference of nearly equal sums, has its own bound below.
        let compare =
            |what: &str, gpu: &[Vec<[f32; 4]>; 6], cpu: &dyn Fn(usize) -> Vec<[f32; 4]>, channels: usize| {
                for (f, gpu) in gpu.iter().enumerate() {
                    let cpu = cpu(f);
                    assert_eq!(gpu.len(), cpu.len(), "{what} family {f}");
                    for i in 0..channels {
                        let max = cpu.iter().map(|t| t[i].abs()).fold(0.0, f32::max);
                        for (t, (g, c)) in gpu.iter().zip(&cpu).enumerate() {
                            assert!(
                                close(g[i], c[i], max),
                                "{what} family {f} texel {t} channel {i}: GPU {} vs CPU {} (max {max})",
                                g[i],
                                c[i]
                            );
                        }
                    }
                }
            };
        let widen = |t: &[f32; 3]| [t[0], t[1], t[2], 0.0];
        let moments = stacks.moments.as_ref().expect("moments are injected by default");
        // From the first level the images hold (level 1 here: `injection_level`) to the last.
        let first = frame.birsm_first_slice_level().unwrap();
        assert_eq!(first, stacks.flux[0].first_level as u32);
        // (40 slices, no power of two, inject into level 0.)
        if all_walked {
            assert!(first > 0, "the test covers injection into a level above 0");
            assert!(frame.read_birsm_slices(first - 1).is_err(), "level {} is not made", first - 1);
        }
        for level in [first, first + 2, 5] {
            let gpu_slices = frame.read_birsm_slices(level).unwrap().unwrap();
            let l = (level - first) as usize;
            extra_rounding.set(l as f32 / 1024.0);
            compare(
                &format!("slices level {level}"),
                &gpu_slices,
                &|f| stacks.flux[f].levels[l].iter().map(widen).collect(),
                3,
            );
            let gpu_moments = frame.read_birsm_slice_moments(level).unwrap().unwrap();
            compare(&format!("moments level {level}"), &gpu_moments, &|f| moments[f].levels[l].clone(), 4);
        }
        // The propagation's group sums are stored in f16 once more (techniques/birsm/propagate
        // `PLANES_FORMAT`) before they are added up: one more step of f16 rounding.
        extra_rounding.set(1.0 / 1024.0);
        let opacity = Opacity::build(&scene.triangles(), &volume, b);
        let volumes: [FamilyVolume; 6] = reference::propagate(&stacks, Some(&opacity), &volume, b);
        for (f, v) in volumes.iter().enumerate() {
            assert!(v.texels.iter().any(|t| t[0] > 0.0) || f == 3, "family {f} is empty");
        }
        // Occlusion has an effect here, or the comparison would not test it.
        let open: [FamilyVolume; 6] = reference::propagate(&stacks, None, &volume, b);
        let total =
            |v: &[FamilyVolume; 6]| v.iter().flat_map(|f| &f.texels).map(|t| t[0] as f64).sum::<f64>();
        assert!(total(&volumes) < 0.98 * total(&open), "{} vs {}", total(&volumes), total(&open));
        let gpu_volume = frame.read_birsm_volume().unwrap().unwrap();
        compare("volume", &gpu_volume, &|f| volumes[f].texels.clone(), 3);
        // The spread L·σ² (alpha) is M2 − |M1|²/L, the difference of two sums that each carry
        // the f16 rounding of the moment slices, their mips, the group sums and the volume: its
        // error is a share of those terms, not of itself (where the sources are compact it is a
        // small difference of large ones). Bound: 16 f16 steps of M2 + |M1|²/L = L·σ² + 2|M1|²/L,
        // from the model's moments: 2^-11 of it each, or 2^-24 below f16's normal range.
        for (f, gpu) in gpu_volume.iter().enumerate() {
            let (pu, pv) = birsm::techniques::birsm::plane_axes(f / 2);
            let cpu = &volumes[f];
            let max = cpu.texels.iter().map(|t| t[3].abs()).fold(0.0, f32::max);
            for (t, (g, c)) in gpu.iter().zip(&cpu.texels).enumerate() {
                let m = cpu.moments[t];
                let squares = if m[3] > 0.0 { (m[pu] * m[pu] + m[pv] * m[pv]) / m[3] } else { 0.0 };
                let terms = c[3].abs() + 2.0 * squares;
                assert!(
                    close(g[3], c[3], max) || (g[3] - c[3]).abs() <= 16.0 * (terms / 2048.0 + 2f32.powi(-24)),
                    "volume family {f} texel {t} spread: GPU {} vs CPU {} (terms {terms})",
                    g[3],
                    c[3]
                );
            }
        }
        let gpu_volume_moments = frame.read_birsm_volume_moments().unwrap().unwrap();
        compare("volume moments", &gpu_volume_moments, &|f| volumes[f].moments.clone(), 4);
        // The gather at every geometry pixel, with each volume filter, from the GPU's own volume
        // (the variance amplifies f16 rounding; the propagation's match is checked above). The
        // near field's gather, which samples the RSM, is held to Mitsuba (tests/quality.rs).
        if b.near_field > 0 {
            continue;
        }
        let volumes: [FamilyVolume; 6] = std::array::from_fn(|f| FamilyVolume {
            texels: gpu_volume[f].clone(),
            moments: gpu_volume_moments[f].clone(),
            ..volumes[f].clone()
        });
        let cube =
            reference::ambient_cube(&volumes, &volume, b, frame.renderer.rsm_flux_scale(), Some(&opacity));
        let mut frame = frame;
        for filter in [VolumeFilter::Cubic, VolumeFilter::Trilinear] {
            let mut s = settings.clone();
            s.birsm.filter = filter;
            frame.renderer.set_settings(s.clone()).unwrap();
            frame.render().unwrap();
            let b = &s.birsm;
            let (pos, indirect) = (frame.read_positions().unwrap(), frame.read_indirect().unwrap());
            let normals = frame.read_normals().unwrap();
            let albedos = frame.read_albedo().unwrap();
            let flux_scale = frame.renderer.rsm_flux_scale();
            let mut checked = 0;
            let max = indirect.pixels.iter().map(|p| p[1]).fold(0.0, f32::max);
            for (x, y, p) in pixels(&pos) {
                if p[3] == 0.0 {
                    continue;
                }
                let n = normals.get(x, y);
                let a = albedos.get(x, y);
                let e = reference::gather(
                    &volumes,
                    Some(&cube),
                    &volume,
                    b,
                    flux_scale,
                    Vec3::new(p[0], p[1], p[2]),
                    Vec3::new(n[0], n[1], n[2]),
                );
                let expected = Vec3::new(a[0], a[1], a[2]) * e / std::f32::consts::PI;
                let got = indirect.get(x, y);
                for i in 0..3 {
                    assert!(
                        (got[i] - expected[i]).abs() <= 5e-3 * expected[i].abs() + 1e-3 * max,
                        "{filter}: pixel ({x},{y}): {} vs {}",
                        got[i],
                        expected[i]
                    );
                }
                checked += 1;
            }
            assert!(checked > 1000);
        }
    }
}

/// No visible slice bands: on `cornell`'s back wall (the window where the thesis' trilinear
/// reconstruction shows them), the kink ratio of the indirect light's profiles down and across
/// stays ≤ 6 with the cubic filter; with trilinear the same measure sees the bands.
/// The default half-resolution gather against the full one: the same light (rel. RMSE and a
/// high percentile of the per-pixel difference bounded), and no leak across depth edges (the
/// pixels whose 3 × 3 neighbourhood spans an edge are bounded alike). Measured at 256² on
/// lavapipe (rel. RMSE / 99th percentile / at edges): cornell 0.0118 / 0.087 / 0.14, room
/// 0.0725 / 0.323 / 0.78; room's 99th percentile was 0.270 with the lateral attenuation taken
/// at every cell rather than per 2³ block (`LATERAL_BLOCK`), whose steps the half-resolution
/// samples see a pixel apart. The bounds leave room for drivers.
#[test]
fn the_half_resolution_gather_matches_the_full_one() {
    let gpu = gpu();
    for name in ["cornell", "room"] {
        let render_with = |gather| {
            let mut s = RenderSettings { technique: Technique::Birsm, ..Default::default() };
            s.birsm.gather = gather;
            let frame = render(&gpu, Scene::builtin(name).unwrap(), s, (256, 256));
            (frame.read_indirect().unwrap(), frame.read_positions().unwrap())
        };
        let ((half, positions), (full, _)) =
            (render_with(GatherResolution::Half), render_with(GatherResolution::Full));
        let e = half.relative_rmse(&full);
        let mean =
            full.pixels.iter().map(|p| (p[0] + p[1] + p[2]) / 3.0).sum::<f32>() / full.pixels.len() as f32;
        // Pixels next to a depth edge: a neighbour's position more than 5 % of the scene away.
        let size = positions.width as i32;
        let extent = {
            let b = Scene::builtin(name).unwrap().bounds();
            b.size().max_element()
        };
        let at =
            |x: i32, y: i32| positions.pixels[(y.clamp(0, size - 1) * size + x.clamp(0, size - 1)) as usize];
        let mut edge = Vec::new();
        let mut all = Vec::new();
        for (i, (h, f)) in half.pixels.iter().zip(&full.pixels).enumerate() {
            let (x, y) = (i as i32 % size, i as i32 / size);
            let d = (0..3).map(|c| (h[c] - f[c]).abs()).fold(0.0f32, f32::max) / mean;
            let p = at(x, y);
            let near_edge = (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy))).any(|(dx, dy)| {
                let q = at(x + dx, y + dy);
                p[3] > 0.0
                    && q[3] > 0.0
                    && (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0, f32::max) > 0.05 * extent
            });
            all.push(d);
            if near_edge {
                edge.push(d);
            }
        }
        let p99 = |v: &mut Vec<f32>| {
            v.sort_by(f32::total_cmp);
            v[(v.len() as f32 * 0.99) as usize]
        };
        let (all99, edge99) = (p99(&mut all), p99(&mut edge));
        println!("{name}: rel RMSE {e:.4}, 99th percentile {all99:.4} of the mean, at edges {edge99:.4} ({} pixels)", edge.len());
        assert!(e <= 0.08, "{name}: half vs full rel. RMSE {e}");
        assert!(all99 <= 0.36, "{name}: 99th percentile difference {all99} of the mean");
        assert!(
            edge.len() > 100 && edge99 <= 3.0,
            "{name}: at {} edge pixels, 99th percentile {edge99}",
            edge.len()
        );
    }
}

#[test]
fn the_cubic_filter_leaves_no_slice_bands_on_the_back_wall() {
    use birsm::compare::{kink_ratio, window_profiles, CORNELL_BACK_WALL};
    let gpu = gpu();
    let ratios = |filter| {
        let mut s = RenderSettings { technique: Technique::Birsm, ..Default::default() };
        s.birsm.filter = filter;
        let frame = render(&gpu, Scene::builtin("cornell").unwrap(), s, (512, 512));
        let (down, across) = window_profiles(&frame.read_indirect().unwrap(), CORNELL_BACK_WALL);
        (kink_ratio(&down).unwrap(), kink_ratio(&across).unwrap())
    };
    let (cubic, trilinear) = (ratios(VolumeFilter::Cubic), ratios(VolumeFilter::Trilinear));
    assert!(cubic.0 <= 6.0 && cubic.1 <= 6.0, "cubic: kink ratios {cubic:?} (down, across)");
    assert!(trilinear.0 > 6.0 && trilinear.1 > 6.0, "trilinear shows bands: {trilinear:?}");
}

#[test]
fn a_static_light_skips_injection_and_propagation() {
    let gpu = gpu();
    let scene = Scene::builtin("cornell").unwrap();
    let settings = birsm_settings(small(), 128);
    let mut frame = Offscreen::new(&gpu, scene.clone(), settings.clone(), (64, 64)).unwrap();
    frame.render().unwrap();
    let first = frame.renderer.last_frame_passes().to_vec();
    assert!(first.contains(&"rsm") && first.contains(&"inject") && first.contains(&"propagate"), "{first:?}");
    frame.scene.camera.position += Vec3::new(40.0, -20.0, 30.0);
    frame.render().unwrap();
    assert_eq!(
        frame.renderer.last_frame_passes(),
        ["gbuffer", "lighting", "birsm_gather", "birsm_upsample", "composite"]
    );
    let cached = frame.read_linear().unwrap();
    let mut moved = scene.clone();
    moved.camera = frame.scene.camera;
    let fresh = render(&gpu, moved, settings.clone(), (64, 64)).read_linear().unwrap();
    assert_eq!(cached, fresh, "the cached frame differs from a fresh render");
    // Switching the gather's filter keeps the volume: only the gather side runs, and the frame
    // equals a fresh render with that filter; so does the lookup offset with one bounce (the
    // kept resources take the new value: they once kept the old one). Changing a volume
    // setting does not keep it.
    let mut trilinear = settings.clone();
    trilinear.birsm.filter = VolumeFilter::Trilinear;
    let mut offset = trilinear.clone();
    offset.birsm.lookup_offset = 0.5;
    for (what, switched) in [("filter", &trilinear), ("offset", &offset)] {
        frame.renderer.set_settings(switched.clone()).unwrap();
        frame.render().unwrap();
        assert_eq!(
            frame.renderer.last_frame_passes(),
            ["gbuffer", "lighting", "birsm_gather", "birsm_upsample", "composite"]
        );
        let mut moved = scene.clone();
        moved.camera = frame.scene.camera;
        let fresh = render(&gpu, moved, switched.clone(), (64, 64)).read_linear().unwrap();
        assert_eq!(frame.read_linear().unwrap(), fresh, "the {what} switch differs from a fresh render");
    }
    let mut fewer = offset;
    fewer.birsm.transfers = 4;
    frame.renderer.set_settings(fewer).unwrap();
    frame.render().unwrap();
    assert!(frame.renderer.last_frame_passes().contains(&"propagate"));
    // Moving the light invalidates the cache.
    if let Light::Spot(s) = &mut frame.scene.lights[0] {
        s.position.x += 5.0;
    }
    frame.render().unwrap();
    assert!(frame.renderer.last_frame_passes().contains(&"inject"));
    // The opacity volume depends on the geometry and the slicing only: built once through all
    // of the above, again for another slicing.
    assert_eq!(frame.renderer.opacity_builds(), 1);
    let mut sliced = frame.renderer.settings().clone();
    sliced.birsm.slices = 8;
    sliced.birsm.transfers = 8;
    frame.renderer.set_settings(sliced).unwrap();
    frame.render().unwrap();
    assert_eq!(frame.renderer.opacity_builds(), 2);
    // Every bounce is cached with the rest: a still light runs none of them, and the cached
    // frame equals a fresh one.
    let mut two = frame.renderer.settings().clone();
    two.birsm.bounces = 2;
    frame.renderer.set_settings(two.clone()).unwrap();
    frame.render().unwrap();
    assert!(
        frame.renderer.last_frame_passes().contains(&"bounce"),
        "{:?}",
        frame.renderer.last_frame_passes()
    );
    frame.scene.camera.position += Vec3::new(-10.0, 5.0, 0.0);
    frame.render().unwrap();
    assert_eq!(
        frame.renderer.last_frame_passes(),
        ["gbuffer", "lighting", "birsm_gather", "birsm_upsample", "composite"]
    );
    let fresh = render(&gpu, frame.scene.clone(), two, (64, 64)).read_linear().unwrap();
    assert_eq!(frame.read_linear().unwrap(), fresh, "the cached bounces differ from a fresh render");
}

fn floor_redness(indirect: &HdrImage, pos: &HdrImage, lo: f32, hi: f32) -> Vec3 {
    pixels(pos)
        .filter(|(_, _, p)| p[3] > 0.0 && p[1].abs() < 0.5 && p[0] > lo && p[0] < hi)
        .map(|(x, y, _)| {
            let e = indirect.get(x, y);
            Vec3::new(e[0], e[1], e[2])
        })
        .sum()
}

#[test]
fn cornell_bleeds_red_and_green_onto_the_shadowed_floor() {
    let gpu = gpu();
    let settings =
        RenderSettings { indirect_on: IndirectOn::Shadowed, ..birsm_settings(BirsmSettings::default(), 512) };
    let frame = render(&gpu, Scene::builtin("cornell").unwrap(), settings, (128, 128));
    let (indirect, pos) = (frame.read_indirect().unwrap(), frame.read_positions().unwrap());
    let red = floor_redness(&indirect, &pos, 470.0, 560.0);
    let green = floor_redness(&indirect, &pos, -1.0, 90.0);
    assert!(red.x > 0.0 && green.y > 0.0, "no indirect light on the floor near the walls: {red} {green}");
    assert!(red.x / red.y > 1.2 * green.x / green.y, "near red {red} vs near green {green}");
    assert!(green.y / green.x > red.y / red.x);
}

#[test]
fn room_sun_patch_lights_the_ceiling_and_the_shadowed_walls() {
    let gpu = gpu();
    let scene = Scene::builtin("room").unwrap();
    let frame = render(&gpu, scene, birsm_settings(BirsmSettings::default(), 512), (160, 120));
    let (indirect, pos, direct) =
        (frame.read_indirect().unwrap(), frame.read_positions().unwrap(), frame.read_direct().unwrap());
    // Ceiling above the sunlit patch (x 0.9..2.6 m, z 2..5.8 m) vs the far end of the ceiling.
    let ceiling = |x0: f32, x1: f32, z0: f32, z1: f32| {
        let v: Vec<f32> = pixels(&pos)
            .filter(|(_, _, p)| p[3] > 0.0 && p[1] > 2.99 && p[0] > x0 && p[0] < x1 && p[2] > z0 && p[2] < z1)
            .map(|(x, y, _)| indirect.get(x, y)[1])
            .collect();
        (v.iter().sum::<f32>() / v.len().max(1) as f32, v.len())
    };
    let (above, n_above) = ceiling(0.9, 2.6, 2.0, 5.8);
    let (far, n_far) = ceiling(3.6, 5.0, 2.0, 6.0);
    assert!(n_above > 20 && n_far > 20, "{n_above} {n_far} ceiling pixels");
    assert!(above > 2.0 * far && above > 0.0, "ceiling above the patch {above} vs far {far}");
    // Shadowed walls get indirect light.
    let walls: Vec<f32> = pixels(&pos)
        .filter(|(x, y, p)| p[3] > 0.0 && p[1] > 0.3 && p[1] < 2.7 && direct.get(*x, *y)[3] == 0.0)
        .map(|(x, y, _)| indirect.get(x, y)[0] + indirect.get(x, y)[1] + indirect.get(x, y)[2])
        .collect();
    let lit = walls.iter().filter(|e| **e > 0.0).count();
    assert!(
        walls.len() > 1000 && lit as f32 > 0.9 * walls.len() as f32,
        "{lit} of {} wall pixels lit",
        walls.len()
    );
}

/// Slices are fixed in world space, so a small light move changes the indirect light by a small
/// amount that shrinks with the step (no slice popping: a pop would not shrink). Steps of 0.5°
/// and 1°, judged by the 99.5th percentile of the pixels' change (a pop moves a band of
/// hundreds of pixels): single RSM texels crossing silhouettes (the window's edge in `room`) set
/// the worst few pixels, with any filter — the worst pixel changes by 0.026–0.036 of the image
/// maximum at 0.25° and 0.5°, and by 0.046 at 0.5° with the 2 × 2 RSM reduction and the trilinear
/// filter (one spot by the window frame; the mean change 0.0020 either way). Reading one cell in
/// front of the surface (`BirsmSettings::lookup_offset`) and taking the own slice's light
/// (`own_slice`), the cube's sunlit face takes the light of the sun patch's edge beside its
/// foot, which moves with the light: the worst pixel changes by 0.071 at 0.5° and 0.124 at 1°
/// (trilinear 0.082 and 0.146; 0.027 and 0.051 reading at the surface without the own slice) —
/// in proportion to the step, so a gradient and not a pop; the worst pixel must shrink with the
/// step too. Measured 2026-12-24, with the weight near the sources (docs/birsm.md "Near the
/// sources"): cubic 0.080 at 0.5° and 0.141 at 1°, trilinear 0.095 and 0.155; the cheap near
/// field (K = 1, 16 samples: the RSM's VPLs sampled per pixel, whose samples move with the
/// light's RSM) 0.053 and 0.108 — held to the same bounds.
#[test]
fn a_small_light_move_changes_the_indirect_light_smoothly() {
    let gpu = gpu();
    let scene = Scene::builtin("room").unwrap();
    let cheap_near_field = BirsmSettings { near_field: 1, near_samples: 16, ..Default::default() };
    for birsm in [
        BirsmSettings::default(),
        cheap_near_field,
        BirsmSettings { filter: VolumeFilter::Trilinear, ..Default::default() },
    ] {
        let (filter, near) = (birsm.filter, birsm.near_field);
        let settings = birsm_settings(birsm, 512);
        let rotated = |degrees: f32| {
            let mut s = scene.clone();
            let Light::Directional(d) = &mut s.lights[0] else { panic!() };
            d.direction = glam::Quat::from_rotation_y(degrees.to_radians()) * d.direction;
            render(&gpu, s, settings.clone(), (128, 96)).read_indirect().unwrap()
        };
        let base = rotated(0.0);
        let max = base.pixels.iter().map(|p| p[0] + p[1] + p[2]).fold(0.0, f32::max);
        // The 99.5th percentile and the largest change, relative to the image's maximum.
        let change = |img: &HdrImage| {
            let mut d: Vec<f32> = base
                .pixels
                .iter()
                .zip(&img.pixels)
                .map(|(p, q)| ((p[0] + p[1] + p[2]) - (q[0] + q[1] + q[2])).abs() / max)
                .collect();
            d.sort_by(f32::total_cmp);
            (d[(d.len() as f32 * 0.995) as usize], d[d.len() - 1])
        };
        let ((half, half_worst), (full, full_worst)) = (change(&rotated(0.5)), change(&rotated(1.0)));
        eprintln!(
            "{filter}, near field {near}: light rotated 0.5°: 99.5th percentile change {half:.4} of the maximum (worst {half_worst:.4}); \
             1°: {full:.4} (worst {full_worst:.4})"
        );
        assert!(
            full > 0.0 && full_worst < 0.2,
            "{filter}, near field {near}: a 1° move changed a pixel by {full_worst} of the maximum"
        );
        assert!(
            half < 0.75 * full,
            "{filter}, near field {near}: the change does not shrink with the step ({half} vs {full})"
        );
        assert!(
            half_worst < 0.75 * full_worst,
            "{filter}, near field {near}: the worst pixel's change does not shrink with the step ({half_worst} vs {full_worst})"
        );
    }
}

#[test]
fn presets_render_both_scenes_cleanly() {
    let gpu = gpu();
    for preset in [Preset::Default, Preset::Thesis] {
        for name in ["cornell", "room"] {
            let settings =
                RenderSettings { technique: Technique::Birsm, ..Default::default() }.with_preset(preset);
            let frame = render(&gpu, Scene::builtin(name).unwrap(), settings, (64, 48));
            let (linear, indirect) = (frame.read_linear().unwrap(), frame.read_indirect().unwrap());
            assert!(
                linear.pixels.iter().chain(&indirect.pixels).flatten().all(|v| v.is_finite()),
                "{preset:?} {name}"
            );
            assert!(indirect.pixels.iter().any(|p| p[1] > 0.0), "{preset:?} {name}: no indirect light");
        }
    }
}

/// Several lights: each has its own RSM layers, all go into one light volume (so the indirect
/// light of two is the sum of each alone, for BIRSM, LPV and RSM), and a light that stands
/// still keeps its layers: moving one light redraws only its views.
#[test]
fn lights_add_in_one_volume_and_are_cached_one_by_one() {
    let gpu = gpu();
    let both = Scene::builtin("cornell-lamp").unwrap();
    let small_birsm = small();
    let small = |technique| RenderSettings {
        technique,
        birsm: small_birsm.clone(),
        rsm: RsmSettings { resolution: 128, samples: 64, ..Default::default() },
        ..Default::default()
    };
    // Directional transfer weights by the mean direction the light came from, which for two
    // lights is not each one's: linear only without it (with it, within a few per cent).
    let plain = RenderSettings {
        birsm: BirsmSettings { directional: false, ..small_birsm.clone() },
        ..small(Technique::Birsm)
    };
    let cases = [
        (small(Technique::Birsm), 0.05),
        (plain, 0.01),
        (small(Technique::Lpv), 0.01),
        (small(Technique::Rsm), 0.01),
    ];
    for (settings, bound) in cases {
        let technique = settings.technique;
        let indirect = |lights: Vec<Light>| {
            let scene = Scene { lights, ..both.clone() };
            render(&gpu, scene, settings.clone(), (48, 48)).read_indirect().unwrap()
        };
        let ab = indirect(both.lights.clone());
        let (a, b) = (indirect(vec![both.lights[0]]), indirect(vec![both.lights[1]]));
        let sum = HdrImage {
            pixels: a
                .pixels
                .iter()
                .zip(&b.pixels)
                .map(|(p, q)| std::array::from_fn(|c| p[c] + q[c]))
                .collect(),
            ..a.clone()
        };
        // Fixed-point sums (BIRSM, LPV) round at another scale with more texels.
        let e = sum.relative_rmse(&ab);
        assert!(e < bound, "{technique}: sum of each alone vs both: {e}, bound {bound}");
        assert!(b.relative_rmse(&ab) > 0.1, "{technique}: the point light's share matters");
    }
    let mut frame = Offscreen::new(&gpu, both.clone(), small(Technique::Birsm), (48, 48)).unwrap();
    frame.render().unwrap();
    assert_eq!(frame.renderer.gi().rsm_views_drawn(), 7, "a spot (one view) and a point light (six)");
    assert_eq!(frame.renderer.rsm_targets().unwrap().layer_count(), 7);
    frame.render().unwrap();
    assert_eq!(frame.renderer.gi().rsm_views_drawn(), 0);
    assert!(!frame.renderer.last_frame_passes().contains(&"inject"));
    let Light::Point(p) = &mut frame.scene.lights[1] else { panic!() };
    p.position.x += 10.0;
    frame.render().unwrap();
    assert_eq!(frame.renderer.gi().rsm_views_drawn(), 6, "only the point light's faces");
    assert!(frame.renderer.last_frame_passes().contains(&"inject"), "the volume sums every light again");
    let Light::Spot(s) = &mut frame.scene.lights[0] else { panic!() };
    s.position.x += 10.0;
    frame.render().unwrap();
    assert_eq!(frame.renderer.gi().rsm_views_drawn(), 1, "only the spot's view");
    // Fewer lights: the RSM shrinks to their views, the frame equals a fresh render.
    frame.scene.lights.truncate(1);
    frame.render().unwrap();
    assert_eq!(frame.renderer.rsm_targets().unwrap().layer_count(), 1);
    let fresh = render(&gpu, frame.scene.clone(), small(Technique::Birsm), (48, 48));
    assert_eq!(frame.read_linear().unwrap(), fresh.read_linear().unwrap());
    // More than the maximum is an error, not a panic; the renderer keeps working.
    frame.scene.lights = vec![both.lights[0]; birsm::scene::MAX_LIGHTS + 1];
    let e = frame.render().unwrap_err().to_string();
    assert!(e.contains("lights"), "{e}");
    frame.scene.lights.truncate(2);
    frame.render().unwrap();
}

/// A point light inside a closed box of albedo a: every bounce's light lands on the walls, so
/// the power each bounce receives is a times the last one's (P_{b+1} = a·P_b, P_1 = the RSM's
/// reflected flux) and the B-bounce light is the geometric series' first B terms. BIRSM's
/// bounces read back as the flux their surface samples reflect (a · the power bounce b brought
/// them), and the indirect image's mean.
#[test]
fn bounces_in_a_closed_box_follow_the_geometric_series() {
    let gpu = gpu();
    for a in [0.3f32, 0.7] {
        let scene = closed_box(Vec3::splat(a), Vec3::splat(10.0), 0.9, 100.0);
        let mut reflected = vec![];
        let mut mean = vec![];
        for bounces in 1..=3 {
            let settings = birsm_settings(BirsmSettings { bounces, ..Default::default() }, 128);
            let frame = render(&gpu, scene.clone(), settings, (48, 48));
            if bounces == 1 {
                let rsm: Vec3 = frame.read_rsm_vpls().unwrap().iter().map(|v| v.flux).sum();
                reflected.push(rsm.x / frame.renderer.rsm_flux_scale());
            } else {
                let flux = frame.read_birsm_bounce_flux().unwrap().expect("bounce flux");
                reflected.push(flux.iter().map(|f| f.x).sum::<f32>());
            }
            let img = frame.read_indirect().unwrap();
            mean.push(img.pixels.iter().map(|p| p[0] as f64).sum::<f64>() / img.pixels.len() as f64);
        }
        // reflected[b - 1]: the flux the sources of bounce b reflect (b = 1: the RSM).
        let exact = a * 4.0 * std::f32::consts::PI * 10.0;
        assert!(rel(reflected[0], exact) < 0.02, "a = {a}: RSM {} vs {exact}", reflected[0]);
        let received = [reflected[1] / a, reflected[2] / a];
        let (first, second) = (received[0] / reflected[0], received[1] / reflected[1]);
        // Measured: 1.042 and 1.050-1.051 for both albedos (the gather over-counts a little).
        for (b, r) in [first, second].iter().enumerate() {
            assert!(
                (0.95..=1.1).contains(r),
                "a = {a}: bounce {} receives {r} of the power it was sent",
                b + 1
            );
        }
        // Each bounce adds a times the last one's light to the image (measured 0.313 for 0.3,
        // 0.731 for 0.7): B bounces are the series' first B terms.
        let ratio = (mean[2] - mean[1]) / (mean[1] - mean[0]);
        assert!(mean[0] < mean[1] && mean[1] < mean[2], "a = {a}: means {mean:?}");
        assert!((ratio / a as f64 - 1.0).abs() < 0.1, "a = {a}: image bounce 3 / bounce 2 = {ratio}");
    }
}

/// The near field's denoise (`BirsmSettings::near_denoise`, `fs_near_denoise`) averages the
/// noise of its turned sampling pattern: at one sample a pixel, 16 samples denoised come closer
/// to 1024 samples without it than 16 samples without it do, and keep their mean. It is a
/// setting of the gather: switching it keeps the light volume, and the frame equals a fresh
/// render. Measured 2026-12-24 (`room`, 640 × 480): 0.113 raw, 0.055 denoised, the mean
/// within 0.01 %.
#[test]
fn the_near_fields_denoise_averages_its_noise() {
    let gpu = gpu();
    let scene = Scene::builtin("room").unwrap();
    // At 160 × 120 a 3 × 3 block of half-resolution samples spans a tenth of the image and
    // the average blurs the near light more than it removes noise (measured 0.080 → 0.090);
    // from 320 × 240 on it helps (0.107 → 0.080; at 1280 × 960 0.099 → 0.038).
    let size = (640, 480);
    let near = |samples: u32, denoise: bool| {
        let birsm = BirsmSettings {
            near_field: 1,
            near_samples: samples,
            near_denoise: denoise,
            ..Default::default()
        };
        RenderSettings { technique: Technique::Birsm, birsm, ..Default::default() }
    };
    let indirect = |s: RenderSettings| render(&gpu, scene.clone(), s, size).read_indirect().unwrap();
    let many = indirect(near(1024, false));
    let (raw, denoised) = (indirect(near(16, false)), indirect(near(16, true)));
    let (e_raw, e_denoised) = (raw.relative_rmse(&many), denoised.relative_rmse(&many));
    let mean = |i: &HdrImage| i.pixels.iter().map(|p| (p[0] + p[1] + p[2]) as f64).sum::<f64>();
    let drift = mean(&denoised) / mean(&raw) - 1.0;
    eprintln!("16 samples against 1024: {e_raw:.4} raw, {e_denoised:.4} denoised; mean {drift:+.4}");
    assert!(e_denoised < 0.7 * e_raw, "denoised {e_denoised} against raw {e_raw}");
    assert!(drift.abs() < 0.01, "the denoise moved the mean by {drift}");
    // Off again: the volume is kept, and the frame is a fresh render's.
    let mut frame = render(&gpu, scene.clone(), near(16, true), size);
    frame.renderer.set_settings(near(16, false)).unwrap();
    frame.render().unwrap();
    let passes = frame.renderer.last_frame_passes();
    assert!(!passes.contains(&"inject") && passes.contains(&"birsm_upsample"), "{passes:?}");
    assert_eq!(frame.read_indirect().unwrap(), raw, "switching the denoise off differs from a fresh render");
}
