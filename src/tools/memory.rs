//! Resource limits (the memory estimate): estimate the host and GPU memory of a
//! scene from its particle count *before* anything scene-sized is allocated, and
//! refuse with a clear message (the estimate, the limit, what to change) when it
//! does not fit.
//!
//! - The particle count comes from [`crate::setup::particle_count`], which counts
//!   the lattice without building it.
//! - Host bytes ([`MemoryEstimate::cpu_host`], [`MemoryEstimate::gpu_host`]): the
//!   f64 [`ParticleState`](crate::state::ParticleState) copies alive at the peak
//!   (the driver's initial state, the stepper's own, one downloaded for outputs),
//!   the CPU stepper's work arrays and neighbour lists (particles × neighbours per
//!   particle × the size of a pair; the neighbours are the lattice points inside
//!   the kernel support 2h, `π (2h/dx)²` in 2-D and `4/3 π (2h/dx)³` in 3-D), the
//!   GPU path's upload and read-back copies, and a VTK snapshot being encoded.
//!   They are compared with the memory available to the process
//!   ([`host_available`]): `MemAvailable` in `/proc/meminfo` and, where set, the
//!   cgroup (v2) memory limit less its use; where neither is readable the check is
//!   skipped without error. `ROCKSPH_HOST_MEMORY_GIB` states the figure instead
//!   (batch jobs with a memory allowance, tests).
//! - GPU bytes ([`MemoryEstimate::gpu_buffers`]): the rows of the GPU buffer
//!   table (`gpu::buffers::TABLE`) that the scene's shader variant has (the damage
//!   state in utss-damage scenes, the modulus factor with the moduli scatter),
//!   the buffers outside it (scan levels, step uniforms) and one staging buffer
//!   per row a download reads back, all sized as the stepper allocates them. Each is checked against the adapter's
//!   `max_buffer_size`, and each storage buffer against
//!   `max_storage_buffer_binding_size` ([`MemoryEstimate::check_gpu`]).
//! - Total GPU memory: wgpu reports no memory size for hardware adapters, so the
//!   total is checked there only when `ROCKSPH_GPU_MEMORY_GIB` states the card's
//!   memory; otherwise an over-large scene on a real card fails at allocation (an
//!   out-of-memory error that the GPU context turns into an error, not a crash).
//!   A software adapter (`DeviceType::Cpu`, e.g. lavapipe) keeps its buffers in
//!   host memory, so its buffers plus the GPU path's host bytes are checked
//!   against the host memory available.
//!
//! The estimates are estimates: within some tens of per cent of the peak
//! resident memory of a run, meant to catch a scene that is several times too
//! large before it takes the machine down, not to budget the last gigabyte.

use crate::cpu::neighbours::Pair;
use crate::gpu::buffers::{self, Sizes};
use crate::gpu::pack;
use crate::gpu::shaders::Variant;
use crate::state::{Group, ParticleState, Scene, SolverError, Sym6, Vec3};
use std::mem::size_of;
use thiserror::Error;

/// The environment variable that states the host memory available, GiB.
pub const HOST_MEMORY_ENV: &str = "ROCKSPH_HOST_MEMORY_GIB";
/// The environment variable that states the GPU's memory, GiB (wgpu cannot tell).
pub const GPU_MEMORY_ENV: &str = "ROCKSPH_GPU_MEMORY_GIB";

/// A scene that does not fit, or a limit stated wrongly.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct ResourceError(pub String);

/// Which path a host estimate is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    Cpu,
    Gpu,
}

impl Path {
    fn label(self) -> &'static str {
        match self {
            Path::Cpu => "CPU",
            Path::Gpu => "GPU",
        }
    }
}

/// One part of a host estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub name: &'static str,
    pub bytes: u64,
}

/// One GPU buffer of the estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct GpuBuffer {
    pub name: String,
    /// Bytes, rounded as the stepper allocates them.
    pub bytes: u64,
    /// Bound as a storage buffer (then `max_storage_buffer_binding_size` applies).
    pub storage: bool,
}

/// Memory available, and where the figure comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Available {
    pub bytes: u64,
    pub source: String,
}

/// What is known of an adapter's memory (wgpu reports no size for hardware).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GpuMemory {
    /// A software adapter's buffers are host memory: the host memory available.
    pub software_host: Option<Available>,
    /// The card's memory as stated by `ROCKSPH_GPU_MEMORY_GIB`, bytes.
    pub stated: Option<u64>,
}

