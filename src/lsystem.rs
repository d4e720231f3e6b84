//! Bracketed L-systems (Prusinkiewicz and Lindenmayer; Power et al. 1999 pose such plants):
//! an axiom rewritten `iterations` times by single-symbol productions, then read by a turtle.
//! `F` is a bone, `+`/`-` turn by `angle` (`+` clockwise on screen, the sign of every angle in
//! ikchain), `[`/`]` start and end a branch; other symbols only take part in rewriting. The
//! first bone points up (-90 degrees). Bones are named `F0`, `F1`, ... in string order, and
//! every branch tip is a leaf, so by default an effector.

use std::collections::HashMap;

use crate::limits::MAX_SEGMENTS;
use crate::model::BoneSpec;
use crate::model::{Joint, Limits};

/// The description of a plant.
#[derive(Debug, Clone, PartialEq)]
pub struct LSystem {
    /// The start string.
    pub axiom: String,
    /// Productions: a symbol and what replaces it.
    pub rules: Vec<(char, String)>,
    /// Rewriting steps.
    pub iterations: u32,
    /// Turn of `+` and `-`, degrees.
    pub angle: f64,
    /// Length of one `F` on the trunk, pixels.
    pub length: f64,
    /// Each level of branching multiplies the length by this (default 1).
    pub length_scale: f64,
    /// Limits per level of branching, degrees (the last entry holds for deeper levels).
    pub limits: Vec<Option<(f64, f64)>>,
    /// Stiffness per level of branching (the last entry holds for deeper levels).
    pub stiffness: Vec<f64>,
}

/// Longest string rewritten (symbols), so that a runaway grammar is an error, not a hang.
pub const MAX_SYMBOLS: u64 = 50_000_000;

/// Most rewriting steps: a plant of a hundred generations is already more than the bone
/// limit unless its grammar barely grows, and a count that grows with `iterations` is refused
/// before it starts.
pub const MAX_REWRITES: u32 = 100;

/// Whether `s`'s brackets pair up: `Err` names the first `]` without its `[`, or how many `[`
/// are never closed. Rewriting balanced rules in a balanced axiom keeps it balanced.
pub fn brackets(s: &str) -> Result<(), String> {
    let mut open = 0usize;
    for (i, c) in s.chars().enumerate() {
        match c {
            '[' => open += 1,
            ']' if open == 0 => return Err(format!("symbol {i}: `]` without `[`")),
            ']' => open -= 1,
            _ => {}
        }
    }
    match open {
        0 => Ok(()),
        1 => Err("a `[` is never closed by `]`".into()),
        n => Err(format!("{n} `[` are never closed by `]`")),
    }
}

