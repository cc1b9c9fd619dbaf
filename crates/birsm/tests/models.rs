//! Model files (glTF 2.0, OBJ): the committed test models of tests/data (written by
//! tools/testdata/make_models.py) load and render with their transforms, textures, cut-outs,
//! cameras and lights where they belong; crafted bad files give errors, never panics.

mod common;

use birsm::scene::model::{self, ModelLimits};
use birsm::{RenderSettings, Scene, Technique};
use glam::Vec3;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn load(name: &str) -> Scene {
    Scene::load(data(name).to_str().unwrap()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn settings(technique: Technique) -> RenderSettings {
    RenderSettings { technique, ..RenderSettings::default() }
}

/// The G-buffer albedo at the pixel where world point `p` lands.
fn albedo_at(frame: &birsm::Offscreen, albedo: &birsm::HdrImage, p: Vec3) -> [f32; 4] {
    let (w, h) = frame.renderer.size();
    let px = frame.scene.camera.project(p, w, h, &frame.scene.bounds()).expect("in front of the camera");
    albedo.get(px.x as u32, px.y as u32)
}

/// Red, green, blue or white, from a linear albedo.
fn colour_name(a: [f32; 4]) -> &'static str {
    let [r, g, b, _] = a;
    let max = r.max(g).max(b);
    if max < 0.2 {
        "dark"
    } else if r.min(g).min(b) > 0.6 * max {
        "white"
    } else if r == max && g < 0.2 * r && b < 0.2 * r {
        "red"
    } else if g == max && r < 0.2 * g && b < 0.2 * g {
        "green"
    } else if b == max && r < 0.2 * b && g < 0.2 * b {
        "blue"
    } else {
        "mixed"
    }
}

#[test]
fn a_textured_gltf_quad_shows_its_quadrants_where_they_belong_and_the_rsm_flux_carries_them() {
    let gpu = common::gpu();
    let scene = load("textured-quad.gltf");
    assert_eq!(scene.textures.len(), 1);
    assert!(matches!(scene.lights[0], birsm::Light::Directional(_)), "the file's sun is used");
    assert!((scene.camera.position - Vec3::new(0.0, 0.0, 3.0)).length() < 1e-5, "the file's camera is used");
    assert_eq!((scene.film.width, scene.film.height), (540, 540), "the camera's aspect ratio sets the film");
    let frame = common::render(&gpu, scene, settings(Technique::Direct), (96, 96));
    let albedo = frame.read_albedo().unwrap();
    // glTF UV (0, 0) is the image's top-left: red top-left, green top-right, blue bottom-left.
    for (p, want) in [
        (Vec3::new(-0.5, 0.5, 0.0), "red"),
        (Vec3::new(0.5, 0.5, 0.0), "green"),
        (Vec3::new(-0.5, -0.5, 0.0), "blue"),
        (Vec3::new(0.5, -0.5, 0.0), "white"),
    ] {
        let a = albedo_at(&frame, &albedo, p);
        assert_eq!(colour_name(a), want, "at {p}: {a:?}");
        // Texel 1.0 × factor 0.9 (sRGB 255 decodes to 1).
        assert!((a[0].max(a[1]).max(a[2]) - 0.9).abs() < 0.02, "{a:?}");
    }
    // The RSM sees the same texture: its flux has red, green and blue texels.
    let frame = common::render(&gpu, load("textured-quad.gltf"), settings(Technique::Rsm), (32, 32));
    let flux = frame.read_rsm_flux().unwrap();
    let lit: Vec<_> = flux.pixels.iter().filter(|p| p[0] + p[1] + p[2] > 0.0).collect();
    assert!(lit.len() > 1000, "{} lit texels", lit.len());
    for c in 0..3 {
        let pure = lit.iter().filter(|p| (0..3).all(|o| o == c || p[o] < 0.05 * p[c])).count();
        assert!(pure as f64 > 0.15 * lit.len() as f64, "channel {c}: {pure} of {} texels", lit.len());
    }
}

#[test]
fn an_obj_with_a_map_kd_texture_flips_v_like_the_format_says() {
    let gpu = common::gpu();
    let scene = load("box.obj");
    let frame = common::render(&gpu, scene, settings(Technique::Direct), (96, 96));
    let albedo = frame.read_albedo().unwrap();
    for (p, want) in [
        (Vec3::new(-0.5, 0.5, 0.0), "red"),
        (Vec3::new(0.5, 0.5, 0.0), "green"),
        (Vec3::new(-0.5, -0.5, 0.0), "blue"),
        (Vec3::new(0.5, -0.5, 0.0), "white"),
    ] {
        let a = albedo_at(&frame, &albedo, p);
        assert_eq!(colour_name(a), want, "at {p}: {a:?}");
    }
}

#[test]
fn alpha_masked_texels_are_cut_out_of_the_gbuffer_and_the_rsm() {
    let gpu = common::gpu();
    let frame = common::render(&gpu, load("cutout.gltf"), settings(Technique::Rsm), (96, 96));
    let positions = frame.read_positions().unwrap();
    let (w, h) = frame.renderer.size();
    let at = |p: Vec3| {
        let px = frame.scene.camera.project(p, w, h, &frame.scene.bounds()).unwrap();
        positions.get(px.x as u32, px.y as u32)[3]
    };
    assert_eq!(at(Vec3::new(-0.5, 0.3, 0.0)), 0.0, "the transparent left half is not surface");
    assert_eq!(at(Vec3::new(0.5, 0.3, 0.0)), 1.0, "the opaque right half is");
    // The RSM (which is also the shadow map) has no texel on the left half.
    let vpls = frame.read_rsm_vpls().unwrap();
    let lit: Vec<_> = vpls.iter().filter(|v| v.flux.max_element() > 0.0).collect();
    assert!(!lit.is_empty());
    assert!(lit.iter().all(|v| v.position.x > -0.02), "a cut-out texel reached the RSM");
}

#[test]
fn node_transforms_compose_and_a_mirrored_node_keeps_its_faces_outward() {
    let scene = load("hierarchy.glb");
    let bounds = |name: &str| {
        let m = scene.meshes.iter().find(|m| m.name.starts_with(name)).unwrap_or_else(|| panic!("no {name}"));
        let (lo, hi) =
            m.positions.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        (m, lo, hi)
    };
    let s = 2.0 * std::f32::consts::FRAC_1_SQRT_2;
    let (_, lo, hi) = bounds("red cube");
    assert!(
        (lo - Vec3::new(2.0 - s, 0.0, -s)).length() < 1e-4
            && (hi - Vec3::new(2.0 + s, 2.0, s)).length() < 1e-4,
        "{lo} {hi}"
    );
    let (blue, lo, hi) = bounds("blue cube");
    assert!(
        (lo - Vec3::new(-3.0, 0.0, -1.0)).length() < 1e-4 && (hi - Vec3::new(-1.0, 2.0, 1.0)).length() < 1e-4,
        "{lo} {hi}"
    );
    let centre = Vec3::new(-2.0, 1.0, 0.0);
    for t in blue.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| blue.positions[t[k] as usize]);
        let face = (b - a).cross(c - a);
        assert!(face.dot((a + b + c) / 3.0 - centre) > 0.0, "a mirrored triangle faces inward");
        assert!(face.normalize().dot(blue.normals[t[0] as usize]) > 0.99, "normals follow the winding");
    }
    assert_eq!(scene.materials.iter().filter(|m| m.name == "red").count(), 1);
    // Each instance is a closed surface for BIRSM's opacity (docs/birsm.md "A closed surface
    // blocks once"): the cube's faces have vertices of their own (split normals), welded by
    // their transformed positions (bit-equal also through the 45° rotation and the mirror).
    let cubes = scene.meshes.iter().filter(|m| m.name.contains("cube"));
    let triangles: Vec<[Vec3; 3]> = cubes
        .flat_map(|m| m.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|k| m.positions[t[k] as usize])))
        .collect();
    assert_eq!(triangles.len(), 24, "two cubes");
    let closed = birsm::scene::closed_triangles(&triangles);
    assert!(closed.iter().all(|c| *c), "{closed:?}");
    // No camera or light in the file: the defaults frame the scene and light it from above.
    let gpu = common::gpu();
    let frame = common::render(&gpu, scene, settings(Technique::Birsm), (64, 36));
    let img = frame.read_display().unwrap();
    assert!(img.bytes.chunks(4).filter(|p| p[0] > 40).count() > 100, "the render is not black");
}

