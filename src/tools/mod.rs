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
use anyhow::{bail, Result};
use std::path::PathBuf;

/// Check a comma-separated option's list: at least one value (`what`, e.g.
/// "strain rate (1/s)"), and none given twice.
pub fn check_list<T: PartialEq + std::fmt::Display>(
    flag: &str,
    what: &str,
    values: &[T],
) -> Result<()> {
    if values.is_empty() {
        bail!("{flag}: give at least one {what}");
    }
    for (k, v) in values.iter().enumerate() {
        if values[..k].contains(v) {
            bail!("{flag}: {v} is given twice");
        }
    }
    Ok(())
}

/// The case of a command: the file at `path` or, with none, the embedded
/// default, with the `--set PATH=VALUE` overrides applied.
pub fn load_case(path: &Option<PathBuf>, sets: &[String]) -> Result<Case> {
    Ok(match path {
        Some(p) => Case::from_file(p, sets)?,
        None => Case::from_json(crate::case::DEFAULT_CASE, sets)?,
    })
}
