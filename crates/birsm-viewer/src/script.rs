//! `--script FILE`: a sequence of commands that drives the viewer without a person, one per
//! line (`#` starts a comment). Each command runs at the start of a frame; `frames N` lets N
//! frames pass. The commands (see docs/viewer.md):
//!
//! | command | effect |
//! |---|---|
//! | `set KEY VALUE` | a render setting by its settings-file path: `set technique rsm`, `set birsm.transfers 12` |
//! | `preset default\|thesis` | a BIRSM preset |
//! | `debug VIEW` | the view shown: final, indirect, direct, albedo, normals, rsm-flux, rsm-normals, slices, volume, lpv-grid |
//! | `time HOURS` / `animate on\|off` | the sun's time of day, its animation |
//! | `light N` | edit light N (1-based) of a scene with several; the light commands act on it |
//! | `light-strength S` | light strength relative to the scene's |
//! | `spot-position X Y Z` / `spot-aim AZIMUTH ELEVATION` | place and aim a spot light (degrees) |
//! | `light-position X Y Z` | place a spot or point light |
//! | `orbit DX DY` / `camera-reset` | turn the camera as by a drag of DX, DY pixels; back to the scene's |
//! | `resize W H` | resize the window (waits until the window has that size) |
//! | `frames N` | render N frames |
//! | `screenshot FILE` / `screenshot-window FILE` | save the view / the whole window with its panel |
//! | `save-view FILE` | write the view file (settings, camera, light) |
//! | `timing on\|off` | per-pass timing (on a CPU adapter it submits each pass alone) |
//! | `stats` | print the mean frame time and FPS since the last `stats` to stdout |
//! | `memory` | print resident memory and the device's live wgpu objects to stdout |
//! | `quit` | exit with status 0 |

use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// One scripted command.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Set a render setting by its dotted path to a TOML value.
    Set { key: String, value: String },
    /// Apply a BIRSM preset.
    Preset(birsm::techniques::birsm::Preset),
    /// Show a debug view.
    Debug(crate::panel::View),
    /// Set the sun's time of day.
    Time(f32),
    /// Switch the sun's animation.
    Animate(bool),
    /// Pick the light the light commands edit (0-based).
    SelectLight(usize),
    /// Scale the light.
    LightStrength(f32),
    /// Place a spot or point light.
    LightPosition([f32; 3]),
    /// Move the spot light.
    SpotPosition([f32; 3]),
    /// Aim the spot light.
    SpotAim { azimuth_deg: f32, elevation_deg: f32 },
    /// Turn the camera.
    Orbit { dx: f32, dy: f32 },
    /// Back to the scene camera.
    CameraReset,
    /// Resize the window's inner area.
    Resize { width: u32, height: u32 },
    /// Let frames pass.
    Frames(u32),
    /// Save the view.
    Screenshot(PathBuf),
    /// Save the window with its panel.
    ScreenshotWindow(PathBuf),
    /// Save the view file.
    SaveView(PathBuf),
    /// Switch per-pass timing.
    Timing(bool),
    /// Print frame statistics.
    Stats,
    /// Print resident memory and live GPU objects.
    Memory,
    /// Exit.
    Quit,
}

/// A parsed script and where it is.
#[derive(Debug)]
pub struct Script {
    commands: Vec<(usize, Command)>,
    next: usize,
    wait_frames: u32,
}

fn numbers<const N: usize>(args: &[&str]) -> Result<[f32; N]> {
    if args.len() != N {
        bail!("expected {N} numbers, got {}", args.len());
    }
    let mut out = [0.0; N];
    for (o, a) in out.iter_mut().zip(args) {
        *o = a
            .parse::<f32>()
            .ok()
            .filter(|v| v.is_finite())
            .with_context(|| format!("'{a}' is not a number"))?;
    }
    Ok(out)
}

fn path(args: &[&str]) -> Result<PathBuf> {
    match args {
        [p] => Ok(PathBuf::from(p)),
        _ => bail!("expected one file name"),
    }
}

fn on_off(name: &str, word: &str) -> Result<bool> {
    match word {
        "on" => Ok(true),
        "off" => Ok(false),
        other => bail!("`{name}` takes on or off, not '{other}'"),
    }
}

