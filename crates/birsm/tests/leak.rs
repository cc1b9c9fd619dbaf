//! A frame gives back what it takes: hundreds of frames with a moving light, and a hundred
//! switches of technique, preset, slices, RSM resolution and frame size, leave the device's live
//! wgpu objects ([`LiveObjects`]) where they were after warm-up and resident memory flat.
//!
//! One test function, so that nothing else runs in this process while resident memory is
//! measured (cargo runs test binaries one after another). The bound on memory growth is 8 MB
//! over 200 frames (40 kB a frame): before the fix, lavapipe's per-bind shader compiles grew
//! resident memory by about 1 MB a frame (`passes::params_entry` says why) : this test
//! then failed at its first technique (`direct`: +233 MB over 200 frames).

mod common;

use birsm::memory::{resident_bytes, LiveObjects};
use birsm::scene::Light;
use birsm::techniques::birsm::{BirsmSettings, Preset};
use birsm::techniques::lpv::LpvSettings;
use birsm::techniques::rsm::RsmSettings;
use birsm::{GpuContext, Offscreen, RenderSettings, Scene, Technique};

const FRAMES: u32 = 200;
const WARM_UP: u32 = 20;
const MAX_GROWTH_BYTES: u64 = 8 << 20;

fn turn(light: &mut Light, i: u32) {
    let degrees = if (i / 10) % 2 == 0 { 0.5 } else { -0.5 };
    let q = glam::Quat::from_rotation_y(f32::to_radians(degrees));
    match light {
        Light::Directional(d) => d.direction = q * d.direction,
        Light::Spot(s) => s.direction = q * s.direction,
        Light::Point(p) => p.position = q * p.position,
    }
}

/// Small settings of `technique` (cheap on lavapipe, every stage still runs).
fn small(technique: Technique) -> RenderSettings {
    RenderSettings {
        technique,
        rsm: RsmSettings { resolution: 64, samples: 16, ..Default::default() },
        birsm: BirsmSettings { slices: 16, transfers: 8, slice_resolution: 32, ..Default::default() },
        lpv: LpvSettings { resolution: 16, iterations: 4, ..Default::default() },
        ..Default::default()
    }
}

fn frames_give_back_what_they_take(gpu: &GpuContext) {
    for technique in [Technique::Direct, Technique::Rsm, Technique::Birsm, Technique::Lpv] {
        let scene = Scene::builtin("cornell").unwrap();
        let mut frame = Offscreen::new(gpu, scene, small(technique), (64, 48)).unwrap();
        let (mut objects, mut resident) = (None, None);
        for i in 0..WARM_UP + FRAMES {
            if i == WARM_UP {
                objects = Some(LiveObjects::of(&gpu.device));
                resident = resident_bytes();
            }
            turn(&mut frame.scene.lights[0], i);
            frame.render().unwrap();
        }
        let (before, after) = (objects.unwrap(), LiveObjects::of(&gpu.device));
        assert!(before.counted(), "wgpu's counters feature is off");
        assert_eq!(before, after, "{technique}: live objects changed: {}", before.differences(&after));
        if let (Some(a), Some(b)) = (resident, resident_bytes()) {
            assert!(
                b <= a + MAX_GROWTH_BYTES,
                "{technique}: resident memory grew {:.1} MB over {FRAMES} frames",
                (b as f64 - a as f64) / 1e6
            );
        }
    }
}

/// One round of switches a user makes in the viewer, each followed by a frame where it is cheap.
fn switch_round(frame: &mut Offscreen, round: u32) {
    let sizes = [(64, 48), (80, 60)];
    let steps = [
        small(Technique::Birsm),
        small(Technique::Rsm),
        small(Technique::Lpv),
        small(Technique::Direct),
        RenderSettings {
            birsm: BirsmSettings { slices: 8, transfers: 8, ..small(Technique::Birsm).birsm },
            ..small(Technique::Birsm)
        },
        RenderSettings {
            rsm: RsmSettings { resolution: 128, ..small(Technique::Birsm).rsm },
            ..small(Technique::Birsm)
        },
        RenderSettings {
            lpv: LpvSettings { occlusion: true, ..small(Technique::Lpv).lpv },
            ..small(Technique::Lpv)
        },
    ];
    for s in steps {
        frame.renderer.set_settings(s).unwrap();
        turn(&mut frame.scene.lights[0], round);
        frame.render().unwrap();
    }
    // The thesis preset allocates its 256² slices; switching to it and away must free them.
    frame.renderer.set_settings(small(Technique::Birsm).with_preset(Preset::Thesis)).unwrap();
    frame.resize(sizes[(round % 2) as usize]).unwrap();
    frame.renderer.set_settings(small(Technique::Birsm)).unwrap();
    frame.resize(sizes[0]).unwrap();
    frame.render().unwrap();
}

fn switching_settings_gives_back_what_it_takes(gpu: &GpuContext) {
    let scene = Scene::builtin("cornell").unwrap();
    let mut frame = Offscreen::new(gpu, scene, small(Technique::Birsm), (64, 48)).unwrap();
    switch_round(&mut frame, 0);
    let before = LiveObjects::of(&gpu.device);
    for round in 1..=100 {
        switch_round(&mut frame, round);
    }
    let after = LiveObjects::of(&gpu.device);
    // Only the counts: resident memory after freeing the thesis preset's 130 MB of slices a
    // hundred times depends on when the allocator returns pages (seen: 0 to 34 MB above).
    assert_eq!(before, after, "after 100 rounds of switches: {}", before.differences(&after));
}

fn switching_scenes_gives_back_what_it_takes(gpu: &GpuContext) {
    let open = |name: &str| {
        let mut f =
            Offscreen::new(gpu, Scene::builtin(name).unwrap(), small(Technique::Birsm), (64, 48)).unwrap();
        f.render().unwrap();
        f
    };
    drop(open("room"));
    let before = LiveObjects::of(&gpu.device);
    for i in 0..10 {
        drop(open(if i % 2 == 0 { "cornell" } else { "room" }));
    }
    gpu.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let after = LiveObjects::of(&gpu.device);
    assert_eq!(before, after, "after 10 scene switches: {}", before.differences(&after));
}

#[test]
fn frames_and_switches_give_back_what_they_take() {
    let gpu = common::gpu();
    frames_give_back_what_they_take(&gpu);
    switching_settings_gives_back_what_it_takes(&gpu);
    switching_scenes_gives_back_what_it_takes(&gpu);
}
