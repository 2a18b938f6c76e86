//! Arrows point down: no module of the library names (`crate::…`) a module
//! on a floor above its own, nor a different module on its own floor (the
//! bottom floor's small helpers aside), against the floor order that
//! ARCHITECTURE.md draws on its `Floors, bottom up:` line. Comments and
//! `#[cfg(test)]` sections are not read.

use std::collections::BTreeMap;
use std::path::Path;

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
