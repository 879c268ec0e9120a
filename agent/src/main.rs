//! `agent`: one agent process. Parsing, running and the exit code are all
//! `agent::cli`; this only hands the code back.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(agent::cli::main().number())
}
