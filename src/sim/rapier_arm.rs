//! The rapier3d multibody PUMA: loaded from the URDF as a fixed-base multibody with gravity;
//! joints 1-3 driven by position servos (force-based rapier joint motors with stiffness, damping
//! and the drives' torque limits, plus an integral term that carries the gravity load as a real
//! PUMA servo card's PID does); wrist joints 4-6 held rigid at the model's wrist angles. The
//! rigid end of the arm (links 3-6, gripper and lamp) is one rapier body ([`super::weld`]).
//!
//! A move sends the trajectory's setpoints every 20 ms control cycle (the RCCL cycle); the physics
//! steps at a finer rate in between. A move ends when the arm has settled — every joint within
//! `settle_tolerance` of the target and slower than `settle_speed` — or fails with
//! [`RigError::Timeout`].

use super::ServoConfig;
use super::weld::{self, CARRIER, Weld};
use crate::rig::{MoveReport, Rig, RigError, RigState, verify_fresh};
use crate::robot::trajectory::CONTROL_CYCLE;
use crate::robot::{
    ArmModel, GeometryChange, JOINT_NAMES, Joints, LAMP_LINK, LINK_NAMES, MotionLimits, RobotError,
    Segment,
};
use crate::safety::{CheckedMotion, SafetyChecker};
use nalgebra::{Isometry3, Point3};
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use std::path::Path;

/// The rapier multibody arm.
pub struct RapierArm {
    world: PhysicsWorld,
    /// Multibody handle (that of joint 2's link) to find the multibody.
    handle: MultibodyJointHandle,
    /// Multibody link ids of joints 1-3.
    joint_links: [usize; 3],
    /// Rigid-body handle of links 0-3 of [`LINK_NAMES`]; link 3 carries the rest.
    bodies: [RigidBodyHandle; CARRIER + 1],
    /// Links 4-6, gripper and lamp as part of link 3's body.
    weld: Weld,
    model: ArmModel,
    safety: SafetyChecker,
    limits: MotionLimits,
    servo: ServoConfig,
    /// Current position setpoint and integral offset of joints 1-3.
    setpoint: Joints,
    integral: Joints,
    /// Encoder reading at the start of the last control cycle.
    last_q: Joints,
    lamp: bool,
    elapsed: f64,
    /// Joint angles after every physics step, while recording (see [`RapierArm::record_trace`]).
    trace: Option<Vec<Joints>>,
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    iso.cast::<f32>().into()
}

impl RapierArm {
    /// Load the arm from the model's URDF, place it at `start` (rad) and let it settle there.
    pub fn new(
        model: ArmModel,
        safety: SafetyChecker,
        limits: MotionLimits,
        servo: ServoConfig,
        start: Joints,
    ) -> Result<Self, RigError> {
        servo
            .validate()
            .map_err(|e| RigError::Fault(e.under("servo").to_string()))?;
        model.check_limits(&start).map_err(|e| {
            RigError::Rejected(crate::safety::Rejection::joint_limit(e.to_string(), 0.0))
        })?;
        let path = model.source().to_path_buf();
        let robot = read_urdf(&path)?;
        let weld = Weld::new(&robot, &model, &path)?;
        let cut = weld::cut(&robot);
        let mut urdf = load_urdf(&cut, &path);
        let names = ChainIndices::find(&urdf, &cut, &path)?;
        apply_changes(&mut urdf, &model, &names.joint_of_name);
        urdf.links[names.link_of_name[CARRIER]]
            .body
            .set_additional_mass_properties(weld.body().mass_properties(), false);
        let built = build_world(urdf, &servo, &names, &path)?;

        let mut arm = RapierArm {
            world: built.world,
            handle: built.handle,
            joint_links: built.joint_links,
            bodies: built.bodies,
            weld,
            model,
            safety,
            limits,
            servo,
            setpoint: start,
            integral: Joints::zeros(),
            last_q: start,
            lamp: true,
            elapsed: 0.0,
            trace: None,
        };
        arm.configure_motors();
        arm.teleport(&start);
        arm.settle(&start, servo.settle_timeout)?;
        arm.elapsed = 0.0;
        Ok(arm)
    }

