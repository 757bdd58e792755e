//! visuomotor: self-organising visuo-motor control of a PUMA 562 after Walter & Schulten (1993),
//! "Implementation of self-organizing neural networks for visuo-motor control of an industrial
//! robot", IEEE Trans. Neural Networks 4(1).
//!
//! Module map (see `README.md`): [`robot`] (URDF model, forward kinematics, trajectories),
//! [`sim`] (rapier and kinematic arms), [`rig`] (the trait every arm implements), [`safety`],
//! [`hardware`] (a real controller over UDP), [`emulator`] (a controller that speaks the protocol,
//! backed by the simulator: the one module that joins `hardware` and `sim`).

pub mod camera;
pub mod emulator;
pub mod experiment;
pub mod hardware;
pub mod learn;
pub mod report;
pub mod rig;
pub mod robot;
pub mod safety;
pub mod scenario;
pub mod sim;
pub mod stats;
pub mod study;
pub mod validate;
pub mod viz;
