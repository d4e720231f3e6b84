//! Obstacles in the window and on the page: `O` (the page's `button#obstacle`) adds a circle
//! at the pointer (pushed off the bones it would cover, to touch them: a chain's effector is
//! at the pointer), a left press on an obstacle drags it (on a circle's rim: resizes it), and
//! `Delete` or `Backspace` removes the one under the pointer. An obstacle never goes onto a
//! bone: a placement shrinks to the room there is, a move or a resize stops at contact, and
//! the message says which bone it met. Every scene of the comparison has the same obstacles,
//! and a running recording keeps every change.

use glam::DVec2;

use super::App;
use crate::model::Obstacle;

/// The radius of a new circle, pixels (less where a bone is nearer).
pub const NEW_RADIUS: f64 = 30.0;
/// The smallest radius a circle is placed or resized to, pixels.
pub const MIN_RADIUS: f64 = 4.0;
/// A press this near a circle's rim (pixels) resizes it; this near a wall moves it.
pub const RIM: f64 = 6.0;
/// Halvings of a move or resize that would meet a bone (the last free one is kept).
const HALVINGS: usize = 20;

/// An obstacle being dragged: its index, and whether the drag resizes it (a circle's rim)
/// or moves it (from the pointer's offset to it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Grab {
    /// Moved with the pointer; the press was this far from its reference point.
    Move(usize, DVec2),
    /// A circle's radius follows the pointer's distance from its centre.
    Resize(usize),
}

/// The reference point of an obstacle a move carries: a circle's centre, a wall's first end.
fn anchor(o: &Obstacle) -> DVec2 {
    match *o {
        Obstacle::Circle { center, .. } => center,
        Obstacle::Segment { a, .. } => a,
    }
}

impl App {
    /// The obstacles (every scene has the same).
    pub fn obstacles(&self) -> &[Obstacle] {
        self.scene.body().obstacles()
    }

    /// The obstacle under `m` (the last drawn first) and whether `m` is on a circle's rim.
    pub(super) fn obstacle_at(&self, m: DVec2) -> Option<(usize, bool)> {
        let list = self.obstacles();
        (0..list.len()).rev().find_map(|k| {
            let d = list[k].distance_to(m);
            match list[k] {
                Obstacle::Circle { .. } if d.abs() <= RIM => Some((k, true)),
                Obstacle::Circle { .. } if d < 0.0 => Some((k, false)),
                Obstacle::Segment { .. } if d <= RIM => Some((k, false)),
                _ => None,
            }
        })
    }

    /// Which bone of a scene `list` would put nearer than the clearance (named), if any.
    fn meets(&self, list: &[Obstacle]) -> Option<String> {
        let scenes = std::iter::once(&self.scene).chain(&self.compare);
        scenes.into_iter().find_map(|s| {
            let mut body = s.body().clone();
            body.set_obstacles(list.to_vec());
            body.set_self_collision(false);
            let clearance = s.params().clearance;
            body.collision(clearance)
                .map(|hit| body.bone_label(hit.bone))
        })
    }

    /// Sets `list` as the obstacles of every scene, and keeps it in a running recording.
    fn set_obstacles(&mut self, list: Vec<Obstacle>) {
        for s in self.every_scene_mut() {
            s.body_mut().set_obstacles(list.clone());
        }
        if let Some(r) = &mut self.recording {
            r.obstacles.push((r.frames.len() as u64, list));
        }
    }

    /// `O`: a circle at the pointer, as large as [`NEW_RADIUS`] or the room there is.
    pub(super) fn add_obstacle(&mut self) {
        let Some(at) = self.pointer.or(Some(DVec2::new(
            self.canvas.0 as f64 / 2.0,
            self.canvas.1 as f64 / 2.0,
        ))) else {
            return;
        };
        let mut list = self.obstacles().to_vec();
        let mut r = NEW_RADIUS;
        for _ in 0..HALVINGS {
            let Some(c) = self.pushed_off(at, r) else {
                return;
            };
            list.push(c);
            match self.meets(&list) {
                None => {
                    let n = list.len();
                    self.set_obstacles(list);
                    self.say(format!("obstacle {n}: a circle of radius {r:.0} px"));
                    return;
                }
                Some(bone) if r * 0.75 < MIN_RADIUS => {
                    self.say(format!(
                        "no room for an obstacle here: {bone} is in the way"
                    ));
                    return;
                }
                Some(_) => {
                    list.pop();
                    r *= 0.75;
                }
            }
        }
    }

