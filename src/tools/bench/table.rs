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

/// Print a work model (`bench::model`): per pass, the counts per particle
/// (a pass that runs every R steps: per run), then the per-step totals.
pub fn print_model(label: &str, m: &super::model::WorkModel) {
    let n = m.particles.max(1) as f64;
    println!();
    println!(
        "work model, {label}: {}, {}-wide SIMT, {} particles (per particle; a pass run every R steps: per run)",
        m.search_label, m.warp, m.particles
    );
    // As wide as the longest row name (a fused run: its passes joined by '+').
    let w = m
        .passes
        .iter()
        .map(|p| p.pass.len())
        .max()
        .unwrap_or(0)
        .max(18);
    println!(
        "  {:<w$} {:>5} {:>5} {:>8} {:>8} {:>10} {:>10} {:>6} {:>8} {:>8}",
        "pass", "every", "disp", "cand", "kept", "lane-it", "body-it", "SIMT", "B read", "B write"
    );
    for p in &m.passes {
        let l = p.loops;
        let f = |v: Option<u64>| v.map_or("-".to_string(), |x| format!("{:.1}", x as f64 / n));
        println!(
            "  {:<w$} {:>5} {:>5} {:>8} {:>8} {:>10} {:>10} {:>6} {:>8.0} {:>8.0}",
            p.pass,
            p.every,
            p.dispatches,
            f(l.map(|l| l.candidates)),
            f(l.map(|l| l.kept)),
            f(l.map(|l| l.lane_iterations)),
            f(l.map(|l| l.body_lane_iterations)),
            p.simt_efficiency
                .map_or("-".to_string(), |e| format!("{:.2}", e)),
            p.bytes_read as f64 / n,
            p.bytes_written as f64 / n,
        );
    }
    let t = m.totals();
    println!(
        "  per step: {:.2} dispatches; per particle {:.1} candidates, {:.1} kept, {:.1} lane iterations \
         ({:.1} with a body), SIMT efficiency {:.3}, {:.0} bytes",
        t.dispatches,
        t.candidates / n,
        t.kept / n,
        t.lane_iterations / n,
        t.body_lane_iterations / n,
        t.kept / t.lane_iterations.max(1.0),
        t.bytes / n
    );
}

/// Print predicted throughputs (`bench::predict`), each bound in µs per step.
pub fn print_predictions(preds: &[super::predict::Prediction]) {
    println!(
        "  {:<16} {:>9} {:>10} {:>9} {:>10} {:>9} {:>9} {:>12}  binds",
        "device", "rb/step", "memory µs", "issue µs", "dispatch", "host µs", "step µs", "p-steps/s"
    );
    for p in preds {
        println!(
            "  {:<16} {:>9.3} {:>10.1} {:>9.1} {:>10.1} {:>9.1} {:>9.1} {:>12.3e}  {}",
            p.device,
            p.readbacks_per_step,
            p.memory_s * 1e6,
            p.issue_s * 1e6,
            p.dispatch_s * 1e6,
            p.host_s * 1e6,
            p.step_s * 1e6,
            p.particle_steps_per_second,
            p.binding
        );
    }
}

/// The model's check on a measured row: per pass with a neighbour loop, the
/// measured time per step, the model's lane-instructions (loop trips × the
/// test's cost + body trips × the body's, `bench::predict`) and the time per
/// lane-instruction. Counts that describe the work leave the last column about
/// equal across the gather passes.
pub fn print_model_check(r: &BenchRow) {
    let Some(m) = &r.work_model else { return };
    if r.passes.is_empty() {
        return;
    }
    println!();
    println!(
        "model check, {} {} ({}-wide): measured time per pass against the model's lane-instructions",
        r.backend, r.scene, m.warp
    );
    println!(
        "  {:<18} {:>10} {:>8} {:>14} {:>8} {:>16}",
        "pass", "ms/step", "share", "lane-instr", "share", "ps/lane-instr"
    );
    let rows: Vec<(String, f64, f64)> = m
        .passes
        .iter()
        .filter_map(|p| {
            let l = p.loops?;
            let t: f64 = r
                .passes
                .iter()
                .filter(|q| q.name == p.pass)
                .map(|q| q.seconds_per_step)
                .sum();
            let instr = l.lane_iterations as f64 * super::predict::loop_cost(m.search)
                + l.body_lane_iterations as f64 * super::predict::body_cost(&p.pass);
            (t > 0.0).then(|| (p.pass.clone(), t, instr))
        })
        .collect();
    let (tt, ti) = rows
        .iter()
        .fold((0.0, 0.0), |(a, b), (_, t, i)| (a + t, b + i));
    for (name, t, i) in &rows {
        println!(
            "  {:<18} {:>10.2} {:>7.1}% {:>14.3e} {:>7.1}% {:>16.1}",
            name,
            t * 1e3,
            100.0 * t / tt,
            i,
            100.0 * i / ti,
            t / i * 1e12
        );
    }
}