/// The memory a scene needs, by part, before it is built.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryEstimate {
    pub particles: u64,
    pub dims: usize,
    /// Lattice spacing, m (to suggest a coarser one).
    pub spacing: f64,
    /// Neighbours per particle assumed for the CPU lists.
    pub neighbours: f64,
    pub cpu_host: Vec<Item>,
    pub gpu_host: Vec<Item>,
    pub gpu_buffers: Vec<GpuBuffer>,
}

/// Bytes of one particle in the f64 [`crate::state::ParticleState`].
pub fn state_bytes_per_particle() -> u64 {
    // x0, x, v, surface; rho, mass, energy, mean_stress, damage, plastic_strain,
    // strength_factor, modulus_factor; dev_stress; group; material.
    (4 * size_of::<Vec3>()
        + 8 * size_of::<f64>()
        + size_of::<Sym6>()
        + size_of::<Group>()
        + size_of::<u32>()) as u64
}

/// Neighbours per particle: the lattice volume inside the kernel support 2h (a
/// little above the lattice count of a regular fill; compression adds some).
pub fn neighbours_per_particle(dims: usize, h_over_dx: f64) -> f64 {
    let r = 2.0 * h_over_dx;
    if dims == 2 {
        std::f64::consts::PI * r * r
    } else {
        4.0 / 3.0 * std::f64::consts::PI * r * r * r
    }
}

/// Bytes of a VTK snapshot being written, per particle: its arrays (points,
/// velocity, displacement, the 9-component stress, scalars, ids, connectivity)
/// and the encoded XML (about twice the arrays: the text and its copy).
const VTK_BYTES_PER_PARTICLE: u64 = 3 * (4 * 24 + 72 + 6 * 8 + 2 * 4 + 2 * 8 + 1);

impl MemoryEstimate {
    /// The estimate for `particles` particles of `scene`.
    pub fn of(scene: &Scene, particles: u64) -> MemoryEstimate {
        let n = particles;
        let state = state_bytes_per_particle() * n;
        let nb = neighbours_per_particle(scene.dims, scene.case.particles.h_over_dx);
        let vtk = VTK_BYTES_PER_PARTICLE * n;
        let cpu_host = vec![
            Item {
                name: "initial particle state (held by the driver)",
                bytes: state,
            },
            Item {
                name: "the stepper's particle state",
                bytes: state,
            },
            Item {
                name: "a state downloaded for outputs",
                bytes: state,
            },
            Item {
                name: "CPU work arrays (a, de/dt, drho/dt, B, L)",
                bytes: n * (size_of::<Vec3>() + 2 * 8 + 2 * 72) as u64,
            },
            Item {
                name: "CPU neighbour lists",
                bytes: (n as f64 * (nb * size_of::<Pair>() as f64 + 16.0)) as u64,
            },
            Item {
                name: "neighbour search (cell keys, order, counts)",
                bytes: n * 84,
            },
            Item {
                name: "VTK snapshot being written",
                bytes: vtk,
            },
        ];
        // Upload: the arrays converted to f32 on the host and the same bytes
        // again queued in wgpu's staging until the submission; download: one
        // host copy per row read back, and the order (both from the buffer table).
        let variant = Variant::of(scene);
        let upload_per = upload_bytes_per_particle(scene, &variant);
        let readback_per = download_bytes_per_particle(&variant);
        let gpu_host = vec![
            Item {
                name: "initial particle state (held by the driver)",
                bytes: state,
            },
            Item {
                name: "a state downloaded for outputs",
                bytes: state,
            },
            Item {
                name: "GPU stepper's host copy (x0, ids, masses, damage state)",
                bytes: 88 * n,
            },
            Item {
                name: "upload (f32 arrays and queued writes)",
                bytes: 2 * upload_per * n,
            },
            Item {
                name: "download (read-back copies and order)",
                bytes: (readback_per + 8) * n,
            },
            Item {
                name: "VTK snapshot being written",
                bytes: vtk,
            },
        ];
        MemoryEstimate {
            particles: n,
            dims: scene.dims,
            spacing: scene.dx,
            neighbours: nb,
            cpu_host,
            gpu_host,
            gpu_buffers: gpu_buffers(scene, n),
        }
    }

    /// The host estimate of `path`.
    pub fn host(&self, path: Path) -> &[Item] {
        match path {
            Path::Cpu => &self.cpu_host,
            Path::Gpu => &self.gpu_host,
        }
    }

