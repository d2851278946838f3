//! The library's modules import each other without a circle, and internal modules import
//! from the defining module rather than through the crate root's re-exports.
//!
//! The graph is read from the source: a module is a file under src/ (lib.rs's tree, not
//! main.rs's), and A depends on B when A, its test module included, names a path
//! (`crate::`, `super::`, `self::` or one of its own child modules) that leads into B. A
//! path through a `pub use` re-export is followed to the module that defines the item, so
//! a facade (`crate::gpu::Gpu`, re-exported by gpu/mod.rs) counts as a dependency on
//! gpu::context, not on gpu itself. At each level of the tree, the subtrees under one
//! module's children must not import each other in a circle (Tarjan's strongly connected
//! components); an import between a module's own file and the modules under it is
//! containment, not a circle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path from the crate root: ["scene", "lod"]; [] is lib.rs.
type ModPath = Vec<String>;

struct Module {
    path: ModPath,
    /// The source with comments and string literals blanked (test modules included: their
    /// imports count like any other).
    code: String,
    /// The modules it declares with `mod NAME;`.
    children: Vec<String>,
}

/// The library's modules: lib.rs and every file it reaches through `mod` declarations.
fn modules(src: &Path) -> Vec<Module> {
    let mut out = Vec::new();
    let mut stack = vec![(src.join("lib.rs"), ModPath::new())];
    while let Some((file, path)) = stack.pop() {
        let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let code = strip_comments_and_strings(&text);
        let dir: PathBuf = if file.file_name().is_some_and(|n| n == "lib.rs" || n == "mod.rs") {
            file.parent().unwrap().to_path_buf()
        } else {
            file.with_extension("")
        };
        let children = mod_declarations(&code);
        for child in children.clone() {
            let mut child_path = path.clone();
            child_path.push(child.clone());
            let as_file = dir.join(format!("{child}.rs"));
            let as_dir = dir.join(&child).join("mod.rs");
            let child_file = if as_file.exists() { as_file } else { as_dir };
            assert!(child_file.exists(), "mod {child} of {} has no file", file.display());
            stack.push((child_file, child_path));
        }
        out.push(Module { path, code, children });
    }
    out
}

/// `mod NAME;` declarations (inline `mod NAME { ... }` blocks, such as tests, are part of
/// their file's module).
fn mod_declarations(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for statement in code.split(';') {
        let words: Vec<&str> = statement.split_whitespace().collect();
        if let Some(i) = words.iter().position(|w| *w == "mod") {
            if i + 2 == words.len() && words[..i].iter().all(|w| w.starts_with("pub") || w.starts_with('#')) {
                out.push(words[i + 1].to_string());
            }
        }
    }
    out
}

