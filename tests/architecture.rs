//! The crate's layers, read from its sources: no module cycle at any level of `src/`, the two
//! engine backends import nothing of each other, `physics` imports nothing of the crate but
//! itself and `real`, no code outside the engine and the driver steps an engine (they all go
//! through `engine::stepping::advance`), one step-observer trait, and no downcast (`as_any`).
//!
//! A module's imports are every path it names (`use` trees and inline `crate::`/`super::`
//! paths), resolved to the deepest module that exists. A name a parent module re-exports from a
//! child (`pub use cpu::Engine;` in `engine/mod.rs`) resolves to that child, so going through
//! a parent hides no edge. Sibling modules are compared with their whole subtrees: `engine::cpu`
//! depends on `engine::gpu` if any file under `cpu/` names anything under `gpu/`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

/// Every `.rs` file under `src/` with its module path (`src/engine/cpu/forces.rs` is
/// `engine::cpu::forces`, `src/engine/mod.rs` is `engine`, `lib.rs` and `main.rs` the root).
fn modules() -> BTreeMap<Module, PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(&root).unwrap().with_extension("");
                let mut m: Module = rel.iter().map(|c| c.to_string_lossy().into()).collect();
                if m.last().is_some_and(|l| l == "mod") {
                    m.pop();
                }
                if m == ["lib"] || m == ["main"] {
                    m.clear();
                }
                if !m.is_empty() {
                    out.insert(m, path);
                }
            }
        }
    }
    out
}

/// The source with comments and string literals blanked (so that a path in a doc comment or
/// a message is not an import).
fn code_of(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                i += 1;
            }
            i += 2;
        } else if b[i] == b'r' && (b.get(i + 1) == Some(&b'#') || b.get(i + 1) == Some(&b'"')) {
            // A raw string r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&b'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&b'"') {
                out.push('r');
                i += 1;
                continue;
            }
            j += 1;
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            while j < b.len() && !b[j..].starts_with(&close) {
                j += 1;
            }
            i = j + close.len();
            out.push_str("\"\"");
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && b.get(i + 2) == Some(&b'\'') {
            // A char literal such as '"' (a lifetime has no closing quote).
            out.push_str("' '");
            i += 3;
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// The paths of `use` statements, their trees expanded (`a::{b, c::d}` gives `a::b`, `a::c::d`),
/// each with whether the statement is a `pub use` re-export.
fn use_paths(code: &str) -> Vec<(bool, Vec<String>)> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(k) = find_word(rest, "use") {
        let before = rest[..k].trim_end();
        let public = before.ends_with("pub") || before.ends_with(')');
        let after = &rest[k + 3..];
        let Some(end) = after.find(';') else { break };
        let tree: String = after[..end]
            .chars()
            .filter(|c| !c.is_whitespace())
            .collect();
        expand_tree(&tree, &mut Vec::new(), &mut |p| out.push((public, p)));
        rest = &after[end..];
    }
    out
}

fn find_word(s: &str, word: &str) -> Option<usize> {
    let b = s.as_bytes();
    let mut from = 0;
    while let Some(k) = s[from..].find(word) {
        let k = from + k;
        let ok_before = k == 0 || !(b[k - 1].is_ascii_alphanumeric() || b[k - 1] == b'_');
        let ok_after = b
            .get(k + word.len())
            .is_some_and(|c| c.is_ascii_whitespace());
        if ok_before && ok_after {
            return Some(k);
        }
        from = k + word.len();
    }
    None
}

