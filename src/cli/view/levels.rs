//! The viewer's levels of detail: a few simplifications of the loaded model, built and
//! uploaded once when it is loaded, and the one drawn picked by the model's size on
//! screen as the zoom (or the window) changes, so changing level is a pointer swap and no
//! frame waits for a simplification or a check.
//!
//! Under `--lod auto` the check (lod_check::auto) runs once, at the starting view; the
//! levels are lod_check::VIEWER_LEVELS, auto's own choice and the mesh as loaded, and
//! lod_check::share_for_radius says what share a size on screen needs. Under `--lod off`
//! or a budget the one mesh asked for is the only level.

use gbshade::lod_check;
use gbshade::params::{Limits, RenderParams};
use gbshade::passes::GpuMesh;
use gbshade::scene::lod::Lod;
use gbshade::scene::{self, BoundingSphere, LoadReport, Mesh};
use gbshade::{Error, Renderer};

/// One level: its share of the loaded triangles, its triangle count and its mesh on the GPU.
struct Level {
    share: f64,
    triangles: usize,
    /// The `--lod` that draws this level: a budget, or off for the mesh as loaded.
    lod: Lod,
    mesh: GpuMesh,
}

/// The levels of one model, and which one is drawn.
pub struct Levels {
    /// Ascending share; the last is the mesh as loaded (or, without auto, the only one).
    levels: Vec<Level>,
    /// auto's share at the starting view, and the model's radius on screen there (pixels);
    /// None without auto (one level, never switched).
    chosen: Option<(f64, f32)>,
    bounds: BoundingSphere,
    loaded: usize,
    current: usize,
    /// What the load's level of detail did (auto's check at the starting view).
    report: scene::lod::LodReport,
}

impl Levels {
    /// Loads `spec` and builds its levels for `params`' view (auto checked there; the
    /// load report's notes say what it found). The largest level's memory is checked by
    /// `check` before any upload.
    pub fn load(
        renderer: &mut Renderer,
        spec: &str,
        limits: &Limits,
        params: &RenderParams,
        check: impl Fn(&Renderer, &Mesh) -> Result<(), Error>,
    ) -> Result<(Levels, LoadReport), Error> {
        let (mesh, dropped) = scene::load_model_with_crease(spec, limits, params.crease_angle)?;
        // Upright before anything looks at it, as lod_check::load_for_views does.
        let mesh = params.up.orient(mesh);
        let key = format!("{spec}|crease {}", params.crease_angle);
        let (kept, lod) =
            lod_check::apply_cached(renderer, Some(&key), &mesh, params.lod, std::slice::from_ref(params), limits)
                .map_err(|e| match e {
                    Error::Model { message, .. } => Error::model(spec, message),
                    other => other,
                })?;
        check(renderer, &mesh)?;
        let loaded = mesh.triangle_count();
        let bounds = mesh.bounds();
        let auto = params.lod == Lod::Auto && lod.kept_for_valence.is_none() && loaded > 1;
        let mut levels = Vec::new();
        let chosen = if auto {
            let share = kept.triangle_count() as f64 / loaded as f64;
            let radius = params.camera.radius_in_pixels(&bounds, params.width, params.height);
            for &s in lod_check::VIEWER_LEVELS.iter().filter(|&&s| (s - share).abs() > 1e-6) {
                let m = lod_check::level(&mesh, s).mesh;
                if m.triangle_count() < loaded {
                    levels.push((s, Lod::Triangles(lod_check::level_budget(&mesh, s)), m));
                }
            }
            if let Some(budget) = lod.budget.filter(|_| share < 1.0) {
                levels.push((share, Lod::Triangles(budget), kept));
            }
            levels.push((1.0, Lod::Off, mesh));
            levels.sort_by(|a, b| a.0.total_cmp(&b.0));
            Some((share, radius))
        } else {
            levels.push((1.0, params.lod, kept));
            None
        };
        let levels = levels
            .into_iter()
            .map(|(share, lod, m)| Ok(Level { share, triangles: m.triangle_count(), lod, mesh: renderer.upload(&m)? }))
            .collect::<Result<Vec<_>, Error>>()?;
        let mut out = Levels { levels, chosen, bounds, loaded, current: 0, report: lod.clone() };
        out.current = out.pick(params);
        Ok((out, LoadReport { dropped, lod }))
    }

    /// The level `params`' view needs.
    fn pick(&self, params: &RenderParams) -> usize {
        match self.chosen {
            None => self.levels.len() - 1,
            Some((share, radius)) => {
                let now = params.camera.radius_in_pixels(&self.bounds, params.width, params.height);
                let shares: Vec<f64> = self.levels.iter().map(|l| l.share).collect();
                lod_check::pick_level(&shares, lod_check::share_for_radius(share, radius, now))
            }
        }
    }

    /// Picks the level for `params`' view; true when it changed.
    pub fn select(&mut self, params: &RenderParams) -> bool {
        let next = self.pick(params);
        std::mem::replace(&mut self.current, next) != next
    }

    /// The `--lod` that makes `gbshade render` draw the level drawn (a budget, or off):
    /// "copy as command" and the thumbnails' commands print it.
    pub fn lod(&self) -> Lod {
        self.levels[self.current].lod
    }

    /// The load's report with the level drawn now (its triangles and budget): what a
    /// screenshot's frame.json records.
    pub fn report(&self) -> scene::lod::LodReport {
        let level = &self.levels[self.current];
        let budget = match level.lod {
            Lod::Triangles(n) => Some(n),
            _ => None,
        };
        scene::lod::LodReport { triangles_after: level.triangles, budget, ..self.report.clone() }
    }

    /// The mesh drawn.
    pub fn mesh(&self) -> &GpuMesh {
        &self.levels[self.current].mesh
    }

    /// The mesh drawn, the others dropped.
    pub fn into_mesh(mut self) -> GpuMesh {
        self.levels.swap_remove(self.current).mesh
    }

    /// Triangles drawn.
    pub fn triangles(&self) -> usize {
        self.levels[self.current].triangles
    }

    /// What the panel and the title show: the level in use of how many, and its triangles.
    pub fn line(&self) -> String {
        let drawn = self.triangles();
        let share = 100.0 * drawn as f64 / self.loaded.max(1) as f64;
        match self.chosen {
            Some(_) => format!(
                "level of detail {} of {}: {drawn} of {} triangles ({share:.1} %)",
                self.current + 1,
                self.levels.len(),
                self.loaded
            ),
            None => format!("{drawn} of {} triangles ({share:.1} %)", self.loaded),
        }
    }
}
