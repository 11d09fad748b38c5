//! Regression: `src/` cites standards clauses, docs/model.md sections or the paper, never the
//! development process ("issue 2 §3", "the issue text", "the spec asks").

use std::path::Path;

/// Every `.rs` file under `dir`, sorted (deterministic failure messages).
/// `issue`/`issues` as a word, or `the spec`/`the specification` (not `the spectral ...`).
fn cites_process(line: &str) -> bool {
    let l = line.to_lowercase();
    let words: Vec<&str> = l
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    words.iter().any(|w| *w == "issue" || *w == "issues")
        || words
            .windows(2)
            .any(|w| w[0] == "the" && (w[1] == "spec" || w[1] == "specification"))
}

#[test]
fn the_matcher_catches_the_known_phrasings() {
    assert!(cites_process("//! seven phases, issue 2 §3."));
    assert!(cites_process(
        "/// This is the series value the spec asks for."
    ));
    assert!(cites_process("// Sources: the issue text"));
    assert!(!cites_process(
        "//! From the spectral radius at infinite frequency"
    ));
}

#[test]
fn src_cites_no_development_process() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    crate::rust_files(&root.join("src"), &mut files);
    assert!(files.len() > 20, "found only {} source files", files.len());
    let mut hits = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            if cites_process(line) {
                hits.push(format!("{rel}:{}: {}", i + 1, line.trim()));
            }
        }
    }
    assert!(hits.is_empty(), "process citations:\n{}", hits.join("\n"));
}