fn parse_line(line: &str) -> Result<Option<Command>> {
    let line = line.split('#').next().unwrap_or("").trim();
    let words: Vec<&str> = line.split_whitespace().collect();
    let Some((&name, args)) = words.split_first() else { return Ok(None) };
    let one = |what: &str| -> Result<&str> {
        match args {
            [a] => Ok(*a),
            _ => bail!("`{name}` takes one {what}"),
        }
    };
    Ok(Some(match name {
        "set" => match args {
            [key, rest @ ..] if !rest.is_empty() => {
                Command::Set { key: key.to_string(), value: rest.join(" ") }
            }
            _ => bail!("`set` takes a setting and a value, e.g. `set birsm.transfers 12`"),
        },
        "preset" => {
            Command::Preset(one("preset name")?.parse().map_err(|e: birsm::Error| anyhow::anyhow!("{e}"))?)
        }
        "debug" => Command::Debug(crate::panel::View::from_name(one("view name")?)?),
        "time" => Command::Time(numbers::<1>(args)?[0]),
        "animate" => Command::Animate(on_off(name, one("on|off")?)?),
        "timing" => Command::Timing(on_off(name, one("on|off")?)?),
        "stats" => Command::Stats,
        "memory" => Command::Memory,
        "light-strength" => Command::LightStrength(numbers::<1>(args)?[0]),
        "light-position" => Command::LightPosition(numbers::<3>(args)?),
        "light" => {
            let n = numbers::<1>(args)?[0];
            if !(n >= 1.0 && n.fract() == 0.0) {
                bail!("`light N` takes a light number 1, 2, …, not {n}");
            }
            Command::SelectLight(n as usize - 1)
        }
        "spot-position" => Command::SpotPosition(numbers::<3>(args)?),
        "spot-aim" => {
            let [azimuth_deg, elevation_deg] = numbers::<2>(args)?;
            Command::SpotAim { azimuth_deg, elevation_deg }
        }
        "orbit" => {
            let [dx, dy] = numbers::<2>(args)?;
            Command::Orbit { dx, dy }
        }
        "camera-reset" => Command::CameraReset,
        "resize" => {
            let [w, h] = numbers::<2>(args)?;
            if !(w >= 1.0 && h >= 1.0 && w <= 16384.0 && h <= 16384.0 && w.fract() == 0.0 && h.fract() == 0.0)
            {
                bail!("`resize` takes a width and height in 1..=16384 pixels");
            }
            Command::Resize { width: w as u32, height: h as u32 }
        }
        "frames" => Command::Frames(
            one("count")?
                .parse()
                .ok()
                .filter(|n| (1..=100_000).contains(n))
                .context("`frames` takes 1..=100000")?,
        ),
        "screenshot" => Command::Screenshot(path(args)?),
        "screenshot-window" => Command::ScreenshotWindow(path(args)?),
        "save-view" => Command::SaveView(path(args)?),
        "quit" => Command::Quit,
        other => bail!("unknown command '{other}'"),
    }))
}

impl Script {
    /// Parses script text; errors name the line.
    pub fn parse(text: &str) -> Result<Script> {
        let mut commands = Vec::new();
        for (i, line) in text.lines().enumerate() {
            if let Some(c) = parse_line(line).with_context(|| format!("script line {}", i + 1))? {
                commands.push((i + 1, c));
            }
        }
        Ok(Script { commands, next: 0, wait_frames: 0 })
    }

    /// Reads and parses a script file.
    pub fn load(path: &std::path::Path) -> Result<Script> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading script {}", path.display()))?;
        Script::parse(&text).with_context(|| format!("in {}", path.display()))
    }

    /// The commands to run at the start of this frame, with their line numbers. A frame's batch
    /// ends after `frames N` (which then holds the script for N frames), after a screenshot or
    /// `save-view` (taken at the end of the frame, so later commands wait for the next one), and
    /// after `quit`; a `resize` starts a batch of its own.
    pub fn this_frame(&mut self) -> Vec<(usize, Command)> {
        if self.wait_frames > 0 {
            self.wait_frames -= 1;
            return Vec::new();
        }
        let mut out = Vec::new();
        while let Some((line, c)) = self.commands.get(self.next).cloned() {
            if matches!(c, Command::Resize { .. }) && !out.is_empty() {
                break;
            }
            self.next += 1;
            if let Command::Frames(n) = c {
                self.wait_frames = n - 1;
                break;
            }
            let ends = matches!(
                c,
                Command::Resize { .. }
                    | Command::Quit
                    | Command::Screenshot(_)
                    | Command::ScreenshotWindow(_)
                    | Command::SaveView(_)
            );
            out.push((line, c));
            if ends {
                break;
            }
        }
        out
    }

    /// Whether every command has run.
    pub fn finished(&self) -> bool {
        self.next >= self.commands.len() && self.wait_frames == 0
    }
}

