//! The split-brain experiment of section III-C, driven by a [`Scenario`].
//!
//! One trial:
//! 1. *Set-target mode*: the arm moves to a random safe pose (uniform in the sampler's joint
//!    ranges, lamp inside the workspace); the cameras see the lamp: `u_target`. The true lamp
//!    position there is kept for measurement only. The arm goes back to its rest pose
//!    (`return_to_rest`).
//! 2. *Retrieve mode*: the coarse move `θ0 = learner(u_target)` (16), observe `v0`; the fine move
//!    (18), observe `v1`; optionally more fine moves; then the learning step (3)-(10) /
//!    (12)-(14) with `u_target, θ0, v0, θ1, v1`. Nothing but camera data passes from set-target
//!    to retrieve mode.
//! 3. *Measurement* (section III-D): the true Euclidean distance between the lamp at the target
//!    and after each move, from the rig's truth, never from the cameras.
//!
//! Trials whose target is not seen, or whose command the safety check rejects, are recorded with
//! their reason and do not learn (the paper counts them, Fig. 8).

mod observer;
pub mod oracle;
pub mod output;

pub use observer::{NoObserver, OnTrial, TrialObserver};

use crate::camera::StereoCameras;
use crate::learn::{self, Learner, TrialData};
use crate::rig::{Rig, RigError, move_to};
use crate::robot::{ArmModel, Joints, rest_pose};
use crate::safety::{SafetyChecker, TargetSampler};
use crate::scenario::{Event, RigKind, Scenario};
use crate::sim::{KinematicArm, RapierArm};
use nalgebra::{Isometry3, Point3, Vector2, Vector3, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

pub use output::{MovePose, RunSummary, Stage, TrialRecord};

/// The paper's moving-average constant (footnote 1 of section IV-A-3).
pub const ALPHA: f64 = 0.03;

/// Independent random streams derived from the scenario seed, so that the target sequence is
/// the same for the learner and the oracle, whatever else draws random numbers.
#[derive(Debug, Clone, Copy)]
pub enum Stream {
    Targets = 1,
    Cameras = 2,
    Learner = 3,
}

/// The seed of one stream (SplitMix64 of the scenario seed and the stream number).
pub fn stream_seed(seed: u64, stream: Stream) -> u64 {
    let mut z = seed ^ ((stream as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// What drives the arm in retrieve mode.
pub trait Controller {
    /// The coarse move for a seen target.
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        rig: &dyn Rig,
        cams: &StereoCameras,
    ) -> Result<Joints, String>;
    /// The next fine move from the previous command and where the lamp was seen after it.
    fn fine(
        &mut self,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        rig: &dyn Rig,
        cams: &StereoCameras,
    ) -> Result<Joints, String>;
    /// The learning step with the trial's data (the oracle does not learn).
    fn learn(&mut self, trial: &TrialData) -> Result<Option<learn::LearnOutcome>, String>;
    /// Called for a trial that failed before learning (drops per-trial state).
    fn abandon(&mut self) {}
    /// The learner behind this controller, if it is one (for snapshots and the saved state).
    fn learner(&self) -> Option<&dyn Learner> {
        None
    }
}

/// The learner as a controller.
pub struct LearnerController {
    pub net: Box<dyn Learner>,
    recall: Option<learn::Recall>,
}

impl LearnerController {
    pub fn new(net: Box<dyn Learner>) -> Self {
        LearnerController { net, recall: None }
    }
}

impl Controller for LearnerController {
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, String> {
        let recall = self.net.recall(u_target).map_err(|e| e.to_string())?;
        let theta0 = self.net.coarse(&recall);
        self.recall = Some(recall);
        Ok(theta0)
    }
    fn fine(
        &mut self,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, String> {
        let recall = self
            .recall
            .as_ref()
            .ok_or("fine move without a coarse move")?;
        self.net
            .fine(recall, theta_prev, v_prev)
            .map_err(|e| e.to_string())
    }
    fn learn(&mut self, trial: &TrialData) -> Result<Option<learn::LearnOutcome>, String> {
        let recall = self
            .recall
            .take()
            .ok_or("learning step without a coarse move")?;
        self.net
            .learn(&recall, trial)
            .map(Some)
            .map_err(|e| e.to_string())
    }
    fn abandon(&mut self) {
        self.recall = None;
    }
    fn learner(&self) -> Option<&dyn Learner> {
        Some(self.net.as_ref())
    }
}

/// Build the rig a scenario asks for, at the rest pose.
pub fn build_rig(scn: &Scenario) -> anyhow::Result<Box<dyn Rig>> {
    build_rig_with_model(scn, ArmModel::puma562()?)
}

/// Build the rig a scenario asks for around an arm model of one's own (another URDF), at the
/// rest pose.
pub fn build_rig_with_model(scn: &Scenario, model: ArmModel) -> anyhow::Result<Box<dyn Rig>> {
    let safety = SafetyChecker::new(scn.safety.clone());
    Ok(match scn.rig {
        RigKind::Kinematic => Box::new(KinematicArm::new(model, safety, scn.motion, rest_pose())?),
        RigKind::Rapier => Box::new(RapierArm::new(
            model,
            safety,
            scn.motion,
            scn.servo,
            rest_pose(),
        )?),
        RigKind::Hardware => Box::new(
            crate::hardware::HardwareRig::connect(model, safety, scn.motion, &scn.hardware)
                .map_err(|e| {
                    anyhow::anyhow!(
                        "connecting to the controller at {}: {e}",
                        scn.hardware.controller
                    )
                })?,
        ),
    })
}

/// The time-dependent disturbances at one trial, from the scenario's events.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Disturbances {
    /// Encoder offsets (rad) of joints 1-3.
    pub encoder_offset: Vector3<f64>,
    /// Per camera: rotation (rad, axis-angle in the camera frame), translation (m, camera frame:
    /// x right, y down, z forward), focal scale.
    pub camera_drift: [(Vector3<f64>, Vector3<f64>, f64); 2],
    pub noise_sigma: Option<f64>,
    pub dimming: f64,
    pub reflexes: Vec<(usize, [f64; 2], f64)>,
}

fn active(t: usize, from: usize, to: Option<usize>) -> bool {
    t >= from && to.is_none_or(|to| t <= to)
}

fn ramp(t: usize, from: usize, to: usize) -> f64 {
    if t < from {
        0.0
    } else if t >= to || to == from {
        1.0
    } else {
        (t - from) as f64 / (to - from) as f64
    }
}

impl Disturbances {
    /// The disturbances in force at trial `t` (1-based).
    pub fn at(events: &[Event], t: usize) -> Self {
        let mut d = Disturbances {
            camera_drift: [
                (Vector3::zeros(), Vector3::zeros(), 1.0),
                (Vector3::zeros(), Vector3::zeros(), 1.0),
            ],
            dimming: 1.0,
            ..Default::default()
        };
        for ev in events {
            match ev {
                Event::Segment { .. } => {}
                Event::CameraDrift {
                    camera,
                    from_trial,
                    to_trial,
                    rotation_deg,
                    translation_mm,
                    focal_scale,
                } => {
                    let f = ramp(t, *from_trial, *to_trial);
                    let c = &mut d.camera_drift[*camera];
                    c.0 += Vector3::from(*rotation_deg).map(f64::to_radians) * f;
                    c.1 += Vector3::from(*translation_mm) * 1e-3 * f;
                    c.2 *= 1.0 + (focal_scale - 1.0) * f;
                }
                Event::EncoderDrift {
                    joint,
                    from_trial,
                    to_trial,
                    offset_deg,
                } => {
                    d.encoder_offset[joint - 1] +=
                        offset_deg.to_radians() * ramp(t, *from_trial, *to_trial);
                }
                Event::Noise {
                    from_trial,
                    to_trial,
                    sigma,
                } => {
                    if active(t, *from_trial, *to_trial) {
                        d.noise_sigma = Some(*sigma);
                    }
                }
                Event::Reflex {
                    camera,
                    from_trial,
                    to_trial,
                    pixel,
                    intensity,
                } => {
                    if active(t, *from_trial, *to_trial) {
                        d.reflexes.push((*camera, *pixel, *intensity));
                    }
                }
                Event::Dimming {
                    from_trial,
                    to_trial,
                    factor,
                } => {
                    if active(t, *from_trial, *to_trial) {
                        d.dimming *= factor;
                    }
                }
            }
        }
        d
    }

    /// Put these disturbances into the cameras.
    pub fn apply(&self, cams: &mut StereoCameras, nominal_sigma: f64) -> Result<(), String> {
        for k in 0..2 {
            let (rot, trans, focal) = self.camera_drift[k];
            let offset = Isometry3::new(trans, rot);
            cams.set_camera_pose_offset(k, offset)?;
            cams.set_focal_scale(k, focal)?;
        }
        cams.set_noise_sigma(self.noise_sigma.unwrap_or(nominal_sigma))?;
        cams.set_lamp_dimming(self.dimming)?;
        cams.clear_reflexes();
        for (k, px, i) in &self.reflexes {
            cams.add_reflex(*k, Vector2::new(px[0], px[1]), *i)?;
        }
        Ok(())
    }
}

/// Observe the lamp with both cameras where the arm is now.
pub fn observe(
    rig: &mut dyn Rig,
    cams: &StereoCameras,
    rng: &mut ChaCha8Rng,
) -> Result<Vector4<f64>, String> {
    let q = rig.encoders().map_err(|e| e.to_string())?;
    let lamp = rig.lamp_truth().map_err(|e| e.to_string())?;
    cams.observe(rig.model(), &q, &lamp, rng)
        .map_err(|e| e.to_string())
}

/// Failure reasons, as written in the `status` column.
fn rig_status(stage: &str, e: &RigError) -> String {
    match e {
        RigError::Rejected(r) => match (&r.zone, &r.link) {
            (Some(z), _) => format!("{stage}_rejected_{z}"),
            _ => format!("{stage}_rejected_limits"),
        },
        RigError::Timeout { .. } => format!("{stage}_timeout"),
        RigError::Watchdog(_) => format!("{stage}_watchdog"),
        _ => format!("{stage}_fault"),
    }
}

/// What a run is told from outside.
pub struct RunControl<'a> {
    /// Set (e.g. by Ctrl-C) to stop after the current trial; the files stay valid.
    pub stop: &'a AtomicBool,
    /// Watch the run (the progress display, the Rerun visualisation), in this order; they only
    /// read the state they are shown.
    pub observers: Vec<&'a mut dyn TrialObserver>,
}

impl<'a> RunControl<'a> {
    /// A run that stops when `stop` is set, watched by nobody.
    pub fn new(stop: &'a AtomicBool) -> Self {
        RunControl {
            stop,
            observers: Vec::new(),
        }
    }

    /// One more observer.
    pub fn observe(mut self, observer: &'a mut dyn TrialObserver) -> Self {
        self.observers.push(observer);
        self
    }
}

/// Run one scenario (no sweep) with the learner, writing results into `out`.
pub fn run(scn: &Scenario, out: &Path, control: RunControl) -> anyhow::Result<RunSummary> {
    let net = learn::build(&scn.learner, stream_seed(scn.seed, Stream::Learner))?;
    let mut ctrl = LearnerController::new(net);
    run_with(scn, out, &mut ctrl, control)
}

/// The outcome of one run of a scenario: its sweep label (empty for a single run), the
/// learner's summary and, when the scenario asks for it, the oracle's on the same targets.
pub type RunOutcome = (String, RunSummary, Option<RunSummary>);

/// Run one scenario (no sweep) with the learner into `dir`, then, if `scn.oracle`, the oracle
/// baseline on the same targets into `dir/oracle`. `oracle_progress` reports the oracle's trials.
pub fn run_with_oracle<'a>(
    scn: &Scenario,
    dir: &Path,
    control: RunControl<'a>,
    oracle_observers: Vec<&'a mut dyn TrialObserver>,
) -> anyhow::Result<(RunSummary, Option<RunSummary>)> {
    let stop = control.stop;
    let summary = run(scn, dir, control)?;
    let oracle = if scn.oracle {
        let mut ctrl = oracle::Oracle::new();
        let control = RunControl {
            stop,
            observers: oracle_observers,
        };
        Some(run_with(scn, &dir.join("oracle"), &mut ctrl, control)?)
    } else {
        None
    };
    Ok((summary, oracle))
}

/// The combined table of a scenario's runs (`sweep.csv`, and what `visuomotor run` prints): one
/// row per run with the final moving averages (mm), failures, recovery trials of the geometry
/// events and the oracle's fine-move-1 error.
pub fn results_table(outcomes: &[RunOutcome], fine_moves: usize) -> String {
    let mut table = String::from(
        "run,seed,trials_done,ok,failed,coarse_mm,fine1_mm,final_fine_mm,recovery_trials,oracle_fine1_mm\n",
    );
    let mm = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_default();
    for (label, s, o) in outcomes {
        let fe = |k: &str| mm(s.final_error_mm.get(k).copied().flatten());
        let rec = s
            .events
            .iter()
            .filter_map(|e| e.recovery_trials)
            .map(|r| r.to_string())
            .collect::<Vec<_>>()
            .join(";");
        let of = mm(o
            .as_ref()
            .and_then(|o| o.final_error_mm.get("fine1").copied().flatten()));
        table += &format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            if label.is_empty() { &s.scenario } else { label },
            s.seed,
            s.trials_done,
            s.ok_trials,
            s.failed.values().sum::<usize>(),
            fe("coarse"),
            fe("fine1"),
            fe(&format!("fine{fine_moves}")),
            rec,
            of
        );
    }
    table
}