    fn configure_motors(&mut self) {
        let s = self.servo;
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.handle)
            .expect("multibody");
        for k in 0..3 {
            let link = mb.link_mut(self.joint_links[k]).expect("link");
            let d = s.damping(k);
            link.joint
                .data
                .set_motor_model(JointAxis::AngX, MotorModel::ForceBased);
            link.joint
                .data
                .set_motor_max_force(JointAxis::AngX, s.max_torque[k] as f32);
            link.joint.data.set_motor_position(
                JointAxis::AngX,
                0.0,
                s.stiffness[k] as f32,
                d as f32,
            );
        }
    }

    /// Put the joints at `q` at rest, without simulating the motion (used at start-up).
    fn teleport(&mut self, q: &Joints) {
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.handle)
            .expect("multibody");
        mb.forward_kinematics(&self.world.bodies, true);
        let mut disp = vec![0.0f32; mb.ndofs()];
        for k in 0..3 {
            let link = mb.link(self.joint_links[k]).expect("link");
            disp[link.assembly_id()] = (q[k] - link.joint().coords()[3] as f64) as f32;
        }
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        self.setpoint = *q;
        self.last_q = *q;
    }

    /// Joint angles (rad) and speeds (rad/s) of joints 1-3.
    pub fn state(&self) -> (Joints, Joints) {
        let (mb, _) = self
            .world
            .multibody_joints
            .get(self.handle)
            .expect("multibody");
        let mut q = Joints::zeros();
        let mut v = Joints::zeros();
        for k in 0..3 {
            let link = mb.link(self.joint_links[k]).expect("link");
            q[k] = link.joint().coords()[3] as f64;
            v[k] = mb.joint_velocity(link)[0] as f64;
        }
        (q, v)
    }

    /// Advance one control cycle (20 ms, several physics steps) with the servos tracking
    /// `setpoint`. No safety check: callers (the rig's own moves, the controller emulator) run
    /// the watchdog themselves.
    pub fn cycle(&mut self, setpoint: &Joints) {
        self.last_q = self.state().0;
        self.setpoint = *setpoint;
        let s = self.servo;
        let dt = CONTROL_CYCLE / s.substeps as f64;
        for _ in 0..s.substeps {
            let (q, _) = self.state();
            self.integral += (setpoint - q) * (s.integral_gain * dt);
            let target = setpoint + self.integral;
            let (mb, _) = self
                .world
                .multibody_joints
                .get_mut(self.handle)
                .expect("multibody");
            for k in 0..3 {
                let link = mb.link_mut(self.joint_links[k]).expect("link");
                let d = s.damping(k);
                link.joint.data.set_motor_position(
                    JointAxis::AngX,
                    target[k] as f32,
                    s.stiffness[k] as f32,
                    d as f32,
                );
                if s.solver_iterations == 1 {
                    gate_limit(&mut link.joint);
                }
            }
            self.world.step();
            if self.trace.is_some() {
                let q = self.state().0;
                if let Some(trace) = self.trace.as_mut() {
                    trace.push(q);
                }
            }
        }
        self.elapsed += CONTROL_CYCLE;
    }

    /// Hold `target` until settled, or time out. Returns the cycles spent. The speed is the
    /// encoder difference over one control cycle, as a real controller measures it (rapier's
    /// generalised velocities of motor-held joints carry a constant solver bias).
    fn settle(&mut self, target: &Joints, timeout: f64) -> Result<usize, RigError> {
        let max_cycles = (timeout / CONTROL_CYCLE).ceil() as usize;
        let mut prev = self.last_q;
        for c in 0..=max_cycles {
            let (q, _) = self.state();
            let err = (q - target).amax();
            let speed = (q - prev).amax() / CONTROL_CYCLE;
            if err < self.servo.settle_tolerance && speed < self.servo.settle_speed {
                return Ok(c);
            }
            if c == max_cycles {
                return Err(RigError::Timeout {
                    timeout_s: timeout,
                    error_rad: err,
                    speed_rad_s: speed,
                });
            }
            if let Err(v) = self.safety.watch(&self.model, &q) {
                self.hold();
                return Err(RigError::Watchdog(Box::new(v)));
            }
            prev = q;
            self.cycle(target);
        }
        unreachable!()
    }

    /// Stop where the arm is: the setpoint becomes the current position.
    pub fn hold(&mut self) {
        let (q, _) = self.state();
        for _ in 0..10 {
            self.cycle(&q);
        }
    }

    /// Position of a link frame (m, base frame), read from the multibody: links 0-3 are its
    /// bodies, the others sit at their fixed offsets in link 3's.
    pub fn link_position(&self, link: usize) -> Point3<f64> {
        let body = |l: usize| -> Isometry3<f64> {
            let pose: Isometry3<f32> = (*self.world.bodies[self.bodies[l]].position()).into();
            pose.cast::<f64>()
        };
        let pose = if link <= CARRIER {
            body(link)
        } else {
            body(CARRIER) * self.weld.offset(link)
        };
        Point3::from(pose.translation.vector)
    }

    /// Place the joints at `q` exactly (no dynamics) and return the multibody's lamp position:
    /// used to test the URDF loading against the analytic kinematics.
    pub fn static_lamp_position(&mut self, q: &Joints) -> Point3<f64> {
        self.teleport(q);
        self.link_position(LAMP_LINK)
    }

    /// Servo settings.
    pub fn servo(&self) -> &ServoConfig {
        &self.servo
    }

    /// Start (or stop) recording the joint angles after every physics step: the executed path,
    /// for tests that inspect it (the safety property test).
    pub fn record_trace(&mut self, on: bool) {
        self.trace = on.then(Vec::new);
    }

    /// The joint angles recorded since the last call (empty when not recording).
    pub fn take_trace(&mut self) -> Vec<Joints> {
        self.trace.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// Make the servos softer or stiffer at run time (tests of the watchdog use this).
    pub fn set_stiffness(&mut self, stiffness: [f64; 3], damping_ratio: f64) {
        self.servo.stiffness = stiffness;
        self.servo.damping_ratio = damping_ratio;
        self.configure_motors();
    }
}

