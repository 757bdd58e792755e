//! [`Session`]: the rig step by step, for a loop of one's own (the Python package's `Rig` and
//! its Gymnasium environment). It is built as a run builds its pass: the scenario's rig at the
//! rest pose, its cameras, the target sampler and the camera-noise stream seeded from the seed
//! (the run's streams, [`stream_seed`]); set-target mode is the trial loop's own code
//! (`trial.rs`), the scenario's events are put into the rig and the cameras as a pass puts them
//! (`run/pass.rs`: segment changes once, [`Disturbances`] into the cameras, the encoder offset
//! on every command).
//!
//! What the caller is given is what the split brain allows: `u_target` and where the cameras
//! see the lamp after each move (pixels), the joint readings in command units. What it must not
//! use for control, the true lamp and target positions and the true error, is in
//! [`Session::truth`] (the simulator's truth; on the hardware rig the arm model's forward
//! kinematics at the encoder readings, not a measurement).

use super::disturbance::Disturbances;
use super::error::ExperimentError;
use super::observe::observe;
use super::oracle::Oracle;
use super::output::{TrialRecord, TrialStatus};
use super::rest::go_to_rest;
use super::rig_factory::build_rig;
use super::stream::{Stream, stream_seed};
use super::trial::TrialContext;
use crate::camera::{Frame, StereoCameras};
use crate::rig::{Rig, RigError, move_to};
use crate::robot::{Joints, rest_pose};
use crate::safety::{Rejection, TargetSampler};
use crate::scenario::{Event, Now, ResolvedScenario};
use nalgebra::{Point3, Vector3, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Why a step of a [`Session`] did not go through.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// Set-target mode: the cameras did not see the lamp at the target (the detector's reason).
    #[error("target not seen: {0}")]
    TargetNotSeen(String),
    /// The safety check refused the motion; nothing moved.
    #[error("motion refused: {}", .0.reason)]
    Refused(Rejection),
    /// Set-target mode failed otherwise (no safe target, the rig failed): the trial status it
    /// would have in `trials.csv` and the detail.
    #[error("set-target mode failed ({status}): {detail}")]
    SetTarget { status: TrialStatus, detail: String },
    /// The rig failed.
    #[error(transparent)]
    Rig(RigError),
    /// The scenario's events could not be put into the rig or the cameras.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
}

impl From<RigError> for SessionError {
    fn from(e: RigError) -> Self {
        match e {
            RigError::Rejected(r) => SessionError::Refused(r),
            e => SessionError::Rig(e),
        }
    }
}

/// Where a move of [`Session::move_to`] left the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Moved {
    /// The joint readings after the move, in command units (encoder drift included).
    pub joints: Joints,
    /// Where the cameras saw the lamp (pixels, `u1..u4`); `None` if they did not see it.
    pub v: Option<Vector4<f64>>,
    /// Why they did not (the detector's reason), when `v` is `None`.
    pub not_seen: Option<String>,
}

/// What a policy must not see: the simulator's truth (on the hardware rig, the arm model's
/// forward kinematics at the encoder readings).
#[derive(Debug, Clone, PartialEq)]
pub struct SessionTruth {
    /// The lamp's true position now (m, base frame).
    pub lamp: Point3<f64>,
    /// The true lamp position at the last target of set-target mode (m), if there was one.
    pub target: Option<Point3<f64>>,
    /// `|lamp - target|` (mm), as `trials.csv` measures it.
    pub error_mm: Option<f64>,
    /// The joint angles where the arm truly is (rad, without the encoder offset).
    pub joints: Joints,
    /// The encoder offset in force (rad, joints 1-3).
    pub encoder_offset: Vector3<f64>,
}

/// The rig, its cameras and its random streams, driven one step at a time (see the file's
/// documentation).
pub struct Session {
    scn: ResolvedScenario,
    rig: Box<dyn Rig>,
    cams: StereoCameras,
    nominal_sigma: f64,
    applied: Option<Disturbances>,
    sampler: TargetSampler,
    cam_rng: ChaCha8Rng,
    /// The noise of [`Session::images`], a stream apart so that looking at the images changes
    /// no observation.
    image_rng: ChaCha8Rng,
    rest: Joints,
    offset: Vector3<f64>,
    fired: Vec<bool>,
    target: Option<Point3<f64>>,
    /// Set-target modes run so far (the trial numbers of their records).
    targets: usize,
}

