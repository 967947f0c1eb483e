//! The reproduction index `docs/THESIS.md` stays true to the repository: every
//! command it lists is a `rocksph` subcommand that exists, with options that the
//! subcommand accepts; every case file it names under `cases/` exists; every row
//! has one of the allowed statuses; and every VALIDATION.md section it cites is a
//! heading of VALIDATION.md.
//!
//! Compared against: the built binary's own `--help` for each subcommand (the CLI
//! as clap defines it, so a renamed or removed subcommand or option fails here),
//! the files under `cases/`, and the headings of `VALIDATION.md`. There is no
//! tolerance: each reference either resolves or it does not. The test lists every
//! failure with its row.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rocksph");

/// The fixed header of every index table (documented at the top of the file).
const HEADER: &str =
    "| thesis | shows | command | rocksph | thesis value | difference | status | validation |";

const STATUSES: [&str; 5] = [
    "reproduced",
    "differs",
    "not yet run",
    "not reproducible from the extract",
    "no command yet",
];

/// Subcommands that take a subcommand of their own.
const NESTED: [&str; 1] = ["study"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("reading {rel}: {e}"))
}

/// One table row of the index: its line number and its eight cells.
struct Row {
    line: usize,
    cells: Vec<String>,
}

/// The cells of a markdown table line (without the outer pipes).
fn cells(line: &str) -> Vec<String> {
    let t = line.trim();
    let t = t.strip_prefix('|').unwrap_or(t);
    let t = t.strip_suffix('|').unwrap_or(t);
    t.split('|').map(|c| c.trim().to_string()).collect()
}

/// Every row of every table that starts with the fixed header.
fn rows(text: &str) -> Vec<Row> {
    let mut out = Vec::new();
    let mut in_table = false;
    let mut skip_separator = false;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t == HEADER {
            in_table = true;
            skip_separator = true;
            continue;
        }
        if !in_table {
            continue;
        }
        if !t.starts_with('|') {
            in_table = false;
            continue;
        }
        if skip_separator {
            skip_separator = false;
            continue;
        }
        out.push(Row {
            line: i + 1,
            cells: cells(t),
        });
    }
    out
}

/// The backticked spans of a cell.
fn code_spans(cell: &str) -> Vec<String> {
    cell.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, s)| s.to_string())
        .collect()
}

/// The double-quoted section names of a cell.
fn quoted(cell: &str) -> Vec<String> {
    cell.split('"')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, s)| s.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect()
}

/// The text of every markdown heading of a document.
fn headings(text: &str) -> BTreeSet<String> {
    text.lines()
        .filter_map(|l| {
            let t = l.trim_start();
            let rest = t.trim_start_matches('#');
            (t.starts_with('#') && rest.starts_with(' ')).then(|| rest.trim().to_string())
        })
        .collect()
}

/// `rocksph <path...> --help`: `Some(help text)` when the subcommand exists.
fn help(path: &[String]) -> Option<String> {
    let out = Command::new(BIN)
        .args(path)
        .arg("--help")
        .output()
        .expect("running rocksph --help");
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Whether `help` lists the option `opt` (e.g. `--rates`) as an option.
fn lists_option(help: &str, opt: &str) -> bool {
    help.split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']')
        .any(|w| w == opt || w.split('=').next() == Some(opt))
}

