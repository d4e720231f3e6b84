//! Which kind of file a text is, decided in one place for the command line, the window and the
//! web page: a script (`[canvas]` or a path), a skeleton file (`[skeleton]`), or else a chain
//! file. A text that is not valid TOML is told apart by its table headers, so its own reader
//! reports the error in its own words.

/// What a file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// `[chain]` and `[solver]` (or nothing of the others).
    Chain,
    /// `[skeleton]` with its bones, and `[solver]`.
    Skeleton,
    /// A target-path script (`[canvas]`, `[path]` or `[[path]]`), with a `[skeleton]` or not.
    Script {
        /// It moves a skeleton.
        skeleton: bool,
    },
}

impl FileKind {
    /// Whether the file holds a skeleton (a skeleton file, or a script of one).
    pub fn has_skeleton(self) -> bool {
        matches!(
            self,
            FileKind::Skeleton | FileKind::Script { skeleton: true }
        )
    }
}

/// The kind of the file whose text is `text`.
pub fn kind_of(text: &str) -> FileKind {
    let (script, skeleton) = match toml::from_str::<toml::Table>(text) {
        Ok(t) => (
            t.contains_key("path") || t.contains_key("canvas"),
            t.contains_key("skeleton"),
        ),
        Err(_) => {
            let has = |table: &str| text.lines().any(|l| l.trim_start().starts_with(table));
            (
                has("[path]") || has("[[path]]") || has("[canvas]"),
                has("[skeleton"),
            )
        }
    };
    match (script, skeleton) {
        (true, skeleton) => FileKind::Script { skeleton },
        (false, true) => FileKind::Skeleton,
        (false, false) => FileKind::Chain,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_skeletons_and_chains() {
        assert_eq!(kind_of("[chain]\nsegments = 3\n"), FileKind::Chain);
        assert_eq!(kind_of(""), FileKind::Chain);
        assert_eq!(
            kind_of("[skeleton]\n[[skeleton.bone]]\nname = \"a\"\nlength = 1\n"),
            FileKind::Skeleton
        );
        assert_eq!(
            kind_of("[canvas]\nwidth = 10\n[path]\nkind = \"circle\"\n"),
            FileKind::Script { skeleton: false }
        );
        assert_eq!(
            kind_of("[skeleton]\n[[path]]\neffector = \"a\"\n"),
            FileKind::Script { skeleton: true }
        );
        // Not TOML: told apart by the headers, for the reader to say what is wrong.
        assert_eq!(kind_of("[skeleton]\nbase = [1,\n"), FileKind::Skeleton);
        assert_eq!(
            kind_of("[canvas]\nwidth = = 3\n"),
            FileKind::Script { skeleton: false }
        );
    }
}
