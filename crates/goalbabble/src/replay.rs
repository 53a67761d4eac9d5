//! Online episodic mental replay (OEMR; the paper's Sec. III, docs/design.md §7): the samples
//! `(x⁺, q⁺, w)` of the last epoch are kept and, at the end of the epoch, replayed through the
//! learners — one gradient step each, no execution on the body, no new prototypes or neurons —
//! then forgotten. Replays are not samples.

use crate::learner::{Llm, LlmError, Oarbf, OarbfError};

/// A learner diverged during replay.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The LLM.
    #[error("replay: {0}")]
    Llm(LlmError),
    /// The OARBF.
    #[error("replay: {0}")]
    Oarbf(OarbfError),
}

/// The replay buffer of one epoch.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Replay {
    n: usize,
    m: usize,
    xs: Vec<f64>,
    qs: Vec<f64>,
    ws: Vec<f64>,
}

impl Replay {
    /// An empty buffer for samples of `n` task dimensions and `m` joints.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            n,
            m,
            ..Self::default()
        }
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.ws.len()
    }

    /// Whether the buffer is empty.
    pub fn is_empty(&self) -> bool {
        self.ws.is_empty()
    }

    /// Whether a (saved) buffer is one for samples of `n` task dimensions and `m` joints holding at
    /// most `capacity` finite samples.
    pub fn fits(&self, n: usize, m: usize, capacity: usize) -> bool {
        let k = self.ws.len();
        self.n == n
            && self.m == m
            && k <= capacity
            && self.xs.len() == k * n
            && self.qs.len() == k * m
            && self.xs.iter().chain(&self.qs).chain(&self.ws).all(|v| v.is_finite())
    }

    /// Keeps sample `(x, q, w)`.
    pub fn push(&mut self, x: &[f64], q: &[f64], w: f64) {
        self.xs.extend_from_slice(&x[..self.n]);
        self.qs.extend_from_slice(&q[..self.m]);
        self.ws.push(w);
    }

    /// Replays every kept sample `passes` times, in the order they were made, through the LLM (no
    /// growth) and the OARBF, then empties the buffer. Returns the number of replayed steps; a
    /// learner that diverges stops the replay there (what it learned until then is kept).
    pub fn replay(
        &mut self,
        llm: &mut Llm,
        mut oarbf: Option<&mut Oarbf>,
        passes: usize,
    ) -> Result<usize, ReplayError> {
        let mut steps = 0;
        let mut result = Ok(());
        'all: for _ in 0..passes {
            for ((x, q), w) in self
                .xs
                .chunks_exact(self.n)
                .zip(self.qs.chunks_exact(self.m))
                .zip(&self.ws)
            {
                if let Err(e) = llm.learn_unchecked(x, q, *w, false) {
                    result = Err(ReplayError::Llm(e));
                    break 'all;
                }
                if let Some(net) = oarbf.as_deref_mut() {
                    if let Err(e) = net.learn(x, q, *w) {
                        result = Err(ReplayError::Oarbf(e));
                        break 'all;
                    }
                }
                steps += 1;
            }
        }
        self.xs.clear();
        self.qs.clear();
        self.ws.clear();
        result.map(|()| steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learner::LlmParams;

    #[test]
    fn replay_steps_the_learner_without_growing_and_empties_the_buffer() {
        let p = LlmParams {
            eta: 0.5,
            radius: 0.1,
            width: 0.1,
            cutoff: 4.0,
            ..LlmParams::default()
        };
        let mut llm = Llm::new(p, &[0.0, 0.0], &[0.0]).unwrap();
        let mut buf = Replay::new(2, 1);
        // A sample far from the only prototype: replay must not add one.
        buf.push(&[1.0, 1.0], &[2.0], 1.0);
        buf.push(&[0.05, 0.0], &[1.0], 0.5);
        assert_eq!(buf.len(), 2);
        let before = llm.query(&[0.05, 0.0]).unwrap()[0];
        assert_eq!(buf.replay(&mut llm, None, 3), Ok(6));
        assert!(buf.is_empty());
        assert_eq!(llm.prototypes(), 1);
        let after = llm.query(&[0.05, 0.0]).unwrap()[0];
        assert!(after > before, "replay moved g towards the samples: {before} → {after}");
        // Replaying the same steps by hand gives the same model.
        let mut by_hand = Llm::new(p, &[0.0, 0.0], &[0.0]).unwrap();
        for _ in 0..3 {
            by_hand.learn(&[1.0, 1.0], &[2.0], 1.0, false).unwrap();
            by_hand.learn(&[0.05, 0.0], &[1.0], 0.5, false).unwrap();
        }
        assert_eq!(by_hand.to_model(), llm.to_model());
    }
}
