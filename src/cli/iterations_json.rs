//! `ikchain solve --iterations FILE.jsonl`: one JSON object per iteration of every solve (see
//! docs/watching.md for the fields).

use ikchain::iterations::{Detail, Iteration};
use ikchain::{DVec2, Skeleton, SolverKind};
use serde_json::{Map, Value, json};

/// A point as `[x, y]`, or `null` for a NaN (no position).
fn point(p: DVec2) -> Value {
    if p.is_nan() {
        Value::Null
    } else {
        json!([p.x, p.y])
    }
}

fn points(ps: &[DVec2]) -> Value {
    Value::Array(ps.iter().map(|&p| point(p)).collect())
}

/// How per-joint values are listed: a chain's in joint order, by index; a skeleton's in the
/// order the bones were given, with bones and effectors named.
pub struct Listing<'a> {
    body: &'a Skeleton,
    /// Per canonical bone, its index in the order given.
    given: Vec<usize>,
    /// Bones and effectors listed by name, with a skeleton's own fields.
    named: bool,
}

impl<'a> Listing<'a> {
    /// The listing of `body`'s values; `named`: by its bones' and effectors' names (a skeleton
    /// file's), else by number (a chain's: bone `i`, its one `effector`).
    pub fn new(body: &'a Skeleton, named: bool) -> Self {
        let mut given = vec![0; body.len()];
        for k in 0..body.len() {
            given[body.canonical(k)] = k;
        }
        Self { body, given, named }
    }

    /// Per-joint values (canonical) in output order.
    fn order<T: Copy>(&self, v: &[T]) -> Vec<T> {
        (0..v.len()).map(|k| v[self.body.canonical(k)]).collect()
    }

    /// A joint (canonical) as output: its index in output order.
    fn joint(&self, c: usize) -> usize {
        self.given[c]
    }

    /// A skeleton's listing names bones and effectors and adds its own fields.
    fn named(&self) -> bool {
        self.named
    }

    fn bone_name(&self, c: usize) -> Value {
        if self.named {
            Value::from(self.body.names()[c].clone())
        } else {
            Value::from(c)
        }
    }

    fn effector_name(&self, e: usize) -> String {
        if self.named {
            self.body.effectors()[e].name.clone()
        } else {
            "effector".into()
        }
    }
}

