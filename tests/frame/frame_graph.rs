//! The frame as a picture (`--print-frame --format dot|mermaid`, src/gpu/graph.rs): both
//! graphs name every step and target the text listing names, the dot output renders with
//! Graphviz, the Mermaid output keeps to the syntax GitHub draws (checked here by its
//! rules: Debian has no Mermaid parser), the barriers sit on the edge into the step they
//! precede, the read-back steps are a group of their own, and docs/frame.md's two graphs
//! are what the code writes today.

use crate::common;

use gbshade::gpu::graph;
use gbshade::gpu::recorder::FrameListing;
use gbshade::params::{PassLayout, RenderParams};
use gbshade::scene::builtin;
use gbshade::RunOptions;
use std::collections::{BTreeSet, HashSet};
use std::io::Write;
use std::process::{Command, Stdio};

/// GBS at the defaults on the default model at 64x48, in `layout`, as `gbshade render
/// --print-frame` records it (the colour alone read back).
fn listings() -> Vec<(PassLayout, FrameListing)> {
    let mut renderer = common::renderer();
    let mesh = builtin::by_name(builtin::DEFAULT).unwrap();
    let gpu_mesh = renderer.upload(&mesh).unwrap();
    let mut out = Vec::new();
    for layout in [PassLayout::Fused, PassLayout::Staged] {
        let params = RenderParams { width: 64, height: 48, passes: layout, ..Default::default() };
        let frame = renderer.render(&gpu_mesh, &params, &RunOptions::default()).unwrap();
        out.push((layout, frame.listing));
    }
    drop(gpu_mesh);
    common::finish(renderer);
    out
}

/// The step and target names the text listing shows, read from its text.
fn names_in_text(text: &str) -> (Vec<String>, BTreeSet<String>) {
    let (mut steps, mut targets) = (Vec::new(), BTreeSet::new());
    let mut in_table = false;
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if line.starts_with("targets:") {
            in_table = true;
        } else if in_table {
            targets.insert(words[0].to_string());
        } else if words.first() == Some(&"barrier") {
            targets.insert(words[1].to_string());
        } else if words.len() > 2 && (words[0].ends_with('.') || words[0] == "-") && words[1] != "--" {
            steps.push(words[1].to_string());
            let (_, used) = line.split_once(" reads ").unwrap();
            for part in used.replace("; writes ", ", ").split(", ") {
                let image = part.split(" (as ").next().unwrap().trim();
                if image != "-" {
                    targets.insert(image.to_string());
                }
            }
        }
    }
    (steps, targets)
}

/// A node of either format: its id and its label's lines.
#[derive(Debug)]
struct Node {
    id: String,
    lines: Vec<String>,
}

fn is_id(text: &str) -> bool {
    !text.is_empty() && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') && text != "end"
}

/// The dot output's nodes and edges (the subset graph.rs writes: one statement a line).
fn dot_parts(dot: &str) -> (Vec<Node>, Vec<(String, String, String)>) {
    let (mut nodes, mut edges) = (Vec::new(), Vec::new());
    for line in dot.lines().map(str::trim) {
        if let Some((id, rest)) = line.split_once(" [label=\"") {
            if is_id(id) {
                let label = &rest[..rest.rfind("\", shape=").unwrap()];
                nodes.push(Node { id: id.into(), lines: label.split("\\n").map(String::from).collect() });
            }
        } else if let Some((from, rest)) = line.split_once(" -> ") {
            let (to, attrs) = rest.split_once(" [").unwrap();
            edges.push((from.to_string(), to.to_string(), attrs.to_string()));
        }
    }
    (nodes, edges)
}

