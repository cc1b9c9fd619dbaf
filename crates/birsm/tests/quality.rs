//! Quality against the committed Mitsuba 3 references (`references/`, made by `tools/reference`).

mod common;

use birsm::compare::{compare, Comparison, Reference};
use birsm::scene::Scene;
use birsm::{RenderSettings, Technique};
use common::*;

fn reference(scene: &str) -> Reference {
    Reference::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../references").join(scene))
        .unwrap()
}

fn run(scene: &str, settings: RenderSettings, supersample: u32) -> Comparison {
    let gpu = gpu();
    compare(&gpu, &Scene::builtin(scene).unwrap(), &settings, &reference(scene), supersample).unwrap().0
}

fn technique(t: Technique) -> RenderSettings {
    RenderSettings { technique: t, ..Default::default() }
}

/// The camera, the light and the materials match Mitsuba's: birsm's direct image equals the
/// reference's within twice the reference's own noise plus 0.05 %, away from edges (geometric
/// and shadow edges, where 4 × 4 supersampling and Mitsuba's exact pixel integral differ).
#[test]
fn direct_light_aligns_with_mitsuba() {
    // cornell-lamp: a spot and a point light (six cube faces, each point shaded from one).
    for scene in ["cornell", "room", "cornell-lamp"] {
        let c = run(scene, technique(Technique::Direct), 4);
        let bound = 2.0 * c.reference_noise.direct + 0.0005;
        eprintln!(
            "{scene}: direct rel. RMSE {:.4} away from {} edge pixels, bound {bound:.4}",
            c.direct_rel_rmse_interior, c.edge_pixels
        );
        assert!(c.direct_rel_rmse_interior <= bound, "{scene} does not align: {c:?}");
        assert!(c.edge_pixels < c.pixels / 4, "{scene}: too many edge pixels left out: {}", c.edge_pixels);
    }
}

/// The metric can tell: twice the indirect light scores clearly worse.
#[test]
fn a_wrong_indirect_scores_worse() {
    let right = run("cornell", technique(Technique::Birsm), 2);
    let mut doubled = technique(Technique::Birsm);
    doubled.birsm.intensity = 2.0;
    let wrong = run("cornell", doubled, 2);
    assert!(wrong.indirect_rel_rmse > 1.3 * right.indirect_rel_rmse, "{right:?} vs {wrong:?}");
    assert!(wrong.final_flip > right.final_flip);
}

/// Today's figures (supersample 2) as regression bounds: the indirect error of rsm, birsm and lpv
/// may not grow by more than 10 %. Recorded 2026-12-13 with the committed references; birsm's
/// on 2026-12-22, after the plane's edges and the centroid-keeping mips (docs/birsm.md "The
/// plane's edges"; 0.5682 and 1.1746 before directional transfer and occlusion; 0.3546, 0.6952
/// and 0.3160 on 2026-12-16; 0.2494, 0.4792 and 0.1980 before the plane's edges); on
/// 2026-12-24 after the weight near the sources (docs/birsm.md "Near the sources"; 0.2172,
/// 0.4180 and 0.1728 before).
#[test]
fn indirect_error_does_not_regress() {
    for (scene, t, recorded) in [
        ("cornell", Technique::Rsm, 0.2028),
        ("cornell", Technique::Birsm, 0.2046),
        ("room", Technique::Rsm, 0.3542),
        ("room", Technique::Birsm, 0.3846),
        ("cornell", Technique::Lpv, 1.4104),
        ("room", Technique::Lpv, 2.1937),
        // Two lights, one of them a point light (recorded 2026-12-17, 4096-spp reference).
        ("cornell-lamp", Technique::Rsm, 0.1917),
        ("cornell-lamp", Technique::Birsm, 0.1601),
        ("cornell-lamp", Technique::Lpv, 0.9706),
    ] {
        let c = run(scene, technique(t), 2);
        eprintln!("{scene} {t}: indirect rel. RMSE {:.4} (recorded {recorded})", c.indirect_rel_rmse);
        assert!(c.indirect_rel_rmse <= 1.1 * recorded, "{scene} {t} regressed: {c:?}");
    }
}

