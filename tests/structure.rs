//! The repository keeps its shape: the documentation quotes the program as
//! it is, and the library's arrows point down.
//!
//! **Docs**: every `simrun …` command line in README.md and docs/*.md (in
//! code blocks and inline code) names a subcommand that exists, and every
//! `--flag` on it is one that subcommand takes (checked against `simrun SUB
//! --help`).
//!
//! **Floors**: no module of the library names (`crate::…`) a module on a
//! floor above its own, nor a different module on its own floor (the bottom
//! floor's small helpers aside), against the floor order that ARCHITECTURE.md
//! draws on its `Floors, bottom up:` line. Comments and `#[cfg(test)]`
//! sections are not read.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

/// The `simrun` command lines quoted in `text` (code blocks and inline code).
fn command_lines(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_block = false;
    let take = |s: &str, out: &mut Vec<String>| {
        for part in s.split("&&").flat_map(|p| p.split(';')) {
            let part = part.split(" | ").next().unwrap_or("");
            let part = part.split(" #").next().unwrap_or("").trim();
            let part = part.trim_start_matches("$ ");
            for prefix in [
                "./target/release/simrun ",
                "target/release/simrun ",
                "simrun ",
            ] {
                if let Some(rest) = part.strip_prefix(prefix) {
                    out.push(rest.trim().to_string());
                    break;
                }
            }
        }
    };
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
            continue;
        }
        if in_block {
            take(line, &mut out);
            continue;
        }
        // Inline code spans.
        let mut rest = line;
        while let Some(a) = rest.find('`') {
            let after = &rest[a + 1..];
            let Some(b) = after.find('`') else { break };
            take(&after[..b], &mut out);
            rest = &after[b + 1..];
        }
    }
    out
}

/// The subcommand path and the flags of one command line (`run|merge` lists
/// alternatives; a first word ending in `.ron` is `run`).
fn parse(line: &str) -> Vec<(String, Vec<String>)> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let Some(first) = words.first() else {
        return Vec::new();
    };
    let clean = |w: &str| {
        w.trim_matches(|c: char| "[]()`,.;:".contains(c))
            .split('=')
            .next()
            .unwrap_or("")
            .to_string()
    };
    let flags: Vec<String> = words
        .iter()
        .map(|w| clean(w))
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .collect();
    let first = clean(first);
    if first.ends_with(".ron")
        || first
            .chars()
            .all(|c| c.is_uppercase() || c == '_' || c == '.')
    {
        return vec![("run".into(), flags)];
    }
    if first.starts_with("--") {
        // `simrun --help`, `simrun --version`.
        return vec![(String::new(), flags)];
    }
    let mut subs = Vec::new();
    for top in first.split(['|', '/']) {
        if top == "batch" {
            let second = words.get(1).map(|w| clean(w)).unwrap_or_default();
            for s in second
                .split(['|', '/'])
                .filter(|s| !s.is_empty() && !s.starts_with("--"))
            {
                subs.push((format!("batch {s}"), flags.clone()));
            }
            if subs.is_empty() {
                subs.push(("batch".into(), flags.clone()));
            }
        } else {
            subs.push((top.to_string(), flags.clone()));
        }
    }
    subs
}

