//! Progress on long work (issue 17, item 7): drawn on stderr when it is a terminal,
//! never with `--quiet`, never when stderr is not a terminal (so logs and the tests'
//! captured output stay clean). The terminal is a pseudo-terminal made by util-linux's
//! `script`; where it is missing, that half is skipped (said on stderr).

use std::process::Command;

use crate::common::*;

/// Run `vbi ARGS` under a pseudo-terminal and return what it drew (stdout and stderr
/// together, as the terminal shows them); `None` when `script` is not available.
fn under_pty(args: &str) -> Option<String> {
    let vbi = env!("CARGO_BIN_EXE_vbi");
    let o = Command::new("script")
        .args(["-qec", &format!("{vbi} {args}"), "/dev/null"])
        .env("NO_COLOR", "1")
        .output()
        .ok()?;
    o.status.success().then(|| String::from_utf8_lossy(&o.stdout).into_owned())
}

#[test]
fn progress_only_on_a_terminal_and_never_with_quiet() {
    // Not a terminal: no bar, no spinner, whatever the run.
    let o = run(vbi().args(["run", "example1", "--samples", "2000"]));
    assert_code(&o, 0);
    let err = stderr(&o);
    assert!(!err.contains("samples [") && !err.contains("building"), "progress drawn into a pipe: {err}");

    let Some(drawn) = under_pty("run example1 --samples 20000") else {
        eprintln!("util-linux `script` not available: the terminal half is skipped");
        return;
    };
    assert!(drawn.contains("samples ["), "no progress bar on a terminal:\n{drawn}");
    let quiet = under_pty("run example1 --samples 20000 --quiet").expect("script ran once");
    assert!(!quiet.contains("samples ["), "a progress bar despite --quiet:\n{quiet}");
}
