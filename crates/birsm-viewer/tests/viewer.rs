//! The viewer, driven by a script under Xvfb (a virtual X server) on whatever adapter wgpu finds:
//! it switches technique, moves the light, resizes the window and takes screenshots, and must
//! exit 0 without a wgpu validation error (which panics through wgpu's default handler).
//! `scripts/test.sh` installs `xvfb` when it is missing.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::Mutex;

/// `xvfb-run -a` picks a free display number by looking for lock files, which races when several
/// start at once: the tests take turns.
static XVFB: Mutex<()> = Mutex::new(());

/// Runs the viewer with `args` under `xvfb-run -a` on a 1600 × 1000 screen.
fn xvfb(args: &[&OsStr]) -> Output {
    let _turn = XVFB.lock().unwrap_or_else(|e| e.into_inner());
    let xvfb_run =
        ["/usr/bin/xvfb-run", "/usr/local/bin/xvfb-run"].into_iter().find(|p| Path::new(p).exists());
    let Some(xvfb_run) = xvfb_run else {
        panic!("xvfb-run not found: install the `xvfb` package (./scripts/test.sh does it for you)");
    };
    std::process::Command::new(xvfb_run)
        .args(["-a", "-s", "-screen 0 1600x1000x24", env!("CARGO_BIN_EXE_birsm-viewer")])
        .args(args)
        .env("RUST_LOG", "warn")
        .output()
        .expect("running xvfb-run")
}

fn load(path: &Path) -> image::RgbaImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8()
}