/// Every punctual light of a file is used, point lights too (their `range` ignored): the
/// floor under the lamp gets I/d² from it plus the spot's light far off its cone (none).
#[test]
fn every_khr_light_is_used_and_a_point_light_lights_like_one() {
    let gpu = common::gpu();
    let scene = load("lamps.gltf");
    assert_eq!(scene.lights.len(), 2, "{:?}", scene.lights);
    let birsm::Light::Point(lamp) = scene.lights[0] else { panic!("the first light is the point lamp") };
    assert!((lamp.position - Vec3::new(-1.0, 2.0, 0.0)).length() < 1e-5);
    assert!((lamp.intensity - Vec3::new(8.0, 6.4, 4.8)).length() < 1e-4);
    assert!(matches!(scene.lights[1], birsm::Light::Spot(_)));
    let frame = common::render(&gpu, scene, settings(Technique::Direct), (64, 64));
    let (direct, positions) = (frame.read_direct().unwrap(), frame.read_positions().unwrap());
    let mut checked = 0;
    for (i, p) in direct.pixels.iter().enumerate() {
        let q = positions.pixels[i];
        let x = Vec3::new(q[0], q[1], q[2]);
        // Outside the spot's cone (radius ~1.1 m around (1, 0, 0)): the lamp's light alone.
        if q[3] > 0.0 && Vec3::new(q[0] - 1.0, 0.0, q[2]).length() > 1.5 {
            let expected = 0.6 / std::f32::consts::PI * lamp.irradiance_at(x, Vec3::Y).x;
            assert!((p[0] - expected).abs() <= 0.01 * expected, "at {x}: {} vs {expected}", p[0]);
            checked += 1;
        }
    }
    assert!(checked > 500, "{checked} pixels checked");
}

