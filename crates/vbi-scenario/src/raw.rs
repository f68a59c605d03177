//! Stage 1: the scenario exactly as written. Every table denies unknown keys; every
//! value keeps its span so that stage 2 (`validate`) can point at it. Nothing here is
//! checked beyond its TOML type, and every key is optional (missing required keys are
//! reported by the validation, with a better message than serde's).
//!
//! Values that may be a number *or* a `[start, end]` pair, or a number *or* an array,
//! are kept as [`toml::Value`] and interpreted by the validation.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Spanned;

pub(crate) type S<T> = Spanned<T>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    pub name: Option<S<String>>,
    pub bridge: Option<S<RawBridge>>,
    pub vehicle: Option<S<RawVehicle>>,
    pub motion: Option<S<RawMotion>>,
    pub solver: Option<S<RawSolver>>,
    pub output: Option<S<RawOutput>>,
    pub road: Option<S<RawRoad>>,
    pub vehicles: Option<S<Vec<S<RawTrafficVehicle>>>>,
    pub run: Option<S<RawRun>>,
    /// Read directly from the spanned document (each leaf needs its own span).
    #[allow(dead_code)]
    pub sweep: Option<serde::de::IgnoredAny>,
}

/// Section keys shared by `[bridge]` (uniform-deck shortcut) and `[[bridge.segments]]`.
#[derive(Debug, Default)]
pub(crate) struct RawSection {
    pub flexural_rigidity: Option<S<toml::Value>>,
    pub e: Option<S<toml::Value>>,
    pub i: Option<S<toml::Value>>,
    pub mass_per_length: Option<S<toml::Value>>,
    pub density: Option<S<toml::Value>>,
    pub area: Option<S<toml::Value>>,
    pub section: Option<S<RawShape>>,
}