/// Run one scenario with any controller.
pub fn run_with(
    scn: &Scenario,
    out: &Path,
    ctrl: &mut dyn Controller,
    mut control: RunControl,
) -> anyhow::Result<RunSummary> {
    let wall = std::time::Instant::now();
    let mut writer = output::ResultsWriter::create(out, scn)?;
    let mut rig = build_rig(scn)?;
    let mut cams =
        StereoCameras::new(scn.cameras.clone()).map_err(|e| anyhow::anyhow!("cameras: {e}"))?;
    let nominal_sigma = scn.cameras.noise.sigma;
    let mut applied: Option<Disturbances> = None;
    let mut sampler = TargetSampler::new(scn.sampler, stream_seed(scn.seed, Stream::Targets));
    let mut cam_rng = ChaCha8Rng::seed_from_u64(stream_seed(scn.seed, Stream::Cameras));
    let rest = rest_pose();
    let mut averages = output::Averages::new(scn.fine_moves);
    for obs in control.observers.iter_mut() {
        obs.on_start(scn, rig.as_ref(), &cams, ctrl.learner());
    }

    for t in 1..=scn.trials {
        if control.stop.load(Ordering::Relaxed) {
            writer.interrupted = true;
            break;
        }
        // Events due before this trial.
        for ev in &scn.events {
            if let Event::Segment {
                at_trial,
                segment,
                delta_mm,
            } = ev
                && *at_trial == t
            {
                rig.change_segment(*segment, delta_mm * 1e-3)?;
                writer.event(t, &format!("segment {segment:?} {delta_mm:+} mm"), true);
                for obs in control.observers.iter_mut() {
                    obs.on_event(t, &format!("segment {segment:?} {delta_mm:+} mm"));
                }
            }
        }
        let dist = Disturbances::at(&scn.events, t);
        // The cameras change only when the disturbances do (most trials have none).
        if applied.as_ref() != Some(&dist) {
            dist.apply(&mut cams, nominal_sigma)
                .map_err(|e| anyhow::anyhow!("trial {t}: camera disturbance: {e}"))?;
        }
        let offset = dist.encoder_offset;
        applied = Some(dist);

        let mut rec = TrialRecord::new(t, scn.fine_moves);
        let result = trial(
            rig.as_mut(),
            &mut cams,
            &mut sampler,
            &mut cam_rng,
            ctrl,
            scn,
            &rest,
            &offset,
            &mut rec,
        );
        if let Err(status) = result {
            ctrl.abandon();
            rec.status = status;
        }
        averages.push(&rec);
        writer.trial(&rec, &averages)?;
        if let Some(net) = ctrl.learner()
            && scn.snapshots.contains(&t)
        {
            writer.snapshot(t, net)?;
        }
        for obs in control.observers.iter_mut() {
            obs.on_trial(&rec, &averages, rig.as_ref(), &cams, ctrl.learner());
        }
        if t % 100 == 0 {
            writer.summary(&averages, rig.elapsed(), wall.elapsed().as_secs_f64())?;
        }
    }
    if let Some(net) = ctrl.learner() {
        writer.learner_state(net)?;
    }
    for obs in control.observers.iter_mut() {
        obs.on_finish(&averages);
    }
    let summary = writer.summary(&averages, rig.elapsed(), wall.elapsed().as_secs_f64())?;
    Ok(summary)
}

