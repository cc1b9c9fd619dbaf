//! Exact probes of BIRSM's light volume (docs/birsm.md "The kernel and the plane's edges"): the
//! CPU golden model (`techniques/birsm/reference.rs`) fed analytic sets of VPLs, against their
//! exact unoccluded irradiance Σ Φ cos θ_e cos θ_r / (π r²) — no RSM, no rasterizer, no Monte
//! Carlo noise, so what it prints is the method's own error.
//!
//! `cargo run --release --example probes` prints, for a closed room [0.05, 0.95]³ in the unit
//! box (its six walls in the opacity volume), three emitters — the floor lit uniformly, the
//! x = 0.05 wall lit uniformly, a floor patch 0.2 wide in the middle — and for each inner face
//! the ratio ours / exact at 4 × 4 points (rows along the face's second axis), the face's total
//! ratio, and per emitter the total ratio and the relative RMSE over the 96 points.

use birsm::techniques::birsm::opacity::Opacity;
use birsm::techniques::birsm::reference::{ambient_cube, build_mips, gather, inject, propagate, Vpl};
use birsm::techniques::birsm::{BirsmSettings, SceneVolume};
use glam::Vec3;
use probe_room::{point, HI, LO};

mod probe_room;

fn main() {
    let volume = SceneVolume { min: Vec3::ZERO, size: Vec3::ONE };
    let s = BirsmSettings::default();
    let (lo, hi) = (LO, HI);
    let walls = probe_room::walls();
    let opacity = Opacity::build(&walls, &volume, &s);
    let n = 96;
    let grid = |a: usize, normal: Vec3, x0: f32, x1: f32| -> Vec<Vpl> {
        (0..n * n)
            .map(|i| {
                let t = |j: usize| x0 + (x1 - x0) * (j as f32 + 0.5) / n as f32;
                Vpl {
                    position: point(a, lo + 0.005, t(i % n), t(i / n)),
                    normal,
                    flux: Vec3::splat((x1 - x0).powi(2) / (n * n) as f32),
                }
            })
            .collect()
    };
    let emitters = [
        ("floor", grid(1, Vec3::Y, lo, hi)),
        ("wall x-", grid(0, Vec3::X, lo, hi)),
        ("patch", grid(1, Vec3::Y, 0.4, 0.6)),
    ];
    for (name, vpls) in emitters {
        let exact = |x: Vec3, normal: Vec3| probe_room::exact(&vpls, x, normal);
        let mut slices = inject(&vpls, &volume, &s, 128);
        build_mips(&mut slices);
        let volumes = propagate(&slices, Some(&opacity), &volume, &s);
        let cube = ambient_cube(&volumes, &volume, &s, 1.0, Some(&opacity));
        let (mut ours_total, mut exact_total, mut squared) = (0.0f64, 0.0f64, 0.0f64);
        let mut points = 0;
        for (face, a, at, normal) in [
            ("floor", 1, lo, Vec3::Y),
            ("ceiling", 1, hi, -Vec3::Y),
            ("x-", 0, lo, Vec3::X),
            ("x+", 0, hi, -Vec3::X),
            ("z-", 2, lo, Vec3::Z),
            ("z+", 2, hi, -Vec3::Z),
        ] {
            let (mut rows, mut ours_face, mut exact_face) = (String::new(), 0.0f64, 0.0f64);
            for j in 0..4 {
                for i in 0..4 {
                    let t = |k: usize| lo + (hi - lo) * (k as f32 + 0.5) / 4.0;
                    let x = point(a, at, t(i), t(j)) + normal * 0.001;
                    let (o, e) =
                        (gather(&volumes, Some(&cube), &volume, &s, 1.0, x, normal).x, exact(x, normal));
                    ours_face += o as f64;
                    exact_face += e as f64;
                    squared += ((o - e) as f64).powi(2);
                    points += 1;
                    rows += &if e > 1e-4 { format!(" {:.2}", o / e) } else { "    -".into() };
                }
                rows += " |";
            }
            ours_total += ours_face;
            exact_total += exact_face;
            let ratio =
                if exact_face > 0.0 { format!("{:.3}", ours_face / exact_face) } else { "  -  ".into() };
            println!("{name:8} -> {face:8} face {ratio} |{rows}");
        }
        let mean = exact_total / points as f64;
        println!(
            "{name:8}: total {:.3}, rel. RMSE {:.3}\n",
            ours_total / exact_total,
            (squared / points as f64).sqrt() / mean
        );
    }
}
