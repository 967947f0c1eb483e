//! Particles from a case: lattice fill of the shape, platen layers, loaded arcs,
//! confined side surfaces and the initial velocity field (MODEL.md 8).

pub mod bodies;
pub mod cut;
mod error;
pub mod heterogeneity;
mod lattice;
pub mod microstructure;

pub use error::SetupError;
pub use lattice::fill_shape;

use crate::case::{Case, Geometry, Loading};
use crate::state::{Group, ParticleState, Vec3};

/// Build the initial particle state of a case (all stresses zero, ρ = ρ0); the
/// error says why the heterogeneity could not be drawn (a mineral draw that
/// cannot meet its fraction tolerance, a specimen off or outside its parent
/// block, a Weibull shape rand_distr refuses) and names the field.
pub fn try_build(case: &Case) -> Result<ParticleState, SetupError> {
    let dims = case.dimension.dims();
    let dx = case.particles.spacing;
    let axis = case.dimension.load_axis();
    let materials = case.materials();
    let specimen = fill_shape(&case.geometry, dims, dx);
    let mut groups = vec![Group::Specimen; specimen.len()];
    let mut points = specimen;

    match &case.loading {
        Loading::Platens { layers, .. } => {
            let n_layers = layers.unwrap_or_else(|| default_platen_layers(case));
            let (top, bottom) = platen_layers(&case.geometry, &points, dims, dx, n_layers, axis);
            groups.extend(std::iter::repeat_n(Group::Top, top.len()));
            groups.extend(std::iter::repeat_n(Group::Bottom, bottom.len()));
            points.extend(top);
            points.extend(bottom);
        }
        Loading::Diametral {
            arc_degrees,
            layers,
            ..
        } => {
            if let Geometry::Disc { diameter } = case.geometry {
                let r_out = 0.5 * diameter;
                let half = 0.5 * arc_degrees.to_radians();
                let depth = *layers as f64 * dx;
                for (p, g) in points.iter().zip(groups.iter_mut()) {
                    let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                    let off_axis = p[0].abs().atan2(p[1].abs());
                    if r >= r_out - depth && off_axis <= half {
                        *g = if p[1] > 0.0 {
                            Group::Top
                        } else {
                            Group::Bottom
                        };
                    }
                }
            }
        }
        Loading::Clamped { .. } => {
            if let Some((face, _)) = case.clamp() {
                for (p, g) in points.iter().zip(groups.iter_mut()) {
                    if p[0] < face {
                        *g = Group::Bottom;
                    }
                }
            }
        }
        Loading::None => {}
    }

    let n = points.len();
    let thickness = case.thickness_2d();
    let volume = dx.powi(dims as i32) * thickness;
    let micro = match microstructure::voronoi_params(&case.heterogeneity) {
        Some((p, None)) => Some(microstructure::build(&points, &groups, dims, &p)?),
        Some((p, Some(parent))) => {
            Some(cut::build_cut(&points, &groups, dims, dx, parent, &p)?.micro)
        }
        None => None,
    };
    let material = micro
        .as_ref()
        .map(|m| m.material.clone())
        .unwrap_or_else(|| vec![0; n]);
    let rho0: Vec<f64> = material
        .iter()
        .map(|k| materials[*k as usize].density)
        .collect();
    let mut state = ParticleState {
        x0: points.clone(),
        x: points,
        v: vec![[0.0; 3]; n],
        mass: rho0.iter().map(|r| r * volume).collect(),
        rho: rho0,
        energy: vec![0.0; n],
        mean_stress: vec![0.0; n],
        dev_stress: vec![[0.0; 6]; n],
        group: groups,
        material,
        damage: vec![0.0; n],
        plastic_strain: vec![0.0; n],
        strength_factor: micro
            .map(|m| m.strength_factor)
            .unwrap_or_else(|| vec![1.0; n]),
        modulus_factor: vec![1.0; n],
        surface: vec![[0.0; 3]; n],
    };
    if let Loading::Platens { confinement, .. } = case.loading {
        if confinement > 0.0 {
            mark_side_surfaces(case, &mut state);
        }
    }
    set_initial_velocity(case, &mut state);
    if let crate::case::Heterogeneity::Weibull {
        shape,
        seed,
        normalisation,
        moduli,
        ..
    } = case.heterogeneity
    {
        heterogeneity::weibull_strength(&mut state, shape, seed, normalisation).map_err(
            |source| SetupError::Weibull {
                field: "heterogeneity.shape".into(),
                source,
            },
        )?;
        if let Some(m) = moduli {
            heterogeneity::weibull_moduli(&mut state, &m, seed).map_err(|source| {
                SetupError::Weibull {
                    field: "heterogeneity.moduli.shape".into(),
                    source,
                }
            })?;
        }
    }
    if let Some(r) = case.heterogeneity.reference_spacing() {
        heterogeneity::weakest_link(
            &mut state.strength_factor,
            &state.material,
            &case.heterogeneity.strength_shapes(),
            r,
            dx,
            dims,
        );
    }
    Ok(state)
}