/// Checks the Mermaid flowchart line by line against the rules of the forms graph.rs
/// writes, and returns its nodes and edges (from, to, label). Each line is a header, a
/// node (id and a quoted label in one of three shapes), a subgraph's opening or `end`, or
/// an edge between two declared ids; ids of [A-Za-z0-9_] and never `end`; a label has no
/// raw quote inside.
fn mermaid_parts(text: &str) -> (Vec<Node>, Vec<(String, String, String)>) {
    let quoted = |s: &str| -> Option<Vec<String>> {
        let inner = s.strip_prefix('"')?.strip_suffix('"')?;
        (!inner.contains('"')).then(|| inner.split("<br/>").map(String::from).collect())
    };
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("flowchart TB"));
    let (mut nodes, mut edges) = (Vec::<Node>::new(), Vec::new());
    let mut open = 0;
    let mut groups = HashSet::new();
    for line in lines.map(str::trim) {
        if line == "end" {
            assert!(open > 0, "an end without a subgraph");
            open -= 1;
            continue;
        }
        if let Some(rest) = line.strip_prefix("subgraph ") {
            let (id, title) = rest.split_once(' ').unwrap();
            assert!(is_id(id) && groups.insert(id.to_string()), "{line}");
            quoted(title.strip_prefix('[').and_then(|t| t.strip_suffix(']')).unwrap()).expect(line);
            open += 1;
            continue;
        }
        if let Some((from, rest)) = line.split_once(' ') {
            if let Some(arrow) = ["==>", "-.->", "-->"].into_iter().find(|a| rest.starts_with(a)) {
                let rest = &rest[arrow.len()..];
                let (label, to) = match rest.strip_prefix('|') {
                    Some(labelled) => {
                        let (label, to) = labelled.split_once("| ").expect(line);
                        (quoted(label).expect(line).join("\n"), to)
                    }
                    None => (String::new(), rest.strip_prefix(' ').expect(line)),
                };
                assert!(is_id(from) && is_id(to), "{line}");
                edges.push((from.to_string(), to.to_string(), label));
                continue;
            }
        }
        let at = line.find(['[', '(']).unwrap_or_else(|| panic!("not a node: {line}"));
        let (id, shape) = line.split_at(at);
        let label = [("([", "])"), ("[(", ")]"), ("[", "]")]
            .into_iter()
            .find_map(|(a, b)| quoted(shape.strip_prefix(a)?.strip_suffix(b)?))
            .unwrap_or_else(|| panic!("not a node: {line}"));
        assert!(is_id(id) && !nodes.iter().any(|n| n.id == id), "{line}");
        nodes.push(Node { id: id.into(), lines: label });
    }
    assert_eq!(open, 0, "a subgraph left open");
    for (from, to, _) in &edges {
        for end in [from, to] {
            assert!(nodes.iter().any(|n| &n.id == end), "edge end {end} is not declared");
        }
    }
    (nodes, edges)
}

/// Every step and target the text names is a node of the graph: a step as "N. name" or
/// "name" on its label's first line, a target as its label's first line.
fn assert_names(what: &str, nodes: &[Node], text: &str) {
    let (steps, targets) = names_in_text(text);
    assert!(steps.len() >= 5 && targets.len() >= 10, "{steps:?} {targets:?}");
    let first: Vec<&str> = nodes.iter().map(|n| n.lines[0].as_str()).collect();
    for step in &steps {
        assert!(
            first.iter().any(|l| l == step || l.split_once(". ").is_some_and(|(_, name)| name == step)),
            "{what}: no node for step {step}"
        );
    }
    for target in &targets {
        assert!(first.contains(&target.as_str()), "{what}: no node for target {target}");
    }
}

