//! README is the front door, and the front door must not go stale: every `gbshade` command
//! it shows runs here (at 64x48 where it gives a size), with the validation layers on,
//! from a fresh folder holding what README tells the reader to write (the job file), and
//! must exit 0 and write what it names. Every relative link in README and the docs pages
//! must lead to a file that exists.

use crate::common;

use std::path::{Path, PathBuf};

const SMALL: &str = "64x48";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The fenced code blocks of a markdown text: (language, body).
fn code_blocks(markdown: &str) -> Vec<(String, String)> {
    let mut blocks = Vec::new();
    let mut current: Option<(String, String)> = None;
    for line in markdown.lines() {
        let fence = line.trim_start().strip_prefix("```");
        match (&mut current, fence) {
            (None, Some(language)) => current = Some((language.trim().to_string(), String::new())),
            (Some(_), Some(_)) => blocks.push(current.take().unwrap()),
            (Some((_, body)), None) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => {}
        }
    }
    blocks
}

/// Words of a shell command line: whitespace-separated, with single and double quotes.
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quote, mut any) = (Vec::new(), String::new(), None, false);
    for c in line.chars() {
        match (quote, c) {
            (None, '"' | '\'') => {
                quote = Some(c);
                any = true;
            }
            (Some(q), c) if c == q => quote = None,
            (None, c) if c.is_whitespace() => {
                if any {
                    words.push(std::mem::take(&mut word));
                    any = false;
                }
            }
            (_, c) => {
                word.push(c);
                any = true;
            }
        }
    }
    assert!(quote.is_none(), "unclosed quote in {line:?}");
    if any {
        words.push(word);
    }
    words
}

/// The gbshade arguments of each command README shows, in order. `cargo run --release --`
/// is the binary; commands that are not gbshade's are named here so that a new kind of
/// command in README cannot go unrun without this test saying so.
fn readme_commands(readme: &str) -> (Vec<Vec<String>>, Vec<String>) {
    let mut commands = Vec::new();
    let mut tomls = Vec::new();
    for (language, body) in code_blocks(readme) {
        match language.as_str() {
            "toml" => tomls.push(body),
            "sh" => {
                for line in body.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')) {
                    for part in line.split("&&").map(str::trim) {
                        let words = shell_words(part);
                        let args = match words.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
                            ["gbshade", ..] => words[1..].to_vec(),
                            ["cargo", "run", "--release", "--", ..] => words[4..].to_vec(),
                            // What CI itself runs (.ci/run): set-up, the test suite, install.
                            ["tools/setup-debian"] | ["cargo", "test", "--locked"] => continue,
                            ["cargo", "install", "--locked", "--path", "."] => continue,
                            _ => panic!("README shows a command this test does not know: {part:?}"),
                        };
                        commands.push(args);
                    }
                }
            }
            other => panic!("README has a code block in {other:?}; this test runs sh and writes toml blocks"),
        }
    }
    (commands, tomls)
}

/// `--size WxH` made small; returns the size the command then asks for.
fn shrink(args: &mut [String]) -> Option<(u32, u32)> {
    let at = args.iter().position(|a| a == "--size")?;
    args[at + 1] = SMALL.to_string();
    Some((64, 48))
}

fn value_of<'a>(args: &'a [String], flag: &str) -> Option<&'a str> {
    args.iter().position(|a| a == flag).map(|i| args[i + 1].as_str())
}

/// Checks that an image file decodes, and its size when one is expected.
fn check_image(path: &Path, size: Option<(u32, u32)>) {
    let image = image::open(path).unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()));
    if let Some((w, h)) = size {
        assert_eq!((image.width(), image.height()), (w, h), "{}", path.display());
    }
}

#[test]
fn every_command_in_readme_runs() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let (commands, tomls) = readme_commands(&readme);
    assert!(commands.len() >= 8, "README shows {} gbshade commands: the reader found too few", commands.len());
    let dir = common::output_dir("readme");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // Fails if a README recipe silently replaces a file an earlier one wrote (the timing
    // recipe wrote gbshade.png over the set-up's): each render and compare writes its own.
    let mut written: Vec<String> = Vec::new();
    for mut args in commands {
        let size = shrink(&mut args);
        if matches!(args[0].as_str(), "render" | "compare") {
            let default = if args[0] == "render" { "gbshade.png" } else { "compare.png" };
            let file = value_of(&args, "--out").unwrap_or(default).to_string();
            assert!(!written.contains(&file), "gbshade {} writes {file} over an earlier recipe's", args.join(" "));
            written.push(file);
        }
        if args[0] == "batch" {
            // README shows the job file above the command; it is written as README names it.
            assert_eq!(tomls.len(), 1, "one job file in README");
            let jobs = tomls[0].replace("size = \"640x480\"", &format!("size = \"{SMALL}\""));
            assert_ne!(jobs, tomls[0], "the job file's size is made small");
            std::fs::write(dir.join(&args[1]), jobs).unwrap();
        }
        if args[0] == "view" {
            run_view(&dir, &args);
            continue;
        }
        let words: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = common::gbshade_in(&dir, &words);
        let stderr = common::stderr(&out);
        assert_eq!(out.status.code(), Some(0), "gbshade {}\n{stderr}", args.join(" "));
        assert!(!stderr.contains("panicked"), "gbshade {}\n{stderr}", args.join(" "));
        // What it was asked to write is there and reads back.
        match (args[0].as_str(), value_of(&args, "--out")) {
            ("compare", Some(out)) => check_image(&dir.join(out), None),
            ("render", Some(out)) if args.iter().any(|a| a == "--turntable") => check_image(&dir.join(out), size),
            ("render", Some(out)) => check_image(&dir.join(out), size.or(Some((800, 600)))),
            ("render", None) => check_image(&dir.join("gbshade.png"), size.or(Some((800, 600)))),
            ("batch", _) => {
                let jobs: toml::Table = toml::from_str(&tomls[0]).unwrap();
                for job in jobs["job"].as_array().unwrap() {
                    check_image(&dir.join(job["out"].as_str().unwrap()), Some((64, 48)));
                }
            }
            (other, _) => panic!("no check for what `gbshade {other}` writes"),
        }
        if let Some(dump) = value_of(&args, "--dump") {
            let frame: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(dir.join(dump).join("frame.json")).unwrap()).unwrap();
            assert!(frame["camera"].is_object(), "{frame}");
            for exr in ["normal.exr", "enhanced_normal.exr", "curvature.exr"] {
                check_image(&dir.join(dump).join(exr), Some((800, 600)));
            }
        }
        if args.iter().any(|a| a == "--timings") {
            assert!(String::from_utf8_lossy(&out.stdout).contains("frame"), "--timings prints the frame's time");
        }
    }
}

