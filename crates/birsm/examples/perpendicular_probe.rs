//! Where the light of a lit floor goes on a wall standing on it (docs/birsm.md "Near the
//! sources"): the CPU golden model (`techniques/birsm/reference.rs`) fed a uniformly lit floor
//! in the closed room [0.05, 0.95]³ of `probes`, against the exact irradiance — no RSM, no
//! rasterizer, no Monte Carlo noise.
//!
//! `cargo run --release --example perpendicular_probe [interior]` prints, for receivers on the
//! wall z = 0.05 facing +z (with `interior`: the floor only beyond z = 0.5 and the receivers at
//! z = 0.5, away from the box's side) at heights h above the floor:
//! - ours / exact at the wall;
//! - the floor's light where the gather reads it (the ambient cube one cell in front of the
//!   wall) as a downward-facing receiver there takes it, ours / exact;
//! - the wall's weight of that light, ours (the two gathers' ratio) and exact (the two exact
//!   irradiances' ratio);
//! - the +y family's mean source, its offset from the read point (x, y, z) ours and exact (the
//!   sources weighted by what the downward receiver gets of each), and the in-plane variance σ²;
//! - the weights `directional_weight` and `near_source_weight` give with our statistics and
//!   with the exact ones.
//!
//! `cargo run --release --example perpendicular_probe kernel` prints the transfer kernel
//! instead: a single floor source's light read by a receiver facing it at heights d and
//! offsets ρ = t·d, over the exact d²/(π(d² + ρ²)²), averaged over 16 source positions.

use birsm::techniques::birsm::opacity::Opacity;
use birsm::techniques::birsm::reference::{ambient_cube, build_mips, gather, inject, propagate, Vpl};
use birsm::techniques::birsm::{
    directional_weight, moment_position, near_source_weight, plane_axes, BirsmSettings, SceneVolume,
};
use glam::Vec3;
use probe_room::{HI, LO};
use std::f32::consts::PI;