    /// A circle of radius `r` at `at`, pushed off the bones of the scene it would come nearer
    /// than the clearance, to touch them (at most a few pushes; the caller checks the result).
    fn pushed_off(&self, at: DVec2, r: f64) -> Option<Obstacle> {
        let body = self.scene.body();
        let clearance = self.scene.params().clearance;
        let (start, tip) = body.bone_positions();
        let mut c = at;
        for _ in 0..8 {
            let circle = Obstacle::circle(c.x, c.y, r).ok()?;
            let nearest = (0..body.len())
                .map(|b| circle.gap(start[b], tip[b]))
                .min_by(|a, b| a.distance.total_cmp(&b.distance))?;
            let short = clearance + 0.5 - nearest.distance;
            if short <= 0.0 {
                break;
            }
            // Away from the bone's nearest point (across the bone when the centre is on it).
            let away = c - nearest.on_bone;
            let dir = if away.length() > 1e-9 {
                away / away.length()
            } else {
                let b = (0..body.len())
                    .find(|&b| circle.gap(start[b], tip[b]).distance <= nearest.distance)
                    .unwrap_or(0);
                let d = tip[b] - start[b];
                if d.length() > 0.0 {
                    d.perp() / d.length()
                } else {
                    DVec2::Y
                }
            };
            c += dir * short;
        }
        Obstacle::circle(c.x, c.y, r).ok()
    }

    /// The clearance, pixels (the page's field): refused, and said, while some bone is nearer
    /// an obstacle than that.
    pub fn set_clearance(&mut self, px: f64) {
        if !(px.is_finite() && (0.0..=1e4).contains(&px)) {
            return self.say(format!(
                "clearance: {px} is not a number of pixels from 0 to 10000"
            ));
        }
        let scenes = std::iter::once(&self.scene).chain(&self.compare);
        let hit = scenes.into_iter().find_map(|s| {
            let b = s.body();
            b.collision(px).map(|h| b.collision_error(&h, px))
        });
        if let Some(e) = hit {
            return self.say(format!("clearance {px} px not set: {e}"));
        }
        let mut p = self.scene.params();
        p.clearance = px;
        self.set_params_by_value(p);
    }

    /// `Delete` / `Backspace`: the obstacle under the pointer removed. False if there is none.
    pub(super) fn remove_obstacle_at_pointer(&mut self) -> bool {
        let Some((k, _)) = self.pointer.and_then(|m| self.obstacle_at(m)) else {
            return false;
        };
        let mut list = self.obstacles().to_vec();
        list.remove(k);
        self.set_obstacles(list);
        self.say(format!("obstacle {} removed", k + 1));
        true
    }

    /// A left press at `m`: grabs the obstacle there, if any.
    pub(super) fn grab_obstacle(&mut self, m: DVec2) -> bool {
        let Some((k, rim)) = self.obstacle_at(m) else {
            return false;
        };
        let circle = matches!(self.obstacles()[k], Obstacle::Circle { .. });
        self.grab = Some(if rim && circle {
            Grab::Resize(k)
        } else {
            Grab::Move(k, m - anchor(&self.obstacles()[k]))
        });
        true
    }

    /// The grabbed obstacle toward the pointer at `m`, as far as it goes without meeting a
    /// bone (the message says which it met).
    pub(super) fn drag_obstacle(&mut self, m: DVec2) {
        let Some(grab) = self.grab else { return };
        let list = self.obstacles().to_vec();
        let k = match grab {
            Grab::Move(k, _) | Grab::Resize(k) => k,
        };
        let Some(&now) = list.get(k) else {
            self.grab = None;
            return;
        };
        // The obstacle a fraction `f` of the way to where the pointer asks.
        let at = |f: f64| -> Option<Obstacle> {
            match (grab, now) {
                (Grab::Move(_, off), o) => Some(o.moved(f * (m - off - anchor(&o)))),
                (Grab::Resize(_), Obstacle::Circle { center, radius }) => {
                    let want = (m - center).length().max(MIN_RADIUS);
                    Obstacle::circle(center.x, center.y, radius + f * (want - radius)).ok()
                }
                _ => None,
            }
        };
        let with = |o: Obstacle| {
            let mut l = list.clone();
            l[k] = o;
            l
        };
        let Some(full) = at(1.0) else { return };
        if full == now {
            return;
        }
        let Some(bone) = self.meets(&with(full)) else {
            self.set_obstacles(with(full));
            return;
        };
        // Halve toward the pointer: the farthest free fraction found.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..HALVINGS {
            let mid = 0.5 * (lo + hi);
            match at(mid) {
                Some(o) if self.meets(&with(o)).is_none() => lo = mid,
                _ => hi = mid,
            }
        }
        if let Some(o) = at(lo).filter(|&o| o != now) {
            self.set_obstacles(with(o));
        }
        self.say(format!("obstacle {} stops at {bone}", k + 1));
    }
}