#[test]
fn a_khr_spot_light_lights_the_floor_under_itself() {
    let gpu = common::gpu();
    let scene = load("spot.gltf");
    let birsm::Light::Spot(spot) = scene.lights[0] else { panic!("the file's spot light is used") };
    assert!((spot.position - Vec3::new(1.0, 3.0, 0.0)).length() < 1e-5 && spot.direction.y < -0.999);
    assert!(
        (spot.cutoff_deg - 0.35f32.to_degrees()).abs() < 1e-3
            && (spot.beam_width_deg - 0.2f32.to_degrees()).abs() < 1e-3
    );
    let frame = common::render(&gpu, scene, settings(Technique::Direct), (64, 64));
    let direct = frame.read_direct().unwrap();
    let positions = frame.read_positions().unwrap();
    let (mut best, mut at) = (0.0, Vec3::ZERO);
    for (i, p) in direct.pixels.iter().enumerate() {
        if p[0] > best {
            best = p[0];
            let q = positions.pixels[i];
            at = Vec3::new(q[0], q[1], q[2]);
        }
    }
    assert!(best > 0.0 && (at - Vec3::new(1.0, 0.0, 0.0)).length() < 0.3, "brightest at {at}");
    // Outside the 20° cone (radius 3·tan 20° ≈ 1.1 m around (1, 0, 0)) the floor is dark.
    for (i, p) in direct.pixels.iter().enumerate() {
        let q = positions.pixels[i];
        if q[3] > 0.0 && Vec3::new(q[0] - 1.0, 0.0, q[2]).length() > 1.3 {
            assert_eq!(p[0], 0.0, "lit outside the cone at {q:?}");
        }
    }
}

#[test]
fn a_scene_file_places_a_model_and_keeps_its_own_camera_and_light() {
    let dir = std::env::temp_dir().join(format!("birsm-models-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["textured-quad.gltf", "textured-quad.bin", "quadrants.png"] {
        std::fs::copy(data(f), dir.join(f)).unwrap();
    }
    let file = dir.join("scene.toml");
    std::fs::write(
        &file,
        "name = \"placed\"\n[camera]\nposition = [0, 0, 10]\ntarget = [0, 0, 0]\nfov = 40\n\
         [light]\ntype = \"directional\"\ndirection = [0, 0, -1]\nirradiance = 2\n\
         [[shapes]]\ntype = \"model\"\npath = \"textured-quad.gltf\"\nscale = 2\nrotation = [0, 90, 0]\ntranslate = [5, 0, 0]\n",
    )
    .unwrap();
    let scene = Scene::load(dir.to_str().unwrap()).expect("a folder with scene.toml loads");
    let b = scene.bounds();
    // The 2 m quad, scaled ×2 and turned to face +x, at x = 5.
    assert!(
        (b.min - Vec3::new(5.0, -2.0, -2.0)).length() < 1e-4
            && (b.max - Vec3::new(5.0, 2.0, 2.0)).length() < 1e-4,
        "{b:?}"
    );
    assert_eq!(scene.camera.position, Vec3::new(0.0, 0.0, 10.0), "the scene file's camera wins");
    let normal = scene.meshes[0].normals[0];
    assert!((normal - Vec3::X).length() < 1e-5, "{normal}");
}

/// Writes `files` into a fresh folder and loads `main` from it.
fn load_crafted(
    test: &str,
    files: &[(&str, &[u8])],
    main: &str,
) -> Result<birsm::scene::model::Model, String> {
    let dir = std::env::temp_dir().join(format!("birsm-bad-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    model::load(&dir.join(main), &ModelLimits::default()).map_err(|e| e.to_string())
}

/// A one-triangle glTF whose buffer is `buffer_uri` and whose JSON is edited by `edit`.
fn triangle_gltf(
    buffer_uri: Option<&str>,
    positions: [[f32; 3]; 3],
    indices: [u32; 3],
    edit: impl Fn(&mut serde_json::Value),
) -> Vec<u8> {
    use base64::Engine;
    let mut bin = Vec::new();
    for p in positions {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in indices {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let uri = buffer_uri.map(str::to_string).unwrap_or_else(|| {
        format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        )
    });
    let mut doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"uri": uri, "byteLength": 48}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"}
        ]
    });
    edit(&mut doc);
    serde_json::to_vec(&doc).unwrap()
}