/// The near field from the RSM (`BirsmSettings::near_field`; docs/birsm.md "The near field from
/// the RSM") brings the indirect light closer to Mitsuba's than the default where the near light
/// is most of the error, and its cheap setting on every scene with a reference: the built-in
/// two, and `partition` and `lamps` (tools/testdata/scenes, not used to choose anything;
/// `lamps`: two point lights, twelve light views). Measured 2026-12-24 at one sample a pixel,
/// with the near field's denoise and the weight near the sources (docs/birsm.md "Near the
/// sources"), default → K = 2 (64 samples) → K = 1 with 16 samples (the cheap setting): cornell
/// 0.2148 → 0.2169 → 0.2107, room 0.4046 → 0.3457 → 0.3920, partition 0.3363 → 0.3023 →
/// 0.3264, cornell-lamp 0.1696 → 0.1805 → 0.1676, lamps 0.1407 → 0.1414 → 0.1410. Bounded: K = 2 on `room`
/// better by at least 10 %, nowhere more than 2 % worse but on `cornell-lamp` (8 %: the
/// default's weight near the sources now does better than K = 2's 64 samples there, 0.1815 →
/// 0.1696 for the default, 0.1825 → 0.1805 for K = 2); the cheap setting better than the
/// default on four, within 1 % of it on `lamps` (0.1410 → 0.1410 against 0.1440 → 0.1407).
#[test]
fn the_near_field_from_the_rsm_brings_the_light_closer_to_mitsuba() {
    let gpu = gpu();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for (scene, gain) in [
        ("cornell", -0.02),
        ("room", 0.10),
        ("tools/testdata/scenes/partition.toml", -0.02),
        ("cornell-lamp", -0.08),
        ("tools/testdata/scenes/lamps.toml", -0.02),
    ] {
        let s = if scene.contains('/') {
            Scene::load(&root.join(scene).to_string_lossy()).unwrap()
        } else {
            Scene::builtin(scene).unwrap()
        };
        let r = reference(&s.name);
        let mut settings = technique(Technique::Birsm);
        let default = compare(&gpu, &s, &settings, &r, 1).unwrap().0.indirect_rel_rmse;
        settings.birsm.near_field = 2;
        let near = compare(&gpu, &s, &settings, &r, 1).unwrap().0.indirect_rel_rmse;
        settings.birsm.near_field = 1;
        settings.birsm.near_samples = 16;
        let cheap = compare(&gpu, &s, &settings, &r, 1).unwrap().0.indirect_rel_rmse;
        eprintln!("{scene}: indirect rel. RMSE default {default:.4}, near field {near:.4}, K = 1 with 16 samples {cheap:.4}");
        assert!(near < (1.0 - gain) * default, "{scene}: near field {near} against the default's {default}");
        assert!(
            cheap < 1.01 * default,
            "{scene}: near field K = 1, 16 samples: {cheap} against the default's {default}"
        );
    }
}

/// With few samples each stands for much of the disc, and one that lands right beside the
/// receiver (a VPL at the foot of the wall it stands on) multiplied that share by 1/d²: single
/// pixels at several times any light Mitsuba has (`room`, K = 2, 16 samples: 3.31 where the
/// reference's brightest pixel is 0.86). Each sample is now bounded by its surface's
/// radiosity Φ/A, what a whole hemisphere of that surface would give. Measured 2026-12-22:
/// the brightest pixel 0.943, 1.09 × the reference's (3.84 × before the bound).
#[test]
fn few_near_field_samples_make_no_fireflies() {
    let gpu = gpu();
    let s = Scene::builtin("room").unwrap();
    let r = reference(&s.name);
    let mut settings = technique(Technique::Birsm);
    settings.birsm.near_field = 2;
    settings.birsm.near_samples = 16;
    let (_, images) = compare(&gpu, &s, &settings, &r, 1).unwrap();
    let brightest =
        |image: &birsm::HdrImage| image.pixels.iter().map(|p| p[0] + p[1] + p[2]).fold(0.0f32, f32::max);
    let (ours, theirs) = (brightest(&images.indirect), brightest(&r.indirect));
    eprintln!("room, K = 2, 16 samples: brightest indirect pixel {ours:.3}, the reference's {theirs:.3}");
    assert!(ours <= 1.5 * theirs, "a firefly: {ours} against the reference's brightest {theirs}");
}

