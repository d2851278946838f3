//! What a frame renders: one triangle mesh, a camera, directional lights. Nothing more.

mod accessor;
pub mod builtin;
pub mod camera;
pub mod clean;
pub mod framing;
pub mod gather;
pub mod gltf_loader;
pub mod light;
pub mod limits;
pub mod lod;
pub mod mesh;
pub mod mesh_curvature;
pub mod normals;
pub mod obj;
pub mod ply;
pub mod stl;

pub use camera::{Camera, CameraParams, Framing, Projection};
pub use light::{DirectionalLight, MAX_LIGHTS};
pub use limits::Limits;
pub use mesh::{BoundingSphere, Mesh};

use crate::error::{Error, Result};

use std::path::Path;

/// The prefix that names a procedural mesh instead of a file.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// The model file extensions gbshade reads, as the messages list them.
pub const EXTENSIONS: &[&str] = &["gltf", "glb", "obj", "ply", "stl"];

/// Loads `builtin:NAME` or a model file within the default limits.
pub fn load_model(spec: &str) -> Result<Mesh> {
    load_model_with_limits(spec, &Limits::default())
}

/// What a load did to the file's triangles, for the CLI.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LoadReport {
    /// Triangles dropped at load (degenerate, duplicate).
    pub dropped: clean::Dropped,
    /// The level of detail applied after it.
    pub lod: lod::LodReport,
}

impl LoadReport {
    /// The lines the CLI prints after a load (without the model's name): the triangles
    /// dropped, if any, and what the level of detail did, unless it was off.
    pub fn notes(&self) -> Vec<String> {
        let lod_asked = self.lod.lod != lod::Lod::Off.to_string();
        self.dropped.line().into_iter().chain(lod_asked.then(|| self.lod.line())).collect()
    }
}

/// Loads `builtin:NAME` or a `.gltf`, `.glb`, `.obj`, `.ply` or `.stl` file (by its
/// extension, in any case), refusing models over `limits`, and validates the result:
/// nothing this returns can make the GPU read out of bounds. Normals the file lacks are
/// split at the default crease angle (`normals::DEFAULT_CREASE_ANGLE`). The triangles come in
/// meshoptimizer's vertex-cache order (`mesh::vertex_cache_order`): on lavapipe that made
/// the G-buffer pass 9 % (elephant) to 25 % (345 944-triangle Armadillo stand-in) faster
/// at 800x600, since the stored orders shaded each vertex 1.8 to 2 times (ACMR) and the
/// optimized one 0.7 (examples/gbuffer_bound.rs).
pub fn load_model_with_limits(spec: &str, limits: &Limits) -> Result<Mesh> {
    Ok(load_model_with_crease(spec, limits, normals::DEFAULT_CREASE_ANGLE)?.0)
}

/// `load_model_with_limits` with the normals a file lacks split at `crease_degrees`, and
/// the triangles dropped at load.
pub fn load_model_with_crease(spec: &str, limits: &Limits, crease_degrees: f32) -> Result<(Mesh, clean::Dropped)> {
    let (mesh, dropped) = load_stored_order(spec, limits, crease_degrees)?;
    Ok((mesh::vertex_cache_order(&mesh, false), dropped))
}

/// `load_model_with_limits` with the triangles in the order the file (or the builtin
/// generator) stores them: for comparing orders.
pub fn load_model_in_stored_order(spec: &str, limits: &Limits) -> Result<Mesh> {
    Ok(load_stored_order(spec, limits, normals::DEFAULT_CREASE_ANGLE)?.0)
}

fn load_stored_order(spec: &str, limits: &Limits, crease_degrees: f32) -> Result<(Mesh, clean::Dropped)> {
    let mut mesh = if let Some(name) = spec.strip_prefix(BUILTIN_PREFIX) {
        builtin::by_name(name).ok_or_else(|| {
            let names: Vec<_> = builtin::NAMES.iter().map(|(n, _)| format!("{BUILTIN_PREFIX}{n}")).collect();
            Error::usage(format!("unknown model {spec:?}; the builtin models are {}", names.join(", ")))
        })?
    } else {
        let path = Path::new(spec);
        let expected = format!(
            "give a model file ({}) or {BUILTIN_PREFIX}NAME",
            EXTENSIONS.iter().map(|e| format!(".{e}")).collect::<Vec<_>>().join(", ")
        );
        if path.is_dir() {
            return Err(Error::usage(format!("model {spec}: is a directory; {expected}")));
        }
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let loaded = match extension.as_deref() {
            Some("gltf" | "glb") => gltf_loader::load_with_crease(path, limits, crease_degrees),
            Some("obj") => obj::load_with_crease(path, limits, crease_degrees),
            Some("ply") => ply::load_with_crease(path, limits, crease_degrees),
            Some("stl") => stl::load_with_crease(path, limits, crease_degrees),
            _ => {
                return Err(Error::usage(format!(
                    "model {spec:?}: expected a .gltf, .glb, .obj, .ply or .stl file or {BUILTIN_PREFIX}NAME"
                )))
            }
        };
        loaded.map_err(|message| Error::model(spec, message))?
    };
    if mesh.triangle_count() as u64 > limits.max_triangles {
        return Err(Error::model(
            spec,
            format!("{} triangles exceed --max-triangles {}", mesh.triangle_count(), limits.max_triangles),
        ));
    }
    let before = mesh.triangle_count();
    let dropped = clean::drop_degenerate_and_duplicate(&mut mesh);
    if mesh.indices.is_empty() && before > 0 {
        return Err(Error::model(
            spec,
            format!("every one of its {before} triangles is degenerate (zero area) or a duplicate: nothing to draw"),
        ));
    }
    mesh.validate().map_err(|message| Error::model(spec, message))?;
    Ok((mesh, dropped))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_load_notes_what_it_dropped_and_what_the_level_of_detail_did_unless_off() {
        let mesh = builtin::by_name("sphere").unwrap();
        let view = lod::View { camera: CameraParams::default(), width: 64, height: 48 };
        let report = |lod_asked, degenerate| LoadReport {
            dropped: clean::Dropped { degenerate, duplicate: 0 },
            lod: lod::apply(&mesh, lod_asked, &[view]).unwrap().1,
        };
        assert!(report(lod::Lod::Off, 0).notes().is_empty());
        let off = report(lod::Lod::Off, 3).notes();
        assert_eq!(off.len(), 1);
        assert!(off[0].starts_with("dropped 3 degenerate"), "{off:?}");
        let auto = report(lod::Lod::Auto, 0).notes();
        assert_eq!(auto.len(), 1);
        assert!(auto[0].starts_with("lod auto:"), "{auto:?}");
    }
}
