//! What the harness renders, and the rendering: estimator x kernel x normal mode x size
//! on every analytic scene (the main sweep, which also times the descriptor passes), and
//! the side sweeps: view directions and tessellation densities, noise against the normal
//! smoothing and sharpening (the paper's Fig. 22), and perspective against field of view
//! and distance (Fig. 11), and the level of detail (`--lod auto` on meshes denser than the
//! image: the curvature's error against the truth and the G-buffer's time, with the mesh as
//! built and as simplified).
//!
//! One Renderer renders everything; each mesh is built and uploaded once and rendered with
//! every variant that uses it, and each truth image is computed once per camera and size.

use super::scenes::{self, Density, Scene};
use super::stats::{self, Estimate, Evaluation, Measures};
use super::truth::{self, Truth};
use crate::error::Result;
use crate::params::{Estimator, NormalMode, PassLayout, RenderParams, Style, Technique};
use crate::renderer::{Renderer, RunOptions};
use crate::scene::lod::{self, Lod, View as LodView};
use crate::scene::{Camera, CameraParams, Projection};
use serde::Serialize;
use std::collections::HashMap;

/// One curvature estimator as the harness selects it.
pub struct EstimatorSpec {
    /// Its `--estimator` name.
    pub name: &'static str,
    /// What its (k_u, k_v) are.
    pub measures: Measures,
    /// The estimator (`name` is its command-line name: a unit test holds them equal).
    pub estimator: Estimator,
    /// Its curvature depends on n' (the normal setting): the sweeps vary the normal
    /// setting only for those that do.
    pub reads_enhanced_normals: bool,
}

/// Every estimator the sweep measures: one line each. `rs` differentiates the softened
/// slope -n_xy / n_z^0.4, which only approximates the depth slope: its "own" comparison
/// against the depth Hessian shows how far.
pub const ESTIMATORS: &[EstimatorSpec] = &[
    EstimatorSpec {
        name: "hessian",
        measures: Measures::DepthHessian,
        estimator: Estimator::Hessian,
        reads_enhanced_normals: true,
    },
    EstimatorSpec {
        name: "rs",
        measures: Measures::DepthHessian,
        estimator: Estimator::Rs,
        reads_enhanced_normals: true,
    },
    EstimatorSpec {
        name: "divergence",
        measures: Measures::Sum,
        estimator: Estimator::Divergence,
        reads_enhanced_normals: true,
    },
    EstimatorSpec {
        name: "shape-operator",
        measures: Measures::Principal,
        estimator: Estimator::ShapeOperator,
        reads_enhanced_normals: true,
    },
    EstimatorSpec { name: "mesh", measures: Measures::Sum, estimator: Estimator::Mesh, reads_enhanced_normals: false },
    // hessian facing the camera, mesh at grazing angles and rims: its (k_u, k_v) are a mix.
    EstimatorSpec { name: "blend", measures: Measures::Sum, estimator: Estimator::Blend, reads_enhanced_normals: true },
];

/// How n' is made: the normal mode and its blur and sharpening.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NormalSetting {
    /// The mode.
    pub mode: NormalMode,
    /// The blur scale sigma (pixels), for smooth and sharpen.
    pub sigma: f32,
    /// lambda_n, for sharpen.
    pub sharpen: f32,
}

impl NormalSetting {
    /// n' = n.
    pub const NONE: NormalSetting = NormalSetting { mode: NormalMode::None, sigma: 1.0, sharpen: 1.0 };

    /// Smoothing at `sigma`.
    pub fn smooth(sigma: f32) -> NormalSetting {
        NormalSetting { mode: NormalMode::Smooth, sigma, sharpen: 1.0 }
    }

    /// Sharpening by `lambda` over a blur of sigma 1.
    pub fn sharpen(lambda: f32) -> NormalSetting {
        NormalSetting { mode: NormalMode::Sharpen, sigma: 1.0, sharpen: lambda }
    }

    /// "none", "smooth s=1", "sharpen l=2".
    pub fn label(&self) -> String {
        match self.mode {
            NormalMode::None => "none".into(),
            NormalMode::Smooth => format!("smooth s={}", self.sigma),
            NormalMode::Sharpen => format!("sharpen l={}", self.sharpen),
        }
    }
}