impl Rig for RapierArm {
    fn name(&self) -> &'static str {
        "rapier"
    }
    fn model(&self) -> &ArmModel {
        &self.model
    }
    fn motion_limits(&self) -> MotionLimits {
        self.limits
    }
    fn safety(&self) -> &SafetyChecker {
        &self.safety
    }
    fn encoders(&mut self) -> Result<Joints, RigError> {
        Ok(self.state().0)
    }
    fn execute(&mut self, motion: &CheckedMotion) -> Result<MoveReport, RigError> {
        let (q0, _) = self.state();
        verify_fresh(&self.model, &q0, motion)?;
        let start = self.elapsed;
        let tr = *motion.trajectory();
        let n = tr.cycles();
        for k in 1..=n {
            let (q, _) = self.state();
            if let Err(v) = self.safety.watch(&self.model, &q) {
                self.hold();
                return Err(RigError::Watchdog(Box::new(v)));
            }
            self.cycle(&tr.setpoint(k));
        }
        let extra = self.settle(&tr.to, self.servo.settle_timeout)?;
        let (q, _) = self.state();
        Ok(MoveReport {
            joints: q,
            duration: self.elapsed - start,
            cycles: n + extra,
        })
    }
    fn lamp_truth(&mut self) -> Result<Point3<f64>, RigError> {
        Ok(self.link_position(LAMP_LINK))
    }
    fn set_lamp(&mut self, on: bool) -> Result<(), RigError> {
        self.lamp = on;
        Ok(())
    }
    fn lamp_on(&self) -> bool {
        self.lamp
    }
    fn change_segment(&mut self, segment: Segment, delta: f64) -> Result<GeometryChange, RigError> {
        let change = self.model.change_segment(segment, delta)?;
        if weld::welded_joint(change.joint) {
            // The segment lies in the welded body: its mass moves, the joints do not.
            self.weld.update(&self.model);
            let body = self
                .world
                .bodies
                .get_mut(self.bodies[CARRIER])
                .expect("link 3 body");
            body.set_additional_mass_properties(self.weld.body().mass_properties(), true);
            body.recompute_mass_properties_from_colliders(&self.world.colliders);
        } else {
            let (mb, _) = self
                .world
                .multibody_joints
                .get_mut(self.handle)
                .expect("multibody");
            let link = mb.link_mut(self.joint_links[change.joint]).expect("link");
            link.joint.data.local_frame1.translation = to_pose(&change.new_origin).translation;
            mb.forward_kinematics(&self.world.bodies, true);
            mb.update_rigid_bodies(&mut self.world.bodies, true);
        }
        // Let the servos take up the new load.
        let target = self.setpoint;
        self.settle(&target, self.servo.settle_timeout)?;
        Ok(change)
    }
    fn elapsed(&self) -> f64 {
        self.elapsed
    }
    /// The servo state (setpoint, integral, the last cycle's encoders), the time in moves, and
    /// the multibody's generalised coordinates and velocities of joints 1-3 (rapier's `f32`).
    /// The body poses follow from the coordinates by forward kinematics.
    fn save_state(&self) -> Option<RigState> {
        let mut s = RigState::new(self.name(), self.lamp);
        s.put("setpoint", self.setpoint.as_slice());
        s.put("integral", self.integral.as_slice());
        s.put("last_q", self.last_q.as_slice());
        s.put("elapsed", &[self.elapsed]);
        let (mb, _) = self.world.multibody_joints.get(self.handle)?;
        let coords: Vec<f32> = (0..3)
            .map(|k| {
                mb.link(self.joint_links[k])
                    .map_or(0.0, |l| l.joint().coords()[3])
            })
            .collect();
        s.put_f32("coords", &coords);
        s.put_f32("velocities", mb.generalized_velocity().as_slice());
        Some(s)
    }
    fn restore_state(&mut self, state: &RigState) -> Result<(), RigError> {
        state.expect_rig(self.name())?;
        let joints = |name| state.get(name, 3).map(|v| Joints::from_column_slice(&v));
        let (setpoint, integral, last_q) =
            (joints("setpoint")?, joints("integral")?, joints("last_q")?);
        let elapsed = state.get("elapsed", 1)?[0];
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(self.handle)
            .expect("multibody");
        let ndofs = mb.ndofs();
        let coords = state.get_f32("coords", 3)?;
        let velocities = state.get_f32("velocities", ndofs)?;
        // Two displacements set each coordinate exactly: c + (-c) = 0, then 0 + saved.
        let mut disp = vec![0.0f32; ndofs];
        for k in 0..3 {
            let link = mb.link(self.joint_links[k]).expect("link");
            disp[link.assembly_id()] = -link.joint().coords()[3];
        }
        mb.apply_displacements(&disp);
        for (link, c) in self.joint_links.iter().zip(&coords) {
            disp[mb.link(*link).expect("link").assembly_id()] = *c;
        }
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().copy_from_slice(&velocities);
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        self.setpoint = setpoint;
        self.integral = integral;
        self.last_q = last_q;
        self.elapsed = elapsed;
        self.lamp = state.lamp;
        Ok(())
    }
}

