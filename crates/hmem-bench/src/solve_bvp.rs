//! The `scipy.integrate.solve_bvp` side of the benchmark: the JSON written by
//! `validation/scipy/bvp.py` (schema in `validation/scipy/README.md`), merged into the cases
//! by name, and the check that its finest run agrees with hmem's reference.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use crate::report::{Case, SOLVE_BVP};

/// The largest relative difference allowed between solve_bvp's finest run and hmem's
/// reference: the script's finest tolerance is 1e-8 even in a quick run (1e-10 in a full
/// one), and its formulation (λ1 as a state, in ln R) shares no code with hmem's, so a wrong
/// equation or boundary condition on either side shows far above this.
pub const AGREEMENT: f64 = 1e-6;

#[derive(Debug, Deserialize)]
pub struct Run {
    pub scipy: String,
    pub cases: BTreeMap<String, BvpCase>,
}

#[derive(Debug, Deserialize)]
pub struct BvpCase {
    pub quantity: String,
    pub points: Vec<BvpPoint>,
}

#[derive(Debug, Deserialize)]
pub struct BvpPoint {
    pub label: String,
    pub value: f64,
    pub solve_seconds: f64,
    pub repeats: usize,
}

pub fn read(path: &Path) -> Result<Run> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the solve_bvp timings {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// Adds solve_bvp's points to the case of the same name and its finest run (the last of its
/// ladder, which bvp.py orders loose to tight) as a cross-check of the reference.
pub fn merge(run: &Run, cases: &mut [Case]) -> Result<()> {
    for case in cases.iter_mut() {
        let Some(bc) = run.cases.get(&case.name) else {
            continue;
        };
        anyhow::ensure!(
            bc.quantity == case.quantity,
            "solve_bvp case {} reports {}, hmem reports {}",
            case.name,
            bc.quantity,
            case.quantity
        );
        for p in &bc.points {
            case.push(
                SOLVE_BVP,
                p.label.clone(),
                p.value,
                p.solve_seconds,
                p.repeats,
            );
        }
        case.check_with_last(SOLVE_BVP);
    }
    Ok(())
}

/// Fails unless solve_bvp's finest run agrees with the reference to [`AGREEMENT`] on every
/// case it ran: two independent discretisations of the membrane equations agree.
pub fn check(cases: &[Case]) -> Result<()> {
    for case in cases {
        for c in case.checks.iter().filter(|c| c.method == SOLVE_BVP) {
            if c.error.is_nan() || c.error > AGREEMENT {
                bail!(
                    "{}: solve_bvp ({}) and hmem's reference {:.12} differ by {:.1e}, more \
                     than {AGREEMENT:.0e}",
                    case.name,
                    c.setting,
                    case.reference,
                    c.error
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(reference: f64) -> Case {
        Case {
            name: "equilibrium_field".into(),
            title: "t".into(),
            quantity: "pole_height".into(),
            reference,
            reference_note: "exact".into(),
            checks: Vec::new(),
            same_as: Vec::new(),
            points: Vec::new(),
        }
    }

    fn run(values: &[f64]) -> Run {
        let points = values
            .iter()
            .enumerate()
            .map(|(i, &value)| BvpPoint {
                label: format!("tol 1e-{}", 4 + 4 * i),
                value,
                solve_seconds: 1e-2,
                repeats: 1,
            })
            .collect();
        let json = BvpCase {
            quantity: "pole_height".into(),
            points,
        };
        Run {
            scipy: "test".into(),
            cases: BTreeMap::from([("equilibrium_field".into(), json)]),
        }
    }

    #[test]
    fn the_finest_run_is_checked_against_the_reference() {
        let mut cases = vec![case(0.5)];
        // The coarse run is 2e-4 off, the finest 4e-7: the check passes on the finest.
        merge(&run(&[0.5001, 0.5 + 2e-7]), &mut cases).unwrap();
        assert_eq!(cases[0].points.len(), 2);
        assert_eq!(cases[0].checks.len(), 1);
        assert_eq!(cases[0].checks[0].setting, "tol 1e-8");
        check(&cases).unwrap();

        let mut off = vec![case(0.5)];
        merge(&run(&[0.5, 0.5 + 1e-6]), &mut off).unwrap();
        let e = check(&off).unwrap_err().to_string();
        assert!(e.contains("differ by 2.0e-6"), "{e}");

        let mut failed = vec![case(0.5)];
        merge(&run(&[f64::NAN]), &mut failed).unwrap();
        assert!(check(&failed).is_err());
    }

    #[test]
    fn a_quantity_mismatch_is_an_error() {
        let mut cases = vec![Case {
            quantity: "volume".into(),
            ..case(0.5)
        }];
        assert!(merge(&run(&[0.5]), &mut cases).is_err());
    }
}
