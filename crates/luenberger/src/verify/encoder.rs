//! Encoder model: what the observer sees of the plant's outputs.

use crate::error::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

/// How the plant's outputs are measured: optional Gaussian noise, optional quantization to a
/// number of counts per revolution, and a delay of whole samples.
///
/// Order: `y_meas[k] = quantize(y[k − delay] + noise[k])`; for `k < delay` the first measurement
/// `y[0]` (with its own noise draw) is repeated. Quantization rounds to the nearest multiple of
/// `2π / counts_per_revolution` (for a prismatic joint, of that length in metres). The noise is
/// drawn from a seeded ChaCha8 generator, so a run is reproducible.
///
/// When to use: to try a design against the resolution and noise of the real encoders.
///
/// # Examples
/// ```
/// use luenberger::Encoder;
/// let e = Encoder { counts_per_revolution: Some(4.0), ..Encoder::ideal() };
/// let mut m = e.start(1)?;
/// let mut y = [1.0];
/// m.measure(&mut y);
/// assert_eq!(y[0], std::f64::consts::FRAC_PI_2); // quarter turns
/// # Ok::<(), luenberger::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Encoder {
    /// Counts per revolution (`None`: no quantization). Must be positive and finite.
    pub counts_per_revolution: Option<f64>,
    /// Standard deviation of the additive Gaussian noise, in output units (0: none). Must be
    /// finite and non-negative.
    pub noise_std: f64,
    /// Measurement delay in whole samples (0: none).
    pub delay: usize,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl Encoder {
    /// Exact measurements: no noise, no quantization, no delay.
    pub fn ideal() -> Self {
        Encoder { counts_per_revolution: None, noise_std: 0.0, delay: 0, seed: 0 }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] for a count resolution that is not positive and finite, or a
    /// noise level that is negative or not finite.
    pub fn validate(&self) -> Result<()> {
        if let Some(c) = self.counts_per_revolution {
            if !(c.is_finite() && c > 0.0) {
                return Err(Error::InvalidArgument {
                    what: "counts_per_revolution",
                    value: c.to_string(),
                    reason: "must be positive and finite".into(),
                });
            }
        }
        if !(self.noise_std.is_finite() && self.noise_std >= 0.0) {
            return Err(Error::InvalidArgument {
                what: "noise_std",
                value: self.noise_std.to_string(),
                reason: "must be finite and non-negative".into(),
            });
        }
        Ok(())
    }

    /// A measuring channel for `outputs` outputs, in its initial state.
    ///
    /// # Errors
    /// As [`Encoder::validate`].
    pub fn start(&self, outputs: usize) -> Result<EncoderState> {
        self.validate()?;
        Ok(EncoderState {
            settings: self.clone(),
            rng: ChaCha8Rng::seed_from_u64(self.seed),
            queue: VecDeque::with_capacity(self.delay + 1),
            outputs,
        })
    }

    /// The quantization step in output units (`2π / counts`), if any.
    pub fn resolution(&self) -> Option<f64> {
        self.counts_per_revolution.map(|c| std::f64::consts::TAU / c)
    }
}

impl Default for Encoder {
    fn default() -> Self {
        Encoder::ideal()
    }
}

/// A running encoder channel (see [`Encoder::start`]).
#[derive(Debug, Clone)]
pub struct EncoderState {
    settings: Encoder,
    rng: ChaCha8Rng,
    queue: VecDeque<Vec<f64>>,
    outputs: usize,
}

impl EncoderState {
    /// Turns the true outputs `y` of this sample into the measurement, in place.
    pub fn measure(&mut self, y: &mut [f64]) {
        debug_assert_eq!(y.len(), self.outputs);
        let noise = self.settings.noise_std;
        if noise > 0.0 {
            for v in y.iter_mut() {
                *v += noise * standard_normal(&mut self.rng);
            }
        }
        if let Some(step) = self.settings.resolution() {
            for v in y.iter_mut() {
                *v = (*v / step).round() * step;
            }
        }
        if self.settings.delay == 0 {
            return;
        }
        if self.queue.is_empty() {
            for _ in 0..self.settings.delay {
                self.queue.push_back(y.to_vec());
            }
        }
        self.queue.push_back(y.to_vec());
        if let Some(old) = self.queue.pop_front() {
            y.copy_from_slice(&old);
        }
    }
}

/// One standard normal draw (Box–Muller; the second variate is dropped).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // 1 − u lies in (0, 1], so the logarithm is finite.
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
