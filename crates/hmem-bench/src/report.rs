//! Work–precision data: points (error, seconds) per method, the time each method needs for a
//! target error, and the CSV and Markdown tables.

use std::fmt::Write as _;

use hmem_solver::Discretisation;
use serde::Serialize;

/// The relative error at which the speed goals are stated.
pub const TARGET_ERROR: f64 = 1e-6;

/// The paper's procedure, run by hmem.
pub const QU2024: &str = "qu2024";
/// The FEniCSx membrane model of `validation/fenicsx/`.
pub const FENICSX: &str = "fenicsx";
/// `scipy.integrate.solve_bvp` on the BVP of `validation/scipy/`.
pub const SOLVE_BVP: &str = "solve_bvp";
/// The peers hmem's lines are compared with, in the order of the tables.
pub const PEERS: [&str; 3] = [QU2024, FENICSX, SOLVE_BVP];

/// The method name of hmem's line with one discretisation: `hmem shooting`,
/// `hmem collocation`.
pub fn hmem_method(d: Discretisation) -> String {
    format!("hmem {}", d.name())
}

/// Whether a method is one of hmem's lines.
pub fn is_hmem(method: &str) -> bool {
    method.starts_with("hmem")
}

/// One measured setting of one method.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// [`hmem_method`] of a discretisation, or one of [`PEERS`].
    pub method: String,
    /// The setting, e.g. `tol 1e-6`, `dt 0.01, 400 radial steps`, `P4, 64 cells`.
    pub setting: String,
    pub value: f64,
    /// |value − reference| / |reference|.
    pub error: f64,
    /// Median wall time of `repeats` runs.
    pub seconds: f64,
    pub repeats: usize,
    /// One-off cost not in `seconds` (FEniCSx form compilation), 0 otherwise.
    pub setup_seconds: f64,
}

/// One benchmark scene with its reference and all points.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    pub name: String,
    pub title: String,
    pub quantity: String,
    pub reference: f64,
    /// How the reference was obtained.
    pub reference_note: String,
    /// The peers' most accurate runs against the reference (the cross-checks).
    pub checks: Vec<PeerCheck>,
    /// hmem lines left out because every value equals another line's to the last bit (the
    /// discretisation falls back to that one for this quantity): (line, the line it equals).
    pub same_as: Vec<(String, String)>,
    pub points: Vec<Point>,
}

/// A peer's finest run against the reference of a case.
#[derive(Clone, Debug, Serialize)]
pub struct PeerCheck {
    pub method: String,
    pub setting: String,
    /// Its relative error.
    pub error: f64,
}

impl Case {
    pub fn push(
        &mut self,
        method: &str,
        setting: String,
        value: f64,
        seconds: f64,
        repeats: usize,
    ) -> &mut Point {
        self.points.push(Point {
            method: method.into(),
            setting,
            value,
            error: relative_error(value, self.reference),
            seconds,
            repeats,
            setup_seconds: 0.0,
        });
        self.points.last_mut().expect("just pushed")
    }

    /// The methods in order of first appearance.
    pub fn methods(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for p in &self.points {
            if !out.contains(&p.method.as_str()) {
                out.push(&p.method);
            }
        }
        out
    }

    pub fn points_of<'a>(&'a self, method: &'a str) -> impl Iterator<Item = &'a Point> + 'a {
        self.points.iter().filter(move |p| p.method == method)
    }

    /// Records the last point of `method` (its finest setting) as the cross-check of the
    /// reference.
    pub fn check_with_last(&mut self, method: &str) {
        if let Some(p) = self.points_of(method).last() {
            let check = PeerCheck {
                method: p.method.clone(),
                setting: p.setting.clone(),
                error: p.error,
            };
            self.checks.push(check);
        }
    }

    /// Drops every hmem line whose points have the same settings and bit-identical values
    /// as an earlier hmem line's, and records it in [`Case::same_as`]: a discretisation
    /// that falls back to another for this quantity measures the same solve twice. Once it
    /// solves the quantity itself its values differ, and its line is kept.
    pub fn fold_identical_lines(&mut self) {
        let lines: Vec<String> = self
            .methods()
            .into_iter()
            .filter(|m| is_hmem(m))
            .map(String::from)
            .collect();
        let key = |c: &Case, m: &str| -> Vec<(String, u64, u64)> {
            c.points_of(m)
                .map(|p| (p.setting.clone(), p.value.to_bits(), p.error.to_bits()))
                .collect()
        };
        for (i, later) in lines.iter().enumerate() {
            let mine = key(self, later);
            if let Some(earlier) = lines[..i]
                .iter()
                .find(|e| !self.same_as.iter().any(|(l, _)| l == *e) && key(self, e) == mine)
            {
                self.same_as.push((later.clone(), earlier.clone()));
            }
        }
        let dropped: Vec<String> = self.same_as.iter().map(|(l, _)| l.clone()).collect();
        self.points.retain(|p| !dropped.contains(&p.method));
    }
}

