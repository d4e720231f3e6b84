//! The obstacle flags every command that solves shares (`--obstacle`, `--clearance`,
//! `--self-collision`), and how they land on a body and its solver settings.

use clap::Args;

use super::flags::parse_f64;
use ikchain::settings::{SolverSettings, Val};

/// Obstacles and self-collision (every command that solves).
#[derive(Debug, Args, Clone, Default)]
pub struct WorldArgs {
    /// An obstacle no bone enters, pixels (repeatable; replaces a file's): circle:X,Y,R or
    /// segment:X1,Y1,X2,Y2.
    #[arg(long, value_name = "circle:X,Y,R|segment:X1,Y1,X2,Y2", allow_hyphen_values = true, value_parser = parse_obstacle)]
    pub obstacle: Vec<ikchain::Obstacle>,
    /// Pixels every bone keeps from every obstacle (default 0: bones may touch, never enter).
    #[arg(long, value_name = "PX", allow_hyphen_values = true, value_parser = parse_f64)]
    pub clearance: Option<f64>,
    /// Keep bones that share no joint from crossing each other.
    #[arg(long)]
    pub self_collision: bool,
}

impl WorldArgs {
    /// Sets the flags' obstacles (replacing the body's, when given) and self-collision (when
    /// given) on `body`.
    pub fn set_on(&self, body: &mut ikchain::Skeleton) {
        if !self.obstacle.is_empty() {
            body.set_obstacles(self.obstacle.clone());
        }
        if self.self_collision {
            body.set_self_collision(true);
        }
    }

    /// `solver` with `--clearance` over it, when given.
    pub fn overlay(&self, solver: SolverSettings) -> SolverSettings {
        solver.overlaid(SolverSettings {
            clearance: self.clearance.map(|v| Val::flag(v, "--clearance")),
            ..SolverSettings::default()
        })
    }
}

fn parse_obstacle(v: &str) -> Result<ikchain::Obstacle, String> {
    ikchain::Obstacle::parse(v)
}
