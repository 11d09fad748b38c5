//! Regression: module dependencies point one way. The physics modules (`consts`, `motion`, `rope`,
//! `comfort`, `sim`, `sheet`, `installation`, `traction`) and the formatting of quantities
//! (`quantity`) take their own parameter types and import nothing of the problem file, the
//! assessment pipeline, the search, the reports or the CLI; `assess`, `landing` and `stop` (the
//! pipeline shared by simulate, sweep and solve) sit below `optimize`; `report` does not import `cli`. This broke the former cycles
//! `problem <-> rope::standards` and `cli <-> report::sweep`.

use std::collections::BTreeSet;
use std::path::Path;

/// Top-level modules a file of module `m` may not name.
fn forbidden(m: &str) -> &'static [&'static str] {
    const ABOVE_PHYSICS: &[&str] = &[
        "problem", "sweep", "assess", "optimize", "report", "api", "cli",
    ];
    match m {
        "consts" | "motion" | "rope" | "comfort" | "sim" | "sheet" | "installation"
        | "traction" | "quantity" => ABOVE_PHYSICS,
        "problem" | "sweep" => &["assess", "optimize", "report", "api", "cli"],
        "assess" | "landing" | "stop" => &["optimize", "report", "api", "cli"],
        "optimize" => &["report", "api", "cli"],
        "report" => &["api", "cli"],
        "api" => &["cli"],
        _ => &[],
    }
}

/// The top-level modules named as `crate::<name>` in `text`.
fn crate_refs(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in text.match_indices("crate::") {
        let rest = &text[i + 7..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() {
            out.insert(name);
        }
        // `use crate::{a, b::c}` groups.
        if rest.starts_with('{') {
            let group = &rest[1..rest.find('}').unwrap_or(rest.len())];
            for part in group.split(',') {
                let n: String = part
                    .trim()
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if !n.is_empty() {
                    out.insert(n);
                }
            }
        }
    }
    out
}

fn visit(dir: &Path, module: Option<&str>, bad: &mut Vec<String>, seen: &mut usize) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        let m = module.map(str::to_string).unwrap_or(stem.clone());
        if p.is_dir() {
            visit(&p, Some(&m), bad, seen);
        } else if p.extension().is_some_and(|e| e == "rs") {
            *seen += 1;
            let text = std::fs::read_to_string(&p).unwrap();
            for r in crate_refs(&text) {
                if forbidden(&m).contains(&r.as_str()) {
                    bad.push(format!("{}: module {m} names crate::{r}", p.display()));
                }
            }
        }
    }
}

#[test]
fn dependencies_point_one_way() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut bad = Vec::new();
    let mut seen = 0;
    visit(&src, None, &mut bad, &mut seen);
    assert!(seen > 20, "scanned only {seen} files");
    assert!(bad.is_empty(), "layering violations:\n{}", bad.join("\n"));
}

#[test]
fn the_reference_scanner_sees_grouped_imports() {
    // The scanner must catch both spellings, or the test above could not fail.
    let r = crate_refs("use crate::{cli::X, report};\nlet a = crate::problem::G;");
    assert!(r.contains("cli") && r.contains("report") && r.contains("problem"));
}

#[test]
fn the_pipeline_is_its_own_module() {
    // `optimize::evaluate` moved to `assess`; the search re-uses it.
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    assert!(src.join("assess.rs").exists() || src.join("assess").is_dir());
    assert!(!src.join("optimize/evaluate.rs").exists());
    let solve = std::fs::read_to_string(src.join("optimize/solve/mod.rs")).unwrap();
    assert!(solve.contains("crate::assess"));
}

/// Every `.rs` file under `src/` with its module path (`optimize/solve.rs` → `optimize::solve`,
/// `optimize/mod.rs` → `optimize`), sorted.
fn module_files() -> Vec<(String, String)> {
    fn walk(dir: &Path, prefix: &str, out: &mut Vec<(String, String)>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            let path = if prefix.is_empty() {
                stem.clone()
            } else {
                format!("{prefix}::{stem}")
            };
            if p.is_dir() {
                walk(&p, &path, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                let module = match stem.as_str() {
                    "mod" => prefix.to_string(),
                    "lib" | "main" if prefix.is_empty() => continue,
                    _ => path,
                };
                let text = std::fs::read_to_string(&p).unwrap();
                // Code only: comments (doc links included) are not dependencies.
                let code: String = text
                    .lines()
                    .map(|l| l.split("//").next().unwrap_or(""))
                    .collect::<Vec<_>>()
                    .join("\n");
                out.push((module, code));
            }
        }
    }
    let mut out = Vec::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        "",
        &mut out,
    );
    out
}