/// |value − reference| / |reference|; a value that is not finite (a failed run) has error ∞.
pub fn relative_error(value: f64, reference: f64) -> f64 {
    if value.is_finite() {
        (value - reference).abs() / reference.abs()
    } else {
        f64::INFINITY
    }
}

/// What a method needs for an error target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reach {
    /// Seconds needed, interpolated log–log on the method's work–precision front.
    Seconds(f64),
    /// The target is not reached; the best error and the time it took.
    Best { error: f64, seconds: f64 },
}

/// The time a method needs to reach `target`: on its Pareto front (points sorted by time,
/// each more accurate than every cheaper one), log(time) is interpolated linearly in
/// log(error) between the last point above the target and the first at or below it. The
/// cheapest point already at the target is its own time (no extrapolation).
pub fn time_to_reach<'a>(points: impl Iterator<Item = &'a Point>, target: f64) -> Option<Reach> {
    let mut pts: Vec<(f64, f64)> = points
        .filter(|p| p.seconds.is_finite() && p.seconds > 0.0)
        .map(|p| (p.seconds, p.error.max(1e-300)))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for (t, e) in pts {
        if front.last().is_none_or(|&(_, best)| e < best) {
            front.push((t, e));
        }
    }
    let first = front.iter().position(|&(_, e)| e <= target);
    match first {
        None => front
            .last()
            .map(|&(seconds, error)| Reach::Best { error, seconds }),
        Some(0) => Some(Reach::Seconds(front[0].0)),
        Some(i) => {
            let (t0, e0) = front[i - 1];
            let (t1, e1) = front[i];
            let w = (target.ln() - e0.ln()) / (e1.ln() - e0.ln());
            Some(Reach::Seconds((t0.ln() + w * (t1.ln() - t0.ln())).exp()))
        }
    }
}

/// How many times faster the hmem line `ours` is than `peer` at `target`:
/// `Some((ratio, exact))`, where `exact` is false when the peer never reaches the target and
/// the ratio is a lower bound (its most accurate run's time against ours at the target).
pub fn speedup(case: &Case, ours: &str, peer: &str, target: f64) -> Option<(f64, bool)> {
    let Some(Reach::Seconds(ours)) = time_to_reach(case.points_of(ours), target) else {
        return None;
    };
    match time_to_reach(case.points_of(peer), target)? {
        Reach::Seconds(theirs) => Some((theirs / ours, true)),
        Reach::Best { seconds, .. } => Some((seconds / ours, false)),
    }
}

/// The CSV of one case: one row per point.
pub fn csv(case: &Case) -> String {
    let mut s = String::from("method,setting,value,relative_error,seconds,repeats,setup_seconds\n");
    for p in &case.points {
        let _ = writeln!(
            s,
            "{},\"{}\",{:e},{:e},{:e},{},{:e}",
            p.method, p.setting, p.value, p.error, p.seconds, p.repeats, p.setup_seconds
        );
    }
    s
}

fn fmt_reach(r: Option<Reach>) -> String {
    match r {
        None => "—".into(),
        Some(Reach::Seconds(s)) => fmt_seconds(s),
        Some(Reach::Best { error, seconds }) => {
            format!("not reached (best {error:.1e} in {})", fmt_seconds(seconds))
        }
    }
}

pub fn fmt_seconds(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.1} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.1} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

