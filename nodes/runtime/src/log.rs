//! Logging to stderr (through `tracing`) and to `/rosout` (`rcl_interfaces/msg/Log`).
//!
//! Use the macros with a [`crate::Node`] or a [`Logger`]:
//! `ros_info!(node, "tick {} done", k)`, `ros_warn!`, `ros_error!`, `ros_debug!`.

pub use crate::args::LogLevel;
use crate::time::Clock;
use ros2_client::rosout::RosoutRaw;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

const LEVELS: [LogLevel; 5] = [
    LogLevel::Debug,
    LogLevel::Info,
    LogLevel::Warn,
    LogLevel::Error,
    LogLevel::Fatal,
];

fn level_index(level: LogLevel) -> u8 {
    LEVELS.iter().position(|l| *l == level).unwrap_or(1) as u8
}

/// A cheap, cloneable logger of one node (can be moved into tasks).
#[derive(Clone)]
pub struct Logger {
    name: String,
    /// The level, shared by the clones (parameter `log_level` changes it at run time).
    level: Arc<AtomicU8>,
    rosout: Option<Arc<ros2_client::NodeLoggingHandle>>,
    clock: Clock,
}

impl std::fmt::Debug for Logger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Logger")
            .field("name", &self.name)
            .field("level", &self.level())
            .finish()
    }
}

impl Logger {
    /// A logger named `name` (ROS 2 style, e.g. `robot1.eslas_sim`) that prints messages at
    /// `level` and above, and also publishes them on `/rosout` when `rosout` is given.
    pub fn new(
        name: &str,
        level: LogLevel,
        rosout: Option<ros2_client::NodeLoggingHandle>,
        clock: Clock,
    ) -> Logger {
        Logger {
            name: name.to_string(),
            level: Arc::new(AtomicU8::new(level_index(level))),
            rosout: rosout.map(Arc::new),
            clock,
        }
    }

    /// A logger that only prints to stderr (for tests and tools).
    pub fn stderr(name: &str, level: LogLevel) -> Logger {
        Logger::new(name, level, None, Clock::wall())
    }

    /// The logger name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Would a message at `level` be logged?
    pub fn enabled(&self, level: LogLevel) -> bool {
        level >= self.level()
    }

    /// The level: messages below it are not logged.
    pub fn level(&self) -> LogLevel {
        LEVELS
            .get(usize::from(self.level.load(Ordering::Relaxed)))
            .copied()
            .unwrap_or(LogLevel::Info)
    }

    /// Changes the level of this logger and its clones, and of the stderr filter this
    /// process installed ([`init_tracing`], unless `RUST_LOG` chose it).
    pub fn set_level(&self, level: LogLevel) {
        self.level.store(level_index(level), Ordering::Relaxed);
        if let Some((h, _)) = OUR_FILTER.get() {
            let f = format!(
                "{},rustdds=error,ros2_client=error,ros2_client::rosout=off",
                level.as_filter()
            );
            if let Ok(f) = tracing_subscriber::EnvFilter::try_new(f) {
                let _ = h.reload(f);
            }
        }
    }

    /// Logs `msg` at `level` (source `file:line`) to stderr and `/rosout`.
    pub fn log(&self, level: LogLevel, msg: &str, file: &str, line: u32) {
        if !self.enabled(level) {
            return;
        }
        let name = &self.name;
        match level {
            LogLevel::Debug => tracing::debug!(target: "eslas", "[{name}] {msg}"),
            LogLevel::Info => tracing::info!(target: "eslas", "[{name}] {msg}"),
            LogLevel::Warn => tracing::warn!(target: "eslas", "[{name}] {msg}"),
            LogLevel::Error | LogLevel::Fatal => tracing::error!(target: "eslas", "[{name}] {msg}"),
        }
        if let Some(handle) = &self.rosout {
            let stamp = ros2_client::builtin_interfaces::Time::from_nanos(
                i64::try_from(self.clock.now().as_nanos()).unwrap_or(i64::MAX),
            );
            let lvl = match level {
                LogLevel::Debug => ros2_client::ros2::LogLevel::Debug,
                LogLevel::Info => ros2_client::ros2::LogLevel::Info,
                LogLevel::Warn => ros2_client::ros2::LogLevel::Warn,
                LogLevel::Error => ros2_client::ros2::LogLevel::Error,
                LogLevel::Fatal => ros2_client::ros2::LogLevel::Fatal,
            };
            handle.rosout_raw(stamp, lvl, name, msg, file, "", line);
        }
    }

