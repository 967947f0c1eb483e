//! Throughput predicted from a [`WorkModel`] for a hardware GPU: four bounds
//! on the time of a step, each from the counts and a stated device figure.
//!
//! - **memory**: the bytes each pass reads and writes at `BANDWIDTH_FRACTION`
//!   of the data sheet's DRAM bandwidth;
//! - **lane issue**: lane-instructions at the SM count × 128 lanes (4 warp
//!   schedulers issuing one 32-lane instruction a clock) × boost clock, with
//!   [`loop_cost`] instructions per loop trip and [`body_cost`] per body
//!   trip (hand counts of the WGSL, see each constant), full occupancy and no
//!   stalls (so an optimistic bound);
//! - **dispatch**: `DISPATCH_US` per dispatch (a dependent dispatch drains the
//!   GPU before the next starts);
//! - **host**: blocking read-backs per step × `ROUND_TRIP_US`.
//!
//! A pass takes the larger of its memory and issue times (they overlap); the
//! step is the sum over passes plus the dispatch and host terms, which do not
//! overlap with the work in today's stepper.

use super::model::{Search, WorkModel};
use serde::Serialize;

/// A GPU's figures from its vendor's data sheet.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Device {
    pub name: &'static str,
    pub sms: u32,
    /// Boost clock, GHz.
    pub clock_ghz: f64,
    /// DRAM bandwidth, GB/s.
    pub bandwidth_gbs: f64,
    /// FP32 rate, TFLOP/s (for reference: 2 × 128 lanes × SMs × clock).
    pub fp32_tflops: f64,
    pub source: &'static str,
}

/// NVIDIA H100 SXM5 80 GB: 132 SMs, 1.98 GHz boost, HBM3 3.35 TB/s, FP32
/// 67 TFLOP/s (NVIDIA H100 Tensor Core GPU datasheet; NVIDIA H100 whitepaper
/// for the SM count and clock).
pub const H100_SXM: Device = Device {
    name: "H100 SXM5 80GB",
    sms: 132,
    clock_ghz: 1.98,
    bandwidth_gbs: 3350.0,
    fp32_tflops: 67.0,
    source: "NVIDIA H100 datasheet (SXM5: 3.35 TB/s, FP32 67 TFLOPS), H100 whitepaper (132 SMs)",
};

/// NVIDIA GeForce RTX 4090: 128 SMs, 2.52 GHz boost, GDDR6X 1 008 GB/s,
/// FP32 82.6 TFLOP/s (NVIDIA Ada Lovelace architecture whitepaper, Table 1).
pub const RTX_4090: Device = Device {
    name: "RTX 4090",
    sms: 128,
    clock_ghz: 2.52,
    bandwidth_gbs: 1008.0,
    fp32_tflops: 82.6,
    source: "NVIDIA Ada GPU architecture whitepaper (128 SMs, 2520 MHz, 1008 GB/s, 82.6 TFLOPS)",
};

/// The devices the bench predicts for.
pub const DEVICES: [Device; 2] = [H100_SXM, RTX_4090];

/// Share of the peak DRAM bandwidth a streaming kernel reaches (STREAM-like
/// copies reach 80-90 % on both cards; 0.7 leaves room for the gathers'
/// cache misses).
pub const BANDWIDTH_FRACTION: f64 = 0.7;
/// Per dependent dispatch, µs: launch and drain of a Vulkan compute dispatch
/// behind a barrier (a few µs on current NVIDIA drivers; not measured here).
pub const DISPATCH_US: f64 = 4.0;
/// Per blocking read-back, µs: submit, fence wait, map and copy of a small
/// buffer (the 327 KB diagnostics add about 30 µs at PCIe rates).
pub const ROUND_TRIP_US: f64 = 100.0;