/// The number of particles [`try_build`] makes for `case`, without building them
/// (cheap: no allocation, time proportional to the lattice rows), so that a scene
/// can be sized against the memory before it is allocated (`rocksph check`, `rocksph run`).
/// Equal to `try_build(case)?.len()`.
pub fn particle_count(case: &Case) -> u64 {
    let dims = case.dimension.dims();
    let dx = case.particles.spacing;
    let specimen = lattice::count_shape(&case.geometry, dims, dx);
    let platens = match &case.loading {
        Loading::Platens { layers, .. } => {
            let n_layers = layers.unwrap_or_else(|| default_platen_layers(case)) as u64;
            2 * n_layers * lattice::count_footprint(&case.geometry, dims, dx)
        }
        // Loaded arcs and clamps are specimen particles; no particles are added.
        Loading::Diametral { .. } | Loading::Clamped { .. } | Loading::None => 0,
    };
    specimen + platens
}

/// Enough platen layers to cover the kernel support 2h: `ceil(2h/dx)`.
pub fn default_platen_layers(case: &Case) -> u32 {
    (2.0 * case.particles.h_over_dx - 1e-9).ceil().max(1.0) as u32
}

/// Lattice layers above the highest and below the lowest specimen particle,
/// covering the specimen's lateral footprint (its columns).
fn platen_layers(
    geometry: &Geometry,
    specimen: &[Vec3],
    dims: usize,
    dx: f64,
    layers: u32,
    axis: usize,
) -> (Vec<Vec3>, Vec<Vec3>) {
    let top = specimen.iter().map(|p| p[axis]).fold(f64::MIN, f64::max);
    let bottom = specimen.iter().map(|p| p[axis]).fold(f64::MAX, f64::min);
    // The footprint: the lateral positions of the specimen's columns.
    let mut columns: Vec<Vec3> = Vec::new();
    let footprint = lattice::footprint(geometry, dims, dx);
    for c in footprint {
        columns.push(c);
    }
    let mut t = Vec::new();
    let mut b = Vec::new();
    for k in 1..=layers {
        let k = k as f64;
        for c in &columns {
            let mut p = *c;
            p[axis] = top + k * dx;
            t.push(p);
            let mut q = *c;
            q[axis] = bottom - k * dx;
            b.push(q);
        }
    }
    (t, b)
}

/// Mark the outermost lateral particles of a box or cylinder with their outward
/// area vector (the confining traction acts on it, MODEL.md 8).
fn mark_side_surfaces(case: &Case, state: &mut ParticleState) {
    let dx = case.particles.spacing;
    let dims = case.dimension.dims();
    let t = case.thickness_2d();
    match &case.geometry {
        Geometry::Box { size } => {
            for i in 0..state.len() {
                if state.group[i] != Group::Specimen {
                    continue;
                }
                let p = state.x0[i];
                let mut a = [0.0; 3];
                for d in 0..dims - 1 {
                    let half = 0.5 * size[d];
                    let face = if dims == 2 { dx * t } else { dx * dx };
                    if p[d] > half - dx {
                        a[d] = face;
                    } else if p[d] < -half + dx {
                        a[d] = -face;
                    }
                }
                state.surface[i] = a;
            }
        }
        Geometry::Cylinder { diameter, height } => {
            let r_out = 0.5 * diameter;
            let ring: Vec<usize> = (0..state.len())
                .filter(|&i| {
                    let p = state.x0[i];
                    state.group[i] == Group::Specimen
                        && (p[0] * p[0] + p[1] * p[1]).sqrt() > r_out - dx
                })
                .collect();
            let area = std::f64::consts::PI * diameter * height / ring.len().max(1) as f64;
            for i in ring {
                let p = state.x0[i];
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                state.surface[i] = [area * p[0] / r, area * p[1] / r, 0.0];
            }
        }
        Geometry::Disc { .. } | Geometry::Bodies { .. } => {}
    }
}

