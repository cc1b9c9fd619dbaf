//! Light control: the sun follows a time of day (the thesis' day-night cycle), a spot light is
//! placed and aimed with sliders, a point light placed. All keep the scene light's strength and
//! colour, scaled. A scene with several lights has one control each; the panel edits one.

use birsm::scene::{DirectionalLight, PointLight, SpotLight};
use birsm::Light;
use glam::Vec3;

/// Degrees of azimuth the sun travels per hour.
const DEGREES_PER_HOUR: f32 = 15.0;
/// Below this elevation (degrees) the sun fades out; at 0 it has set.
const DUSK_DEG: f32 = 3.0;

/// The sun: its direction follows `time_h`. At 12:00 it stands where the scene put it; the
/// elevation follows `noon_elevation · sin(π (t − 6) / 12)` (sunrise 6:00, sunset 18:00) and the
/// azimuth turns 15° an hour.
#[derive(Debug, Clone, PartialEq)]
pub struct Sun {
    /// Time of day in hours, 0..24. Default 12.
    pub time_h: f32,
    /// Advance the time by itself.
    pub animate: bool,
    /// Hours per second while animating. Default 1.
    pub hours_per_second: f32,
    /// Elevation at noon, degrees (default: the scene's sun).
    pub noon_elevation_deg: f32,
    /// Azimuth at noon, degrees about +Y from +X (default: the scene's sun).
    pub noon_azimuth_deg: f32,
    /// Irradiance scale against the scene's, default 1.
    pub strength: f32,
    /// Colour, max channel 1 (default: the scene's).
    pub colour: [f32; 3],
    base: f32,
}

/// A spot light placed by position, aim angles and cone.
#[derive(Debug, Clone, PartialEq)]
pub struct Spot {
    /// Position, scene units.
    pub position: Vec3,
    /// Aim: degrees about +Y from +X.
    pub azimuth_deg: f32,
    /// Aim: degrees above the horizontal (−90 = straight down).
    pub elevation_deg: f32,
    /// Cone half-angle, degrees, (0, 85].
    pub cutoff_deg: f32,
    /// Fully lit half-angle as a fraction of the cutoff (default: the scene's).
    pub beam_fraction: f32,
    /// Intensity scale against the scene's, default 1.
    pub strength: f32,
    /// Colour, max channel 1.
    pub colour: [f32; 3],
    base: f32,
}

/// A point light placed by position.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Position, scene units.
    pub position: Vec3,
    /// Intensity scale against the scene's, default 1.
    pub strength: f32,
    /// Colour, max channel 1.
    pub colour: [f32; 3],
    base: f32,
}

/// One light the viewer renders with.
#[derive(Debug, Clone, PartialEq)]
pub enum LightControl {
    /// A directional light.
    Sun(Sun),
    /// A spot light.
    Spot(Spot),
    /// A point light.
    Point(Point),
}

/// Every light of the scene, and the one the panel and the script's light commands edit.
#[derive(Debug, Clone, PartialEq)]
pub struct Lights {
    /// One control per light, in the scene's order.
    pub controls: Vec<LightControl>,
    /// Index of the edited light.
    pub selected: usize,
}

impl Lights {
    /// Controls that start at `lights`, the first selected.
    pub fn new(lights: &[Light]) -> Self {
        Self { controls: lights.iter().map(LightControl::new).collect(), selected: 0 }
    }

    /// The edited light.
    pub fn selected_mut(&mut self) -> &mut LightControl {
        &mut self.controls[self.selected]
    }

    /// Advances animated suns by `dt` seconds.
    pub fn update(&mut self, dt: f32) {
        self.controls.iter_mut().for_each(|c| c.update(dt));
    }

    /// The lights to render with.
    pub fn lights(&self) -> Vec<Light> {
        self.controls.iter().map(LightControl::light).collect()
    }
}

fn split(c: Vec3) -> (f32, [f32; 3]) {
    let m = c.max_element();
    if m > 0.0 {
        (m, (c / m).to_array())
    } else {
        (0.0, [1.0; 3])
    }
}

fn angles(d: Vec3) -> (f32, f32) {
    let d = d.normalize_or(Vec3::NEG_Y);
    (d.z.atan2(d.x).to_degrees(), d.y.clamp(-1.0, 1.0).asin().to_degrees())
}

fn direction(azimuth_deg: f32, elevation_deg: f32) -> Vec3 {
    let (sa, ca) = azimuth_deg.to_radians().sin_cos();
    let (se, ce) = elevation_deg.to_radians().sin_cos();
    Vec3::new(ce * ca, se, ce * sa)
}

impl Sun {
    /// Elevation (degrees) and azimuth of the sun at the current time.
    pub fn angles(&self) -> (f32, f32) {
        let day = std::f32::consts::PI * (self.time_h - 6.0) / 12.0;
        (self.noon_elevation_deg * day.sin(), self.noon_azimuth_deg + (self.time_h - 12.0) * DEGREES_PER_HOUR)
    }
}

