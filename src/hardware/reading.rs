//! One feedback frame as the host reads it, in SI units.

use super::protocol::{self, EncoderScale, FaultCode, Feedback, Status};
use crate::robot::Joints;
use nalgebra::Point3;

/// One feedback frame in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    pub tick: u32,
    /// Encoder readings (rad).
    pub joints: Joints,
    /// The setpoint the controller's servos track (rad).
    pub setpoint: Joints,
    /// The lamp position reported by the controller (m), if it reports one.
    pub lamp: Option<Point3<f64>>,
    pub status: Status,
    pub fault: FaultCode,
    pub fault_joint: u8,
    pub applied_tick: u32,
    pub lost_total: u32,
    pub consecutive_lost: u16,
    pub late_total: u16,
}

impl Reading {
    /// The feedback frame `f`, its counts converted with `scale`.
    pub(super) fn from_feedback(f: &Feedback, scale: &EncoderScale) -> Reading {
        Reading {
            tick: f.tick,
            joints: scale.to_rad(&f.encoders),
            setpoint: scale.to_rad(&f.setpoint),
            lamp: f
                .status
                .has(Status::LAMP_POSITION)
                .then(|| protocol::from_micrometres(&f.lamp_um)),
            status: f.status,
            fault: f.fault,
            fault_joint: f.fault_joint,
            applied_tick: f.applied_tick,
            lost_total: f.lost_total,
            consecutive_lost: f.consecutive_lost,
            late_total: f.late_total,
        }
    }
}