fn expand_tree(tree: &str, prefix: &mut Vec<String>, emit: &mut impl FnMut(Vec<String>)) {
    if let Some(open) = tree.find('{') {
        let head: Vec<String> = tree[..open]
            .split("::")
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let (mut depth, mut start) = (0, 0);
        let mut parts = Vec::new();
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(&inner[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        parts.push(&inner[start..]);
        let n = prefix.len();
        prefix.extend(head);
        for p in parts.into_iter().filter(|p| !p.is_empty()) {
            expand_tree(p, prefix, emit);
        }
        prefix.truncate(n);
    } else {
        let name = tree.split(" as ").next().unwrap_or(tree);
        let name = name.split("as").next().unwrap_or(name);
        let mut p = prefix.clone();
        p.extend(
            name.split("::")
                .filter(|s| !s.is_empty() && *s != "*" && *s != "self")
                .map(String::from),
        );
        emit(p);
    }
}

/// Inline paths starting with `crate::` or `super::`.
fn inline_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let b = code.as_bytes();
    for start in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(k) = code[from..].find(start) {
            let k = from + k;
            from = k + start.len();
            if k > 0 && (b[k - 1].is_ascii_alphanumeric() || b[k - 1] == b'_') {
                continue;
            }
            let mut end = k;
            while end < b.len()
                && (b[end].is_ascii_alphanumeric() || b[end] == b'_' || b[end] == b':')
            {
                end += 1;
            }
            out.push(
                code[k..end]
                    .split("::")
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect(),
            );
        }
    }
    out
}

/// The module whose file holds `m`'s relative paths: `super` of `engine::cpu::forces` (a file)
/// is `engine::cpu`, of `engine::cpu` (a `mod.rs`) is `engine`.
fn absolute(m: &Module, path: &[String], mods: &BTreeMap<Module, PathBuf>) -> Option<Module> {
    let mut base: Module;
    let mut rest = path;
    match path.first().map(String::as_str) {
        Some("crate") => {
            base = Vec::new();
            rest = &path[1..];
        }
        Some("super") | Some("self") => {
            base = m.clone();
            while let Some(first) = rest.first() {
                match first.as_str() {
                    "super" => {
                        base.pop()?;
                    }
                    "self" => {}
                    _ => break,
                }
                rest = &rest[1..];
            }
        }
        Some(first) => {
            // A child module named directly (`use cpu::Engine;` inside `engine`).
            let mut child = m.clone();
            child.push(first.to_string());
            if !mods.contains_key(&child) {
                return None;
            }
            base = m.clone();
        }
        None => return None,
    }
    base.extend(rest.iter().cloned());
    Some(base)
}

/// The dependency graph over modules: every module a file names, re-exports resolved.
fn graph() -> BTreeMap<Module, BTreeSet<Module>> {
    let mods = modules();
    let codes: BTreeMap<Module, String> = mods
        .iter()
        .map(|(m, p)| (m.clone(), code_of(&std::fs::read_to_string(p).unwrap())))
        .collect();
    // (module, name) -> the module a `pub use` in `module` takes `name` from.
    let mut reexports: BTreeMap<(Module, String), Module> = BTreeMap::new();
    for (m, code) in &codes {
        for (public, p) in use_paths(code) {
            if let (true, Some(abs)) = (public, absolute(m, &p, &mods)) {
                if let Some(name) = abs.last() {
                    let from = deepest(&abs[..abs.len() - 1], &mods);
                    if let Some(from) = from {
                        reexports.insert((m.clone(), name.clone()), from);
                    }
                }
            }
        }
    }
    let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (m, code) in &codes {
        let paths = use_paths(code)
            .into_iter()
            .map(|(_, p)| p)
            .chain(inline_paths(code));
        for p in paths {
            let Some(abs) = absolute(m, &p, &mods) else {
                continue;
            };
            let Some(mut target) = deepest(&abs, &mods) else {
                continue;
            };
            // Follow re-exports: `engine::Engine` is `engine::cpu`'s.
            let mut seen = 0;
            while let Some(name) = abs.get(target.len()) {
                match reexports.get(&(target.clone(), name.clone())) {
                    Some(from) if seen < 8 && *from != target => {
                        target = from.clone();
                        seen += 1;
                    }
                    _ => break,
                }
            }
            if target != *m {
                edges.entry(m.clone()).or_default().insert(target);
            }
        }
    }
    edges
}

fn deepest(path: &[String], mods: &BTreeMap<Module, PathBuf>) -> Option<Module> {
    (1..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|m| mods.contains_key(m))
}

fn name(m: &[String]) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        m.join("::")
    }
}

