//! Regression: SIGINT during `solve` and SIGTERM during `sweep` leave either no new output (the
//! previous set untouched) or the whole new set, and no staging directory or temporary file; the exit
//! code is 130 (128 + SIGINT, the shell's convention, for every handled signal).
#![cfg(unix)]

use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn sigint_during_solve_leaves_nothing_half_made() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let problem = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml");
    let child = Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .arg("solve")
        .arg(&problem)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The seed problem's search takes minutes; 1 s in, it is in the middle of simulating.
    std::thread::sleep(Duration::from_secs(1));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    // Interrupted (130), unless the run had already ended (0 feasible, 1 infeasible).
    let code = o.status.code();
    assert!(matches!(code, Some(130 | 0 | 1)), "{code:?}: {err}");
    // Beside the output directory: nothing but it (no `.out.staging-<pid>`, `.out.old-<pid>`).
    let beside = names(dir.path());
    assert!(beside.is_empty() || beside == ["out"], "{beside:?}");
    if code == Some(130) {
        assert!(err.contains("interrupted"), "{err}");
        assert!(beside.is_empty(), "an interrupted run published {beside:?}");
    } else {
        let inside = names(&out);
        for name in [
            "report.md",
            "report.html",
            "results.json",
            "design-space.svg",
        ] {
            assert!(
                inside.iter().any(|n| n == name),
                "{name} missing: {inside:?}"
            );
        }
        // Of the hidden entries only the set's manifest.
        assert!(
            !inside
                .iter()
                .any(|n| n.starts_with('.') && n != hoistopt::report::MANIFEST),
            "{inside:?}"
        );
    }
}

#[test]
fn sigterm_during_sweep_leaves_the_previous_set_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // The previous set (the tool's: its manifest names it).
    hoistopt::report::publish_set(&out, &[("sweep.md".into(), "previous".into())]).unwrap();
    let problem = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml");
    // Eight frame masses x four cases: several seconds of simulation; 1 s in, it is mid-way.
    let child = Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .arg("sweep")
        .arg(&problem)
        .args([
            "--set",
            "baseline.frame_mass=400,450,500,550,600,650,700,750",
        ])
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(1));
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let code = o.status.code();
    assert!(
        matches!(code, Some(130 | 0)),
        "{code:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(names(dir.path()), ["out"], "no staging entries beside out");
    let inside = names(&out);
    if code == Some(130) {
        // The previous set is untouched.
        assert_eq!(inside, [hoistopt::report::MANIFEST, "sweep.md"]);
        assert_eq!(
            std::fs::read_to_string(out.join("sweep.md")).unwrap(),
            "previous"
        );
    } else {
        for name in ["sweep.csv", "sweep.md", "metrics.svg"] {
            assert!(inside.iter().any(|n| n == name), "{name}: {inside:?}");
        }
    }
}

/// `solve` of the seed problem (minutes of search) with its stderr as given, sent `signal` 1 s in.
fn solve_signalled(
    stderr: std::process::Stdio,
    signal: &str,
    close_stderr: bool,
) -> (Option<i32>, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let problem = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hoistopt"))
        .arg("solve")
        .arg(&problem)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap();
    if close_stderr {
        // The reader goes away (as `tee` does on Ctrl-C): every later write to stderr fails.
        drop(child.stderr.take());
    }
    std::thread::sleep(Duration::from_secs(1));
    let kill = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let code = child.wait().unwrap().code();
    (code, names(dir.path()))
}

/// Signals end the run (exit 130, no output) also when stderr cannot be written: a full device, or a
/// pipe whose reader has gone. Once the handler's message write failed with a panic of the handler
/// thread, and the run went on to write its whole report and exit 0.
#[test]
fn signals_end_the_run_when_stderr_cannot_be_written() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    for (signal, stderr, close) in [
        ("-TERM", std::process::Stdio::from(full), false),
        ("-INT", std::process::Stdio::piped(), true),
        ("-HUP", std::process::Stdio::piped(), true),
    ] {
        let (code, beside) = solve_signalled(stderr, signal, close);
        assert_eq!(code, Some(130), "{signal}");
        assert!(beside.is_empty(), "{signal}: {beside:?}");
    }
}

/// A standard output that cannot be written is a runtime failure (exit 3) with a message, never a
/// panic: a pipe closed before the first write (`hoistopt schema | head -c 0`), a full device
/// (`hoistopt check FILE > /dev/full`).
#[test]
fn an_unwritable_stdout_is_exit_3_not_a_panic() {
    let bin = env!("CARGO_BIN_EXE_hoistopt");
    let problem = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/seed-108m.toml");
    // A pipe whose read end is closed before the child starts: its first write fails with EPIPE
    // whatever the timing (closing the read end after the spawn raced the child's write, which a
    // schema smaller than the pipe's buffer then completed).
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(bin)
        .arg("schema")
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("cannot write to standard output"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = Command::new(bin)
        .arg("check")
        .arg(&problem)
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("cannot write to standard output"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// A quick solve: the seed problem without its machine model and compensation, 6 ropes of one
/// rope, one load case, four modes (tens of seconds).
fn quick_solve_text() -> String {
    let text = include_str!("../../problems/seed-108m.toml");
    let mut doc: toml::Table = toml::from_str(text).unwrap();
    doc.remove("machine");
    doc.remove("emergency_stop");
    doc.remove("uncertainty");
    let mut edit = |table: &str, key: &str, v: toml::Value| {
        let mut t = doc[table].as_table().unwrap().clone();
        t.insert(key.into(), v);
        doc.insert(table.into(), t.into());
    };
    edit("design", "ropes", vec!["seed-13"].into());
    edit("design", "rope_count", vec![6, 6].into());
    edit("cases", "load_fractions", vec![1.0].into());
    edit("cases", "directions", vec!["up"].into());
    edit("model", "modes", 4.into());
    toml::to_string(&doc).unwrap()
}

/// `--progress`: with stderr not a terminal, `auto` (the default) prints one line per search stage
/// ending with the final runs; `never` prints none. Once a long run printed nothing until its end.
#[test]
fn progress_lines_go_to_stderr_when_it_is_not_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("p.toml");
    std::fs::write(&f, quick_solve_text()).unwrap();
    let solve = |mode: &str| {
        let f = f.clone();
        let out = dir.path().join(mode);
        let mode = mode.to_string();
        std::thread::spawn(move || {
            Command::new(env!("CARGO_BIN_EXE_hoistopt"))
                .arg("solve")
                .arg(&f)
                .arg("--out")
                .arg(&out)
                .args(["--progress", &mode])
                .output()
                .unwrap()
        })
    };
    let (auto, never) = (solve("auto"), solve("never"));
    let (auto, never) = (auto.join().unwrap(), never.join().unwrap());
    let err = String::from_utf8_lossy(&auto.stderr);
    assert!(matches!(auto.status.code(), Some(0 | 1)), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("solve: ")).collect();
    assert!(
        lines[0].contains("combination(s) of rope and rope count"),
        "{err}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("screening by the rope rules done")),
        "{err}"
    );
    assert!(
        lines.iter().any(|l| l.contains("global search done")),
        "{err}"
    );
    assert!(lines.last().unwrap().contains("final runs done"), "{err}");
    let err = String::from_utf8_lossy(&never.stderr);
    assert!(matches!(never.status.code(), Some(0 | 1)), "{err}");
    assert!(!err.lines().any(|l| l.starts_with("solve: ")), "{err}");
}