/// Which part of the sweep a render belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Part {
    /// Estimator x kernel x normal mode x size, front orthographic views, fine meshes,
    /// timed: the speed-versus-accuracy chart.
    Main,
    /// Other view directions and the coarse tessellation.
    Views,
    /// Displaced sphere and torus against sigma and lambda_n.
    Noise,
    /// Perspective against field of view and distance.
    Perspective,
    /// Meshes with several triangles a pixel, drawn as built and with `--lod auto`.
    Lod,
}

/// A named camera placement.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct View {
    /// Its name.
    pub name: &'static str,
    /// The camera.
    pub camera: CameraParams,
}

const fn ortho(name: &'static str, yaw: f32, pitch: f32) -> View {
    View {
        name,
        camera: CameraParams {
            projection: Projection::Ortho,
            yaw,
            pitch,
            zoom: 1.0,
            framing: crate::scene::Framing::Sphere,
            fov_y: 35.0,
            pan: [0.0; 2],
        },
    }
}

/// Straight on: along -z.
pub const FRONT: View = ortho("front", 0.0, 0.0);
/// The other orthographic view directions (height fields seen from above either way).
pub const OTHER_VIEWS: [View; 2] = [ortho("oblique", 30.0, 30.0), ortho("side", 60.0, -20.0)];

/// One render to make and compare.
#[derive(Clone, Debug)]
pub struct Job {
    /// The sweep part.
    pub part: Part,
    /// Index into `scenes::all()`.
    pub scene: usize,
    /// The tessellation.
    pub density: Density,
    /// Its cells along the longer parameter (`Scene::cells`).
    pub cells: u32,
    /// Displacement amplitude, a fraction of the scene's feature size.
    pub noise: f64,
    /// The camera.
    pub view: View,
    /// Image size.
    pub size: (u32, u32),
    /// Index into `ESTIMATORS`.
    pub estimator: usize,
    /// Kernel size.
    pub kernel: u32,
    /// The normal setting.
    pub normals: NormalSetting,
    /// Frames to time.
    pub frames: u32,
    /// Frames rendered before them.
    pub warmup: u32,
    /// The level of detail the mesh is drawn at.
    pub lod: Lod,
}

/// The sweep to run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Every render, grouped so that jobs sharing a mesh are adjacent.
    pub jobs: Vec<Job>,
    /// Interior margin, pixels.
    pub margin: f64,
}

/// Pixels nearer the silhouette than this are not interior: the largest kernel's half
/// width (3) plus the blur's radius at sigma 1 (3), plus 2.
pub const INTERIOR_MARGIN: f64 = 8.0;

