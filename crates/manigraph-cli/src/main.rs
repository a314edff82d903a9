//! `manigraph`: learn manipulation graphs from multimodal demonstrations.
//!
//! Subcommands follow the pipeline; each prints JSON or a table and names the file, line or
//! setting at fault when something is wrong.

mod demo;
mod evaluate;
mod explore;
mod inspect;
mod learn;
mod monitor;
mod plot;
mod recordings;
mod segment;
mod simulate;
mod stream;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "manigraph",
    version,
    about = "Learn manipulation graphs from multimodal demonstrations"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Find changepoints in a series or recording (TCPD JSON, CSV, HIRO trial, MCAP, ROS 2 or
    /// ROS 1 bag, LeRobot dataset, folder of CSV streams).
    Segment(segment::SegmentArgs),
    /// Decide changepoints as CSV rows come in (a file, or a pipe on standard input), each
    /// printed as a JSON line when decided.
    Stream(stream::StreamArgs),
    /// Segment every TCPD series below DIR with the default setting and score it.
    ScoreTcpd(segment::ScoreArgs),
    /// Segment the successful demonstrations in DIR and learn the skill graph.
    Learn(learn::LearnArgs),
    /// Simulate demonstrations and failed executions of a task on the simulated robot.
    Simulate(simulate::SimulateArgs),
    /// Replay a learned skill graph with exploratory movements, successful and with
    /// injected faults, and learn the contact modes and the manipulation graph.
    Explore(explore::ExploreArgs),
    /// Execute a saved skill graph once on the simulated robot, judging each skill by
    /// touch with the saved manipulation graph.
    Monitor(monitor::MonitorArgs),
    /// Draw a recording (MCAP, ROS 2 or ROS 1 bag, LeRobot episode, CSV folder or HIRO
    /// trial) over time as SVG, with its truth if given.
    Plot(plot::PlotArgs),
    /// List what a recording holds: its streams, and of a ROS recording its /tf transforms
    /// and the topics that give no stream.
    Inspect(inspect::InspectArgs),
    /// Run the whole pipeline on fresh simulated data and score the execution monitor.
    Evaluate(evaluate::EvaluateArgs),
    /// All three tasks end to end, with a report (index.html) of figures and scores.
    Demo(demo::DemoArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Segment(args) => segment::run_segment(&args),
        Command::Stream(args) => stream::run_stream(&args),
        Command::ScoreTcpd(args) => segment::run_score(&args),
        Command::Learn(args) => learn::run_learn(&args),
        Command::Simulate(args) => simulate::run_simulate(&args),
        Command::Explore(args) => explore::run_explore(&args),
        Command::Monitor(args) => monitor::run_monitor(&args),
        Command::Plot(args) => plot::run_plot(&args),
        Command::Inspect(args) => inspect::run_inspect(&args),
        Command::Evaluate(args) => evaluate::run_evaluate(&args),
        Command::Demo(args) => demo::run_demo(&args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