/// Comments and the insides of string and char literals replaced by spaces, so that a
/// path in a doc comment or a message is not an import. Raw strings are not used in src/
/// for paths; `r"` is treated as a plain string.
fn strip_comments_and_strings(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            i += 2;
            while i + 1 < chars.len() && !(chars[i] == '*' && chars[i + 1] == '/') {
                i += 1;
            }
            i += 2;
        } else if c == '"' {
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                if chars[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == '\'' && chars.get(i + 2) == Some(&'\'') {
            // 'x'
            i += 3;
            out.push_str("' '");
        } else if c == '\'' && next == Some('\\') {
            // '\n', '\u{..}'
            i += 2;
            while i < chars.len() && chars[i] != '\'' {
                i += 1;
            }
            i += 1;
            out.push_str("' '");
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// Every path in `code` that starts with `crate::`, `super::`, `self::` or one of the
/// module's own `children` (`obj::load` in scene/mod.rs), brace groups expanded:
/// `use crate::a::{b::C, D}` gives crate::a::b::C and crate::a::D.
fn paths(code: &str, children: &[String]) -> Vec<Vec<String>> {
    let bytes: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts_word = i == 0 || !(bytes[i - 1].is_alphanumeric() || bytes[i - 1] == '_' || bytes[i - 1] == ':');
        let word: String = bytes[i..].iter().take_while(|c| c.is_alphanumeric() || **c == '_').collect();
        let followed_by_path = bytes.get(i + word.len()) == Some(&':') && bytes.get(i + word.len() + 1) == Some(&':');
        let root = matches!(word.as_str(), "crate" | "super" | "self") || children.contains(&word);
        if starts_word && followed_by_path && root {
            let (group, end) = take_path(&bytes, i);
            expand(&group, &mut Vec::new(), &mut out);
            i = end;
        } else {
            i += 1;
        }
    }
    out
}

/// The path text starting at `i` up to where it ends, braces included.
fn take_path(chars: &[char], mut i: usize) -> (String, usize) {
    let mut depth = 0;
    let mut s = String::new();
    while i < chars.len() {
        let c = chars[i];
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => break,
            '}' => depth -= 1,
            _ => {}
        }
        let in_path = c.is_alphanumeric() || c == '_' || c == ':' || c == '{' || c == '}' || c == '*';
        if depth == 0 && !in_path {
            break;
        }
        if depth > 0 && !(in_path || c == ',' || c.is_whitespace()) {
            break;
        }
        s.push(c);
        i += 1;
    }
    (s, i)
}

/// Expands `a::b::{c, d::{e, f}}` into its leaf paths.
fn expand(text: &str, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    let text = text.trim().trim_end_matches("::");
    if let Some(open) = text.find('{') {
        let head = &text[..open];
        let inner = &text[open + 1..text.rfind('}').unwrap_or(text.len())];
        let base = prefix.len();
        prefix.extend(head.split("::").filter(|s| !s.is_empty()).map(str::to_string));
        for part in split_top_level(inner) {
            expand(&part, prefix, out);
        }
        prefix.truncate(base);
    } else {
        let mut path = prefix.clone();
        path.extend(
            text.split("::")
                .map(|s| s.split_whitespace().next().unwrap_or(""))
                .filter(|s| !s.is_empty())
                .map(str::to_string),
        );
        if !path.is_empty() {
            out.push(path);
        }
    }
}

fn split_top_level(inner: &str) -> Vec<String> {
    let (mut parts, mut depth, mut cur) = (Vec::new(), 0, String::new());
    for c in inner.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    parts.push(cur);
    parts.into_iter().filter(|p| !p.trim().is_empty()).collect()
}

/// `pub use` re-exports of each module: (module, name) -> the path it stands for, from
/// the crate root.
fn re_exports(modules: &[Module]) -> BTreeMap<(ModPath, String), Vec<String>> {
    let mut out = BTreeMap::new();
    for m in modules {
        for statement in m.code.split(';') {
            let s = statement.trim();
            let Some(body) = s.strip_prefix("pub use ").or_else(|| s.strip_prefix("pub(crate) use ")) else { continue };
            let mut leaves = Vec::new();
            expand(body, &mut Vec::new(), &mut leaves);
            for leaf in leaves {
                // `X as Y` was cut to X by expand; the name is the last segment.
                let name = leaf.last().unwrap().clone();
                out.insert((m.path.clone(), name), absolute(&m.path, &leaf));
            }
        }
    }
    out
}

/// `path` as written in module `from`, made absolute (crate root first). A path not
/// starting with crate/super/self is relative to `from` (a child module).
fn absolute(from: &ModPath, path: &[String]) -> Vec<String> {
    let mut base: Vec<String> = from.clone();
    let mut rest = path;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            rest = &rest[1..];
        }
        Some("super") => {
            while rest.first().map(String::as_str) == Some("super") {
                base.pop();
                rest = &rest[1..];
            }
        }
        Some("self") => rest = &rest[1..],
        _ => {}
    }
    base.extend(rest.iter().cloned());
    base
}

