//! The `hoistopt` binary: the command line (`cli.rs`: commands, flags, exit codes, signals) over the
//! library's [`hoistopt::api`]. The library modules the command line names are re-exported here, so
//! that `cli.rs` names them as `crate::<module>`.

pub use hoistopt::{api, assess, motion, optimize, problem, report, rope};

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
