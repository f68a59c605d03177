//! Impact factors, run histories and statistics.
//!
//! The impact factor of a probe is I = R_dm/R_sm − 1 (the paper's Eq. 25): R_dm is the
//! largest downward dynamic deflection at the probe over the run, R_sm the largest
//! static deflection under the axle loads G_j over all vehicle positions, computed from
//! the same modal basis so that a crawling vehicle gives I → 0 (model notes §4). The FE
//! static value is reported beside it. The moment impact factor uses the bending moment
//! EI·y'' in the same way, in the sense (sagging or hogging) of the largest static moment.

mod history;
mod reference;

pub use history::{DeckForceGeometry, HistoryRecorder, LiftOffEvent, ProbeGeometry, RunHistory};
pub use reference::{StaticReference, static_reference};
mod single;
pub use single::{
    ProbeImpact, ProbeResult, RunReport, impact_factor, probe_impact, probe_references, run_once, wheel_inputs,
};
pub mod monte_carlo;
pub use monte_carlo::{MonteCarloResult, ProbeStatistics, SampleResult, SummaryStats, run_monte_carlo};
pub mod covariance;
pub mod entry;
pub use covariance::{
    CovarianceResult, CovarianceSettings, ImpactFactorDistribution, MaximumDistribution, MaximumLaw, MaximumMethod,
    ProcessMoments, maximum_distribution, propagate_covariance, up_crossing_rate,
};
pub use entry::{Entry, EntryDeparture};
pub mod lift_off;
pub use lift_off::{LiftOffSummary, SampleLiftOff, VALIDITY_SHARE, Validity, covariance_validity};
pub mod plausibility;