/// A second bounce against Mitsuba's two-bounce light (references/<scene>-bounces2, max_depth 4
/// minus 2): closer to it than one bounce is, and no worse against it than one bounce is
/// against the one-bounce reference (the goal of docs/birsm.md "More than one bounce"). Recorded
/// 2026-12-17 at supersample 2: cornell 0.3188 (one bounce against the 1-bounce reference
/// 0.3541), room 0.5564 (0.6923).
#[test]
fn two_bounces_match_the_two_bounce_reference() {
    let gpu = gpu();
    for (scene, recorded) in [("cornell", 0.3188), ("room", 0.5564)] {
        let two_bounces = reference(&format!("{scene}-bounces2"));
        assert_eq!(two_bounces.info.bounces, 2);
        let mut settings = technique(Technique::Birsm);
        let mut error = |bounces: u32, reference: &Reference| {
            settings.birsm.bounces = bounces;
            let s = Scene::builtin(scene).unwrap();
            compare(&gpu, &s, &settings, reference, 2).unwrap().0.indirect_rel_rmse
        };
        let (one_vs_one, one_vs_two, two_vs_two) =
            (error(1, &reference(scene)), error(1, &two_bounces), error(2, &two_bounces));
        eprintln!("{scene}: B = 2 vs 2 bounces {two_vs_two:.4}, B = 1 vs 2 {one_vs_two:.4}, B = 1 vs 1 {one_vs_one:.4}");
        assert!(two_vs_two <= 1.1 * recorded, "{scene} regressed: {two_vs_two} (recorded {recorded})");
        assert!(two_vs_two < one_vs_two, "{scene}: the second bounce does not help");
        assert!(two_vs_two <= one_vs_one, "{scene}: two bounces {two_vs_two} worse than one {one_vs_one}");
    }
}

/// In `room`, the yellow cube's side faces turned away from the sunlit floor patch see none of
/// it: directional transfer and occlusion take most of the light that the patch's family used
/// to give them, and what is left is within a factor of 1.5 of Mitsuba's there (measured
/// 2026-12-24, once closed surfaces block once: 0.35 of both off, 0.93 of Mitsuba's; 1.83 of
/// Mitsuba's before).
#[test]
fn the_cube_faces_turned_away_from_the_sun_patch_stay_dark() {
    let gpu = gpu();
    let scene = Scene::builtin("room").unwrap();
    let r = reference("room");
    let (w, h) = (r.info.width, r.info.height);
    let frame = render(&gpu, scene.clone(), technique(Technique::Birsm), (w, h));
    let (pos, nrm, direct) =
        (frame.read_positions().unwrap(), frame.read_normals().unwrap(), frame.read_direct().unwrap());
    // The sunlit floor's centroid, weighted by its direct light.
    let (mut centre, mut weight) = (glam::Vec3::ZERO, 0.0);
    for (i, p) in pos.pixels.iter().enumerate() {
        let d = direct.pixels[i];
        if p[3] > 0.0 && nrm.pixels[i][1] > 0.9 && p[1] < 0.05 {
            let l = d[0] + d[1] + d[2];
            centre += glam::Vec3::new(p[0], p[1], p[2]) * l;
            weight += l;
        }
    }
    let centre = centre / weight;
    // The cube's side faces (centre (1.9, 0.4, 3.1), 0.8 m, turned 25° about y) facing away.
    let cube = glam::Vec3::new(1.9, 0.4, 3.1);
    let mask: Vec<bool> = (0..pos.pixels.len())
        .map(|i| {
            let (p, n) = (pos.pixels[i], nrm.pixels[i]);
            let (p, n) = (glam::Vec3::new(p[0], p[1], p[2]), glam::Vec3::new(n[0], n[1], n[2]));
            pos.pixels[i][3] > 0.0
                && (p - cube).length() < 0.7
                && p.y > 0.05
                && n.y.abs() < 0.5
                && n.dot(centre - p) < 0.0
        })
        .collect();
    let count = mask.iter().filter(|m| **m).count();
    assert!(count > 200, "{count} pixels on the faces turned away");
    let sum = |img: &birsm::HdrImage| -> f64 {
        img.pixels.iter().zip(&mask).filter(|(_, m)| **m).map(|(p, _)| (p[0] + p[1] + p[2]) as f64).sum()
    };
    let indirect = |settings: RenderSettings| compare(&gpu, &scene, &settings, &r, 1).unwrap().1.indirect;
    let mut off = technique(Technique::Birsm);
    off.birsm.directional = false;
    off.birsm.occlusion = false;
    let (ours, without, mitsuba) =
        (sum(&indirect(technique(Technique::Birsm))), sum(&indirect(off)), sum(&r.indirect));
    eprintln!(
        "faces turned away ({count} px): default {ours:.3}, both off {without:.3}, Mitsuba {mitsuba:.3}"
    );
    assert!(ours < 0.5 * without, "default {ours} vs both off {without}");
    assert!((1.0 / 1.5..1.5).contains(&(ours / mitsuba)), "default {ours} vs Mitsuba {mitsuba}");
}
