//! The recorded frame (`recorder::FrameListing`, what `--print-frame` lists as text) as a
//! graph to look at: Graphviz's dot (`--format dot`) and Mermaid's flowchart (`--format
//! mermaid`, which GitHub draws in Markdown). Both are written from one graph made from
//! the listing, so they show the same frame the text does: the steps in their recorded
//! order (a thick edge from each to the next, labelled with the barriers recorded between
//! them), the targets each step reads (dashed, from the target) and writes (solid, to the
//! target), and the viewer's steps and the read-back copies each in a group of their own.

use super::recorder::{FrameListing, ListedPass};
use super::sync::{Transition, Use};
use std::fmt::Write;

/// Where a step belongs: the frame's own passes, the viewer's steps after it (timed
/// apart), or the untimed copies that read results back to the host.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Group {
    Frame,
    Viewer,
    Readback,
}

impl Group {
    const ALL: [Group; 3] = [Group::Frame, Group::Viewer, Group::Readback];

    fn id(self) -> &'static str {
        match self {
            Group::Frame => "g_frame",
            Group::Viewer => "g_viewer",
            Group::Readback => "g_readback",
        }
    }

    fn title(self) -> &'static str {
        match self {
            Group::Frame => "frame (timed passes)",
            Group::Viewer => "viewer (timed apart from the frame)",
            Group::Readback => "read-back (untimed copies)",
        }
    }

    fn of(step: &ListedPass) -> Group {
        match (step.viewer, step.timed) {
            (true, _) => Group::Viewer,
            (false, true) => Group::Frame,
            (false, false) => Group::Readback,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum EdgeKind {
    /// One step after the other, with the barriers between them.
    Order,
    /// A target a step reads.
    Read,
    /// A target a step writes.
    Write,
}

struct Node {
    id: String,
    lines: Vec<String>,
}

struct Edge {
    from: String,
    to: String,
    kind: EdgeKind,
    lines: Vec<String>,
}

/// The frame as nodes and edges, the same for both formats.
struct Graph {
    start: Node,
    /// The node after the last step, when barriers were recorded after it.
    after: Option<Node>,
    steps: Vec<(Group, Node)>,
    targets: Vec<Node>,
    edges: Vec<Edge>,
}

/// `text` with every character outside [A-Za-z0-9_] as `_`: an id both formats accept
/// unquoted.
fn safe(text: &str) -> String {
    text.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect()
}

/// A flag set as the text listing writes it ("NONE" when empty).
fn flags(debug: String) -> String {
    if debug.is_empty() {
        "NONE".into()
    } else {
        debug.replace(" | ", "|")
    }
}

/// One barrier on one line: the resource, its access before and after, and its layout's
/// change when it has one.
fn barrier_line(t: &Transition) -> String {
    let access = |u: &Use| flags(format!("{:?}", u.access));
    let mut line = format!("{}: {} → {}", t.resource, access(&t.from), access(&t.to));
    if t.from.layout != t.to.layout {
        let _ = write!(line, ", {:?} → {:?}", t.from.layout, t.to.layout);
    }
    line
}

/// Names joined by ", ", a few to a line.
fn wrapped(names: &[&str], per_line: usize) -> Vec<String> {
    names.chunks(per_line).map(|c| c.join(", ")).collect()
}

fn graph(listing: &FrameListing) -> Graph {
    let mut targets: Vec<Node> = Vec::new();
    let target_id = |name: &str, targets: &mut Vec<Node>| -> String {
        if let Some(i) = targets.iter().position(|t| t.lines[0] == name) {
            return targets[i].id.clone();
        }
        // Distinct ids for names that only differ in characters `safe` replaces.
        let mut id = format!("t_{}", safe(name));
        while targets.iter().any(|t| t.id == id) {
            id.push('_');
        }
        targets.push(Node { id: id.clone(), lines: vec![name.to_string()] });
        id
    };
    for t in &listing.targets {
        target_id(&t.name, &mut targets);
        let what = match (t.bytes_per_pixel, t.readback_bytes) {
            (0, _) => "unused (1 x 1)".to_string(),
            (b, 0) => format!("{b} B/px"),
            (b, _) => format!("{b} B/px + readback"),
        };
        let node = targets.last_mut().expect("just added");
        node.lines.extend([t.format.clone(), what]);
    }
    let start = Node { id: "frame_start".into(), lines: vec!["frame start".into()] };
    let mut steps = Vec::new();
    let mut edges = Vec::new();
    let mut previous = start.id.clone();
    let mut after = None;
    let mut number = 0;
    for (index, step) in listing.steps.iter().enumerate() {
        let barriers: Vec<String> = if index == 0 && !step.barriers.is_empty() {
            let names: Vec<&str> = step.barriers.iter().map(|b| b.resource.as_str()).collect();
            let mut lines = vec!["barriers: each target from its undefined contents to its first use:".to_string()];
            lines.extend(wrapped(&names, 4));
            lines
        } else {
            step.barriers.iter().map(barrier_line).collect()
        };
        for b in &step.barriers {
            target_id(&b.resource, &mut targets);
        }
        if step.kind == "barrier" {
            let node = Node { id: "frame_after".into(), lines: vec![step.name.clone()] };
            edges.push(Edge { from: previous.clone(), to: node.id.clone(), kind: EdgeKind::Order, lines: barriers });
            after = Some(node);
            continue;
        }
        let title = if step.timed {
            number += 1;
            format!("{number}. {}", step.name)
        } else {
            step.name.clone()
        };
        let id = format!("s{}", index + 1);
        edges.push(Edge { from: previous, to: id.clone(), kind: EdgeKind::Order, lines: barriers });
        for (slot, image) in &step.reads {
            let from = target_id(image, &mut targets);
            let lines = if slot == image { vec![] } else { vec![format!("as {slot}")] };
            edges.push(Edge { from, to: id.clone(), kind: EdgeKind::Read, lines });
        }
        for (slot, image) in &step.writes {
            let to = target_id(image, &mut targets);
            let lines = if slot == image { vec![] } else { vec![format!("as {slot}")] };
            edges.push(Edge { from: id.clone(), to, kind: EdgeKind::Write, lines });
        }
        steps.push((Group::of(step), Node { id: id.clone(), lines: vec![title, step.kind.to_string()] }));
        previous = id;
    }
    Graph { start, after, steps, targets, edges }
}

/// `text` as the inside of a dot string.
fn dot_quoted(lines: &[String]) -> String {
    let escaped: Vec<String> = lines.iter().map(|l| l.replace('\\', "\\\\").replace('"', "\\\"")).collect();
    format!("\"{}\"", escaped.join("\\n"))
}

/// The frame as a Graphviz digraph (`dot -Tsvg frame.dot > frame.svg`).
pub fn dot(listing: &FrameListing) -> String {
    let g = graph(listing);
    let mut out = String::from("digraph frame {\n");
    out +=
        "  rankdir=TB;\n  node [fontname=\"Helvetica\", fontsize=10];\n  edge [fontname=\"Helvetica\", fontsize=8];\n";
    let _ = writeln!(out, "  {} [label={}, shape=oval];", g.start.id, dot_quoted(&g.start.lines));
    for group in Group::ALL {
        let members: Vec<&Node> = g.steps.iter().filter(|(s, _)| *s == group).map(|(_, n)| n).collect();
        if members.is_empty() {
            continue;
        }
        let _ = writeln!(out, "  subgraph cluster_{} {{", group.id());
        let _ = writeln!(out, "    label={}; style=rounded;", dot_quoted(&[group.title().to_string()]));
        for n in members {
            let _ = writeln!(out, "    {} [label={}, shape=box, style=bold];", n.id, dot_quoted(&n.lines));
        }
        out += "  }\n";
    }
    if let Some(after) = &g.after {
        let _ = writeln!(out, "  {} [label={}, shape=oval];", after.id, dot_quoted(&after.lines));
    }
    for t in &g.targets {
        let _ = writeln!(out, "  {} [label={}, shape=cylinder];", t.id, dot_quoted(&t.lines));
    }
    for e in &g.edges {
        let style = match e.kind {
            EdgeKind::Order => "penwidth=2.5, weight=10",
            EdgeKind::Read => "style=dashed, constraint=false",
            EdgeKind::Write => "style=solid",
        };
        let label = if e.lines.is_empty() { String::new() } else { format!(", label={}", dot_quoted(&e.lines)) };
        let _ = writeln!(out, "  {} -> {} [{style}{label}];", e.from, e.to);
    }
    out += "}\n";
    out
}

/// `lines` as a quoted Mermaid label: line breaks as `<br/>`, and the characters Mermaid
/// reads inside a label (`"`, `#`, `<`, `>`) as its entity codes.
fn mermaid_quoted(lines: &[String]) -> String {
    let escaped: Vec<String> = lines
        .iter()
        .map(|l| {
            l.chars()
                .map(|c| match c {
                    '"' => "#quot;".to_string(),
                    '#' => "#35;".to_string(),
                    '<' => "#lt;".to_string(),
                    '>' => "#gt;".to_string(),
                    c => c.to_string(),
                })
                .collect()
        })
        .collect();
    format!("\"{}\"", escaped.join("<br/>"))
}

/// The frame as a Mermaid flowchart (the text inside a ```mermaid block).
pub fn mermaid(listing: &FrameListing) -> String {
    let g = graph(listing);
    let mut out = String::from("flowchart TB\n");
    let _ = writeln!(out, "  {}([{}])", g.start.id, mermaid_quoted(&g.start.lines));
    for group in Group::ALL {
        let members: Vec<&Node> = g.steps.iter().filter(|(s, _)| *s == group).map(|(_, n)| n).collect();
        if members.is_empty() {
            continue;
        }
        let _ = writeln!(out, "  subgraph {} [{}]", group.id(), mermaid_quoted(&[group.title().to_string()]));
        for n in members {
            let _ = writeln!(out, "    {}[{}]", n.id, mermaid_quoted(&n.lines));
        }
        out += "  end\n";
    }
    if let Some(after) = &g.after {
        let _ = writeln!(out, "  {}([{}])", after.id, mermaid_quoted(&after.lines));
    }
    for t in &g.targets {
        let _ = writeln!(out, "  {}[({})]", t.id, mermaid_quoted(&t.lines));
    }
    for e in &g.edges {
        let arrow = match e.kind {
            EdgeKind::Order => "==>",
            EdgeKind::Read => "-.->",
            EdgeKind::Write => "-->",
        };
        let label = if e.lines.is_empty() { String::new() } else { format!("|{}|", mermaid_quoted(&e.lines)) };
        let _ = writeln!(out, "  {} {arrow}{label} {}", e.from, e.to);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_safe_and_labels_escaped() {
        // Catches `safe` keeping a dot (color.readback would be two tokens to dot) and a
        // quote left raw in either format's label.
        assert_eq!(safe("color.readback"), "color_readback");
        assert_eq!(dot_quoted(&["a\"b".into(), "c".into()]), "\"a\\\"b\\nc\"");
        assert_eq!(mermaid_quoted(&["a\"b<c>".into(), "#d".into()]), "\"a#quot;b#lt;c#gt;<br/>#35;d\"");
    }
}
