//! The rules an input must follow, each written once. The solver checks them where it takes
//! an input (so that a library caller gets the same answer as a scene file), and hmem-io
//! gives each error the JSON path of the field at fault from its [`Input`] tag.

use hmem_physics::Wrinkling;

use crate::error::SolverError;
use crate::number::Number;
use crate::program::Program;

/// Largest tolerance accepted: looser solves are not worth the name.
pub const MAX_TOLERANCE: f64 = 0.1;

/// Smallest tolerance accepted: an equilibrium reaches 1e-14 (its error estimate ≈ 1e-14 at
/// k = 1, P = 0.8); at 1e-15 and below the shots, integrated 20× tighter still, are held by
/// the double precision of the state and no longer reach the tolerance asked.
pub const MIN_TOLERANCE: f64 = 1e-14;

/// Smallest tolerance of a creep history: its equilibria are solved 10× tighter than the
/// history and its cost grows about fourfold per decade below it (k = 1, P = 0.8 to t = 5:
/// 4 s at 1e-12, 19 s at 1e-13, 55 s at 1e-14; at 1e-16 the stages found no equilibrium).
pub const MIN_HISTORY_TOLERANCE: f64 = 1e-12;

/// Largest output grid accepted: enough for any plot, small enough never to exhaust memory.
pub const MAX_OUTPUT_POINTS: usize = 100_000;

/// Largest number of fixed time steps (`end / time_step`) of the paper's method.
pub const MAX_TIME_STEPS: f64 = 1e6;

/// Largest `radial_steps` of the paper's method.
pub const MAX_RADIAL_STEPS: usize = 100_000;

/// Largest work of the paper's method, time steps × radial steps (about a minute of RK4
/// shots on one core; its own limits alone would accept 10¹¹).
pub const MAX_PAPER_WORK: f64 = 1e7;

/// Largest number of output times of a history (each keeps a full state in memory and
/// writes a file; 10⁴ took 19 s and 786 MB).
pub const MAX_OUTPUT_TIMES: usize = 1000;

/// Largest number of points of an equilibrium curve.
pub const MAX_CURVE_POINTS: usize = 100_000;

/// Which input a rule concerns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    Prestretch,
    PoleStretch,
    Pressure,
    Tolerance,
    OutputPoints,
    /// A whole loading program (the caller knows which).
    Program,
    /// Point `index` of a loading program: the point, or its time (`part: Some(0)`) or
    /// value (`part: Some(1)`), as in the JSON `[t, value]`.
    ProgramPoint {
        index: usize,
        part: Option<usize>,
    },
    End,
    /// One of the output times.
    OutputTime(usize),
    /// The list of output times.
    OutputTimes,
    TimeStep,
    RadialSteps,
    CurvePoints,
    Overshoot,
    /// The magnet's coupling.
    Coupling,
    /// The treatment of compression (`wrinkling`).
    Wrinkling,
}

fn invalid(input: Input, message: String) -> SolverError {
    SolverError::InvalidInput { input, message }
}

/// The pre-stretch k ≥ 1 (the membrane is clamped stretched, never compressed).
pub fn prestretch(k: f64) -> Result<f64, SolverError> {
    if k >= 1.0 && k.is_finite() {
        Ok(k)
    } else {
        Err(invalid(
            Input::Prestretch,
            format!("pre-stretch must be at least 1, got {}", Number(k)),
        ))
    }
}

/// A prescribed pole stretch λ0 > k (the flat state is λ0 = k).
pub fn pole_stretch(l0: f64, k: f64) -> Result<f64, SolverError> {
    if l0 > k && l0.is_finite() {
        Ok(l0)
    } else {
        Err(invalid(
            Input::PoleStretch,
            format!(
                "pole stretch must exceed the pre-stretch {}, got {}",
                Number(k),
                Number(l0)
            ),
        ))
    }
}

/// A finite pressure.
pub fn pressure(p: f64) -> Result<f64, SolverError> {
    if p.is_finite() {
        Ok(p)
    } else {
        Err(invalid(
            Input::Pressure,
            format!("pressure must be finite, got {}", Number(p)),
        ))
    }
}

