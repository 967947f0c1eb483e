//! The `rocksph bench` command: its arguments, the size ladder or the feature
//! matrix on the chosen backends, and `--model`'s work model of one case.

use super::*;

#[derive(clap::Args)]
pub struct Args {
    /// cpu, gpu, or (default) both paths on the same scenes in one run, with
    /// the GPU/CPU ratio; auto: the GPU if there is one, else the CPU.
    #[arg(long, value_enum)]
    backend: Option<crate::tools::backend::Backend>,
    /// Write the table as JSON to this file.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
    /// Timed steps per scene (default: about 6e6 particle-steps, 4 to 200 steps).
    #[arg(long)]
    steps: Option<u32>,
    /// Only the 2-D or only the 3-D scenes.
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    dims: Option<u8>,
    /// Instead of the size ladder, the feature matrix: the smallest scene of
    /// each dimension with elastic/damage, energy, heterogeneity and kernel
    /// correction switched on and off, each relative to the plain elastic one.
    #[arg(long)]
    features: bool,
    /// Run every scene this many times, round after round, and report medians
    /// (the feature matrix: medians of per-round ratios to the elastic scene).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeat: u32,
    /// Instead of timing, the work model of CASE (a case file): the work a GPU
    /// step does, per pass, counted on the host with the cell walk and with
    /// Verlet lists, and the throughput predicted for hardware GPUs.
    #[arg(long, value_name = "CASE")]
    model: Option<std::path::PathBuf>,
    /// Override a field of the --model case by its JSON path.
    #[arg(long = "set", value_name = "PATH=VALUE", requires = "model")]
    sets: Vec<String>,
    /// SIMT width of the work model: 32 for NVIDIA warps, 8 for llvmpipe's
    /// 256-bit vectors.
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(1..=1024))]
    warp: u32,
    /// Skin of the modelled Verlet lists, as a fraction of the support 2h
    /// (--model; 0 to 1).
    #[arg(long, default_value_t = crate::cpu::neighbours::VERLET_SKIN)]
    skin: f64,
    /// Steps between rebuilds of the modelled Verlet lists (--model).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..))]
    rebuild_every: u32,
}

/// `rocksph bench --model CASE`: the work model of one case with the cell walk
/// and with Verlet lists, and its predictions (JSON: [`ModelReport`]).
#[derive(Debug, Clone, Serialize)]
pub struct ModelReport {
    pub case: String,
    pub particles: usize,
    pub models: Vec<model::WorkModel>,
    /// Per model, per device: with `rocksph run`'s read-backs (two per
    /// `numerics.dt_every` steps), and with none.
    pub predictions: Vec<predict::Prediction>,
}

fn model_report(
    path: &std::path::Path,
    sets: &[String],
    warp: usize,
    skin: f64,
    rebuild_every: u32,
) -> anyhow::Result<ModelReport> {
    use anyhow::Context;
    if !(0.0..=1.0).contains(&skin) {
        anyhow::bail!("--skin {skin}: the skin is a fraction of the support 2h, from 0 to 1");
    }
    let case =
        Case::from_file(path, sets).with_context(|| format!("reading {}", path.display()))?;
    let sc = Scene::new(&case);
    let state = crate::setup::try_build(&case).map_err(anyhow::Error::msg)?;
    let searches = [
        model::Search::CellWalk,
        model::Search::Verlet {
            skin: skin * sc.kernel.support(),
            rebuild_every,
        },
    ];
    let run_readbacks = 2.0 / case.numerics.dt_every.max(1) as f64;
    let mut models = Vec::new();
    let mut predictions = Vec::new();
    for s in searches {
        let m = model::work_model(&sc, &state, s, warp).map_err(anyhow::Error::msg)?;
        for rb in [run_readbacks, 0.0] {
            predictions.extend(predict::DEVICES.iter().map(|d| predict::predict(&m, d, rb)));
        }
        models.push(m);
    }
    Ok(ModelReport {
        case: path.display().to_string(),
        particles: state.len(),
        models,
        predictions,
    })
}

