//! The workspace's tidiness rules, read from the sources: no import cycle between the modules
//! of a crate (a module that imports a module which imports it back, directly or through
//! others), crates depending only on the layers below them, a thin command line, and library
//! crates that neither print nor return errors as bare strings (their callers decide what to
//! show, and match on typed errors).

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

/// The files of `src` that only tests compile: those declared `#[cfg(test)] mod name;`.
fn test_only_files(src: &Path, files: &[PathBuf]) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    for file in files {
        let text = std::fs::read_to_string(file).unwrap();
        let lines: Vec<&str> = text.lines().map(str::trim).collect();
        for w in lines.windows(2) {
            if w[0] == "#[cfg(test)]" {
                if let Some(name) = w[1].strip_prefix("mod ").and_then(|r| r.strip_suffix(';')) {
                    let dir = file.parent().unwrap_or(src);
                    out.insert(dir.join(format!("{name}.rs")));
                    out.insert(dir.join(name).join("mod.rs"));
                }
            }
        }
    }
    out
}

/// The library crates' sources without tests and comments: (file, line number, line).
fn library_code() -> Vec<(PathBuf, usize, String)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let src = entry.unwrap().path().join("src");
        if !src.is_dir() {
            continue;
        }
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let tests = test_only_files(&src, &files);
        for file in files.iter().filter(|f| !tests.contains(*f)) {
            let code = code_without_tests(&std::fs::read_to_string(file).unwrap());
            out.extend(code.lines().enumerate().map(|(i, l)| (file.clone(), i + 1, l.to_string())));
        }
    }
    out
}

/// Lines of library code that break a rule, as `file: line`.
fn offences(rule: impl Fn(&str) -> bool) -> Vec<String> {
    library_code()
        .into_iter()
        .filter(|(_, _, line)| rule(line))
        .map(|(f, _, line)| format!("{}: {}", f.strip_prefix(root()).unwrap_or(&f).display(), line.trim()))
        .collect()
}

/// Whether a line prints (a library hands its messages to its caller instead).
fn prints(line: &str) -> bool {
    ["println!(", "eprintln!(", "print!(", "eprint!(", "dbg!("].iter().any(|m| {
        line.match_indices(m).any(|(i, _)| !line[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_'))
    })
}

/// Whether a line names a result whose error is a bare `String`.
fn string_error(line: &str) -> bool {
    line.match_indices("Result<").any(|(i, _)| {
        // The type up to its closing bracket, brackets counted.
        let mut depth = 0usize;
        let ty: String = line[i + "Result".len()..]
            .chars()
            .take_while(|&c| {
                match c {
                    '<' => depth += 1,
                    '>' => depth = depth.saturating_sub(1),
                    _ => {}
                }
                !(c == '>' && depth == 0)
            })
            .collect();
        ty.trim_end().ends_with(", String") && !ty.contains("PyResult")
    })
}

#[test]
fn the_rules_see_what_they_are_about() {
    assert!(prints("    eprintln!(\"wrote {}\", p);") && prints("println!(\"x\")") && prints("dbg!(x)"));
    assert!(!prints("    observer.note(format!(\"x\"));") && !prints("writeln!(out, \"x\")"));
    assert!(string_error("pub fn f() -> Result<(), String> {"));
    assert!(string_error("fn g() -> std::result::Result<Vec<(u8, u8)>, String>"));
    assert!(!string_error("fn h() -> Result<String, StudyError> {") && !string_error("PyResult<String>"));
    assert!(!string_error("fn k() -> Result<Vec<String>> {"));
    let code =
        code_without_tests("fn a() {}\n#[cfg(test)]\nmod tests {\n    fn b() { println!(\"x\"); }\n}\n");
    assert!(!prints(&code), "{code}");
}

#[test]
fn library_crates_print_nothing() {
    let found = offences(prints);
    assert!(
        found.is_empty(),
        "library code prints (send an event or return the text instead):\n{}",
        found.join("\n")
    );
}

/// `String` errors left in place on purpose: `dem-core`'s API is a product, and a new error
/// type in a public signature breaks the code that depends on it.
const KEPT_STRING_ERRORS: &[&str] =
    &["crates/dem-core/src/vtk/polydata.rs: pub fn check(&self) -> Result<(), String> {"];

#[test]
fn library_errors_are_typed() {
    let found: Vec<String> =
        offences(string_error).into_iter().filter(|o| !KEPT_STRING_ERRORS.contains(&o.as_str())).collect();
    assert!(
        found.is_empty(),
        "library code returns errors as bare strings (use the crate's thiserror type):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_citation_names_the_workspace_version() {
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let version = manifest
        .split("[workspace.package]")
        .nth(1)
        .and_then(|t| t.lines().find_map(|l| l.strip_prefix("version = ")))
        .expect("a workspace version")
        .trim()
        .trim_matches('"')
        .to_string();
    let citation = std::fs::read_to_string(root().join("CITATION.cff")).unwrap();
    assert!(
        citation.lines().any(|l| l.trim() == format!("version: \"{version}\"")),
        "CITATION.cff does not name version {version}"
    );
}

/// The minimum Rust version is stated once, as `rust-version` of the workspace manifest
/// (no older toolchain can be installed here to check it by building); every doc that names
/// a minimum quotes that value, and every crate inherits it.
#[test]
fn the_docs_quote_the_one_rust_version() {
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let msrv = manifest
        .split("[workspace.package]")
        .nth(1)
        .and_then(|t| t.lines().find_map(|l| l.strip_prefix("rust-version = ")))
        .expect("a workspace rust-version")
        .trim()
        .trim_matches('"')
        .to_string();
    let mut docs = vec![root().join("README.md")];
    docs.extend(
        std::fs::read_dir(root().join("docs"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "md")),
    );
    let mut quoted = 0;
    for doc in docs {
        let text = std::fs::read_to_string(&doc).unwrap().replace('\n', " ");
        for (at, _) in text.match_indices("Rust toolchain (") {
            let stated = text[at + "Rust toolchain (".len()..].split_whitespace().next().unwrap_or("");
            assert_eq!(stated, msrv, "{} states Rust {stated}, the manifest {msrv}", doc.display());
            quoted += 1;
        }
    }
    assert!(quoted > 0, "the README states the minimum Rust version");
    let crates = root().join("crates");
    for entry in std::fs::read_dir(&crates).unwrap() {
        let manifest = entry.unwrap().path().join("Cargo.toml");
        if let Ok(text) = std::fs::read_to_string(&manifest) {
            assert!(
                text.contains("rust-version.workspace = true"),
                "{} does not inherit the workspace rust-version",
                manifest.display()
            );
        }
    }
}
