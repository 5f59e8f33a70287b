//! `host-sim`: runs the paper's simulation studies on the intent-core
//! library, computes statistics, draws figures and writes reports.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use host_sim::config::{self, Preset, SpaceName, StudyConfig};
use host_sim::output::{Artifact, write_all};
use host_sim::{output, plot, report, study, world};
use intent_core::SelectionScheme;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `println!` that ends the program quietly when stdout is closed (a pager
/// or `head` that has read enough), instead of panicking on the broken pipe.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($t)*).is_err() {
            std::process::exit(0);
        }
    }};
}

/// `print!` with the same behaviour as `say!`.
macro_rules! say_raw {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if write!(std::io::stdout(), $($t)*).is_err() {
            std::process::exit(0);
        }
    }};
}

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
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(clap::Args, Debug, Clone)]
struct StudyArgs {
    /// Spaces to run (comma-separated).
    #[arg(long, value_delimiter = ',', value_enum)]
    spaces: Option<Vec<SpaceName>>,
    /// Trials per space.
    #[arg(long)]
    trials: Option<u32>,
    /// Study seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// TOML file whose keys replace the preset's.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Parameter preset.
    #[arg(long, value_enum, default_value = "paper")]
    preset: Preset,
    /// Output directory.
    #[arg(long, default_value = "results")]
    out: PathBuf,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the point-robot study (the default command).
    Study(StudyArgs),
    /// Run one trial with every scheme and draw it (the paper's Fig. 2).
    Trial {
        /// Space.
        #[arg(long, value_enum, default_value = "r2")]
        space: SpaceName,
        /// Seed.
        #[arg(long, default_value_t = 2018)]
        seed: u64,
        /// Trial index under that seed.
        #[arg(long, default_value_t = 0)]
        index: u32,
        /// Parameter preset.
        #[arg(long, value_enum, default_value = "paper")]
        preset: Preset,
        /// TOML overrides.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "results/trial")]
        out: PathBuf,
    },
    /// Record golden traces (f32 controller runs) for the firmware to replay.
    Golden {
        /// Ticks per run in the f32 trace.
        #[arg(long, default_value_t = 8)]
        ticks: u16,
        /// Ticks per run in the f64 trace.
        #[arg(long, default_value_t = 4)]
        ticks_f64: u16,
        /// Seed of the recorded trials.
        #[arg(long, default_value_t = 2018)]
        seed: u64,
        /// Output directory (the files are golden_f32.bin and golden_f64.bin).
        #[arg(long, default_value = "target/golden")]
        out: PathBuf,
    },
    /// Run the robotic-arm study (Kinova MICO, both tasks).
    Arm {
        /// Trials per task.
        #[arg(long)]
        trials: Option<u32>,
        /// Study seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// TOML file whose keys replace the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "results/arm")]
        out: PathBuf,
    },
    /// Forward kinematics of the Kinova MICO: prints the end-effector pose as JSON.
    Fk {
        /// Six joint angles in degrees (driver convention), comma-separated.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        deg: Vec<f64>,
    },
    /// Measure trials per second for each space and scheme.
    Bench {
        /// Trials per space.
        #[arg(long, default_value_t = 500)]
        trials: u32,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Print a configuration.
    Config {
        /// Print the full default configuration as TOML.
        #[arg(long)]
        print_default: bool,
        /// Preset to print.
        #[arg(long, value_enum, default_value = "paper")]
        preset: Preset,
    },
}

fn main() {
    if let Err(e) = run() {
        eprintln!("host-sim: error: {}", config::one_line(&format!("{e:#}")));
        std::process::exit(2);
    }
}

fn load_config(preset: Preset, file: Option<&Path>) -> Result<StudyConfig> {
    match file {
        Some(p) => StudyConfig::from_toml_file(preset, p),
        None => Ok(StudyConfig::preset(preset)),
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
            let first = text
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("bad arguments");
            bail!("{} (see --help)", first.trim_start_matches("error: "));
        }
    };
    let command = cli.command.unwrap_or(Command::Study(StudyArgs {
        spaces: None,
        trials: None,
        seed: None,
        threads: None,
        config: None,
        preset: Preset::Paper,
        out: PathBuf::from("results"),
    }));
    match command {
        Command::Study(a) => study(a, cli.quiet),
        Command::Trial {
            space,
            seed,
            index,
            preset,
            config,
            out,
        } => {
            let mut c = load_config(preset, config.as_deref())?;
            c.seed = seed;
            trial(&c, space, index, &out)
        }
        Command::Golden {
            ticks,
            ticks_f64,
            seed,
            out,
        } => {
            if ticks == 0 || ticks_f64 == 0 {
                bail!("--ticks and --ticks-f64 must be at least 1");
            }
            let (b32, runs32, t32) = host_sim::golden::record::<f32>(ticks, seed)?;
            let (b64, runs64, t64) = host_sim::golden::record::<f64>(ticks_f64, seed)?;
            let (n32, n64) = (b32.len(), b64.len());
            write_all(
                &out,
                &[
                    Artifact {
                        name: "golden_f32.bin".into(),
                        bytes: b32,
                    },
                    Artifact {
                        name: "golden_f64.bin".into(),
                        bytes: b64,
                    },
                ],
            )?;
            say!(
                "golden: f32 {runs32} runs, {t32} ticks, {n32} bytes; f64 {runs64} runs, {t64} ticks, {n64} bytes -> {}",
                out.display()
            );
            Ok(())
        }
        Command::Bench { trials, threads } => bench(trials, threads),
        Command::Fk { deg } => fk(&deg),
        Command::Arm {
            trials,
            seed,
            threads,
            config,
            out,
        } => arm(trials, seed, threads, config.as_deref(), &out),
        Command::Config {
            print_default,
            preset,
        } => {
            if !print_default {
                bail!("nothing to do: pass --print-default");
            }
            say_raw!("{}", StudyConfig::preset(preset).to_toml());
            Ok(())
        }
    }
}