impl RawSection {
    pub fn is_empty(&self) -> bool {
        self.flexural_rigidity.is_none()
            && self.e.is_none()
            && self.i.is_none()
            && self.mass_per_length.is_none()
            && self.density.is_none()
            && self.area.is_none()
            && self.section.is_none()
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBridge {
    pub spans: Option<S<Vec<S<f64>>>>,
    pub modes: Option<S<i64>>,
    pub elements_per_span: Option<S<i64>>,
    pub bearing_stiffness: Option<S<f64>>,
    pub surface_offset: Option<S<f64>>,
    pub supports: Option<S<Vec<S<RawSupport>>>>,
    pub damping: Option<S<RawDamping>>,
    pub segments: Option<S<Vec<S<RawSegment>>>>,
    pub flexural_rigidity: Option<S<toml::Value>>,
    #[serde(rename = "E")]
    pub e: Option<S<toml::Value>>,
    #[serde(rename = "I")]
    pub i: Option<S<toml::Value>>,
    pub mass_per_length: Option<S<toml::Value>>,
    pub density: Option<S<toml::Value>>,
    pub area: Option<S<toml::Value>>,
    pub section: Option<S<RawShape>>,
}

impl RawBridge {
    /// The uniform-deck shortcut keys, moved out.
    pub fn take_section(&mut self) -> RawSection {
        RawSection {
            flexural_rigidity: self.flexural_rigidity.take(),
            e: self.e.take(),
            i: self.i.take(),
            mass_per_length: self.mass_per_length.take(),
            density: self.density.take(),
            area: self.area.take(),
            section: self.section.take(),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSupport {
    pub stiffness: Option<S<f64>>,
    pub rotational_stiffness: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDamping {
    pub ratio: Option<S<toml::Value>>,
    pub kind: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSegment {
    pub from: Option<S<f64>>,
    pub to: Option<S<f64>>,
    pub flexural_rigidity: Option<S<toml::Value>>,
    #[serde(rename = "E")]
    pub e: Option<S<toml::Value>>,
    #[serde(rename = "I")]
    pub i: Option<S<toml::Value>>,
    pub mass_per_length: Option<S<toml::Value>>,
    pub density: Option<S<toml::Value>>,
    pub area: Option<S<toml::Value>>,
    pub section: Option<S<RawShape>>,
}

impl RawSegment {
    pub fn take_section(&mut self) -> RawSection {
        RawSection {
            flexural_rigidity: self.flexural_rigidity.take(),
            e: self.e.take(),
            i: self.i.take(),
            mass_per_length: self.mass_per_length.take(),
            density: self.density.take(),
            area: self.area.take(),
            section: self.section.take(),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawShape {
    pub shape: Option<S<String>>,
    pub width: Option<S<f64>>,
    pub depth: Option<S<toml::Value>>,
    pub taper: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawVehicle {
    pub model: Option<S<String>>,
    pub gravity: Option<S<f64>>,
    pub parameters: Option<S<BTreeMap<S<String>, S<f64>>>>,
    pub load_transfer: Option<S<bool>>,
    pub slope_inertia: Option<S<bool>>,
    pub brake_front_share: Option<S<f64>>,
    pub entry_state: Option<S<String>>,
    pub contact: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMotion {
    pub start: Option<S<f64>>,
    pub initial_speed: Option<S<f64>>,
    pub acceleration: Option<S<f64>>,
    pub max_speed: Option<S<f64>>,
    pub braking: Option<S<RawBraking>>,
    pub free_vibration: Option<S<f64>>,
    pub hold_after_stop: Option<S<f64>>,
    pub duration: Option<S<f64>>,
}

/// One `[[vehicles]]` entry: the `[vehicle]` keys, `name`, `lane`, `convoy` and a
/// `motion` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTrafficVehicle {
    pub name: Option<S<String>>,
    pub model: Option<S<String>>,
    pub gravity: Option<S<f64>>,
    pub parameters: Option<S<BTreeMap<S<String>, S<f64>>>>,
    pub load_transfer: Option<S<bool>>,
    pub slope_inertia: Option<S<bool>>,
    pub brake_front_share: Option<S<f64>>,
    pub entry_state: Option<S<String>>,
    pub contact: Option<S<String>>,
    pub lane: Option<S<i64>>,
    pub motion: Option<S<RawTrafficMotion>>,
    pub convoy: Option<S<RawConvoy>>,
}

/// `vehicles[k].motion`: the motion-law keys of `[motion]` and `direction` (the
/// run-level keys are read so that their error can say where they belong).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTrafficMotion {
    pub start: Option<S<f64>>,
    pub initial_speed: Option<S<f64>>,
    pub acceleration: Option<S<f64>>,
    pub max_speed: Option<S<f64>>,
    pub braking: Option<S<RawBraking>>,
    pub direction: Option<S<String>>,
    pub free_vibration: Option<S<f64>>,
    pub hold_after_stop: Option<S<f64>>,
    pub duration: Option<S<f64>>,
}

/// `vehicles[k].convoy`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawConvoy {
    pub count: Option<S<i64>>,
    pub spacing: Option<S<f64>>,
}

/// `[run]`: the run-level keys when the scenario has `[[vehicles]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRun {
    pub free_vibration: Option<S<f64>>,
    pub hold_after_stop: Option<S<f64>>,
    pub duration: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBraking {
    pub position: Option<S<f64>>,
    pub deceleration: Option<S<f64>>,
    pub rise_time: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSolver {
    pub time_step: Option<S<f64>>,
    pub beta: Option<S<f64>>,
    pub gamma: Option<S<f64>>,
    pub kernel: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOutput {
    pub probes: Option<S<Vec<S<f64>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRoad {
    pub class: Option<S<String>>,
    pub coefficient: Option<S<f64>>,
    pub spectrum: Option<S<String>>,
    pub cutoff: Option<S<f64>>,
    pub n_min: Option<S<f64>>,
    pub n_max: Option<S<f64>>,
    pub waviness: Option<S<f64>>,
    pub convention: Option<S<String>>,
    pub input: Option<S<String>>,
    pub initial: Option<S<String>>,
    pub trailing: Option<S<String>>,
    pub seed: Option<S<i64>>,
    pub profile_file: Option<S<String>>,
    pub patch_length: Option<S<f64>>,
    pub grid_step: Option<S<f64>>,
    pub samples: Option<S<i64>>,
    pub analysis: Option<S<String>>,
    pub characteristic_k: Option<S<f64>>,
    pub pade_order: Option<S<i64>>,
    pub maximum_method: Option<S<String>>,
}
