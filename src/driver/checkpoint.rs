//! Checkpoints (safe outputs): the full particle state and the driver's state, written
//! atomically to `OUT/checkpoint.bin` (write to `checkpoint.bin.tmp`, sync,
//! rename: the previous checkpoint stays valid until the new one is complete).
//!
//! Format: the 8 bytes `RSPHCKP2`, a little-endian u64 header length, the header
//! as JSON ([`Header`]: the case, the driver state, the snapshot list), then the
//! particle arrays as little-endian f64 (u32 for `group` and `material`) in the
//! order of [`ParticleState`]'s fields. The state is the f64 interchange state of
//! the [`crate::state::Stepper`] trait, so a checkpoint of one backend resumes on
//! the other. The Weibull factors are part of the state (they are drawn once, at
//! set-up), so no random-number state needs saving.

use crate::case::Case;
use crate::output::WriteError;
use crate::state::{Group, ParticleState, Vec3};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a checkpoint could not be read or written (each one line, the cause's
/// text included).
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// The file could not be opened or read: what was being done, the file, the
    /// OS reason.
    #[error("{what} {}: {error}", path.display())]
    Io {
        what: &'static str,
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("checkpoint is truncated")]
    Truncated,
    #[error("{} has an implausible header length {len}", path.display())]
    HeaderLength { path: PathBuf, len: usize },
    #[error(
        "{} is a checkpoint of another rocksph version (format {found}, this one reads {}); \
         rerun the case from the start",
        path.display(),
        String::from_utf8_lossy(MAGIC)
    )]
    Version { path: PathBuf, found: String },
    #[error("{} is not a rocksph checkpoint", path.display())]
    NotACheckpoint { path: PathBuf },
    #[error("checkpoint header: {0}")]
    Header(serde_json::Error),
    #[error("checkpoint has an invalid particle group {0}")]
    Group(u32),
    #[error("checkpoint has {0} trailing bytes")]
    Trailing(usize),
    /// Writing failed (the previous checkpoint is intact).
    #[error(transparent)]
    Write(#[from] WriteError),
}

type Result<T> = std::result::Result<T, CheckpointError>;

fn io_error(what: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError {
    let path = path.to_path_buf();
    move |error| CheckpointError::Io { what, path, error }
}

/// Version 2 added the modulus factors (after the strength factors).
const MAGIC: &[u8; 8] = b"RSPHCKP2";

/// The driver's state at a checkpoint.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct DriverState {
    pub time: f64,
    pub step: u64,
    pub dt: f64,
    pub disp_top: f64,
    pub disp_bottom: f64,
    pub boundary_work: f64,
    pub last_power: Option<(f64, f64)>,
    /// Peak stress and force in the loading sense (positive in direct tension
    /// too; `Summary::peak_stress` carries the history's sign).
    pub peak_stress: f64,
    pub strain_at_peak: f64,
    pub peak_force: f64,
    /// Mean pressure over the specimen at the peak of stress_avg, Pa.
    #[serde(default)]
    pub pressure_at_peak: f64,
    /// Particles with D > 0 and with D = 1 at the history row of the peak
    /// average boundary force.
    #[serde(default)]
    pub damaged_at_peak: u64,
    #[serde(default)]
    pub failed_at_peak: u64,
    /// Average boundary force at the first history row with a failed particle, N.
    #[serde(default)]
    pub first_failure_force: Option<f64>,
    /// Steps run before this session of the run (for the reported throughput).
    pub wall_seconds_before: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Header {
    pub case: Case,
    pub driver: DriverState,
    /// The snapshots written so far: (time, file name in vtk/).
    pub snapshots: Vec<(f64, String)>,
    pub backend: String,
    pub particles: usize,
}

/// The checkpoint file of an output folder.
pub fn path(out_dir: &Path) -> PathBuf {
    out_dir.join("checkpoint.bin")
}

fn put_f64s(w: &mut dyn Write, v: impl Iterator<Item = f64>) -> std::io::Result<()> {
    for x in v {
        w.write_all(&x.to_le_bytes())?;
    }
    Ok(())
}

fn vec3s(v: &[Vec3]) -> impl Iterator<Item = f64> + '_ {
    v.iter().flat_map(|p| p.iter().copied())
}

/// Write the checkpoint bytes of `header` and `s` to `w` (the format above).
pub fn encode(w: &mut dyn Write, header: &Header, s: &ParticleState) -> std::io::Result<()> {
    let json = serde_json::to_vec(header)?;
    w.write_all(MAGIC)?;
    w.write_all(&(json.len() as u64).to_le_bytes())?;
    w.write_all(&json)?;
    put_f64s(w, vec3s(&s.x0))?;
    put_f64s(w, vec3s(&s.x))?;
    put_f64s(w, vec3s(&s.v))?;
    for a in [&s.rho, &s.mass, &s.energy, &s.mean_stress] {
        put_f64s(w, a.iter().copied())?;
    }
    put_f64s(w, s.dev_stress.iter().flat_map(|d| d.iter().copied()))?;
    for g in &s.group {
        w.write_all(&(*g as u32).to_le_bytes())?;
    }
    for m in &s.material {
        w.write_all(&m.to_le_bytes())?;
    }
    for a in [&s.damage, &s.plastic_strain, &s.strength_factor] {
        put_f64s(w, a.iter().copied())?;
    }
    // A state built without modulus factors (tests) has unit ones.
    let n = s.len();
    put_f64s(
        w,
        (0..n).map(|i| s.modulus_factor.get(i).copied().unwrap_or(1.0)),
    )?;
    put_f64s(w, vec3s(&s.surface))
}