const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// A unit quad in the z = 0 plane as one primitive of `mode` (4 strip, 5 fan, 4 list): its
/// vertices `corners` in buffer order, and `indices` (none: the vertices in order) of
/// `index_type` (5121 u8, 5123 u16, 5125 u32).
fn quad_gltf(mode: u32, corners: &[u32], indices: Option<(&[u32], u32)>) -> Vec<u8> {
    use base64::Engine;
    // The Khronos glTF-Asset-Generator's Mesh_PrimitiveMode vertex layout: its index lists
    // ([0, 3, 1, 2] strip, [0, 3, 2, 1] fan, [1, 0, 3, 1, 3, 2] list) are all counter-clockwise.
    const V: [[f32; 3]; 4] = [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
    let mut bin: Vec<u8> =
        corners.iter().flat_map(|&c| V[c as usize].iter().flat_map(|x| x.to_le_bytes())).collect();
    let positions_len = bin.len();
    let mut primitive = serde_json::json!({"attributes": {"POSITION": 0}, "mode": mode});
    let mut views = vec![serde_json::json!({"buffer": 0, "byteOffset": 0, "byteLength": positions_len})];
    let mut accessors = vec![serde_json::json!({
        "bufferView": 0, "componentType": 5126, "count": corners.len(), "type": "VEC3",
        "min": [0, 0, 0], "max": [1, 1, 0]
    })];
    if let Some((list, ty)) = indices {
        for &i in list {
            match ty {
                5121 => bin.push(i as u8),
                5123 => bin.extend_from_slice(&(i as u16).to_le_bytes()),
                _ => bin.extend_from_slice(&i.to_le_bytes()),
            }
        }
        views.push(serde_json::json!({"buffer": 0, "byteOffset": positions_len, "byteLength": bin.len() - positions_len}));
        accessors.push(
            serde_json::json!({"bufferView": 1, "componentType": ty, "count": list.len(), "type": "SCALAR"}),
        );
        primitive["indices"] = 1.into();
    }
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    serde_json::to_vec(&serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [primitive]}],
        "buffers": [{"uri": uri, "byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors
    }))
    .unwrap()
}

/// The triangle cases of the glTF-Asset-Generator's Mesh_PrimitiveMode set (04, 05, 06, 11–15),
/// rebuilt with its vertex layout and index lists: each is the same quad, facing +z.
#[test]
fn triangle_strips_and_fans_load_as_the_same_quad_as_lists() {
    let (strip, fan, list): ([u32; 4], [u32; 4], [u32; 6]) = ([0, 3, 1, 2], [0, 3, 2, 1], [1, 0, 3, 1, 3, 2]);
    let cases: [(&str, Vec<u8>); 8] = [
        ("04 strip", quad_gltf(5, &strip, None)),
        ("05 fan", quad_gltf(6, &fan, None)),
        ("06 list", quad_gltf(4, &list, None)),
        ("11 strip, u32 indices", quad_gltf(5, &[0, 1, 2, 3], Some((&strip, 5125)))),
        ("12 fan, u32 indices", quad_gltf(6, &[0, 1, 2, 3], Some((&fan, 5125)))),
        ("13 list, u32 indices", quad_gltf(4, &[0, 1, 2, 3], Some((&list, 5125)))),
        ("14 list, u8 indices", quad_gltf(4, &[0, 1, 2, 3], Some((&list, 5121)))),
        ("15 list, u16 indices", quad_gltf(4, &[0, 1, 2, 3], Some((&list, 5123)))),
    ];
    for (name, bytes) in cases {
        let model = load_crafted(&name.replace([' ', ','], "-"), &[("m.gltf", &bytes)], "m.gltf")
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let mesh = &model.meshes[0];
        assert_eq!(mesh.indices.len(), 6, "{name}: two triangles");
        let mut area = 0.0;
        for t in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            let n = (b - a).cross(c - a);
            assert!(n.z > 0.0, "{name}: triangle {t:?} faces away from +z (winding)");
            area += 0.5 * n.length();
        }
        assert!((area - 1.0).abs() < 1e-5, "{name}: the triangles cover {area}, not the unit quad");
        assert!(mesh.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-5), "{name}: flat normals +z");
    }
    // Points and lines are not surface: skipped with a warning, so a file of only those has no
    // triangles.
    let lines = quad_gltf(1, &[0, 3, 3, 2, 2, 1, 1, 0], None);
    let e = load_crafted("lines", &[("m.gltf", &lines)], "m.gltf").unwrap_err();
    assert!(e.contains("no triangles"), "{e}");
}

