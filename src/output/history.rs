//! `history.csv`: one row per history interval, SI units, named in the header.

use super::WriteError;
use serde::Serialize;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// One row of the history (MODEL.md 9). Compressive axial force and stress are
/// positive; displacements are along the load axis (top moves negative).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct HistoryRow {
    pub step: u64,
    /// s
    pub time: f64,
    /// s
    pub dt: f64,
    /// m
    pub disp_top: f64,
    /// m
    pub disp_bottom: f64,
    /// N (2-D: for the model thickness)
    pub force_top: f64,
    /// N
    pub force_bottom: f64,
    /// Pa
    pub stress_top: f64,
    /// Pa
    pub stress_bottom: f64,
    /// Pa
    pub stress_avg: f64,
    /// nominal axial strain (approach of the boundaries over L), 1
    pub strain: f64,
    /// Pa
    pub mean_pressure: f64,
    pub damaged: u64,
    pub failed: u64,
    /// J
    pub kinetic_energy: f64,
    /// J: Σ m e with the energy equation on, else the elastic strain energy
    pub internal_energy: f64,
    /// J
    pub boundary_work: f64,
    /// J
    pub strain_energy: f64,
    /// kg m/s, along the load axis
    pub momentum_axial: f64,
}

/// Column names and units, in the order of [`HistoryRow`]'s fields.
pub const COLUMNS: [(&str, &str); 19] = [
    ("step", "1"),
    ("time", "s"),
    ("dt", "s"),
    ("disp_top", "m"),
    ("disp_bottom", "m"),
    ("force_top", "N"),
    ("force_bottom", "N"),
    ("stress_top", "Pa"),
    ("stress_bottom", "Pa"),
    ("stress_avg", "Pa"),
    ("strain", "1"),
    ("mean_pressure", "Pa"),
    ("damaged", "1"),
    ("failed", "1"),
    ("kinetic_energy", "J"),
    ("internal_energy", "J"),
    ("boundary_work", "J"),
    ("strain_energy", "J"),
    ("momentum_axial", "kg m/s"),
];

impl HistoryRow {
    fn values(&self) -> [String; 19] {
        let f = |x: f64| format!("{x:.9e}");
        [
            self.step.to_string(),
            f(self.time),
            f(self.dt),
            f(self.disp_top),
            f(self.disp_bottom),
            f(self.force_top),
            f(self.force_bottom),
            f(self.stress_top),
            f(self.stress_bottom),
            f(self.stress_avg),
            f(self.strain),
            f(self.mean_pressure),
            self.damaged.to_string(),
            self.failed.to_string(),
            f(self.kinetic_energy),
            f(self.internal_energy),
            f(self.boundary_work),
            f(self.strain_energy),
            f(self.momentum_axial),
        ]
    }
}

/// Streams rows to `history.csv`. The first line is a `#` comment with the units;
/// the second the column names. The file is appended row by row (a restart
/// continues it by step, [`HistoryWriter::resume`]); its I/O errors name the file
/// and say what to do ([`super::WriteError`]).
pub struct HistoryWriter {
    out: BufWriter<std::fs::File>,
    path: PathBuf,
    /// Step of the last row written.
    last: Option<u64>,
}

fn header(out: &mut dyn Write) -> std::io::Result<()> {
    let units: Vec<String> = COLUMNS.iter().map(|(n, u)| format!("{n} [{u}]")).collect();
    writeln!(out, "# units: {}", units.join(", "))?;
    let names: Vec<&str> = COLUMNS.iter().map(|c| c.0).collect();
    writeln!(out, "{}", names.join(","))
}

impl HistoryWriter {
    pub fn create(path: &Path) -> std::io::Result<HistoryWriter> {
        let err = |stage: &str, e| std::io::Error::from(WriteError::new(path, stage, e));
        let mut out = BufWriter::new(std::fs::File::create(path).map_err(|e| err("creating", e))?);
        header(&mut out).map_err(|e| err("writing", e))?;
        Ok(HistoryWriter {
            out,
            path: path.to_path_buf(),
            last: None,
        })
    }

    /// Continue an existing `history.csv` after a restart: keep its rows up to
    /// and including `through_step` (dropping any written after the checkpoint),
    /// rewrite it atomically, and append from there. Returns the kept rows.
    pub fn resume(
        path: &Path,
        through_step: u64,
    ) -> std::io::Result<(HistoryWriter, Vec<HistoryRow>)> {
        let rows: Vec<HistoryRow> = read(path)?
            .into_iter()
            .filter(|r| r.step <= through_step)
            .collect();
        super::write_atomic_with(path, |w| {
            header(w)?;
            for r in &rows {
                writeln!(w, "{}", r.values().join(","))?;
            }
            Ok(())
        })?;
        let f = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| WriteError::new(path, "opening to append", e))?;
        Ok((
            HistoryWriter {
                out: BufWriter::new(f),
                path: path.to_path_buf(),
                last: rows.last().map(|r| r.step),
            },
            rows,
        ))
    }

    pub fn write(&mut self, row: &HistoryRow) -> std::io::Result<()> {
        self.last = Some(row.step);
        writeln!(self.out, "{}", row.values().join(","))
            .map_err(|e| WriteError::new(&self.path, "appending a row", e).into())
    }

    /// Step of the last row written, if any.
    pub fn last_step(&self) -> Option<u64> {
        self.last
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out
            .flush()
            .and_then(|()| self.out.get_ref().sync_data())
            .map_err(|e| WriteError::new(&self.path, "flushing", e).into())
    }
}

/// Read a `history.csv` back (for `rocksph compare`, plots and tests).
pub fn read(path: &Path) -> std::io::Result<Vec<HistoryRow>> {
    let text = std::fs::read_to_string(path)?;
    let bad = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidData, m);
    let mut rows = Vec::new();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().ok_or_else(|| bad("empty history".into()))?;
    if header.split(',').count() != COLUMNS.len() {
        return Err(bad(format!(
            "header has {} columns, expected {}",
            header.split(',').count(),
            COLUMNS.len()
        )));
    }
    for (k, line) in lines.enumerate() {
        let v: Vec<f64> = line
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| bad(format!("row {}: {e}", k + 1)))?;
        if v.len() != COLUMNS.len() {
            return Err(bad(format!("row {} has {} values", k + 1, v.len())));
        }
        rows.push(HistoryRow {
            step: v[0] as u64,
            time: v[1],
            dt: v[2],
            disp_top: v[3],
            disp_bottom: v[4],
            force_top: v[5],
            force_bottom: v[6],
            stress_top: v[7],
            stress_bottom: v[8],
            stress_avg: v[9],
            strain: v[10],
            mean_pressure: v[11],
            damaged: v[12] as u64,
            failed: v[13] as u64,
            kinetic_energy: v[14],
            internal_energy: v[15],
            boundary_work: v[16],
            strain_energy: v[17],
            momentum_axial: v[18],
        });
    }
    Ok(rows)
}
