//! The subcommands of `host-sim`, one module each; `main.rs` only parses
//! and dispatches. Every error reaches `main` as one line and exit status 2.

/// `println!` that never panics: see [`stdout_failed`].
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($t)*) {
            $crate::commands::stdout_failed(e);
        }
    }};
}

/// `print!` with the same behaviour as `say!`.
macro_rules! say_raw {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = write!(std::io::stdout(), $($t)*) {
            $crate::commands::stdout_failed(e);
        }
    }};
}

/// What a failed write to stdout ends in: quietly exit 0 when the reader
/// has gone (a pager or `head` that read enough: a broken pipe); otherwise
/// (a full disk, an I/O error) one line on stderr and exit 2, so that a
/// redirect that lost output never passes for success.
pub fn stdout_failed(e: std::io::Error) -> ! {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    fail(&format!("cannot write to standard output: {e}"))
}

/// Prints `host-sim: error: MESSAGE` on stderr (if stderr can be written at
/// all) and exits with status 2.
pub fn fail(message: &str) -> ! {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "host-sim: error: {message}");
    std::process::exit(2)
}

pub mod arm;
pub mod bench;
pub mod config;
pub mod fk;
pub mod golden;
pub mod hil;
pub mod instructions;
pub mod mechanism;
pub mod robustness;
pub mod study;
pub mod sweep;
pub mod trial;

use crate::analysis::runs::RunTable;
use crate::engine::{Study, stream_study};
use crate::render::output::{BASE_ESTIMATE, OutputDir};
use crate::render::report::{console_summary, outputs};
use crate::render::table::RecordsCsv;
use crate::sweep::study::SweepStudy;
use anyhow::{Context, Result, bail};
use std::path::Path;
use std::path::PathBuf;
use std::time::Instant;

/// The size of every figure a command draws (SVG, PDF and PNG alike).
#[derive(clap::Args, Debug, Clone, Copy, PartialEq)]
pub struct FigureArgs {
    /// Figure width (mm).
    #[arg(long = "figure-width", default_value_t = 160.0)]
    pub figure_width: f64,
    /// Figure height (mm).
    #[arg(long = "figure-height", default_value_t = 100.0)]
    pub figure_height: f64,
    /// Resolution of the PNG figures (dots per inch).
    #[arg(long, default_value_t = 300.0)]
    pub dpi: f64,
}

impl Default for FigureArgs {
    fn default() -> Self {
        let s = crate::render::figure::FigureSize::default();
        Self {
            figure_width: s.width_mm,
            figure_height: s.height_mm,
            dpi: s.dpi,
        }
    }
}

impl FigureArgs {
    /// The size, checked.
    pub fn size(&self) -> Result<crate::render::figure::FigureSize> {
        let s = crate::render::figure::FigureSize {
            width_mm: self.figure_width,
            height_mm: self.figure_height,
            dpi: self.dpi,
        };
        s.validate()?;
        Ok(s)
    }
}

/// The flags every study command takes.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RunArgs {
    /// Trials per group (space or task) [default: the preset's, or the
    /// config file's: 5000 for `study`, 1000 for `arm`].
    #[arg(long)]
    pub trials: Option<u32>,
    /// Study seed [default: the preset's, or the config file's: 2018].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// TOML file whose keys replace the defaults (the preset's).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The controller's arithmetic (default f64; f32 is what a Cortex-M4F
    /// runs: configuration, goals and start rounded to it).
    #[arg(long, value_enum)]
    pub precision: Option<crate::engine::config::Precision>,
}

/// A worker pool of `threads` threads (all cores when `None`); 0 is an error.
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    if threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("cannot start worker threads")
}

/// Bytes a row of `trials.csv` takes at most, in the free-space estimate
/// (the longest rows, SE(3)'s, are about 110).
pub const ROW_BYTES: u64 = 160;

/// Opens `out` for a run of `command` writing `study`'s results: the
/// checks of [`OutputDir::open`], with the study's size as the estimate.
pub fn open_for<S: Study>(study: &S, out: &Path, command: &'static str) -> Result<OutputDir> {
    let rows = u64::from(study.trials())
        .saturating_mul(study.groups().len() as u64)
        .saturating_mul(study.conditions().len() as u64);
    OutputDir::open(
        out,
        command,
        rows.saturating_mul(ROW_BYTES).saturating_add(BASE_ESTIMATE),
    )
}

/// Runs a whole study on `threads` and writes every output into `out`
/// (as `command`'s results): the one path of the point-robot and the arm
/// studies.
pub fn run_and_write<S: SweepStudy>(
    study: &S,
    threads: Option<usize>,
    out: &Path,
    command: &'static str,
    quiet: bool,
    figures: &FigureArgs,
) -> Result<()> {
    let pool = pool(threads)?;
    let dir = open_for(study, out, command)?;
    run_and_write_with(study, &pool, dir, out, quiet, figures, || Ok(Vec::new()))
}

/// [`run_and_write`] into an opened directory, with more files (made after
/// the run) written in the same all-or-nothing step. The records go to the
/// stage's records file as the trials finish, in trial order; what the
/// statistics and figures need of them is kept as columns ([`RunTable`]),
/// so a run's memory does not grow with its rendered rows.
pub fn run_and_write_with<S: SweepStudy>(
    study: &S,
    pool: &rayon::ThreadPool,
    mut dir: OutputDir,
    out: &Path,
    quiet: bool,
    figures: &FigureArgs,
    extra: impl FnOnce() -> Result<Vec<crate::render::output::Artifact>>,
) -> Result<()> {
    let size = figures.size()?;
    let layout = study.layout();
    let conditions = study.conditions();
    let mut csv = RecordsCsv::new(dir.stream(layout.trials_file)?, layout, &[])?;
    let mut runs = RunTable::new(&study.groups(), &conditions);
    let mut count = 0usize;
    let t0 = Instant::now();
    pool.install(|| {
        stream_study(study, quiet, |records| {
            for r in &records {
                csv.write(&[], r)?;
            }
            runs.push(&records)?;
            count += records.len();
            Ok(())
        })
    })?;
    csv.finish()?;
    let seconds = t0.elapsed().as_secs_f64();
    let sensitivity =
        pool.install(|| crate::sweep::sensitivity::sensitivity(study, Some(&runs)))?;
    let (mut artifacts, stats) = outputs(study, &runs, seconds, &sensitivity, &size)?;
    drop(runs);
    artifacts.extend(extra()?);
    let written = dir.commit(&artifacts)?;
    say_raw!("{}", console_summary(&stats, &conditions));
    let trials = count / conditions.len().max(1);
    say!(
        "{trials} trials x {} conditions in {seconds:.2} s ({:.0} runs/s); wrote {} files to {}",
        conditions.len(),
        count as f64 / seconds.max(1e-9),
        written.len(),
        out.display()
    );
    say!(
        "open {} for the verdicts on the paper's claims, {} for every row; figures: {} (also .pdf, .svg)",
        out.join(layout.report_file).display(),
        out.join(layout.trials_file).display(),
        out.join(format!("{}.png", layout.paper_figures[0]))
            .display()
    );
    Ok(())
}
