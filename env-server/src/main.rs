//! `env-server`: parsing, running and the exit code are all
//! `env_server::cli`; this only hands the code back.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(env_server::cli::main().number())
}