/// Lane-instructions per trip of a loop, the pair test alone: the cell walk
/// (load sorted[k], j ≠ i, load and compare the candidate's cell, load x0 and
/// u, six subtractions, the dot product, the r² test, the loop counter and
/// two branches: about 24), a list (the entry, x0, u, the vector and r² test,
/// the counter: about 16).
pub fn loop_cost(search: Search) -> f64 {
    match search {
        Search::CellWalk => 24.0,
        Search::Verlet { .. } => 16.0,
    }
}
/// Lane-instructions of a pass's pair body (run for the whole group when a
/// lane keeps its pair), hand counts of the WGSL: the kernel gradient (≈ 15,
/// a square root and a division), then momentum: the neighbour's σ/ρ²,
/// B_j and ρ_j loads and the two Bᵀ∇W and σ·g products, viscosity (≈ 110);
/// energy (≈ 120); correction: the outer product x_ij ⊗ ∇W (≈ 40);
/// velocity gradient: v_ij ⊗ B∇W and ρ̇ (≈ 60); boundary stress/velocity:
/// kernel weight and weighted sums (≈ 45 / 40); smoothing (≈ 40); Shepard
/// (≈ 25); the list build: the append (≈ 8). ±50 %: these are estimates, the
/// trip counts are not.
pub fn body_cost(pass: &str) -> f64 {
    match pass {
        "momentum" => 110.0,
        "energy" => 120.0,
        "correction" => 40.0,
        "velocity_gradient" => 60.0,
        "boundary_stress" => 45.0,
        "boundary_velocity" => 40.0,
        "smoothing" => 40.0,
        "shepard" => 25.0,
        "build_lists" => 8.0,
        _ => 0.0,
    }
}

/// The predicted time of one step and its parts.
#[derive(Debug, Clone, Serialize)]
pub struct Prediction {
    pub device: &'static str,
    /// Host blocking read-backs per step assumed.
    pub readbacks_per_step: f64,
    /// Each bound alone, s per step.
    pub memory_s: f64,
    pub issue_s: f64,
    pub dispatch_s: f64,
    pub host_s: f64,
    /// Σ_pass max(memory, issue) + dispatch + host, s per step.
    pub step_s: f64,
    pub particle_steps_per_second: f64,
    /// The largest of the four parts.
    pub binding: &'static str,
}

/// Predict the step time of `m` on `d` with `readbacks_per_step` blocking
/// read-backs per step.
pub fn predict(m: &WorkModel, d: &Device, readbacks_per_step: f64) -> Prediction {
    let bw = d.bandwidth_gbs * 1e9 * BANDWIDTH_FRACTION;
    let lanes_per_s = d.sms as f64 * 128.0 * d.clock_ghz * 1e9;
    let (mut memory, mut issue, mut work) = (0.0, 0.0, 0.0);
    for p in &m.passes {
        let f = 1.0 / p.every.max(1) as f64;
        let mem = (p.bytes_read + p.bytes_written) as f64 / bw * f;
        let iss = p.loops.map_or(0.0, |l| {
            // The list build walks cells whatever the gathers loop over.
            let cost = if p.pass == "build_lists" {
                loop_cost(Search::CellWalk)
            } else {
                loop_cost(m.search)
            };
            (l.lane_iterations as f64 * cost + l.body_lane_iterations as f64 * body_cost(&p.pass))
                / lanes_per_s
                * f
        });
        memory += mem;
        issue += iss;
        work += f64::max(mem, iss);
    }
    let dispatch = m.totals().dispatches * DISPATCH_US * 1e-6;
    let host = readbacks_per_step * ROUND_TRIP_US * 1e-6;
    let step = work + dispatch + host;
    let parts = [
        ("memory", memory),
        ("lane issue", issue),
        ("dispatch", dispatch),
        ("host round trips", host),
    ];
    let binding = parts
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or("", |p| p.0);
    Prediction {
        device: d.name,
        readbacks_per_step,
        memory_s: memory,
        issue_s: issue,
        dispatch_s: dispatch,
        host_s: host,
        step_s: step,
        particle_steps_per_second: m.particles as f64 / step.max(1e-30),
        binding,
    }
}
