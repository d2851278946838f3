//! Compiles every shader under `glsl/` to SPIR-V at build time with shaderc (glslang).
//!
//! Shaders are `*.vert`, `*.frag` and `*.comp` files directly under `glsl/`; shared code
//! lives in `glsl/include/` and is pulled in with `#include "name.glsl"`. The SPIR-V goes
//! to `$OUT_DIR/shaders/NAME.spv` (for example `gbuffer.vert.spv`) and is embedded by
//! `src/gpu/shaders.rs`. A compile error fails the build with the file and line.
//!
//! Two facts are written once and derived here for both languages:
//! - the shared constants (src/shader_constants.rs) become the generated
//!   `constants.glsl`, which shaders include like any file under glsl/include;
//! - every compiled module is reflected (src/gpu/reflect.rs: bindings, local size, uniform
//!   block layout) into `$OUT_DIR/reflection.rs`, the table the passes check their declared
//!   slots against at start-up.

#[allow(dead_code)]
#[path = "src/gpu/reflect.rs"]
mod reflect;
#[allow(dead_code)]
#[path = "src/shader_constants.rs"]
mod shader_constants;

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

    println!("cargo:rerun-if-changed={}", root.join("src/shader_constants.rs").display());
    println!("cargo:rerun-if-changed={}", root.join("src/gpu/reflect.rs").display());
    let constants_glsl = constants_header();
    let mut reflected = Vec::new();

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
        // Vulkan 1.2's SPIR-V (1.5): the same modules load on a 1.3 device and on a 1.2 one
        // with the extensions (src/gpu/api.rs); 1.3's SPIR-V 1.6 does not load on 1.2.
        options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
        options.set_source_language(shaderc::SourceLanguage::GLSL);
        options.set_warnings_as_errors();
        options.set_generate_debug_info();
        options.set_optimization_level(shaderc::OptimizationLevel::Performance);
        options.set_include_callback(|requested, _ty, requester, _depth| {
            if requested == "constants.glsl" {
                return Ok(shaderc::ResolvedInclude {
                    resolved_name: "constants.glsl (generated from src/shader_constants.rs)".into(),
                    content: constants_glsl.clone(),
                });
            }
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
                match reflect::parse(&name, artifact.as_binary()) {
                    Ok(info) => reflected.push(info),
                    Err(e) => failures.push(format!("reflecting {name}: {e}")),
                }
            }
            Err(err) => failures.push(err.to_string()),
        }
    }
    for file in read_files.borrow().iter() {
        println!("cargo:rerun-if-changed={}", file.display());
    }
    // The doc line: the library warns of public items without one.
    let reflection = format!("/// Every compiled shader's reflection.\n{}", reflect::to_rust(&reflected));
    std::fs::write(out.join("reflection.rs"), reflection).expect("write reflection.rs");
    // One constant per shader for src/gpu/shaders.rs: curvature.comp -> CURVATURE_COMP.
    let embedded: String = sources
        .iter()
        .map(|p| {
            let file = p.file_name().unwrap().to_string_lossy();
            let name = file.replace('.', "_").to_uppercase();
            format!("/// The SPIR-V of glsl/{file}.\npub const {name}: Spirv = spirv!({file:?});\n")
        })
        .collect();
    std::fs::write(out.join("embedded.rs"), embedded).expect("write embedded.rs");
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

/// The shared constants as GLSL `#define`s.
fn constants_header() -> String {
    let mut text = String::from(
        "// Generated by build.rs from src/shader_constants.rs: edit that file, not this text.\n\
         #ifndef CONSTANTS_GLSL\n#define CONSTANTS_GLSL\n",
    );
    for (name, value, kind) in shader_constants::ALL {
        let suffix = if *kind == "uint" { "u" } else { "" };
        text.push_str(&format!("#define {name} {value}{suffix}\n"));
    }
    text.push_str("#endif\n");
    text
}
