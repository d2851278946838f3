//! How the build finds shaderc, decided on fake folders in a second instead of an
//! 18-minute source build: tools/shaderc-debian-archive merges Debian's archives only
//! where all of them exist, and the shaderc crate's own build script (the binary cargo
//! built for this very build, run here with a made-up environment) links what the folder
//! .cargo/config.toml names holds, or falls back to building shaderc from source.

use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Debian's archive names, as tools/shaderc-debian-archive lists them.
const ARCHIVES: [&str; 11] = [
    "shaderc_combined",
    "glslang",
    "SPIRV",
    "MachineIndependent",
    "GenericCodeGen",
    "OSDependent",
    "OGLCompiler",
    "HLSL",
    "glslang-default-resource-limits",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
];

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(ROOT).join("target/test-output/build_fallback").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A fake sysroot with Debian's archive names (each a one-member archive), less `without`.
fn fake_sysroot(name: &str, without: &[&str]) -> PathBuf {
    let root = scratch(name);
    let lib = root.join("usr/lib/x86_64-linux-gnu");
    std::fs::create_dir_all(&lib).unwrap();
    for a in ARCHIVES.iter().filter(|a| !without.contains(a)) {
        let member = lib.join(format!("{a}.o"));
        std::fs::write(&member, a).unwrap();
        let status = Command::new("ar").arg("rc").arg(lib.join(format!("lib{a}.a"))).arg(&member).status().unwrap();
        assert!(status.success(), "ar (binutils) makes the fake archives");
        std::fs::remove_file(member).unwrap();
    }
    root
}

/// Runs tools/shaderc-debian-archive on `sysroot` into `dest`; returns its message.
fn merge(sysroot: &Path, dest: &Path) -> String {
    let out = Command::new(Path::new(ROOT).join("tools/shaderc-debian-archive"))
        .arg(dest)
        .env("SYSROOT", sysroot)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The shaderc crate's build script as cargo built it for this build.
fn shaderc_build_script() -> PathBuf {
    let build = std::env::current_exe().unwrap().parent().unwrap().parent().unwrap().join("build");
    let mut found: Vec<PathBuf> = std::fs::read_dir(&build)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("shaderc-sys-"))
        .map(|e| e.path().join("build-script-build"))
        .filter(|p| p.exists())
        .collect();
    found.sort_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok());
    found.pop().unwrap_or_else(|| {
        panic!("no shaderc-sys build script under {}: is a `links` override hiding it?", build.display())
    })
}

/// What the shaderc crate's build script decides with SHADERC_LIB_DIR = `lib_dir`, on an
/// x86_64 Linux target, with no cmake on PATH (so a fallback to the source build stops at
/// once instead of compiling for 18 minutes): (its output, whether it succeeded).
fn decide(lib_dir: &Path) -> (String, bool) {
    let work = scratch(&format!("run-{}", lib_dir.file_name().unwrap().to_string_lossy()));
    let empty_path = work.join("bin");
    std::fs::create_dir_all(&empty_path).unwrap();
    let out = Command::new(shaderc_build_script())
        .env_clear()
        .env("SHADERC_LIB_DIR", lib_dir)
        .env("CARGO_CFG_TARGET_OS", "linux")
        .env("CARGO_CFG_TARGET_ENV", "gnu")
        .env("CARGO_CFG_TARGET_ARCH", "x86_64")
        .env("TARGET", "x86_64-unknown-linux-gnu")
        .env("HOST", "x86_64-unknown-linux-gnu")
        .env("OUT_DIR", &work)
        .env("CARGO_MANIFEST_DIR", &work)
        .env("PATH", &empty_path)
        .output()
        .unwrap();
    (String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr), out.status.success())
}

#[test]
fn debian_archives_are_merged_and_linked_static() {
    let dest = scratch("merged");
    let message = merge(&fake_sysroot("debian", &[]), &dest);
    assert!(message.contains("wrote"), "{message}");
    let members = Command::new("ar").arg("t").arg(dest.join("libshaderc_combined.a")).output().unwrap();
    let mut members: Vec<String> = String::from_utf8_lossy(&members.stdout).lines().map(String::from).collect();
    members.sort();
    let mut expected: Vec<String> = ARCHIVES.iter().map(|a| format!("{a}.o")).collect();
    expected.sort();
    assert_eq!(members, expected, "every archive's members, glslang's included");
    let (output, ok) = decide(&dest);
    assert!(ok, "{output}");
    assert!(output.contains(&format!("cargo:rustc-link-search=native={}", dest.canonicalize().unwrap().display())));
    assert!(output.contains("cargo:rustc-link-lib=static=shaderc_combined"), "{output}");
    assert!(!output.contains("build from source"), "{output}");
}

#[test]
fn without_every_archive_nothing_is_merged_and_shaderc_builds_from_source() {
    let dest = scratch("missing").join("gbshade-shaderc");
    let message = merge(&fake_sysroot("no-glslang", &["glslang"]), &dest);
    assert!(message.contains("lacks libglslang.a; nothing written"), "{message}");
    assert!(!dest.exists());
    let (output, ok) = decide(&dest);
    assert!(output.contains("falling back to build from source"), "{output}");
    // It stops at the missing cmake: the decision is made, the 18-minute build not started.
    assert!(!ok && output.contains("couldn't find required command: \"cmake\""), "{output}");
}

#[test]
fn a_system_shared_library_named_by_shaderc_lib_dir_is_linked() {
    // Arch, Fedora or the Vulkan SDK: SHADERC_LIB_DIR set in the environment at its folder.
    let dir = scratch("shared");
    std::fs::write(dir.join("libshaderc_shared.so"), b"").unwrap();
    let (output, ok) = decide(&dir);
    assert!(ok && output.contains("cargo:rustc-link-lib=dylib=shaderc_shared"), "{output}");
}

#[test]
fn the_config_names_the_folder_the_merge_writes() {
    let config: toml::Table =
        toml::from_str(&std::fs::read_to_string(Path::new(ROOT).join(".cargo/config.toml")).unwrap()).unwrap();
    let named = config["env"]["SHADERC_LIB_DIR"].as_str().unwrap();
    let script = std::fs::read_to_string(Path::new(ROOT).join("tools/shaderc-debian-archive")).unwrap();
    assert!(script.contains(&format!("dest=${{1:-{named}}}")), "the script's default folder is {named}");
    assert!(config.get("target").is_none(), "no `links` override: it applies on every x86_64 Linux machine");
    // On a machine with Debian's archives (this project's), tools/setup-debian has merged them.
    let debian = Path::new("/usr/lib/x86_64-linux-gnu");
    if ARCHIVES.iter().all(|a| debian.join(format!("lib{a}.a")).exists()) {
        assert!(Path::new(named).join("libshaderc_combined.a").exists(), "run tools/shaderc-debian-archive");
    }
}