fn study(a: StudyArgs, quiet: bool) -> Result<()> {
    let mut c = load_config(a.preset, a.config.as_deref())?;
    if let Some(s) = a.spaces {
        c.spaces = s;
    }
    if let Some(t) = a.trials {
        c.trials = t;
    }
    if let Some(s) = a.seed {
        c.seed = s;
    }
    c.validate()?;
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    output::check_writable(&a.out)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .context("cannot start worker threads")?;
    let t0 = Instant::now();
    let rows = pool.install(|| study::run_study(&c, quiet))?;
    let seconds = t0.elapsed().as_secs_f64();
    let stats = study::analyse(&rows);
    let mut artifacts = vec![
        Artifact {
            name: "trials.csv".into(),
            bytes: output::csv_bytes(&rows)?,
        },
        Artifact {
            name: "summary.json".into(),
            bytes: serde_json::to_vec_pretty(&report::summary_json(&c, &stats))?,
        },
        Artifact {
            name: "report.md".into(),
            bytes: report::report_md(&c, &stats, seconds).into_bytes(),
        },
    ];
    for (name, bytes) in plot::box_plots(&rows, &stats)? {
        artifacts.push(Artifact { name, bytes });
    }
    let written = write_all(&a.out, &artifacts)?;
    say_raw!("{}", console_summary(&stats));
    say!(
        "{} trials x {} schemes in {:.2} s ({:.0} trial-schemes/s); wrote {} files to {}",
        rows.len() / 4,
        4,
        seconds,
        rows.len() as f64 / seconds,
        written.len(),
        a.out.display()
    );
    Ok(())
}

fn console_summary(stats: &report::Stats) -> String {
    let mut s = String::new();
    s.push_str("space  metric            GRD    ENT    KL     HEU    (median)   KW p\n");
    for (space, metrics) in stats {
        for m in study::METRICS {
            if let Some(ms) = metrics.get(m) {
                s.push_str(&format!("{space:<6} {m:<17}"));
                for sc in ["GRD", "ENT", "KL", "HEU"] {
                    s.push_str(&format!(
                        " {:>6.3}",
                        ms.schemes.get(sc).map_or(f64::NAN, |x| x.median)
                    ));
                }
                s.push_str(&format!("             {:.2e}\n", ms.kruskal_wallis.p));
            }
        }
    }
    s
}

