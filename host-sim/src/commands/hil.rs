//! `host-sim hil`: the point-robot study with the controller on an emulated
//! board. The world (simulated user, integration, metrics) runs here; the
//! controller runs in the firmware's `control-loop` image under QEMU, fed one
//! frame per control period over the board's UART. The outputs are the
//! study's, plus `hil.json` with the boards' loop counters.

use super::study;
use crate::board::hil::{Boards, SELECTION_BUDGET, Target};
use crate::engine::config::Precision;
use crate::engine::episode::LinkPool;
use crate::render::output::Artifact;
use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, SpaceName};
use anyhow::{Result, bail};
use intent_core::PointRobot;
use std::path::PathBuf;
use std::sync::Arc;

/// Flags of `hil`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The emulated board.
    #[arg(long, value_enum, default_value = "m4f")]
    pub target: Target,
    /// Spaces to run (comma-separated).
    #[arg(long, alias = "space", value_delimiter = ',', value_enum)]
    pub spaces: Option<Vec<SpaceName>>,
    /// Trials, seed, threads (one board each), config file. The controller
    /// always runs in f32.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// Parameter preset.
    #[arg(long, value_enum, default_value = "paper")]
    pub preset: Preset,
    /// Projection steps of mode selection per control period (the
    /// firmware's budget by default).
    #[arg(long, default_value_t = SELECTION_BUDGET)]
    pub selection_budget: u32,
    /// The control-loop image (default: cargo's release build for the target).
    #[arg(long)]
    pub image: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "results-hil")]
    pub out: PathBuf,
    /// Allow `--threads` above the cores available (each board is a QEMU
    /// process that keeps a core busy).
    #[arg(long)]
    pub force_threads: bool,
    /// Figure size and resolution.
    #[command(flatten)]
    pub figures: super::FigureArgs,
}

/// What `hil.json` records of the run.
#[derive(Debug, serde::Serialize)]
struct HilSummary {
    target: Target,
    machine: &'static str,
    uart: &'static str,
    icount: &'static str,
    image: String,
    selection_budget: u32,
    boards: Vec<BoardSummary>,
}

#[derive(Debug, serde::Serialize)]
struct BoardSummary {
    #[serde(flatten)]
    report: intent_core::link::LoopReport,
    worst_tick_instructions: u64,
}

/// Runs it.
pub fn run(a: Args, quiet: bool) -> Result<()> {
    if a.run.precision == Some(Precision::F64) {
        bail!("hil runs the controller in f32, the boards' type (drop --precision f64)");
    }
    let mut config = study::config(&study::Args {
        spaces: a.spaces.clone(),
        run: a.run.clone(),
        preset: a.preset,
        out: a.out.clone(),
        selection_budget: Some(a.selection_budget),
        ..study::Args::default()
    })?;
    config.precision = Precision::F32;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = match a.run.threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(t) if t > cores && !a.force_threads => bail!(
            "--threads {t} is more than the {cores} cores available (one QEMU board each): pass --force-threads to run them anyway"
        ),
        Some(t) => t,
        None => cores,
    };
    let pool = super::pool(Some(threads))?;
    let image = a.image.clone().unwrap_or_else(|| a.target.default_image());
    let mut points = PointStudy::new(config);
    // Everything that can fail is checked before the boards start.
    let dir = super::open_for(&points, &a.out, "hil")?;
    let boards = Arc::new(Boards::start(a.target, &image, threads)?);
    if !quiet {
        eprintln!(
            "hil: {} {} board(s) ({}, link over its {} to 127.0.0.1), image {}",
            threads,
            a.target.machine(),
            a.target.cpu(),
            a.target.uart(),
            image.display()
        );
    }
    let links: Arc<dyn LinkPool<PointRobot>> = boards.clone();
    points.board = Some(links);
    let summary_boards = Arc::clone(&boards);
    let figures = a.figures;
    super::run_and_write_with(&points, &pool, dir, &a.out, quiet, &figures, move || {
        let reports = summary_boards.reports()?;
        let summary = HilSummary {
            target: a.target,
            machine: a.target.machine(),
            uart: a.target.uart(),
            icount: crate::board::hil::ICOUNT,
            image: image.display().to_string(),
            selection_budget: a.selection_budget,
            boards: reports
                .iter()
                .map(|r| BoardSummary {
                    report: *r,
                    worst_tick_instructions: r.worst_tick_instructions(),
                })
                .collect(),
        };
        for (i, b) in summary.boards.iter().enumerate() {
            say!(
                "hil board {i}: {} ticks, worst tick {} instructions, {} deadline misses, {} rejected frames, stack high-water {} bytes",
                b.report.ticks,
                b.worst_tick_instructions,
                b.report.deadline_misses,
                b.report.rejected,
                b.report.stack_high_water
            );
        }
        Ok(vec![Artifact {
            name: "hil.json".into(),
            bytes: serde_json::to_vec_pretty(&summary)?,
        }])
    })
}
