//! The harness's outputs: `accuracy.csv` (one line per render), `accuracy-bins.csv` (the
//! binned statistics of each render), `accuracy.json` (everything) and `accuracy.md` (the
//! summary tables).

use super::stats::Bin;
use super::sweep::{Part, Row};
use crate::error::Result;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What a summary says about the run itself.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunInfo {
    /// The device.
    pub device: String,
    /// `--quick` or the full sweep.
    pub quick: bool,
    /// Wall seconds of the sweep.
    pub seconds: f64,
    /// The interior margin, pixels.
    pub margin: f64,
    /// Where the time went.
    pub costs: super::sweep::Costs,
}

/// A configuration of the speed-versus-accuracy chart: estimator, kernel, normal setting
/// and size, over the main sweep's scenes.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Config {
    /// The estimator.
    pub estimator: &'static str,
    /// Kernel size.
    pub kernel: u32,
    /// The normal setting's label.
    pub normals: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The median over the scenes of each scene's median relative error of k1 + k2.
    pub error: f64,
    /// The largest of the scenes' 95th percentiles.
    pub p95: f64,
    /// The smallest of the scenes' right-sign fractions.
    pub sign_right: f64,
    /// The median over scenes of the error against the estimator's own quantity.
    pub own_error: f64,
    /// The fastest over the scenes of the descriptor passes' GPU ms (each the fastest of
    /// its frames): the passes do the same work per pixel whatever the scene, and on a
    /// shared CPU the slower samples time other processes.
    pub descriptor_ms: f64,
    /// On the Pareto front of (descriptor_ms, error) at its size.
    pub pareto: bool,
}

/// The median of `values`, the mean of the middle two for an even count (NaN when empty;
/// NaNs sort last).
pub fn median(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// The main sweep's configurations, each over its scenes, Pareto front marked per size.
pub fn configs(rows: &[Row]) -> Vec<Config> {
    let mut out: Vec<Config> = Vec::new();
    for row in rows.iter().filter(|r| r.part == Part::Main) {
        let label = row.normals.label();
        if out.iter().any(|c| {
            (c.estimator, c.kernel, &c.normals, c.width, c.height)
                == (row.estimator, row.kernel, &label, row.width, row.height)
        }) {
            continue;
        }
        let same: Vec<&Row> = rows
            .iter()
            .filter(|r| {
                r.part == Part::Main
                    && (r.estimator, r.kernel, r.width, r.height) == (row.estimator, row.kernel, row.width, row.height)
                    && r.normals == row.normals
            })
            .collect();
        out.push(Config {
            estimator: row.estimator,
            kernel: row.kernel,
            normals: label,
            width: row.width,
            height: row.height,
            error: median(same.iter().map(|r| r.evaluation.sum.median).collect()),
            p95: same.iter().map(|r| r.evaluation.sum.p95).fold(f64::NAN, f64::max),
            sign_right: same.iter().map(|r| r.evaluation.sign_right).fold(f64::NAN, f64::min),
            own_error: median(same.iter().filter_map(|r| r.evaluation.own_sum.map(|o| o.median)).collect()),
            descriptor_ms: same.iter().map(|r| r.descriptor_ms).fold(f64::INFINITY, f64::min),
            pareto: false,
        });
    }
    mark_pareto(&mut out);
    out
}

/// Marks, per image size, the configurations no other beats in both time and error.
fn mark_pareto(configs: &mut [Config]) {
    for i in 0..configs.len() {
        let c = &configs[i];
        let dominated = configs.iter().enumerate().any(|(j, o)| {
            j != i
                && (o.width, o.height) == (c.width, c.height)
                && o.descriptor_ms <= c.descriptor_ms
                && o.error <= c.error
                && (o.descriptor_ms < c.descriptor_ms || o.error < c.error)
        });
        configs[i].pareto = !dominated && c.error.is_finite();
    }
}

fn csv_escape(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.6}")).unwrap_or_default()
}

/// One line per render.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "id,part,scene,density,triangles,noise,view,projection,fov,zoom,width,height,estimator,kernel,normal_mode,sigma,sharpen,threshold,\
         interior,median_rel_error,p95_rel_error,sign_right,principal_median,principal_p95,own_median,own_p95,own_principal_median,own_sign_right,\
         non_finite,coverage_mismatch,descriptor_ms\n",
    );
    for (id, r) in rows.iter().enumerate() {
        let e = &r.evaluation;
        let _ = writeln!(
            s,
            "{id},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.6},{:.6},{:.6},{},{},{},{},{},{},{},{},{:.4}",
            name(&r.part),
            csv_escape(r.scene),
            name(&r.density),
            r.triangles,
            r.noise,
            csv_escape(r.view),
            name(&r.projection),
            r.fov,
            r.zoom,
            r.width,
            r.height,
            r.estimator,
            r.kernel,
            name(&r.normals.mode),
            r.normals.sigma,
            r.normals.sharpen,
            r.threshold,
            e.interior,
            e.sum.median,
            e.sum.p95,
            e.sign_right,
            opt(e.principal.map(|p| p.median)),
            opt(e.principal.map(|p| p.p95)),
            opt(e.own_sum.map(|p| p.median)),
            opt(e.own_sum.map(|p| p.p95)),
            opt(e.own_principal.map(|p| p.median)),
            opt(e.own_sign_right),
            e.non_finite,
            e.coverage_mismatch,
            r.descriptor_ms,
        );
    }
    s
}

