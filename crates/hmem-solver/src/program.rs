//! Loading programs: a value as a piecewise-linear function of time, constant outside the
//! given points (pressure and field may vary in time).

use crate::error::SolverError;

#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    points: Vec<(f64, f64)>,
}

impl Program {
    pub fn constant(value: f64) -> Self {
        Self {
            points: vec![(0.0, value)],
        }
    }

    /// Points `(t, value)` with strictly increasing, finite t and finite values
    /// ([`crate::rules::program_points`]).
    pub fn new(points: Vec<(f64, f64)>) -> Result<Self, SolverError> {
        crate::rules::program_points(&points)?;
        Ok(Self { points })
    }

    pub fn value(&self, t: f64) -> f64 {
        let p = &self.points;
        if t <= p[0].0 {
            return p[0].1;
        }
        for w in p.windows(2) {
            if t <= w[1].0 {
                let f = (t - w[0].0) / (w[1].0 - w[0].0);
                return w[0].1 + f * (w[1].1 - w[0].1);
            }
        }
        p[p.len() - 1].1
    }

    /// Times where the slope changes (the time stepper lands on them).
    pub fn breakpoints(&self) -> impl Iterator<Item = f64> + '_ {
        self.points.iter().map(|p| p.0)
    }

    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.points.iter().map(|p| p.1)
    }

    pub fn is_constant(&self) -> bool {
        self.points.iter().all(|p| p.1 == self.points[0].1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_holds() {
        let p = Program::new(vec![(1.0, 0.0), (3.0, 1.0)]).unwrap();
        assert_eq!(p.value(0.0), 0.0);
        assert_eq!(p.value(2.0), 0.5);
        assert_eq!(p.value(9.0), 1.0);
        assert!(Program::new(vec![(1.0, 0.0), (1.0, 1.0)]).is_err());
    }
}
