//! Property tests standing in for fuzzing (cargo-fuzz needs a nightly
//! toolchain, which this project's machines do not have): every reader of
//! outside input — the contacts JSON, hand RON, scene RON, STL/OBJ/COLLADA meshes,
//! URDF and MJCF — gets a saved seed corpus (`tests/fuzz_corpus/<target>/`) and a fixed
//! number of seeded mutations of each seed (byte flips, deletions,
//! duplications, splices of hostile tokens such as `NaN`, `1e308`, `-0`, `)`).
//! Asserted for every input: no panic, and a refusal names the input (its file
//! name, or a place in the text for the in-memory contacts reader). The counts
//! run are printed (`fuzz: TARGET: N inputs, A accepted, R refused`).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use grasplab::util::SplitMix64;

/// Mutations per seed file (deterministic: same inputs on every run).
const PER_SEED: usize = 2500;

const TOKENS: &[&str] = &[
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0",
    "-1",
    "4294967296",
    "99999999999",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ":",
    "\"",
    "<",
    ">",
    "/>",
    "</",
    "=",
    "\n",
    "#",
    "//",
    "Some(",
    "None",
    "true",
    "null",
    "\u{0}",
    "\u{ffff}",
    "é",
    "package://",
    "../",
];

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new("tests/fuzz_corpus").join(target);
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    assert!(!v.is_empty(), "{}: empty corpus", dir.display());
    v
}

fn mutate(rng: &mut SplitMix64, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    let rounds = 1 + (rng.next_u64() % 4) as usize;
    for _ in 0..rounds {
        let at = if b.is_empty() {
            0
        } else {
            (rng.next_u64() % b.len() as u64) as usize
        };
        match rng.next_u64() % 6 {
            0 if !b.is_empty() => b[at] ^= 1 << (rng.next_u64() % 8),
            1 if !b.is_empty() => {
                let n = (1 + rng.next_u64() % 16).min((b.len() - at) as u64) as usize;
                b.drain(at..at + n);
            }
            2 if !b.is_empty() => {
                let n = (1 + rng.next_u64() % 32).min((b.len() - at) as u64) as usize;
                let chunk = b[at..at + n].to_vec();
                let to = (rng.next_u64() % b.len() as u64) as usize;
                b.splice(to..to, chunk);
            }
            3 => b.truncate(at),
            _ => {
                // Replace a number-like or word-like run with a hostile token.
                let t = TOKENS[(rng.next_u64() % TOKENS.len() as u64) as usize].as_bytes();
                let end = (at..b.len())
                    .find(|&i| !(b[i].is_ascii_alphanumeric() || b[i] == b'.' || b[i] == b'-'))
                    .unwrap_or(b.len())
                    .max(at);
                b.splice(at..end, t.iter().copied());
            }
        }
    }
    b
}

/// Runs `read` on every seed and its mutations; `read` returns Err(message)
/// for a refusal. Panics fail the test with the input that caused them.
fn fuzz(target: &str, seed: u64, read: Reader, named: &dyn Fn(&Path, &str) -> bool) {
    let dir = std::env::temp_dir().join(format!("grasplab-fuzz-{target}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = SplitMix64::new(seed);
    let (mut n, mut ok, mut refused) = (0, 0, 0);
    for (name, bytes) in corpus(target) {
        for k in 0..=PER_SEED {
            let input = if k == 0 {
                bytes.clone()
            } else {
                mutate(&mut rng, &bytes)
            };
            let p: PathBuf = dir.join(format!("in{k}_{name}"));
            std::fs::write(&p, &input).unwrap();
            let r = catch_unwind(AssertUnwindSafe(|| read(&p, &input)));
            n += 1;
            let accepted = matches!(r, Ok(Ok(())));
            match r {
                Err(_) => {
                    let keep = dir.join(format!("crash_{name}"));
                    std::fs::write(&keep, &input).unwrap();
                    panic!(
                        "{target}: a panic on a mutation of {name} (kept as {})",
                        keep.display()
                    );
                }
                Ok(Ok(())) => ok += 1,
                Ok(Err(msg)) => {
                    refused += 1;
                    assert!(
                        named(&p, &msg),
                        "{target}: the refusal does not name the input: {msg:?}"
                    );
                    assert!(!msg.contains('\n'), "{target}: one line: {msg:?}");
                }
            }
            if k == 0 {
                assert!(accepted, "{target}: seed {name} must be accepted");
            }
        }
    }
    println!("fuzz: {target}: {n} inputs, {ok} accepted, {refused} refused");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A reader under test: `Err(message)` is a refusal.
type Reader<'a> = &'a dyn Fn(&Path, &[u8]) -> Result<(), String>;

fn names_file(p: &Path, msg: &str) -> bool {
    msg.contains(&p.display().to_string())
}

#[test]
fn contacts_json_reader() {
    use grasplab::mechanics::json::parse_quality_request;
    use grasplab::mechanics::{evaluate, QualityOptions, WrenchSpace};
    fuzz(
        "contacts",
        1,
        &|_, bytes| {
            let text = String::from_utf8_lossy(bytes);
            let req = parse_quality_request(&text).map_err(|e| e.to_string())?;
            let ws = WrenchSpace::new(&req.contacts, req.spec, req.center, req.torque_scale, None)
                .map_err(|(i, e)| format!("contacts[{i}]: {e}"))?;
            let opts = QualityOptions {
                volume: req.volume && ws.points().len() <= 200,
                ..Default::default()
            };
            evaluate(&ws, opts).map_err(|e| format!("quality: {e}"))?;
            Ok(())
        },
        // In memory there is no file: the refusal names the place in the text.
        &|_, msg| msg.contains("line ") || msg.contains('[') || msg.contains(':'),
    );
}

#[test]
fn hand_ron_reader() {
    fuzz(
        "hand",
        2,
        &|p, _| {
            grasplab::model::Hand::load(p, None)
                .map(|_| ())
                .map_err(|e| e.to_string())
        },
        &names_file,
    );
}

#[test]
fn scene_ron_reader() {
    fuzz(
        "scene",
        3,
        &|p, _| {
            grasplab::scene::Scene::load(p)
                .map(|_| ())
                .map_err(|e| e.to_string())
        },
        &names_file,
    );
}

#[test]
fn stl_obj_and_collada_readers() {
    fuzz(
        "mesh",
        4,
        &|p, _| {
            // The extension picks the reader: keep it past the mutation.
            grasplab::model::TriMesh::load(p, 1.0)
                .map(|_| ())
                .map_err(|e| e.to_string())
        },
        &names_file,
    );
}

#[test]
fn urdf_reader() {
    fuzz(
        "urdf",
        5,
        &|p, _| {
            grasplab::model::Hand::load(p, None)
                .map(|_| ())
                .map_err(|e| e.to_string())
        },
        &names_file,
    );
}

#[test]
fn mjcf_reader() {
    fuzz(
        "mjcf",
        6,
        &|p, _| {
            grasplab::model::Hand::load(p, None)
                .map(|_| ())
                .map_err(|e| e.to_string())
        },
        &names_file,
    );
}