/// The tolerance, in [[`MIN_TOLERANCE`], [`MAX_TOLERANCE`]].
pub fn tolerance(tol: f64) -> Result<f64, SolverError> {
    if (MIN_TOLERANCE..=MAX_TOLERANCE).contains(&tol) {
        Ok(tol)
    } else {
        Err(invalid(
            Input::Tolerance,
            format!(
                "tolerance must be in [{MIN_TOLERANCE:e}, {MAX_TOLERANCE}], got {} (below \
                 {MIN_TOLERANCE:e} double precision cannot reach it)",
                Number(tol)
            ),
        ))
    }
}

/// The tolerance of a creep history, at least [`MIN_HISTORY_TOLERANCE`].
pub fn history_tolerance(tol: f64) -> Result<f64, SolverError> {
    tolerance(tol)?;
    if tol >= MIN_HISTORY_TOLERANCE {
        Ok(tol)
    } else {
        Err(invalid(
            Input::Tolerance,
            format!(
                "a creep history needs a tolerance of at least {MIN_HISTORY_TOLERANCE:e}, got \
                 {} (its equilibria are solved 10x tighter, and below it the cost grows about \
                 fourfold per decade)",
                Number(tol)
            ),
        ))
    }
}

/// The number of points of the output grid, pole and rim included.
pub fn output_points(n: usize) -> Result<usize, SolverError> {
    if (2..=MAX_OUTPUT_POINTS).contains(&n) {
        Ok(n)
    } else {
        Err(invalid(
            Input::OutputPoints,
            format!("output points must be between 2 and {MAX_OUTPUT_POINTS}, got {n}"),
        ))
    }
}

/// The points `(t, value)` of a loading program: at least one, finite, times increasing.
pub fn program_points(points: &[(f64, f64)]) -> Result<(), SolverError> {
    if points.is_empty() {
        return Err(invalid(
            Input::Program,
            "a loading program needs at least one point `[t, value]`".into(),
        ));
    }
    for (index, &(t, v)) in points.iter().enumerate() {
        for (part, x) in [t, v].into_iter().enumerate() {
            if !x.is_finite() {
                return Err(invalid(
                    Input::ProgramPoint {
                        index,
                        part: Some(part),
                    },
                    format!("must be a finite number, got {}", Number(x)),
                ));
            }
        }
        if index > 0 && !(t > points[index - 1].0) {
            return Err(invalid(
                Input::ProgramPoint { index, part: None },
                format!(
                    "the times of a loading program must increase: t = {} does not follow \
                     t = {}",
                    Number(t),
                    Number(points[index - 1].0)
                ),
            ));
        }
    }
    Ok(())
}

/// A creep history is solved for P ≥ 0 (the state for −P is the mirror image).
pub fn history_pressure(pressure: &Program) -> Result<(), SolverError> {
    match pressure.values().position(|p| p < 0.0) {
        None => Ok(()),
        Some(index) => Err(invalid(
            Input::ProgramPoint {
                index,
                part: Some(1),
            },
            "a creep history needs P >= 0 at all times (for suction, mirror the scene: the \
             state for -P is the mirror image of that for P)"
                .into(),
        )),
    }
}

/// The smallest non-zero pressure of a creep history of a membrane slack when flat (the unit
/// neo-Hookean at k = 1 without a field): its strains are then 1e-5 (0.110892 P^(2/3)),
/// which its stretches, stored as 1 + ε, keep to 1e-8; below, its creeping states cannot be
/// resolved (an equilibrium at t = 0 can, by the small-strain expansion; a history cannot).
pub const MIN_SLACK_HISTORY_PRESSURE: f64 = 1e-6;

/// The pressures of a creep history of a membrane slack when flat: 0 or at least
/// [`MIN_SLACK_HISTORY_PRESSURE`] at every point of the program.
pub fn slack_history_pressure(pressure: &Program) -> Result<(), SolverError> {
    match pressure
        .values()
        .position(|p| p != 0.0 && p < MIN_SLACK_HISTORY_PRESSURE)
    {
        None => Ok(()),
        Some(index) => Err(invalid(
            Input::ProgramPoint {
                index,
                part: Some(1),
            },
            format!(
                "a creep history of a membrane that is slack when flat (pre-stretch 1, no field) \
                 needs pressures of 0 or at least {MIN_SLACK_HISTORY_PRESSURE:e}, got {}: below \
                 it the strains (under 1e-5) are too small for its stretches to keep the digits \
                 of their creep (the equilibrium at t = 0 alone is solved for any pressure)",
                Number(pressure.values().nth(index).unwrap_or(0.0))
            ),
        )),
    }
}