#[test]
fn every_quoted_simrun_command_line_parses_with_the_current_cli() {
    let mut files = vec![std::path::PathBuf::from("README.md")];
    files.extend(common::files_in(std::path::Path::new("docs")));
    let mut help: BTreeMap<String, String> = BTreeMap::new();
    let mut checked = 0;
    let mut bad = Vec::new();
    for f in files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "md"))
    {
        let text = std::fs::read_to_string(f).unwrap();
        for line in command_lines(&text) {
            for (sub, flags) in parse(&line) {
                let h = help.entry(sub.clone()).or_insert_with(|| {
                    let mut args: Vec<&str> = sub.split_whitespace().collect();
                    args.push("--help");
                    let (code, out, err) = common::simrun(&args);
                    if code == 0 {
                        out
                    } else {
                        format!("<no such subcommand: {err}>")
                    }
                });
                if h.starts_with("<no such subcommand") {
                    bad.push(format!(
                        "{}: `simrun {line}`: no subcommand {sub:?}",
                        f.display()
                    ));
                    continue;
                }
                for fl in &flags {
                    let known = h
                        .split(|c: char| !(c.is_alphanumeric() || c == '-' || c == '_'))
                        .any(|w| w == fl);
                    if !known {
                        bad.push(format!(
                            "{}: `simrun {line}`: {sub:?} has no flag {fl}",
                            f.display()
                        ));
                    }
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 40, "only {checked} command lines found");
    assert!(
        bad.is_empty(),
        "{} bad command lines:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn the_parser_finds_subcommands_and_flags() {
    let lines = command_lines(
        "text `simrun plan --hand H --json OUT` and\n```sh\nsimrun batch run|merge --manifest M --out D  # x\nsimrun scenes/tower.ron --fps 2\n```\n",
    );
    assert_eq!(lines.len(), 3, "{lines:?}");
    let p = parse(&lines[1]);
    assert_eq!(p.len(), 2);
    assert_eq!(p[0].0, "batch run");
    assert_eq!(p[1].0, "batch merge");
    assert_eq!(p[0].1, vec!["--manifest", "--out"]);
    assert_eq!(parse(&lines[2])[0].0, "run");
    // A flag the CLI does not have is caught.
    let (_, out, _) = common::simrun(&["plan", "--help"]);
    assert!(out.contains("--attempts") && !out.contains("--no-such-flag"));
}

/// Module → floor (0 = bottom), from ARCHITECTURE.md.
fn floors() -> BTreeMap<String, usize> {
    let text = std::fs::read_to_string("ARCHITECTURE.md").unwrap();
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("Floors, bottom up:"))
        .expect("ARCHITECTURE.md has a `Floors, bottom up:` line");
    let mut m = BTreeMap::new();
    for (k, floor) in line.split('|').enumerate() {
        for name in floor.split_whitespace() {
            m.insert(name.trim_matches('`').to_string(), k);
        }
    }
    m
}

/// The `crate::NAME` roots named in `code` (comments and test sections cut).
fn crate_roots(code: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in code.lines().enumerate() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + 7..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            // `crate::{a, b}` in a use list.
            if name.is_empty() && after.starts_with('{') {
                let inner = &after[1..after.find('}').unwrap_or(after.len())];
                for part in inner.split(',') {
                    let p: String = part
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !p.is_empty() {
                        out.push((n + 1, p));
                    }
                }
            } else if !name.is_empty() {
                out.push((n + 1, name));
            }
            rest = after;
        }
    }
    out
}

fn rs_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn no_module_imports_from_a_floor_above_its_own() {
    let floors = floors();
    let mut files = Vec::new();
    rs_files(Path::new("src"), &mut files);
    files.sort();
    let mut bad = Vec::new();
    let mut checked = 0;
    for f in &files {
        let rel = f.strip_prefix("src").unwrap();
        let first = rel.iter().next().unwrap().to_string_lossy().to_string();
        if first == "bin" || first == "lib.rs" {
            continue; // the program and the crate root sit above every floor
        }
        let module = first.trim_end_matches(".rs").to_string();
        let Some(&own) = floors.get(&module) else {
            bad.push(format!(
                "{}: module {module} is on no floor of ARCHITECTURE.md",
                f.display()
            ));
            continue;
        };
        let code = std::fs::read_to_string(f).unwrap();
        for (line, root) in crate_roots(&code) {
            if root == module {
                continue;
            }
            let Some(&floor) = floors.get(&root) else {
                bad.push(format!(
                    "{}:{line}: crate::{root} is on no floor",
                    f.display()
                ));
                continue;
            };
            checked += 1;
            if floor > own || (floor == own && own != 0) {
                bad.push(format!(
                    "{}:{line}: {module} (floor {own}) names crate::{root} (floor {floor})",
                    f.display()
                ));
            }
        }
    }
    assert!(checked > 100, "only {checked} crate:: paths read");
    assert!(bad.is_empty(), "arrows up:\n{}", bad.join("\n"));
}

#[test]
fn the_reader_sees_paths_in_use_lists_and_skips_comments_and_tests() {
    let code = "use crate::{geom, model::Hand};\n// crate::batch\nlet x = crate::scene::run();\n#[cfg(test)]\nuse crate::batch;\n";
    let r: Vec<String> = crate_roots(code).into_iter().map(|x| x.1).collect();
    assert_eq!(r, ["geom", "model", "scene"]);
    let f = floors();
    assert!(f["convex"] < f["mechanics"] && f["mechanics"] < f["model"]);
    assert!(f["scene"] < f["batch"] && f["error"] == 0);
}