/// `settings` with the field at dotted `key` set to `value`, a TOML value (a bare word is taken
/// as a string): `set_setting(&s, "birsm.transfers", "12")`. Unknown keys and wrong types are
/// errors; ranges are checked later, with the device's limits.
pub fn set_setting(
    settings: &birsm::RenderSettings,
    key: &str,
    value: &str,
) -> Result<birsm::RenderSettings> {
    let mut root = toml::Value::try_from(settings).context("settings do not serialise")?;
    let parsed = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => t.remove("v").context("no value")?,
        Err(_) => toml::Value::String(value.to_string()),
    };
    let mut node = &mut root;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let table = node
            .as_table_mut()
            .with_context(|| format!("'{}' is not a group of settings", parts[..i].join(".")))?;
        if i + 1 == parts.len() {
            if !table.contains_key(*part) {
                let known: Vec<&str> = table.keys().map(|k| k.as_str()).collect();
                bail!("unknown setting '{key}' (here: {})", known.join(", "));
            }
            table.insert(part.to_string(), parsed.clone());
            break;
        }
        node = table
            .get_mut(*part)
            .with_context(|| format!("unknown setting group '{}'", parts[..=i].join(".")))?;
    }
    let text = toml::to_string(&root).context("settings do not serialise")?;
    toml::from_str(&text).map_err(|e| anyhow::anyhow!("{key} = {value}: {}", e.message().trim()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_setting_reaches_nested_fields_and_refuses_unknown_ones() {
        let s = birsm::RenderSettings::default();
        let t = set_setting(&s, "birsm.transfers", "12").unwrap();
        assert_eq!(t.birsm.transfers, 12);
        let t = set_setting(&t, "technique", "rsm").unwrap();
        assert_eq!(t.technique, birsm::Technique::Rsm);
        let t = set_setting(&t, "exposure", "-1.5").unwrap();
        assert_eq!((t.exposure, t.birsm.transfers), (-1.5, 12));
        for (key, value) in
            [("birsm.transferz", "3"), ("birsm.transfers", "many"), ("technique", "lpvv"), ("nope.x", "1")]
        {
            assert!(set_setting(&s, key, value).is_err(), "{key} = {value}");
        }
    }

    #[test]
    fn parses_every_command_and_names_the_bad_line() {
        let s = Script::parse(
            "# a comment\nset birsm.transfers 12\npreset thesis\ndebug slices\ntime 15.5\nanimate on\n\
             light-strength 2\nspot-position 1 2 3\nspot-aim 90 -45\norbit 10 -5\ncamera-reset\n\
             resize 640 360\nframes 3\nscreenshot a.png\nscreenshot-window b.png\nsave-view v.toml\n\
             timing off\nstats\nmemory\nquit\n",
        )
        .unwrap();
        assert_eq!(s.commands.len(), 19);
        assert_eq!(s.commands[17].1, Command::Memory);
        assert_eq!(s.commands[0], (2, Command::Set { key: "birsm.transfers".into(), value: "12".into() }));
        assert_eq!(s.commands[10].1, Command::Resize { width: 640, height: 360 });
        for (bad, needle) in [
            ("frames 3\nspin 4\n", "line 2"),
            ("resize 0 10", "1..=16384"),
            ("spot-position 1 2", "expected 3 numbers"),
            ("time noon", "'noon' is not a number"),
            ("debug sparkles", "sparkles"),
            ("set technique", "`set` takes"),
        ] {
            let e = format!("{:#}", Script::parse(bad).unwrap_err());
            assert!(e.contains(needle), "{bad:?}: {e}");
        }
    }

    #[test]
    fn frames_hold_the_script_and_resize_ends_a_frame() {
        let mut s =
            Script::parse("set exposure 1\nframes 3\nscreenshot a.png\nset exposure 2\nresize 10 10\nquit")
                .unwrap();
        let lines = |batch: Vec<(usize, Command)>| batch.iter().map(|(l, _)| *l).collect::<Vec<_>>();
        assert_eq!(lines(s.this_frame()), vec![1]);
        assert!(s.this_frame().is_empty());
        assert!(s.this_frame().is_empty());
        assert_eq!(lines(s.this_frame()), vec![3], "a screenshot ends the batch");
        assert_eq!(lines(s.this_frame()), vec![4], "a resize starts its own");
        assert_eq!(lines(s.this_frame()), vec![5]);
        assert_eq!(s.this_frame(), vec![(6, Command::Quit)]);
        assert!(s.finished());
    }
}
