//! `rocksph bench`: the time to generate a Voronoi mineral microstructure
//! (MODEL.md 10.2) for the thesis' 50 x 50 x 100 mm granite prism at
//! dx = 0.625 mm (80 x 80 x 160 = 1 024 000 particles, grains a = 4 mm,
//! δ = 1 mm, 6 : 3 : 1 within 1 %), the setup cost of the large 3-D run
//! (cases/ucs-3d-granite-prism.json). Timed: the microstructure only (the
//! particle lattice is built before the clock starts), both ways a case can ask
//! for it: the prism as its own parent (`setup::cut`: the parent lattice
//! streamed and counted, then every particle's grain, mineral and
//! counter-based strength factor) and the specimen's own microstructure
//! (`setup::microstructure::build`, no parent).

use crate::case::ParentBlock;
use crate::setup::cut::build_cut;
use crate::setup::fill_shape;
use crate::setup::microstructure::{build, VoronoiParams};
use crate::state::Group;
use serde::Serialize;
use std::time::Instant;

/// One timed microstructure generation.
#[derive(Debug, Clone, Serialize)]
pub struct MicrostructureRow {
    /// "prism as its own parent" or "no parent".
    pub method: String,
    pub particles: usize,
    pub generators: usize,
    /// Mineral draws needed.
    pub draws: usize,
    /// s, wall clock.
    pub wall_seconds: f64,
    /// s, CPU time of the process (all threads), Linux only.
    pub cpu_seconds: Option<f64>,
}

/// The prism's particles at `dx` and the N2-2 granite parameters (thesis ch. 9).
fn prism(dx: f64) -> (Vec<crate::state::Vec3>, ParentBlock, VoronoiParams) {
    let size = vec![0.05, 0.05, 0.1];
    let x = fill_shape(&crate::case::Geometry::Box { size: size.clone() }, 3, dx);
    let block = ParentBlock {
        size,
        offset: vec![0.0; 3],
    };
    let p = VoronoiParams {
        grain_size: 4e-3,
        jitter: 1e-3,
        seed: 1,
        fraction_tolerance: 0.01,
        fractions: vec![0.6, 0.3, 0.1],
        weibull_shapes: vec![10.0, 3.0, 10.0],
    };
    (x, block, p)
}

/// Time both generations for the prism at spacing `dx` (the bench: 0.625 mm).
pub fn bench(dx: f64) -> Result<Vec<MicrostructureRow>, String> {
    let (x, block, p) = prism(dx);
    let group = vec![Group::Specimen; x.len()];
    let timed = |method: &str, f: &dyn Fn() -> Result<(usize, usize), String>| {
        let (t, c) = (Instant::now(), super::process_cpu_seconds());
        let (generators, draws) = f()?;
        let wall_seconds = t.elapsed().as_secs_f64();
        let cpu_seconds = c.and_then(|c| super::process_cpu_seconds().map(|e| e - c));
        Ok::<_, String>(MicrostructureRow {
            method: method.into(),
            particles: x.len(),
            generators,
            draws,
            wall_seconds,
            cpu_seconds,
        })
    };
    Ok(vec![
        timed("prism as its own parent", &|| {
            let c = build_cut(&x, &group, 3, dx, &block, &p).map_err(|e| e.to_string())?;
            Ok((c.micro.generators.len(), c.micro.draws))
        })?,
        timed("no parent", &|| {
            let m = build(&x, &group, 3, &p).map_err(|e| e.to_string())?;
            Ok((m.generators.len(), m.draws))
        })?,
    ])
}

/// Print the rows as a table.
pub fn print(rows: &[MicrostructureRow]) {
    println!("\nmicrostructure generation (Voronoi, 50 x 50 x 100 mm prism, a = 4 mm):");
    println!(
        "{:<26} {:>10} {:>10} {:>6} {:>10} {:>10}",
        "method", "particles", "grains", "draws", "wall [s]", "cpu [s]"
    );
    for r in rows {
        println!(
            "{:<26} {:>10} {:>10} {:>6} {:>10.3} {:>10}",
            r.method,
            r.particles,
            r.generators,
            r.draws,
            r.wall_seconds,
            r.cpu_seconds
                .map(|c| format!("{c:.3}"))
                .unwrap_or_else(|| "-".into())
        );
    }
}

#[cfg(test)]
mod tests {
    /// A coarse bench row is complete (no timing assertions).
    #[test]
    fn coarse_rows() {
        let rows = super::bench(5e-3).expect("bench");
        assert_eq!(rows.len(), 2);
        for r in rows {
            assert_eq!(r.particles, 10 * 10 * 20);
            assert!(r.generators > 0 && r.draws >= 1 && r.wall_seconds >= 0.0);
        }
    }
}
