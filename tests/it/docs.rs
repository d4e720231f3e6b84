//! The README is a front page: short, a picture made by ikchain near the top, the set-up, how
//! to get the command, and a link per topic; every link in it and in `docs/` leads somewhere.

use std::path::Path;

use crate::util::root;

/// The targets of Markdown links and images `](...)` in `text`, without anchors and URLs.
fn local_links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices("](") {
        let rest = &text[i + 2..];
        let Some(end) = rest.find(')') else { continue };
        let target = rest[..end].split('#').next().unwrap_or("").trim();
        if target.is_empty() || target.contains("://") {
            continue;
        }
        out.push(target.to_string());
    }
    out
}

#[test]
fn the_readme_is_a_front_page() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines: Vec<&str> = readme.lines().collect();
    assert!(lines.len() <= 250, "README.md has {} lines", lines.len());
    // A GIF made by ikchain, committed, within the first 40 lines.
    let gif = lines[..40]
        .iter()
        .find_map(|l| {
            let i = l.find("](")?;
            let t = &l[i + 2..l[i..].find(')')? + i];
            t.ends_with(".gif").then(|| t.to_string())
        })
        .expect("a GIF in the first 40 lines");
    let bytes = std::fs::read(root().join(&gif)).unwrap();
    assert!(bytes.starts_with(b"GIF89a"), "{gif} is no GIF");
    for needle in [
        "    cargo run --release ",
        "    cargo test --release ",
        "cargo install --path .",
        "target/release/ikchain",
        "Move the mouse",
        "Press `H`",
        "ikchain --skeleton examples/plant.toml",
        "ikchain render examples/",
        ".gif",
        "ikchain bench",
        "web/build.sh",
    ] {
        assert!(readme.contains(needle), "README lacks {needle:?}");
    }
    for page in [
        "window",
        "solve",
        "export",
        "skeletons",
        "solvers",
        "watching",
        "web",
        "library",
        "testing",
        "goals",
        "obstacles",
    ] {
        assert!(
            readme.contains(&format!("](docs/{page}.md)")),
            "README links no docs/{page}.md"
        );
    }
}

#[test]
fn every_local_link_in_the_docs_leads_to_a_file() {
    let mut files = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            files.push(p);
        }
    }
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let dir = f.parent().unwrap_or(Path::new("."));
        for target in local_links(&text) {
            assert!(
                dir.join(&target).exists(),
                "{}: link to {target} leads nowhere",
                f.display()
            );
        }
    }
}

/// The window and web tests are ignored, with their reason, exactly when build.rs found their
/// tools missing; under CI they are never ignored (a missing tool fails them instead).
#[test]
#[allow(clippy::assertions_on_constants)] // the constants are what build.rs decided
fn window_and_web_tests_are_ignored_with_a_reason_only_when_they_cannot_run() {
    for (file, cfg) in [
        ("window.rs", "ikchain_window_tests"),
        ("web.rs", "ikchain_web_tests"),
    ] {
        let src = std::fs::read_to_string(root().join("tests/it").join(file)).unwrap();
        let tests = src.matches("#[test]\n").count();
        let ignorable = src
            .matches(&format!(
                "#[test]\n#[cfg_attr(\n    not({cfg}),\n    ignore = \""
            ))
            .count();
        assert!(
            tests > 0 && ignorable == tests,
            "{file}: {ignorable} of {tests} tests say why they are ignored"
        );
    }
    if std::env::var_os("CI").is_some() {
        assert!(
            cfg!(ikchain_window_tests) && cfg!(ikchain_web_tests),
            "under CI nothing is skipped"
        );
    }
    let tool = |t: &str| {
        std::env::var_os("PATH")
            .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(t).is_file()))
    };
    let display = std::env::var("DISPLAY").is_ok_and(|d| !d.is_empty());
    if display && tool("xdotool") && tool("ffmpeg") {
        assert!(
            cfg!(ikchain_window_tests),
            "a display and the tools are here, yet the window tests were built ignored"
        );
    }
}