mod probe_room;

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_default();
    let volume = SceneVolume { min: Vec3::ZERO, size: Vec3::ONE };
    let s = BirsmSettings::default();
    let (lo, hi) = (LO, HI);
    let cell = 1.0 / s.slices as f32;
    let floor = lo + 0.005;
    if mode == "kernel" {
        return kernel(&volume, &s, floor);
    }
    let walls = probe_room::walls();
    let opacity = Opacity::build(&walls, &volume, &s);
    let z_wall = if mode == "interior" { 0.5 } else { lo };
    let n = 96;
    let vpls: Vec<Vpl> = (0..n * n)
        .map(|i| {
            let x = lo + (hi - lo) * ((i % n) as f32 + 0.5) / n as f32;
            let z = z_wall + (hi - z_wall) * ((i / n) as f32 + 0.5) / n as f32;
            let area = (hi - lo) * (hi - z_wall) / (n * n) as f32;
            Vpl { position: Vec3::new(x, floor, z), normal: Vec3::Y, flux: Vec3::splat(area) }
        })
        .collect();
    // The exact irradiance at x (normal `normal`), and the sources' weighted moments there
    // (each weighted by what a receiver facing down gets of it).
    let exact = |x: Vec3, normal: Vec3| probe_room::exact(&vpls, x, normal);
    let exact_moments = |p: Vec3| {
        let (mut wsum, mut m1, mut m2) = (0.0f64, Vec3::ZERO, 0.0f64);
        for e in &vpls {
            let d = p - e.position;
            let r2 = d.length_squared();
            let w = (e.flux.x * (d.y / r2.sqrt()).max(0.0).powi(2) / (PI * r2)) as f64;
            let q = moment_position(&volume, e.position);
            wsum += w;
            m1 += q * w as f32;
            m2 += w * (q.x * q.x + q.z * q.z) as f64;
        }
        let mean = m1 / wsum as f32;
        (mean, (m2 / wsum) as f32 - (mean.x * mean.x + mean.z * mean.z))
    };
    let mut slices = inject(&vpls, &volume, &s, 128);
    build_mips(&mut slices);
    let volumes = propagate(&slices, Some(&opacity), &volume, &s);
    let cube = ambient_cube(&volumes, &volume, &s, 1.0, Some(&opacity));
    println!("h (slices)  wall ours/exact  floor light ours/exact  weight ours exact | mean source offset ours; exact | σ² ours exact | directional_weight ours exact | near_source_weight ours exact");
    for k in 0..18 {
        let h = 0.01 + 0.05 * k as f32;
        let x = Vec3::new(0.5, floor + h, z_wall + 0.001);
        let wall = Vec3::Z;
        let ours_wall = gather(&volumes, Some(&cube), &volume, &s, 1.0, x, wall).x;
        let exact_wall = exact(x, wall);
        // The read point, and a downward receiver reading the cube there.
        let p = x + wall * cell * s.lookup_offset;
        let down = p + Vec3::Y * cell * s.lookup_offset;
        let ours_down = gather(&volumes, Some(&cube), &volume, &s, 1.0, down, -Vec3::Y).x;
        let exact_down = exact(p, -Vec3::Y);
        let (u, v) = plane_axes(1);
        let l = volumes[2].trilinear(p[u], p[v], p[1]);
        let m = volumes[2].moments_trilinear(p[u], p[v], p[1]);
        let lum = l[0] + l[1] + l[2];
        let (mean, spread) = (Vec3::new(m[0], m[1], m[2]) / m[3], l[3] / lum);
        let (exact_mean, exact_spread) = exact_moments(p);
        let q = moment_position(&volume, p);
        let (to, exact_to) = (q - mean, q - exact_mean);
        let weight = |to: Vec3, spread: f32| directional_weight(wall, Vec3::Y, to, spread, 0.5, cell);
        println!(
            "{:5.1}  {:.3}  {:.3}  {:.3} {:.3} | {:.3},{:.3},{:.3}; {:.3},{:.3},{:.3} | {:.4} {:.4} | {:.3} {:.3} | {:.3} {:.3}",
            h / cell,
            ours_wall / exact_wall,
            ours_down / exact_down,
            ours_wall / ours_down,
            exact_wall / exact_down,
            to.x,
            to.y,
            to.z,
            exact_to.x,
            exact_to.y,
            exact_to.z,
            spread,
            exact_spread,
            weight(to, spread),
            weight(exact_to, exact_spread),
            near_source_weight(wall, Vec3::Y, to, spread),
            near_source_weight(wall, Vec3::Y, exact_to, exact_spread),
        );
    }
}

/// The transfer kernel's response, averaged over 16 source positions (`kernel` mode).
fn kernel(volume: &SceneVolume, s: &BirsmSettings, floor: f32) {
    let cell = 1.0 / s.slices as f32;
    let ds = [0.15f32, 0.3];
    let ts = [0.0f32, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0];
    let mut ours = vec![0.0f32; ds.len() * ts.len()];
    let mut exact = ours.clone();
    for j in 0..16 {
        let off = j as f32 / 16.0 * 0.125;
        let src = Vec3::new(0.4 + 0.37 * off, floor, 0.05 + off);
        let one = [Vpl { position: src, normal: Vec3::Y, flux: Vec3::ONE }];
        let mut slices = inject(&one, volume, s, 128);
        build_mips(&mut slices);
        let volumes = propagate(&slices, None, volume, s);
        let cube = ambient_cube(&volumes, volume, s, 1.0, None);
        for (a, d) in ds.iter().enumerate() {
            for (b, t) in ts.iter().enumerate() {
                let x = src + Vec3::new(0.0, *d, t * d) + Vec3::Y * cell * s.lookup_offset;
                ours[a * ts.len() + b] += gather(&volumes, Some(&cube), volume, s, 1.0, x, -Vec3::Y).x;
                let r2 = d * d * (1.0 + t * t);
                exact[a * ts.len() + b] += d * d / (PI * r2 * r2);
            }
        }
    }
    for (a, d) in ds.iter().enumerate() {
        let row: Vec<String> = ts
            .iter()
            .enumerate()
            .map(|(b, t)| format!("{t}: {:.3}", ours[a * ts.len() + b] / exact[a * ts.len() + b]))
            .collect();
        println!("d = {d} ({:.1} slices): {}", d / cell, row.join("  "));
    }
}