/// Back to the rest pose. When the straight path is refused (the arm ended a trial inside the
/// clearance above a zone, and the path to rest first comes closer still), retreat through a
/// via-point first: the current pose with the shoulder or the elbow at its rest angle, or the
/// shoulder raised 10 or 20 degrees.
pub fn go_to_rest(rig: &mut dyn Rig, rest: &Joints) -> Result<(), RigError> {
    let first = match move_to(rig, rest) {
        Ok(_) => return Ok(()),
        Err(e @ RigError::Rejected(_)) => e,
        Err(e) => return Err(e),
    };
    let limits = rig.motion_limits();
    for _ in 0..3 {
        let q = rig.encoders()?;
        let d = 10f64.to_radians();
        let vias = [
            Joints::new(q[0], rest[1], q[2]),
            Joints::new(q[0], q[1], rest[2]),
            Joints::new(q[0], q[1] + d, q[2]),
            Joints::new(q[0], q[1] + 2.0 * d, q[2]),
            Joints::new(q[0], q[1], q[2] + d),
            Joints::new(q[0], q[1], q[2] - d),
        ];
        let Some(via) = vias
            .iter()
            .find(|v| rig.safety().check(rig.model(), &q, v, &limits).is_ok())
        else {
            break;
        };
        move_to(rig, via)?;
        if move_to(rig, rest).is_ok() {
            return Ok(());
        }
    }
    Err(first)
}

