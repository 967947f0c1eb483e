//! The documentation's citations resolve inside the repository: every
//! `MODEL.md N.M` cited in the code (`src/`, `shaders/`, `tests/`), the case files
//! (`cases/`) and the top-level documents (README, VALIDATION, BENCHMARKS) names a
//! numbered heading of `docs/MODEL.md`, and every `DESIGN.md "Name"` (or
//! ``DESIGN.md `text` ``) names a heading (or text) of `docs/DESIGN.md`.
//!
//! Compared against: the headings of the two files as they are in the
//! repository. There is no tolerance: a citation either resolves or it does not.
//! The test fails, listing every citation that does not resolve with its file and
//! line, when a cited heading is removed or renumbered, or when code cites a
//! section that was never written.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every file under `dir` (recursively) whose extension is in `exts`.
fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            files(&p, exts, out);
        } else if p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| exts.contains(&e))
        {
            out.push(p);
        }
    }
}

/// The files whose citations are checked.
fn sources() -> Vec<PathBuf> {
    let r = root();
    let mut out = Vec::new();
    for (dir, exts) in [
        ("src", &["rs"][..]),
        ("shaders", &["wgsl"][..]),
        ("tests", &["rs", "json"][..]),
        ("cases", &["json"][..]),
    ] {
        files(&r.join(dir), exts, &mut out);
    }
    for doc in ["README.md", "VALIDATION.md", "BENCHMARKS.md"] {
        out.push(r.join(doc));
    }
    out
}

/// A heading's text without its `#` marks, or `None` for other lines.
fn heading(line: &str) -> Option<&str> {
    let t = line.trim_start();
    t.starts_with('#').then(|| t.trim_start_matches('#').trim())
}

/// The section numbers of a file's numbered headings: the first word of the
/// heading with a trailing '.' removed, when it starts with a digit
/// (`## 3a. Kernel-gradient correction` gives "3a", `### 5.3 Yield` gives "5.3").
fn section_numbers(text: &str) -> BTreeSet<String> {
    text.lines()
        .filter_map(heading)
        .filter_map(|h| h.split_whitespace().next())
        .map(|w| w.trim_end_matches('.').to_string())
        .filter(|w| w.starts_with(|c: char| c.is_ascii_digit()))
        .collect()
}

/// Skip whitespace, and the comment markers that continue a line-wrapped comment
/// (`//!`, `///`, `//`), from `s`.
fn skip_gap(s: &str) -> &str {
    let mut s = s;
    loop {
        let t = s.trim_start();
        let crossed_line = s[..s.len() - t.len()].contains('\n');
        if crossed_line {
            if let Some(rest) = t.strip_prefix("//") {
                s = rest.trim_start_matches(['!', '/']);
                continue;
            }
        }
        return t;
    }
}

/// A section number at the start of `s` (`5`, `3a`, `10.2`, `5.4.1`), and the rest.
fn section_at(s: &str) -> Option<(&str, &str)> {
    let b = s.as_bytes();
    let mut k = 0;
    while k < b.len() && b[k].is_ascii_digit() {
        k += 1;
    }
    if k == 0 {
        return None;
    }
    if k < b.len()
        && b[k].is_ascii_lowercase()
        && !b.get(k + 1).is_some_and(u8::is_ascii_alphabetic)
    {
        k += 1;
    }
    while k + 1 < b.len() && b[k] == b'.' && b[k + 1].is_ascii_digit() {
        k += 1;
        while k < b.len() && b[k].is_ascii_digit() {
            k += 1;
        }
    }
    Some((&s[..k], &s[k..]))
}

/// The section numbers cited right after one `MODEL.md`: a list such as
/// `5.3-5.5`, `8, 11`, `1, 3, 3a, 4` or `10.1 and 10.2` (a range gives both of its
/// ends), optionally after "section(s)" or "§". Empty for a bare `MODEL.md`.
fn cited_sections(after: &str) -> Vec<String> {
    let mut s = skip_gap(after.strip_prefix('`').unwrap_or(after));
    for word in ["sections ", "section ", "§"] {
        if let Some(rest) = s.strip_prefix(word) {
            s = skip_gap(rest);
        }
    }
    let mut out = Vec::new();
    while let Some((num, rest)) = section_at(s) {
        out.push(num.to_string());
        let next = ["-", "–", ", ", " and "]
            .iter()
            .find_map(|sep| rest.strip_prefix(sep));
        match next {
            Some(r) if section_at(skip_gap(r)).is_some() => s = skip_gap(r),
            _ => break,
        }
    }
    out
}

