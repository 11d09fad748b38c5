#![allow(dead_code)] // each test file uses only some of the helpers
/// Shared by the hardening tests: the seed problem with edits that must apply, and the binary.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn seed_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml"))
        .unwrap()
}

/// The text without its `[name]` table (from the header line to the next table header); panics when
/// it has none, so a test cannot silently stop removing it when the shipped file changes.
pub fn without_table(text: &str, name: &str) -> String {
    let header = format!("\n[{name}]");
    let start = text
        .find(&header)
        .unwrap_or_else(|| panic!("the problem text has no [{name}] table"));
    let rest = &text[start + header.len()..];
    let end = rest
        .find("\n[")
        .map_or(text.len(), |i| start + header.len() + i);
    format!("{}{}", &text[..start], &text[end..])
}

/// The seed problem with its one nominal scenario: the shipped file without its `[uncertainty]`
/// table (the rope loss time of `[damping]`, 3 ms), for tests that pose their own scenarios or count
/// the simulations of one scenario.
pub fn seed_nominal_text() -> String {
    without_table(&seed_text(), "uncertainty")
}

/// [`seed_nominal_text`] in a file, written once per test binary (into the target's tmp dir) before
/// any process reads it, for tests that pass a path.
pub fn seed_nominal_path() -> PathBuf {
    static SEED: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    SEED.get_or_init(|| {
        let p = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("{}-seed-nominal.toml", env!("CARGO_CRATE_NAME")));
        std::fs::write(&p, seed_nominal_text()).unwrap();
        p
    })
    .clone()
}

/// Replace the line starting with `from` (after leading spaces) by `to`; panics when no line does,
/// so a test cannot silently stop applying its edit when the shipped file changes.
pub fn set_line(text: &str, from: &str, to: &str) -> String {
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if !done && l.trim_start().starts_with(from) {
                done = true;
                to.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no line starts with {from:?}");
    out.join("\n") + "\n"
}

pub fn write(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("p.toml");
    std::fs::write(&p, text).unwrap();
    p
}

pub fn run(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .args(args)
        .output()
        .unwrap()
}

/// `hoistopt <command> <file> --out <out>`: the shape of every run that writes an output set.
pub fn run_out(command: &str, file: &Path, out: &Path) -> Output {
    run(&[
        command.as_ref(),
        file.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ])
}

pub fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr)
}

/// `str::replace` that asserts the text to replace is there: a test case built by editing a problem
/// file's text must not silently stop applying its edit when the file changes.
pub trait Edit {
    /// Every occurrence of `from` replaced by `to`; panics when there is none.
    fn edit(&self, from: &str, to: &str) -> String;
    /// The first occurrence of `from` replaced by `to`; panics when there is none.
    fn edit_once(&self, from: &str, to: &str) -> String;
}

impl Edit for str {
    fn edit(&self, from: &str, to: &str) -> String {
        assert!(self.contains(from), "the problem text has no {from:?}");
        self.replace(from, to)
    }

    fn edit_once(&self, from: &str, to: &str) -> String {
        assert!(self.contains(from), "the problem text has no {from:?}");
        self.replacen(from, to, 1)
    }
}