/// One trial; `Err(status)` for a failed one (the record holds what was measured before).
#[allow(clippy::too_many_arguments)]
fn trial(
    rig: &mut dyn Rig,
    cams: &mut StereoCameras,
    sampler: &mut TargetSampler,
    cam_rng: &mut ChaCha8Rng,
    ctrl: &mut dyn Controller,
    scn: &Scenario,
    rest: &Joints,
    offset: &Vector3<f64>,
    rec: &mut TrialRecord,
) -> Result<(), String> {
    // Set-target mode. The target pose is drawn independently of where the arm is, so the
    // learner and the oracle see the same targets. If the straight joint-space path from where
    // the last trial ended to the target is unsafe (e.g. the arm ended just above the table),
    // the arm first goes back to its rest pose; targets whose path from the rest pose is unsafe
    // too are drawn again.
    let mut target_q = sampler
        .sample(rig.model(), rig.safety())
        .map_err(|e| format!("sampler_failed: {e}"))?;
    let limits = rig.motion_limits();
    let here = rig.encoders().map_err(|e| e.to_string())?;
    // The accepted check is the motion that is executed: each path is checked once.
    let motion = match rig.safety().check(rig.model(), &here, &target_q, &limits) {
        Ok(m) => m,
        Err(_) => {
            go_to_rest(rig, rest).map_err(|e| {
                rec.detail = e.to_string();
                rig_status("rest", &e)
            })?;
            let here = rig.encoders().map_err(|e| e.to_string())?;
            let mut redraws = 0;
            loop {
                if let Ok(m) = rig.safety().check(rig.model(), &here, &target_q, &limits) {
                    break m;
                }
                redraws += 1;
                if redraws > 1000 {
                    return Err("sampler_failed".into());
                }
                target_q = sampler
                    .sample(rig.model(), rig.safety())
                    .map_err(|e| format!("sampler_failed: {e}"))?;
            }
        }
    };
    let at_target = rig.execute(&motion).map_err(|e| {
        rec.detail = e.to_string();
        rig_status("target", &e)
    })?;
    let p_target = rig.lamp_truth().map_err(|e| e.to_string())?;
    rec.target = Some(p_target);
    rec.moves.push(MovePose {
        stage: Stage::Target,
        joints: at_target.joints,
        lamp: p_target,
    });
    let u_target = observe(rig, cams, cam_rng).map_err(|e| {
        rec.detail = e;
        "target_not_seen".to_string()
    })?;
    rec.u_target = Some(u_target);
    if scn.return_to_rest {
        go_to_rest(rig, rest).map_err(|e| {
            rec.detail = e.to_string();
            rig_status("rest", &e)
        })?;
    }

    // Retrieve mode: only u_target crosses over.
    // A command q (encoder units) puts the arm at q - offset (encoder drift).
    let command = |rig: &mut dyn Rig,
                   q: &Joints,
                   stage: &str,
                   rec: &mut TrialRecord|
     -> Result<Joints, String> {
        move_to(rig, &(q - offset)).map(|r| r.joints).map_err(|e| {
            rec.detail = e.to_string();
            rig_status(stage, &e)
        })
    };
    let theta0 = ctrl.coarse(&u_target, rig, cams).map_err(|e| {
        rec.detail = e;
        "coarse_output_invalid".to_string()
    })?;
    let joints = command(rig, &theta0, "coarse", rec)?;
    let lamp = rig.lamp_truth().map_err(|e| e.to_string())?;
    rec.moves.push(MovePose {
        stage: Stage::Coarse,
        joints,
        lamp,
    });
    rec.coarse_mm = Some((lamp - p_target).norm() * 1e3);
    let v0 = observe(rig, cams, cam_rng).map_err(|e| {
        rec.detail = e;
        "coarse_not_seen".to_string()
    })?;

    let mut theta_prev = theta0;
    let mut v_prev = v0;
    let mut first: Option<(Joints, Vector4<f64>)> = None;
    for n in 1..=scn.fine_moves {
        let theta_n = ctrl.fine(&theta_prev, &v_prev, rig, cams).map_err(|e| {
            rec.detail = e;
            "fine_output_invalid".to_string()
        })?;
        let stage = format!("fine{n}");
        let joints = match command(rig, &theta_n, &stage, rec) {
            Ok(joints) => joints,
            Err(s) if first.is_none() => return Err(s),
            Err(s) => {
                // Later fine moves are for measurement only; the trial still learns.
                rec.note = Some(s);
                break;
            }
        };
        let lamp = rig.lamp_truth().map_err(|e| e.to_string())?;
        rec.moves.push(MovePose {
            stage: Stage::Fine(n),
            joints,
            lamp,
        });
        rec.fine_mm[n - 1] = Some((lamp - p_target).norm() * 1e3);
        let v_n = match observe(rig, cams, cam_rng) {
            Ok(v) => v,
            Err(e) if first.is_some() => {
                rec.note = Some(format!("fine{n}_not_seen"));
                rec.detail = e;
                break;
            }
            Err(e) => {
                rec.detail = e;
                return Err("fine1_not_seen".into());
            }
        };
        if first.is_none() {
            first = Some((theta_n, v_n));
        }
        theta_prev = theta_n;
        v_prev = v_n;
    }
    let (theta1, v1) = first.expect("at least one fine move");
    let outcome = ctrl
        .learn(&TrialData {
            theta0,
            v0,
            theta1,
            v1,
        })
        .map_err(|e| {
            rec.detail = e;
            "learn_failed".to_string()
        })?;
    if let Some(o) = outcome {
        rec.dv_px = Some(o.dv_norm);
        rec.jacobian_skipped = matches!(o.jacobian, learn::JacobianUpdate::SkippedSmallDv);
    }
    rec.status = "ok".into();
    Ok(())
}

/// The true lamp position of the target, for tests: forward kinematics of `q`.
pub fn lamp_at(model: &ArmModel, q: &Joints) -> Point3<f64> {
    model.lamp_position(q)
}
