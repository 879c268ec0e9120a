//! User-facing output as structured events: every message a process gives
//! its user is a `tracing` event with a stable `event` name and its values
//! as fields (`tracing::info!(event = "session_over", episodes, "...")`).
//! By default they print for people, one line each (`agent helper: session
//! over ...`); with `--log-format json` (or `EMPATHY_LOG_FORMAT=json`, which
//! launched children inherit) as one JSON object per line on stderr, which
//! is what tests and scripts read. Rewording a message then breaks nothing.

use std::fmt::Write as _;
use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::fmt::{format::Writer, FmtContext, FormatEvent, FormatFields};
use tracing_subscriber::registry::LookupSpan;

/// How events are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum LogFormat {
    /// One line per event for people: `process: message`.
    #[default]
    Human,
    /// One JSON object per event: `{"level", "process", "event", "message", fields…}`.
    Json,
}

/// The logging flag every binary takes.
#[derive(Debug, Clone, clap::Args)]
pub struct LogArgs {
    /// How to print what happens: `human` lines or `json` objects, one per
    /// line on stderr (the environment's EMPATHY_LOG_FORMAT is the default)
    #[arg(long, value_enum, global = true, env = "EMPATHY_LOG_FORMAT", default_value = "human")]
    pub log_format: LogFormat,
}

/// Installs the subscriber: `default` is the level filter unless RUST_LOG
/// says otherwise; zenoh's own logs are kept to errors. `process` names
/// this process in every line (e.g. `agent helper`).
pub fn init(process: &str, format: LogFormat, default: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(format!("{default},zenoh=error")));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .event_format(Lines { process: process.to_string(), format })
        .try_init();
}

/// [`init`], writing to `file` instead of stderr: for a process whose
/// terminal is a screen (`agent human`), where a log line would tear it.
pub fn init_to_file(process: &str, format: LogFormat, default: &str, file: std::fs::File) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(format!("{default},zenoh=error")));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::sync::Mutex::new(file))
        .with_ansi(false)
        .event_format(Lines { process: process.to_string(), format })
        .try_init();
}

struct Lines {
    process: String,
    format: LogFormat,
}

/// An event's fields, in order, with `message` and `event` apart.
#[derive(Default)]
struct Fields {
    message: String,
    event: Option<String>,
    rest: Vec<(&'static str, serde_json::Value)>,
}

impl Visit for Fields {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        let text = format!("{value:?}");
        match field.name() {
            "message" => self.message = text,
            "event" => self.event = Some(text.trim_matches('"').to_string()),
            name => self.rest.push((name, serde_json::Value::String(text))),
        }
    }
    fn record_str(&mut self, field: &Field, value: &str) {
        match field.name() {
            "message" => self.message = value.to_string(),
            "event" => self.event = Some(value.to_string()),
            name => self.rest.push((name, value.into())),
        }
    }
    fn record_i64(&mut self, field: &Field, value: i64) {
        self.rest.push((field.name(), value.into()));
    }
    fn record_u64(&mut self, field: &Field, value: u64) {
        self.rest.push((field.name(), value.into()));
    }
    fn record_f64(&mut self, field: &Field, value: f64) {
        self.rest.push((field.name(), value.into()));
    }
    fn record_bool(&mut self, field: &Field, value: bool) {
        self.rest.push((field.name(), value.into()));
    }
}

impl<S, N> FormatEvent<S, N> for Lines
where
    S: Subscriber + for<'a> LookupSpan<'a>,
    N: for<'a> FormatFields<'a> + 'static,
{
    fn format_event(&self, _: &FmtContext<'_, S, N>, mut w: Writer<'_>, event: &Event<'_>) -> std::fmt::Result {
        let mut f = Fields::default();
        event.record(&mut f);
        let level = *event.metadata().level();
        match self.format {
            LogFormat::Json => {
                let mut o = serde_json::Map::new();
                o.insert("level".into(), level.as_str().to_ascii_lowercase().into());
                o.insert("process".into(), self.process.clone().into());
                o.insert("target".into(), event.metadata().target().into());
                if let Some(e) = f.event {
                    o.insert("event".into(), e.into());
                }
                o.insert("message".into(), f.message.into());
                for (k, v) in f.rest {
                    o.insert(k.into(), v);
                }
                writeln!(w, "{}", serde_json::Value::Object(o))
            }
            LogFormat::Human => {
                let mut line = format!("{}: ", self.process);
                if level == Level::WARN {
                    line.push_str("warning: ");
                } else if level == Level::ERROR {
                    line.push_str("error: ");
                }
                line.push_str(&f.message);
                // Values are in the message for what people read; the
                // fields of warnings (and of debug output) are shown too.
                if level != Level::INFO && level != Level::ERROR && !f.rest.is_empty() {
                    let fields: Vec<String> = f
                        .rest
                        .iter()
                        .map(|(k, v)| match v {
                            serde_json::Value::String(s) => format!("{k}={s}"),
                            other => format!("{k}={other}"),
                        })
                        .collect();
                    let _ = write!(line, " ({})", fields.join(", "));
                }
                writeln!(w, "{line}")
            }
        }
    }
}

/// Writes to stdout as `print!` does, but when the reader has gone (`|
/// head -1`) ends the process quietly, with exit 0: the output was taken
/// as far as it was wanted. `print!` panics there (exit 101).
pub fn write_out(args: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
    }
}

/// `println!` for the binaries' output (see [`write_out`]).
#[macro_export]
macro_rules! outln {
    () => { $crate::log::write_out(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::log::write_out(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `print!` for the binaries' output (see [`write_out`]).
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => { $crate::log::write_out(format_args!($($arg)*)) };
}