impl Session {
    /// The scenario's rig at rest, its cameras (no disturbance yet: [`Session::apply_events`]),
    /// the target and camera streams of `seed` (default: the scenario's).
    pub fn new(scn: &ResolvedScenario, seed: Option<u64>) -> Result<Self, ExperimentError> {
        let rig = build_rig(scn)?;
        let cams = StereoCameras::new(scn.cameras.clone()).map_err(ExperimentError::Cameras)?;
        let seed = seed.unwrap_or(scn.seed);
        let mut s = Session {
            nominal_sigma: scn.cameras.noise.sigma,
            scn: scn.clone(),
            rig,
            cams,
            applied: None,
            sampler: TargetSampler::new(scn.sampler, 0),
            cam_rng: ChaCha8Rng::seed_from_u64(0),
            image_rng: ChaCha8Rng::seed_from_u64(0),
            rest: rest_pose(),
            offset: Vector3::zeros(),
            fired: vec![false; scn.events.len()],
            target: None,
            targets: 0,
        };
        s.reseed(seed);
        Ok(s)
    }

    /// New target and camera-noise streams from `seed`, as a run of that seed draws them; the
    /// arm, the geometry and the events that fired stay.
    pub fn reseed(&mut self, seed: u64) {
        self.sampler = TargetSampler::new(self.scn.sampler, stream_seed(seed, Stream::Targets));
        self.cam_rng = ChaCha8Rng::seed_from_u64(stream_seed(seed, Stream::Cameras));
        let mut image_rng = self.cam_rng.clone();
        image_rng.set_stream(1);
        self.image_rng = image_rng;
    }

    /// The scenario it runs.
    pub fn scenario(&self) -> &ResolvedScenario {
        &self.scn
    }

    /// The rig (read only).
    pub fn rig(&self) -> &dyn Rig {
        self.rig.as_ref()
    }

    /// The cameras, with the disturbances in force.
    pub fn cameras(&self) -> &StereoCameras {
        &self.cams
    }

    /// The scenario's events in force before the trial at `now`, as a pass applies them: the
    /// segment changes due and not yet made (each once), then the disturbances into the
    /// cameras and the encoder offset for the commands. Returns the segment changes made now,
    /// described as `trials.csv`'s events are.
    pub fn apply_events(&mut self, now: Now) -> Result<Vec<String>, ExperimentError> {
        let mut made = Vec::new();
        for (i, ev) in self.scn.events.iter().enumerate() {
            if let Event::Segment {
                segment, delta_mm, ..
            } = ev
                && !self.fired[i]
                && ev.when().reached(now)
            {
                self.fired[i] = true;
                self.rig.change_segment(*segment, delta_mm * 1e-3)?;
                made.push(format!("segment {segment:?} {delta_mm:+} mm"));
            }
        }
        let dist = Disturbances::at(&self.scn.events, now);
        if self.applied.as_ref() != Some(&dist) {
            dist.apply(&mut self.cams, self.nominal_sigma)
                .map_err(|source| ExperimentError::Disturbance {
                    trial: now.trial,
                    source,
                })?;
        }
        self.offset = dist.encoder_offset;
        self.applied = Some(dist);
        Ok(made)
    }

    /// The disturbances in force (`None` before the first [`Session::apply_events`]).
    pub fn disturbances(&self) -> Option<&Disturbances> {
        self.applied.as_ref()
    }

    /// Set-target mode, the trial loop's own: the arm to a random safe target pose, what the
    /// cameras see of the lamp there (`u_target`, pixels), then back to rest if the scenario
    /// says so. The true target position goes into [`Session::truth`].
    pub fn set_target(&mut self) -> Result<Vector4<f64>, SessionError> {
        self.targets += 1;
        self.target = None;
        let mut rec = TrialRecord::new(self.targets, self.scn.fine_moves);
        let mut nobody = Oracle::new();
        let got = TrialContext {
            rig: self.rig.as_mut(),
            cams: &self.cams,
            sampler: &mut self.sampler,
            cam_rng: &mut self.cam_rng,
            policy: &mut nobody,
            scn: &self.scn,
            rest: &self.rest,
            offset: &self.offset,
            fixed_target: None,
        }
        .set_target(&mut rec);
        self.target = rec.target;
        match got {
            Ok((_, u_target)) => Ok(u_target),
            Err(failed) if failed.0 == TrialStatus::TargetNotSeen => {
                Err(SessionError::TargetNotSeen(rec.detail))
            }
            Err(failed) => Err(SessionError::SetTarget {
                status: failed.0,
                detail: rec.detail,
            }),
        }
    }

