//! Where the simulated cameras on the hardware path render the lamp from.

use crate::rig::RigError;
use nalgebra::Point3;

/// Where the lamp is (m, base frame), for cameras to render: the simulated cameras on the
/// hardware path render from the position the controller (emulator) reports. A real
/// installation has real cameras instead and needs no lamp source.
pub trait LampSource {
    fn lamp_position(&mut self) -> Result<Point3<f64>, RigError>;
}