    /// Logs at debug level.
    pub fn debug(&self, msg: &str) {
        self.log(LogLevel::Debug, msg, "", 0);
    }
    /// Logs at info level.
    pub fn info(&self, msg: &str) {
        self.log(LogLevel::Info, msg, "", 0);
    }
    /// Logs at warn level.
    pub fn warn(&self, msg: &str) {
        self.log(LogLevel::Warn, msg, "", 0);
    }
    /// Logs at error level.
    pub fn error(&self, msg: &str) {
        self.log(LogLevel::Error, msg, "", 0);
    }
}

/// The installed filter's handle and its node level, when the filter is ours (no
/// `RUST_LOG`), so that [`quiet_dds_teardown`] can change it.
static OUR_FILTER: std::sync::OnceLock<(
    tracing_subscriber::reload::Handle<tracing_subscriber::EnvFilter, tracing_subscriber::Registry>,
    &'static str,
)> = std::sync::OnceLock::new();

/// Installs the stderr `tracing` subscriber once per process: `RUST_LOG` when set, else
/// `level` for the nodes, errors only for the DDS stack (`rustdds`, `ros2_client`).
pub fn init_tracing(level: LogLevel) {
    use tracing_subscriber::layer::SubscriberExt;
    use tracing_subscriber::util::SubscriberInitExt;
    let user = std::env::var("RUST_LOG")
        .ok()
        .filter(|f| !f.trim().is_empty());
    let filter = user.clone().unwrap_or_else(|| {
        format!(
            "{},rustdds=error,ros2_client=error,ros2_client::rosout=off",
            level.as_filter()
        )
    });
    let env_filter = tracing_subscriber::EnvFilter::try_new(&filter)
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(level.as_filter()));
    let (layer, handle) = tracing_subscriber::reload::Layer::new(env_filter);
    let installed = tracing_subscriber::registry()
        .with(layer)
        .with(tracing_subscriber::fmt::layer().with_writer(std::io::stderr))
        .try_init()
        .is_ok();
    if installed && user.is_none() {
        let _ = OUR_FILTER.set((handle, level.as_filter()));
    }
}

/// Silences the DDS stack's own log from here on (unless `RUST_LOG` chose the filter):
/// called when a node shuts down, where RustDDS and ros2-client log "Cannot remove
/// Writer/Reader" and "Cannot notify spin task to stop" at error level for entities
/// whose participant has already stopped (harmless: the process is exiting), which would
/// otherwise end every clean run with error lines.
pub fn quiet_dds_teardown() {
    if let Some((h, level)) = OUR_FILTER.get() {
        let f = format!("{level},rustdds=off,ros2_client=off");
        if let Ok(f) = tracing_subscriber::EnvFilter::try_new(f) {
            let _ = h.reload(f);
        }
    }
}

/// Logs at info level: `ros_info!(node_or_logger, "format {}", args)`.
#[macro_export]
macro_rules! ros_info {
    ($target:expr, $($arg:tt)+) => {
        $target.log($crate::LogLevel::Info, &format!($($arg)+), file!(), line!())
    };
}

/// Logs at warn level: `ros_warn!(node_or_logger, "format {}", args)`.
#[macro_export]
macro_rules! ros_warn {
    ($target:expr, $($arg:tt)+) => {
        $target.log($crate::LogLevel::Warn, &format!($($arg)+), file!(), line!())
    };
}

/// Logs at error level: `ros_error!(node_or_logger, "format {}", args)`.
#[macro_export]
macro_rules! ros_error {
    ($target:expr, $($arg:tt)+) => {
        $target.log($crate::LogLevel::Error, &format!($($arg)+), file!(), line!())
    };
}

/// Logs at debug level: `ros_debug!(node_or_logger, "format {}", args)`.
#[macro_export]
macro_rules! ros_debug {
    ($target:expr, $($arg:tt)+) => {
        $target.log($crate::LogLevel::Debug, &format!($($arg)+), file!(), line!())
    };
}