    /// Total host bytes on `path`.
    pub fn host_bytes(&self, path: Path) -> u64 {
        self.host(path).iter().map(|i| i.bytes).sum()
    }

    /// Total GPU bytes (all buffers).
    pub fn gpu_bytes(&self) -> u64 {
        self.gpu_buffers.iter().map(|b| b.bytes).sum()
    }

    /// The largest GPU buffer (and the largest storage buffer).
    fn largest(&self, storage: bool) -> Option<&GpuBuffer> {
        self.gpu_buffers
            .iter()
            .filter(|b| b.storage || !storage)
            .max_by_key(|b| b.bytes)
    }

    /// A spacing that brings `need` under `limit` (the particle count, and so
    /// each per-particle size, scales as dx^-dims), rounded up, 5 % to spare.
    fn spacing_for(&self, need: u64, limit: u64) -> f64 {
        let f = (need as f64 / limit.max(1) as f64 * 1.05).powf(1.0 / self.dims as f64);
        let dx = self.spacing * f;
        let p = 10f64.powf(dx.log10().floor() - 2.0);
        (dx / p).ceil() * p
    }

    /// Refuse `path` when its host estimate exceeds `available` (no figure: no
    /// check).
    pub fn check_host(
        &self,
        path: Path,
        available: Option<&Available>,
    ) -> Result<(), ResourceError> {
        let Some(a) = available else {
            return Ok(());
        };
        let need = self.host_bytes(path);
        if need <= a.bytes {
            return Ok(());
        }
        let top = self
            .host(path)
            .iter()
            .max_by_key(|i| i.bytes)
            .map(|i| format!(" (the largest part: {} {})", i.name, gib(i.bytes)))
            .unwrap_or_default();
        let other = match path {
            Path::Cpu if self.host_bytes(Path::Gpu) <= a.bytes => {
                " or run it on a GPU (--backend gpu), whose host part fits"
            }
            _ => "",
        };
        Err(ResourceError(format!(
            "the scene does not fit in host memory: {} particles need about {} on the {} path, \
             more than the {} available ({}){top}; nothing was allocated; use a larger particles.spacing \
             (>= {:.3e} m instead of {:.3e} m) or a smaller geometry{other}",
            self.particles,
            gib(need),
            path.label(),
            gib(a.bytes),
            a.source,
            self.spacing_for(need, a.bytes),
            self.spacing,
        )))
    }

    /// Refuse the GPU path when a buffer exceeds the adapter's `limits`
    /// (`max_storage_buffer_binding_size` for storage buffers, `max_buffer_size`
    /// for all), or the total exceeds what `memory` knows of the adapter.
    pub fn check_gpu(&self, limits: &wgpu::Limits, memory: &GpuMemory) -> Result<(), SolverError> {
        let n = self.particles;
        let fix = |need: u64, limit: u64| {
            format!(
                "use a larger particles.spacing (>= {:.3e} m instead of {:.3e} m) or --backend cpu",
                self.spacing_for(need, limit),
                self.spacing
            )
        };
        let checks = [
            (
                true,
                "storage buffer",
                "max_storage_buffer_binding_size",
                limits.max_storage_buffer_binding_size,
            ),
            (false, "buffer", "max_buffer_size", limits.max_buffer_size),
        ];
        for (storage, what, limit_name, limit) in checks {
            if let Some(b) = self.largest(storage).filter(|b| b.bytes > limit) {
                return Err(SolverError::Limits(format!(
                    "{n} particles need a {} {what} '{}' ({} bytes), over the adapter's \
                     {limit_name} = {limit} bytes ({}); nothing was allocated; {}",
                    gib(b.bytes),
                    b.name,
                    b.bytes,
                    gib(limit),
                    fix(b.bytes, limit)
                )));
            }
        }
        let total = self.gpu_bytes();
        if let Some(stated) = memory.stated {
            if total > stated {
                return Err(SolverError::Limits(format!(
                    "{n} particles need about {} of GPU memory, more than the {} stated by {GPU_MEMORY_ENV} \
                     (wgpu reports no memory size for a card); nothing was allocated; {}",
                    gib(total),
                    gib(stated),
                    fix(total, stated)
                )));
            }
        }
        if let Some(a) = &memory.software_host {
            let need = total + self.host_bytes(Path::Gpu);
            if need > a.bytes {
                return Err(SolverError::Limits(format!(
                    "{n} particles need about {} on this software adapter, whose buffers are host memory \
                     ({} of buffers and {} on the host), more than the {} available ({}); nothing was \
                     allocated; {}",
                    gib(need),
                    gib(total),
                    gib(self.host_bytes(Path::Gpu)),
                    gib(a.bytes),
                    a.source,
                    fix(need, a.bytes)
                )));
            }
        }
        Ok(())
    }

