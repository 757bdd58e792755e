//! The state the planning task (the caller of [`crate::rig::Rig::execute`]) and the control task
//! share: the latest reading, the move in progress, the lamp and reset requests, the latched
//! error and the counters.

use super::error::LinkError;
use super::reading::Reading;
use super::stats::LinkStats;
use super::timing::CycleTimer;
use crate::rig::{MoveReport, RigError};
use crate::robot::Joints;
use crate::robot::trajectory::Trajectory;
use std::sync::{Condvar, Mutex, MutexGuard};

/// What the control task does with the feedback.
pub(super) enum Job {
    Idle,
    Move(MoveJob),
    Done(Result<MoveReport, RigError>),
}

/// A move in progress.
pub(super) struct MoveJob {
    pub(super) traj: Trajectory,
    /// Number of setpoints (the last is the target).
    pub(super) n: usize,
    /// Setpoints the controller has applied.
    pub(super) applied: usize,
    /// Index of the setpoint in flight and the tick its command echoed.
    pub(super) in_flight: Option<(usize, u32)>,
    pub(super) start_tick: Option<u32>,
    /// Previous reading during the move (tick, joints) for the speed.
    pub(super) prev: Option<(u32, Joints)>,
    pub(super) settle_ticks: usize,
}

impl MoveJob {
    /// A move along `traj` in `n` setpoints, none applied yet.
    pub(super) fn new(traj: Trajectory, n: usize) -> MoveJob {
        MoveJob {
            traj,
            n,
            applied: 0,
            in_flight: None,
            start_tick: None,
            prev: None,
            settle_ticks: 0,
        }
    }
}

pub(super) struct State {
    pub(super) latest: Option<Reading>,
    pub(super) job: Job,
    pub(super) lamp: bool,
    pub(super) reset: bool,
    pub(super) error: Option<LinkError>,
    pub(super) alive: bool,
    pub(super) shutdown: bool,
    pub(super) stats: LinkStats,
    pub(super) timer: CycleTimer,
    /// Tick of the last command sent, until the next feedback tells whether it was applied.
    pub(super) last_sent: Option<u32>,
}

pub(super) struct Shared {
    pub(super) state: Mutex<State>,
    pub(super) changed: Condvar,
}

impl Shared {
    /// The state at the start of a session with a controller ticking every `tick_period` s.
    pub(super) fn new(tick_period: f64) -> Shared {
        Shared {
            state: Mutex::new(State {
                latest: None,
                job: Job::Idle,
                lamp: true,
                reset: false,
                error: None,
                alive: true,
                shutdown: false,
                stats: LinkStats::default(),
                timer: CycleTimer::new(tick_period),
                last_sent: None,
            }),
            changed: Condvar::new(),
        }
    }

    pub(super) fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }
}
