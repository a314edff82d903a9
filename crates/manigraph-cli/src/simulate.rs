//! `manigraph simulate`: recordings of a task from the simulated robot.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};

use manigraph_sim::execution::simulate_one;
use manigraph_sim::output::{OutputFormat, write_execution};
use manigraph_sim::scene::Scene;

/// Recording format.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum Format {
    /// One MCAP file (ROS 2 messages) per execution.
    Mcap,
    /// One folder of CSV files per execution.
    Csv,
}

#[derive(Debug, Args)]
pub(crate) struct SimulateArgs {
    /// A shipped task (grasp, unscrew, peg) or a scene file (JSON).
    #[arg(long)]
    task: String,
    /// Number of successful demonstrations.
    #[arg(long)]
    demos: usize,
    /// Number of failed executions.
    #[arg(long, default_value_t = 0)]
    failures: usize,
    /// Seed of everything random.
    #[arg(long)]
    seed: u64,
    /// Output folder: DIR/demos/ and DIR/failures/.
    #[arg(long)]
    out: PathBuf,
    /// Recording format.
    #[arg(long, value_enum, default_value = "mcap")]
    format: Format,
}

pub(crate) fn run_simulate(args: &SimulateArgs) -> Result<()> {
    let scene = Scene::load(&args.task).context("--task")?;
    let format = match args.format {
        Format::Mcap => OutputFormat::Mcap,
        Format::Csv => OutputFormat::Csv,
    };
    if args.failures > 0 && scene.failures.is_empty() {
        anyhow::bail!("--failures: scene {} defines no failures", scene.name);
    }
    let jobs = (0..args.demos)
        .map(|i| (i, false))
        .chain((0..args.failures).map(|i| (i, true)));
    for (index, failure) in jobs {
        let execution = simulate_one(&scene, args.seed, index, failure)?;
        let path = write_execution(&args.out, &execution, format)?;
        println!(
            "{}\t{}\t{:.1} s",
            path.display(),
            execution.truth.outcome,
            execution.truth.primitives.last().map_or(0.0, |p| p.end)
        );
    }
    Ok(())
}
