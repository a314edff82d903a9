//! Scores a grid of global settings on a TCPD folder (one setting for all series at a time):
//! `cargo run --release -p manigraph --example tcpd_sweep -- DIR`.

use manigraph::score::tcpd::{counts_in_summary, evaluate};
use manigraph::segment::Covariance;
use manigraph::segment::defaults::{Hazard, MeanModel, NoiseEstimate, SegmentSettings};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).ok_or("usage: tcpd_sweep DIR")?);
    println!("mean\tlambda\tkappa\tdof\tnoise\tslope\tF1\tcover");
    let estimates = [
        (NoiseEstimate::RobustDifferences, 1.0),
        (NoiseEstimate::RobustDifferences, 4.0),
        (NoiseEstimate::Differences, 1.0),
        (NoiseEstimate::Differences, 3.0),
        (NoiseEstimate::Global, 0.1),
        (NoiseEstimate::Global, 0.3),
    ];
    for mean in [MeanModel::Linear, MeanModel::Mixed] {
        for lambda in [30.0, 50.0, 100.0] {
            for kappa in [0.1, 1.0] {
                for dof in [1.0, 2.0, 5.0] {
                    for (estimate, noise) in estimates {
                        for slope in [0.001, 0.01] {
                            if mean == MeanModel::Constant && slope != 0.01 {
                                continue;
                            }
                            let settings = SegmentSettings {
                                hazard: Hazard::Samples(lambda),
                                covariance: Covariance::Full,
                                mean,
                                kappa,
                                marginal_dof: dof,
                                noise: estimate,
                                noise_scale: noise,
                                slope_kappa: slope,
                                ..SegmentSettings::index_default()
                            };
                            let scores: Vec<_> = evaluate(&dir, &settings)?
                                .into_iter()
                                .filter(counts_in_summary)
                                .collect();
                            let n = scores.len() as f64;
                            let f1 = scores.iter().map(|s| s.f1).sum::<f64>() / n;
                            let cover = scores.iter().map(|s| s.cover).sum::<f64>() / n;
                            println!(
                                "{mean:?}\t{lambda}\t{kappa}\t{dof}\t{estimate:?}x{noise}\t{slope}\t{f1:.3}\t{cover:.3}"
                            );
                        }
                    }
                }
            }
        }
    }
    Ok(())
}
