//! The FMU log sink: FMU messages (through the `log` crate, where `fmi` sends them) to stderr
//! with the name of the instance that was being called; the last of them kept for tests.

// The log sink: FMU messages (through the `log` crate, where `fmi` sends them) to stderr with
// the instance that was being called.

thread_local! {
    static CURRENT: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Marks an FMU instance as the one being called until dropped.
pub(super) struct CurrentInstance;

impl CurrentInstance {
    pub(super) fn set(name: &str) -> Self {
        CURRENT.with(|c| c.borrow_mut().push(name.to_string()));
        CurrentInstance
    }
}

impl Drop for CurrentInstance {
    fn drop(&mut self) {
        CURRENT.with(|c| {
            c.borrow_mut().pop();
        });
    }
}

static LOG: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// The most FMU log lines [`fmu_log`] keeps.
const LOG_KEEP: usize = 1000;

struct Sink;

impl log::Log for Sink {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Info
    }

    fn log(&self, r: &log::Record) {
        if !self.enabled(r.metadata()) {
            return;
        }
        let instance = CURRENT.with(|c| c.borrow().last().cloned());
        // Only what an FMU (or `fmi` about an FMU call) says; other crates' chatter is not
        // the run's business.
        let Some(instance) = instance else { return };
        let line = format!(
            "fmu \"{instance}\" [{} {}]: {}",
            r.level().as_str().to_lowercase(),
            r.target(),
            r.args()
        );
        eprintln!("{line}");
        let mut log = LOG.lock().unwrap_or_else(|e| e.into_inner());
        if log.len() >= LOG_KEEP {
            log.remove(0);
        }
        log.push(line);
    }

    fn flush(&self) {}
}

static SINK: Sink = Sink;

pub(super) fn install_log_sink() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if log::set_logger(&SINK).is_ok() {
            log::set_max_level(log::LevelFilter::Info);
        }
    });
}

/// The last FMU log lines (at most 1000), oldest first: `fmu "INSTANCE" [LEVEL CATEGORY]:
/// MESSAGE`.
pub fn fmu_log() -> Vec<String> {
    LOG.lock().unwrap_or_else(|e| e.into_inner()).clone()
}
