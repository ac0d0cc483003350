//! Standard output of every subcommand, with write errors handled instead of panicking.
//!
//! `main.rs` redefines `println!` and `print!` (before `mod commands;`, so their textual scope
//! covers every subcommand) to call [`push`]. Text is buffered and written in chunks of
//! [`CHUNK_BYTES`]; the first write error is remembered and later text is dropped. [`finish`]
//! writes the rest and returns that error, so that `main` can end quietly on a closed pipe
//! (`luenberger analyze … | head -1`) and report any other failure (`> /dev/full`) with exit
//! status 1. The std macros panic in both cases.

use std::cell::RefCell;
use std::fmt::{self, Write as _};
use std::io::{self, Write as _};

/// Buffered text is written to standard output once it reaches this many bytes.
pub const CHUNK_BYTES: usize = 64 * 1024;

#[derive(Default)]
struct Out {
    buffer: String,
    error: Option<io::Error>,
}

thread_local! {
    static OUT: RefCell<Out> = RefCell::new(Out::default());
}

fn write_buffer(out: &mut Out) {
    if out.error.is_none() && !out.buffer.is_empty() {
        let mut stdout = io::stdout().lock();
        if let Err(e) = stdout.write_all(out.buffer.as_bytes()).and_then(|()| stdout.flush()) {
            out.error = Some(e);
        }
    }
    out.buffer.clear();
}

/// Appends formatted text to standard output (see the module docs).
pub fn push(args: fmt::Arguments<'_>) {
    OUT.with(|cell| {
        let mut out = cell.borrow_mut();
        if out.error.is_some() {
            return;
        }
        // Formatting into a String cannot fail.
        let _ = out.buffer.write_fmt(args);
        if out.buffer.len() >= CHUNK_BYTES {
            write_buffer(&mut out);
        }
    });
}

/// Writes what is left and returns the first write error, if any.
///
/// # Errors
/// The first error standard output returned.
pub fn finish() -> io::Result<()> {
    OUT.with(|cell| {
        let mut out = cell.borrow_mut();
        write_buffer(&mut out);
        match out.error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    })
}
