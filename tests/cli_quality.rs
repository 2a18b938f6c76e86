//! `simrun quality`: the interface, and every bad-input case (one clear error
//! line, exit 2, no panic).

mod common;

use std::process::Output;

fn run(args: &[&str], stdin: &str) -> Output {
    common::simrun_with_stdin(args, stdin)
}

fn quality(stdin: &str) -> Output {
    run(&["quality", "-"], stdin)
}

fn json_out(o: &Output) -> serde_json::Value {
    assert_eq!(
        o.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn shipped_examples_give_known_verdicts() {
    let cases = [
        ("tests/data/tetra_pf.json", true),
        ("tests/data/antipodal_pf.json", false),
        ("tests/data/antipodal_sfce.json", true),
        ("tests/data/cube7_fpc.json", true),
    ];
    for (file, fc) in cases {
        let v = json_out(&run(&["quality", file], ""));
        assert_eq!(v["force_closure"], fc, "{file}");
        assert_eq!(v["epsilon"].as_f64().unwrap() > 0.0, fc, "{file}");
        for k in ["volume", "rank", "n_wrenches", "torque_scale_used"] {
            assert!(v[k].is_number(), "{file}: {k}");
        }
    }
    let v = json_out(&run(&["quality", "tests/data/tetra_pf.json"], ""));
    assert_eq!(v["n_wrenches"], 32);
    assert_eq!(v["rank"], 6);
    assert!(
        (v["torque_scale_used"].as_f64().unwrap() - 2.0).abs() < 1e-12,
        "max_radius = |p|"
    );
}

#[test]
fn defaults_and_schema() {
    let v = json_out(&quality(r#"{"contacts":[{"p":[1,0,0],"n":[-1,0,0]}]}"#));
    assert_eq!(v["n_wrenches"], 8); // PF, 8 edges by default
    assert_eq!(v["model"], "PF");
    assert_eq!(v["force_closure"], false);
    assert_eq!(v["epsilon"], 0.0);
    // Empty and degenerate contact sets are results, not errors.
    let v = json_out(&quality(r#"{"contacts":[]}"#));
    assert_eq!(v["force_closure"], false);
    assert_eq!(v["n_wrenches"], 0);
    let v = json_out(&quality(
        r#"{"contacts":[{"p":[0,0,0],"n":[0,0,1]},{"p":[0,0,0],"n":[0,0,1]}], "torque_scale": 2.5}"#,
    ));
    assert_eq!(v["epsilon"], 0.0);
    assert_eq!(v["torque_scale_used"], 2.5);
    // Per-contact μ overrides the global one; SFCE counts 2KQ − K + 2 edges.
    let v = json_out(&quality(
        r#"{"contacts":[{"p":[1,0,0],"n":[-1,0,0],"mu":0.1}],"model":"SFCE","cone_edges":5,"Q":3}"#,
    ));
    assert_eq!(v["n_wrenches"], 2 * 5 * 3 - 5 + 2);
}

#[test]
fn bad_input_is_one_clear_line_and_exit_2() {
    let cases: &[(&str, &str)] = &[
        (
            "{\"contacts\": [\n  {\"p\": [1,0,0], \"n\": [0,0,1]},\n  oops\n]}",
            "line 3, column",
        ),
        (
            r#"{"contacts":[{"p":[1,0,"x"],"n":[0,0,1]}]}"#,
            "contacts[0].p[2]",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,0]}]}"#,
            "contacts[0].n",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1],"t":[0,0,5]}]}"#,
            "parallel",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1]}],"cone_edges":2}"#,
            "cone_edges",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1]}],"cone_edges":1001}"#,
            "cone_edges",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1]}],"cone_edges":4.5}"#,
            "integer",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1]}],"mu":-0.1}"#,
            "mu",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1],"mu":-1}]}"#,
            "contacts[0].mu",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1]}],"model":"XYZ"}"#,
            "unknown contact model",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1]}],"torque_scale":"huge"}"#,
            "torque_scale",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1]}],"torque_scale":-1}"#,
            "torque_scale",
        ),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1]}],"center":[0,0]}"#,
            "center",
        ),
        (r#"{"contacts":[{"p":[1e999,0,0],"n":[0,0,1]}]}"#, "line 1"),
        (r#"{"contacts":[{"p":[NaN,0,0],"n":[0,0,1]}]}"#, "line 1"),
        (r#"{"contacts":{}}"#, "contacts"),
        (r#"[1,2]"#, "top level"),
        (r#"{}"#, "contacts"),
        (r#"{"contacts":[{"p":[1,0,0]}]}"#, "missing field \"n\""),
        (
            r#"{"contacts":[{"p":[1,0,0],"n":[0,0,1],"q":1}]}"#,
            "contacts[0].q",
        ),
        ("", "line 1"),
    ];
    for (input, needle) in cases {
        let o = quality(input);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "input {input:?}: stderr {err}");
        assert!(o.stdout.is_empty(), "input {input:?}");
        assert!(
            err.contains(needle),
            "input {input:?}: stderr {err:?} lacks {needle:?}"
        );
        assert!(err.contains("<stdin>"), "error names the input: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn absurd_sizes_are_refused() {
    // 12,501 contacts × 8 edges > 100,000 wrenches.
    let c = r#"{"p":[1,0,0],"n":[-1,0,0]}"#;
    let big = format!("{{\"contacts\":[{}]}}", vec![c; 12_501].join(","));
    let o = quality(&big);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("exceeds the limit"));
    let o = run(&["quality", "/nonexistent/contacts.json"], "");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/contacts.json"));
}

#[test]
fn unknown_keys_warn_but_do_not_fail() {
    let o = quality(r#"{"contacts":[], "name":"x"}"#);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown key \"name\""));
}