    /// A few lines for `rocksph check`.
    pub fn describe(&self) -> String {
        let largest = self
            .largest(false)
            .map(|b| format!(", largest buffer '{}' {}", b.name, gib(b.bytes)))
            .unwrap_or_default();
        format!(
            "  memory (estimate)  host {} on the CPU path ({:.0} neighbours per particle), {} on the GPU path;\n\
             \x20                    GPU buffers {}{largest}",
            gib(self.host_bytes(Path::Cpu)),
            self.neighbours,
            gib(self.host_bytes(Path::Gpu)),
            gib(self.gpu_bytes()),
        )
    }
}

/// Bytes per particle that the GPU upload writes: the buffer-table sizes of the
/// rows `gpu::pack::pack_state` fills for `variant` (found by packing one
/// particle, so the list is the packer's own).
pub fn upload_bytes_per_particle(scene: &Scene, variant: &Variant) -> u64 {
    let one = ParticleState {
        x0: vec![[0.0; 3]],
        x: vec![[0.0; 3]],
        v: vec![[0.0; 3]],
        rho: vec![1.0],
        mass: vec![1.0],
        energy: vec![0.0],
        mean_stress: vec![0.0],
        dev_stress: vec![[0.0; 6]],
        group: vec![Group::Specimen],
        material: vec![0],
        damage: vec![0.0],
        plastic_strain: vec![0.0],
        strength_factor: vec![1.0],
        modulus_factor: vec![1.0],
        surface: vec![[0.0; 3]],
    };
    pack::pack_state(&one, scene, variant)
        .map(|rows| rows.iter().map(|(b, _)| b.bytes_per_particle()).sum())
        .unwrap_or(0)
}

/// Bytes per particle that a GPU download reads back: the buffer-table rows
/// marked `downloaded` that `variant` has.
pub fn download_bytes_per_particle(variant: &Variant) -> u64 {
    buffers::of_variant(variant)
        .filter(|b| b.downloaded)
        .map(|b| b.bytes_per_particle())
        .sum()
}

/// The GPU buffers of `n` particles (see the module doc): the rows of the
/// buffer table the scene's variant has, the buffers outside the table, and
/// one staging buffer per downloaded row.
fn gpu_buffers(scene: &Scene, n: u64) -> Vec<GpuBuffer> {
    let variant = Variant::of(scene);
    // The grid limit every adapter allows (a rounding high at worst).
    let sizes = Sizes::new(n as usize, scene.materials.len(), 65_535)
        .with_list_slots(buffers::list_slots(scene));
    let mut v: Vec<GpuBuffer> = buffers::of_variant(&variant)
        .map(|b| GpuBuffer {
            name: b.name.to_string(),
            bytes: sizes.bytes(b),
            storage: b.kind != buffers::Kind::Uniform,
        })
        .collect();
    v.extend(
        sizes
            .unbound()
            .into_iter()
            .map(|(name, bytes, storage)| GpuBuffer {
                name: name.to_string(),
                bytes,
                storage,
            }),
    );
    // A download maps one staging buffer per array read back, all at once.
    v.extend(
        buffers::of_variant(&variant)
            .filter(|b| b.downloaded)
            .map(|b| GpuBuffer {
                name: format!("staging {}", b.name),
                bytes: b.bytes_per_particle() * n,
                storage: false,
            }),
    );
    v
}

/// Bytes as GiB (or MiB below one GiB) for messages.
pub fn gib(b: u64) -> String {
    let g = b as f64 / (1u64 << 30) as f64;
    if g >= 1.0 {
        format!("{g:.2} GiB")
    } else {
        format!("{:.1} MiB", b as f64 / (1u64 << 20) as f64)
    }
}

/// A GiB figure from an environment variable, if set.
fn env_gib(name: &str) -> Result<Option<u64>, ResourceError> {
    match std::env::var(name) {
        Err(_) => Ok(None),
        Ok(v) => match v.trim().parse::<f64>() {
            Ok(g) if g.is_finite() && g > 0.0 => Ok(Some((g * (1u64 << 30) as f64) as u64)),
            _ => Err(ResourceError(format!(
                "{name} = '{v}' is not a positive number of GiB"
            ))),
        },
    }
}

