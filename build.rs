//! Compiles every shader under `glsl/` to SPIR-V at build time with shaderc (glslang).
//!
//! Shaders are `*.vert`, `*.frag` and `*.comp` files directly under `glsl/`; shared code
//! lives in `glsl/include/` and is pulled in with `#include "name.glsl"`. The SPIR-V goes
//! to `$OUT_DIR/shaders/NAME.spv` (for example `gbuffer.vert.spv`) and is embedded by
//! `src/gpu/shaders.rs`. A compile error fails the build with the file and line.

use std::cell::RefCell;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let glsl = root.join("glsl");
    let include_dir = glsl.join("include");
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("shaders");
    std::fs::create_dir_all(&out).expect("create shader output folder");
    println!("cargo:rerun-if-changed={}", glsl.display());
    println!("cargo:rerun-if-changed={}", include_dir.display());

    let compiler = shaderc::Compiler::new().expect("shaderc: no compiler");
    let read_files = RefCell::new(BTreeSet::new());
    let mut failures = Vec::new();
    let mut sources: Vec<PathBuf> = std::fs::read_dir(&glsl)
        .expect("read glsl/")
        .map(|e| e.unwrap().path())
        .filter(|p| shader_kind(p).is_some())
        .collect();
    sources.sort();

    for path in &sources {
        let kind = shader_kind(path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(path).expect("read shader");
        read_files.borrow_mut().insert(path.clone());

        let mut options = shaderc::CompileOptions::new().unwrap();
        options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_3 as u32);
        options.set_source_language(shaderc::SourceLanguage::GLSL);
        options.set_warnings_as_errors();
        options.set_generate_debug_info();
        options.set_optimization_level(shaderc::OptimizationLevel::Performance);
        options.set_include_callback(|requested, _ty, requester, _depth| {
            let candidates = [
                include_dir.join(requested),
                Path::new(requester).parent().map(|p| p.join(requested)).unwrap_or_default(),
            ];
            for candidate in candidates {
                if let Ok(content) = std::fs::read_to_string(&candidate) {
                    read_files.borrow_mut().insert(candidate.clone());
                    return Ok(shaderc::ResolvedInclude {
                        resolved_name: candidate.to_string_lossy().into_owned(),
                        content,
                    });
                }
            }
            Err(format!("cannot find include \"{requested}\" (looked in glsl/include)"))
        });

        let display = path.to_string_lossy().into_owned();
        match compiler.compile_into_spirv(&text, kind, &display, "main", Some(&options)) {
            Ok(artifact) => {
                std::fs::write(out.join(format!("{name}.spv")), artifact.as_binary_u8()).expect("write SPIR-V");
            }
            Err(err) => failures.push(err.to_string()),
        }
    }
    for file in read_files.borrow().iter() {
        println!("cargo:rerun-if-changed={}", file.display());
    }
    if !failures.is_empty() {
        for failure in &failures {
            eprintln!("{failure}");
        }
        panic!("{} shader(s) failed to compile:\n{}", failures.len(), failures.join("\n"));
    }
}

fn shader_kind(path: &Path) -> Option<shaderc::ShaderKind> {
    match path.extension()?.to_str()? {
        "vert" => Some(shaderc::ShaderKind::Vertex),
        "frag" => Some(shaderc::ShaderKind::Fragment),
        "comp" => Some(shaderc::ShaderKind::Compute),
        _ => None,
    }
}