/// README's `gbshade view` recipe, in a window on an X server of the test's own: a script
/// waits two frames and prints the view's command, which must carry the recipe's flags.
fn run_view(dir: &Path, args: &[String]) {
    let x = common::xvfb::Xvfb::start();
    let script = dir.join("readme-view.txt");
    std::fs::write(&script, "wait 2\nprint-command\nquit\n").unwrap();
    let out = x
        .command(env!("CARGO_BIN_EXE_gbshade"))
        .current_dir(dir)
        .args(args)
        .args(["--size", SMALL, "--script"])
        .arg(&script)
        .args(["--device", &common::test_device()])
        .env("GBSHADE_VALIDATION", "1")
        .output()
        .unwrap();
    let stderr = common::stderr(&out);
    assert_eq!(out.status.code(), Some(0), "gbshade {}\n{stderr}", args.join(" "));
    let command = String::from_utf8_lossy(&out.stdout);
    assert!(command.starts_with("gbshade render"), "the view prints its render command: {command}");
    for pair in args[1..].chunks(2) {
        let flag = pair.join(" ");
        assert!(command.contains(&flag), "the window opened with {flag}: {command}");
    }
}

/// The relative link targets of a markdown text: `](path)` and `](path#anchor)`.
fn relative_links(markdown: &str) -> Vec<String> {
    let mut links = Vec::new();
    let mut rest = markdown;
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let end = after.find(')').unwrap_or(after.len());
        let target = &after[..end];
        let path = target.split('#').next().unwrap();
        if !path.is_empty() && !path.contains("://") && !path.starts_with("mailto:") && !path.contains(' ') {
            links.push(path.to_string());
        }
        rest = &after[end..];
    }
    links
}

#[test]
fn every_relative_link_in_readme_and_docs_leads_somewhere() {
    let mut pages = vec![root().join("README.md")];
    for entry in std::fs::read_dir(root().join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            pages.push(path);
        }
    }
    pages.push(root().join("docs/figures/README.md"));
    assert!(pages.len() >= 8, "README, the six manual pages and the gallery: {pages:?}");
    let mut broken = Vec::new();
    for page in &pages {
        let text = std::fs::read_to_string(page).unwrap();
        for link in relative_links(&text) {
            let target = page.parent().unwrap().join(&link);
            if !target.exists() {
                broken.push(format!("{}: {link}", page.strip_prefix(root()).unwrap().display()));
            }
        }
    }
    assert!(broken.is_empty(), "links to nothing:\n{}", broken.join("\n"));
}

#[test]
fn the_readers_find_what_they_look_for() {
    let (commands, tomls) = readme_commands(
        "```sh\ntools/setup-debian && cargo run --release -- render --out a.png\ngbshade compare --variant \"x: --style toon\"\n```\n```toml\nk = 1\n```\n",
    );
    assert_eq!(commands, vec![vec!["render", "--out", "a.png"], vec!["compare", "--variant", "x: --style toon"]]);
    assert_eq!(tomls, vec!["k = 1\n"]);
    assert_eq!(relative_links("[a](docs/x.md#y) [b](https://e.org) [c](#z)"), vec!["docs/x.md"]);
}

/// The manual's option groups (docs/usage.md) name every option `render --help` lists, so
/// a new parameter cannot go undocumented.
#[test]
fn the_usage_page_names_every_render_option() {
    let usage = std::fs::read_to_string(root().join("docs/usage.md")).unwrap();
    let help = common::gbshade(&["render", "--help"]);
    assert_eq!(help.status.code(), Some(0));
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    let flags: Vec<&str> = help
        .lines()
        .map(str::trim_start)
        .filter(|l| l.starts_with("--") || (l.starts_with('-') && l.get(2..4) == Some(", ")))
        .filter_map(|l| l.split([' ', '<', ',']).find(|w| w.starts_with("--")))
        .filter(|f| *f != "--help" && *f != "--quiet")
        .collect();
    assert!(flags.len() > 40, "{flags:?}");
    let missing: Vec<&&str> = flags.iter().filter(|f| !usage.contains(&format!("`{f}"))).collect();
    assert!(missing.is_empty(), "docs/usage.md does not name {missing:?}");
}
