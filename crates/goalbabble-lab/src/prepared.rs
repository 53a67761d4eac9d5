//! A checked config with its target sets built ([`Prepared`]), and the [`GoalBabbler`] it makes:
//! TOML configs build on the same typed builder as code does.

use goalbabble::body::{Body, JointLimits, Kinematics};
use goalbabble::goal::{TargetError, Targets};
use goalbabble::learner::Normaliser;
use goalbabble::rng::{stream, Stream};
use goalbabble::{BuildError, GoalBabbler, Home, OarbfSetup};
use thiserror::Error;

use crate::config::Config;
use crate::on_robot::RobotPlan;

/// Why a run could not be set up.
#[derive(Debug, Error)]
pub enum PrepareError {
    /// A target set could not be built.
    #[error("{field}: {error}")]
    Targets {
        /// `train_targets` or `test_targets`.
        field: &'static str,
        /// What went wrong.
        error: TargetError,
    },
    /// The babbler could not be built from the config.
    #[error(transparent)]
    Build(#[from] BuildError),
}

/// A config with its target sets built: everything a run needs, shared by its repetitions.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The checked config.
    pub config: Config,
    /// Training targets (the validation set, and the goals).
    pub train: Targets,
    /// Held-out test targets.
    pub test: Targets,
    /// The goals babbling aims at: `goal_targets` when given, else the training targets.
    pub goals: Targets,
    /// Every phase's home: its posture and `x_home = f(q_home)` on the config's model.
    pub homes: Vec<Home>,
    /// With an OARBF, the training targets of its feedback validations (docs/design.md §14): at most
    /// `oarbf.epoch_targets` of them, evenly spaced (all when there are no more).
    pub epoch_targets: Option<Targets>,
    /// When and on what a run on a robot other than the model evaluates on it.
    pub robot_plan: RobotPlan,
}

impl Prepared {
    /// Builds the target sets from `target_seed` (the same for every run of this config).
    pub fn new(config: Config) -> Result<Self, PrepareError> {
        let model: &dyn Kinematics = config.body.model.as_ref();
        let n = model.n();
        let mut rng = stream(config.target_seed, 0, Stream::Targets);
        let reach = |only: bool| if only { Some(model) } else { None };
        let targets = |field: &'static str| move |error| PrepareError::Targets { field, error };
        let train = Targets::generate(&config.train.spec, n, reach(config.train.reachable_only), &mut rng)
            .map_err(targets("train_targets"))?;
        let test = Targets::generate(&config.test.spec, n, reach(config.test.reachable_only), &mut rng)
            .map_err(targets("test_targets"))?;
        // Drawn after the others, so that they stay the same with or without it.
        let goals = match &config.goals {
            Some(g) => {
                Targets::generate(&g.spec, n, reach(g.reachable_only), &mut rng).map_err(targets("goal_targets"))?
            }
            None => train.clone(),
        };
        let homes = config
            .phases
            .iter()
            .map(|p| {
                let mut x = vec![0.0; n];
                model.fk_unchecked(&p.q_home, &mut x);
                Home { q: p.q_home.clone(), x }
            })
            .collect();
        let epoch_targets = config.oarbf.as_ref().map(|o| train.evenly_spaced(o.epoch_targets));
        let robot_plan = RobotPlan::new(&train, config.epochs, config.samples_per_epoch, test.len());
        Ok(Self {
            robot_plan,
            config,
            train,
            test,
            goals,
            homes,
            epoch_targets,
        })
    }

    /// Whether `body` is the config's model itself (a simulated body of `[body]`): then evaluation
    /// on the model is evaluation on the body. Anything else — a remote robot, a Python body, a
    /// simulated `[robot]` — is evaluated on the body.
    pub fn is_model(&self, body: &dyn Body) -> bool {
        body.kinematics().is_some_and(|k| {
            std::ptr::addr_eq(
                k as *const dyn Kinematics,
                std::sync::Arc::as_ptr(&self.config.body.model),
            )
        })
    }

    /// `x_home = f(q_home)` of the first home.
    pub fn x_home(&self) -> &[f64] {
        &self.homes[0].x
    }

    /// The OARBF's normalisation: the box around the targets and every phase's home position
    /// widened by `oarbf.margin`; the joint limits, or with `oarbf.joint_margin` the box around the
    /// home postures widened by it (docs/design.md §6).
    pub fn oarbf_normaliser(&self, margin: f64, joint_margin: Option<f64>) -> Result<Normaliser, BuildError> {
        let points: Vec<&[f64]> = self
            .train
            .iter()
            .chain(self.test.iter())
            .chain(self.homes.iter().map(|h| h.x.as_slice()))
            .collect();
        let postures: Vec<&[f64]> = self.homes.iter().map(|h| h.q.as_slice()).collect();
        let limits = self.config.body.model.limits();
        Ok(Normaliser::around(&points, margin, limits, &postures, joint_margin)?)
    }

    /// The goal babbler of repetition `rep` with `seed`, for a body whose commands are clipped to
    /// `limits` (the config's model's, or a remote robot's).
    pub fn babbler(&self, seed: u64, rep: u64, limits: &JointLimits) -> Result<GoalBabbler, BuildError> {
        let cfg = &self.config;
        let mut b = GoalBabbler::builder(limits.clone(), self.homes[0].clone(), self.goals.clone())
            .llm(cfg.llm)
            .explore(cfg.explore)
            .joint_noise(cfg.joint_noise.clone())
            .selector(cfg.selector)
            .home_as_goal(cfg.home_goal)
            .replay(cfg.replay_passes)
            .samples_per_epoch(cfg.samples_per_epoch)
            .plausible_distance(cfg.plausible_distance)
            .scale(cfg.scale)
            .guard(cfg.guard)
            .seed(seed)
            .repetition(rep);
        let mut start = 0;
        for (k, (ph, home)) in cfg.phases.iter().zip(&self.homes).enumerate() {
            if k > 0 {
                b = b.phase_with(goalbabble::Phase {
                    start_epoch: start,
                    home: home.clone(),
                    restart_llm: ph.restart_llm,
                    restart_selector: ph.restart_selector,
                });
            }
            start += ph.epochs;
        }
        if let Some(mem) = cfg.memory {
            b = b.memory(mem);
        }
        if cfg.start == crate::config::Start::Model {
            let model = cfg.body.model.as_ref();
            b = b.start_from(goalbabble::learner::llm_from_model(
                cfg.llm,
                model,
                &self.homes[0],
                &self.goals,
            )?);
        }
        if let Some(o) = &cfg.oarbf {
            b = b.oarbf(OarbfSetup {
                params: o.params,
                normaliser: self.oarbf_normaliser(o.margin, o.joint_margin)?,
            });
        }
        b.build()
    }
}