/// `rocksph bench`: run the scene ladder on the chosen backend, print the table,
/// optionally write it as JSON.
pub fn execute(args: Args) -> anyhow::Result<()> {
    use crate::gpu::{GpuContext, GpuStepper};
    use crate::tools::backend::Backend;
    use anyhow::Context;
    let Args {
        backend,
        json,
        steps,
        dims,
        features,
        repeat,
        model,
        sets,
        warp,
        skin,
        rebuild_every,
    } = args;
    let warp = warp as usize;
    if let Some(path) = model {
        let rep = model_report(&path, &sets, warp, skin, rebuild_every)?;
        for (k, m) in rep.models.iter().enumerate() {
            print_model(&rep.case, m);
            let per = rep.predictions.len() / rep.models.len().max(1);
            println!("  predicted (bench::predict; rb/step: blocking read-backs per step):");
            print_predictions(&rep.predictions[k * per..(k + 1) * per]);
        }
        if let Some(path) = json {
            let text = serde_json::to_vec_pretty(&rep)?;
            crate::output::write_atomic(&path, &text)
                .with_context(|| format!("writing {}", path.display()))?;
            println!("wrote {}", path.display());
        }
        return Ok(());
    }
    let scenes = if features {
        feature_scenes(dims.map(usize::from))?
    } else {
        scenes(dims.map(usize::from))?
    };
    let want_cpu = matches!(backend, None | Some(Backend::Cpu));
    let want_gpu = matches!(backend, None | Some(Backend::Gpu) | Some(Backend::Auto));
    let ctx = if want_gpu {
        match GpuContext::new()? {
            Some(c) => Some(c),
            None if backend == Some(Backend::Gpu) => anyhow::bail!(
                "bench --backend gpu: no GPU adapter found (neither hardware nor software such as lavapipe)"
            ),
            None => {
                eprintln!("warning: no GPU adapter found; benchmarking the CPU path only");
                None
            }
        }
    } else {
        None
    };
    let run_cpu = want_cpu || (backend == Some(Backend::Auto) && ctx.is_none());
    println!(
        "rocksph bench on {} ({} threads), {}{}",
        machine_name(),
        rayon::current_num_threads(),
        utc_date(),
        ctx.as_ref()
            .map(|c| {
                let i = c.backend_info();
                format!("; GPU adapter {} ({}, {})", i.adapter, i.driver, i.api)
            })
            .unwrap_or_default()
    );
    let progress = |r: &BenchRow| {
        eprintln!(
            "measured {} {} ({} particles, {} steps, {:.1} s)",
            r.backend, r.scene, r.particles, r.steps, r.wall_seconds
        )
    };
    let mut rows = Vec::new();
    // Round after round, and within a round scene by scene with both backends
    // in turn, so a long ladder reports early and a slow spell of the machine
    // hits every scene of a round alike. Each round starts one scene later
    // than the one before, so no scene always runs first (cold caches) or
    // always right after the same neighbour.
    for round in 0..repeat {
        if repeat > 1 {
            eprintln!("round {} of {repeat}", round + 1);
        }
        let start = round as usize % scenes.len().max(1);
        for s in scenes[start..].iter().chain(&scenes[..start]) {
            let one = std::slice::from_ref(s);
            let mut measured = Vec::new();
            if run_cpu {
                measured.extend(bench_cpu(one, steps, progress)?);
            }
            if let Some(ctx) = &ctx {
                measured.extend(bench_with(
                    one,
                    steps,
                    warp,
                    |sc| Ok(Box::new(GpuStepper::new(ctx, sc)?) as Box<dyn Benchable>),
                    progress,
                )?);
            }
            rows.extend(measured.into_iter().map(|mut r| {
                r.round = round;
                r
            }));
        }
    }
    let mut report = report(rows);
    let typical = median_rows(&report.rows);
    if features {
        report.features = feature_summary(&report.rows);
        println!();
        if repeat > 1 {
            println!(
                "feature matrix, {repeat} rounds: ratios to the elastic scene of the same round"
            );
        }
        print!("{}", feature_table(&report.features));
        println!();
    }
    if repeat > 1 {
        println!("the median round of each scene:");
    }
    print_table(&typical, &report.scaling);
    print_work(&typical);
    for r in typical.iter().filter(|r| r.work_model.is_some()) {
        if let Some(m) = &r.work_model {
            print_model(&r.scene, m);
            println!(
                "  predicted (bench::predict; rb/step: this bench's blocking read-backs per step):"
            );
            print_predictions(&r.predictions);
        }
        print_model_check(r);
    }
    report.microstructure = microstructure::bench(6.25e-4).map_err(anyhow::Error::msg)?;
    microstructure::print(&report.microstructure);
    if let Some(path) = json {
        let text = serde_json::to_vec_pretty(&report)?;
        crate::output::write_atomic(&path, &text)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `bench --model CASE`: both searches of a small case file, each with
    /// predictions for every device at `rocksph run`'s read-backs and none; the
    /// lists test fewer candidates than the cell walk for the same kept pairs
    /// (per gather pass); a skin outside 0..1 is refused, naming the option.
    #[test]
    fn model_report_of_a_case_file() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join("elastic-modulus-3d.json");
        let rep = model_report(&path, &[], 32, 0.2, 100).expect("model");
        assert_eq!(rep.models.len(), 2);
        assert_eq!(rep.predictions.len(), 2 * 2 * predict::DEVICES.len());
        assert!(rep
            .predictions
            .iter()
            .all(|p| p.particle_steps_per_second > 0.0 && !p.binding.is_empty()));
        let momentum = |m: &model::WorkModel| {
            m.passes
                .iter()
                .find(|p| p.pass == "momentum")
                .and_then(|p| p.loops)
                .expect("a gather loop")
        };
        let (cells, lists) = (momentum(&rep.models[0]), momentum(&rep.models[1]));
        assert_eq!(cells.kept, lists.kept);
        assert!(lists.candidates < cells.candidates);
        let err = model_report(&path, &[], 32, 1.5, 100).expect_err("skin out of range");
        assert!(err.to_string().contains("--skin"));
    }
}