/// The binned statistics: one line per render and bin.
pub fn bins_csv(rows: &[Row]) -> String {
    let mut s = String::from("id,axis,lo,hi,count,median_rel_error,p95_rel_error,sign_right,non_finite,w_median\n");
    for (id, r) in rows.iter().enumerate() {
        for (axis, bins) in [("nz", &r.evaluation.by_nz), ("distance", &r.evaluation.by_distance)] {
            for b in bins.iter() {
                let _ = writeln!(
                    s,
                    "{id},{axis},{},{},{},{:.6},{:.6},{:.6},{},{:.4}",
                    b.lo, b.hi, b.error.count, b.error.median, b.error.p95, b.sign_right, b.non_finite, b.w_median
                );
            }
        }
    }
    s
}

/// An enum's serialized name ("main", "fine", "ortho", "smooth").
fn name<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
}

fn pct(v: f64) -> String {
    if v.is_finite() && v < 1e-3 {
        format!("{:.4} %", v * 100.0)
    } else if v.is_finite() {
        format!("{:.2} %", v * 100.0)
    } else if v.is_nan() {
        "-".into()
    } else {
        "inf".into()
    }
}

/// Count-weighted mean of the bins' medians over `rows` (each a scene), per bin.
pub fn pooled_bins(rows: &[&Row], pick: impl Fn(&Row) -> &Vec<Bin>) -> Vec<(f64, f64, f64, f64, usize, usize)> {
    let Some(first) = rows.first() else { return vec![] };
    (0..pick(first).len())
        .map(|k| {
            let (mut err, mut sign, mut n, mut non_finite) = (0.0, 0.0, 0usize, 0usize);
            for r in rows {
                let b = &pick(r)[k];
                non_finite += b.non_finite;
                if b.error.count > 0 && b.error.median.is_finite() {
                    err += b.error.median * b.error.count as f64;
                    sign += b.sign_right * b.error.count as f64;
                    n += b.error.count;
                }
            }
            let b = &pick(first)[k];
            let d = n.max(1) as f64;
            (b.lo, b.hi, if n > 0 { err / d } else { f64::NAN }, if n > 0 { sign / d } else { f64::NAN }, n, non_finite)
        })
        .collect()
}

fn edge(v: f64) -> String {
    if v.is_infinite() {
        "inf".into()
    } else {
        format!("{v}")
    }
}

/// The kernel the per-scene and binned tables use: 5 where the main sweep has it (the
/// default), else its smallest.
pub fn reference_kernel(rows: &[Row]) -> u32 {
    let main = rows.iter().filter(|r| r.part == Part::Main);
    if main.clone().any(|r| r.kernel == 5) {
        5
    } else {
        main.map(|r| r.kernel).min().unwrap_or(5)
    }
}

/// The main sweep's rows at its largest size, the reference kernel and n' = n: one per
/// scene and estimator.
pub fn reference_rows(rows: &[Row]) -> Vec<&Row> {
    let largest = rows.iter().filter(|r| r.part == Part::Main).map(|r| (r.width, r.height)).max();
    let kernel = reference_kernel(rows);
    rows.iter()
        .filter(|r| {
            r.part == Part::Main
                && Some((r.width, r.height)) == largest
                && r.kernel == kernel
                && r.normals.mode == crate::params::NormalMode::None
        })
        .collect()
}

