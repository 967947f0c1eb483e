//! Platen particles as a wall boundary (the solid analogue of Adami, Hu & Adams
//! 2012, J. Comput. Phys. 231, 7057-7075, eqs. 22-23 and 27 without the body-force
//! term). Used in platen scenes only; loaded specimen particles (diametral arcs)
//! are ordinary particles with a prescribed axial velocity.
//!
//! * `boundary_stress` (before `momentum`): a platen particle takes the stress
//!   extrapolated from its specimen neighbours,
//!   `σ_w = Σ_f σ_f W_wf / Σ_f W_wf`, so the traction is continuous across the
//!   face (a rigid platen has no strain of its own to compute a stress from). For
//!   a laterally free (frictionless) platen the shear components on the face
//!   (those that pair the load axis with a lateral axis) are mirrored, `σ_w,an =
//!   −σ̄_an`: the stress is extended oddly across the face, so the face carries no
//!   shear traction. Copied evenly they would be transmitted: a frictionless
//!   platen would then push a specimen that is not mirror-symmetric (Weibull,
//!   minerals) sideways as a whole (measured on a quartz/biotite block: 1.7 m/s,
//!   140 v0, by the end of a slow compression).
//! * `boundary_velocity` (after `integrate_velocity`): a platen particle's
//!   velocity in the sums is the ghost velocity that puts the prescribed motion on
//!   the platen's *face* rather than on its first particle row:
//!   `v_w = 2 v_platen − ṽ`, `ṽ = Σ_f v_f W_wf / Σ_f W_wf`, along the load axis
//!   and, for a laterally fixed (bonded) platen, laterally; a laterally free
//!   platen takes `ṽ` laterally (free slip). The platen particles themselves move
//!   rigidly with the prescribed speed (`integrate_state`).
//!
//! Measured on a 16 x 32-particle plane-stress block: with the platen particles'
//! stress evolved from their own velocity gradient the apparent modulus was 5.6 %
//! low; with the extrapolated stress alone 3.0 % low (the prescribed motion then
//! acts one row beyond the face: a deformable length L + dx); with both, see
//! VALIDATION.md.

use super::neighbours::Neighbours;
use crate::physics::tensor::v3;
use crate::state::{Group, ParticleState, Sym6, Vec3};
use glam::{BVec3, DVec3};
use rayon::prelude::*;

/// Kernel-weighted mean over the specimen neighbours of particle `i`, of whatever
/// `f` extracts; `None` when no specimen particle is within the support, or when
/// their summed weight is below [`NEGLIGIBLE_WEIGHT`] of the largest weight among
/// all of `i`'s neighbours. Without that floor, a platen particle whose only
/// specimen "neighbour" sits at r = 2h to the last bit (a lattice pair two layers
/// apart, W ~ 1e-57 αD) took that neighbour's full value or nothing, depending on
/// how r² < 4h² rounded; the GPU (f32) and the CPU (f64) then disagreed on the
/// outer platen layer's stress and ghost velocity by 100 %.
/// Relative weight below which a kernel-weighted mean is treated as empty.
pub const NEGLIGIBLE_WEIGHT: f64 = 1e-9;

fn specimen_mean<const K: usize>(
    s: &ParticleState,
    nb: &Neighbours,
    i: usize,
    f: impl Fn(usize) -> [f64; K],
) -> Option<[f64; K]> {
    let mut wsum = 0.0;
    let mut wmax = 0.0f64;
    let mut acc = [0.0; K];
    for p in nb.of(i) {
        let j = p.j as usize;
        wmax = wmax.max(p.w);
        if s.group[j] != Group::Specimen {
            continue;
        }
        wsum += p.w;
        for (a, v) in acc.iter_mut().zip(f(j)) {
            *a += p.w * v;
        }
    }
    (wsum > 0.0 && wsum > NEGLIGIBLE_WEIGHT * wmax).then(|| acc.map(|a| a / wsum))
}

/// The components of a `Sym6` shear `[xy, yz, zx]` (indices 3, 4, 5) that pair the
/// load axis `axis` with a lateral axis.
pub fn face_shear(axis: usize) -> [bool; 3] {
    [axis != 2, axis != 0, axis != 1]
}

/// Platen stress from the specimen (zero beyond every specimen particle's
/// support); with `lateral_fixed` false, the face shear mirrored (free slip).
pub fn boundary_stress(s: &mut ParticleState, nb: &Neighbours, axis: usize, lateral_fixed: bool) {
    let flip = face_shear(axis).map(|f| if f && !lateral_fixed { -1.0 } else { 1.0 });
    let updates: Vec<(usize, [f64; 7])> = (0..s.len())
        .into_par_iter()
        .filter(|&i| s.group[i].is_prescribed())
        .map(|i| {
            let m = specimen_mean(s, nb, i, |j| {
                let d = s.dev_stress[j];
                [s.mean_stress[j], d[0], d[1], d[2], d[3], d[4], d[5]]
            });
            (i, m.unwrap_or([0.0; 7]))
        })
        .collect();
    for (i, m) in updates {
        s.mean_stress[i] = m[0];
        let d: Sym6 = [
            m[1],
            m[2],
            m[3],
            flip[0] * m[4],
            flip[1] * m[5],
            flip[2] * m[6],
        ];
        s.dev_stress[i] = d;
    }
}

/// The prescribed (rigid) velocity of a platen particle of group `g`.
pub fn platen_velocity(g: Group, speed: f64, axis: usize) -> DVec3 {
    let mut v = DVec3::ZERO;
    v[axis] = if g == Group::Top { -speed } else { speed };
    v
}

/// Ghost velocities of the platen particles from the specimen's `v^{n+½}`.
pub fn boundary_velocity(
    s: &mut ParticleState,
    nb: &Neighbours,
    speed: f64,
    axis: usize,
    lateral_fixed: bool,
) {
    // The components that take the ghost velocity: the load axis, and the lateral
    // ones of a bonded platen; the others keep ṽ (free slip).
    let mirrored = if lateral_fixed {
        BVec3::TRUE
    } else {
        BVec3::new(axis == 0, axis == 1, axis == 2)
    };
    let updates: Vec<(usize, Vec3)> = (0..s.len())
        .into_par_iter()
        .filter(|&i| s.group[i].is_prescribed())
        .map(|i| {
            let wall = platen_velocity(s.group[i], speed, axis);
            let ghost = match specimen_mean(s, nb, i, |j| s.v[j]).map(v3) {
                None => wall,
                Some(vt) => DVec3::select(mirrored, 2.0 * wall - vt, vt),
            };
            (i, ghost.to_array())
        })
        .collect();
    for (i, v) in updates {
        s.v[i] = v;
    }
}