/// (line number, text after the marker) of every occurrence of `marker` in `text`.
fn occurrences<'a>(text: &'a str, marker: &str) -> Vec<(usize, &'a str)> {
    text.match_indices(marker)
        .map(|(k, _)| {
            (
                text[..k].matches('\n').count() + 1,
                &text[k + marker.len()..],
            )
        })
        .collect()
}

/// What a `DESIGN.md` citation names: a quoted heading name or a backticked text.
enum DesignRef {
    Heading(String),
    Text(String),
}

fn design_ref(after: &str) -> Option<DesignRef> {
    let s = after.strip_prefix('`').unwrap_or(after);
    let s = s.strip_prefix("'s").unwrap_or(s);
    let s = skip_gap(s);
    let quoted = |open: char, close: char| {
        s.strip_prefix(open)
            .and_then(|r| r.find(close).map(|e| r[..e].to_string()))
    };
    if let Some(name) = quoted('"', '"') {
        return Some(DesignRef::Heading(name));
    }
    quoted('`', '`').map(DesignRef::Text)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("reading {}: {e}", p.display()))
}

/// The citation parser itself, on the forms the code uses.
#[test]
fn citation_forms_parse() {
    let cases: [(&str, &[&str]); 10] = [
        (" 5.3-5.5), and", &["5.3", "5.5"]),
        (" 8, 11) and the end time", &["8", "11"]),
        (" 1, 3, 3a, 4).", &["1", "3", "3a", "4"]),
        (" 3a), with the guard", &["3a"]),
        (" 5.6.", &["5.6"]),
        (" 13: at 0.01 /s", &["13"]),
        ("\n//! 10.2): the nearest", &["10.2"]),
        ("\n/// 5.2). At 1e-6", &["5.2"]),
        (" (shared with the project)", &[]),
        (" section 10.1 and 10.2", &["10.1", "10.2"]),
    ];
    for (text, want) in cases {
        assert_eq!(cited_sections(text), want, "parsing {text:?}");
    }
    let nums = section_numbers("# T\n## 0. A\n## 3a. B\n### 5.4.1 C\n#### Notes\ntext 7.\n");
    let want: BTreeSet<String> = ["0", "3a", "5.4.1"].iter().map(|s| s.to_string()).collect();
    assert_eq!(nums, want);
}

/// Every `MODEL.md N.M` cited names a numbered heading of docs/MODEL.md, and
/// every `DESIGN.md "Name"` a heading of docs/DESIGN.md that starts with Name
/// (``DESIGN.md `text` ``: text that docs/DESIGN.md contains).
#[test]
fn every_cited_section_exists() {
    let model = read(&root().join("docs/MODEL.md"));
    let design = read(&root().join("docs/DESIGN.md"));
    let sections = section_numbers(&model);
    let design_headings: Vec<&str> = design.lines().filter_map(heading).collect();
    let mut missing = Vec::new();
    let (mut model_cites, mut design_cites) = (0, 0);
    // This file quotes the citation forms themselves.
    let this = root().join("tests/docs.rs");
    for path in sources().into_iter().filter(|p| *p != this) {
        let text = read(&path);
        let name = path
            .strip_prefix(root())
            .unwrap_or(&path)
            .display()
            .to_string();
        for (line, after) in occurrences(&text, "MODEL.md") {
            for sec in cited_sections(after) {
                model_cites += 1;
                if !sections.contains(&sec) {
                    missing.push(format!("{name}:{line}: MODEL.md {sec}"));
                }
            }
        }
        for (line, after) in occurrences(&text, "DESIGN.md") {
            match design_ref(after) {
                Some(DesignRef::Heading(h)) => {
                    design_cites += 1;
                    if !design_headings.iter().any(|d| d.starts_with(h.as_str())) {
                        missing.push(format!(
                            "{name}:{line}: DESIGN.md \"{h}\" (no such heading)"
                        ));
                    }
                }
                Some(DesignRef::Text(t)) => {
                    design_cites += 1;
                    if !design.contains(t.as_str()) {
                        missing.push(format!("{name}:{line}: DESIGN.md `{t}` (not in the file)"));
                    }
                }
                None => {}
            }
        }
    }
    println!(
        "{model_cites} MODEL.md section citations, {design_cites} DESIGN.md name citations, \
         {} MODEL.md headings numbered",
        sections.len()
    );
    // The scan found the code's citations (a broken scan must not pass vacuously).
    assert!(
        model_cites > 100 && design_cites >= 5,
        "{model_cites} / {design_cites}"
    );
    assert!(
        missing.is_empty(),
        "citations that do not resolve in docs/:\n{}",
        missing.join("\n")
    );
}
