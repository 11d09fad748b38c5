//! The size rules of docs/architecture.md: no function over 150 lines and no source file over 1,500
//! lines in `src/`, unit-test modules (`#[cfg(test)] mod ...`) aside. A function's length is counted
//! from its `fn` line to the brace that closes its body, braces inside string and character literals
//! and comments ignored.

use std::path::Path;

/// Longest function allowed [lines].
const MAX_FN_LINES: usize = 150;
/// Longest source file allowed, its unit-test module aside [lines].
const MAX_FILE_LINES: usize = 1500;

/// `line` without its `//` comment and with string and character literals emptied (enough for brace
/// counting in rustfmt-formatted code: no raw strings with braces, no block comments with braces).
fn code_of(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => break,
            '"' => {
                while let Some(d) = chars.next() {
                    match d {
                        '\\' => {
                            chars.next();
                        }
                        '"' => break,
                        _ => {}
                    }
                }
                out.push_str("\"\"");
            }
            // A character literal ('{', '\'', '\u{7b}'); a lifetime ('a) has no closing quote
            // within three characters and is kept.
            '\'' => {
                let rest: String = chars.clone().take(12).collect();
                match rest.find('\'') {
                    Some(end) if end > 0 && (end == 1 || rest.starts_with('\\')) => {
                        for _ in 0..=end {
                            chars.next();
                        }
                        out.push_str("' '");
                    }
                    _ => out.push(c),
                }
            }
            _ => out.push(c),
        }
    }
    out
}

/// Where a line starts a function item: `fn name` after optional visibility and qualifiers.
fn fn_name(line: &str) -> Option<&str> {
    let mut words = line.split_whitespace().peekable();
    while let Some(w) = words.next() {
        match w {
            "pub" | "const" | "unsafe" | "async" | "extern" | "\"C\"" => continue,
            w if w.starts_with("pub(") => continue,
            "fn" => {
                return words
                    .next()
                    .map(|n| n.split(['(', '<']).next().unwrap_or(n))
            }
            _ => return None,
        }
    }
    None
}

/// The functions of one file longer than [`MAX_FN_LINES`] (name, first line, length), and the
/// file's length without its unit-test module.
fn measure(text: &str) -> (Vec<(String, usize, usize)>, usize) {
    let lines: Vec<&str> = text.lines().collect();
    let test_mod = lines
        .windows(2)
        .position(|w| w[0].trim() == "#[cfg(test)]" && w[1].trim_start().starts_with("mod "))
        .unwrap_or(lines.len());
    let mut long = Vec::new();
    let mut i = 0;
    while i < test_mod {
        let Some(name) = fn_name(lines[i]) else {
            i += 1;
            continue;
        };
        let (mut depth, mut opened, mut j) = (0i64, false, i);
        while j < lines.len() {
            let code = code_of(lines[j]);
            depth += code.matches('{').count() as i64 - code.matches('}').count() as i64;
            opened |= code.contains('{');
            if (opened && depth <= 0) || (!opened && code.trim_end().ends_with(';')) {
                break;
            }
            j += 1;
        }
        if j - i + 1 > MAX_FN_LINES {
            long.push((name.to_string(), i + 1, j - i + 1));
        }
        i = if opened { j + 1 } else { i + 1 };
    }
    (long, test_mod)
}

#[test]
fn the_scanner_measures_a_known_function_and_ignores_braces_in_literals() {
    // Closed case: a 4-line function whose body holds braces in a string, a character literal and
    // a comment, then a 153-line one.
    let mut text = String::from(
        "fn short() {\n    let s = \"}}}\";\n    let c = '{'; // }}\n}\npub(crate) fn long() {\n",
    );
    for _ in 0..151 {
        text.push_str("    step();\n");
    }
    text.push_str("}\n");
    let (long, len) = measure(&text);
    assert_eq!(long, vec![("long".to_string(), 5, 153)]);
    assert_eq!(len, 157);
}

#[test]
fn no_function_or_file_in_src_is_over_the_size_limits() {
    let mut files = Vec::new();
    super::rust_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut files,
    );
    assert!(
        files.len() > 50,
        "the source walk found {} files",
        files.len()
    );
    let mut over = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let (long, len) = measure(&text);
        let name = path.display();
        over.extend(
            long.iter()
                .map(|(f, at, n)| format!("{name}:{at} fn {f}: {n} lines")),
        );
        if len > MAX_FILE_LINES {
            over.push(format!("{name}: {len} lines"));
        }
    }
    assert!(
        over.is_empty(),
        "over {MAX_FN_LINES} lines a function or {MAX_FILE_LINES} a file:\n{}",
        over.join("\n")
    );
}
