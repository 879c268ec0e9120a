//! `recorder`: parsing, running and the exit code are all `recorder::cli`;
//! this only hands the code back.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(recorder::cli::main().number())
}
