//! From a validated scenario to a [`Simulation`]: the model, the road (a measured
//! profile is read here, bounded), and the step plan.

use std::path::PathBuf;
use std::sync::Arc;

use vbi::VbiError;
use vbi::model::Model;
use vbi::road::profile::MeasuredProfile;
use vbi::simulation::{Road, Simulation};

use crate::road::RoadSettings;
use crate::{ErrorKind, ScenarioError, ScenarioSpec, fsread};

/// Why a scenario could not become a [`Simulation`].
#[derive(Debug)]
pub enum BuildError {
    /// The scenario is at fault (bad input): a diagnostic pointing into the file.
    Scenario(ScenarioError),
    /// The numerics failed on a valid scenario (a run-time failure).
    Numerics(VbiError),
}

impl From<ScenarioError> for BuildError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(e)
    }
}

impl From<VbiError> for BuildError {
    fn from(e: VbiError) -> Self {
        Self::Numerics(e)
    }
}

impl std::fmt::Display for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Scenario(e) => write!(f, "{e}"),
            Self::Numerics(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for BuildError {}

impl ScenarioSpec {
    /// The scenario ready to run: [`Self::build_model`], [`Self::build_road`] and the
    /// step plan ([`Simulation::new`]).
    pub fn build(&self) -> Result<Simulation, BuildError> {
        let model = self.build_model()?;
        let road = self.build_road(&model)?;
        Ok(Simulation::new(model, road)?)
    }

    /// The measured profile's path resolved against [`Self::base_dir`] (absolute paths
    /// as they are); `None` when the road is not measured.
    pub fn profile_path(&self) -> Option<PathBuf> {
        match &self.road {
            RoadSettings::Measured { path, .. } => {
                Some(if path.is_absolute() { path.clone() } else { self.base_dir.join(path) })
            }
            _ => None,
        }
    }

    /// The road of this scenario for `model` (built by [`Self::build_model`]). A random
    /// road is checked ([`vbi::road::inputs::RandomRoad::validate`]); a measured profile
    /// is read (at most [`fsread::PROFILE_LIMIT`] bytes), parsed, and must cover the
    /// wheels' path over the whole run. Errors point at `[road]` or `road.profile_file`.
    pub fn build_road(&self, model: &Model) -> Result<Road, ScenarioError> {
        match &self.road {
            RoadSettings::Smooth => Ok(Road::Smooth),
            RoadSettings::Random(settings) => {
                let road = settings.to_numerics();
                road.validate().map_err(|e| {
                    self.error_at(
                        ErrorKind::InvalidValue,
                        "road",
                        self.table_span("road"),
                        format!("[road]: {e}"),
                        None,
                    )
                })?;
                Ok(Road::Random(road))
            }
            RoadSettings::Measured { path, span } => {
                let full = self.profile_path().unwrap_or_else(|| path.clone());
                let bad = |message: String| {
                    self.error_at(
                        ErrorKind::InvalidValue,
                        "road.profile_file",
                        Some(span.clone()),
                        format!("`road.profile_file` = \"{}\": {message}", path.display()),
                        Some(
                            "a CSV file with the header `x,elevation` (m, m, elevation positive up), sorted by x"
                                .into(),
                        ),
                    )
                };
                let text = fsread::read_text_bounded(&full, fsread::PROFILE_LIMIT)
                    .map_err(|e| bad(format!("cannot read `{}`: {e}", full.display())))?;
                let profile =
                    MeasuredProfile::parse_csv(&text).map_err(|e| bad(format!("`{}`: {e}", full.display())))?;
                let (lo, hi) = model.wheel_path_extent().map_err(|e| self.numerics_error("motion", e))?;
                if !profile.covers(lo, hi) {
                    let (from, to) = profile.extent();
                    return Err(bad(format!(
                        "`{}` covers x = {from} … {to} m, but the wheels travel over x = {lo:.3} … {hi:.3} m",
                        full.display(),
                    )));
                }
                Ok(Road::Profile(Arc::new(profile)))
            }
        }
    }
}
