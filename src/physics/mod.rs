//! Pure physics functions shared by the steppers (MODEL.md 1, 3, 3a, 4).

pub mod artificial_stress;
pub mod elastic;
pub mod kernel;
pub mod strength;
pub mod stress_update;
pub mod tensor;
pub mod viscosity;
