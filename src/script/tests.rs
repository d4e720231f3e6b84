//! The script reader's own tests.

mod reader {
    use super::super::*;
    use crate::error::Error;
    use crate::settings::Source;
    use glam::DVec2;
    use std::path::Path;

    fn parse(text: &str) -> Result<Script, Error> {
        parse_script(&Source {
            path: Path::new("s.toml"),
            text,
        })
    }

    #[test]
    fn keyframes_linear_and_frame_count() {
        let s = parse("[canvas]\nfps = 10\n[path]\npoints = [[0, 0, 0], [1, 10, 20]]\n").unwrap();
        assert_eq!(s.frame_count(), 11);
        assert_eq!(s.target_at(5, 10.0).unwrap(), DVec2::new(5.0, 10.0));
        assert_eq!(s.target_at(10, 10.0).unwrap(), DVec2::new(10.0, 20.0));
        assert_eq!(s.target_at(99, 10.0).unwrap(), DVec2::new(10.0, 20.0));
    }

    #[test]
    fn smooth_keyframes_pass_through_keys() {
        let s = parse("[path]\ninterpolation = \"smooth\"\npoints = [[0, 0, 0], [1, 10, 0], [2, 10, 10], [3, 0, 10]]\n").unwrap();
        for (k, p) in [
            (0, (0.0, 0.0)),
            (30, (10.0, 0.0)),
            (60, (10.0, 10.0)),
            (90, (0.0, 10.0)),
        ] {
            let t = s.target_at(k, 30.0).unwrap();
            assert!((t - DVec2::new(p.0, p.1)).length() < 1e-9, "{k}: {t}");
        }
    }

    #[test]
    fn shapes() {
        let s =
            parse("[path]\nshape = \"circle\"\ncenter = [100, 100]\nradius = 50\nduration = 2\n")
                .unwrap();
        assert_eq!(s.frame_count(), 60);
        assert!((s.target_at(0, 30.0).unwrap() - DVec2::new(150.0, 100.0)).length() < 1e-9);
        assert!((s.target_at(15, 30.0).unwrap() - DVec2::new(100.0, 150.0)).length() < 1e-9);
        let l = parse(
            "[path]\nshape = \"line\"\nfrom = [0, 0]\nto = [100, 0]\nduration = 2\nloops = 3\n",
        )
        .unwrap();
        assert_eq!(l.frame_count(), 180);
        assert!((l.target_at(30, 30.0).unwrap() - DVec2::new(100.0, 0.0)).length() < 1e-9);
        assert!((l.target_at(60, 30.0).unwrap() - DVec2::new(0.0, 0.0)).length() < 1e-9);
    }

    #[test]
    fn errors_name_line_and_field() {
        let e = parse("[path]\nshape = \"circle\"\ncenter = [1, 2]\nradius = -5\nduration = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.toml:4:10: path.radius"), "{e}");
        let e = parse("[path]\npoints = [[0, 0, 0], [0, 1, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml:2") && e.contains("key 1"), "{e}");
        let e = parse("[canvas]\nwidth = 0\n[path]\nsamples = [[1, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.toml:2:9: canvas.width"), "{e}");
        let e = parse("[path]\nshape = \"square\"\nduration = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("path.shape") && e.contains("square"), "{e}");
        let e = parse("[canvas]\nwidth = 100\n").unwrap_err().to_string();
        assert!(e.contains("missing [path]"), "{e}");
        let e = parse("[chain]\nlength = 0\n[path]\nsamples = [[1, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.toml:2:10: chain.length"), "{e}");
        let e = parse("[path]\nsamples = [[1, 1]]\npoints = [[0, 1, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("exactly one"), "{e}");
        let e = parse("[path]\nshape = \"circle\"\nradius = 3\nduration = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs `center`"), "{e}");
    }
}

mod empty_paths {
    use super::super::*;
    use crate::settings::Source;
    use glam::DVec2;
    use std::path::Path;

    #[test]
    fn an_empty_path_has_no_target_and_does_not_panic() {
        let mut s = parse_script(&Source {
            path: Path::new("s.toml"),
            text: "[path]\nsamples = [[1, 2]]\n",
        })
        .unwrap();
        assert_eq!(s.target_at(3, 30.0), Some(DVec2::new(1.0, 2.0)));
        s.paths[0] = Some(TargetPath::Samples(Vec::new(), Vec::new()));
        assert_eq!(s.target_at(0, 30.0), None);
        s.paths[0] = Some(TargetPath::Keyframes {
            points: Vec::new(),
            interpolation: Interpolation::Linear,
            angles: Vec::new(),
        });
        assert_eq!(s.target_at(0, 30.0), None);
    }
}