    /// Command `theta` (rad, joints 1-3, command units: the arm goes to `theta` minus the
    /// encoder offset, as in a trial): the whole motion is checked against the safety zones
    /// and the limits first (a refusal moves nothing: [`SessionError::Refused`]), then made,
    /// then the cameras look.
    pub fn move_to(&mut self, theta: &Joints) -> Result<Moved, SessionError> {
        let report = move_to(self.rig.as_mut(), &(theta - self.offset))?;
        let seen = self.look()?;
        Ok(Moved {
            joints: report.joints + self.offset,
            v: seen.as_ref().ok().copied(),
            not_seen: seen.err(),
        })
    }

    /// Where the cameras see the lamp where the arm is now, without moving (`None`, with the
    /// detector's reason, when they do not); draws from the camera-noise stream as the look
    /// after a move does.
    pub fn look(&mut self) -> Result<Result<Vector4<f64>, String>, RigError> {
        match observe(self.rig.as_mut(), &self.cams, &mut self.cam_rng) {
            Ok(v) => Ok(Ok(v)),
            Err(super::error::ObserveError::Rig(e)) => Err(e),
            Err(e) => Ok(Err(e.to_string())),
        }
    }

    /// The joint readings (rad), in command units (encoder drift included).
    pub fn joints(&mut self) -> Result<Joints, RigError> {
        Ok(self.rig.encoders()? + self.offset)
    }

    /// Back to the rest pose, the way a trial goes there (via a retreat if the straight path
    /// is refused).
    pub fn rest(&mut self) -> Result<(), RigError> {
        go_to_rest(self.rig.as_mut(), &self.rest)
    }

    /// Both cameras' whole frames where the arm is now (lamp on, with the disturbances and the
    /// noise; the noise from a stream of its own, so that no observation changes).
    pub fn images(&mut self) -> Result<[Frame; 2], RigError> {
        let q = self.rig.encoders()?;
        let lamp = self.rig.lamp_truth()?;
        let model = self.rig.model();
        let rng = &mut self.image_rng;
        Ok([0, 1].map(|k| self.cams.render_full(k, model, &q, &lamp, true, rng)))
    }

    /// What a policy must not see (see [`SessionTruth`]).
    pub fn truth(&mut self) -> Result<SessionTruth, RigError> {
        let lamp = self.rig.lamp_truth()?;
        let joints = self.rig.encoders()?;
        Ok(SessionTruth {
            lamp,
            target: self.target,
            error_mm: self.target.map(|t| (lamp - t).norm() * 1e3),
            joints,
            encoder_offset: self.offset,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{OnTrial, Run};
    use crate::scenario::{RigKind, Scenario};

    fn kinematic(trials: usize) -> ResolvedScenario {
        let mut s = Scenario::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/fig7-neural-gas.toml"
        ))
        .expect("the Fig. 7 scenario");
        s.rig = RigKind::Kinematic;
        s.trials = trials;
        s.evaluation = None;
        s.oracle = false;
        s.resolve()
    }

    /// Built as a run builds its pass: the first set-target modes see what a run's first
    /// trials see (the same targets, the same camera noise), and their true targets are the
    /// run's.
    #[test]
    fn set_target_sees_what_a_runs_trials_see() {
        let scn = kinematic(3);
        let dir = std::env::temp_dir().join(format!("visuomotor-session-{}", std::process::id()));
        let mut seen = Vec::new();
        {
            let mut watch =
                OnTrial(|rec: &TrialRecord, _: &_| seen.push((rec.u_target, rec.target)));
            Run::new(&scn)
                .out(&dir)
                .observe(&mut watch)
                .start()
                .unwrap();
        }
        let _ = std::fs::remove_dir_all(&dir);
        let mut s = Session::new(&scn, None).unwrap();
        // Trial 1 of the run: set-target mode alone draws its camera noise before the moves.
        let u = s.set_target().unwrap();
        assert_eq!(Some(u), seen[0].0);
        assert_eq!(s.truth().unwrap().target, seen[0].1);
    }

    /// A refused motion moves nothing and names the zone.
    #[test]
    fn a_refused_move_moves_nothing() {
        let mut s = Session::new(&kinematic(1), Some(3)).unwrap();
        let before = s.joints().unwrap();
        let into_table = Joints::new(
            105f64.to_radians(),
            194f64.to_radians(),
            -47f64.to_radians(),
        );
        match s.move_to(&into_table) {
            Err(SessionError::Refused(r)) => assert_eq!(r.zone.as_deref(), Some("table")),
            other => panic!("expected a refusal, got {other:?}"),
        }
        assert_eq!(s.joints().unwrap(), before);
    }
}
