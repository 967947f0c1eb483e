//! `rocksph check`: the case with every default in force, and the derived numbers.

use crate::case::Case;
use crate::state::{Group, Scene};
use std::path::PathBuf;

///
/// Errors where the particles cannot be built (a Voronoi mineral draw that cannot
/// meet its fraction tolerance).
pub fn print_check(case: &Case) -> Result<(), String> {
    let scene = Scene::new(case);
    let particles = crate::setup::particle_count(case);
    let estimate = crate::tools::memory::MemoryEstimate::of(&scene, particles);
    // Build the scene for the group counts only where it fits in memory.
    let fits = crate::tools::memory::host_available()
        .ok()
        .flatten()
        .map(|a| estimate.check_host(crate::tools::memory::Path::Gpu, Some(&a)));
    let state = match &fits {
        Some(Err(_)) => None,
        _ => Some(crate::setup::try_build(case).map_err(|e| e.to_string())?),
    };
    let mat = case.material_properties();
    let materials = &scene.materials;
    let count = |g: Group| {
        state
            .as_ref()
            .map(|s| s.group.iter().filter(|x| **x == g).count().to_string())
            .unwrap_or_else(|| "?".into())
    };
    let dt = scene.at_rest_dt();
    println!(
        "case '{}' is valid. Values in force (defaults filled in):",
        case.name
    );
    match serde_json::to_string_pretty(case) {
        Ok(s) => println!("{s}"),
        Err(e) => println!("(cannot print the case: {e})"),
    }
    println!("resolved material constants:");
    if let Ok(s) = serde_json::to_string_pretty(&mat) {
        println!("{s}");
    }
    if let crate::case::Heterogeneity::Voronoi { minerals, .. } = &case.heterogeneity {
        for (k, (m, props)) in minerals.iter().zip(materials).enumerate() {
            println!("mineral {k} ({}), resolved:", m.mineral.name());
            if let Ok(s) = serde_json::to_string_pretty(props) {
                println!("{s}");
            }
        }
        if let Some(s) = &state {
            let f = crate::setup::microstructure::realised_fractions(
                &s.material,
                &s.group,
                materials.len(),
            );
            println!("  mineral fractions  {f:?} (realised, specimen particles)");
        }
        if let Some(r) = crate::setup::cut::parent_report(case) {
            let r = r.map_err(|e| e.to_string())?;
            let f: Vec<f64> = minerals
                .iter()
                .map(|m| r.fractions[m.mineral.name()])
                .collect();
            // Rounding residue (1e-19 m) shown as 0.
            let offset: Vec<String> = r
                .offset
                .iter()
                .map(|o| format!("{:.6e}", if o.abs() < 1e-15 { 0.0 } else { *o }))
                .collect();
            println!(
                "  parent block       {} lattice points, specimen centre at [{}] m in the parent (offset in force)",
                r.particles,
                offset.join(", ")
            );
            println!(
                "  parent fractions   {f:?} (realised, parent particles; {} mineral draws)",
                r.draws
            );
        }
    }
    println!("derived:");
    if let Some(r) = case.heterogeneity.reference_spacing() {
        let scale: Vec<String> = case
            .heterogeneity
            .strength_shapes()
            .iter()
            .map(|m| {
                let s = crate::setup::heterogeneity::weakest_link_scale(
                    r,
                    scene.dx,
                    case.dimension.dims(),
                    *m,
                );
                format!("{s:.6} (m {m})")
            })
            .collect();
        println!(
            "  weakest-link scale {} (strength factors x (reference_spacing {r:e} m / dx)^(D/m), per material)",
            scale.join(", ")
        );
    }
    println!(
        "  particles          {} (specimen {}, top {}, bottom {})",
        particles,
        count(Group::Specimen),
        count(Group::Top),
        count(Group::Bottom)
    );
    println!("{}", estimate.describe());
    match &fits {
        Some(Err(e)) => println!("  does not fit:      {e}"),
        Some(Ok(())) => {}
        None => println!("  (host memory available unknown: not checked)"),
    }
    let auto = crate::tools::backend::AutoChoice::probe();
    println!("  backend auto       {}", auto.describe());
    println!("  spacing dx         {:.6e} m", scene.dx);
    println!(
        "  smoothing h        {:.6e} m (h/dx = {})",
        scene.h, case.particles.h_over_dx
    );
    println!(
        "  sound speed c      {:.6e} m/s (largest of the materials)",
        scene.max_sound_speed()
    );
    println!(
        "  time step dt       {:.6e} s (cfl {} at rest)",
        dt, case.numerics.cfl
    );
    print_run_limits(case);
    let end_time = case.end_time();
    println!(
        "  steps to end time  {:.0} (at the time step at rest)",
        (end_time / dt).ceil()
    );
    let steps = (end_time / dt).ceil() as u64;
    let steps = case.run.max_steps.map_or(steps, |m| m.min(steps));
    print_snapshot_sizes(&scene, particles, steps, &auto);
    let g = &scene.guard;
    println!(
        "  guard              |v| <= {:.4e} m/s, rho/rho0 in [{}, {}], dt >= {:.4e} s (run.limits)",
        g.max_speed, g.density_ratio[0], g.density_ratio[1], g.min_dt
    );
    println!(
        "  specimen length    {:.6e} m, cross-section {:.6e} m^2",
        scene.specimen_length, scene.cross_section
    );
    let v0 = case.loading.v0();
    if v0 > 0.0 {
        println!(
            "  nominal strain rate {:.6e} 1/s (2 v0 / L)",
            2.0 * v0 / scene.specimen_length
        );
    }
    Ok(())
}