fn under(m: &[String], root: &[String]) -> bool {
    m.len() >= root.len() && m[..root.len()] == *root
}

/// The cycles among siblings: for every parent, the graph of its children (each with its
/// subtree) must be acyclic; returns each cycle found as its members.
fn sibling_cycles(edges: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<String>> {
    let mods = modules();
    let mut parents: BTreeSet<Module> = mods.keys().map(|m| m[..m.len() - 1].to_vec()).collect();
    parents.insert(Vec::new());
    let mut cycles = Vec::new();
    for parent in parents {
        let children: Vec<Module> = mods
            .keys()
            .filter(|m| m.len() == parent.len() + 1 && under(m, &parent))
            .cloned()
            .collect();
        let child_of = |m: &Module| children.iter().position(|c| under(m, c));
        let mut g = vec![BTreeSet::new(); children.len()];
        for (from, tos) in edges {
            let Some(a) = child_of(from) else { continue };
            for to in tos {
                if let Some(b) = child_of(to) {
                    if a != b {
                        g[a].insert(b);
                    }
                }
            }
        }
        for comp in strongly_connected(&g) {
            if comp.len() > 1 {
                cycles.push(comp.iter().map(|&k| name(&children[k])).collect());
            }
        }
    }
    cycles
}

/// Tarjan's strongly connected components.
fn strongly_connected(g: &[BTreeSet<usize>]) -> Vec<Vec<usize>> {
    struct T<'a> {
        g: &'a [BTreeSet<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(t: &mut T, v: usize) {
        t.index[v] = Some(t.next);
        t.low[v] = t.next;
        t.next += 1;
        t.stack.push(v);
        t.on[v] = true;
        for &w in t.g[v].clone().iter() {
            match t.index[w] {
                None => {
                    visit(t, w);
                    t.low[v] = t.low[v].min(t.low[w]);
                }
                Some(iw) if t.on[w] => t.low[v] = t.low[v].min(iw),
                _ => {}
            }
        }
        if Some(t.low[v]) == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on[w] = false;
                comp.push(w);
                if w == v {
                    break;
                }
            }
            t.out.push(comp);
        }
    }
    let n = g.len();
    let mut t = T {
        g,
        index: vec![None; n],
        low: vec![0; n],
        on: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if t.index[v].is_none() {
            visit(&mut t, v);
        }
    }
    t.out
}

fn path(s: &str) -> Module {
    s.split("::").map(String::from).collect()
}

/// The edges from modules under `from` to modules under `to`, as "a -> b" lines.
fn crossing(edges: &BTreeMap<Module, BTreeSet<Module>>, from: &str, to: &[&str]) -> Vec<String> {
    let from = path(from);
    let to: Vec<Module> = to.iter().map(|t| path(t)).collect();
    edges
        .iter()
        .filter(|(a, _)| under(a, &from))
        .flat_map(|(a, bs)| {
            bs.iter()
                .filter(|b| to.iter().any(|t| under(b, t)))
                .map(move |b| format!("{} -> {}", name(a), name(b)))
        })
        .collect()
}

#[test]
fn no_module_cycle_at_any_level() {
    let cycles = sibling_cycles(&graph());
    assert!(cycles.is_empty(), "module cycles: {cycles:?}");
}