fn trial(c: &StudyConfig, space: SpaceName, index: u32, out: &Path) -> Result<()> {
    output::check_writable(out)?;
    let setup = world::TrialSetup::draw(c, space.space(), index)?;
    let outcomes: Vec<world::Outcome> = SelectionScheme::STUDY
        .iter()
        .map(|&s| world::run(c, &setup, s, true))
        .collect::<Result<_>>()?;
    let caption = format!(
        "{} trial {} (seed {}): {} goals, {}, {}",
        space.space(),
        index,
        c.seed,
        setup.goals.len(),
        setup.modes,
        setup.inference.name()
    );
    let mut artifacts: Vec<Artifact> = plot::trial_plot(
        setup.goals.poses(),
        setup.intended,
        &outcomes,
        c.world.workspace,
        &caption,
    )?
    .into_iter()
    .map(|(name, bytes)| Artifact { name, bytes })
    .collect();
    let rows: Vec<serde_json::Value> = outcomes
        .iter()
        .map(|o| {
            serde_json::json!({
                "scheme": o.scheme.abbreviation(), "steps": o.steps, "reached": o.reached,
                "onset": o.onset, "total_assistance": o.total_assistance, "accuracy": o.accuracy,
                "path": o.path,
            })
        })
        .collect();
    artifacts.push(Artifact {
        name: "trial.json".into(),
        bytes: serde_json::to_vec_pretty(&serde_json::json!({
            "space": space.space().name(), "seed": c.seed, "trial": index,
            "intended_goal": setup.intended, "mode_set": setup.modes.to_string(),
            "inference": setup.inference.name(), "outcomes": rows,
        }))?,
    });
    write_all(out, &artifacts)?;
    say!("{caption}");
    for o in &outcomes {
        say!(
            "  {:<4} steps {:>3} reached {:<5} onset {:.3} assistance {:.3} accuracy {:.3}",
            o.scheme.abbreviation(),
            o.steps,
            o.reached,
            o.onset,
            o.total_assistance,
            o.accuracy
        );
    }
    say!("wrote {}", out.display());
    Ok(())
}