/// The markdown summary.
pub fn markdown(rows: &[Row], info: &RunInfo) -> String {
    let mut s = String::new();
    let estimators: Vec<&str> = {
        let mut v: Vec<&str> = rows.iter().map(|r| r.estimator).collect();
        v.dedup();
        v.sort();
        v.dedup();
        v
    };
    let _ = writeln!(s, "# Curvature accuracy against analytic ground truth\n");
    let _ = writeln!(
        s,
        "{} renders on {}, {} sweep, {:.0} s (meshes {:.0} s, truth {:.0} s, rendering {:.0} s, comparing {:.0} s). Relative error of k1 + k2 (per view unit) over interior pixels \
         (covered in truth and render, at least {} px from the silhouette) whose |k1 + k2| is at least the scene's \
         threshold; sign right on the same pixels. \"Own\": against the quantity the estimator measures (the depth \
         Hessian for hessian and rs, orthographic views only). Per configuration: the median over the scenes of each \
         scene's median, the largest p95, the smallest sign fraction; descriptor ms: the GPU time of the passes \
         between the G-buffer and the shading, the fastest frame over the scenes (the CPU lavapipe runs on is shared).\n",
        rows.len(),
        info.device,
        if info.quick { "quick" } else { "full" },
        info.seconds,
        info.costs.meshes,
        info.costs.truth,
        info.costs.render,
        info.costs.evaluate,
        info.margin
    );
    let largest = rows.iter().filter(|r| r.part == Part::Main).map(|r| (r.width, r.height)).max().unwrap_or((0, 0));
    let _ = writeln!(s, "## Speed against accuracy (front orthographic views, fine meshes)\n");
    let _ = writeln!(s, "| estimator | kernel | normals | size | median error | worst p95 | worst sign right | own median | descriptor ms | Pareto |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for c in configs(rows) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}x{} | {} | {} | {} | {} | {:.3} | {} |",
            c.estimator,
            c.kernel,
            c.normals,
            c.width,
            c.height,
            pct(c.error),
            pct(c.p95),
            pct(c.sign_right),
            pct(c.own_error),
            c.descriptor_ms,
            if c.pareto { "yes" } else { "" }
        );
    }
    let kernel = reference_kernel(rows);
    let _ = writeln!(s, "\n## Per scene ({}x{}, kernel {kernel}, n' = n, front)\n", largest.0, largest.1);
    let _ = writeln!(s, "| scene | estimator | median | p95 | sign right | own median | own p95 | own sign | principal median | non-finite |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    // The rows the heading names: reference_rows' kernel, not a kernel of its own (the
    // quick sweep has no kernel 5, and its table was empty).
    for r in reference_rows(rows) {
        let e = &r.evaluation;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.estimator,
            pct(e.sum.median),
            pct(e.sum.p95),
            pct(e.sign_right),
            pct(e.own_sum.map_or(f64::NAN, |o| o.median)),
            pct(e.own_sum.map_or(f64::NAN, |o| o.p95)),
            pct(e.own_sign_right.unwrap_or(f64::NAN)),
            pct(e.principal.map_or(f64::NAN, |o| o.median)),
            e.non_finite
        );
    }
    for (title, axis) in [("n_z", 0), ("distance to the silhouette (px)", 1)] {
        let _ = writeln!(
            s,
            "\n## Against {title} ({}x{}, kernel {kernel}, n' = n, front; error: count-weighted mean of the scenes' bin medians)\n",
            largest.0, largest.1
        );
        let _ = writeln!(s, "| estimator | bin | pixels | median error | sign right | non-finite |");
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for est in &estimators {
            let picked: Vec<&Row> = reference_rows(rows).into_iter().filter(|r| r.estimator == *est).collect();
            let pooled =
                pooled_bins(&picked, |r| if axis == 0 { &r.evaluation.by_nz } else { &r.evaluation.by_distance });
            for (lo, hi, err, sign, n, non_finite) in pooled {
                let _ = writeln!(
                    s,
                    "| {est} | [{}, {}) | {n} | {} | {} | {non_finite} |",
                    edge(lo),
                    edge(hi),
                    pct(err),
                    pct(sign)
                );
            }
        }
    }
    let _ = writeln!(s, "\n## Noise (displaced meshes, truth the smooth surface; kernel 5)\n");
    let _ = writeln!(s, "| scene | estimator | normals | noise | median | p95 | sign right |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for r in rows.iter().filter(|r| r.part == Part::Noise) {
        let e = &r.evaluation;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.estimator,
            r.normals.label(),
            r.noise,
            pct(e.sum.median),
            pct(e.sum.p95),
            pct(e.sign_right)
        );
    }
    let _ = writeln!(s, "\n## Perspective (kernel 5, n' = n): field of view and distance\n");
    let _ = writeln!(s, "| scene | estimator | fov | zoom | median | p95 | sign right | principal median |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for r in rows.iter().filter(|r| r.part == Part::Perspective) {
        let e = &r.evaluation;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.estimator,
            r.fov,
            r.zoom,
            pct(e.sum.median),
            pct(e.sum.p95),
            pct(e.sign_right),
            pct(e.principal.map_or(f64::NAN, |o| o.median))
        );
    }
    let _ = writeln!(
        s,
        "\n## Level of detail: meshes {}x denser than the fine ones, as built and with --lod auto (orthographic, kernel 5, n' = n)\n",
        super::sweep::LOD_DENSITY * super::sweep::LOD_DENSITY
    );
    let _ = writeln!(s, "| scene | size | lod | triangles | estimator | gbuffer ms | median | p95 | sign right |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for r in rows.iter().filter(|r| r.part == Part::Lod) {
        let e = &r.evaluation;
        let gbuffer = r.passes.iter().find(|(n, _)| n == "gbuffer").map_or(f64::NAN, |p| p.1);
        let _ = writeln!(
            s,
            "| {} | {}x{} | {} | {} | {} | {:.2} | {} | {} | {} |",
            r.scene,
            r.width,
            r.height,
            r.lod,
            r.triangles,
            r.estimator,
            gbuffer,
            pct(e.sum.median),
            pct(e.sum.p95),
            pct(e.sign_right)
        );
    }
    let _ = writeln!(s, "\n## Views and tessellation (orthographic, kernel 5, n' = n)\n");
    let _ = writeln!(s, "| scene | density | triangles | view | estimator | median | p95 | sign right | own median |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for r in rows.iter().filter(|r| r.part == Part::Views) {
        let e = &r.evaluation;
        let _ = writeln!(
            s,
            "| {} | {:?} | {} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.density,
            r.triangles,
            r.view,
            r.estimator,
            pct(e.sum.median),
            pct(e.sum.p95),
            pct(e.sign_right),
            pct(e.own_sum.map_or(f64::NAN, |o| o.median))
        );
    }
    let non_finite: usize = rows.iter().map(|r| r.evaluation.non_finite).sum();
    let mismatch: usize = rows.iter().map(|r| r.evaluation.coverage_mismatch).sum();
    let _ = writeln!(
        s,
        "\n## Stability\n\nCovered pixels with a NaN or infinite curvature, over every render: {non_finite}. \
         Pixels covered in the render but not the truth (or the reverse) more than 1.5 px inside: {mismatch}.",
    );
    s
}

