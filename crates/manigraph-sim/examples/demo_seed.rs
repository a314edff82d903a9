//! Prints, for each evaluation seed given, the seed of the demonstrations that
//! `manigraph evaluate --seed SEED` learns from, so that they can be simulated on their
//! own and their skills scored:
//!
//! `bash scripts/sim_skills.sh $(cargo run --release -q -p manigraph-sim --example demo_seed -- 2018 5772)`
use manigraph_sim::evaluate::demonstration_seed;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds: Vec<u64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().map_err(|e| format!("seed {s:?}: {e}")))
        .collect::<Result<_, _>>()?;
    let derived: Vec<String> = seeds
        .iter()
        .map(|&s| demonstration_seed(s).to_string())
        .collect();
    println!("{}", derived.join(" "));
    Ok(())
}
