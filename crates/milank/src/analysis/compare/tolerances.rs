//! The tolerances of a comparison (`[compare]` of a case file), with their defaults.

use crate::simulate::Model;

/// `[compare]`: tolerances of the `compare` command ([`super`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    /// Per-mode max |relative difference| of RD4 and N-body frequencies vs LL2, and of RD4
    /// vs N-body (default 0.05).
    pub frequency_rel_tol: f64,
    /// Max |obliquity amplitude(model) - amplitude(N-body)|, deg, for LL2 and RD4: an
    /// absolute limit the case file sets for a reason it states (default none: the relative
    /// limit below, with N-body's own resolution as its floor, is the check).
    pub obliquity_amplitude_tol_deg: Option<f64>,
    /// Max accumulated phase drift of the dominant obliquity frequency, LL2 and RD4 vs
    /// N-body, deg (default 360).
    pub max_drift_deg: f64,
    /// Max |amplitude(model) - amplitude(N-body)| / amplitude(N-body) for LL2 and RD4
    /// (default 0.5: a secular swing half again or half of N-body's fails, whatever its
    /// size in degrees). The limit in degrees is this times N-body's amplitude, but never
    /// below N-body's own amplitude resolution ([`super::amplitude_resolution_deg`]): a
    /// difference the N-body run cannot resolve does not fail.
    pub obliquity_amplitude_rel_tol: f64,
    /// Modes that must be identified under RD4 and N-body (labels "g4", "s5"; default none):
    /// a comparison in which one of them is not identifiable fails.
    pub require_modes: Vec<String>,
    /// `[compare.mode_frequency_rel_tol]`: per-mode replacements of `frequency_rel_tol`,
    /// keyed "g2", "s5" (milank's mode numbering), for modes whose physics the case file
    /// documents (e.g. a near mean-motion resonance the secular models lack).
    pub mode_frequency_rel_tol: Vec<(String, f64)>,
    /// `[compare.ll2]`: replacements of the obliquity tolerances for LL2 alone (e.g. a
    /// second-order model whose few-% frequency error moves a spin-orbit resonance).
    pub ll2: ModelTolerances,
    /// `[compare.rd4]`: the same for RD4.
    pub rd4: ModelTolerances,
}

/// Per-model replacements of the obliquity tolerances (`None`: the `[compare]` value).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelTolerances {
    /// Replaces `obliquity_amplitude_tol_deg`.
    pub obliquity_amplitude_tol_deg: Option<f64>,
    /// Replaces `max_drift_deg`.
    pub max_drift_deg: Option<f64>,
    /// Replaces `obliquity_amplitude_rel_tol`.
    pub obliquity_amplitude_rel_tol: Option<f64>,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            frequency_rel_tol: 0.05,
            obliquity_amplitude_tol_deg: None,
            max_drift_deg: 360.0,
            obliquity_amplitude_rel_tol: 0.5,
            require_modes: Vec::new(),
            mode_frequency_rel_tol: Vec::new(),
            ll2: ModelTolerances::default(),
            rd4: ModelTolerances::default(),
        }
    }
}

impl Tolerances {
    fn model(&self, m: Model) -> ModelTolerances {
        match m {
            Model::Ll2 => self.ll2,
            Model::Rd4 => self.rd4,
            Model::Nbody => ModelTolerances::default(),
        }
    }

    /// The absolute obliquity-amplitude limit (deg) for model `m` against N-body, if the
    /// case sets one.
    pub fn obliquity_amplitude_tol_for(&self, m: Model) -> Option<f64> {
        self.model(m)
            .obliquity_amplitude_tol_deg
            .or(self.obliquity_amplitude_tol_deg)
    }

    /// The relative obliquity-amplitude limit for model `m` against N-body.
    pub fn obliquity_amplitude_rel_tol_for(&self, m: Model) -> f64 {
        self.model(m)
            .obliquity_amplitude_rel_tol
            .unwrap_or(self.obliquity_amplitude_rel_tol)
    }

    /// The phase-drift limit (deg) for model `m` against N-body.
    pub fn max_drift_for(&self, m: Model) -> f64 {
        self.model(m).max_drift_deg.unwrap_or(self.max_drift_deg)
    }
}
