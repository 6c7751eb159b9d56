//! End-to-end tests of the `fibersweep` binary: what a person running one fiber sees.

use std::process::Command;

fn fibersweep(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fibersweep")).args(args).output().expect("fibersweep runs")
}

#[test]
fn one_fiber_json_has_the_documented_fields() {
    let out = fibersweep(&["one", "--n-beads", "15", "--k1", "0.1", "--k2", "0.1", "--k-bend", "10", "--c0", "0.2", "--flow", "simple", "--periods", "1", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let lambda: Vec<f64> = v["lambda_xz"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let t_cross: Vec<f64> = v["t_cross"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(lambda.len(), 3, "start plus two crossings for one rotation");
    assert_eq!(t_cross.len(), lambda.len());
    // The start: tan λxz = C0·ar_e with the rigid chain's ar_e, computed here by hand:
    // S₂ = 1.2²·15·224/12, B = 3S₂/(3S₂ + 15), ar_e = √((1+B)/(1−B)).
    let s2: f64 = 1.44 * 15.0 * 224.0 / 12.0;
    let b = 3.0 * s2 / (3.0 * s2 + 15.0);
    let ar_e = ((1.0 + b) / (1.0 - b)).sqrt();
    assert!((lambda[0] - (0.2 * ar_e).atan().to_degrees()).abs() < 1e-9, "{}", lambda[0]);
    assert_eq!(t_cross[0], 0.0);
    // The apparent orbit constant of the start is C0 itself.
    assert!((v["c_apparent"][0].as_f64().unwrap() - 0.2).abs() < 1e-12);
    let period = v["period_mean"].as_f64().unwrap();
    assert!((period - (t_cross[2] - t_cross[0])).abs() < 1e-9);
    assert!(v["t_end"].as_f64().unwrap() >= t_cross[2]);
    assert!(v["steps"].as_u64().unwrap() > 1000);
    assert_eq!(v["status"], "ok");
}

#[test]
fn one_fiber_table_lists_crossings_and_summary() {
    let out = fibersweep(&["one", "--k-bend", "50", "--c0", "inf", "--periods", "1"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("λxz"), "{text}");
    assert!(text.contains("rotations: 1"), "{text}");
    // Three crossings: rows numbered 0, 1, 2; in the XY plane every λxz is 90°.
    let rows: Vec<&str> = text.lines().filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit())).collect();
    assert_eq!(rows.len(), 3, "{text}");
    for r in rows {
        assert!(r.contains("90.0000"), "{r}");
    }
}

#[test]
fn bad_parameters_are_named_before_any_step() {
    for (args, key) in [
        (vec!["one", "--n-beads", "1", "--k-bend", "10", "--c0", "0.2"], "n_beads"),
        (vec!["one", "--k-bend", "-3", "--c0", "0.2"], "k_bend"),
        (vec!["one", "--k-bend", "10", "--c0", "-0.5"], "c0"),
        (vec!["one", "--k-bend", "10", "--c0", "0.2", "--dt", "0"], "dt"),
    ] {
        let out = fibersweep(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("`{key}`")) && err.contains("expected"), "{args:?}: {err}");
    }
}

#[test]
fn a_failed_run_reports_its_step_and_time() {
    let out = fibersweep(&["one", "--k-bend", "100000", "--c0", "0.5", "--dt", "0.01", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "failed");
    let msg = v["error"].as_str().unwrap();
    assert!(msg.contains("step ") && msg.contains("t = ") && msg.contains("unstable"), "{msg}");
}
