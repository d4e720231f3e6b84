//! A body's bones added and removed live, as the window's `+` and `-` do. A chain (its bones
//! numbered base to tip, see [`Skeleton::from_joints`]) grows and shrinks at its end, so that
//! its bone `i` stays joint `i` and it stays a chain; any other body takes a bone at a chosen
//! bone's tip or loses a chosen leaf, rebuilt from its specs with its `effectors` list kept by
//! name. Each edit says which effector took over from which, so that the caller keeps a target
//! (and which one is active) by name.

use super::{BoneSpec, Joint, Skeleton};
use crate::Error;

/// `(from, to)`: the effector `from` is gone and `to` takes its place.
pub(crate) type Handover = Option<(String, String)>;

impl Skeleton {
    /// `self` with one bone more: a chain's at its end, like its last; any other body's a
    /// child of bone `at` (canonical index; by default the first effector's bone), as long
    /// as it and named after it. `effectors`: the list the body's file gave, if any.
    pub(crate) fn with_bone_added(
        &self,
        at: Option<usize>,
        effectors: Option<&[String]>,
    ) -> Result<(Skeleton, Handover), Error> {
        let last = self.joints.len() - 1;
        if self.numbered {
            let mut grown = self.clone();
            grown.push(Joint::new(self.joints[last].length, 0.0))?;
            let handover = (self.names[last].clone(), grown.names[last + 1].clone());
            return Ok((grown, Some(handover)));
        }
        let c = at
            .filter(|&c| c <= last)
            .or_else(|| self.effectors.first().map(|e| e.bone))
            .unwrap_or(last);
        let mut specs = self.to_specs();
        let parent = self.names[c].clone();
        let name = (0..)
            .map(|k| format!("{parent}_{k}"))
            .find(|n| specs.iter().all(|b| &b.name != n))
            .unwrap_or_default();
        specs.push(BoneSpec::new(
            &name,
            Some(&parent),
            self.joints[c].length,
            0.0,
        ));
        Ok((self.rebuilt(specs, effectors)?, Some((parent, name))))
    }

    /// `self` with one bone fewer, and the canonical index of the bone removed: a chain's
    /// last (the one before becomes the effector), any other body's leaf `at`. The last bone
    /// stays.
    pub(crate) fn with_bone_removed(
        &self,
        at: Option<usize>,
        effectors: Option<&[String]>,
    ) -> Result<(Skeleton, Handover, usize), Error> {
        let n = self.joints.len();
        if n == 1 {
            return Err(Error::Input("the last bone stays".into()));
        }
        if self.numbered {
            let mut shrunk = self.clone();
            shrunk.pop();
            let handover = (self.names[n - 1].clone(), self.names[n - 2].clone());
            return Ok((shrunk, Some(handover), n - 1));
        }
        let Some(c) = at.filter(|&c| c < n) else {
            return Err(Error::Input(
                "select a bone (Tab, or click its joint) first".into(),
            ));
        };
        if self.end[c] != c + 1 {
            return Err(Error::Input("select a leaf bone to remove it".into()));
        }
        let name = self.names[c].clone();
        let parent = self.parent[c].map(|p| self.names[p].clone());
        let specs = self
            .to_specs()
            .into_iter()
            .filter(|b| b.name != name)
            .collect();
        Ok((
            self.rebuilt(specs, effectors)?,
            parent.map(|p| (name, p)),
            c,
        ))
    }

    /// A skeleton of `specs` on this base, with the `effectors` list kept for the bones that
    /// remain.
    fn rebuilt(&self, specs: Vec<BoneSpec>, effectors: Option<&[String]>) -> Result<Self, Error> {
        let list = effectors.map(|l| {
            l.iter()
                .filter(|n| specs.iter().any(|b| &b.name == *n))
                .cloned()
                .collect::<Vec<_>>()
        });
        let mut body = Skeleton::new(self.base, specs, list.as_deref())?;
        body.obstacles.clone_from(&self.obstacles);
        body.self_collision = self.self_collision;
        Ok(body)
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;

    #[test]
    fn a_chain_grows_and_shrinks_at_its_end_and_stays_a_chain() {
        let chain = Skeleton::straight(DVec2::ZERO, 3, 10.0).unwrap();
        let (grown, h) = chain.with_bone_added(Some(0), None).unwrap();
        assert!(grown.to_plain().numbered);
        assert_eq!(grown.len(), 4);
        assert_eq!(h, Some(("j2".into(), "j3".into())));
        let (shrunk, h, removed) = grown.with_bone_removed(Some(0), None).unwrap();
        assert!(shrunk.to_plain().numbered);
        assert_eq!((shrunk.len(), removed), (3, 3));
        assert_eq!(h, Some(("j3".into(), "j2".into())));
    }

    #[test]
    fn a_tree_grows_at_the_chosen_bone_and_loses_only_a_leaf() {
        let specs = vec![
            BoneSpec::new("root", None, 10.0, 0.0),
            BoneSpec::new("a", Some("root"), 10.0, 0.5),
            BoneSpec::new("b", Some("root"), 10.0, -0.5),
        ];
        let tree = Skeleton::new(DVec2::ZERO, specs, None).unwrap();
        let (grown, h) = tree.with_bone_added(Some(0), None).unwrap();
        assert_eq!(grown.len(), 4);
        assert_eq!(h, Some(("root".into(), "root_0".into())));
        assert_eq!(grown.effectors().len(), 3, "a new leaf is a new effector");
        assert!(
            tree.with_bone_removed(Some(0), None).is_err(),
            "root is no leaf"
        );
        assert!(
            tree.with_bone_removed(None, None).is_err(),
            "no bone chosen"
        );
        let a = tree.names().iter().position(|n| n == "a").unwrap();
        let (shrunk, h, removed) = tree.with_bone_removed(Some(a), None).unwrap();
        assert_eq!((shrunk.len(), removed), (2, a));
        assert_eq!(h, Some(("a".into(), "root".into())));
    }
}