impl Plan {
    /// The full sweep (`quick` false) or the reduced one. The side sweeps (views, noise,
    /// perspective) run at the small size: lavapipe's time grows with the pixels, and
    /// the meshes are tessellated in proportion, so what they measure does not change.
    pub fn new(quick: bool) -> Plan {
        let all = scenes::all();
        let index = |name: &str| all.iter().position(|s| s.name == name).expect("scene exists");
        let estimators = 0..ESTIMATORS.len();
        let small = (320, 240);
        let sizes: &[(u32, u32)] = if quick { &[small] } else { &[small, (640, 480)] };
        let kernels: &[u32] = if quick { &[3, 7] } else { &[3, 5, 7] };
        let settings: &[NormalSetting] = if quick {
            &[NormalSetting::NONE, NormalSetting::smooth(1.0)]
        } else {
            &[NormalSetting::NONE, NormalSetting::smooth(1.0), NormalSetting::sharpen(1.0)]
        };
        let mut jobs = Vec::new();
        let job =
            |part, scene: usize, density, noise, view, size: (u32, u32), estimator, kernel, normals, frames: u32| Job {
                part,
                scene,
                density,
                cells: all[scene].cells(density, size.1),
                noise,
                view,
                size,
                estimator,
                kernel,
                normals,
                frames,
                // Timed renders get a warm-up frame first (caches, first-use costs).
                warmup: (part == Part::Main) as u32,
                lod: Lod::Off,
            };
        let frames = if quick { 1 } else { 2 };
        for scene in 0..all.len() {
            for &size in sizes {
                for e in estimators.clone() {
                    for &kernel in kernels {
                        for &normals in settings {
                            if !ESTIMATORS[e].reads_enhanced_normals && normals != NormalSetting::NONE {
                                continue;
                            }
                            jobs.push(job(
                                Part::Main,
                                scene,
                                Density::Fine,
                                0.0,
                                FRONT,
                                size,
                                e,
                                kernel,
                                normals,
                                frames,
                            ));
                        }
                    }
                }
            }
        }
        // Views and the coarse meshes: the estimator alone (kernel 5, n' = n).
        let view_scenes: Vec<usize> =
            if quick { vec![index("torus"), index("sine")] } else { (0..all.len()).collect() };
        for &scene in &view_scenes {
            let views: Vec<(Density, View)> = if quick {
                vec![(Density::Fine, OTHER_VIEWS[0]), (Density::Coarse, FRONT)]
            } else {
                vec![
                    (Density::Fine, OTHER_VIEWS[0]),
                    (Density::Fine, OTHER_VIEWS[1]),
                    (Density::Coarse, FRONT),
                    (Density::Coarse, OTHER_VIEWS[0]),
                ]
            };
            for (density, view) in views {
                for e in estimators.clone() {
                    jobs.push(job(Part::Views, scene, density, 0.0, view, small, e, 5, NormalSetting::NONE, 1));
                }
            }
        }
        // Noise: amplitudes (fractions of the feature size) against the normal settings.
        let amplitudes: &[f64] = if quick { &[0.0, 0.004] } else { &[0.0, 0.001, 0.004] };
        let noise_settings: Vec<NormalSetting> = if quick {
            vec![NormalSetting::NONE, NormalSetting::smooth(2.0), NormalSetting::sharpen(2.0)]
        } else {
            vec![
                NormalSetting::NONE,
                NormalSetting::smooth(1.0),
                NormalSetting::smooth(3.0),
                NormalSetting::sharpen(1.0),
                NormalSetting::sharpen(4.0),
            ]
        };
        for scene in [index("sphere"), index("torus")] {
            for &noise in amplitudes {
                for e in estimators.clone() {
                    for &normals in &noise_settings {
                        if !ESTIMATORS[e].reads_enhanced_normals && normals != NormalSetting::NONE {
                            continue;
                        }
                        jobs.push(job(Part::Noise, scene, Density::Fine, noise, FRONT, small, e, 5, normals, 1));
                    }
                }
            }
        }
        // Perspective: field of view and distance (zoom 1 frames the model at any fov;
        // zoom 0.5 stands twice as far).
        let fovs: &[f32] = if quick { &[20.0, 80.0] } else { &[15.0, 45.0, 90.0] };
        let zooms: &[f32] = if quick { &[1.0] } else { &[0.5, 1.5] };
        for scene in [index("sphere"), index("torus")] {
            for &fov_y in fovs {
                for &zoom in zooms {
                    let camera = CameraParams {
                        projection: Projection::Perspective,
                        yaw: 0.0,
                        pitch: 0.0,
                        zoom,
                        fov_y,
                        ..Default::default()
                    };
                    let view = View { name: "front-perspective", camera };
                    for e in estimators.clone() {
                        jobs.push(job(
                            Part::Perspective,
                            scene,
                            Density::Fine,
                            0.0,
                            view,
                            small,
                            e,
                            5,
                            NormalSetting::NONE,
                            1,
                        ));
                    }
                }
            }
        }
        // Level of detail: each scene tessellated at LOD_DENSITY x its fine density (several
        // triangles a pixel, as a dense scan), as built and with --lod auto: the two exact
        // estimators (so what the error shows is the level of detail's) and the default.
        let lod_sizes: &[(u32, u32)] = if quick { &[small] } else { &[small, (640, 480)] };
        let lod_scenes: Vec<usize> = if quick { vec![index("sine")] } else { (0..all.len()).collect() };
        for &scene in &lod_scenes {
            for &size in lod_sizes {
                for lod in [Lod::Off, Lod::Auto] {
                    for name in ["shape-operator", "mesh", "blend"] {
                        let e = ESTIMATORS.iter().position(|s| s.name == name).expect("estimator");
                        let mut j =
                            job(Part::Lod, scene, Density::Fine, 0.0, FRONT, size, e, 5, NormalSetting::NONE, 2);
                        j.cells *= LOD_DENSITY;
                        (j.lod, j.warmup) = (lod, 1);
                        jobs.push(j);
                    }
                }
            }
        }
        // Adjacent by mesh, then by camera and size (stable: the order above within).
        jobs.sort_by_key(|j| (j.scene, j.cells, j.noise.to_bits(), j.lod, j.size));
        Plan { jobs, margin: INTERIOR_MARGIN }
    }
}