/// The module that defines what `path` (absolute) names: the longest module prefix, with
/// re-exports followed (up to a depth, against loops).
fn resolve(path: &[String], known: &BTreeSet<ModPath>, exports: &BTreeMap<(ModPath, String), Vec<String>>) -> ModPath {
    let mut path = path.to_vec();
    for _ in 0..8 {
        let mut module: ModPath = Vec::new();
        let mut i = 0;
        while i < path.len() {
            let mut next = module.clone();
            next.push(path[i].clone());
            if !known.contains(&next) {
                break;
            }
            module = next;
            i += 1;
        }
        match path.get(i).and_then(|name| exports.get(&(module.clone(), name.clone()))) {
            Some(target) => {
                let mut followed = target.clone();
                followed.extend(path[i + 1..].iter().cloned());
                path = followed;
            }
            None => return module,
        }
    }
    panic!("re-export loop at {path:?}");
}

struct Graph {
    edges: BTreeMap<ModPath, BTreeSet<ModPath>>,
    /// (importing module, the path as written) for every path through lib.rs's re-exports.
    through_root: Vec<(String, String)>,
}

fn graph() -> Graph {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let modules = modules(&src);
    let known: BTreeSet<ModPath> = modules.iter().map(|m| m.path.clone()).collect();
    let exports = re_exports(&modules);
    let mut edges: BTreeMap<ModPath, BTreeSet<ModPath>> = BTreeMap::new();
    let mut through_root = Vec::new();
    for m in &modules {
        let entry = edges.entry(m.path.clone()).or_default();
        for p in paths(&m.code, &m.children) {
            let abs = absolute(&m.path, &p);
            if !m.path.is_empty() && !abs.is_empty() && exports.contains_key(&(Vec::new(), abs[0].clone())) {
                through_root.push((m.path.join("::"), p.join("::")));
            }
            let target = resolve(&abs, &known, &exports);
            if target != m.path {
                entry.insert(target);
            }
        }
    }
    Graph { edges, through_root }
}