/// A structural problem of the URDF at `path`, found while loading it into rapier.
fn structure(path: &Path, problem: String) -> RigError {
    RigError::Geometry(RobotError::Structure {
        path: path.to_path_buf(),
        problem,
    })
}

/// Read the URDF at `path` (the file the model was loaded from).
fn read_urdf(path: &Path) -> Result<urdf_rs::Robot, RigError> {
    let parse = |message: String| {
        RigError::Geometry(RobotError::Parse {
            path: path.to_path_buf(),
            message,
        })
    };
    let text = std::fs::read_to_string(path).map_err(|e| parse(e.to_string()))?;
    urdf_rs::read_from_string(&text).map_err(|e| parse(e.to_string()))
}

/// The URDF's stop of a commanded joint (rapier's joint limit) takes part in the step only
/// while the joint is past it. rapier builds the limit's constraint from the joint's angle at
/// the start of the step (`unit_joint_limit_constraint`): inside the limits its impulse is
/// bounded to [-0, 0] and its bias is 0, so it applies no impulse, and the motor's target
/// speed, clamped to what the limits allow, stays 0. The stop is the same hard stop; it only
/// costs nothing while the arm is away from it (it cost about 3k of a step's 52.7k
/// instructions: a quarter of the solver's rows, the motor's own limit clamp and a
/// mass-matrix solve). The limits themselves stay in the joint; the test is rapier's own, in
/// the same f32 values. A joint the URDF gives no limits (continuous) keeps rapier's default
/// of +-f32::MAX and is never past them.
/// Only with one solver iteration a step (the default): with more, rapier integrates the
/// angle between its iterations and rebuilds the constraints from it, so a joint inside its
/// limit at the start of the step may pass it within the step, and the limit stays on.
fn gate_limit(joint: &mut MultibodyJoint) {
    let q = joint.coords()[3];
    let JointLimits { min, max, .. } = joint.data.limits[3];
    let past = q < min || max < q;
    joint.data.limit_axes.set(JointAxesMask::ANG_X, past);
}

/// Give the (cut) URDF to rapier's loader, without colliders.
fn load_urdf(robot: &urdf_rs::Robot, path: &Path) -> UrdfRobot {
    let options = UrdfLoaderOptions {
        make_roots_fixed: true,
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        // No colliders: the URDF's inertials give the mass, self-contacts are off, and the
        // safety zones live outside the physics world (parry3d in `safety`), so colliders
        // would only cost their bounding-box and CCD updates every substep (about 10% of a
        // rapier run).
        create_colliders_from_collision_shapes: false,
        create_colliders_from_visual_shapes: false,
        ..Default::default()
    };
    let mesh_dir = path.parent().unwrap_or_else(|| Path::new("."));
    UrdfRobot::from_robot(robot, options, mesh_dir)
}