fn bench(trials: u32, threads: Option<usize>) -> Result<()> {
    if trials == 0 {
        bail!("--trials must be at least 1");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("cannot start worker threads")?;
    let c = StudyConfig::preset(Preset::Paper);
    say!(
        "{} threads, {trials} trials per space and scheme (paper preset)",
        pool.current_num_threads()
    );
    say!("space                      scheme  trials/s   ms/trial");
    let mut total = 0.0;
    for space in intent_core::Space::ALL {
        let setups: Vec<world::TrialSetup> = (0..trials)
            .map(|i| world::TrialSetup::draw(&c, space, i))
            .collect::<Result<_>>()?;
        total += time_schemes(&pool, space.name(), &setups, |s, scheme| {
            world::run(&c, s, scheme, false).map(|_| ())
        })?;
    }
    say!(
        "projected default study (5000 trials x 4 spaces x 4 schemes): {:.1} s",
        total * 5000.0 / f64::from(trials)
    );
    use host_sim::arm_study::{ArmConfig, ArmTrial, Task, run_arm};
    let ac = ArmConfig::default();
    let arm = intent_core::arm::mico::<f64>();
    let mut arm_total = 0.0;
    for task in Task::ALL {
        let setups: Vec<ArmTrial> = (0..trials)
            .map(|i| ArmTrial::draw(&ac, &arm, task, i))
            .collect::<Result<_>>()?;
        let label = format!("arm {}", task.name());
        arm_total += time_schemes(&pool, &label, &setups, |t, scheme| {
            run_arm(&ac, &arm, t, scheme).map(|_| ())
        })?;
    }
    say!(
        "projected default arm study (1000 trials x 2 tasks x 4 schemes): {:.1} s",
        arm_total * 1000.0 / f64::from(trials)
    );
    Ok(())
}

/// Times every study scheme over `setups` on `pool`, prints a row per scheme
/// and returns the seconds spent.
fn time_schemes<T: Sync>(
    pool: &rayon::ThreadPool,
    label: &str,
    setups: &[T],
    run: impl Fn(&T, SelectionScheme) -> Result<()> + Sync,
) -> Result<f64> {
    use rayon::prelude::*;
    let mut total = 0.0;
    for scheme in SelectionScheme::STUDY {
        let t0 = Instant::now();
        pool.install(|| {
            setups
                .par_iter()
                .map(|t| run(t, scheme))
                .collect::<Result<Vec<()>>>()
        })?;
        let dt = t0.elapsed().as_secs_f64();
        total += dt;
        let n = setups.len() as f64;
        say!(
            "{:<26} {:<6} {:>9.0} {:>10.3}",
            label,
            scheme.abbreviation(),
            n / dt,
            1000.0 * dt / n
        );
    }
    Ok(total)
}

fn fk(deg: &[f64]) -> Result<()> {
    if deg.len() != 6 {
        bail!(
            "--deg needs exactly 6 joint angles in degrees, got {}",
            deg.len()
        );
    }
    if let Some(bad) = deg.iter().find(|d| !d.is_finite()) {
        bail!("--deg: joint angle {bad} is not a finite number");
    }
    let arm = intent_core::arm::mico::<f64>();
    let q = intent_core::arm::Joints::<f64, 6>::from_iterator(deg.iter().map(|d| d.to_radians()));
    let (p, r) = arm.forward(&q);
    let rows: Vec<[f64; 3]> = (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect();
    say!(
        "{}",
        serde_json::json!({"position": [p[0], p[1], p[2]], "rotation": rows})
    );
    Ok(())
}

fn arm(
    trials: Option<u32>,
    seed: Option<u64>,
    threads: Option<usize>,
    config: Option<&Path>,
    out: &Path,
) -> Result<()> {
    use host_sim::arm_study::{ArmConfig, analyse_arm, arm_figures, arm_report, run_arm_study};
    let mut c = match config {
        Some(p) => ArmConfig::from_toml_file(p)?,
        None => ArmConfig::default(),
    };
    if let Some(t) = trials {
        c.trials = t;
    }
    if let Some(s) = seed {
        c.seed = s;
    }
    c.validate()?;
    if threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    output::check_writable(out)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("cannot start worker threads")?;
    let t0 = Instant::now();
    let rows = pool.install(|| run_arm_study(&c))?;
    let seconds = t0.elapsed().as_secs_f64();
    let stats = analyse_arm(&rows);
    let mut artifacts = vec![
        Artifact {
            name: "arm_trials.csv".into(),
            bytes: output::csv_bytes(&rows)?,
        },
        Artifact {
            name: "arm_summary.json".into(),
            bytes: serde_json::to_vec_pretty(
                &serde_json::json!({"config": c, "seed": c.seed, "tasks": stats}),
            )?,
        },
        Artifact {
            name: "arm_report.md".into(),
            bytes: arm_report(&c, &stats, seconds).into_bytes(),
        },
    ];
    for (name, bytes) in arm_figures(&rows, &stats)? {
        artifacts.push(Artifact { name, bytes });
    }
    let written = write_all(out, &artifacts)?;
    for (task, metrics) in &stats {
        for m in study::METRICS {
            if let Some(s) = metrics.get(m) {
                let med = |k: &str| s.schemes.get(k).map_or(f64::NAN, |x| x.median);
                say!(
                    "{task:<23} {m:<17} GRD {:.3} ENT {:.3} KL {:.3} HEU {:.3}  KL vs GRD p = {:.2e}",
                    med("GRD"),
                    med("ENT"),
                    med("KL"),
                    med("HEU"),
                    s.rank_sum.p
                );
            }
        }
    }
    say!(
        "{} arm trials x 4 schemes in {:.2} s; wrote {} files to {}",
        rows.len() / 4,
        seconds,
        written.len(),
        out.display()
    );
    Ok(())
}