/// The end time of a history, positive and finite.
pub fn end_time(end: f64) -> Result<f64, SolverError> {
    if end > 0.0 && end.is_finite() {
        Ok(end)
    } else {
        Err(invalid(
            Input::End,
            format!("end time must be positive, got {}", Number(end)),
        ))
    }
}

/// The output times of a history: at most [`MAX_OUTPUT_TIMES`], each in [0, end].
pub fn output_times(outputs: &[f64], end: f64) -> Result<(), SolverError> {
    if outputs.len() > MAX_OUTPUT_TIMES {
        return Err(invalid(
            Input::OutputTimes,
            format!(
                "at most {MAX_OUTPUT_TIMES} output times, got {}: every output keeps a full \
                 state and writes a file (the history itself is recorded at every step)",
                outputs.len()
            ),
        ));
    }
    match outputs.iter().position(|t| !(0.0..=end).contains(t)) {
        None => Ok(()),
        Some(i) => Err(invalid(
            Input::OutputTime(i),
            format!(
                "output time must be in [0, {}] (the end time), got {}",
                Number(end),
                Number(outputs[i])
            ),
        )),
    }
}

/// The paper's procedure solves the paper's model: its fixed-grid RK4 has no place for the
/// zone boundaries of the relaxed energy (docs/model.md §6, §8).
pub fn paper_wrinkling(wrinkling: Wrinkling) -> Result<(), SolverError> {
    match wrinkling {
        Wrinkling::Flagged => Ok(()),
        Wrinkling::Relaxed => Err(invalid(
            Input::Wrinkling,
            "the paper's procedure (time.method \"paper\") solves the paper's model, with \
             wrinkles flagged; use time.method \"adaptive\" with \"wrinkling\": \"relaxed\""
                .into(),
        )),
    }
}

/// Collocation alone ([`crate::equilibrium_collocated`]) needs a smooth energy: the relaxed
/// one is C¹ only at a zone boundary (docs/model.md §4, collocation), and such scenes shoot.
pub fn wrinkling_collocated(wrinkling: Wrinkling) -> Result<(), SolverError> {
    match wrinkling {
        Wrinkling::Flagged => Ok(()),
        Wrinkling::Relaxed => Err(invalid(
            Input::Wrinkling,
            "collocation solves the unrelaxed energy (wrinkles flagged); with \"wrinkling\": \
             \"relaxed\" the equilibrium is shot"
                .into(),
        )),
    }
}

/// The fixed steps of the paper's method over a history to `end` (`end` = 0 for a single
/// equilibrium, where only the radial steps count).
pub fn paper_steps(time_step: f64, radial_steps: usize, end: f64) -> Result<(), SolverError> {
    if !(time_step > 0.0 && time_step.is_finite()) {
        return Err(invalid(
            Input::TimeStep,
            format!("time step must be positive, got {}", Number(time_step)),
        ));
    }
    if end / time_step > MAX_TIME_STEPS {
        return Err(invalid(
            Input::TimeStep,
            format!(
                "time step {} gives more than {MAX_TIME_STEPS:e} steps to the end time {}",
                Number(time_step),
                Number(end)
            ),
        ));
    }
    if !(2..=MAX_RADIAL_STEPS).contains(&radial_steps) {
        return Err(invalid(
            Input::RadialSteps,
            format!("radial steps must be between 2 and {MAX_RADIAL_STEPS}, got {radial_steps}"),
        ));
    }
    let work = (end / time_step).max(1.0) * radial_steps as f64;
    if work > MAX_PAPER_WORK {
        return Err(invalid(
            Input::TimeStep,
            format!(
                "time steps × radial steps = {work:.3e} exceeds {MAX_PAPER_WORK:e} (the paper's \
                 method would run for more than a minute): take a larger time step or fewer \
                 radial steps"
            ),
        ));
    }
    Ok(())
}

/// The points and overshoot of an equilibrium curve.
pub fn curve(points: usize, overshoot: f64) -> Result<(), SolverError> {
    if !(2..=MAX_CURVE_POINTS).contains(&points) {
        return Err(invalid(
            Input::CurvePoints,
            format!("points must be in 2..={MAX_CURVE_POINTS}, got {points}"),
        ));
    }
    if !(overshoot > 0.0 && overshoot.is_finite()) {
        return Err(invalid(
            Input::Overshoot,
            format!(
                "overshoot must be a positive number, got {}",
                Number(overshoot)
            ),
        ));
    }
    Ok(())
}
