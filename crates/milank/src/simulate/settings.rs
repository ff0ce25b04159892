//! How a system is run: the orbit model, the span and cadence, the frame, the integrator
//! tolerances and the N-body options. Defaults live here, in the `Default` impls, and
//! nowhere else; the case reader starts from them.

use crate::error::{Error, Result};
use crate::nbody::{ElementFrame, NbodyMap};
use crate::system::limits;
use crate::system::{Plane, System};

/// Which orbit model drives the spins.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Model {
    /// 2nd-order Laplace-Lagrange, explicit in time ([`crate::orbit::ll2`]).
    Ll2,
    /// 4th-order secular disturbing function, integrated ([`crate::orbit::rd4`]; default).
    #[default]
    Rd4,
    /// Wisdom-Holman N-body ([`crate::nbody`]), filtered into mean orbits.
    Nbody,
}

impl Model {
    /// Every model, in report order.
    pub const ALL: [Model; 3] = [Model::Ll2, Model::Rd4, Model::Nbody];

    /// The case-file spelling: "ll2" | "rd4" | "nbody".
    pub fn as_str(&self) -> &'static str {
        match self {
            Model::Ll2 => "ll2",
            Model::Rd4 => "rd4",
            Model::Nbody => "nbody",
        }
    }

    /// Parses "ll2" | "rd4" | "nbody".
    pub fn parse(s: &str) -> Option<Model> {
        Model::ALL.into_iter().find(|m| m.as_str() == s)
    }

    /// What the model is, in a few words (the help of `--model`).
    pub fn description(&self) -> &'static str {
        match self {
            Model::Ll2 => "2nd-order Laplace-Lagrange, explicit in time",
            Model::Rd4 => "4th-order secular disturbing function, integrated",
            Model::Nbody => "Wisdom-Holman N-body, filtered into mean orbits",
        }
    }

    /// The name in reports: "LL2", "RD4", "N-body".
    pub fn label(&self) -> &'static str {
        match self {
            Model::Ll2 => "LL2",
            Model::Rd4 => "RD4",
            Model::Nbody => "N-body",
        }
    }
}

/// Which elements an N-body run writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NbodyOutput {
    /// Block-averaged mean elements, interpolated at the output times (what drives the spin;
    /// default).
    #[default]
    Filtered,
    /// Osculating heliocentric elements at the step nearest each output time.
    Osculating,
}

impl NbodyOutput {
    /// Both kinds.
    pub const ALL: [NbodyOutput; 2] = [NbodyOutput::Filtered, NbodyOutput::Osculating];

    /// The case-file spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            NbodyOutput::Filtered => "filtered",
            NbodyOutput::Osculating => "osculating",
        }
    }
}

/// Default relative tolerance of the RD4 and spin integrators.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// The N-body options of a run (`[run]` keys `dt_days`, `elements`, `filter_years`,
/// `nbody_output`, `nbody_map`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NbodySettings {
    /// The step, days ([`limits::DT_DAYS`]); `None`: 1/20 of the innermost orbital period
    /// ([`NbodySettings::dt_yr`], the one place that default is made).
    pub dt_days: Option<f64>,
    /// How the elements of the bodies are read (Jacobi by default).
    pub elements: ElementFrame,
    /// Length of the averaging blocks that remove short-period terms, yr; `None`:
    /// [`crate::nbody::default_block_yr`].
    pub filter_years: Option<f64>,
    /// Filtered (default) or osculating elements in the outputs.
    pub output: NbodyOutput,
    /// The Wisdom-Holman map (Jacobi + corrector 11 by default).
    pub map: NbodyMap,
}

/// The default N-body step is this fraction of the innermost orbital period.
pub const DEFAULT_STEPS_PER_INNER_PERIOD: f64 = 20.0;

impl NbodySettings {
    /// The step of an N-body run of `sys`, yr: `dt_days` when given, else the innermost
    /// body's two-body period / [`DEFAULT_STEPS_PER_INNER_PERIOD`] (Rein & Tamayo 2015 use
    /// P/20 or less; the choice of dt is discussed in [`crate::nbody::maps::jacobi`]).
    pub fn dt_yr(&self, sys: &System) -> f64 {
        match self.dt_days {
            Some(d) => d / crate::constants::DAYS_PER_YEAR,
            None => {
                let inner = &sys.bodies[0];
                let p_inner_yr = std::f64::consts::TAU
                    / crate::orbit::ll2::mean_motion_rad_yr(
                        sys.star_mass_msun,
                        inner.mass_msun,
                        inner.elements.a_au,
                    );
                p_inner_yr / DEFAULT_STEPS_PER_INNER_PERIOD
            }
        }
    }

    /// Checks the values against [`limits`] (keys `run.*`).
    pub fn validate(&self) -> Result<()> {
        if let Some(d) = self.dt_days {
            limits::DT_DAYS.check("run", "dt_days", d)?;
        }
        if let Some(f) = self.filter_years {
            limits::FILTER_YEARS.check("run", "filter_years", f)?;
        }
        Ok(())
    }
}

/// How to run a system: `[run]` of a case file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// The orbit model (default RD4).
    pub model: Model,
    /// Length of the run, years; negative integrates into the past.
    pub years: f64,
    /// Output cadence, years (> 0, at most |years|).
    pub output_years: f64,
    /// The frame of the run (default: the invariable plane).
    pub plane: Plane,
    /// Relative tolerance of the RD4 and spin integrators ([`limits::TOLERANCE`], default
    /// [`DEFAULT_TOLERANCE`]).
    pub tolerance: f64,
    /// N-body options.
    pub nbody: NbodySettings,
}

impl RunSettings {
    /// A run of `years` with outputs every `output_years`, every other setting at its default.
    pub fn new(years: f64, output_years: f64) -> Self {
        RunSettings {
            model: Model::default(),
            years,
            output_years,
            plane: Plane::default(),
            tolerance: DEFAULT_TOLERANCE,
            nbody: NbodySettings::default(),
        }
    }

    /// The same settings with another model.
    pub fn with_model(mut self, model: Model) -> Self {
        self.model = model;
        self
    }

    /// Checks every value against [`limits`] and the span against the cadence (keys `run.*`).
    pub fn validate(&self) -> Result<()> {
        limits::YEARS.check("run", "years", self.years)?;
        limits::OUTPUT_YEARS.check("run", "output_years", self.output_years)?;
        self.check_span()?;
        limits::TOLERANCE.check("run", "tolerance", self.tolerance)?;
        self.nbody.validate()
    }

    /// The cadence against the span: at most |years|, at most
    /// [`limits::MAX_OUTPUT_ROWS`] rows.
    pub fn check_span(&self) -> Result<()> {
        if self.output_years > self.years.abs() {
            return Err(Error::Invalid {
                key: "run.output_years".into(),
                message: format!(
                    "{} is larger than the run length |years| = {}",
                    self.output_years,
                    self.years.abs()
                ),
            });
        }
        if self.years.abs() / self.output_years > limits::MAX_OUTPUT_ROWS {
            return Err(Error::Invalid {
                key: "run.output_years".into(),
                message: "more than 5e7 output rows per body: choose a longer cadence".into(),
            });
        }
        Ok(())
    }

    /// Output times 0, T, 2T, ... up to and including `years`.
    pub fn output_times(&self) -> Vec<f64> {
        super::output_times(self.years, self.output_years)
    }
}
