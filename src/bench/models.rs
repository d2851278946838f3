//! The models a sweep renders: the Table 1 files (tools/fetch-models writes them), a
//! `--model PATH`'s label, and the check that they exist before any GPU work.

use crate::error::{Error, Result};
use crate::scene;
use std::path::Path;

/// One model of the sweep: the label the tables show and what to load.
#[derive(Clone, Debug)]
pub struct ModelSpec {
    /// The label the tables show (the paper's model name for the Table 1 files).
    pub label: String,
    /// What to load: a file path or builtin:NAME.
    pub path: String,
}

/// The four Table 1 cells and the files that stand for them (tools/fetch-models writes
/// them): the paper's Elephant is CGAL's refined_elephant (88 928 triangles against 84 638);
/// Armadillo, Bimba and Vase-lion are stand-ins refined to the paper's exact triangle counts.
pub const TABLE1_MODELS: [(&str, &str); 4] = [
    ("Elephant", "models/elephant.glb"),
    ("Armadillo", "models/table1-armadillo.glb"),
    ("Bimba", "models/table1-bimba.glb"),
    ("Vase-lion", "models/table1-vase-lion.glb"),
];

/// The model of the quick sweep: the real elephant, the smallest Table 1 cell.
pub const QUICK_MODEL: (&str, &str) = TABLE1_MODELS[0];

/// The four Table 1 models (`TABLE1_MODELS`) as specs.
pub fn default_models() -> Vec<ModelSpec> {
    TABLE1_MODELS.iter().map(|&(label, path)| ModelSpec { label: label.into(), path: path.into() }).collect()
}

/// A `--model PATH`'s label: the paper's name when PATH is one of the Table 1 files (so
/// the paper's numbers line up), else the file's stem.
pub fn spec_for_path(path: &str) -> ModelSpec {
    let file = |p: &str| Path::new(p).file_name().map(|f| f.to_os_string());
    let label = TABLE1_MODELS
        .iter()
        .find(|(_, known)| file(known) == file(path))
        .map(|(label, _)| label.to_string())
        .unwrap_or_else(|| {
            path.strip_prefix(scene::BUILTIN_PREFIX)
                .map(str::to_string)
                .or_else(|| Path::new(path).file_stem().map(|s| s.to_string_lossy().into_owned()))
                .unwrap_or_else(|| path.to_string())
        });
    ModelSpec { label, path: path.to_string() }
}

/// Fails, before any GPU work, when a model file is missing, naming the script that fetches it.
pub fn check_models(models: &[ModelSpec]) -> Result<()> {
    let missing: Vec<&ModelSpec> =
        models.iter().filter(|m| !m.path.starts_with(scene::BUILTIN_PREFIX) && !Path::new(&m.path).is_file()).collect();
    if missing.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = missing.iter().map(|m| format!("{} ({})", m.path, m.label)).collect();
    Err(Error::usage(format!(
        "missing model file(s): {}; run tools/fetch-models (it downloads and converts them into models/), or pass --model PATH",
        list.join(", ")
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_files_map_to_the_paper_names() {
        assert_eq!(spec_for_path("models/table1-bimba.glb").label, "Bimba");
        assert_eq!(spec_for_path("/elsewhere/elephant.glb").label, "Elephant");
        assert_eq!(spec_for_path("models/hand.glb").label, "hand");
        assert_eq!(spec_for_path("builtin:relief").label, "relief");
    }
}
