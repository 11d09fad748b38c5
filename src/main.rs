//! The `hoistopt` binary: everything lives in the library's `cli` module.

fn main() -> std::process::ExitCode {
    hoistopt::cli::main()
}
