//! The per-particle constitutive update (MODEL.md 4): strain rate for the spatial
//! model, then the elastic (rate-form EOS + Jaumann) step. The damage model of
//! MODEL.md 5 slots in after the elastic trial step.

use crate::case::MaterialModel;
use crate::physics::elastic::{elastic_step, strain_rate, Elastic};
use crate::physics::tensor::Mat3;
use crate::state::{ParticleState, Scene};
use rayon::prelude::*;

pub fn constitutive(scene: &Scene, s: &mut ParticleState, l: &[Mat3], dt: f64) {
    let model = scene.case.material.model;
    let dim = scene.dimension;
    let rotation = scene.numerics.rotation;
    let mats: Vec<Elastic> = scene
        .materials
        .iter()
        .map(|m| Elastic {
            bulk: m.bulk_modulus,
            shear: m.shear_modulus,
        })
        .collect();
    let material = &s.material;
    s.mean_stress
        .par_iter_mut()
        .zip(s.dev_stress.par_iter_mut())
        .enumerate()
        .for_each(|(i, (m, dev))| {
            let mat = mats[material[i] as usize];
            let d = strain_rate(dim, &l[i], mat, *m + dev[2], dt);
            let (m_new, s_new) = elastic_step(*m, dev, &d, &l[i], mat, dt, rotation);
            match model {
                MaterialModel::Elastic | MaterialModel::UtssDamage => {
                    *m = m_new;
                    *dev = s_new;
                }
            }
        });
}