#[test]
fn the_reproduction_index_names_existing_commands_cases_statuses_and_sections() {
    let index = read("docs/THESIS.md");
    let validation = headings(&read("VALIDATION.md"));
    let rows = rows(&index);
    assert!(
        rows.len() >= 20,
        "docs/THESIS.md: expected the index tables (header `{HEADER}`), found {} rows",
        rows.len()
    );

    let mut errors = Vec::new();
    let mut helps: BTreeMap<Vec<String>, Option<String>> = BTreeMap::new();
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for row in &rows {
        let at = format!("docs/THESIS.md:{}", row.line);
        if row.cells.len() != 8 {
            errors.push(format!("{at}: {} cells, expected 8", row.cells.len()));
            continue;
        }
        let (command, rocksph, status, cited) =
            (&row.cells[2], &row.cells[3], &row.cells[6], &row.cells[7]);

        match STATUSES.iter().find(|s| *s == status) {
            Some(s) => *counts.entry(s).or_default() += 1,
            None => errors.push(format!(
                "{at}: status `{status}` is not one of {STATUSES:?}"
            )),
        }

        let commands: Vec<String> = code_spans(command)
            .into_iter()
            .filter(|c| c.starts_with("rocksph"))
            .collect();
        if status == "no command yet" {
            if !commands.is_empty() {
                errors.push(format!("{at}: `no command yet` but lists {commands:?}"));
            }
        } else if commands.is_empty() {
            errors.push(format!("{at}: status `{status}` needs a rocksph command"));
        }
        if status == "not yet run" && !rocksph.contains("not yet run") {
            errors.push(format!(
                "{at}: `not yet run` but the rocksph column records a result"
            ));
        }

        // Every rocksph command of the row is checked, in whichever cell it stands.
        let all: Vec<String> = row
            .cells
            .iter()
            .flat_map(|c| code_spans(c))
            .filter(|c| c.starts_with("rocksph"))
            .collect();
        for cmd in &all {
            let words: Vec<String> = cmd.split_whitespace().map(str::to_string).collect();
            let depth = if words.get(1).is_some_and(|w| NESTED.contains(&w.as_str())) {
                3
            } else {
                2
            };
            if words.len() < depth {
                errors.push(format!("{at}: `{cmd}` names no subcommand"));
                continue;
            }
            let path = words[1..depth].to_vec();
            let text = helps.entry(path.clone()).or_insert_with(|| help(&path));
            let Some(text) = text else {
                errors.push(format!(
                    "{at}: `rocksph {}` is not a subcommand",
                    path.join(" ")
                ));
                continue;
            };
            for w in &words[depth..] {
                let w = w.trim_matches('\'');
                if w.starts_with("--") {
                    let opt = w.split('=').next().unwrap_or(w);
                    if !lists_option(text, opt) {
                        errors.push(format!(
                            "{at}: `rocksph {}` has no option {opt}",
                            path.join(" ")
                        ));
                    }
                }
                if w.starts_with("cases/") && !root().join(w).is_file() {
                    errors.push(format!("{at}: case file {w} does not exist"));
                }
            }
        }

        let sections = quoted(cited);
        if sections.is_empty() && cited != "—" {
            errors.push(format!(
                "{at}: validation column `{cited}` is neither sections nor —"
            ));
        }
        if matches!(status.as_str(), "reproduced" | "differs") && sections.is_empty() {
            errors.push(format!(
                "{at}: `{status}` must cite the VALIDATION.md section of its figure"
            ));
        }
        for s in sections {
            if !validation.contains(&s) {
                errors.push(format!("{at}: VALIDATION.md has no heading \"{s}\""));
            }
        }
    }

    // The sections named in the provisional note (the block quote at the top).
    let note: Vec<&str> = index
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix('>'))
        .collect();
    for s in quoted(&note.join(" ")) {
        if !validation.contains(&s) {
            errors.push(format!(
                "docs/THESIS.md (preamble): VALIDATION.md has no heading \"{s}\""
            ));
        }
    }

    println!("{} rows: {counts:?}", rows.len());
    assert!(errors.is_empty(), "docs/THESIS.md:\n{}", errors.join("\n"));
}

/// The parser and the option check are not vacuous: a made-up subcommand and a
/// made-up option are refused, and a real one is accepted.
#[test]
fn the_checks_refuse_what_does_not_exist() {
    assert!(help(&["no-such-subcommand".to_string()]).is_none());
    let sweep = help(&["sweep".to_string()]).expect("rocksph sweep exists");
    assert!(lists_option(&sweep, "--rates"));
    assert!(!lists_option(&sweep, "--no-such-option"));
    let table = format!("{HEADER}\n|---|\n| a | b | c | d | e | f | g | h |\n\nafter\n");
    let parsed = rows(&table);
    assert_eq!(parsed.len(), 1);
    assert_eq!(parsed[0].cells.len(), 8);
    assert_eq!(quoted(r#""One"; "Two""#), vec!["One", "Two"]);
}