/// One iteration as a JSON object: `solve` (0-based), `iteration` (1-based), `solver`,
/// `angles_rad`, `err`, `error_px`, `step_rad`, then the solver's own fields.
pub fn iteration(
    body: &Listing,
    solve: usize,
    number: usize,
    kind: SolverKind,
    it: &Iteration,
) -> Value {
    let mut m = Map::new();
    m.insert("solve".into(), solve.into());
    m.insert("iteration".into(), number.into());
    m.insert("solver".into(), kind.name().into());
    m.insert("angles_rad".into(), json!(body.order(&it.angles)));
    m.insert("err".into(), json!(it.err));
    m.insert("error_px".into(), json!(it.error_px));
    m.insert("step_rad".into(), json!(body.order(&it.step)));
    if !it.lengths.is_empty() {
        m.insert("lengths".into(), json!(body.order(&it.lengths)));
    }
    match &it.detail {
        Detail::Gradient(g) => {
            m.insert("gradient".into(), json!(body.order(&g.gradient)));
            m.insert("probes".into(), json!(body.order(&g.probes)));
            m.insert("probe_rad".into(), json!(g.probe));
            m.insert("move".into(), g.how.name().into());
            m.insert("step_scale".into(), json!(g.step_scale));
            if !g.contributions.is_empty() {
                let c: Map<String, Value> = g
                    .contributions
                    .iter()
                    .map(|(e, v)| (body.effector_name(*e), json!(body.order(v))))
                    .collect();
                m.insert("contributions".into(), Value::Object(c));
            }
        }
        Detail::Ccd(c) => {
            let turns: Vec<Value> = c
                .turns
                .iter()
                .enumerate()
                .map(|(k, t)| {
                    let mut o = Map::new();
                    o.insert("joint".into(), body.joint(t.joint).into());
                    if body.named() {
                        o.insert("bone".into(), body.bone_name(t.joint));
                    }
                    o.insert("turn_rad".into(), json!(t.turn));
                    o.insert("pivot".into(), point(t.pivot));
                    o.insert("effector".into(), point(t.effector));
                    if let Some(asks) = c.contributions.get(k) {
                        let a: Map<String, Value> = asks
                            .iter()
                            .map(|&(e, x)| (body.effector_name(e), json!(x)))
                            .collect();
                        o.insert("contributions".into(), Value::Object(a));
                    }
                    Value::Object(o)
                })
                .collect();
            m.insert("turns".into(), Value::Array(turns));
            if body.named() {
                m.insert("accelerated".into(), c.accelerated.into());
            }
        }
        Detail::Fabrik(f) => {
            let (fwd, bwd) = if body.named() {
                (body.order(&f.forward), body.order(&f.backward))
            } else {
                f.joints_of_chain(body.body.base())
            };
            m.insert("forward".into(), points(&fwd));
            m.insert("backward".into(), points(&bwd));
            m.insert("accepted".into(), f.accepted.into());
            if body.named() {
                let subs: Vec<Value> = f
                    .sub_bases
                    .iter()
                    .map(|s| {
                        let props: Vec<Value> = s
                            .proposals
                            .iter()
                            .map(|(e, p)| {
                                json!({
                                    "effector": e.map(|e| body.effector_name(e)),
                                    "at": point(*p),
                                })
                            })
                            .collect();
                        json!({
                            "bone": body.bone_name(s.bone),
                            "proposals": props,
                            "centroid": point(s.centroid),
                        })
                    })
                    .collect();
                m.insert("sub_bases".into(), Value::Array(subs));
            }
        }
        Detail::Dls(d) => {
            if body.named() {
                let c: Map<String, Value> = d
                    .columns
                    .iter()
                    .map(|(e, v)| (body.effector_name(*e), points(&body.order(v))))
                    .collect();
                m.insert("columns".into(), Value::Object(c));
            } else {
                let cols = d.columns.first().map(|c| c.1.clone()).unwrap_or_default();
                m.insert("columns".into(), points(&cols));
            }
            m.insert("damping".into(), json!(d.damping));
        }
        Detail::JacobianTranspose(t) => {
            m.insert("transpose_step".into(), json!(body.order(&t.step)));
            m.insert("alpha".into(), json!(t.alpha));
            m.insert("step_scale".into(), json!(t.scale));
        }
        Detail::PseudoInverse(d) | Detail::Sdls(d) => {
            let singular: Vec<Value> = d
                .singular
                .iter()
                .map(|sv| {
                    let mut o = Map::new();
                    o.insert("value".into(), json!(sv.value));
                    if body.named() {
                        let dirs: Map<String, Value> = sv
                            .directions
                            .iter()
                            .map(|&(e, v)| (body.effector_name(e), point(v)))
                            .collect();
                        o.insert("directions".into(), Value::Object(dirs));
                    } else {
                        let v = sv.directions.first().map_or(DVec2::ZERO, |d| d.1);
                        o.insert("direction".into(), point(v));
                    }
                    o.insert("used".into(), sv.used.into());
                    if let Some(c) = sv.clamp {
                        o.insert("clamp_rad".into(), json!(c));
                    }
                    Value::Object(o)
                })
                .collect();
            m.insert("singular".into(), Value::Array(singular));
            m.insert("step_scale".into(), json!(d.scale));
        }
        Detail::Genetic(g) => {
            let poses: Vec<Value> = g.population.iter().map(|p| json!(body.order(p))).collect();
            m.insert("population".into(), Value::Array(poses));
            m.insert("population_err".into(), json!(g.errs));
            m.insert("mutation_rad".into(), json!(g.sigma));
        }
        Detail::Slide(d) => {
            m.insert("move".into(), "slide".into());
            m.insert("length_step".into(), json!(body.order(&d.step)));
        }
        Detail::Restart(r) => {
            m.insert(
                "move".into(),
                if r.back { "back" } else { "restart" }.into(),
            );
            m.insert("restart".into(), json!(r.restart));
        }
    }
    Value::Object(m)
}
