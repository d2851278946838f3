//! The shading techniques and what they compute, on lavapipe against CPU references and
//! closed forms: Geometry-based Shading and its enhancement, the curvature estimators,
//! Radiance Scaling, light warping, exaggerated shading, 3D unsharp masking, the gradient
//! technique, the Poisson solver, the styles, Theta and the numeric guards.
//!
//! One test binary per area (docs/testing.md): each file below was a binary of its own.

#[path = "../common/mod.rs"]
mod common;

mod blinn_phong;
mod curvature_estimator;
mod default_looks;
mod enhanced_normals_cpu;
mod enhancement;
mod estimators;
mod exaggerated;
mod fold_reference;
mod gbs_end_to_end;
mod gradient_technique;
mod light_warping;
mod numeric_guards;
mod poisson;
mod radiance_scaling;
mod styles;
mod theta;
mod unsharp_radiance;