impl LSystem {
    /// The rewritten string, or why it cannot be built (more than [`MAX_SEGMENTS`] bones or
    /// [`MAX_SYMBOLS`] symbols, found before anything is rewritten).
    pub fn expand(&self) -> Result<String, String> {
        if self.iterations > MAX_REWRITES {
            return Err(format!(
                "at most {MAX_REWRITES} rewriting steps (got {})",
                self.iterations
            ));
        }
        brackets(&self.axiom).map_err(|e| format!("the axiom: {e}"))?;
        for (c, body) in &self.rules {
            brackets(body).map_err(|e| format!("the rule for {c:?}: {e}"))?;
        }
        let rules: HashMap<char, &str> = self.rules.iter().map(|(c, s)| (*c, s.as_str())).collect();
        // Count first (symbols and F's per symbol after k steps), saturating, stopping once
        // either limit is passed: no hang.
        let mut symbols: HashMap<char, (u64, u64)> = HashMap::new();
        let all: Vec<char> = self
            .axiom
            .chars()
            .chain(
                self.rules
                    .iter()
                    .flat_map(|(c, s)| std::iter::once(*c).chain(s.chars())),
            )
            .collect();
        for &c in &all {
            symbols.insert(c, (1, (c == 'F') as u64));
        }
        let mut steps = 0;
        while steps < self.iterations {
            steps += 1;
            let mut next = HashMap::with_capacity(symbols.len());
            for &c in symbols.keys() {
                let v = match rules.get(&c) {
                    Some(body) => body.chars().fold((0u64, 0u64), |(n, f), d| {
                        let (dn, df) = symbols.get(&d).copied().unwrap_or((1, (d == 'F') as u64));
                        (n.saturating_add(dn), f.saturating_add(df))
                    }),
                    None => symbols[&c],
                };
                next.insert(c, v);
            }
            symbols = next;
            let (n, f) = self.count(&symbols);
            if f > MAX_SEGMENTS as u64 || n > MAX_SYMBOLS {
                break;
            }
        }
        let (n, f) = self.count(&symbols);
        // Where the count stopped early, the string only grows from there.
        let after = match steps < self.iterations {
            true => format!("{steps} of its {} iterations", self.iterations),
            false => format!("{steps} iterations"),
        };
        if f > MAX_SEGMENTS as u64 {
            let f = match f {
                u64::MAX => "more than 1.8e19".to_string(),
                f => f.to_string(),
            };
            return Err(format!(
                "the plant would have {f} bones after {after}; at most {MAX_SEGMENTS}"
            ));
        }
        if n > MAX_SYMBOLS {
            return Err(format!(
                "the string would have {n} symbols after {after}; at most {MAX_SYMBOLS}"
            ));
        }
        if f == 0 {
            return Err("the string has no F: a plant needs at least one bone".into());
        }
        let mut s = self.axiom.clone();
        for _ in 0..self.iterations {
            let mut next = String::with_capacity(s.len() * 2);
            for c in s.chars() {
                match rules.get(&c) {
                    Some(body) => next.push_str(body),
                    None => next.push(c),
                }
            }
            // A string its rules leave as it is stays so.
            if next == s {
                break;
            }
            s = next;
        }
        Ok(s)
    }

    /// The axiom's symbols and `F`s after the rewriting `symbols` counts (saturating).
    fn count(&self, symbols: &HashMap<char, (u64, u64)>) -> (u64, u64) {
        self.axiom.chars().fold((0u64, 0u64), |(n, f), c| {
            let (dn, df) = symbols[&c];
            (n.saturating_add(dn), f.saturating_add(df))
        })
    }

