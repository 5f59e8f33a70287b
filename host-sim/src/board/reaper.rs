//! Child processes that must not outlive `host-sim` (the QEMU boards of
//! `hil`): each is started with `PR_SET_PDEATHSIG = SIGKILL` (Linux), so the
//! kernel kills it when `host-sim` dies for any reason, `SIGKILL` included;
//! and on `SIGTERM`, `SIGINT` or `SIGHUP` a watcher thread kills every
//! registered child at once, then lets the signal end the process as it
//! would have.

use anyhow::{Context, Result};
use std::process::{Child, Command};
use std::sync::{Mutex, Once};

/// The pids of the live children.
static CHILDREN: Mutex<Vec<u32>> = Mutex::new(Vec::new());
static WATCH: Once = Once::new();

/// Kills every registered child (`SIGKILL`).
fn kill_all() {
    let pids = CHILDREN.lock().map(|v| v.clone()).unwrap_or_default();
    for pid in pids {
        kill(pid);
    }
}

#[cfg(target_os = "linux")]
fn kill(pid: u32) {
    if let Some(p) = i32::try_from(pid)
        .ok()
        .and_then(rustix::process::Pid::from_raw)
    {
        let _ = rustix::process::kill_process(p, rustix::process::Signal::KILL);
    }
}

#[cfg(not(target_os = "linux"))]
fn kill(_pid: u32) {}

/// Starts the watcher thread (once).
fn watch() -> Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut result = Ok(());
    WATCH.call_once(|| {
        let mut signals = match signal_hook::iterator::Signals::new([SIGTERM, SIGINT, SIGHUP]) {
            Ok(s) => s,
            Err(e) => {
                result = Err(e);
                return;
            }
        };
        std::thread::spawn(move || {
            if let Some(sig) = signals.forever().next() {
                kill_all();
                // Die of the signal, as without the watcher (the exit
                // status says which).
                let _ = signal_hook::low_level::emulate_default_handler(sig);
                std::process::exit(128 + sig);
            }
        });
    });
    result.context("cannot watch for signals")
}

/// Makes `command`'s process die with this one (Linux: the parent-death
/// signal; it is delivered when the thread that spawned the child ends, so
/// spawn from a thread that lives as long as the process, the main one).
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
fn die_with_parent(command: &mut Command) {
    use std::os::unix::process::CommandExt;
    let parent = rustix::process::getpid();
    // SAFETY: the closure runs in the child between fork and exec, where only
    // async-signal-safe calls are allowed; it makes two raw system calls
    // (prctl, getppid) through rustix, allocates nothing and takes no lock.
    unsafe {
        command.pre_exec(move || {
            rustix::process::set_parent_process_death_signal(Some(rustix::process::Signal::KILL))?;
            // The parent may have died before the prctl: then no signal
            // comes, so do not run at all.
            if rustix::process::getppid() != Some(parent) {
                return Err(std::io::Error::other("parent exited"));
            }
            Ok(())
        });
    }
}

#[cfg(not(target_os = "linux"))]
fn die_with_parent(_command: &mut Command) {}

/// Spawns `command` as a child that dies with this process and is killed on
/// its termination signals.
pub fn spawn(command: &mut Command) -> std::io::Result<Child> {
    watch().map_err(std::io::Error::other)?;
    die_with_parent(command);
    let child = command.spawn()?;
    if let Ok(mut v) = CHILDREN.lock() {
        v.push(child.id());
    }
    Ok(child)
}

/// Forgets a child that has been reaped.
pub fn forget(pid: u32) {
    if let Ok(mut v) = CHILDREN.lock() {
        v.retain(|&p| p != pid);
    }
}