fn set_initial_velocity(case: &Case, state: &mut ParticleState) {
    let v0 = case.initial.velocity.clone().unwrap_or_default();
    let g = case.initial.velocity_gradient.clone();
    let mode = case.initial.mode.as_ref().zip(case.clamp());
    let per_body = match &case.geometry {
        Geometry::Bodies { bodies } => bodies::body_velocities(bodies, case.particles.spacing),
        _ => Vec::new(),
    };
    if v0.is_empty() && g.is_none() && mode.is_none() && per_body.is_empty() {
        return;
    }
    let axis = case.dimension.load_axis();
    for i in 0..state.len() {
        if state.group[i] != Group::Specimen {
            continue;
        }
        let x = state.x0[i];
        let mut v = [0.0; 3];
        v[..v0.len()].copy_from_slice(&v0);
        if let Some(g) = &g {
            for (a, row) in g.iter().enumerate() {
                for (b, gab) in row.iter().enumerate() {
                    v[a] += gab * x[b];
                }
            }
        }
        if let Some((m, (face, free))) = mode {
            v[axis] += m.velocity(x[0] - face, free);
        }
        if let Some(vb) = per_body.get(i) {
            for (a, b) in v.iter_mut().zip(vb) {
                *a += b;
            }
        }
        state.v[i] = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(json: &str) -> Case {
        Case::from_json(json, &[]).expect("valid case")
    }

    /// Particle counts of the thesis scenes (MODEL.md 11): 9375 (UCS 2-D),
    /// 12 281 (Brazilian disc) and 241 152 (3-D cylinder) specimen particles.
    #[test]
    fn thesis_particle_counts() {
        for (geom, dim, dx, expect) in [
            (
                r#"{"shape":"box","size":[0.05,0.03]}"#,
                "2d-plane-stress",
                4e-4,
                9375usize,
            ),
            (
                r#"{"shape":"disc","diameter":0.05}"#,
                "2d-plane-stress",
                4e-4,
                12281,
            ),
            (
                r#"{"shape":"cylinder","diameter":0.05,"height":0.03}"#,
                "3d",
                6.25e-4,
                241152,
            ),
        ] {
            let c = case(&format!(
                r#"{{"name":"t","dimension":"{dim}","geometry":{geom},"particles":{{"spacing":{dx}}},
                "material":{{"preset":"granite","model":"elastic"}},"loading":{{"kind":"none"}},
                "run":{{"end_time":1e-5}}}}"#
            ));
            let s = try_build(&c).expect("build");
            assert_eq!(s.len(), expect, "{geom}");
        }
    }

    /// Platens: 2 layers (h = dx) of the specimen's columns on each side.
    #[test]
    fn platens_cover_the_footprint() {
        let c = case(
            r#"{"name":"t","dimension":"2d-plane-strain","geometry":{"shape":"box","size":[0.01,0.02]},
            "particles":{"spacing":1e-3},"material":{"preset":"granite","model":"elastic"},
            "loading":{"kind":"platens","v0":0.1},"run":{"end_time":1e-5}}"#,
        );
        let s = try_build(&c).expect("build");
        let top = s.group.iter().filter(|g| **g == Group::Top).count();
        let bottom = s.group.iter().filter(|g| **g == Group::Bottom).count();
        assert_eq!((top, bottom), (20, 20));
        assert_eq!(s.len(), 200 + 40);
        let ymax = s.x.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        assert!((ymax - (0.01 - 0.5e-3 + 2e-3)).abs() < 1e-12);
    }
}