/// How much denser than the fine tessellation the level-of-detail part's meshes are, per
/// parameter (so LOD_DENSITY^2 as many triangles).
pub const LOD_DENSITY: u32 = 3;

/// The render parameters of a job.
pub fn params(job: &Job) -> RenderParams {
    let mut p = RenderParams {
        width: job.size.0,
        height: job.size.1,
        camera: job.view.camera,
        passes: PassLayout::Staged,
        ..Default::default()
    };
    p.technique = Technique::Gbs;
    p.style.style = Style::Curvature;
    p.enhancement.kernel = job.kernel;
    p.enhancement.normal_mode = job.normals.mode;
    p.enhancement.sigma = job.normals.sigma;
    p.enhancement.sharpen = job.normals.sharpen;
    p.enhancement.estimator = ESTIMATORS[job.estimator].estimator;
    p
}

/// One render's result.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// The sweep part.
    pub part: Part,
    /// The scene.
    pub scene: &'static str,
    /// The tessellation.
    pub density: Density,
    /// Triangles drawn.
    pub triangles: usize,
    /// Displacement amplitude (fraction of the feature size).
    pub noise: f64,
    /// The view's name.
    pub view: &'static str,
    /// Orthographic or perspective.
    pub projection: Projection,
    /// Vertical field of view (perspective), degrees.
    pub fov: f32,
    /// Zoom.
    pub zoom: f32,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The estimator.
    pub estimator: &'static str,
    /// Kernel size.
    pub kernel: u32,
    /// The normal setting.
    pub normals: NormalSetting,
    /// The level of detail drawn.
    pub lod: Lod,
    /// The scene's sign and relative-error threshold on |k1 + k2|, per view unit.
    pub threshold: f64,
    /// GPU ms of the passes after the G-buffer and before the shading (the normal blur
    /// and enhancement and the curvature passes), summed per frame: the fastest of the
    /// measured frames (on a shared CPU, lavapipe's slower frames time other processes).
    pub descriptor_ms: f64,
    /// Each pass's median GPU ms.
    pub passes: Vec<(String, f64)>,
    /// The statistics.
    pub evaluation: Evaluation,
}

/// The passes whose GPU time is the descriptor's cost: all but the G-buffer and shading.
pub fn is_descriptor_pass(name: &str) -> bool {
    name != "gbuffer" && !name.starts_with("shade")
}

/// Where the sweep's wall time went, seconds.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Costs {
    /// Building and uploading meshes.
    pub meshes: f64,
    /// Computing the truth images.
    pub truth: f64,
    /// Rendering, reading back included.
    pub render: f64,
    /// Comparing.
    pub evaluate: f64,
}

