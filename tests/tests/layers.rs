//! The workspace's layout rules, read from the sources: no import cycle between the modules
//! of a crate (a module that imports a module which imports it back, directly or through
//! others), crates depending only on the layers below them, and a thin command line.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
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

/// The top-level module a source file belongs to (`src/vtk/polydata.rs` -> `vtk`).
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel.components().next().unwrap().as_os_str().to_string_lossy().to_string();
    first.trim_end_matches(".rs").to_string()
}

/// The source text without comments and the bodies of `#[cfg(test)]` modules (tests may
/// import anything).
fn code_without_tests(text: &str) -> String {
    let mut out = String::new();
    let mut skip_depth: Option<usize> = None;
    let mut depth = 0usize;
    let mut pending_test = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("//") {
            continue;
        }
        if skip_depth.is_none() && trimmed.starts_with("#[cfg(test)]") {
            pending_test = true;
            continue;
        }
        let opens = line.matches('{').count();
        let closes = line.matches('}').count();
        if pending_test && skip_depth.is_none() && trimmed.starts_with("mod ") && opens > 0 {
            skip_depth = Some(depth);
        }
        pending_test = pending_test && !trimmed.contains(';') && opens == 0;
        depth = (depth + opens).saturating_sub(closes);
        match skip_depth {
            Some(d) if depth <= d => skip_depth = None,
            Some(_) => {}
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}

/// Module -> the other top-level modules of the same crate it names by `crate::<module>`.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeSet<String> = files.iter().map(|f| module_of(src, f)).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let from = module_of(src, file);
        if from == "lib" || from == "main" {
            continue;
        }
        let text = code_without_tests(&std::fs::read_to_string(file).unwrap());
        let edges = graph.entry(from.clone()).or_default();
        for (i, _) in text.match_indices("crate::") {
            let rest = &text[i + "crate::".len()..];
            let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if name != from && modules.contains(&name) {
                edges.insert(name.clone());
            }
            // `use crate::{a, b::c}` names several modules.
            if let Some(list) = rest.strip_prefix('{') {
                let list = &list[..list.find('}').unwrap_or(0)];
                for item in list.split(',') {
                    let name: String =
                        item.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                    if name != from && modules.contains(&name) {
                        edges.insert(name);
                    }
                }
            }
        }
    }
    graph
}

/// A cycle of the graph, if there is one (depth-first search).
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(node.to_string(), 1);
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            match state.get(next.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = path.iter().position(|p| p == next).unwrap();
                    let mut cycle = path[start..].to_vec();
                    cycle.push(next.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(next, graph, state, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        state.insert(node.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in graph.keys() {
        if state.get(node.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(node, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn the_cycle_finder_finds_a_planted_cycle() {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    assert_eq!(find_cycle(&g), None);
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(find_cycle(&g), Some(vec!["a".into(), "b".into(), "c".into(), "a".into()]));
    let text = "use crate::x;\n#[cfg(test)]\nmod tests {\n    use crate::y;\n}\nfn f() { crate::z::g(); }\n";
    let code = code_without_tests(text);
    assert!(code.contains("crate::x") && code.contains("crate::z") && !code.contains("crate::y"), "{code}");
}

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let root = root();
    let mut crates: Vec<PathBuf> =
        std::fs::read_dir(root.join("crates")).unwrap().map(|e| e.unwrap().path().join("src")).collect();
    crates.push(root.join("xtask/src"));
    crates.sort();
    let mut modules = 0;
    for src in crates.iter().filter(|s| s.is_dir()) {
        let graph = module_graph(src);
        modules += graph.len();
        if let Some(cycle) = find_cycle(&graph) {
            panic!("{}: modules import each other in a circle: {}", src.display(), cycle.join(" -> "));
        }
    }
    assert!(modules > 50, "only {modules} modules read: the walk over the sources is broken");
}

/// The workspace crates a crate's manifest depends on.
fn workspace_dependencies(manifest: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    let deps = text.split("[dependencies]").nth(1).unwrap_or("");
    let deps = deps.split("\n[").next().unwrap_or("");
    deps.lines()
        .filter_map(|l| l.split_once(".workspace = true").map(|(name, _)| name.trim().to_string()))
        .filter(|n| n.starts_with("dem-") || n == "homog")
        .collect()
}

#[test]
fn crates_depend_only_on_the_layers_below_them() {
    // Layer of each crate: a crate may use crates of lower layers only.
    let layer = BTreeMap::from([
        ("dem-core", 0),
        ("dem-pack", 1),
        ("dem-defects", 1),
        ("homog", 1),
        ("dem-static", 1),
        ("dem-tests", 2),
        ("dem-plot", 3),
        ("dem-study", 4),
        // The Python module, over the study library's specimen recipe (a top layer, as xtask).
        ("dem-py", 5),
    ]);
    for (name, &level) in &layer {
        let manifest = root().join("crates").join(name).join("Cargo.toml");
        for dep in workspace_dependencies(&manifest) {
            let dep_level = layer[dep.as_str()];
            assert!(dep_level < level, "{name} (layer {level}) depends on {dep} (layer {dep_level})");
        }
    }
}

#[test]
fn the_command_line_stays_thin() {
    let mut files = Vec::new();
    rust_files(&root().join("xtask/src"), &mut files);
    let lines: usize = files.iter().map(|f| std::fs::read_to_string(f).unwrap().lines().count()).sum();
    assert!(
        lines <= 1500,
        "xtask/src has {lines} lines; the runner parses arguments and prints, the library does the work"
    );
}