/// Writes the CSVs, the JSON and the markdown into `dir`; returns the paths.
pub fn write(dir: &Path, rows: &[Row], info: &RunInfo) -> Result<Vec<PathBuf>> {
    let paths =
        [dir.join("accuracy.csv"), dir.join("accuracy-bins.csv"), dir.join("accuracy.json"), dir.join("accuracy.md")];
    crate::bench::write_text(&paths[0], &csv(rows))?;
    crate::bench::write_text(&paths[1], &bins_csv(rows))?;
    let json = serde_json::json!({ "run": info, "configs": configs(rows), "rows": rows });
    crate::output::write_json(&paths[2], &json)?;
    crate::bench::write_text(&paths[3], &markdown(rows, info))?;
    Ok(paths.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_of_odd_and_even_counts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(vec![]).is_nan());
    }

    /// A main-sweep row of `scene` at 320x240 with `kernel` and n' = n.
    fn main_row(scene: &'static str, kernel: u32) -> Row {
        use super::super::stats::{ErrorStats, Evaluation};
        let stats = ErrorStats { count: 10, median: 0.01, p95: 0.05 };
        Row {
            part: Part::Main,
            scene,
            density: super::super::scenes::Density::Fine,
            triangles: 100,
            noise: 0.0,
            view: "front",
            projection: crate::scene::Projection::Ortho,
            fov: 45.0,
            zoom: 1.0,
            width: 320,
            height: 240,
            estimator: "hessian",
            kernel,
            normals: super::super::sweep::NormalSetting::NONE,
            lod: crate::scene::lod::Lod::Off,
            threshold: 0.1,
            descriptor_ms: 1.0,
            passes: Vec::new(),
            evaluation: Evaluation {
                sum: stats,
                sign_right: 0.99,
                principal: None,
                own_sum: None,
                own_principal: None,
                own_sign_right: None,
                interior: 10,
                non_finite: 0,
                coverage_mismatch: 0,
                by_nz: Vec::new(),
                by_distance: Vec::new(),
            },
        }
    }

    /// Fails if the per-scene table picks its rows by a kernel of its own (it filtered on
    /// kernel 5, which the quick sweep, kernels 3 and 7, has none of: a header, no rows).
    #[test]
    fn the_per_scene_table_has_the_rows_its_heading_names_in_a_quick_sweep() {
        let rows = vec![main_row("torus", 3), main_row("torus", 7), main_row("sine", 3)];
        let info = RunInfo {
            device: "test".into(),
            quick: true,
            seconds: 1.0,
            margin: 2.0,
            costs: super::super::sweep::Costs::default(),
        };
        let text = markdown(&rows, &info);
        let section = text.split("## Per scene (320x240, kernel 3, n' = n, front)").nth(1).expect("the heading");
        let table: Vec<&str> = section.split("\n## ").next().unwrap().lines().filter(|l| l.starts_with("| ")).collect();
        // The header, then one row per scene at kernel 3.
        assert_eq!(table.len(), 1 + 2, "{section}");
        assert!(table[1].starts_with("| torus | hessian") && table[2].starts_with("| sine | hessian"), "{table:?}");
    }
}