/// The module paths named in `code` of module `m` (`crate::a::b::…`, `super::x::…`, `self::x::…`,
/// grouped imports included), each cut to the longest prefix that is a module of `known`.
fn file_refs(m: &str, code: &str, known: &BTreeSet<String>) -> BTreeSet<String> {
    let parent = |p: &str| {
        p.rsplit_once("::")
            .map_or(String::new(), |(a, _)| a.to_string())
    };
    let bases = [
        ("crate::", String::new()),
        ("super::", parent(m)),
        ("self::", m.to_string()),
    ];
    let resolve = |base: &str, tail: &str| -> Option<String> {
        let mut best = known.contains(base).then(|| base.to_string());
        let mut path = base.to_string();
        for seg in tail.split("::") {
            let seg: String = seg
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if seg.is_empty() {
                break;
            }
            path = if path.is_empty() {
                seg
            } else {
                format!("{path}::{seg}")
            };
            if known.contains(&path) {
                best = Some(path.clone());
            }
        }
        best
    };
    let mut out = BTreeSet::new();
    for (prefix, base) in &bases {
        for (i, _) in code.match_indices(prefix) {
            // `super::` inside `crate::a::super::` does not occur; skip identifiers ending in it.
            if i > 0 && code[..i].ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_') {
                continue;
            }
            let rest = &code[i + prefix.len()..];
            if let Some(group) = rest.strip_prefix('{') {
                let group = &group[..group.find('}').unwrap_or(group.len())];
                for part in group.split(',') {
                    out.extend(resolve(base, part.trim()));
                }
            } else {
                let tail: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                // `a::b::{x, y}`: the path before the group.
                out.extend(resolve(base, tail.trim_end_matches(':')));
            }
        }
    }
    out.remove(m);
    out
}

/// No import cycle between files: the graph of `crate::`/`super::`/`self::` references between
/// modules, without a parent's references to its own children (re-exports), has no cycle. Found
/// by depth-first search; the message names one cycle.
#[test]
fn no_import_cycles_between_files() {
    let files = module_files();
    let known: BTreeSet<String> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut edges: std::collections::BTreeMap<String, BTreeSet<String>> = Default::default();
    for (m, code) in &files {
        let refs = file_refs(m, code, &known);
        let own_children = |r: &String| r.starts_with(&format!("{m}::")) || m.is_empty();
        edges
            .entry(m.clone())
            .or_default()
            .extend(refs.into_iter().filter(|r| !own_children(r)));
    }
    fn dfs(
        n: &str,
        edges: &std::collections::BTreeMap<String, BTreeSet<String>>,
        state: &mut std::collections::BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for next in edges.get(n).into_iter().flatten() {
            match state.get(next).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|s| s == next).unwrap();
                    let mut cycle = stack[at..].to_vec();
                    cycle.push(next.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = dfs(next, edges, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state: std::collections::BTreeMap<String, u8> = Default::default();
    let mut cycles = Vec::new();
    for m in edges.keys() {
        if state.get(m).copied().unwrap_or(0) == 0 {
            if let Some(c) = dfs(m, &edges, &mut state, &mut Vec::new()) {
                cycles.push(c.join(" -> "));
                break;
            }
        }
    }
    assert!(files.len() > 20, "scanned only {} files", files.len());
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_cycle_scanner_resolves_super_and_groups() {
    let known: BTreeSet<String> = ["optimize", "optimize::solve", "optimize::space", "problem"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let code =
        "use super::{space::X, Bounds};\nlet y = super::solve::grow(x);\nuse crate::problem::G;";
    let r = file_refs("optimize::stages", code, &known);
    let want: BTreeSet<String> = ["optimize", "optimize::solve", "optimize::space", "problem"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(r, want);
}
