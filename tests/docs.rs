//! The documentation quotes the program as it is: every `simrun …` command
//! line in README.md and docs/*.md (in code blocks and inline code) names a
//! subcommand that exists, and every `--flag` on it is one that subcommand
//! takes (checked against `simrun SUB --help`).

mod common;

use std::collections::BTreeMap;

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
