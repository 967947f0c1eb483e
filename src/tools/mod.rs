//! The commands of `rocksph` apart from the solver core: each module takes a
//! command's arguments, drives the core (`case`, `setup`, `cpu`, `gpu`, `driver`,
//! `output`) and prints or writes what the command reports. The core never
//! imports from here.

pub mod backend;
pub mod bench;
pub mod calibrate;
pub mod check;
pub mod compare;
pub mod memory;
pub mod plot;
pub mod run;
pub mod study;
pub mod sweep;

use crate::case::Case;
use anyhow::Result;
use std::path::PathBuf;

/// The case of a command: the file at `path` or, with none, the embedded
/// default, with the `--set PATH=VALUE` overrides applied.
pub fn load_case(path: &Option<PathBuf>, sets: &[String]) -> Result<Case> {
    Ok(match path {
        Some(p) => Case::from_file(p, sets)?,
        None => Case::from_json(crate::case::DEFAULT_CASE, sets)?,
    })
}
