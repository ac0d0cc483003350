//! The fault policy's values: what a step reports ([`StepStatus`], [`Fault`]) and the counters a
//! caller reads ([`Health`]). The policy itself is described in the crate documentation.

use core::fmt;

/// Why a step did not use its measurement (or did not advance at all).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fault {
    /// An entry of the measurement `y` is NaN or infinite. The correction is skipped, the
    /// prediction kept.
    NonFiniteMeasurement,
    /// A measurement entry lies outside the configured range `y_min[i] <= y[i] <= y_max[i]` (raw
    /// units). The correction is skipped, the prediction kept.
    OutOfRange,
    /// An innovation entry `|e_i|` exceeds the configured gate. The correction is skipped, the
    /// prediction kept.
    InnovationGate,
    /// An entry of the input `u` is NaN or infinite. The estimate is left unchanged.
    NonFiniteInput,
    /// The step would have produced a non-finite estimate (divergence or overflow). The previous
    /// estimate is kept.
    Diverged,
    /// Run-time-sized types only: a slice given to a step has the wrong length. Nothing changes.
    Shape,
    /// [`reinitialize`](crate::Observer::reinitialize) was called on an observer built without a
    /// re-initialisation matrix `R`. Nothing changes.
    NoReinitMatrix,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Fault::NonFiniteMeasurement => "non-finite measurement",
            Fault::OutOfRange => "measurement out of range",
            Fault::InnovationGate => "innovation beyond the gate",
            Fault::NonFiniteInput => "non-finite input",
            Fault::Diverged => "the estimate would become non-finite",
            Fault::Shape => "slice of the wrong length",
            Fault::NoReinitMatrix => "no re-initialisation matrix configured",
        })
    }
}

/// What a step did: used its measurement, or rejected it (or refused to advance) with a fault.
/// Callers may ignore it; the same information accumulates in [`Health`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StepStatus {
    /// The measurement was used and the new estimate committed.
    Accepted,
    /// The measurement was not used, or the step did not advance; see the fault.
    Rejected(Fault),
}

impl StepStatus {
    /// True for [`StepStatus::Accepted`].
    #[inline]
    pub const fn is_accepted(self) -> bool {
        matches!(self, StepStatus::Accepted)
    }

    /// The fault of a rejected step.
    #[inline]
    pub const fn fault(self) -> Option<Fault> {
        match self {
            StepStatus::Accepted => None,
            StepStatus::Rejected(f) => Some(f),
        }
    }
}

/// Health counters of an observer (saturating `u32`s), read with `health()` and zeroed with
/// `clear_health()`.
///
/// * `accepted` / `rejected` count measurements, once each, when their fate is decided (at
///   `update`, at the controller's `step`, at `correct` in the current form; in the predictor form
///   a measurement given to `correct` is decided by the following `predict`, unless `correct`
///   already rejected it).
/// * `consecutive_rejected` is reset to 0 by an accepted measurement and by a successful
///   `reinitialize`.
/// * `last_fault` is the latest fault of any call (including `predict` without a measurement and
///   `reinitialize`); it stays until `clear_health`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Health {
    /// Measurements used.
    pub accepted: u32,
    /// Measurements rejected (not used, or their step refused).
    pub rejected: u32,
    /// Rejections since the latest accepted measurement or re-initialisation.
    pub consecutive_rejected: u32,
    /// The latest fault, if any.
    pub last_fault: Option<Fault>,
}

impl Health {
    /// All counters zero, no fault.
    pub const fn new() -> Self {
        Health { accepted: 0, rejected: 0, consecutive_rejected: 0, last_fault: None }
    }

    /// Counts the fate of one measurement.
    #[inline(always)]
    pub(crate) fn record(&mut self, status: StepStatus) {
        match status {
            StepStatus::Accepted => {
                self.accepted = self.accepted.saturating_add(1);
                self.consecutive_rejected = 0;
            }
            StepStatus::Rejected(f) => {
                self.rejected = self.rejected.saturating_add(1);
                self.consecutive_rejected = self.consecutive_rejected.saturating_add(1);
                self.last_fault = Some(f);
            }
        }
    }

    /// Notes a fault of a call that carried no measurement.
    #[inline(always)]
    pub(crate) fn note(&mut self, status: StepStatus) {
        if let StepStatus::Rejected(f) = status {
            self.last_fault = Some(f);
        }
    }
}