impl LightControl {
    /// Controls that start at `light`.
    pub fn new(light: &Light) -> Self {
        match light {
            Light::Directional(d) => {
                let (base, colour) = split(d.irradiance);
                let (azimuth, elevation) = angles(-d.direction);
                LightControl::Sun(Sun {
                    time_h: 12.0,
                    animate: false,
                    hours_per_second: 1.0,
                    noon_elevation_deg: elevation,
                    noon_azimuth_deg: azimuth,
                    strength: 1.0,
                    colour,
                    base,
                })
            }
            Light::Spot(s) => {
                let (base, colour) = split(s.intensity);
                let (azimuth, elevation) = angles(s.direction);
                LightControl::Spot(Spot {
                    position: s.position,
                    azimuth_deg: azimuth,
                    elevation_deg: elevation,
                    cutoff_deg: s.cutoff_deg,
                    beam_fraction: (s.beam_width_deg / s.cutoff_deg).clamp(0.01, 1.0),
                    strength: 1.0,
                    colour,
                    base,
                })
            }
            Light::Point(p) => {
                let (base, colour) = split(p.intensity);
                LightControl::Point(Point { position: p.position, strength: 1.0, colour, base })
            }
        }
    }

    /// What kind of light it is, for the panel.
    pub fn kind(&self) -> &'static str {
        match self {
            LightControl::Sun(_) => "sun",
            LightControl::Spot(_) => "spot",
            LightControl::Point(_) => "point",
        }
    }

    /// Advances an animated sun by `dt` seconds.
    pub fn update(&mut self, dt: f32) {
        if let LightControl::Sun(sun) = self {
            if sun.animate {
                sun.time_h = (sun.time_h + dt * sun.hours_per_second).rem_euclid(24.0);
            }
        }
    }

    /// The light to render with.
    pub fn light(&self) -> Light {
        match self {
            LightControl::Sun(s) => {
                let (elevation, azimuth) = s.angles();
                // After sunset the sun stays just above the horizon with no strength, so the
                // light's projection stays well defined.
                let fade = (elevation / DUSK_DEG).clamp(0.0, 1.0);
                let to_sun = direction(azimuth, elevation.max(0.5));
                Light::Directional(DirectionalLight {
                    direction: -to_sun,
                    irradiance: Vec3::from(s.colour) * s.base * s.strength * fade,
                })
            }
            LightControl::Spot(s) => Light::Spot(SpotLight {
                position: s.position,
                direction: direction(s.azimuth_deg, s.elevation_deg),
                intensity: Vec3::from(s.colour) * s.base * s.strength,
                cutoff_deg: s.cutoff_deg,
                beam_width_deg: s.cutoff_deg * s.beam_fraction,
            }),
            LightControl::Point(p) => Light::Point(PointLight {
                position: p.position,
                intensity: Vec3::from(p.colour) * p.base * p.strength,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-4
    }

    #[test]
    fn noon_and_a_fresh_spot_reproduce_the_scene_light() {
        for name in ["room", "cornell"] {
            let scene = birsm::Scene::builtin(name).unwrap();
            let back = LightControl::new(&scene.lights[0]).light();
            match (back, scene.lights[0]) {
                (Light::Directional(a), Light::Directional(b)) => {
                    assert!(
                        close(a.direction, b.direction) && close(a.irradiance, b.irradiance),
                        "{a:?} {b:?}"
                    );
                }
                (Light::Spot(a), Light::Spot(b)) => {
                    assert!(close(a.direction, b.direction) && close(a.intensity, b.intensity));
                    assert!(close(a.position, b.position));
                    assert!(
                        (a.beam_width_deg - b.beam_width_deg).abs() < 1e-3 && a.cutoff_deg == b.cutoff_deg
                    );
                }
                (a, b) => panic!("{a:?} is not the kind of {b:?}"),
            }
        }
    }

    #[test]
    fn the_sun_rises_in_the_morning_sets_at_night_and_turns_15_degrees_an_hour() {
        let scene = birsm::Scene::builtin("room").unwrap();
        let LightControl::Sun(mut sun) = LightControl::new(&scene.lights[0]) else {
            panic!("room has a sun")
        };
        let (e12, a12) = sun.angles();
        sun.time_h = 9.0;
        let (e9, a9) = sun.angles();
        assert!(e9 > 0.0 && e9 < e12 && (a12 - a9 - 45.0).abs() < 1e-3);
        sun.time_h = 0.0;
        let night = LightControl::Sun(sun).light();
        let Light::Directional(d) = night else { unreachable!() };
        assert_eq!(d.irradiance, Vec3::ZERO);
        assert!(d.direction.y < 0.0, "still shining down, with no strength");
    }

    #[test]
    fn animation_wraps_around_midnight() {
        let scene = birsm::Scene::builtin("room").unwrap();
        let mut c = LightControl::new(&scene.lights[0]);
        if let LightControl::Sun(s) = &mut c {
            s.animate = true;
            s.hours_per_second = 2.0;
            s.time_h = 23.0;
        }
        c.update(1.5);
        let LightControl::Sun(s) = c else { unreachable!() };
        assert!((s.time_h - 2.0).abs() < 1e-4);
    }
}
