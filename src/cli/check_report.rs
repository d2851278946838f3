//! The report of `gbshade check`: report.md (a table a render a row) and index.html (the
//! same rows with the reference, the new image and FLIP's heat map side by side), in the
//! report's folder with copies of the references and the heat maps, so that the folder
//! alone (a CI artifact) shows everything.

use gbshade::image_diff::Comparison;
use gbshade::{output, Error};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// What became of one render.
pub enum Verdict {
    /// Compared with its reference; `exceeded` names the tolerances it is beyond.
    Compared { comparison: Comparison, exceeded: Vec<String> },
    /// Its reference does not exist.
    Missing,
    /// Written as its reference (`--bless`).
    Blessed,
    /// It could not be rendered or compared.
    Failed(String),
}

/// One render of the report.
pub struct Row {
    pub name: String,
    pub args: Vec<String>,
    pub reference: PathBuf,
    pub new: PathBuf,
    pub verdict: Verdict,
    pub max_mean: f64,
    pub max_p99: f64,
}

impl Row {
    /// Compared and beyond a tolerance.
    pub fn regressed(&self) -> bool {
        matches!(&self.verdict, Verdict::Compared { exceeded, .. } if !exceeded.is_empty())
    }

    fn status(&self) -> String {
        match &self.verdict {
            Verdict::Compared { exceeded, .. } if exceeded.is_empty() => "pass".into(),
            Verdict::Compared { exceeded, .. } => format!("REGRESSED: {}", exceeded.join("; ")),
            Verdict::Missing => "MISSING reference (gbshade check --bless writes it)".into(),
            Verdict::Blessed => "blessed".into(),
            Verdict::Failed(e) => format!("FAILED: {e}"),
        }
    }
}

/// The table printed at the end of a check.
pub fn summary(rows: &[Row]) -> String {
    let mut text = String::from("render                    FLIP mean      p99  result\n");
    for r in rows {
        let (mean, p99) = match &r.verdict {
            Verdict::Compared { comparison: c, .. } => (format!("{:.5}", c.mean), format!("{:.5}", c.p99)),
            _ => ("-".into(), "-".into()),
        };
        let _ = writeln!(text, "{:<24} {mean:>10} {p99:>8}  {}", r.name, r.status());
    }
    let passed = rows.iter().filter(|r| r.status() == "pass").count();
    let _ = writeln!(text, "{passed} of {} renders pass", rows.len());
    text
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Writes the heat maps and the references' copies, report.md and index.html into
/// `dir`; returns the two reports' paths.
pub fn write(dir: &Path, manifest: &Path, rows: &mut [Row]) -> Result<Vec<PathBuf>, Error> {
    for sub in ["reference", "heat"] {
        output::prepare_dir(&dir.join(sub))?;
    }
    let mut md = format!(
        "# gbshade check: {}\n\n| render | result | FLIP mean (max) | p95 | p99 (max) | max | pixels > 0.1 | channel |\n|---|---|---|---|---|---|---|---|\n",
        manifest.display()
    );
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>gbshade check</title>\n<style>\
         body{{font-family:sans-serif}} td,th{{padding:4px 8px;vertical-align:top;text-align:left}} \
         img{{image-rendering:pixelated;max-width:360px}} .bad{{color:#b00;font-weight:bold}}</style></head><body>\n\
         <h1>gbshade check: {}</h1>\n<table>\n<tr><th>render</th><th>reference</th><th>new</th><th>FLIP heat map</th></tr>\n",
        html_escape(&manifest.display().to_string())
    );
    for row in rows.iter() {
        let reference = format!("reference/{}.png", row.name);
        let new = format!("new/{}.png", row.name);
        let heat = format!("heat/{}.png", row.name);
        let have_reference = row.reference.exists();
        if have_reference {
            std::fs::copy(&row.reference, dir.join(&reference)).map_err(|e| Error::io(&row.reference, e))?;
        }
        let mut have_heat = false;
        if let Verdict::Compared { comparison: c, .. } = &row.verdict {
            output::write_png(&dir.join(&heat), c.width, c.height, &c.heat_map_rgba())?;
            have_heat = true;
        }
        let (mean, p95, p99, max, share, channel) = match &row.verdict {
            Verdict::Compared { comparison: c, .. } => (
                format!("{:.5} ({})", c.mean, row.max_mean),
                format!("{:.5}", c.p95),
                format!("{:.5} ({})", c.p99, row.max_p99),
                format!("{:.5}", c.max),
                format!("{:.3} %", 100.0 * c.share_above),
                format!("{}/255", c.max_channel_difference),
            ),
            _ => Default::default(),
        };
        let _ =
            writeln!(md, "| {} | {} | {mean} | {p95} | {p99} | {max} | {share} | {channel} |", row.name, row.status());
        let image = |present: bool, path: &str| {
            if present {
                format!("<td><img src=\"{path}\" alt=\"{path}\"></td>")
            } else {
                "<td>(none)</td>".to_string()
            }
        };
        let class = if row.status() == "pass" { "" } else { " class=\"bad\"" };
        let _ = writeln!(
            html,
            "<tr><td><b>{}</b><br><span{class}>{}</span><br>FLIP mean {mean}<br>p95 {p95}<br>p99 {p99}<br>max {max}<br>\
             pixels over 0.1: {share}<br>largest channel difference: {channel}<br><code>gbshade render {}</code></td>{}{}{}</tr>",
            html_escape(&row.name),
            html_escape(&row.status()),
            html_escape(&row.args.join(" ")),
            image(have_reference, &reference),
            image(row.new.exists(), &new),
            image(have_heat, &heat),
        );
    }
    html += "</table>\n</body></html>\n";
    let (md_path, html_path) = (dir.join("report.md"), dir.join("index.html"));
    std::fs::write(&md_path, md).map_err(|e| Error::io(&md_path, e))?;
    std::fs::write(&html_path, html).map_err(|e| Error::io(&html_path, e))?;
    Ok(vec![md_path, html_path])
}