    /// The bones the turtle draws, in string order.
    pub fn bones(&self) -> Result<Vec<BoneSpec>, String> {
        let s = self.expand()?;
        let turn = self.angle.to_radians();
        // Turtle: the bone a new bone starts at, the turn since it, the branching level.
        let mut parent: Option<usize> = None;
        let mut pending = 0.0f64;
        let mut level = 0usize;
        let mut stack: Vec<(Option<usize>, f64, usize)> = Vec::new();
        let mut bones: Vec<BoneSpec> = Vec::new();
        for (i, c) in s.chars().enumerate() {
            match c {
                'F' => {
                    let angle = match parent {
                        None => (-90f64).to_radians() + pending,
                        Some(_) => pending,
                    };
                    let k = bones.len();
                    let pick = |v: &[f64]| v.get(level).or(v.last()).copied();
                    let mut joint = Joint::new(
                        self.length * self.length_scale.powi(level as i32),
                        crate::model::wrap(angle),
                    );
                    if let Some(Some((a, b))) = self.limits.get(level).or(self.limits.last()) {
                        joint.limits = Some(
                            Limits::from_degrees(*a, *b)
                                .map_err(|e| format!("limits of level {level}: {e}"))?,
                        );
                    }
                    joint.stiffness = pick(&self.stiffness).unwrap_or(0.0);
                    bones.push(BoneSpec {
                        name: format!("F{k}"),
                        parent: parent.map(|p| format!("F{p}")),
                        joint,
                        weight: None,
                        pole: None,
                        rest: None,
                    });
                    parent = Some(k);
                    pending = 0.0;
                }
                '+' => pending += turn,
                '-' => pending -= turn,
                '[' => {
                    stack.push((parent, pending, level));
                    level += 1;
                }
                ']' => {
                    let Some((p, t, l)) = stack.pop() else {
                        return Err(format!(
                            "symbol {i} of the rewritten string: `]` without `[`"
                        ));
                    };
                    parent = p;
                    pending = t;
                    level = l;
                }
                _ => {}
            }
        }
        Ok(bones)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plant(axiom: &str, rules: &[(char, &str)], iterations: u32) -> LSystem {
        LSystem {
            axiom: axiom.into(),
            rules: rules.iter().map(|(c, s)| (*c, s.to_string())).collect(),
            iterations,
            angle: 25.0,
            length: 10.0,
            length_scale: 0.5,
            limits: vec![],
            stiffness: vec![3.0, 1.0],
        }
    }

    #[test]
    fn a_fork_is_a_trunk_and_two_branches() {
        let bones = plant("F[+F][-F]", &[], 0).bones().unwrap();
        assert_eq!(bones.len(), 3);
        assert_eq!(bones[0].parent, None);
        assert!((bones[0].joint.angle + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(bones[1].parent.as_deref(), Some("F0"));
        assert_eq!(bones[2].parent.as_deref(), Some("F0"));
        assert!((bones[1].joint.angle - 25f64.to_radians()).abs() < 1e-12);
        assert!((bones[2].joint.angle + 25f64.to_radians()).abs() < 1e-12);
        assert_eq!(bones[1].joint.length, 5.0);
        assert_eq!(bones[0].joint.stiffness, 3.0);
        assert_eq!(bones[1].joint.stiffness, 1.0);
    }

    #[test]
    fn rewriting_and_its_bounds() {
        let p = plant("X", &[('X', "F[+X][-X]")], 3);
        assert_eq!(p.bones().unwrap().len(), 1 + 2 + 4);
        // Doubling every step: 2^40 bones is refused at once.
        let e = plant("F", &[('F', "FF")], 40).bones().unwrap_err();
        assert!(e.contains("at most 100000"), "{e}");
        let e = plant("F", &[('F', "FF")], MAX_REWRITES)
            .bones()
            .unwrap_err();
        assert!(
            e.contains("131072 bones after 17 of its 100 iterations"),
            "{e}"
        );
        assert!(plant("X", &[], 2).bones().unwrap_err().contains("no F"));
        assert!(
            plant("F]", &[], 0)
                .bones()
                .unwrap_err()
                .contains("without `[`")
        );
    }

    #[test]
    fn huge_iterations_and_open_brackets_are_refused_at_once() {
        // Refused before any work that grows with the count (these took minutes).
        for (axiom, rules) in [("F", vec![('F', "F")]), ("F", vec![])] {
            let e = plant(axiom, &rules, u32::MAX).bones().unwrap_err();
            assert!(e.contains("at most 100 rewriting steps"), "{e}");
            let e = plant(axiom, &rules, 3_000_000_000).bones().unwrap_err();
            assert!(e.contains("(got 3000000000)"), "{e}");
        }
        assert_eq!(
            plant("F", &[('F', "F")], MAX_REWRITES)
                .bones()
                .unwrap()
                .len(),
            1
        );
        let e = plant("F[F", &[], 0).bones().unwrap_err();
        assert!(e.contains("the axiom") && e.contains("never closed"), "{e}");
        let e = plant("X", &[('X', "F[+X")], 2).bones().unwrap_err();
        assert!(
            e.contains("the rule for 'X'") && e.contains("never closed"),
            "{e}"
        );
        assert!(brackets("[[]]").is_ok());
        assert!(brackets("[[]").unwrap_err().contains("a `[`"));
        assert!(brackets("[[[").unwrap_err().contains("3 `[`"));
    }
}
