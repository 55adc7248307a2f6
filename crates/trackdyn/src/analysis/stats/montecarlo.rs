//! Monte Carlo statistics: an ensemble over seeded realisations of the
//! random roughness ([`crate::random::montecarlo`]), with the extreme-value
//! statistics of every channel (in parallel over channels). Progress in
//! three phases, each with its measure of work: `montecarlo: model and
//! start`, `montecarlo: realisations` (fractions of the ensemble, after
//! each batch), `montecarlo: extremes` (channels).

use super::extremes::{extremes, Extremes};
use crate::analysis::{
    build, check_skip, first_index, phase, start_equilibrium, AnalysisError, Cancel, Progress,
    StepContext,
};
use crate::model::Model;
use crate::postprocess::plausibility::Warning;
use crate::random::montecarlo::Ensemble;
use crate::scenario::schema::StartKind;
use crate::scenario::Loaded;

/// A Monte Carlo ensemble.
pub struct MonteCarloStats {
    /// The model of the first realisation (its channels name the histories).
    pub model: Model,
    /// Means, variances and rate moments over the realisations.
    pub ensemble: Ensemble,
    /// Index of the first output time in the extreme-value statistics.
    pub first: usize,
    /// Per channel, the extremes from `first` on.
    pub extremes: Vec<Option<Extremes>>,
    /// Plausibility warnings of the profiles and of the static start.
    pub warnings: Vec<Warning>,
}

/// Checks the number of realisations.
pub fn validate(realisations: usize) -> Result<(), AnalysisError> {
    if !(2..=1_000_000).contains(&realisations) {
        return Err(AnalysisError::invalid(format!(
            "--realisations must be between 2 and 1e6, got {realisations}"
        )));
    }
    Ok(())
}

/// Runs `realisations` seeded realisations.
pub(crate) fn montecarlo(
    loaded: &Loaded,
    realisations: usize,
    skip_s: f64,
    progress: &dyn Progress,
    cancel: Cancel,
) -> Result<MonteCarloStats, AnalysisError> {
    let (model, warnings) = phase(progress, "montecarlo: model and start", 1, || {
        let r = preflight(loaded, realisations, skip_s);
        progress.advance(1);
        r
    })?;
    cancel.check()?;
    let steps = crate::analysis::FRACTION_STEPS;
    let e = phase(progress, "montecarlo: realisations", steps, || {
        crate::random::montecarlo::run_until(
            loaded,
            realisations,
            &mut |done, n| progress.advance((done * steps as usize / n) as u64),
            &|| cancel.is_cancelled(),
        )
    });
    cancel.check()?;
    let e = e.step(|| format!("{}: Monte Carlo", loaded.file))?;
    let s = from_ensemble_with(loaded, model, warnings, e, skip_s, progress);
    cancel.check()?;
    Ok(s)
}

/// The checks before an ensemble: the number of realisations, the model
/// (built once to validate the scenario), `skip_s`, and the plausibility
/// warnings of the profiles and of the static start. An ensemble whose
/// realisations are computed elsewhere ([`crate::random::montecarlo::realisation`]
/// on other threads, processes or machines) starts here and ends with
/// [`from_ensemble`], so its result is that of [`super::stats`].
pub fn preflight(
    loaded: &Loaded,
    realisations: usize,
    skip_s: f64,
) -> Result<(Model, Vec<Warning>), AnalysisError> {
    validate(realisations)?;
    let sim = &loaded.scenario.simulation;
    let model = build(loaded)?;
    check_skip(skip_s, sim)?;
    let mut warnings = crate::postprocess::plausibility::check_profiles(
        &model,
        &crate::time_domain::output_grid(sim),
    );
    if sim.start == StartKind::Static {
        let eq = start_equilibrium(loaded, &model)?;
        warnings.extend(crate::postprocess::plausibility::check_static(&model, &eq));
    }
    Ok((model, warnings))
}

/// The statistics of a merged ensemble `e` of `loaded` with the model and
/// warnings of [`preflight`]: the extremes of every channel from `skip_s`
/// on.
pub fn from_ensemble(
    loaded: &Loaded,
    model: Model,
    warnings: Vec<Warning>,
    e: Ensemble,
    skip_s: f64,
) -> MonteCarloStats {
    from_ensemble_with(
        loaded,
        model,
        warnings,
        e,
        skip_s,
        &super::super::NoProgress,
    )
}

/// [`from_ensemble`] reporting the extremes' progress.
fn from_ensemble_with(
    loaded: &Loaded,
    model: Model,
    warnings: Vec<Warning>,
    e: Ensemble,
    skip_s: f64,
    progress: &dyn Progress,
) -> MonteCarloStats {
    let sim = &loaded.scenario.simulation;
    let k0 = first_index(&e.time, sim.t_start_s, skip_s);
    let nt = e.time.len();
    let nc = model.channels.len();
    let extremes = phase(progress, "montecarlo: extremes", nc as u64, || {
        super::extremes::per_channel(nc, progress, |c| {
            let var: Vec<f64> = (0..nt).map(|t| e.variance(c, t)).collect();
            let rate_var: Vec<f64> = (0..nt).map(|t| e.rate_variance(c, t)).collect();
            let cov: Vec<f64> = (0..nt).map(|t| e.rate_covariance(c, t)).collect();
            extremes(
                &e.time[k0..],
                &e.mean[c][k0..],
                &var[k0..],
                &rate_var[k0..],
                &cov[k0..],
            )
        })
    });
    MonteCarloStats {
        model,
        ensemble: e,
        first: k0,
        extremes,
        warnings,
    }
}
