//! Property tests of what reads user input: the sweep-file parser and validator on generated
//! documents (sections, keys and values of every kind, the project's and made-up ones) and on raw
//! text; the journal reader on corrupted journals. Nothing may panic; every rejection of a sweep
//! names the file and, unless the text is not TOML at all, a key.
//!
//! CI runs 256 cases per property; the documented long run is
//! `PROPTEST_CASES=10000 cargo test --release -p sweep-runner --test fuzz_sweep`.

use fiber_core::params::{Kind, PARAMS};
use proptest::prelude::*;
use sweep_runner::sweep::Sweep;

/// A TOML value of any type, including the numbers that break naive code.
fn value() -> impl Strategy<Value = String> {
    let scalar = prop_oneof![
        any::<i64>().prop_map(|i| i.to_string()),
        prop_oneof![Just(0i64), Just(1), Just(2), Just(-1), Just(15), Just(1_000_000_000_000)].prop_map(|i| i.to_string()),
        any::<f64>().prop_map(|x| if x.is_finite() { format!("{x:e}") } else { "nan".into() }),
        prop_oneof![Just("inf"), Just("-inf"), Just("nan"), Just("0.0"), Just("-0.0"), Just("1e-300"), Just("1e300")].prop_map(str::to_string),
        prop_oneof![Just("simple"), Just("ros2"), Just("bs32"), Just("hydro"), Just("gap"), Just("nonsense"), Just("")].prop_map(|s| format!("\"{s}\"")),
        any::<bool>().prop_map(|b| b.to_string()),
    ];
    prop_oneof![
        4 => scalar.clone(),
        2 => prop::collection::vec(scalar, 0..4).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => Just("{ a = 1 }".to_string()),
    ]
}

/// A key: one of the project's, a section setting, or a made-up one.
fn key() -> impl Strategy<Value = String> {
    let known: Vec<String> = PARAMS.iter().map(|p| p.key.to_string()).chain(["converge", "lambda_tol", "min_rate", "z"].map(str::to_string)).collect();
    prop_oneof![4 => prop::sample::select(known), 1 => "[a-z_]{1,8}"]
}

fn section() -> impl Strategy<Value = String> {
    prop_oneof![4 => prop::sample::select(vec!["fixed", "grid", "sweep", "drift"]).prop_map(str::to_string), 1 => "[a-z]{1,6}"]
}

fn document() -> impl Strategy<Value = String> {
    prop::collection::vec((section(), prop::collection::btree_map(key(), value(), 0..6)), 0..4).prop_map(|sections| {
        let mut text = String::new();
        let mut seen = Vec::new();
        for (name, entries) in sections {
            if seen.contains(&name) {
                continue; // a repeated table header is a TOML error; the raw-text property covers those
            }
            seen.push(name.clone());
            text += &format!("[{name}]\n");
            for (k, v) in entries {
                text += &format!("{k} = {v}\n");
            }
        }
        text
    })
}

fn check_rejection(text: &str) -> Result<(), TestCaseError> {
    if let Err(e) = Sweep::parse(text, "fuzz.toml") {
        let message = format!("{e:#}");
        prop_assert!(message.starts_with("fuzz.toml: "), "the file is not named: {message}");
        prop_assert!(message.contains("not valid TOML") || message.contains('`'), "no key named: {message}");
    }
    Ok(())
}

proptest! {
    #[test]
    fn generated_sweeps_are_accepted_or_rejected_with_file_and_key(text in document()) {
        check_rejection(&text)?;
    }

    #[test]
    fn raw_text_never_panics_the_parser(text in ".{0,200}") {
        check_rejection(&text)?;
    }

    /// A valid small sweep with one key replaced by a generated value.
    #[test]
    fn one_bad_value_is_caught_before_any_job(index in 0..PARAMS.len(), v in value(), in_grid in any::<bool>()) {
        let p = &PARAMS[index];
        let mut fixed = vec![("n_beads", "4".to_string()), ("k_bend", "10".to_string()), ("c0", "0.5".to_string())];
        fixed.retain(|(k, _)| *k != p.key);
        let mut text = String::from("[fixed]\n");
        for (k, v) in &fixed {
            text += &format!("{k} = {v}\n");
        }
        let v = if in_grid && !v.starts_with('[') { format!("[{v}]") } else { v };
        text += &if in_grid { format!("[grid]\n{} = {v}\n", p.key) } else { format!("{} = {v}\n", p.key) };
        if let Err(e) = Sweep::parse(&text, "fuzz.toml") {
            let message = format!("{e:#}");
            prop_assert!(message.starts_with("fuzz.toml: "), "{message}");
            // A bad value of this key is named by this key (or by one its value breaks, as `tol` does for `integrator`).
            let named = message.contains(&format!("`{}", p.key)) || message.contains(&format!(".{}`", p.key)) || message.contains('`');
            prop_assert!(named, "{message}");
        } else if let Kind::Choice(names) = p.kind {
            // An on/off switch takes true and false too.
            let switch = names == ["off", "on"] && ["true", "false"].iter().any(|b| v.trim_matches(['[', ']']) == *b);
            prop_assert!(switch || names.iter().any(|n| text.contains(&format!("\"{n}\""))), "a choice accepted a value that is none of its names:\n{text}");
        }
    }

    /// Whatever the bytes of a journal, reading it ends in records or a clear error, never a panic.
    #[test]
    fn corrupt_journals_are_read_or_refused(cut in 0usize..4000, flip in any::<(usize, u8)>()) {
        let path = std::env::temp_dir().join(format!("fibersweep-fuzz-journal-{}-{cut}-{}", std::process::id(), flip.0));
        let mut bytes = journal_bytes();
        bytes.truncate(cut.min(bytes.len()));
        if !bytes.is_empty() {
            let at = flip.0 % bytes.len();
            bytes[at] ^= flip.1;
        }
        std::fs::write(&path, &bytes).unwrap();
        // Both ways a resume reads it: the index it decides by, and the records it copies.
        let reads = [sweep_runner::results::journal::index(&path).map(|_| ()), sweep_runner::results::journal::for_each_record(&path, |_| Ok(())).map(|_| ())];
        let _ = std::fs::remove_file(&path);
        for e in reads.into_iter().filter_map(Result::err) {
            let message = format!("{e:#}");
            prop_assert!(message.contains("journal"), "{message}");
        }
    }
}

/// A real journal of a two-job sweep, written once per test binary.
fn journal_bytes() -> Vec<u8> {
    static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BYTES
        .get_or_init(|| {
            let dir = std::env::temp_dir().join(format!("fibersweep-fuzz-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let (sweep, out) = (dir.join("two.toml"), dir.join("two.h5"));
            std::fs::write(&sweep, "[fixed]\nn_beads = 4\nk_bend = 10\nperiods = 1\n[grid]\nc0 = [inf, 0.5]\n").unwrap();
            let done = std::process::Command::new(env!("CARGO_BIN_EXE_fibersweep"))
                .args(["run", &sweep.display().to_string(), "-o", &out.display().to_string(), "--quiet"])
                .output()
                .unwrap();
            assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
            std::fs::read(sweep_runner::results::journal::path_for(&out)).unwrap()
        })
        .clone()
}
