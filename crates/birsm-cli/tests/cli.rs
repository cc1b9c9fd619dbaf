//! The `birsm` binary as a user runs it: outputs on success; on bad input, one line on stderr
//! naming the problem, a non-zero exit, and never a panic.

use std::path::PathBuf;
use std::process::{Command, Output};

fn birsm(args: &[&str]) -> Output {
    let runtime = std::env::temp_dir().join("birsm-test-xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    Command::new(env!("CARGO_BIN_EXE_birsm"))
        .args(args)
        .env("XDG_RUNTIME_DIR", &runtime)
        .output()
        .expect("run birsm")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("birsm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Asserts a failed run with exactly one stderr line that contains every needle.
fn assert_one_line_error(out: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "exit 0 for an error; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    let lines: Vec<_> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "'{}' does not mention '{n}'", lines[0]);
    }
}

#[test]
fn render_writes_png_and_exr() {
    let (png, exr) = (scratch("out.png"), scratch("out.exr"));
    let out =
        birsm(&["render", "--width", "96", "-o", png.to_str().unwrap(), "--exr", exr.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("wrote") && stdout.contains("cornell") && stdout.contains(" s "), "{stdout}");
    let img = image::open(&png).unwrap().to_rgba8();
    // Only the width was given: the height follows the scene's square film.
    assert_eq!(img.dimensions(), (96, 96));
    assert!(img.pixels().any(|p| p[0] > 100), "the PNG is black");
    let hdr = birsm::HdrImage::read_exr(&exr).unwrap();
    assert_eq!((hdr.width, hdr.height), (96, 96));
}

#[test]
fn render_from_a_scene_file_with_options() {
    let png = scratch("room.png");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../birsm/scenes/room.toml");
    let out = birsm(&[
        "render",
        "--scene",
        scene,
        "--height",
        "60",
        "--exposure",
        "-1",
        "--tonemap",
        "aces",
        "--ambient",
        "0.1,0.1,0.2",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(image::open(&png).unwrap().to_rgba8().dimensions(), (80, 60));
}

#[test]
fn scenes_and_info() {
    let out = birsm(&["scenes"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && stdout.contains("cornell") && stdout.contains("room"), "{stdout}");
    let out = birsm(&["info"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for field in ["adapter:", "backend:", "driver:", "max_texture_dimension_2d"] {
        assert!(stdout.contains(field), "{stdout}");
    }
}

#[test]
fn bad_input_gives_one_line_errors() {
    let out = birsm(&["render", "--scene", "nosuch"]);
    assert_one_line_error(&out, &["unknown scene 'nosuch'", "cornell"]);

    let out = birsm(&["render", "--scene", "/no/such/scene.toml"]);
    assert_one_line_error(&out, &["cannot read scene file", "/no/such/scene.toml"]);

    let bad = scratch("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[camera\nposition = 1\n").unwrap();
    let out = birsm(&["render", "--scene", bad.to_str().unwrap()]);
    assert_one_line_error(&out, &["malformed scene file", "line"]);

    for w in ["0", "100000", "-5", "wide"] {
        let out = birsm(&["render", "--width", w]);
        assert_one_line_error(&out, &["--width", w]);
        assert_eq!(out.status.code(), Some(2));
    }

    let out = birsm(&["render", "--technique", "raytracing"]);
    assert_one_line_error(&out, &["unknown technique 'raytracing'", "direct"]);

    let out = birsm(&["render", "--shadow-resolution", "10"]);
    assert_one_line_error(&out, &["shadow resolution 10"]);

    let out = birsm(&["render", "--ambient", "1,2"]);
    assert_one_line_error(&out, &["--ambient"]);

    let out = birsm(&["render", "-o", "/no/such/dir/out.png"]);
    assert_one_line_error(&out, &["/no/such/dir/out.png"]);
}

#[test]
fn rsm_technique_and_its_options() {
    let png = scratch("rsm.png");
    let out = birsm(&[
        "render",
        "--technique",
        "rsm",
        "--width",
        "48",
        "--rsm-samples",
        "64",
        "--rsm-radius",
        "0.8",
        "--rsm-resolution",
        "128",
        "--rsm-interpolate",
        "4",
        "--indirect-on",
        "shadowed",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("rsm"));
    let out = birsm(&["render", "--technique", "rsm", "--rsm-brute-force", "--width", "16"]);
    assert_one_line_error(&out, &["brute-force", "128"]);
    // `cornell-lamp`'s seven light views (a spot, a point light's six faces) of 128² are more
    // texels a pixel than a shader's loops may run (gi.rs `MAX_LOOP_ITERATIONS`); 64² are not.
    let lamp =
        ["render", "--scene", "cornell-lamp", "--technique", "rsm", "--rsm-brute-force", "--width", "16"];
    let out = birsm(&[&lamp[..], &["--rsm-resolution", "128"]].concat());
    assert_one_line_error(&out, &["114688 RSM texels", "7 light views", "65535"]);
    let out = birsm(&[&lamp[..], &["--rsm-resolution", "64", "-o", png.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = birsm(&["render", "--indirect-on", "sometimes"]);
    assert_one_line_error(&out, &["--indirect-on", "sometimes"]);
}

#[test]
fn export_mitsuba_writes_xml_and_meshes() {
    let dir = scratch("mitsuba-room");
    let out = birsm(&["export-mitsuba", "--scene", "room", "--width", "80", "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let xml = std::fs::read_to_string(dir.join("scene.xml")).unwrap();
    assert!(xml.contains(r#"<emitter type="directional">"#) && xml.contains(r#"value="60""#));
    assert_eq!(std::fs::read_dir(dir.join("meshes")).unwrap().count(), 11);
    let out = birsm(&["export-mitsuba", "--scene", "nosuch", "-o", dir.to_str().unwrap()]);
    assert_one_line_error(&out, &["unknown scene 'nosuch'"]);
}

#[test]
fn birsm_is_the_default_and_takes_its_options() {
    let png = scratch("birsm.png");
    let out = birsm(&[
        "render",
        "--width",
        "40",
        "-o",
        png.to_str().unwrap(),
        "--debug",
        "indirect",
        "--debug",
        "slices",
        "--debug",
        "volume",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("birsm,"), "{stdout}");
    for suffix in ["indirect", "slices", "volume"] {
        let path = png.with_file_name(format!("birsm-{suffix}.png"));
        let img = image::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8();
        assert!(img.pixels().any(|p| p[0] > 0 || p[1] > 0), "{suffix} debug image is black");
    }
    let out = birsm(&[
        "render",
        "--width",
        "32",
        "--preset",
        "thesis",
        "--slices",
        "16",
        "--transfers",
        "4",
        "--slice-res",
        "64",
        "--injection",
        "weighted",
        "--receiver",
        "hemisphere",
        "--birsm-filter",
        "cubic",
        "--birsm-directional",
        "on",
        "--birsm-occlusion",
        "off",
        "--birsm-rsm-block",
        "1",
        "--rsm-res",
        "128",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // Fewer slices than the default transfers: the transfers follow.
    let out = birsm(&["render", "--width", "32", "--slices", "8", "-o", png.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for (args, needle) in [
        (vec!["--slices", "200"], "slices 200"),
        (vec!["--slices", "16", "--transfers", "17"], "transfers 17"),
        (vec!["--slice-res", "100"], "slice resolution 100"),
        (vec!["--slices", "128", "--slice-res", "512"], "max_storage_buffer_binding_size"),
        (vec!["--preset", "fancy"], "unknown preset 'fancy'"),
        (vec!["--receiver", "sideways"], "--receiver"),
        (vec!["--birsm-filter", "lanczos"], "unknown volume filter 'lanczos'"),
        (vec!["--birsm-occlusion", "maybe"], "'maybe' is neither on nor off"),
        (vec!["--birsm-rsm-block", "3"], "RSM block 3 is not a power of two in 1..=4"),
        (vec!["--technique", "lpv", "--lpv-filter", "box"], "unknown volume filter 'box'"),
    ] {
        let mut all = vec!["render", "--width", "16"];
        all.extend(args);
        assert_one_line_error(&birsm(&all), &[needle]);
    }
    let out = birsm(&[
        "render",
        "--technique",
        "rsm",
        "--debug",
        "volume",
        "--width",
        "16",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_one_line_error(&out, &["the volume view needs the birsm technique"]);
}

#[test]
fn compare_prints_json_for_every_technique() {
    let reference = concat!(env!("CARGO_MANIFEST_DIR"), "/../../references/cornell");
    for technique in ["direct", "rsm", "birsm"] {
        let out = birsm(&[
            "compare",
            "--technique",
            technique,
            "--reference",
            reference,
            "--supersample",
            "1",
            "--rsm-samples",
            "64",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        assert_eq!(json["technique"], technique);
        assert_eq!(json["width"], 256);
        for field in [
            "direct_rel_rmse",
            "indirect_rel_rmse",
            "indirect_rel_rmse_shadowed",
            "final_rel_rmse",
            "final_flip",
        ] {
            let v = json["figures"][field].as_f64().unwrap_or_else(|| panic!("{field} missing"));
            assert!(v.is_finite() && v >= 0.0, "{field} = {v}");
        }
        assert!(json["figures"]["reference_noise"]["indirect"].as_f64().unwrap() > 0.0);
    }
    let out = birsm(&["compare", "--reference", "/no/such/reference"]);
    assert_one_line_error(&out, &["reference", "/no/such/reference"]);
}

#[test]
fn bench_quick_writes_json_csv_and_png() {
    let (json, csv, png) = (scratch("bench.json"), scratch("bench.csv"), scratch("bench.png"));
    let out = birsm(&[
        "bench",
        "--quick",
        "--width",
        "64",
        "--height",
        "48",
        "--frames",
        "1",
        "--json",
        json.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    for key in ["name", "backend", "driver"] {
        assert!(v["adapter"][key].is_string(), "adapter.{key}");
    }
    assert_eq!(v["width"], 64);
    let rows = v["rows"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r["name"].as_str().unwrap()).collect();
    for name in ["direct", "rsm", "birsm", "birsm-static", "birsm-8", "birsm-thesis"] {
        assert!(names.contains(&name), "row {name} missing: {names:?}");
    }
    for r in rows {
        for key in ["median_ms", "p95_ms", "fps", "ratio_vs_rsm"] {
            assert!(r[key].as_f64().is_some_and(|x| x.is_finite() && x > 0.0), "{key} of {}", r["name"]);
        }
        assert!(r["passes_ms"]["gbuffer"].as_f64().is_some(), "no per-pass times in {}", r["name"]);
        // GI ms: the technique's own passes, none of those every frame has (median of the
        // per-frame sums; one frame here, so their sum).
        let own: f64 = r["passes_ms"]
            .as_object()
            .unwrap()
            .iter()
            .filter(|(p, _)| !["shadow", "rsm", "gbuffer", "lighting", "composite"].contains(&p.as_str()))
            .map(|(_, t)| t.as_f64().unwrap())
            .sum();
        let gi = r["gi_ms"].as_f64().unwrap();
        assert!((gi - own).abs() <= 1e-6 * own.max(1.0), "gi_ms {gi} against {own} in {}", r["name"]);
        assert_eq!(gi == 0.0, r["name"] == "direct", "gi_ms {gi} of {}", r["name"]);
        assert!(gi.is_sign_positive(), "gi_ms {gi} of {}", r["name"]);
    }
    let static_row = rows.iter().find(|r| r["name"] == "birsm-static").unwrap();
    assert!(static_row["passes_ms"].get("propagate").is_none(), "the static row propagated");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("name,technique,") && text.lines().count() == rows.len() + 1);
    assert!(text.lines().next().unwrap().contains(",ratio_vs_rsm,gi_ms,"), "csv header");
    assert!(image::open(&png).unwrap().width() > 100);
    let out = birsm(&["bench", "--sweep", "sideways"]);
    assert_one_line_error(&out, &["--sweep"]);
}

#[test]
fn a_view_file_sets_scene_settings_camera_and_light_and_flags_override_it() {
    let png = |n: &str| scratch(n).to_str().unwrap().to_string();
    let pixels = |p: &str| image::open(p).unwrap().to_rgba8().into_raw();
    let render = |args: &[&str]| {
        let out = birsm(args);
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    };
    // Settings only: the same image as the same flags.
    let view = scratch("view-settings.toml");
    std::fs::write(&view, "scene = \"room\"\n[settings]\ntechnique = \"direct\"\nexposure = 1.0\n").unwrap();
    render(&["render", "--settings", view.to_str().unwrap(), "--width", "64", "-o", &png("v1.png")]);
    render(&[
        "render",
        "--scene",
        "room",
        "--technique",
        "direct",
        "--exposure",
        "1",
        "--width",
        "64",
        "-o",
        &png("f1.png"),
    ]);
    assert_eq!(pixels(&png("v1.png")), pixels(&png("f1.png")));
    // A flag overrides the file.
    render(&[
        "render",
        "--settings",
        view.to_str().unwrap(),
        "--exposure",
        "0",
        "--width",
        "64",
        "-o",
        &png("v2.png"),
    ]);
    render(&["render", "--scene", "room", "--technique", "direct", "--width", "64", "-o", &png("f2.png")]);
    assert_eq!(pixels(&png("v2.png")), pixels(&png("f2.png")));
    // A camera and a light replace the scene's.
    let moved = scratch("view-moved.toml");
    std::fs::write(
        &moved,
        "[settings]\ntechnique = \"direct\"\n[camera]\nposition = [278, 273, -600]\ntarget = [278, 273, 0]\nfov = 50\n\
         [light]\ntype = \"spot\"\nposition = [450, 548, 280]\ndirection = [0, -1, 0]\nintensity = 4e5\ncutoff = 60\n",
    )
    .unwrap();
    render(&["render", "--settings", moved.to_str().unwrap(), "--width", "64", "-o", &png("v3.png")]);
    render(&["render", "--technique", "direct", "--width", "64", "-o", &png("f3.png")]);
    assert_ne!(pixels(&png("v3.png")), pixels(&png("f3.png")));

    let bad = scratch("view-bad.toml");
    std::fs::write(&bad, "[settings]\ntechnique = \"direct\"\n[settings.birsm]\nslicez = 3\n").unwrap();
    let out = birsm(&["render", "--settings", bad.to_str().unwrap()]);
    assert_one_line_error(&out, &["--settings", "slicez", "line 4"]);
    let out = birsm(&["render", "--settings", "/no/such/view.toml"]);
    assert_one_line_error(&out, &["/no/such/view.toml"]);
}

#[test]
fn model_files_render_and_bad_ones_fail_on_one_line() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../birsm/tests/data");
    let png = scratch("model.png");
    let out = birsm(&[
        "render",
        "--scene",
        &format!("{data}/textured-quad.gltf"),
        "--width",
        "48",
        "-o",
        png.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("2 triangles loaded"), "{stdout}");
    assert_eq!(image::open(&png).unwrap().to_rgba8().dimensions(), (48, 48), "the file camera's aspect (1)");

    let bad = scratch("escape.gltf");
    std::fs::write(
        &bad,
        r#"{"asset":{"version":"2.0"},"buffers":[{"uri":"../../etc/passwd","byteLength":4}],"scenes":[{"nodes":[]}]}"#,
    )
    .unwrap();
    let out = birsm(&["render", "--scene", bad.to_str().unwrap()]);
    assert_one_line_error(&out, &["cannot load model", "leaves the model's folder"]);
    assert_eq!(out.status.code(), Some(1));
    let out = birsm(&[
        "export-mitsuba",
        "--scene",
        &format!("{data}/textured-quad.gltf"),
        "-o",
        scratch("mts").to_str().unwrap(),
    ]);
    assert_one_line_error(&out, &["textured", "Mitsuba"]);
}

#[test]
fn lpv_renders_with_its_flags_and_debug_view() {
    let png = scratch("lpv.png");
    let out = birsm(&[
        "render",
        "--technique",
        "lpv",
        "--lpv-resolution",
        "16",
        "--lpv-iterations",
        "4",
        "--lpv-occlusion",
        "--width",
        "64",
        "--debug",
        "lpv",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let grids = image::open(png.with_file_name("lpv-lpv.png")).unwrap().to_rgba8();
    assert_eq!(grids.dimensions(), (48, 16), "three 16 × 16 panels");
    assert!(grids.pixels().any(|p| p[0] > 50), "the grid image is not black");
    let out = birsm(&[
        "render",
        "--technique",
        "birsm",
        "--debug",
        "lpv",
        "-o",
        scratch("x.png").to_str().unwrap(),
    ]);
    assert_one_line_error(&out, &["the lpv view needs the lpv technique"]);
    let out = birsm(&["render", "--technique", "lpv", "--lpv-resolution", "500"]);
    assert_one_line_error(&out, &["LPV resolution 500"]);
}

#[test]
fn soak_reports_memory_and_live_objects_and_refuses_bad_input() {
    let out = birsm(&[
        "soak",
        "--frames",
        "40",
        "--technique",
        "direct",
        "--width",
        "32",
        "--height",
        "24",
        "--every",
        "100",
        "--max-growth",
        "50",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("soak: direct on cornell (32×24)"), "{stdout}");
    assert!(
        stdout.contains("resident")
            && stdout.contains("buffers")
            && stdout.contains("live objects unchanged"),
        "{stdout}"
    );
    for (args, needle) in [
        (vec!["--minutes", "0"], "--minutes must be in (0, 1440]"),
        (vec!["--every", "0"], "--every must be a positive number"),
        (vec!["--turn", "400"], "--turn must be in [-90, 90]"),
        (vec!["--technique", "pathtracer"], "unknown technique 'pathtracer'"),
        (vec!["--scene", "nosuch"], "unknown scene 'nosuch'"),
    ] {
        let mut all = vec!["soak", "--frames", "2"];
        all.extend(args);
        assert_one_line_error(&birsm(&all), &[needle]);
    }
}
