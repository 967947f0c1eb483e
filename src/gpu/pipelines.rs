//! The compute pipelines of one shader variant: every entry point of
//! `shaders::PASSES` composed for the variant, validated by naga, with the bind
//! group layouts its reflection gives; and the adapter limits they need.

use super::context::GpuContext;
use super::layout::{StepParams, PARTIAL_VEC4S, STEP_STRIDE};
use super::shaders::{self, BindingKind, BindingUse, Variant, SCAN_BLOCK, WORKGROUP};
use crate::state::SolverError;
use std::collections::HashMap;

/// One compute pipeline with the bind group layouts naga reflection gave it.
pub struct Pipe {
    pub pipeline: wgpu::ComputePipeline,
    pub bgl0: wgpu::BindGroupLayout,
    pub uses: Vec<BindingUse>,
    /// Uses the per-step uniform (group 1).
    pub step: bool,
}

/// The pipelines by (shader file, entry point), and the layout of the per-step
/// uniform (group 1, bound with a dynamic offset).
pub struct Pipelines {
    pub pipes: HashMap<(&'static str, &'static str), Pipe>,
    pub step_bgl: wgpu::BindGroupLayout,
}

impl Pipelines {
    /// Build every pipeline of `variant` on `ctx`, then check the adapter
    /// limits they need (SolverError::Limits, naming the limit).
    pub fn build(ctx: &GpuContext, variant: &Variant) -> Result<Pipelines, SolverError> {
        let device = &ctx.device;
        let step_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("step params"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<StepParams>() as u64
                    ),
                },
                count: None,
            }],
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut pipes = HashMap::new();
        let mut max_storage = 0usize;
        for p in shaders::PASSES {
            let src = variant.compose(p);
            let (module, info) = shaders::validate(&src).map_err(|e| {
                SolverError::Gpu(format!("shader {} does not validate: {e}", p.name))
            })?;
            let sm = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(p.name),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            });
            for &entry in p.entry_points {
                let uses = shaders::reflect(&module, &info, entry)
                    .map_err(|e| SolverError::Gpu(format!("shader {}: {e}", p.name)))?;
                max_storage = max_storage.max(
                    uses.iter()
                        .filter(|u| matches!(u.kind, BindingKind::Storage { .. }))
                        .count(),
                );
                let entries: Vec<wgpu::BindGroupLayoutEntry> = uses
                    .iter()
                    .filter(|u| u.group == 0)
                    .map(|u| wgpu::BindGroupLayoutEntry {
                        binding: u.binding,
                        visibility: wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Buffer {
                            ty: match u.kind {
                                BindingKind::Uniform => wgpu::BufferBindingType::Uniform,
                                BindingKind::Storage { read_only } => {
                                    wgpu::BufferBindingType::Storage { read_only }
                                }
                            },
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        count: None,
                    })
                    .collect();
                let bgl0 = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(entry),
                    entries: &entries,
                });
                let step = uses.iter().any(|u| u.group == 1);
                let layouts: Vec<Option<&wgpu::BindGroupLayout>> = if step {
                    vec![Some(&bgl0), Some(&step_bgl)]
                } else {
                    vec![Some(&bgl0)]
                };
                let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(p.name),
                    bind_group_layouts: &layouts,
                    immediate_size: 0,
                });
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(p.name),
                    layout: Some(&layout),
                    module: &sm,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
                pipes.insert(
                    (p.name, entry),
                    Pipe {
                        pipeline,
                        bgl0,
                        uses,
                        step,
                    },
                );
            }
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(SolverError::Gpu(format!("building the pipelines: {e}")));
        }
        check_pipeline_limits(&ctx.limits, max_storage)?;
        Ok(Pipelines { pipes, step_bgl })
    }

    /// The pipeline of `file::entry`.
    pub fn get(&self, file: &'static str, entry: &'static str) -> Result<&Pipe, SolverError> {
        self.pipes
            .get(&(file, entry))
            .ok_or_else(|| SolverError::Gpu(format!("no pipeline {file}::{entry}")))
    }
}

/// The limits every pipeline needs: storage buffers per stage (`max_storage`,
/// the most any entry point binds), the scan and particle workgroup sizes, the
/// reduction's workgroup memory and the step uniform's offset alignment.
fn check_pipeline_limits(l: &wgpu::Limits, max_storage: usize) -> Result<(), SolverError> {
    let checks: [(&str, u64, u64); 4] = [
        (
            "max_storage_buffers_per_shader_stage",
            max_storage as u64,
            l.max_storage_buffers_per_shader_stage as u64,
        ),
        (
            "max_compute_invocations_per_workgroup",
            SCAN_BLOCK.max(WORKGROUP) as u64,
            l.max_compute_invocations_per_workgroup as u64,
        ),
        (
            "max_compute_workgroup_storage_size",
            (WORKGROUP as u64) * (PARTIAL_VEC4S as u64) * 16,
            l.max_compute_workgroup_storage_size as u64,
        ),
        (
            "min_uniform_buffer_offset_alignment",
            l.min_uniform_buffer_offset_alignment as u64,
            STEP_STRIDE,
        ),
    ];
    for (name, need, have) in checks {
        if need > have {
            return Err(SolverError::Limits(format!(
                "{name}: the solver needs {need}, the adapter allows {have} (short by {})",
                need - have
            )));
        }
    }
    Ok(())
}
