//! Repository tasks: `cargo xtask validate [--update]`, `cargo xtask bench [--quick]`; the
//! tidy checks (`tidy.rs`) run as tests of this crate.

mod bench;
mod python;
#[cfg(test)]
mod tidy;
mod validate;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "xtask", about = "hmem repository tasks")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Run the independent FEniCSx models on the validation scenes and compare with hmem
    /// and with the committed fixtures.
    Validate {
        /// Rewrite fixtures/fenicsx/ from this run (for review in a pull request).
        #[arg(long)]
        update: bool,
        /// Only these cases (scene stems).
        #[arg(long, num_args = 1..)]
        only: Vec<String>,
        /// Skip the thin-solid runs (the slow part).
        #[arg(long)]
        no_solid: bool,
    },
    /// Work-precision benchmark of hmem against the paper's method, FEniCSx and scipy's
    /// solve_bvp: tables, CSV and plots in target/bench/.
    Bench {
        /// Two settings per method and single runs (a smoke test, about a minute).
        #[arg(long)]
        quick: bool,
        /// Skip FEniCSx.
        #[arg(long)]
        no_fenicsx: bool,
        /// Skip scipy's solve_bvp (with --no-fenicsx: no Python at all).
        #[arg(long)]
        no_solve_bvp: bool,
        /// Only these cases: equilibrium_field, limit_pressure, creep_p09, creep_p10, sweep.
        #[arg(long, num_args = 1..)]
        only: Vec<String>,
    },
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.task {
        Task::Validate {
            update,
            only,
            no_solid,
        } => validate::run(update, &only, no_solid),
        Task::Bench {
            quick,
            no_fenicsx,
            no_solve_bvp,
            only,
        } => {
            let peers = bench::Peers {
                fenicsx: !no_fenicsx,
                solve_bvp: !no_solve_bvp,
            };
            bench::run(quick, peers, &only).map(|()| true)
        }
    };
    match result {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => std::process::ExitCode::FAILURE,
        Err(e) => {
            eprintln!("xtask: error: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