/// Tarjan's strongly connected components with more than one module.
fn circles(edges: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Vec<Vec<ModPath>> {
    struct State<'a> {
        edges: &'a BTreeMap<ModPath, BTreeSet<ModPath>>,
        index: BTreeMap<ModPath, usize>,
        low: BTreeMap<ModPath, usize>,
        stack: Vec<ModPath>,
        on_stack: BTreeSet<ModPath>,
        out: Vec<Vec<ModPath>>,
    }
    fn visit(s: &mut State, v: &ModPath) {
        let i = s.index.len();
        s.index.insert(v.clone(), i);
        s.low.insert(v.clone(), i);
        s.stack.push(v.clone());
        s.on_stack.insert(v.clone());
        let next: Vec<ModPath> = s.edges.get(v).map(|e| e.iter().cloned().collect()).unwrap_or_default();
        for w in next {
            if !s.index.contains_key(&w) {
                visit(s, &w);
                let lw = s.low[&w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.on_stack.contains(&w) {
                let iw = s.index[&w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            loop {
                let w = s.stack.pop().unwrap();
                s.on_stack.remove(&w);
                let done = &w == v;
                component.push(w);
                if done {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out
}

fn name(m: &ModPath) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        m.join("::")
    }
}

/// The sibling graphs of the tree: for each module P, an edge A -> B between two of P's
/// children when some module under A imports one under B. An import between a module's
/// own file and the modules under it (mod.rs and its parts) is containment, not layering,
/// and is left out; every other import lands in exactly one level, that of the two
/// modules' nearest common ancestor.
fn sibling_graphs(
    edges: &BTreeMap<ModPath, BTreeSet<ModPath>>,
) -> BTreeMap<ModPath, BTreeMap<ModPath, BTreeSet<ModPath>>> {
    let mut levels: BTreeMap<ModPath, BTreeMap<ModPath, BTreeSet<ModPath>>> = BTreeMap::new();
    for (a, targets) in edges {
        for b in targets {
            let common = a.iter().zip(b.iter()).take_while(|(x, y)| x == y).count();
            if common == a.len() || common == b.len() {
                continue;
            }
            let level = a[..common].to_vec();
            let (unit_a, unit_b) = (a[..common + 1].to_vec(), b[..common + 1].to_vec());
            let graph = levels.entry(level).or_default();
            graph.entry(unit_b.clone()).or_default();
            graph.entry(unit_a).or_default().insert(unit_b);
        }
    }
    levels
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let g = graph();
    let mut described = Vec::new();
    for (level, siblings) in sibling_graphs(&g.edges) {
        for circle in circles(&siblings) {
            let members: BTreeSet<&ModPath> = circle.iter().collect();
            // The file-level imports that make it, for the reader of the failure.
            let imports: Vec<String> = g
                .edges
                .iter()
                .flat_map(|(a, targets)| targets.iter().map(move |b| (a, b)))
                .filter(|(a, b)| {
                    let unit = |m: &ModPath| (m.len() > level.len() && m.starts_with(&level)).then(|| m[..level.len() + 1].to_vec());
                    matches!((unit(a), unit(b)), (Some(x), Some(y)) if x != y && members.contains(&x) && members.contains(&y))
                })
                .map(|(a, b)| format!("{} -> {}", name(a), name(b)))
                .collect();
            described.push(format!("in {}: {}", name(&level), imports.join(", ")));
        }
    }
    assert!(described.is_empty(), "import circles:\n{}", described.join("\n"));
}

#[test]
fn internal_modules_import_from_the_defining_module() {
    let g = graph();
    assert!(
        g.through_root.is_empty(),
        "paths through lib.rs's re-exports (import from the defining module instead):\n{}",
        g.through_root.iter().map(|(m, p)| format!("{m}: {p}")).collect::<Vec<_>>().join("\n")
    );
}

/// The reader itself, on known input: without these the two tests above could pass by
/// reading nothing.
#[test]
fn the_reader_sees_paths_re_exports_and_circles() {
    let code = strip_comments_and_strings(
        "use crate::a::{b::C, d}; // crate::x::y\nlet s = \"crate::q::r\"; super::e::f(); x::y::z(); kid::g();",
    );
    assert_eq!(
        paths(&code, &["kid".to_string()]),
        vec![
            vec!["crate", "a", "b", "C"].into_iter().map(String::from).collect::<Vec<_>>(),
            vec!["crate".to_string(), "a".into(), "d".into()],
            vec!["super".to_string(), "e".into(), "f".into()],
            vec!["kid".to_string(), "g".into()],
        ]
    );
    let g = graph();
    // scene::obj reads files through scene::gather: a known edge.
    let obj = vec!["scene".to_string(), "obj".into()];
    assert!(g.edges[&obj].contains(&vec!["scene".to_string(), "gather".into()]), "{:?}", g.edges[&obj]);
    // crate::gpu::Gpu is followed through gpu/mod.rs's re-export to gpu::context.
    let frame = vec!["frame".to_string()];
    assert!(g.edges[&frame].contains(&vec!["gpu".to_string(), "context".into()]), "{:?}", g.edges[&frame]);
    assert!(!g.edges[&frame].contains(&vec!["gpu".to_string()]), "{:?}", g.edges[&frame]);
    // A made-up circle is found.
    let (a, b, c) = (vec!["a".to_string()], vec!["b".to_string()], vec!["c".to_string()]);
    let mut edges = BTreeMap::new();
    edges.insert(a.clone(), BTreeSet::from([b.clone()]));
    edges.insert(b.clone(), BTreeSet::from([c.clone()]));
    edges.insert(c.clone(), BTreeSet::from([a.clone()]));
    assert_eq!(circles(&edges), vec![vec![a.clone(), b.clone(), c.clone()]]);
    // A circle between two subtrees is seen at their common level, containment is not.
    let m = |s: &str| s.split("::").map(String::from).collect::<ModPath>();
    let mut edges = BTreeMap::new();
    edges.insert(m("x::p"), BTreeSet::from([m("y::q")]));
    edges.insert(m("y::r"), BTreeSet::from([m("x")]));
    edges.insert(m("x"), BTreeSet::from([m("x::p")]));
    let levels = sibling_graphs(&edges);
    assert_eq!(levels.len(), 1, "{levels:?}");
    assert_eq!(circles(&levels[&Vec::new()]), vec![vec![m("x"), m("y")]]);
}
