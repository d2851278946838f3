//! Standard output, for every command: the one place that prints to it.
//!
//! Files come first: a failure to print never stops a command, so its output files are
//! written whole whatever happens to stdout. A closed reader (`| head -1`: EPIPE) makes
//! every later print a no-op and the command ends as it would have (exit 0 when all else
//! went well), as `cat` and `grep` do under a shell that ignores SIGPIPE. Any other failure
//! (a full disk, /dev/full: ENOSPC) is kept, later prints are dropped, and `finish` returns
//! it as an error naming standard output (exit 1).

use gbshade::Error;
use std::io::{ErrorKind, Write};
use std::sync::Mutex;

/// What standard output has done so far.
enum State {
    /// Every print so far was written.
    Open,
    /// The reader went away (EPIPE): nothing more is printed, and that is not an error.
    Closed,
    /// A write failed otherwise; reported by `finish`.
    Failed(std::io::Error),
}

static STATE: Mutex<State> = Mutex::new(State::Open);

/// Writes `text` to standard output and flushes it (so a failure is seen here, not at exit).
pub fn print(text: &str) {
    write(text.as_bytes());
}

/// Writes `bytes` to standard output and flushes them (an image: `render --out -`).
pub fn write(bytes: &[u8]) {
    let mut state = STATE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if !matches!(*state, State::Open) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(bytes).and_then(|()| out.flush()) {
        *state = if e.kind() == ErrorKind::BrokenPipe { State::Closed } else { State::Failed(e) };
    }
}

/// `text` and a newline.
pub fn println(text: &str) {
    print(&format!("{text}\n"));
}

/// The first failure to print other than a closed reader, as an error naming standard output.
pub fn finish() -> Result<(), Error> {
    let mut state = STATE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    match std::mem::replace(&mut *state, State::Closed) {
        State::Failed(e) => Err(Error::io("standard output", e)),
        State::Open | State::Closed => Ok(()),
    }
}
