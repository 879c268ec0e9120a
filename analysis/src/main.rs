//! `recorder-analysis`: `recorder report|export|watch`, which `recorder`
//! hands over to this binary; parsing, running and the exit code are all
//! `analysis::cli`.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(analysis::cli::main().number())
}