/// Both graphs name every step and target of the text, the dot output renders with
/// `dot -Tsvg`, the Mermaid output keeps to its syntax, and each barrier is on the edge
/// into the step it precedes.
///
/// Mutation run: a target id made without `safe` (`t_color.readback`) fails here ("Fused
/// dot: no node for target color.readback"). Written to catch, not run: the targets
/// table's names left out of the graph (blurred and the unused stand-ins missing), the
/// barrier lines dropped from the order edges, a Mermaid label's quotes not escaped.
#[test]
fn dot_and_mermaid_name_every_pass_and_target_and_parse() {
    for (layout, listing) in listings() {
        let text = listing.to_string();
        let dot = graph::dot(&listing);
        let (nodes, edges) = dot_parts(&dot);
        assert_names(&format!("{layout:?} dot"), &nodes, &text);
        let mut child = Command::new("dot")
            .arg("-Tsvg")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("Graphviz's dot (tools/setup-debian installs graphviz)");
        child.stdin.take().unwrap().write_all(dot.as_bytes()).unwrap();
        let rendered = child.wait_with_output().unwrap();
        let svg = String::from_utf8_lossy(&rendered.stdout);
        assert!(
            rendered.status.success() && svg.contains("<svg") && rendered.stderr.is_empty(),
            "{layout:?}: dot -Tsvg: {}\n{dot}",
            String::from_utf8_lossy(&rendered.stderr)
        );

        let mermaid = graph::mermaid(&listing);
        let (m_nodes, m_edges) = mermaid_parts(&mermaid);
        assert_names(&format!("{layout:?} mermaid"), &m_nodes, &text);
        // The barriers of each step after the first, on the thick edge into it.
        for (i, step) in listing.steps.iter().enumerate().skip(1).filter(|(_, s)| s.kind != "barrier") {
            let id = format!("s{}", i + 1);
            let into = m_edges.iter().find(|(_, to, _)| *to == id).map(|(_, _, l)| l.clone()).unwrap();
            for b in &step.barriers {
                assert!(
                    into.contains(&format!("{}: ", b.resource)),
                    "{layout:?}: {} not on the edge into {id}",
                    b.resource
                );
            }
        }
        assert_eq!(m_edges.len(), edges.len(), "{layout:?}: the two formats draw the same edges");
    }
}

/// The read-back copy is drawn apart from the frame's passes (in its own group), and the
/// passes are chained in the order they were recorded.
///
/// Mutation run: `Group::of` putting the untimed steps with the frame's passes fails here
/// (and the documented graphs' test). Written to catch, not run: the order edges drawn
/// from the start node to every step instead of from step to step.
#[test]
fn the_readback_is_a_group_of_its_own_and_the_passes_a_chain() {
    let (_, listing) = listings().remove(0);
    let mermaid = graph::mermaid(&listing);
    let group = mermaid.split("subgraph g_readback").nth(1).expect("a read-back group");
    let group = &group[..group.find("\n  end").unwrap()];
    let readback = listing.steps.iter().position(|s| s.name == "readback").unwrap();
    assert!(group.contains(&format!("s{}[", readback + 1)), "{group}");
    let frame = mermaid.split("subgraph g_frame").nth(1).unwrap();
    let frame = &frame[..frame.find("\n  end").unwrap()];
    assert!(!frame.contains("readback"), "{frame}");
    mermaid_parts(&mermaid);
    let steps: Vec<String> = listing
        .steps
        .iter()
        .enumerate()
        .filter(|(_, s)| s.kind != "barrier")
        .map(|(i, _)| format!("s{}", i + 1))
        .collect();
    let mut expected = vec![("frame_start", steps[0].as_str())];
    expected.extend(steps.windows(2).map(|w| (w[0].as_str(), w[1].as_str())));
    let order: Vec<(&str, &str)> = mermaid
        .lines()
        .filter_map(|l| l.trim().split_once(" ==>"))
        .map(|(from, rest)| (from, rest.rsplit(' ').next().unwrap()))
        .filter(|(_, to)| to.starts_with('s'))
        .collect();
    assert_eq!(order, expected, "{mermaid}");
}

/// docs/frame.md's two Mermaid graphs ("The pass graph") are what `--print-frame --format
/// mermaid` writes for GBS at the defaults at 64x48 in each layout: a pass, target or
/// barrier added without the doc following fails here.
///
/// Mutations it is written to catch (not yet run): the staged graph pasted under the fused heading (the blocks compared to the
/// wrong layout), and a step renamed in the code (blur_h as blur_x).
#[test]
fn the_documented_pass_graphs_are_current() {
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/frame.md")).unwrap();
    for (layout, listing) in listings() {
        let heading = match layout {
            PassLayout::Fused => "GBS's pass graph, fused",
            PassLayout::Staged => "GBS's pass graph, staged",
        };
        let start = page.find(heading).unwrap_or_else(|| panic!("docs/frame.md has no {heading:?}"));
        let block = &page[start..];
        let block = &block[block.find("```mermaid\n").unwrap() + "```mermaid\n".len()..];
        let block = &block[..block.find("```").unwrap()];
        let written = graph::mermaid(&listing);
        assert!(block == written, "docs/frame.md's {heading:?} differs from the code's; it is now:\n{written}");
    }
}