/// Write a checkpoint atomically, streamed (no copy of the state in memory): the
/// previous checkpoint stays valid until the new one is complete, and a failed
/// write (disk full, ...) leaves it and no temporary file behind
/// ([`crate::output::write_atomic_with`]).
pub fn write(out_dir: &Path, header: &Header, s: &ParticleState) -> Result<()> {
    crate::output::write_atomic_with(&path(out_dir), |w| encode(w, header, s))?;
    Ok(())
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        if self.at + n > self.b.len() {
            return Err(CheckpointError::Truncated);
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn f64s(&mut self, n: usize) -> Result<Vec<f64>> {
        let raw = self.take(n * 8)?;
        Ok(raw
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }
    fn u32s(&mut self, n: usize) -> Result<Vec<u32>> {
        let raw = self.take(n * 4)?;
        Ok(raw
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect())
    }
    fn vec3s(&mut self, n: usize) -> Result<Vec<Vec3>> {
        Ok(self
            .f64s(3 * n)?
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect())
    }
}

/// Read only the header of the checkpoint of an output folder.
pub fn read_header(out_dir: &Path) -> Result<Header> {
    use std::io::Read;
    let p = path(out_dir);
    let mut f = std::fs::File::open(&p).map_err(io_error("opening checkpoint", &p))?;
    let mut head = [0u8; 16];
    f.read_exact(&mut head).map_err(io_error("reading", &p))?;
    check_magic(&head[..8], &p)?;
    let hlen = u64::from_le_bytes(head[8..16].try_into().expect("8 bytes")) as usize;
    if hlen > 1 << 30 {
        return Err(CheckpointError::HeaderLength { path: p, len: hlen });
    }
    let mut json = vec![0u8; hlen];
    f.read_exact(&mut json).map_err(io_error("reading", &p))?;
    serde_json::from_slice(&json).map_err(CheckpointError::Header)
}

/// The file starts with this version's magic; an older version's is named.
fn check_magic(head: &[u8], p: &Path) -> Result<()> {
    if head == MAGIC {
        Ok(())
    } else if head.starts_with(b"RSPHCKP") {
        Err(CheckpointError::Version {
            path: p.to_path_buf(),
            found: String::from_utf8_lossy(head).into_owned(),
        })
    } else {
        Err(CheckpointError::NotACheckpoint {
            path: p.to_path_buf(),
        })
    }
}

/// Read the checkpoint of an output folder.
pub fn read(out_dir: &Path) -> Result<(Header, ParticleState)> {
    let p = path(out_dir);
    let bytes = std::fs::read(&p).map_err(io_error("reading checkpoint", &p))?;
    let mut r = Reader { b: &bytes, at: 0 };
    check_magic(r.take(8)?, &p)?;
    let hlen = u64::from_le_bytes(r.take(8)?.try_into().expect("8 bytes")) as usize;
    let header: Header = serde_json::from_slice(r.take(hlen)?).map_err(CheckpointError::Header)?;
    let n = header.particles;
    let mut s = ParticleState {
        x0: r.vec3s(n)?,
        x: r.vec3s(n)?,
        v: r.vec3s(n)?,
        rho: r.f64s(n)?,
        mass: r.f64s(n)?,
        energy: r.f64s(n)?,
        mean_stress: r.f64s(n)?,
        ..Default::default()
    };
    s.dev_stress = r
        .f64s(6 * n)?
        .chunks_exact(6)
        .map(|c| [c[0], c[1], c[2], c[3], c[4], c[5]])
        .collect();
    s.group = r
        .u32s(n)?
        .into_iter()
        .map(|g| match g {
            0 => Ok(Group::Specimen),
            1 => Ok(Group::Top),
            2 => Ok(Group::Bottom),
            _ => Err(CheckpointError::Group(g)),
        })
        .collect::<Result<_>>()?;
    s.material = r.u32s(n)?;
    s.damage = r.f64s(n)?;
    s.plastic_strain = r.f64s(n)?;
    s.strength_factor = r.f64s(n)?;
    s.modulus_factor = r.f64s(n)?;
    s.surface = r.vec3s(n)?;
    if r.at != bytes.len() {
        return Err(CheckpointError::Trailing(bytes.len() - r.at));
    }
    Ok((header, s))
}
