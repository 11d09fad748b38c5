//! The optimiser returns explanations as data (`src/optimize/explain.rs`: why a combination was
//! screened out or lost, what sets a priced item, what the neighbouring rope count gave, why the
//! knee is recommended); the report writes the sentences (`src/report/explain.rs`).
//!
//! The rule checked: outside the test modules (code before a file's first `#[cfg(test)]`), every
//! `format!(` in `src/optimize/` builds an error message (an `…Error` on its line) or is one of the
//! few listed below, each with its reason. A new sentence in the optimiser fails here; it belongs in
//! `src/report/explain.rs`, over a typed value.

use std::path::Path;

/// The `format!` calls that are neither errors nor explanations, per file: (path, count, reason).
const ALLOWED: &[(&str, usize, &str)] = &[
    (
        "src/optimize/explain.rs",
        7,
        "BoundItem::name: a bound's name is its identifier in the binding list, the sensitivities \
         and results.json (as a constraint's name is), written once",
    ),
    (
        "src/optimize/solve/mod.rs",
        1,
        "the label of a combination on a Pareto front (`6 × 8x19S-FC-11`)",
    ),
];

/// The `format!(` calls of `text` before its first `#[cfg(test)]` that do not build an error, as
/// (line number, line).
fn prose_formats(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .take_while(|(_, l)| l.trim() != "#[cfg(test)]")
        .filter(|(_, l)| !l.trim_start().starts_with("//"))
        .flat_map(|(i, l)| {
            let n = l.matches("format!(").count();
            let error = l.contains("Error");
            (0..if error { 0 } else { n }).map(move |_| (i + 1, l.trim().to_string()))
        })
        .collect()
}

#[test]
fn the_counter_skips_errors_comments_and_tests() {
    let text = "let a = format!(\"x{i}\");\n\
                .map_err(|e| SolveError::Evaluation(format!(\"baseline: {e}\")))?;\n\
                // format!(\"in a comment\")\n\
                #[cfg(test)]\n\
                let b = format!(\"in a test\");\n";
    let hits = prose_formats(text);
    assert_eq!(hits.len(), 1, "{hits:?}");
    assert_eq!(hits[0].0, 1);
}

#[test]
fn optimize_builds_no_sentences() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    crate::rust_files(&root.join("src/optimize"), &mut files);
    assert!(files.len() > 10, "found only {} files", files.len());
    let mut wrong = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let hits = prose_formats(&std::fs::read_to_string(f).unwrap());
        let allowed = ALLOWED
            .iter()
            .find(|(p, _, _)| *p == rel)
            .map_or(0, |(_, n, _)| *n);
        if hits.len() != allowed {
            wrong.push(format!(
                "{rel}: {} format! calls, {allowed} allowed:\n  {}",
                hits.len(),
                hits.iter()
                    .map(|(n, l)| format!("{n}: {l}"))
                    .collect::<Vec<_>>()
                    .join("\n  ")
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "sentences belong in src/report/explain.rs over a typed value \
         (src/optimize/explain.rs):\n{}",
        wrong.join("\n")
    );
    // The renderers exist where the rule sends them.
    let explain = std::fs::read_to_string(root.join("src/report/explain.rs")).unwrap();
    for f in [
        "pub fn sentence(",
        "pub fn why_lost(",
        "pub fn screen_reason(",
        "pub fn knee_reason(",
    ] {
        assert!(explain.contains(f), "src/report/explain.rs has no `{f}`");
    }
}
