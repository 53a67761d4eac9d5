//! The end of an epoch: replay, the collapse guard's verdict, and recovery to the last healthy
//! learners (docs/design.md §7, §13).

use super::*;

impl GoalBabbler {
    /// Ends the epoch in progress now (it ends by itself after `samples_per_epoch` samples):
    /// replays its samples through the LLM and the OARBF (OEMR, docs/design.md §7) and counts it.
    /// A learner that diverges in the replay stops it ([`BabblerError::Diverged`]).
    pub fn end_epoch(&mut self) -> Result<(), BabblerError> {
        let mut replayed = if self.params.replay_passes > 0 {
            self.replay
                .replay(&mut self.llm, self.oarbf.as_mut(), self.params.replay_passes)
                .map(|_| ())
                .map_err(|e| BabblerError::diverged(self.progress.samples, "replay", e.to_string()))
        } else {
            Ok(())
        };
        let g = self.params.guard;
        let floor = Guard::floor(self.params.scale, self.home_noise.noise());
        let verdict = self.progress.guard.end_epoch(floor);
        if g.recover {
            if replayed.is_err() && self.healthy.is_some() {
                self.progress.guard.collapses += 1;
                self.recover(0.5);
                replayed = Ok(());
            } else {
                match verdict {
                    Verdict::Accept { revert: true } => {
                        if self.healthy.is_some() {
                            self.recover(1.0);
                        }
                        self.best.iter_mut().for_each(|e| *e = -1.0);
                    }
                    Verdict::Accept { revert: false } => {
                        self.best.copy_from_slice(&self.competence);
                        self.healthy = Some(self.snapshot());
                    }
                    Verdict::Healthy => self.healthy = Some(self.snapshot()),
                    Verdict::Collapse if self.healthy.is_some() => self.recover(1.0),
                    _ => {}
                }
            }
        }
        self.progress.epochs += 1;
        self.progress.in_epoch = 0;
        self.progress.started = false;
        replayed
    }

    /// The learners as they are, for the guard to come back to.
    pub(super) fn snapshot(&self) -> Box<Healthy> {
        Box::new(Healthy {
            llm: self.llm.clone(),
            oarbf: self.oarbf.clone(),
        })
    }

    /// Recovers from a collapse: the learners as at the last healthy epoch's end, the learning
    /// rate multiplied by `damping` (1 at an epoch's end, ½ for a diverging update), the goals'
    /// competences forgotten (their trials explore at full noise again), and a return home
    /// (docs/design.md §13).
    pub(super) fn recover(&mut self, damping: f64) {
        if let Some(h) = &self.healthy {
            self.llm = h.llm.clone();
            self.oarbf = h.oarbf.clone();
        }
        self.progress.guard.recovered(damping);
        self.competence.iter_mut().for_each(|e| *e = -1.0);
        if self.pending.is_none() {
            self.motion.start_q.copy_from_slice(&self.motion.prev_q);
            self.motion.movement = Movement::Home {
                steps: self.params.explore.home_steps.max(1),
                i: 0,
                transfer: false,
            };
        }
    }
}