/// The name of a peer in the tables.
fn peer_title(peer: &str) -> &str {
    match peer {
        FENICSX => "FEniCSx",
        other => other,
    }
}

/// A speed-up as the tables show it.
fn fmt_ratio(r: Option<(f64, bool)>) -> String {
    match r {
        Some((r, true)) => format!("{r:.0}×"),
        // The peer's best run is cheaper than hmem at the target but not as accurate: no
        // ratio at equal error exists.
        Some((r, false)) if r < 1.0 => "peer never reaches it".into(),
        Some((r, false)) => format!("≥ {r:.0}×"),
        None => "—".into(),
    }
}

/// The Markdown summary of all cases: the headline table (one row per case and hmem line:
/// time at the target error and speed-ups over each peer), then every point.
pub fn markdown(cases: &[Case], machine: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# hmem work–precision benchmark\n");
    let _ = writeln!(s, "{machine}\n");
    let _ = writeln!(
        s,
        "Times are medians of repeated runs in this session. Errors are relative to the \
         reference of each case (hmem at its tightest tolerance, cross-checked with the \
         peers' finest runs). \"Time at {TARGET_ERROR:.0e}\" is interpolated log–log on each \
         method's work–precision front; a peer that never reaches it is shown with its best \
         run, and its speed-up is then a lower bound (≥). hmem has one line per \
         discretisation; a line whose every value equals another's to the last bit is the \
         same solve (the discretisation falls back to the other for that quantity) and is \
         marked instead of listed.\n"
    );
    let mut head = format!("| case | quantity | hmem | hmem at {TARGET_ERROR:.0e} |");
    let mut rule = String::from("|---|---|---|---|");
    for peer in PEERS {
        let _ = write!(head, " {} at {TARGET_ERROR:.0e} |", peer_title(peer));
        rule.push_str("---|");
    }
    for peer in PEERS {
        let _ = write!(head, " vs {} |", peer_title(peer));
        rule.push_str("---|");
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for c in cases {
        let peers: Vec<String> = PEERS
            .iter()
            .map(|peer| fmt_reach(time_to_reach(c.points_of(peer), TARGET_ERROR)))
            .collect();
        let mut lines: Vec<(String, Option<&str>)> = c
            .methods()
            .into_iter()
            .filter(|m| is_hmem(m))
            .map(|m| (m.to_string(), None))
            .collect();
        lines.extend(c.same_as.iter().map(|(l, e)| (l.clone(), Some(e.as_str()))));
        for (line, same) in &lines {
            let name = line.strip_prefix("hmem ").unwrap_or(line);
            let mut row = format!("| {} | {} | {name} |", c.name, c.quantity);
            match same {
                Some(e) => {
                    let _ = write!(
                        row,
                        " = {} (falls back to it) |",
                        e.strip_prefix("hmem ").unwrap_or(e)
                    );
                    for _ in 0..2 * PEERS.len() {
                        row.push_str(" |");
                    }
                }
                None => {
                    let _ = write!(
                        row,
                        " {} |",
                        fmt_reach(time_to_reach(c.points_of(line), TARGET_ERROR))
                    );
                    for p in &peers {
                        let _ = write!(row, " {p} |");
                    }
                    for peer in PEERS {
                        let _ = write!(
                            row,
                            " {} |",
                            fmt_ratio(speedup(c, line, peer, TARGET_ERROR))
                        );
                    }
                }
            }
            let _ = writeln!(s, "{row}");
        }
    }
    for c in cases {
        let _ = writeln!(s, "\n## {}: {}\n", c.name, c.title);
        let _ = writeln!(
            s,
            "Quantity: {}. Reference {:.12} ({}).",
            c.quantity, c.reference, c.reference_note
        );
        for check in &c.checks {
            let _ = writeln!(
                s,
                "{}'s finest run ({}) differs from it by {:.1e} (relative).",
                peer_title(&check.method),
                check.setting,
                check.error
            );
        }
        for (line, earlier) in &c.same_as {
            let _ = writeln!(
                s,
                "{line}: every value equals {earlier}'s to the last bit (it falls back to it \
                 here); not listed."
            );
        }
        let _ = writeln!(
            s,
            "\n| method | setting | value | rel. error | time | runs |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for p in &c.points {
            let setup = if p.setup_seconds > 0.0 {
                format!(" (+{} compile)", fmt_seconds(p.setup_seconds))
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "| {} | {} | {:.12} | {:.1e} | {}{} | {} |",
                p.method,
                p.setting,
                p.value,
                p.error,
                fmt_seconds(p.seconds),
                setup,
                p.repeats
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(points: &[(&str, f64, f64)]) -> Case {
        let mut c = Case {
            name: "c".into(),
            title: "t".into(),
            quantity: "q".into(),
            reference: 1.0,
            reference_note: "exact".into(),
            checks: Vec::new(),
            same_as: Vec::new(),
            points: Vec::new(),
        };
        for &(m, err, secs) in points {
            c.push(m, String::new(), 1.0 + err, secs, 1);
        }
        c
    }

    #[test]
    fn time_to_reach_interpolates_log_log_on_the_front() {
        // error 1e-4 at 1 ms, 1e-8 at 100 ms: 1e-6 is half-way in log, so 10 ms.
        let c = case(&[
            ("hmem", 1e-4, 1e-3),
            ("hmem", 1e-8, 1e-1),
            ("hmem", 1e-2, 5e-2),
        ]);
        let Some(Reach::Seconds(t)) = time_to_reach(c.points_of("hmem"), 1e-6) else {
            panic!()
        };
        assert!((t / 1e-2 - 1.0).abs() < 1e-6, "{t}");
    }

    #[test]
    fn unreached_targets_and_first_points_are_not_extrapolated() {
        let c = case(&[
            ("qu2024", 1e-3, 1.0),
            ("qu2024", 2e-4, 4.0),
            ("hmem", 1e-7, 0.01),
        ]);
        assert_eq!(
            time_to_reach(c.points_of("qu2024"), 1e-6),
            Some(Reach::Best {
                error: relative_error(1.0 + 2e-4, 1.0),
                seconds: 4.0
            })
        );
        assert_eq!(
            time_to_reach(c.points_of("hmem"), 1e-6),
            Some(Reach::Seconds(0.01))
        );
        let (r, exact) = speedup(&c, "hmem", "qu2024", 1e-6).unwrap();
        assert!(!exact && (r - 400.0).abs() < 1e-9);
        assert!(speedup(&c, "hmem", "fenicsx", 1e-6).is_none());
    }

    #[test]
    fn a_line_identical_to_another_is_folded_and_marked() {
        let mut c = case(&[
            ("hmem shooting", 1e-4, 1e-3),
            ("hmem shooting", 1e-8, 1e-2),
            ("hmem collocation", 1e-4, 2e-3),
            ("hmem collocation", 1e-8, 3e-2),
            ("qu2024", 1e-4, 1e-3),
        ]);
        let mut kept = c.clone();
        // Bit-identical values (timings differ): the same solve, folded.
        c.fold_identical_lines();
        assert_eq!(
            c.same_as,
            vec![("hmem collocation".to_string(), "hmem shooting".to_string())]
        );
        assert_eq!(c.methods(), vec!["hmem shooting", "qu2024"]);
        let md = markdown(std::slice::from_ref(&c), "m");
        assert!(
            md.contains("| c | q | collocation | = shooting (falls back to it) |"),
            "{md}"
        );
        // One value differs in its last bit: both lines stay.
        let last = kept
            .points
            .iter_mut()
            .rfind(|p| p.method == "hmem collocation")
            .unwrap();
        last.value = f64::from_bits(last.value.to_bits() + 1);
        kept.fold_identical_lines();
        assert!(kept.same_as.is_empty());
        assert_eq!(
            kept.methods(),
            vec!["hmem shooting", "hmem collocation", "qu2024"]
        );
        let md = markdown(std::slice::from_ref(&kept), "m");
        // Half-way in log error between 2 ms and 30 ms: √(2 × 30) ms.
        assert!(md.contains("| c | q | collocation | 7.7 ms |"), "{md}");
    }

    #[test]
    fn failed_runs_have_infinite_error() {
        assert_eq!(relative_error(f64::NAN, 2.0), f64::INFINITY);
        assert_eq!(relative_error(3.0, 2.0), 0.5);
    }
}
