//! The solver as the user described it, and its validation into [`SolveParams`].

use super::{Val, overlay};
use crate::error::{Error, Num};
use crate::solve::{GradientMode, LimitMode, SolveParams, SolverKind};

/// The solver as the user described it. Degrees for the probe, pixels for the tolerance.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolverSettings {
    /// Which solver.
    pub solver: Option<Val<SolverKind>>,
    /// Step rule of the gradient solver.
    pub mode: Option<Val<GradientMode>>,
    /// `d`, pixels.
    pub tolerance: Option<Val<f64>>,
    /// `g`, degrees.
    pub probe: Option<Val<f64>>,
    /// Most iterations per solve.
    pub max_iterations: Option<Val<usize>>,
    /// The genetic algorithm's population.
    pub population: Option<Val<usize>>,
    /// Hard or soft limits.
    pub limit_mode: Option<Val<LimitMode>>,
    /// Every solver at once on the same target (the window and `render`; `solve` ignores it).
    pub compare: Option<Val<bool>>,
    /// An angle goal's weight, pixels per radian (default: the effector bone's length).
    pub angle_weight: Option<Val<f64>>,
    /// An angle goal's tolerance, degrees (default 0.1).
    pub angle_tolerance: Option<Val<f64>>,
    /// Spine's soft IK, pixels (default 0: off).
    pub softness: Option<Val<f64>>,
    /// The largest stretch factor (default 1: off).
    pub stretch: Option<Val<f64>>,
    /// The rest pose's weight (default 0: off).
    pub rest_weight: Option<Val<f64>>,
    /// Pixels bones keep from obstacles.
    pub clearance: Option<Val<f64>>,
    /// Seeded restarts (default 0: none).
    pub restarts: Option<Val<usize>>,
}

impl SolverSettings {
    /// `self` with every field that `top` sets replaced by `top`'s.
    pub fn overlaid(mut self, top: SolverSettings) -> Self {
        overlay(&mut self.solver, top.solver);
        overlay(&mut self.mode, top.mode);
        overlay(&mut self.tolerance, top.tolerance);
        overlay(&mut self.probe, top.probe);
        overlay(&mut self.max_iterations, top.max_iterations);
        overlay(&mut self.population, top.population);
        overlay(&mut self.limit_mode, top.limit_mode);
        overlay(&mut self.compare, top.compare);
        overlay(&mut self.angle_weight, top.angle_weight);
        overlay(&mut self.angle_tolerance, top.angle_tolerance);
        overlay(&mut self.softness, top.softness);
        overlay(&mut self.stretch, top.stretch);
        overlay(&mut self.rest_weight, top.rest_weight);
        overlay(&mut self.clearance, top.clearance);
        overlay(&mut self.restarts, top.restarts);
        self
    }

    /// Whether every solver runs side by side.
    pub fn compare(&self) -> bool {
        self.compare.as_ref().is_some_and(|c| c.value)
    }

    /// The solver kind (default: gradient).
    pub fn kind(&self) -> SolverKind {
        self.solver.as_ref().map(|s| s.value).unwrap_or_default()
    }

    /// Validated parameters (internal units: pixels, radians).
    pub fn params(&self) -> Result<SolveParams, Error> {
        let mut p = SolveParams::default();
        if let Some(t) = &self.tolerance {
            p.tolerance = t.value;
        }
        if let Some(g) = &self.probe {
            p.probe = g.value.to_radians();
        }
        if let Some(m) = &self.max_iterations {
            p.max_iterations = m.value;
        }
        if let Some(m) = &self.population {
            p.population = m.value;
        }
        if let Some(w) = &self.angle_weight {
            p.angle_weight = Some(w.value);
        }
        if let Some(t) = &self.angle_tolerance {
            p.angle_tolerance = t.value.to_radians();
        }
        if let Some(s) = &self.softness {
            p.softness = s.value;
        }
        if let Some(s) = &self.stretch {
            p.stretch = s.value;
        }
        if let Some(w) = &self.rest_weight {
            p.rest_weight = w.value;
        }
        if let Some(c) = &self.clearance {
            p.clearance = c.value;
        }
        if let Some(r) = &self.restarts {
            p.restarts = r.value;
        }
        // The checks are SolveParams' own; the message names where the value was given, and
        // the value as given (a probe of 5e-324 degrees is 0 in radians).
        p.validate().map_err(|e| match e {
            Error::BadParam {
                name,
                reason,
                value,
            } => match name {
                "tolerance" => self
                    .tolerance
                    .as_ref()
                    .map(|t| (&t.origin, Num(t.value).to_string())),
                "probe" => self
                    .probe
                    .as_ref()
                    .map(|g| (&g.origin, Num(g.value).to_string())),
                "population" => self
                    .population
                    .as_ref()
                    .map(|m| (&m.origin, m.value.to_string())),
                "angle_weight" => self
                    .angle_weight
                    .as_ref()
                    .map(|w| (&w.origin, Num(w.value).to_string())),
                "angle_tolerance" => self
                    .angle_tolerance
                    .as_ref()
                    .map(|t| (&t.origin, Num(t.value).to_string())),
                "softness" => self
                    .softness
                    .as_ref()
                    .map(|s| (&s.origin, Num(s.value).to_string())),
                "stretch" => self
                    .stretch
                    .as_ref()
                    .map(|s| (&s.origin, Num(s.value).to_string())),
                "rest_weight" => self
                    .rest_weight
                    .as_ref()
                    .map(|s| (&s.origin, Num(s.value).to_string())),
                "clearance" => self
                    .clearance
                    .as_ref()
                    .map(|s| (&s.origin, Num(s.value).to_string())),
                "restarts" => self
                    .restarts
                    .as_ref()
                    .map(|r| (&r.origin, r.value.to_string())),
                _ => self
                    .max_iterations
                    .as_ref()
                    .map(|m| (&m.origin, m.value.to_string())),
            }
            .map(|(origin, given)| Error::at(origin, format!("{name} {reason} (got {given})")))
            // Only a value that was given can be out of range; keep the error if not.
            .unwrap_or(Error::BadParam {
                name,
                reason,
                value,
            }),
            e => e,
        })?;
        if let Some(m) = &self.mode {
            p.mode = m.value;
        }
        if let Some(l) = &self.limit_mode {
            p.limits = l.value;
        }
        Ok(p)
    }
}
