//! tools/table1-any-gpu is wired: under --dry-run it picks a device, names the folder after
//! it and prints the bench commands it would run, with flags `gbshade bench` takes, and
//! runs none of them (the sweeps themselves are `bench_cli`'s).

use crate::common;

use std::process::Command;

fn tool(args: &[&str]) -> (i32, String) {
    let out = Command::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tools/table1-any-gpu"))
        .args(args)
        .env("GBSHADE", env!("CARGO_BIN_EXE_gbshade"))
        .output()
        .expect("tools/table1-any-gpu runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn the_dry_run_names_the_folder_after_the_device_and_runs_nothing() {
    let dir = common::output_dir("table1_any_gpu");
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    let (code, text) = tool(&["--dry-run", "--quick", "--device", "Some GPU (X, 1.2)", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("device: Some GPU (X, 1.2)"), "{text}");
    let command = text.lines().find(|l| l.starts_with("+ ") && l.contains(" bench --table1 --growth")).unwrap_or("");
    assert!(command.contains("--quick") && command.contains(out.to_str().unwrap()), "{text}");
    assert!(!out.exists(), "the dry run wrote {}", out.display());
    // Every flag it passes is one `gbshade bench` takes.
    let help = common::gbshade(&["bench", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    for flag in command.split_whitespace().filter(|w| w.starts_with("--")) {
        assert!(help.contains(flag), "{flag} is not a gbshade bench flag:\n{help}");
    }
    // The folder, unless --out: docs/bench/ and the name in lower case, other runs as '-'.
    let (code, text) = tool(&["--dry-run", "--device", "Some GPU (X, 1.2)"]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("folder: docs/bench/some-gpu-x-1-2\n"), "{text}");
}

#[test]
fn without_a_device_it_takes_a_usable_one_that_gbshade_lists() {
    let (code, text) = tool(&["--dry-run"]);
    assert_eq!(code, 0, "{text}");
    let listed = common::gbshade(&["devices"]);
    let listed = String::from_utf8_lossy(&listed.stdout);
    let name = text.lines().find_map(|l| l.strip_prefix("device: ")).unwrap_or("");
    assert!(
        !name.is_empty() && listed.lines().any(|l| l.starts_with(name) && l.ends_with("usable")),
        "{text}\n{listed}"
    );
    assert!(text.contains(&format!("--device {}", shell_quoted(name))), "{text}");
}

#[test]
fn a_bad_argument_is_a_usage_error() {
    let (code, text) = tool(&["--frobnicate"]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("unknown argument --frobnicate"), "{text}");
}

/// `name` as bash's printf %q writes it: a backslash before each character outside
/// [A-Za-z0-9._/-] (enough for device names).
fn shell_quoted(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() || "._/-+:=@".contains(c) { c.to_string() } else { format!("\\{c}") })
        .collect()
}
