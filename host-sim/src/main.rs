//! `host-sim`: runs the paper's simulation studies on the intent-core
//! library, computes statistics, draws figures and writes reports. This file
//! only parses the command line and dispatches; each subcommand is a module
//! of `host_sim::commands`.

use anyhow::{Result, bail};
use clap::{Parser, Subcommand};
use host_sim::commands;

#[derive(Parser, Debug)]
#[command(
    name = "host-sim",
    version,
    about = "Intent-disambiguation simulation studies on the intent-core library"
)]
struct Cli {
    /// Hide the progress bar.
    #[arg(long, global = true)]
    quiet: bool,
    /// Mode selection's projection on this machine: `auto` runs rollouts
    /// across SIMD lanes (AVX2 where the processor has it, else SSE2,
    /// detected at run time), `off` one at a time; the results are
    /// identical.
    #[arg(long, global = true, value_enum, default_value_t = Simd::Auto)]
    simd: Simd,
    /// Whether a trial's conditions share projected rollouts; the results
    /// are identical either way.
    #[arg(long, global = true, value_enum, default_value_t = Switch::On)]
    memo: Switch,
    /// Whether a trial's conditions that differ only in their scheme run
    /// as one episode until their choices differ; the results are
    /// identical either way.
    #[arg(long, global = true, value_enum, default_value_t = Switch::On)]
    branch: Switch,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum Simd {
    Auto,
    Off,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum Switch {
    On,
    Off,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the point-robot study (the default command).
    Study(commands::study::Args),
    /// Run one trial under every condition and draw it (the paper's Fig. 2).
    Trial(commands::trial::Args),
    /// Record golden traces (controller runs in f32 and f64) for the firmware to replay.
    Golden(commands::golden::Args),
    /// Run the point-robot study with the controller on an emulated Cortex-M board (QEMU).
    Hil(commands::hil::Args),
    /// Run the robotic-arm study (Kinova MICO, both tasks).
    Arm(commands::arm::Args),
    /// Forward kinematics of the Kinova MICO: prints the end-effector pose as JSON.
    Fk(commands::fk::Args),
    /// Measure trials per second for each group and condition of both studies.
    Bench(commands::bench::Args),
    /// Run a factorial sweep of config values (whole, or one shard of it).
    Sweep(commands::sweep::Args),
    /// Merge the shard directories of one sweep into its outputs.
    Merge(commands::sweep::MergeArgs),
    /// Run one case of the deterministic instruction-count benchmark (see scripts/instructions).
    Instructions(commands::instructions::Args),
    /// Print a configuration.
    Config(commands::config::Args),
    /// Run the stall-aware schemes against GRD under five simulated users (the paper's, noisy, idle, deadband, vertex-switching; the noisy one also with the filter counting every component)
    Robustness(commands::robustness::Args),
    /// Run the arm study with an observer on every tick: where assistance starts and toward which goal, where unreached trials end (parked at a wrong goal, or stalled)
    Mechanism(commands::mechanism::Args),
}

fn main() {
    if let Err(e) = run() {
        commands::fail(&host_sim::engine::config::one_line(&format!("{e:#}")));
    }
}

fn run() -> Result<()> {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e)
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
            ) =>
        {
            e.exit()
        }
        // clap's message is several lines (usage, a hint); keep the first.
        Err(e) => {
            let text = e.to_string();
            let mut lines = text.lines().filter(|l| !l.trim().is_empty());
            let first = lines.next().unwrap_or("bad arguments");
            let first = first.trim_start_matches("error: ");
            if e.kind() == clap::error::ErrorKind::MissingRequiredArgument {
                // The missing flags are listed on the lines after the first.
                let names: Vec<&str> = lines
                    .take_while(|l| l.starts_with("  "))
                    .map(str::trim)
                    .collect();
                bail!("{first} {} (see --help)", names.join(", "));
            }
            bail!("{first} (see --help)");
        }
    };
    let quiet = cli.quiet;
    host_sim::engine::projection::set_lanes(cli.simd == Simd::Auto);
    host_sim::engine::projection::set_memo(cli.memo == Switch::On);
    host_sim::engine::branch::set_branching(cli.branch == Switch::On);
    match cli.command.unwrap_or(Command::Study(Default::default())) {
        Command::Study(a) => commands::study::run(a, quiet),
        Command::Trial(a) => commands::trial::run(a),
        Command::Golden(a) => commands::golden::run(a),
        Command::Hil(a) => commands::hil::run(a, quiet),
        Command::Arm(a) => commands::arm::run(a, quiet),
        Command::Fk(a) => commands::fk::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Sweep(a) => commands::sweep::run(a, quiet),
        Command::Merge(a) => commands::sweep::merge(a),
        Command::Instructions(a) => commands::instructions::run(a),
        Command::Config(a) => commands::config::run(a),
        Command::Robustness(a) => commands::robustness::run(a, quiet),
        Command::Mechanism(a) => commands::mechanism::run(a, quiet),
    }
}