/// Which rapier link and joint is which of ours: the loader's index of links 0-3 of
/// [`LINK_NAMES`] and joints 1-3 of [`JOINT_NAMES`] (the rest are welded to link 3).
struct ChainIndices {
    link_of_name: [usize; CARRIER + 1],
    joint_of_name: [usize; CARRIER],
}

impl ChainIndices {
    fn find(urdf: &UrdfRobot, robot: &urdf_rs::Robot, path: &Path) -> Result<Self, RigError> {
        let mut link_of_name = [usize::MAX; CARRIER + 1];
        for (i, l) in urdf.links.iter().enumerate() {
            if let Some(k) = LINK_NAMES[..=CARRIER]
                .iter()
                .position(|n| *n == robot.links[l.urdf_link_index].name)
            {
                link_of_name[k] = i;
            }
        }
        let mut joint_of_name = [usize::MAX; CARRIER];
        for (i, j) in urdf.joints.iter().enumerate() {
            if let Some(k) = JOINT_NAMES[..CARRIER]
                .iter()
                .position(|n| *n == robot.joints[j.urdf_joint_index].name)
            {
                joint_of_name[k] = i;
            }
        }
        if let Some(k) = link_of_name.iter().position(|&v| v == usize::MAX) {
            return Err(structure(
                path,
                format!("link `{}` missing after loading into rapier", LINK_NAMES[k]),
            ));
        }
        if let Some(k) = joint_of_name.iter().position(|&v| v == usize::MAX) {
            return Err(structure(
                path,
                format!(
                    "joint `{}` missing after loading into rapier",
                    JOINT_NAMES[k]
                ),
            ));
        }
        Ok(ChainIndices {
            link_of_name,
            joint_of_name,
        })
    }
}

/// Apply the geometry changes already applied to the model to joints 1-3 (those beyond are
/// part of the weld, built from the model).
fn apply_changes(urdf: &mut UrdfRobot, model: &ArmModel, joint_of_name: &[usize; CARRIER]) {
    for ch in model.changes() {
        if !weld::welded_joint(ch.joint) {
            let j = &mut urdf.joints[joint_of_name[ch.joint]].joint;
            j.local_frame1.translation = to_pose(&ch.new_origin).translation;
        }
    }
}

/// The physics world holding the arm as a multibody, and the handles of its parts.
struct BuiltWorld {
    world: PhysicsWorld,
    /// Multibody handle (that of joint 2's link).
    handle: MultibodyJointHandle,
    /// Multibody link id of joints 1-3.
    joint_links: [usize; CARRIER],
    /// Rigid-body handle of links 0-3.
    bodies: [RigidBodyHandle; CARRIER + 1],
}

/// Insert the arm into a new physics world with gravity, stepped `servo.substeps` times per
/// control cycle.
fn build_world(
    urdf: UrdfRobot,
    servo: &ServoConfig,
    names: &ChainIndices,
    path: &Path,
) -> Result<BuiltWorld, RigError> {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = (CONTROL_CYCLE / servo.substeps as f64) as f32;
    world.integration_parameters.num_solver_iterations = servo.solver_iterations;
    // No continuous collision detection: the world has no colliders (`load_urdf`), so there
    // is nothing for it to sweep, and its per-step pass over the bodies' motion (a test of
    // every body against its CCD threshold) had nothing to act on.
    world.integration_parameters.max_ccd_substeps = 0;
    let handles = urdf.insert_using_multibody_joints(
        &mut world.bodies,
        &mut world.colliders,
        &mut world.multibody_joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let bodies = std::array::from_fn(|k| handles.links[names.link_of_name[k]].body);
    let mut joint_links = [0usize; CARRIER];
    let mut handle = None;
    for k in 0..CARRIER {
        let h = handles.joints[names.joint_of_name[k]]
            .joint
            .ok_or_else(|| {
                structure(
                    path,
                    format!(
                        "joint `{}` could not be made a multibody joint",
                        JOINT_NAMES[k]
                    ),
                )
            })?;
        let (_, link_id) = world
            .multibody_joints
            .get(h)
            .ok_or_else(|| structure(path, "multibody lost".into()))?;
        joint_links[k] = link_id;
        if k == 1 {
            handle = Some(h);
        }
    }
    let handle = handle.expect("joint 2 handle set above");
    Ok(BuiltWorld {
        world,
        handle,
        joint_links,
        bodies,
    })
}
