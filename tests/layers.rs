//! The layering of both crates, read from their sources: every module sits in a layer (its folder,
//! or a file at the top of `src/`), a module imports only from its own layer or the ones below it,
//! and no modules import each other in a circle. A failure names the file and the import.
//!
//! What counts as an import: every path `crate::…` or `super::…` in code (comments and the tests
//! module at the end of a file left out), and in a folder's `mod.rs` a `use` of a child module.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A crate's layers, lowest first; modules of one entry share a layer.
struct Layout {
    crate_dir: &'static str,
    layers: &'static [&'static [&'static str]],
}

const CRATES: [Layout; 2] = [
    Layout {
        crate_dir: "fiber-core",
        layers: &[&["error", "math"], &["params"], &["physics"], &["solve"], &["model"], &["integrate"], &["observe"], &["outcome"], &["run"]],
    },
    Layout { crate_dir: "sweep-runner", layers: &[&["sweep"], &["job"], &["results"], &["cli"]] },
];

/// A module's path below the crate root: `src/a/b.rs` and `src/a/b/mod.rs` are `a::b`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|p| p == "mod") || parts == ["lib"] {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a file without comments and without its tests module.
fn code_of(text: &str) -> String {
    let body = text.split("#[cfg(test)]").next().unwrap_or("");
    body.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n")
}

/// Every `crate::a::b…` and `super::a…` path in `code`, as written (identifiers joined by `::`).
fn paths(code: &str, prefix: &str) -> Vec<Vec<String>> {
    let mut found = Vec::new();
    for (at, _) in code.match_indices(prefix) {
        let before = code[..at].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &code[at + prefix.len()..];
        let mut path = Vec::new();
        for seg in rest.split("::") {
            let ident: String = seg.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if ident.is_empty() {
                break;
            }
            let whole = ident.len() == seg.len();
            path.push(ident);
            if !whole {
                break;
            }
        }
        found.push(path);
    }
    found
}

/// The modules a file imports, each with the import as written.
fn imports(module: &[String], code: &str, children: &BTreeSet<String>, modules: &BTreeSet<Vec<String>>) -> Vec<(Vec<String>, String)> {
    let resolve = |mut path: Vec<String>| {
        // The longest prefix that is a module: `crate::a::b::Item` imports `a::b`.
        while !path.is_empty() && !modules.contains(&path) {
            path.pop();
        }
        path
    };
    let mut out = Vec::new();
    for p in paths(code, "crate::") {
        out.push((resolve(p.clone()), format!("crate::{}", p.join("::"))));
    }
    let parent: Vec<String> = module[..module.len().saturating_sub(1)].to_vec();
    for p in paths(code, "super::") {
        let full: Vec<String> = parent.iter().cloned().chain(p.iter().cloned()).collect();
        out.push((resolve(full), format!("super::{}", p.join("::"))));
    }
    for line in code.lines() {
        let line = line.trim_start().trim_start_matches("pub ").trim_start_matches("pub(crate) ");
        if let Some(rest) = line.strip_prefix("use ") {
            let first: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if children.contains(&first) {
                let mut full = module.to_vec();
                full.push(first.clone());
                out.push((resolve(full), rest.trim_end_matches(';').to_string()));
            }
        }
    }
    out
}

/// A circle in the import graph, if there is one: its modules in order.
fn circle(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    fn visit(
        m: &Vec<String>,
        graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(m.clone(), 1);
        stack.push(m.clone());
        for next in graph.get(m).into_iter().flatten() {
            match state.get(next).copied().unwrap_or(0) {
                1 => {
                    let from = stack.iter().position(|s| s == next).unwrap();
                    return Some(stack[from..].to_vec());
                }
                0 => {
                    if let Some(c) = visit(next, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(m.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in graph.keys() {
        if state.get(m).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(m, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// What is wrong with one crate's layering, one line per wrong import or circle.
fn violations(layout: &Layout) -> Vec<String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(layout.crate_dir).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
    let rank = |m: &[String]| m.first().and_then(|top| layout.layers.iter().position(|l| l.contains(&top.as_str())));
    let mut wrong = Vec::new();
    let mut graph: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for file in &files {
        let module = module_of(&src, file);
        let shown = file.strip_prefix(src.parent().unwrap()).unwrap().display().to_string();
        if module.is_empty() || module == ["main"] {
            continue; // the crate root and the binary re-export and use every layer
        }
        let Some(own) = rank(&module) else {
            wrong.push(format!("{shown}: module `{}` is in no layer of {}", module.join("::"), layout.crate_dir));
            continue;
        };
        let children: BTreeSet<String> =
            modules.iter().filter(|m| m.len() == module.len() + 1 && m.starts_with(&module)).map(|m| m.last().unwrap().clone()).collect();
        let code = code_of(&std::fs::read_to_string(file).unwrap());
        for (target, written) in imports(&module, &code, &children, &modules) {
            if target.is_empty() || target == module {
                continue; // the crate root's own items (below every layer), or itself
            }
            if let Some(theirs) = rank(&target) {
                if theirs > own {
                    wrong.push(format!("{shown}: imports `{written}` from layer `{}`, above its own `{}`", target[0], module[0]));
                }
            }
            graph.entry(module.clone()).or_default().insert(target);
        }
    }
    if let Some(c) = circle(&graph) {
        let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
        wrong.push(format!("{}: modules import each other in a circle: {} → {}", layout.crate_dir, names.join(" → "), names[0]));
    }
    wrong
}

#[test]
fn every_module_imports_only_its_own_layer_and_those_below_and_none_in_a_circle() {
    let wrong: Vec<String> = CRATES.iter().flat_map(violations).collect();
    assert!(wrong.is_empty(), "the layering is broken:\n{}", wrong.join("\n"));
}

/// The checker itself: a wrong import and a circle are seen.
#[test]
fn the_checker_sees_an_import_from_above_and_a_circle() {
    let modules: BTreeSet<Vec<String>> = [vec!["a".to_string()], vec!["b".to_string()], vec!["b".into(), "c".into()]].into_iter().collect();
    let found = imports(&["a".to_string()], "use crate::b::c::Thing;\nlet x = super::b::f();", &BTreeSet::new(), &modules);
    assert_eq!(found.iter().map(|(m, _)| m.join("::")).collect::<Vec<_>>(), ["b::c", "b"]);
    let edge = |from: &str, to: &str| (vec![from.to_string()], [vec![to.to_string()]].into_iter().collect::<BTreeSet<_>>());
    let looped: BTreeMap<_, _> = [edge("a", "b"), edge("b", "c"), edge("c", "a")].into_iter().collect();
    assert_eq!(circle(&looped).map(|c| c.len()), Some(3));
    let chain: BTreeMap<_, _> = [edge("a", "b"), edge("b", "c")].into_iter().collect();
    assert_eq!(circle(&chain), None);
}