#[test]
fn crafted_bad_models_give_clear_errors() {
    let ok = triangle_gltf(None, TRI, [0, 1, 2], |_| {});
    assert!(load_crafted("ok", &[("m.gltf", &ok)], "m.gltf").is_ok(), "the baseline loads");

    type Case<'a> = (&'a str, Vec<(&'a str, Vec<u8>)>, &'a str);
    let cases: Vec<Case> = vec![
        (
            "draco",
            vec![(
                "m.gltf",
                triangle_gltf(None, TRI, [0, 1, 2], |d| {
                    d["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
                    d["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
                }),
            )],
            "requires the glTF extension KHR_draco_mesh_compression",
        ),
        // Component types the gltf reader has no arm for (it panicked with "entered unreachable
        // code"; found by tests/fuzz.rs).
        (
            "float-indices",
            vec![(
                "m.gltf",
                triangle_gltf(None, TRI, [0, 1, 2], |d| d["accessors"][1]["componentType"] = 5126.into()),
            )],
            "indices: accessor of Scalar F32, where glTF allows Scalar of [U8, U16, U32]",
        ),
        (
            "byte-positions",
            vec![(
                "m.gltf",
                triangle_gltf(None, TRI, [0, 1, 2], |d| d["accessors"][0]["componentType"] = 5121.into()),
            )],
            "positions: accessor of Vec3 U8, where glTF allows Vec3 of [F32]",
        ),
        (
            "escape",
            vec![("m.gltf", triangle_gltf(Some("../outside.bin"), TRI, [0, 1, 2], |_| {}))],
            "leaves the model's folder",
        ),
        (
            "absolute",
            vec![("m.gltf", triangle_gltf(Some("/etc/hostname"), TRI, [0, 1, 2], |_| {}))],
            "leaves the model's folder",
        ),
        (
            "scheme",
            vec![("m.gltf", triangle_gltf(Some("http://example.com/a.bin"), TRI, [0, 1, 2], |_| {}))],
            "leaves the model's folder",
        ),
        (
            "encoded-escape",
            vec![("m.gltf", triangle_gltf(Some("%2E%2E/outside.bin"), TRI, [0, 1, 2], |_| {}))],
            "leaves the model's folder",
        ),
        (
            "missing-buffer",
            vec![("m.gltf", triangle_gltf(Some("nothere.bin"), TRI, [0, 1, 2], |_| {}))],
            "missing",
        ),
        (
            "short-buffer",
            vec![
                ("m.gltf", triangle_gltf(Some("short.bin"), TRI, [0, 1, 2], |_| {})),
                ("short.bin", vec![0; 20]),
            ],
            "fewer than its declared",
        ),
        ("index", vec![("m.gltf", triangle_gltf(None, TRI, [0, 1, 7], |_| {}))], "out of range"),
        (
            "nan",
            vec![(
                "m.gltf",
                triangle_gltf(
                    None,
                    [[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                    [0, 1, 2],
                    |_| {},
                ),
            )],
            "NaN",
        ),
        (
            "zero-area",
            vec![(
                "m.gltf",
                triangle_gltf(None, [[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], [0, 1, 2], |_| {}),
            )],
            "no triangles",
        ),
        (
            "overrun",
            vec![(
                "m.gltf",
                triangle_gltf(None, TRI, [0, 1, 2], |d| d["accessors"][0]["count"] = 1_000_000_000.into()),
            )],
            "overruns",
        ),
        (
            "view-outside",
            vec![(
                "m.gltf",
                triangle_gltf(None, TRI, [0, 1, 2], |d| d["bufferViews"][0]["byteOffset"] = 40.into()),
            )],
            "outside its buffer",
        ),
        (
            "cycle",
            vec![(
                "m.gltf",
                triangle_gltf(None, TRI, [0, 1, 2], |d| d["nodes"][0]["children"] = serde_json::json!([0])),
            )],
            "",
        ),
        (
            "missing-image",
            vec![(
                "m.gltf",
                triangle_gltf(None, TRI, [0, 1, 2], |d| {
                    d["images"] = serde_json::json!([{"uri": "nothere.png"}]);
                }),
            )],
            "missing",
        ),
        ("not-json", vec![("m.gltf", b"{ this is not json".to_vec())], "not valid glTF"),
        ("garbage-glb", vec![("m.glb", b"glTF\x02\0\0\0\xff\xff\xff\x7fgarbage".to_vec())], "not valid glTF"),
        (
            "obj-escape",
            vec![("m.obj", b"mtllib ../secret.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec())],
            "leaves the model's folder",
        ),
        ("obj-index", vec![("m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n".to_vec())], ""),
        ("obj-nan", vec![("m.obj", b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec())], ""),
        ("unknown-type", vec![("m.fbx", b"Kaydara FBX Binary".to_vec())], "unknown model type"),
    ];
    for (name, files, needle) in cases {
        let main = files[0].0;
        let files: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (*n, b.as_slice())).collect();
        let e = load_crafted(name, &files, main).err().unwrap_or_else(|| panic!("{name}: loaded"));
        assert!(e.contains(needle), "{name}: {e}");
        assert!(e.starts_with("cannot load model") && !e.contains('\n'), "{name}: one line: {e}");
    }
}

#[test]
fn a_huge_image_header_is_refused_before_decoding() {
    // A valid PNG signature and IHDR claiming 100000 × 100000 pixels (40 GB decoded).
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let ihdr = [&100_000u32.to_be_bytes()[..], &100_000u32.to_be_bytes(), &[8, 6, 0, 0, 0]].concat();
    png.extend_from_slice(&13u32.to_be_bytes());
    let crc_input = [b"IHDR".as_slice(), &ihdr].concat();
    png.extend_from_slice(&crc_input);
    png.extend_from_slice(&crc32(&crc_input).to_be_bytes());
    let gltf =
        triangle_gltf(None, TRI, [0, 1, 2], |d| d["images"] = serde_json::json!([{"uri": "huge.png"}]));
    let e = load_crafted("huge", &[("m.gltf", &gltf), ("huge.png", &png)], "m.gltf").unwrap_err();
    assert!(e.contains("image 'image #0' is too large") && e.contains("8192"), "{e}");
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

#[test]
fn limits_bound_what_a_file_may_ask_for_and_repairs_are_reported() {
    let strict = ModelLimits { max_vertices: 2, ..ModelLimits::default() };
    let e = model::load(&data("hierarchy.glb"), &strict).unwrap_err().to_string();
    assert!(e.contains("vertices"), "{e}");
    let small_total = ModelLimits { max_total_bytes: 2500, ..ModelLimits::default() };
    let e = model::load(&data("textured-quad.gltf"), &small_total).unwrap_err().to_string();
    assert!(e.contains("too large") && e.contains("total bytes"), "{e}");
    let tiny = ModelLimits { max_file_bytes: 100, ..ModelLimits::default() };
    let e = model::load(&data("hierarchy.glb"), &tiny).unwrap_err().to_string();
    assert!(e.contains("limit"), "{e}");
    // One good and one zero-area triangle: the bad one is dropped; a white factor is clamped.
    let two = triangle_gltf(None, TRI, [0, 1, 2], |d| {
        d["materials"] = serde_json::json!([{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1]}}]);
        d["meshes"][0]["primitives"][0]["material"] = 0.into();
    });
    let m = load_crafted("repair", &[("m.gltf", &two)], "m.gltf").unwrap();
    assert_eq!(m.meshes[0].indices.len(), 3);
    assert!(m.materials[0].albedo.max_element() < 1.0);
    assert!(m.repairs.iter().any(|r| r.contains("clamped")), "{:?}", m.repairs);
    assert!(
        m.meshes[0].normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6),
        "flat normals were generated"
    );
}
