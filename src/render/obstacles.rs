//! Obstacles as drawn: each circle a filled disc with its rim, each wall a thick line, and
//! with a clearance a faint band of that width around each; every bone at its clearance (a
//! gap within half a pixel of it) marked by a ring at its nearest point and a line to what it
//! meets. Drawn under the bodies; the marks over them.

use tiny_skia::{LineCap, PixmapMut};

use super::palette::{AT_LIMIT, OBSTACLE, OBSTACLE_EDGE};
use super::{Frame, Renderer, ToColor};
use crate::model::{Kinematics, Obstacle, gaps_below, std_directions};
use crate::scene::Scene;

/// Width of a wall, screen pixels.
const WALL: f32 = 4.0;
/// A gap this near the clearance (pixels) is drawn as contact.
const AT_CLEARANCE: f64 = 0.5;

impl Renderer {
    /// The obstacles of `scene`'s body, with their clearance bands.
    pub(super) fn draw_obstacles(
        &mut self,
        scene: &Scene,
        Frame { ts, px, .. }: Frame,
        pixmap: &mut PixmapMut,
    ) {
        let obstacles = scene.body().obstacles();
        if obstacles.is_empty() {
            return;
        }
        let clearance = scene.params().clearance as f32;
        if clearance > 0.0 {
            for o in obstacles {
                if let Obstacle::Circle { center, radius } = *o {
                    self.circle(center, radius as f32 + clearance);
                }
            }
            self.fill(pixmap, OBSTACLE.color(0.25), ts);
            for o in obstacles {
                if let Obstacle::Segment { a, b } = *o {
                    self.pb.move_to(a.x as f32, a.y as f32);
                    self.pb.line_to(b.x as f32, b.y as f32);
                }
            }
            self.stroke(pixmap, OBSTACLE.color(0.25), 2.0 * clearance, ts);
        }
        for o in obstacles {
            if let Obstacle::Circle { center, radius } = *o {
                self.circle(center, radius as f32);
            }
        }
        self.fill(pixmap, OBSTACLE.color(0.9), ts);
        for o in obstacles {
            if let Obstacle::Circle { center, radius } = *o {
                self.circle(center, radius as f32);
            }
        }
        self.stroke(pixmap, OBSTACLE_EDGE.color(0.9), 1.5 * px, ts);
        for o in obstacles {
            if let Obstacle::Segment { a, b } = *o {
                self.pb.move_to(a.x as f32, a.y as f32);
                self.pb.line_to(b.x as f32, b.y as f32);
            }
        }
        self.stroke_capped(
            pixmap,
            OBSTACLE_EDGE.color(0.95),
            WALL * px,
            ts,
            LineCap::Round,
        );
    }

    /// A ring on every bone of `scene` at its clearance, and a line to what it meets.
    pub(super) fn draw_contacts(
        &mut self,
        scene: &Scene,
        Frame { ts, px, .. }: Frame,
        pixmap: &mut PixmapMut,
    ) {
        let body = scene.body();
        if !body.has_world() {
            return;
        }
        let mut fk = Kinematics::default();
        fk.run(body, &body.angles(), std_directions);
        let mut gaps = Vec::new();
        let clearance = scene.params().clearance;
        gaps_below(body, &fk, clearance + AT_CLEARANCE, &mut gaps);
        if gaps.is_empty() {
            return;
        }
        for (_, _, g) in &gaps {
            self.pb.move_to(g.on_bone.x as f32, g.on_bone.y as f32);
            self.pb.line_to(g.on_other.x as f32, g.on_other.y as f32);
        }
        self.stroke(pixmap, AT_LIMIT.color(0.9), 1.5 * px, ts);
        for (_, _, g) in &gaps {
            self.circle(g.on_bone, 5.0 * px);
        }
        self.stroke(pixmap, AT_LIMIT.color(0.95), 1.8 * px, ts);
    }
}