/// Mean of the RGB channels over columns `x0..x1`.
fn mean(img: &image::RgbaImage, x0: u32, x1: u32) -> f64 {
    let mut sum = 0.0;
    for y in 0..img.height() {
        for x in x0..x1 {
            let p = img.get_pixel(x, y);
            sum += (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0;
        }
    }
    sum / ((x1 - x0) * img.height()) as f64
}

fn run_script(dir: &Path, script: &str, args: &[&str]) -> (String, String) {
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let mut all: Vec<&OsStr> = ["--width", "960", "--height", "540", "--script"].map(OsStr::new).to_vec();
    all.push(script_path.as_os_str());
    all.extend(args.iter().map(OsStr::new));
    let out = xvfb(&all);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(out.status.success(), "viewer exited with {:?}\nstdout: {stdout}\nstderr: {stderr}", out.status);
    for bad in ["panicked", "Validation Error", "validation error", "ERROR"] {
        assert!(!stderr.contains(bad), "stderr has '{bad}':\n{stderr}");
    }
    (stdout, stderr)
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_scripted_session_switches_technique_moves_the_light_resizes_and_takes_screenshots() {
    let dir = scratch("viewer-session");
    let p = |n: &str| dir.join(n).display().to_string();
    // Cornell's red wall is at x = 552.8 (the left of the image); its spot hangs at x = 278.
    let script = format!(
        "frames 2\nscreenshot {a}\nset technique direct\nframes 1\nscreenshot {b}\n\
         spot-position 470 548 280\nframes 1\nscreenshot {c}\nresize 800 450\nframes 1\nscreenshot {d}\n\
         screenshot-window {w}\nsave-view {v}\nstats\nset technique lpv\nframes 1\nscreenshot {l}\n\
         set technique birsm\nframes 1\nscreenshot {g}\nset birsm.bounces 2\nframes 1\nscreenshot {f}\n\
         save-view {v2}\nquit\n",
        g = p("g-birsm.png"),
        f = p("f-bounces.png"),
        v2 = p("view-bounces.toml"),
        a = p("a-birsm.png"),
        b = p("b-direct.png"),
        c = p("c-direct-moved.png"),
        d = p("d-resized.png"),
        w = p("w-window.png"),
        v = p("view.toml"),
        l = p("e-lpv.png"),
    );
    let (stdout, _) = run_script(&dir, &script, &["--scene", "cornell"]);
    assert!(stdout.contains("stats: direct 470×450"), "{stdout}");

    let (a, b, c, d, w) = (
        load(&dir.join("a-birsm.png")),
        load(&dir.join("b-direct.png")),
        load(&dir.join("c-direct-moved.png")),
        load(&dir.join("d-resized.png")),
        load(&dir.join("w-window.png")),
    );
    // The view is the window minus the 330-pixel panel.
    assert_eq!(a.dimensions(), (630, 540));
    assert_eq!(d.dimensions(), (470, 450), "the resize reached the frame");
    assert_eq!(w.dimensions(), (800, 450), "the window capture has the window's size");
    let (ma, mb) = (mean(&a, 0, 630), mean(&b, 0, 630));
    assert!(mb > 10.0, "the direct frame is not black: mean {mb:.1}");
    assert!(ma > 1.3 * mb, "BIRSM's indirect light brightens the frame: {ma:.1} vs direct {mb:.1}");
    // Where direct light leaves pixels black, BIRSM lights most of them.
    let (mut dark, mut lit) = (0, 0);
    for (pa, pb) in a.pixels().zip(b.pixels()) {
        if pb[0].max(pb[1]).max(pb[2]) < 3 {
            dark += 1;
            lit += (pa[0].max(pa[1]).max(pa[2]) > 8) as u32;
        }
    }
    assert!(
        dark > 1000 && lit as f64 > 0.8 * dark as f64,
        "{lit} of {dark} shadowed pixels got indirect light"
    );
    // Moving the spot towards the red wall (image left) brightens the left half against the right.
    let ratio = |img: &image::RgbaImage| mean(img, 0, 315) / mean(img, 315, 630);
    assert!(
        ratio(&c) > 1.2 * ratio(&b),
        "left/right {:.2} after the move, {:.2} before",
        ratio(&c),
        ratio(&b)
    );
    // The window capture holds the panel (grey UI, not black) beside the view.
    assert!(mean(&w, 0, 330) > 10.0 && mean(&w, 330, 800) > 10.0);

    // LPV adds indirect light to the (moved, resized) direct frame.
    let e = load(&dir.join("e-lpv.png"));
    assert!(
        mean(&e, 0, 470) > 1.1 * mean(&d, 0, 470),
        "lpv {} vs direct {}",
        mean(&e, 0, 470),
        mean(&d, 0, 470)
    );

    // A second bounce (the panel's slider, here by script) adds light, and the view file keeps it.
    let (g, f) = (load(&dir.join("g-birsm.png")), load(&dir.join("f-bounces.png")));
    assert!(
        mean(&f, 0, 470) > 1.02 * mean(&g, 0, 470),
        "bounces 2 {} vs 1 {}",
        mean(&f, 0, 470),
        mean(&g, 0, 470)
    );
    let bounced = birsm::view::ViewFile::load(&dir.join("view-bounces.toml")).unwrap();
    assert_eq!(bounced.settings.birsm.bounces, 2);

    let view = birsm::view::ViewFile::load(&dir.join("view.toml")).unwrap();
    assert_eq!(view.settings.technique, birsm::Technique::Direct);
    assert_eq!(view.scene.as_deref(), Some("cornell"));
    assert_eq!(view.lights.len(), 1, "the view file holds every light");
    let light = view.lights[0].to_light().unwrap();
    let birsm::Light::Spot(spot) = light else { panic!("cornell's light is a spot light") };
    assert_eq!(spot.position, glam::Vec3::new(470.0, 548.0, 280.0));
}

#[test]
fn debug_views_show_and_a_bad_script_fails_with_its_line() {
    let dir = scratch("viewer-debug");
    let p = |n: &str| dir.join(n).display().to_string();
    let script = format!(
        "set birsm.transfers 8\nset birsm.slices 16\ndebug slices\nframes 1\nscreenshot {s}\ndebug volume\n\
         frames 1\nscreenshot {v}\nquit\n",
        s = p("slices.png"),
        v = p("volume.png"),
    );
    run_script(&dir, &script, &["--scene", "room"]);
    let (s, v) = (load(&dir.join("slices.png")), load(&dir.join("volume.png")));
    // One row per family, one tile per slice; six cross-sections side by side.
    assert_eq!(s.width() / (s.height() / 6), 16, "{:?}", s.dimensions());
    assert_eq!(v.width(), 6 * v.height());
    assert!(mean(&s, 0, s.width()) > 1.0 && mean(&v, 0, v.width()) > 1.0);

    std::fs::write(dir.join("bad.txt"), "frames 1\nset birsm.transfers 999\nquit\n").unwrap();
    let bad = dir.join("bad.txt");
    let out = xvfb(&[OsStr::new("--script"), bad.as_os_str()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("script line 2") && stderr.contains("transfers"), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
}

#[test]
fn frames_and_screenshot_flags_quit_and_save_the_last_frame() {
    let dir = scratch("viewer-flags");
    let shot = dir.join("last.png");
    let flags =
        ["--width", "640", "--height", "360", "--frames", "3", "--technique", "direct", "--screenshot"];
    let mut all: Vec<&OsStr> = flags.map(OsStr::new).to_vec();
    all.push(shot.as_os_str());
    let out = xvfb(&all);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = load(&shot);
    assert_eq!(img.dimensions(), (310, 360));
    assert!(mean(&img, 0, 310) > 5.0);
}

/// Resident memory (MB) and the live-object summary of each `memory` line of the viewer's stdout.
fn memory_readings(stdout: &str) -> Vec<(f64, String)> {
    stdout
        .lines()
        .filter_map(|l| l.strip_prefix("memory: "))
        .map(|l| {
            let (head, objects) = l.split_once("; ").expect("memory line has '; '");
            let mb = head.split("resident ").nth(1).and_then(|r| r.trim_end_matches(" MB").parse().ok());
            (mb.expect("resident MB in the memory line"), objects.to_string())
        })
        .collect()
}

#[test]
fn a_long_session_with_a_moving_sun_and_switches_gives_back_what_it_takes() {
    let dir = scratch("viewer-memory");
    // Cheap settings so that hundreds of frames stay quick on lavapipe; every stage still runs.
    // Two rounds of switches warm up (the allocator settles), four more are measured.
    let round = "set technique lpv\nframes 20\nset technique rsm\nframes 10\nresize 800 450\nframes 5\n\
                 resize 960 540\nset technique birsm\nframes 30\n";
    let mut script = String::from(
        "set rsm.resolution 128\nset rsm.samples 16\nset birsm.transfers 8\nset birsm.slices 16\n\
         set birsm.slice_resolution 32\nset lpv.resolution 16\nset lpv.iterations 4\nanimate on\n",
    );
    script += &format!("{round}{round}memory\n{round}{round}{round}{round}memory\nquit\n");
    let (stdout, _) = run_script(&dir, &script, &["--scene", "room"]);
    let readings = memory_readings(&stdout);
    assert_eq!(readings.len(), 2, "two memory readings expected:\n{stdout}");
    let ((before_mb, before), (after_mb, after)) = (&readings[0], &readings[1]);
    // Device memory apart: egui grows its vertex and index buffers to the largest panel drawn.
    let split = |s: &str| -> (String, f64) {
        let (objects, memory) = s.rsplit_once(", device memory ").expect("device memory in the line");
        (objects.to_string(), memory.trim_end_matches(" MB").parse().expect("device MB"))
    };
    let ((objects_before, device_before), (objects_after, device_after)) = (split(before), split(after));
    // Command encoders are transient (one a frame, and the timer's in flight): their count at the
    // moment of reading moved by one under load (a fresh clone's CI run beside a build: 7 → 8).
    let lasting =
        |s: &str| s.split(", ").filter(|o| !o.starts_with("command_encoders")).collect::<Vec<_>>().join(", ");
    let (objects_before, objects_after) = (lasting(&objects_before), lasting(&objects_after));
    assert_eq!(objects_before, objects_after, "live wgpu objects changed over 4 rounds of switches");
    assert!(device_after - device_before < 4.0, "device memory grew: {before} → {after}");
    // Seen: +7 MB over these 4 rounds (268 frames). Before the fix (uniform buffers, see
    // birsm's passes::params_entry) the viewer grew about 1 MB a frame.
    assert!(after_mb - before_mb < 24.0, "resident memory grew from {before_mb} to {after_mb} MB");
}

/// A scene with two lights: `light 2` picks the point lamp, `light-position` moves it (towards
/// the red wall, image left), and the view file keeps both lights.
#[test]
fn a_script_edits_the_second_light_of_a_two_light_scene() {
    let dir = scratch("viewer-lamps");
    let p = |n: &str| dir.join(n).display().to_string();
    let script = format!(
        "set technique direct\nframes 2\nscreenshot {a}\nlight 2\nlight-position 400 330 20\nframes 1\n\
         screenshot {b}\nsave-view {v}\nquit\n",
        a = p("a-lamp.png"),
        b = p("b-lamp-moved.png"),
        v = p("view.toml"),
    );
    run_script(&dir, &script, &["--scene", "cornell-lamp"]);
    let (a, b) = (load(&dir.join("a-lamp.png")), load(&dir.join("b-lamp-moved.png")));
    let ratio = |img: &image::RgbaImage| mean(img, 0, 315) / mean(img, 315, 630);
    assert!(
        ratio(&b) > 1.1 * ratio(&a),
        "left/right {:.2} after the move, {:.2} before",
        ratio(&b),
        ratio(&a)
    );
    let view = birsm::view::ViewFile::load(&dir.join("view.toml")).unwrap();
    assert_eq!(view.lights.len(), 2, "the view file holds both lights");
    let lights: Vec<_> = view.lights.iter().map(|l| l.to_light().unwrap()).collect();
    assert!(matches!(lights[0], birsm::Light::Spot(_)), "the spot is untouched");
    let birsm::Light::Point(lamp) = lights[1] else { panic!("the second light is the lamp") };
    assert_eq!(lamp.position, glam::Vec3::new(400.0, 330.0, 20.0));
}