/// `MemAvailable` of a `/proc/meminfo` text, bytes.
pub fn parse_meminfo(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let mut it = line.split_whitespace().skip(1);
    let kb: u64 = it.next()?.parse().ok()?;
    Some(kb * 1024)
}

/// The host memory this process may still use: `ROCKSPH_HOST_MEMORY_GIB` when
/// set, else the smaller of `MemAvailable` (`/proc/meminfo`) and the cgroup v2
/// limit less its use (`/sys/fs/cgroup/memory.max`, `memory.current`); `None`
/// where none of these can be read (no check then).
pub fn host_available() -> Result<Option<Available>, ResourceError> {
    if let Some(b) = env_gib(HOST_MEMORY_ENV)? {
        return Ok(Some(Available {
            bytes: b,
            source: format!("stated by {HOST_MEMORY_ENV}"),
        }));
    }
    let mut best: Option<Available> = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| parse_meminfo(&t))
        .map(|b| Available {
            bytes: b,
            source: "MemAvailable in /proc/meminfo".into(),
        });
    let read_u64 =
        |p: &str| -> Option<u64> { std::fs::read_to_string(p).ok()?.trim().parse().ok() };
    if let Some(max) = read_u64("/sys/fs/cgroup/memory.max") {
        let used = read_u64("/sys/fs/cgroup/memory.current").unwrap_or(0);
        let left = max.saturating_sub(used);
        if best.as_ref().is_none_or(|b| left < b.bytes) {
            best = Some(Available {
                bytes: left,
                source: "the cgroup memory limit /sys/fs/cgroup/memory.max less its use".into(),
            });
        }
    }
    Ok(best)
}

/// What can be known of an adapter's memory: for a software adapter the host
/// memory available, and the size stated by `ROCKSPH_GPU_MEMORY_GIB` if set.
pub fn gpu_memory(software: bool) -> Result<GpuMemory, ResourceError> {
    Ok(GpuMemory {
        software_host: if software { host_available()? } else { None },
        stated: env_gib(GPU_MEMORY_ENV)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meminfo_is_parsed() {
        let t = "MemTotal:  1000 kB\nMemFree: 10 kB\nMemAvailable:   2048 kB\n";
        assert_eq!(parse_meminfo(t), Some(2048 * 1024));
        assert_eq!(parse_meminfo("MemTotal: 5 kB\n"), None);
    }

    /// A tripwire: 4 Vec3 (96 B), 8 f64 (64 B), a Sym6 (48 B), group and
    /// material (4 B each) = 216 B; a new `ParticleState` field must be counted.
    #[test]
    fn state_bytes_match_the_fields() {
        assert_eq!(state_bytes_per_particle(), 216);
    }

    /// The host transfer sizes follow the buffer table, counted here by hand
    /// from its rows: uploaded for an elastic scene x0m, disp, disp_lo, disp_old,
    /// vel (16 B each), dens (8), stress a/b and their compensation (4 × 16), B
    /// (48), energy and info (4 each), surface (16), perm (4): 228 B; with damage
    /// 16 more (damage 4, εp 8, strength factor 4). Read back: disp, vel, dens,
    /// stress a/b, energy, disp_lo, stress_lo a/b, perm, 128 B, and 12 more with
    /// damage. (The figures written by hand before were 244 and 148 B.)
    #[test]
    fn host_transfers_follow_the_buffer_table() {
        let case = |model: &str| {
            let set = format!("material.model=\"{model}\"");
            crate::case::Case::from_json(include_str!("../../cases/ucs-2d.json"), &[set])
                .expect("case")
        };
        let elastic = Scene::new(&case("elastic"));
        let v = Variant::of(&elastic);
        assert!(!v.damage);
        assert_eq!(
            (
                upload_bytes_per_particle(&elastic, &v),
                download_bytes_per_particle(&v)
            ),
            (5 * 16 + 8 + 4 * 16 + 48 + 4 + 4 + 16 + 4, 128)
        );
        let damage = Scene::new(&case("utss-damage"));
        let v = Variant::of(&damage);
        assert!(v.damage);
        assert_eq!(
            (
                upload_bytes_per_particle(&damage, &v),
                download_bytes_per_particle(&v)
            ),
            (228 + 16, 128 + 12)
        );
    }

    #[test]
    fn neighbour_counts() {
        assert!((neighbours_per_particle(2, 1.0) - 12.566).abs() < 1e-3);
        assert!((neighbours_per_particle(3, 1.2) - 57.9).abs() < 0.1);
    }
}