/// Runs `plan` on `renderer`, calling `step` before each job with a description.
pub fn run(renderer: &mut Renderer, plan: &Plan, mut step: impl FnMut(&str)) -> Result<(Vec<Row>, Costs)> {
    let all = scenes::all();
    let mut costs = Costs::default();
    let clock = std::time::Instant::now;
    let mut rows = Vec::with_capacity(plan.jobs.len());
    let mut i = 0;
    while i < plan.jobs.len() {
        let first = &plan.jobs[i];
        let scene: &Scene = &all[first.scene];
        let started = clock();
        let mesh = scene.mesh(first.cells, first.noise);
        // --lod auto for the first job's view and size (a group shares them: see the key).
        let lod_view = LodView { camera: first.view.camera, width: first.size.0, height: first.size.1 };
        let (mesh, _) = lod::apply(&mesh, first.lod, &[lod_view])?;
        let triangles = mesh.triangle_count();
        let gpu_mesh = renderer.upload(&mesh)?;
        drop(mesh);
        costs.meshes += started.elapsed().as_secs_f64();
        let mut truths: HashMap<String, Truth> = HashMap::new();
        let group_end = plan.jobs[i..]
            .iter()
            .position(|j| {
                let lod_key = |j: &Job| if j.lod == Lod::Off { None } else { Some((j.lod, j.size)) };
                (j.scene, j.cells, j.noise, lod_key(j)) != (first.scene, first.cells, first.noise, lod_key(first))
            })
            .map_or(plan.jobs.len(), |k| i + k);
        for job in &plan.jobs[i..group_end] {
            let est = &ESTIMATORS[job.estimator];
            step(&format!(
                "{} {} {}x{} {} k={} {}",
                scene.name,
                job.view.name,
                job.size.0,
                job.size.1,
                est.name,
                job.kernel,
                job.normals.label()
            ));
            let params = params(job);
            let camera = Camera::framing(&gpu_mesh.bounds, &params.camera, job.size.0, job.size.1);
            let key = format!("{:?} {}x{}", job.view.camera, job.size.0, job.size.1);
            let started = clock();
            let truth =
                truths.entry(key).or_insert_with(|| truth::image(&scene.surface, &camera, job.size.0, job.size.1));
            costs.truth += started.elapsed().as_secs_f64();
            let started = clock();
            let run = RunOptions { warmup: job.warmup, frames: job.frames, read_buffers: true, stats: false };
            let out = renderer.render(&gpu_mesh, &params, &run)?;
            costs.render += started.elapsed().as_secs_f64();
            let started = clock();
            let curvature = out.curvature.as_deref().ok_or_else(|| {
                crate::error::Error::Device(format!("estimator {}: the curvature pass did not run", est.name))
            })?;
            let normal_depth = out.normal_depth.as_deref().expect("read back");
            let height = job.size.1;
            let size = |depth: f32| out.camera.pixel_size(depth, height);
            let estimate = Estimate { curvature, normal_depth, pixel_size: &size, measures: est.measures };
            let evaluation = stats::evaluate(truth, &estimate, plan.margin, scene.threshold);
            costs.evaluate += started.elapsed().as_secs_f64();
            let passes: Vec<(String, f64)> =
                out.timings.passes.iter().map(|(name, s)| (name.clone(), s.median)).collect();
            rows.push(Row {
                part: job.part,
                scene: scene.name,
                density: job.density,
                triangles,
                noise: job.noise,
                view: job.view.name,
                projection: job.view.camera.projection,
                fov: job.view.camera.fov_y,
                zoom: job.view.camera.zoom,
                width: job.size.0,
                height: job.size.1,
                estimator: est.name,
                kernel: job.kernel,
                normals: job.normals,
                lod: job.lod,
                threshold: scene.threshold,
                descriptor_ms: out
                    .frame_times
                    .iter()
                    .map(|f| f.passes.iter().filter(|p| is_descriptor_pass(p.name)).map(|p| p.ms).sum::<f64>())
                    .fold(f64::INFINITY, f64::min),
                passes,
                evaluation,
            });
        }
        i = group_end;
    }
    Ok((rows, costs))
}

#[cfg(test)]
mod tests {
    /// The number before " renders" in `text` after `marker`.
    fn renders_after(text: &str, marker: &str) -> usize {
        let rest =
            &text[text.find(marker).unwrap_or_else(|| panic!("docs/estimators.md: no {marker:?}")) + marker.len()..];
        let number: String = rest.chars().take_while(|c| c.is_ascii_digit() || *c == ',').collect();
        number.replace(',', "").parse().unwrap_or_else(|_| panic!("no number after {marker:?}"))
    }

    /// Fails if the docs' count of renders and the sweep's drift apart (the docs said 244
    /// quick renders where it made 250).
    #[test]
    fn the_docs_count_the_renders_the_sweeps_make() {
        let docs = include_str!("../../docs/estimators.md");
        assert_eq!(renders_after(docs, "`--quick` ("), super::Plan::new(true).jobs.len(), "--quick's renders");
        assert_eq!(renders_after(docs, "The full sweep ("), super::Plan::new(false).jobs.len(), "the full sweep's");
    }

    #[test]
    fn each_estimator_is_named_as_on_the_command_line_and_all_are_swept() {
        for spec in super::ESTIMATORS {
            assert_eq!(spec.name, crate::params::value_name(spec.estimator));
        }
        assert_eq!(super::ESTIMATORS.len(), crate::params::Estimator::ALL.len());
    }
}