/// The run limits in force: the time cap and where it comes from (given, or
/// derived from the loading), the end strain's time, the post-peak stop, and
/// the warnings on them ([`Case::run_limit_warnings`]).
fn print_run_limits(case: &Case) {
    if let Some(cap) = case.time_cap() {
        println!(
            "  end time           {:.6e} s ({})",
            cap.seconds,
            cap.describe(case)
        );
    }
    if let Some(e) = case.run.end_strain {
        if let Some(t) = case.time_to_strain(e) {
            println!("  end strain         {e} at t = {t:.6e} s (run.end_strain)");
        }
    }
    if let Some(f) = case.run.stop_after_peak_fraction {
        println!(
            "  post-peak stop     when the stress falls below {f} of its peak (run.stop_after_peak_fraction)"
        );
    }
    for w in case.run_limit_warnings() {
        println!("warning: {w}");
    }
}

/// The snapshot precision in force, and the bytes of one snapshot and of the
/// run's snapshots (step 0, every `output.vtk_every` steps, the last) at the
/// steps `steps` the run takes at the time step at rest, before zlib.
fn print_snapshot_sizes(
    scene: &Scene,
    particles: u64,
    steps: u64,
    auto: &crate::tools::backend::AutoChoice,
) {
    use crate::case::VtkPrecision;
    use crate::output::vtk::snapshot_bytes_uncompressed;
    let out = &scene.case.output;
    let every = u64::from(out.vtk_every);
    let count = steps.checked_div(every).map_or(2, |k| k + 2);
    let line = |p: VtkPrecision, why: &str| {
        let one = snapshot_bytes_uncompressed(scene, particles, p);
        println!(
            "  vtk snapshot       {} ({why}): at most {} per snapshot before zlib, {count} snapshots, at most {} for the run",
            format!("{p:?}").to_lowercase(),
            crate::tools::memory::gib(one),
            crate::tools::memory::gib(one * count)
        );
    };
    match out.vtk_precision {
        Some(p) => line(p, "output.vtk_precision"),
        None => {
            let auto_gpu = matches!(auto, crate::tools::backend::AutoChoice::Gpu(_));
            line(
                VtkPrecision::F64,
                if auto_gpu {
                    "default on --backend cpu"
                } else {
                    "default on the cpu, which auto runs on"
                },
            );
            line(
                VtkPrecision::F32,
                if auto_gpu {
                    "default on the gpu, which auto runs on"
                } else {
                    "default on --backend gpu"
                },
            );
        }
    }
    println!(
        "  vtk zlib level     {} (output.vtk_zlib_level; 0: uncompressed)",
        out.vtk_zlib_level
    );
    println!(
        "  vtk fields         {}",
        out.vtk_fields
            .as_ref()
            .map_or("all (output.vtk_fields unset)".to_string(), |f| f
                .join(", "))
    );
}

#[derive(clap::Args)]
pub struct Args {
    case: Option<PathBuf>,
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
}

/// `rocksph check`: load the case, print it.
pub fn execute(args: Args) -> anyhow::Result<()> {
    let case = super::load_case(&args.case, &args.sets)?;
    print_check(&case).map_err(anyhow::Error::msg)
}
