//! Tests of the learners: hand-computed single steps of every equation, the variants, the
//! guards, persistence, truncation and convergence on the synthetic world.

mod convergence;
mod fixtures;
mod guards;
mod neural_gas;
mod persistence;
mod schedules;
mod som;
mod truncation;
mod variants;
