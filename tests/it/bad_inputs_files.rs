//! The bad-input table's files: target CSVs, chain files and scripts (see `bad_inputs.rs`,
//! which runs them with its flags' cases).

use super::bad_inputs::{Case, case};

/// A chain file `c.toml` holding `text`, solved toward one target.
macro_rules! chain_file {
    ($text:expr, $($needle:expr),+) => {
        case(
            &["solve", "--chain", "c.toml", "--target", "5,5"],
            &[("c.toml", $text)],
            &[$($needle),+],
        )
    };
}

/// A script `s.toml` holding `text`, rendered to a GIF.
macro_rules! script {
    ($text:expr, $($needle:expr),+) => {
        case(&["render", "s.toml", "-o", "o.gif"], &[("s.toml", $text)], &[$($needle),+])
    };
}

/// A targets file `t.csv` holding `text`.
macro_rules! csv {
    ($text:expr, $($needle:expr),+) => {
        case(&["solve", "--targets", "t.csv"], &[("t.csv", $text)], &[$($needle),+])
    };
}

/// The cases whose fault is in a file.
pub(crate) fn file_cases() -> Vec<Case> {
    vec![
        // ---- target CSVs
        csv!("1,2,3,4\n", "t.csv:1", "two fields x,y or three"),
        csv!("1,2,nan\n", "t.csv:1", "angle", "finite"),
        csv!("1,2,3\n,,40\n", "t.csv:2", "an angle needs its x,y"),
        csv!("x,y\n1,2,3\n", "t.csv:2", "two fields x,y (as the header)"),
        csv!("1\n", "t.csv:1", "two fields"),
        csv!("1;2\n", "t.csv:1", "two fields"),
        csv!("x,y\n1,a\n", "t.csv:2", "\"a\" is not a number"),
        csv!("1,nan\n", "t.csv:1", "finite"),
        csv!("1,2\n3,inf\n", "t.csv:2", "finite"),
        csv!("1,1e13\n", "t.csv:1", "1e12"),
        csv!("", "t.csv", "no targets"),
        csv!("# only a comment\n\n", "t.csv", "no targets"),
        csv!("1,2\n\u{0}\u{1},3\n", "t.csv:2", "not a number"),
        // ---- chain files
        chain_file!(
            "[chain]\nsegments = \"5\"\n",
            "c.toml:2:12: chain.segments",
            "whole number"
        ),
        chain_file!(
            "[chain]\nsegments = -1\n",
            "c.toml:2:12: chain.segments",
            "whole number"
        ),
        chain_file!(
            "[chain]\nsegments = 100001\n",
            "c.toml:2:12: chain.segments",
            "100000"
        ),
        chain_file!(
            "[chain]\nsegments = 1e8\n",
            "c.toml:2:12: chain.segments",
            "whole number"
        ),
        chain_file!("[chain]\nlength = -1\n", "c.toml:2:10: chain.length", "> 0"),
        chain_file!(
            "[chain]\nlengths = [1, \"a\"]\n",
            "c.toml:2:15: chain.lengths",
            "number"
        ),
        chain_file!(
            "[chain]\nbase = [1, 2, 3]\n",
            "c.toml:2:8: chain.base",
            "2 numbers, got 3"
        ),
        chain_file!(
            "[chain]\nbase = [1e13, 0]\n",
            "c.toml:2:8: chain.base",
            "1e12"
        ),
        chain_file!(
            "[chain]\nlimits = 5\n",
            "c.toml:2:10: chain.limits",
            "[min, max]"
        ),
        chain_file!(
            "[chain]\nlimits = [[1, 2, 3]]\n",
            "c.toml:2:10: chain.limits",
            "[min, max]"
        ),
        chain_file!(
            "[chain]\nlimits = [[10, -10]]\n",
            "c.toml:2:10: chain.limits",
            "min <= max"
        ),
        chain_file!(
            "[chain]\nlimits = [[0, 10], [0, 10]]\n",
            "c.toml:2:10: chain.limits",
            "5 segments"
        ),
        chain_file!(
            "[chain]\nlimits = [[-200, 200]]\n",
            "c.toml:2:10: chain.limits",
            "one turn"
        ),
        chain_file!(
            "[chain]\nstiffness = [1, 2]\n",
            "c.toml:2:13: chain.stiffness",
            "5 segments"
        ),
        chain_file!(
            "[chain]\nstiffness = -2\n",
            "c.toml:2:13: chain.stiffness",
            ">= 0"
        ),
        chain_file!(
            "[chain]\nstiffness = \"a\"\n",
            "c.toml:2:13: chain.stiffness",
            "number"
        ),
        chain_file!(
            "[chain]\nsegments = 3\nangles = [1, 2]\n",
            "c.toml:3:10: chain.angles",
            "segments"
        ),
        chain_file!(
            "[chain]\nsegments = 1\nangles_rad = [1e300]\n",
            "c.toml:3:14: chain.angles_rad",
            "at most"
        ),
        chain_file!("[chain]\nsegmnts = 2\n", "c.toml:2:1", "segmnts"),
        chain_file!(
            "[chain]\nlimits = [-1, 1]\nlimits_rad = [-1, 1]\n",
            "c.toml:3:14: chain.limits_rad",
            "not both"
        ),
        chain_file!(
            "[chain]\nlimits_rad = [[-7, 7]]\n",
            "c.toml:2:14: chain.limits_rad",
            "one turn"
        ),
        chain_file!(
            "[solver]\nmode = \"fast\"\n",
            "c.toml:2:8: solver.mode",
            "fast"
        ),
        chain_file!(
            "[solver]\ntolerance = -1\n",
            "c.toml:2:13: solver.tolerance",
            ">= 0"
        ),
        chain_file!(
            "[solver]\nprobe = 1e-9\n",
            "c.toml:2:9: solver.probe",
            "1e-6"
        ),
        chain_file!(
            "[solver]\nmax_iterations = 2000000\n",
            "c.toml:2:18: solver.max_iterations",
            "1000000"
        ),
        chain_file!(
            "[solver]\nsolver = \"magic\"\n",
            "c.toml:2:10: solver.solver",
            "magic"
        ),
        chain_file!(
            "[solver]\nlimits = \"squishy\"\n",
            "c.toml:2:10: solver.limits",
            "squishy"
        ),
        chain_file!(
            "[solver]\ncompare = 1\n",
            "c.toml:2:11: solver.compare",
            "boolean"
        ),
        chain_file!("[chain\n", "c.toml:1"),
        chain_file!("[other]\nx = 1\n", "c.toml:1", "other"),
        chain_file!("[chain]\nlength = 5\nlength = 6\n", "c.toml:3", "duplicate"),
        // ---- scripts
        script!("[canvas]\nwidth = 100\n", "s.toml", "missing [path]"),
        script!(
            "[path]\nsamples = [[1, 1]]\npoints = [[0, 1, 1]]\n",
            "s.toml:1:1: path",
            "exactly one"
        ),
        script!(
            "[path]\nsamples = [[1, 2], [1, 2, 3, 4]]\n",
            "s.toml:2:20: path.samples",
            "sample 1"
        ),
        script!(
            "[path]\nsamples = [[1, 2, nan]]\n",
            "s.toml:2:11: path.samples",
            "sample 0: the angle NaN must be a finite number of degrees"
        ),
        script!(
            "[path]\npoints = [[0, 1, 2, inf]]\n",
            "s.toml:2:10: path.points",
            "key 0: the angle"
        ),
        script!(
            "[path]\nsamples = [[1]]\n",
            "s.toml:2:12: path.samples",
            "got 1 number"
        ),
        script!(
            "[path]\nsamples = []\n",
            "s.toml:2:11: path.samples",
            "at least one"
        ),
        script!(
            "[path]\nsamples = [[\"a\", 1]]\n",
            "s.toml:2:13: path.samples",
            "number"
        ),
        script!(
            "[path]\nsamples = [[1, 2e12]]\n",
            "s.toml:2:11: path.samples",
            "1e12"
        ),
        script!(
            "[path]\npoints = [[0, 1, 2, 3, 4]]\n",
            "s.toml:2:10: path.points",
            "key 0: expected a list of 3 numbers (or 4 with an angle in degrees), got 5"
        ),
        script!(
            "[path]\npoints = [[0, 1, 1], [0, 2, 2]]\n",
            "s.toml:2:10: path.points",
            "key 1"
        ),
        script!(
            "[path]\npoints = [[-1, 1, 1]]\n",
            "s.toml:2:10: path.points",
            "negative"
        ),
        script!(
            "[path]\npoints = [[0, 1, 1], [4000, 2, 2]]\n",
            "s.toml:2:10: path.points",
            "hour"
        ),
        script!(
            "[path]\npoints = [[0, 1e308, -1e308], [1, -1e308, 1e308]]\n",
            "s.toml:2:10: path.points",
            "1e12"
        ),
        script!(
            "[path]\npoints = [[0, 1, 1]]\nduration = 3\n",
            "s.toml:3:12: path.duration",
            "does not apply"
        ),
        script!(
            "[path]\nsamples = [[1, 1]]\ninterpolation = \"smooth\"\n",
            "s.toml:3:17: path.interpolation",
            "does not apply"
        ),
        script!(
            "[path]\npoints = [[0, 1, 1]]\ninterpolation = \"cubic\"\n",
            "s.toml:3:17: path.interpolation",
            "cubic"
        ),
        script!(
            "[path]\nshape = \"circle\"\ncenter = [1, 2]\nduration = 1\n",
            "path",
            "needs `radius`"
        ),
        script!(
            "[path]\nshape = \"circle\"\ncenter = [1, 2]\nradius = -4\nduration = 1\n",
            "s.toml:4:10: path.radius",
            "> 0"
        ),
        script!(
            "[path]\nshape = \"circle\"\ncenter = [1, 2]\nradius = 1e13\nduration = 1\n",
            "s.toml:4:10: path.radius",
            "1e12"
        ),
        script!(
            "[path]\nshape = \"circle\"\ncenter = [1, 2]\nradius = 4\nradii = [1, 2]\nduration = 1\n",
            "s.toml:5:9: path.radii",
            "does not apply"
        ),
        script!(
            "[path]\nshape = \"square\"\nduration = 1\n",
            "s.toml:2:9: path.shape",
            "square"
        ),
        script!(
            "[path]\nshape = \"circle\"\ncenter = [1, 2]\nradius = 4\nduration = 0\n",
            "s.toml:5:12: path.duration",
            "> 0"
        ),
        script!(
            "[path]\nshape = \"circle\"\ncenter = [1, 2]\nradius = 4\nduration = 100\nloops = 100\n",
            "path.duration",
            "hour"
        ),
        script!(
            "[path]\nshape = \"line\"\nfrom = [0, 0]\nto = [1, 1]\ncenter = [1, 1]\nduration = 1\n",
            "s.toml:5:10: path.center",
            "does not apply"
        ),
        script!(
            "[path]\nshape = \"ellipse\"\ncenter = [0, 0]\nradii = [-1, 1]\nduration = 1\n",
            "s.toml:4:9: path.radii",
            "negative"
        ),
        script!(
            "[path]\nshape = \"ellipse\"\ncenter = [1, 2, 3]\nradii = [1, 1]\nduration = 1\n",
            "s.toml:3:10: path.center",
            "2 numbers, got 3"
        ),
        script!(
            concat!("[canvas]\nwidth = 0\n", "[path]\nsamples = [[1, 2]]\n"),
            "s.toml:2:9: canvas.width",
            "16384"
        ),
        script!(
            concat!("[canvas]\nwidth = \"x\"\n", "[path]\nsamples = [[1, 2]]\n"),
            "s.toml:2:9: canvas.width",
            "whole number"
        ),
        script!(
            concat!("[canvas]\nfps = 0\n", "[path]\nsamples = [[1, 2]]\n"),
            "s.toml:2:7: canvas.fps",
            "> 0"
        ),
        script!(
            concat!("[canvas]\nfps = 5000\n", "[path]\nsamples = [[1, 2]]\n"),
            "s.toml:2:7: canvas.fps",
            "1000"
        ),
        script!(
            concat!(
                "[canvas]\nbackground = \"red\"\n",
                "[path]\nsamples = [[1, 2]]\n"
            ),
            "s.toml:2:14: canvas.background",
            "red"
        ),
        script!(
            concat!("[style]\nhud = 1\n", "[path]\nsamples = [[1, 2]]\n"),
            "s.toml:2:7: style.hud",
            "boolean"
        ),
        script!(
            concat!(
                "[style]\nghosts = \"yes\"\n",
                "[path]\nsamples = [[1, 2]]\n"
            ),
            "s.toml:2:10: style.ghosts",
            "boolean"
        ),
        script!(
            concat!(
                "[canvas]\ntimeline = \"frames\"\n",
                "[path]\nsamples = [[1, 2]]\n"
            ),
            "s.toml:2:12: canvas.timeline",
            "\"solves\" or \"iterations\""
        ),
        script!(
            concat!("[chain]\nlength = 0\n", "[path]\nsamples = [[1, 2]]\n"),
            "s.toml:2:10: chain.length",
            "> 0"
        ),
        script!(
            concat!(
                "[chain]\nlengths = [1e308, 1e308]\n",
                "[path]\nsamples = [[1, 2]]\n"
            ),
            "s.toml:2:11: chain.lengths",
            "1e12"
        ),
        script!(
            concat!(
                "[chain]\nlimits = [[1, 2], [3, 4]]\n",
                "[path]\nsamples = [[1, 2]]\n"
            ),
            "s.toml:2:10: chain.limits",
            "5 segments"
        ),
        script!(
            concat!("[solver]\nprobe = 0\n", "[path]\nsamples = [[1, 2]]\n"),
            "s.toml:2:9: solver.probe",
            "1e-6"
        ),
    ]
}
