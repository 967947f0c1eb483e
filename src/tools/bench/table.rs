//! The tables `rocksph bench` prints: throughput and scaling per backend and
//! dimension, the work counts, and the GPU/CPU comparison of a ladder measured in
//! one run.

use super::{BenchRow, ScalingStep};

/// The header of [`row_line`].
pub fn table_header() -> String {
    format!(
        "{:<7} {:<16} {:>9} {:>6} {:>10} {:>12} {:>10} {:>11} {:>8} {:>8}",
        "backend",
        "scene",
        "particles",
        "steps",
        "ms/step",
        "p-steps/s",
        "ns/p-step",
        "cpu-ms/step",
        "neigh/p",
        "cand/p"
    )
}

/// One row of the table.
pub fn row_line(r: &BenchRow) -> String {
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.1}"));
    format!(
        "{:<7} {:<16} {:>9} {:>6} {:>10.2} {:>12.3e} {:>10.1} {:>11} {:>8} {:>8}",
        r.backend,
        r.scene,
        r.particles,
        r.steps,
        r.seconds_per_step * 1e3,
        r.particle_steps_per_second,
        r.ns_per_particle_step,
        r.cpu_seconds_per_step
            .map_or("-".to_string(), |c| format!("{:.2}", c * 1e3)),
        opt(r.mean_neighbours),
        opt(r.candidates_per_particle)
    )
}

/// Print the throughput table, the per-pass times and the scaling.
pub fn print_table(rows: &[BenchRow], scale: &[ScalingStep]) {
    println!("{}", table_header());
    for r in rows {
        println!("{}", row_line(r));
    }
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        for p in &r.passes {
            if !names.contains(&p.name) {
                names.push(p.name.clone());
            }
        }
    }
    if !names.is_empty() {
        println!();
        println!("time per pass, ms/step (share of the summed passes):");
        let mut head = format!("  {:<20}", "pass");
        for r in rows {
            head.push_str(&format!(" {:>18}", format!("{} {}", r.backend, r.scene)));
        }
        println!("{head}");
        for n in &names {
            let mut line = format!("  {n:<20}");
            for r in rows {
                let cell = r.passes.iter().find(|p| &p.name == n).map_or_else(
                    || "-".to_string(),
                    |p| {
                        format!(
                            "{:.2} ({:.0}%)",
                            p.seconds_per_step * 1e3,
                            p.fraction * 100.0
                        )
                    },
                );
                line.push_str(&format!(" {cell:>18}"));
            }
            println!("{line}");
        }
    }
    if !scale.is_empty() {
        println!();
        println!(
            "scaling of the cost per step with the particle count \
             (exponent = log(time ratio)/log(particle ratio); 1 = linear):"
        );
        for s in scale {
            let cpu = match (s.cpu_time_ratio, s.cpu_exponent) {
                (Some(r), Some(e)) => format!("; cpu-s/step x{r:.2}, exponent {e:.2}"),
                _ => String::new(),
            };
            println!(
                "  {:<7} {}-D {:>16} -> {:<16} particles x{:.2}, wall s/step x{:.2}, exponent {:.2}{cpu}",
                s.backend, s.dims, s.from, s.to, s.particle_ratio, s.step_time_ratio, s.exponent
            );
        }
    }
}

/// GPU/CPU throughput ratio per scene measured in the same run.
pub fn ratios(rows: &[BenchRow]) -> Vec<(String, usize, f64)> {
    let mut out = Vec::new();
    for g in rows.iter().filter(|r| r.backend == "gpu") {
        if let Some(c) = rows
            .iter()
            .find(|r| r.backend == "cpu" && r.scene == g.scene)
        {
            out.push((
                g.scene.clone(),
                g.particles,
                g.particle_steps_per_second / c.particle_steps_per_second,
            ));
        }
    }
    out
}

/// Print the work counts and the GPU/CPU ratios.
pub fn print_work(rows: &[BenchRow]) {
    println!();
    println!("work counts per particle and step (pairs counted on each backend's own search):");
    println!(
        "  {:<7} {:<16} {:>10} {:>10} {:>14} {:>16} {:<16}",
        "backend", "scene", "cand/p", "kept/p", "passes/step", "bytes/p-step", "pass timer"
    );
    for r in rows {
        let o = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.1}"));
        println!(
            "  {:<7} {:<16} {:>10} {:>10} {:>14} {:>16} {:<16}",
            r.backend,
            r.scene,
            o(r.candidates_per_particle),
            o(r.mean_neighbours),
            r.passes_per_step.map_or("-".into(), |p| p.to_string()),
            r.bytes_per_particle_step
                .map_or("-".into(), |b| format!("{b:.0}")),
            r.pass_timer
        );
    }
    let rt = ratios(rows);
    if !rt.is_empty() {
        println!();
        println!("GPU/CPU throughput ratio (particle-steps/s, same run):");
        for (scene, n, r) in rt {
            println!("  {scene:<16} {n:>9} particles  x{r:.3}");
        }
    }
}