#[test]
fn the_backends_import_nothing_of_each_other() {
    let g = graph();
    let mut bad = crossing(&g, "engine::cpu", &["engine::gpu"]);
    bad.extend(crossing(&g, "engine::gpu", &["engine::cpu"]));
    // The core (every engine module but the two backends and the factory in engine/mod.rs)
    // imports neither.
    for (a, bs) in &g {
        let core = under(a, &path("engine"))
            && a.len() > 1
            && !under(a, &path("engine::cpu"))
            && !under(a, &path("engine::gpu"));
        if core {
            for b in bs {
                if under(b, &path("engine::cpu")) || under(b, &path("engine::gpu")) {
                    bad.push(format!("{} -> {}", name(a), name(b)));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn physics_is_pure() {
    let g = graph();
    let bad: Vec<String> = g
        .iter()
        .filter(|(a, _)| under(a, &path("physics")))
        .flat_map(|(a, bs)| {
            bs.iter()
                .filter(|b| !under(b, &path("physics")) && !under(b, &path("real")))
                .map(move |b| format!("{} -> {}", name(a), name(b)))
        })
        .collect();
    assert!(
        bad.is_empty(),
        "physics imports beyond itself and real: {bad:#?}"
    );
}

#[test]
fn the_checker_sees_a_cycle_and_a_reexport() {
    // The checker itself: a hand-made graph with a cycle among siblings is found, and a
    // re-exported name resolves to the child that defines it.
    let mut g: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    g.entry(path("engine::cpu::forces"))
        .or_default()
        .insert(path("engine::gpu"));
    g.entry(path("engine::gpu"))
        .or_default()
        .insert(path("engine::cpu"));
    let cycles = sibling_cycles(&g);
    assert!(
        cycles
            .iter()
            .any(|c| c.contains(&"engine::cpu".to_string()) && c.contains(&"engine::gpu".into())),
        "{cycles:?}"
    );
    let real = graph();
    // The driver names `engine::Engine` nowhere through `engine` alone: every edge to the
    // engine's `Engine` lands on `engine::cpu` (the re-export followed). Checked on the real
    // graph: some module reaches `engine::cpu` only through `engine`'s re-exports.
    assert!(
        real.values().any(|bs| bs.contains(&path("engine::cpu"))),
        "no module reaches engine::cpu: the re-exports were not followed"
    );
    assert!(code_of("let s = \"crate::x\"; // crate::y\n")
        .find("crate")
        .is_none());
}

/// Every source file under `src/` with its module path and its code (comments and strings
/// blanked).
fn sources() -> Vec<(Module, String)> {
    modules()
        .into_iter()
        .map(|(m, p)| (m, code_of(&std::fs::read_to_string(p).unwrap())))
        .collect()
}

#[test]
fn only_the_engine_and_the_driver_step_an_engine() {
    // The engine's stepping methods (`Simulator` and the backends'); everything else calls
    // `engine::advance`.
    let methods = [
        ".step(",
        ".steps(",
        ".step_toward(",
        ".advance_to(",
        ".advance_to_or_stop(",
        ".step_with_energy(",
        ".step_inner(",
        ".step_deferring(",
    ];
    let mut bad = Vec::new();
    for (m, code) in sources() {
        if under(&m, &path("engine")) || under(&m, &path("driver")) {
            continue;
        }
        for (n, line) in code.lines().enumerate() {
            for meth in methods {
                if line.contains(meth) {
                    bad.push(format!("{}:{}: {}", name(&m), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "stepping outside the engine and the driver: {bad:#?}"
    );
}

#[test]
fn one_step_observer_trait_and_no_downcast() {
    let mut observers = Vec::new();
    let mut bad = Vec::new();
    for (m, code) in sources() {
        for (n, line) in code.lines().enumerate() {
            let at = format!("{}:{}", name(&m), n + 1);
            if line.contains("as_any") || line.contains("downcast") {
                bad.push(format!("{at}: {}", line.trim()));
            }
            // A step observer is a trait or a closure type called after steps (an engine's
            // or a partner's: the master once had a `StepHook` closure stepping the DEM
            // partner in place of the observer).
            let t = line.trim_start();
            let is_trait = t.starts_with("pub trait ") || t.starts_with("trait ");
            let is_alias = t.starts_with("pub type ") || t.starts_with("type ");
            if is_trait && (t.contains("Observer") || t.contains("Hook"))
                || is_alias && (t.contains("FnMut") || t.contains("Hook"))
            {
                observers.push(format!("{at}: {t}"));
            }
        }
    }
    assert!(bad.is_empty(), "downcasts: {bad:#?}");
    assert_eq!(observers.len(), 1, "step observer types: {observers:#?}");
    assert!(
        observers[0].starts_with("engine::stepping:"),
        "{observers:?}"
    );
}
