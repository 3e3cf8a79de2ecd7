//! Every line the binary prints goes through here, so that no write can panic and no input
//! can drive the terminal.
//!
//! `print!` panics when stdout fails (a closed pipe, a full disk); [`out!`] and [`outln!`]
//! return a [`StdoutError`] instead, which `main` turns into a quiet exit for a closed pipe
//! (`speculum scene check FILE | head -1` is a normal use) and an error exit for anything
//! else. Text is passed through [`printable`] first: names and paths from input files may hold
//! escape sequences.

use std::fmt;
use std::io::{self, Write};

/// Writing to standard output failed.
#[derive(Debug)]
pub struct StdoutError(pub io::Error);

impl fmt::Display for StdoutError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write to standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {}

impl StdoutError {
    /// Whether the reader went away (a closed pipe): not worth an error message.
    pub fn is_closed_pipe(&self) -> bool {
        self.0.kind() == io::ErrorKind::BrokenPipe
    }
}

/// `text` with control characters other than line breaks and tabs written as escapes
/// (`\u{1b}`), so that what a file holds reaches the terminal as text, never as commands.
pub fn printable(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(is_unsafe) {
        return text.into();
    }
    let mut s = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        if is_unsafe(c) {
            s.extend(c.escape_default());
        } else {
            s.push(c);
        }
    }
    s.into()
}

fn is_unsafe(c: char) -> bool {
    c.is_control() && c != '\n' && c != '\t'
}

/// Writes to standard output and flushes, so that a failure is seen here rather than lost
/// at exit.
pub fn stdout(args: fmt::Arguments) -> Result<(), StdoutError> {
    let text = match args.as_str() {
        Some(s) => printable(s).into_owned(),
        None => printable(&args.to_string()).into_owned(),
    };
    let mut lock = io::stdout().lock();
    lock.write_all(text.as_bytes())
        .and_then(|()| lock.flush())
        .map_err(StdoutError)
}

/// The most characters of one line that standard error shows; the libraries cut names
/// from input files shorter, so this only catches what they missed.
const MAX_ERROR_LINE_CHARS: usize = 2000;

/// `text` with every line longer than [`MAX_ERROR_LINE_CHARS`] cut, saying how much is left
/// out.
fn cut_long_lines(text: &str) -> String {
    let mut s = String::with_capacity(text.len().min(64 << 10));
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            s.push('\n');
        }
        match line.char_indices().nth(MAX_ERROR_LINE_CHARS) {
            Some((at, _)) => {
                s.push_str(&line[..at]);
                s.push_str(&format!("… ({} more bytes)", line.len() - at));
            }
            None => s.push_str(line),
        }
    }
    s
}

/// Writes to standard error. A failure is ignored: standard error is where failures are
/// reported, so there is nowhere left to tell; the exit status still says it.
pub fn stderr(args: fmt::Arguments) {
    let text = cut_long_lines(&args.to_string());
    let mut lock = io::stderr().lock();
    let _ = lock
        .write_all(printable(&text).as_bytes())
        .and_then(|()| lock.flush());
}

/// `print!` that returns a [`StdoutError`] instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::stdout(format_args!($($arg)*))
    };
}

/// `println!` that returns a [`StdoutError`] instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::out::stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that cannot panic.
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::out::stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use {errln, out, outln};

#[cfg(test)]
mod tests {
    use super::{cut_long_lines, printable};

    #[test]
    fn long_lines_are_cut_short_ones_kept() {
        let long = format!("{}\nshort", "é".repeat(2500));
        let cut = cut_long_lines(&long);
        assert_eq!(
            cut,
            format!("{}… (1000 more bytes)\nshort", "é".repeat(2000))
        );
    }

    #[test]
    fn control_characters_are_escaped_line_breaks_kept() {
        assert_eq!(
            printable("a\u{1b}[2Jb\u{7}\n\tc"),
            "a\\u{1b}[2Jb\\u{7}\n\tc"
        );
        assert_eq!(printable("plain"), "plain");
        assert_eq!(printable("\r"), "\\r");
    }
}
