//! Turning a node's panic into a readable error with its source location, without the default
//! hook's message on stderr for engine worker threads (the error is reported with its node).

use std::any::Any;
use std::cell::RefCell;
use std::sync::Once;

pub const WORKER_PREFIX: &str = "shellflow-worker-";

thread_local! {
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Installs the hook once per process; other threads keep the previous behaviour.
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let on_worker = std::thread::current().name().is_some_and(|n| n.starts_with(WORKER_PREFIX));
            if on_worker {
                let location = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
                let message = payload_text(info.payload());
                LAST_PANIC.with(|last| *last.borrow_mut() = Some(format!("panicked{location}: {message}")));
            } else {
                previous(info);
            }
        }));
    });
}

fn payload_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a non-text panic payload".to_string()
    }
}

/// The message for a caught panic on this thread.
pub fn describe(payload: Box<dyn Any + Send>) -> String {
    LAST_PANIC
        .with(|last| last.borrow_mut().take())
        .unwrap_or_else(|| format!("panicked: {}", payload_text(payload.as_ref())))
}
