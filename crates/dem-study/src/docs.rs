//! Generated blocks of the docs: tables of measured numbers that a study writes from the
//! committed records, pasted between markers in `docs/*.md` by `cargo xtask docs` and
//! compared by `cargo xtask docs --check` (and a test), so that a typed number cannot drift
//! from the records it comes from.
//!
//! A block is
//!
//! ```text
//! <!-- generated: study=envelope scale=full file=table.md -->
//! ... the file the study wrote, as it wrote it ...
//! <!-- end generated -->
//! ```
//!
//! and is filled by running the study at that scale in merge mode (nothing is computed: every
//! run comes from the committed records) and reading `file` from its output folder.

use crate::events::ObserverHandle;
use crate::StudyOptions;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const OPEN: &str = "<!-- generated: ";
const CLOSE: &str = "<!-- end generated -->";

/// What a block shows: a file that a study writes at a scale.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct BlockSource {
    /// Study name (`cargo xtask study list`).
    pub study: String,
    /// Scale.
    pub scale: String,
    /// File in the study's output folder.
    pub file: String,
}

impl BlockSource {
    fn parse(spec: &str, at: &str) -> Result<BlockSource, crate::StudyError> {
        let mut fields: BTreeMap<&str, &str> = BTreeMap::new();
        for part in spec.split_whitespace() {
            let (k, v) = part.split_once('=').ok_or_else(|| {
                crate::StudyError::Failed(format!(
                    "{at}: `{part}` in a generated block's marker: expected key=value"
                ))
            })?;
            fields.insert(k, v);
        }
        let get = |k: &str| {
            fields.get(k).map(|v| v.to_string()).ok_or_else(|| {
                crate::StudyError::Failed(format!(
                    "{at}: a generated block's marker lacks `{k}=` (study, scale, file)"
                ))
            })
        };
        Ok(BlockSource { study: get("study")?, scale: get("scale")?, file: get("file")? })
    }
}

/// One generated block of a document: where it is and what fills it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    /// What fills it.
    pub source: BlockSource,
    /// Its content now (between the markers, without them).
    pub content: String,
    /// Line of its opening marker (1-based).
    pub line: usize,
}

/// The generated blocks of a document's `text` (`doc` names it in errors): an opening
/// marker without its end, or a nested one, is an error.
pub fn blocks(text: &str, doc: &str) -> Result<Vec<Block>, crate::StudyError> {
    let mut out = Vec::new();
    let mut open: Option<(BlockSource, usize, Vec<&str>)> = None;
    for (i, line) in text.lines().enumerate() {
        let at = format!("{doc}:{}", i + 1);
        if let Some(rest) = line.trim().strip_prefix(OPEN) {
            if open.is_some() {
                return Err(crate::StudyError::Failed(format!(
                    "{at}: a generated block opens inside another"
                )));
            }
            let spec = rest.trim_end().strip_suffix("-->").unwrap_or(rest).trim();
            open = Some((BlockSource::parse(spec, &at)?, i + 1, Vec::new()));
        } else if line.trim() == CLOSE {
            let (source, start, lines) = open.take().ok_or_else(|| {
                crate::StudyError::Failed(format!("{at}: the end of a generated block that was not opened"))
            })?;
            out.push(Block { source, content: lines.join("\n"), line: start });
        } else if let Some((_, _, lines)) = open.as_mut() {
            lines.push(line);
        }
    }
    match open {
        Some((_, start, _)) => {
            Err(crate::StudyError::Failed(format!("{doc}:{start}: a generated block is never closed")))
        }
        None => Ok(out),
    }
}

/// `text` with every block's content replaced by `fresh[source]`; the sources whose content
/// changed are returned beside it.
pub fn replace(
    text: &str,
    doc: &str,
    fresh: &BTreeMap<BlockSource, String>,
) -> Result<(String, Vec<BlockSource>), crate::StudyError> {
    let mut out = String::new();
    let mut changed = Vec::new();
    let mut inside = false;
    for block in blocks(text, doc)? {
        let now = fresh.get(&block.source).map(|s| s.trim_end().to_string());
        if now.as_deref().is_some_and(|n| n != block.content.trim_end()) {
            changed.push(block.source.clone());
        }
    }
    let mut sources = blocks(text, doc)?.into_iter();
    for line in text.split_inclusive('\n') {
        let bare = line.trim_end_matches('\n');
        if bare.trim().starts_with(OPEN) {
            out.push_str(line);
            let block = sources.next().expect("blocks() saw this marker");
            match fresh.get(&block.source) {
                Some(content) => {
                    out.push_str(content.trim_end());
                    out.push('\n');
                }
                None => {
                    out.push_str(&block.content);
                    if !block.content.is_empty() {
                        out.push('\n');
                    }
                }
            }
            inside = true;
        } else if bare.trim() == CLOSE {
            out.push_str(line);
            inside = false;
        } else if !inside {
            out.push_str(line);
        }
    }
    Ok((out, changed))
}

/// The docs' Markdown files (`docs/*.md` and the README) of the project at `root`.
pub fn documents(root: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "md"))
                .collect()
        })
        .unwrap_or_default();
    out.push(root.join("README.md"));
    out.sort();
    out
}

/// The study name of the block of the current-numbers page ([`crate::current`]), which
/// condenses the other studies' tables rather than being a study of its own.
pub const CURRENT: &str = "current";

/// Runs `study` at `scale` in merge mode (nothing computed) into `out`, unless it has
/// written its summary there already, and returns the folder of its outputs.
pub fn draw(
    study: &str,
    scale: &str,
    out: &Path,
    observer: &ObserverHandle,
) -> Result<PathBuf, crate::StudyError> {
    let folder = out.join(study);
    if !folder.join("summary.json").is_file() {
        let opts =
            StudyOptions { merge: true, observer: observer.clone(), ..StudyOptions::local(scale, None, 2) };
        crate::catalogue::run_named(study, &opts, out)?;
    }
    Ok(folder)
}

/// Runs the study of `source` in merge mode (nothing computed) into `out` and reads its file.
pub fn render(
    source: &BlockSource,
    out: &Path,
    observer: &ObserverHandle,
) -> Result<String, crate::StudyError> {
    let path = draw(&source.study, &source.scale, out, observer)?.join(&source.file);
    std::fs::read_to_string(&path).map_err(|e| {
        crate::StudyError::Failed(format!(
            "study {} --scale {} wrote no {} ({e})",
            source.study,
            source.scale,
            path.display()
        ))
    })
}

/// Fills every generated block of the docs under `root` from the committed records; with
/// `check`, rewrites nothing and fails naming every block that differs. Returns the blocks
/// it rewrote (or found current) as `doc:line study scale file` lines.
pub fn run(root: &Path, check: bool, observer: &ObserverHandle) -> Result<Vec<String>, crate::StudyError> {
    let mut found: Vec<(PathBuf, String, Vec<Block>)> = Vec::new();
    for doc in documents(root) {
        let Ok(text) = std::fs::read_to_string(&doc) else { continue };
        let name = doc.strip_prefix(root).unwrap_or(&doc).display().to_string();
        let b = blocks(&text, &name)?;
        if !b.is_empty() {
            found.push((doc, text, b));
        }
    }
    let sources: std::collections::BTreeSet<BlockSource> =
        found.iter().flat_map(|f| f.2.iter().map(|b| b.source.clone())).collect();
    let out = std::env::temp_dir().join(format!("ceramdem-docs-{}", std::process::id()));
    let dir_of = |study: &str, scale: &str| out.join(format!("{study}-{scale}"));
    let mut fresh = BTreeMap::new();
    // The studies first, then the page that condenses them (reusing their outputs).
    let (current, studies): (Vec<BlockSource>, Vec<BlockSource>) =
        sources.into_iter().partition(|s| s.study == CURRENT);
    for s in studies {
        observer.note(format!("== {} --scale {}: {}", s.study, s.scale, s.file));
        let text = render(&s, &dir_of(&s.study, &s.scale), observer)?;
        fresh.insert(s, text);
    }
    for s in current {
        observer.note(format!("== the current-numbers page ({})", s.file));
        let source = |study: &str, scale: &str| {
            let out = dir_of(study, scale);
            let done = draw(study, scale, &out, observer).map(|_| ());
            (out.join(study), done)
        };
        fresh.insert(s, crate::current::render(&source));
    }
    let _ = std::fs::remove_dir_all(&out);
    let mut report = Vec::new();
    let mut stale = Vec::new();
    for (doc, text, b) in found {
        let name = doc.strip_prefix(root).unwrap_or(&doc).display().to_string();
        let (new, changed) = replace(&text, &name, &fresh)?;
        for block in &b {
            let s = &block.source;
            let state = match (changed.contains(s), check) {
                (false, _) => "current",
                (true, true) => "differs from the records",
                (true, false) => "rewritten from the records",
            };
            let line =
                format!("{name}:{} study {} --scale {}, {}: {state}", block.line, s.study, s.scale, s.file);
            observer.send(crate::events::StudyEvent::Table(line.clone()));
            report.push(line);
            if changed.contains(s) {
                stale.push(format!("{name}:{} ({} --scale {})", block.line, s.study, s.scale));
            }
        }
        if !check && new != text {
            crate::run_file::write_text(&doc, &new)?;
        }
    }
    if check && !stale.is_empty() {
        return Err(crate::StudyError::Failed(format!(
            "generated blocks differ from what the committed records give: {}; `cargo xtask docs` rewrites them",
            stale.join(", ")
        )));
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "# Title\n\nProse.\n\n<!-- generated: study=envelope scale=full file=table.md -->\n| a | b |\n|---|---|\n| 1 | 2 |\n<!-- end generated -->\n\nMore prose.\n";

    fn source() -> BlockSource {
        BlockSource { study: "envelope".into(), scale: "full".into(), file: "table.md".into() }
    }

    #[test]
    fn a_block_is_found_with_its_source_and_content() {
        let b = blocks(DOC, "d.md").unwrap();
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].source, source());
        assert_eq!(b[0].content, "| a | b |\n|---|---|\n| 1 | 2 |");
        assert_eq!(b[0].line, 5);
    }

    #[test]
    fn a_hand_edited_block_is_found_and_rewritten_leaving_the_prose() {
        let fresh = BTreeMap::from([(source(), "| a | b |\n|---|---|\n| 1 | 2 |\n".to_string())]);
        let (same, changed) = replace(DOC, "d.md", &fresh).unwrap();
        assert_eq!((same.as_str(), changed.len()), (DOC, 0), "current: nothing changes");
        let edited = DOC.replace("| 1 | 2 |", "| 1 | 3 |");
        let (new, changed) = replace(&edited, "d.md", &fresh).unwrap();
        assert_eq!(changed, vec![source()]);
        assert_eq!(new, DOC, "the records' table back, the prose untouched");
    }

    #[test]
    fn broken_markers_are_errors_naming_the_line() {
        let open = DOC.replace("<!-- end generated -->\n", "");
        assert!(blocks(&open, "d.md")
            .unwrap_err()
            .to_string()
            .contains("d.md:5: a generated block is never closed"));
        let stray = format!("{DOC}<!-- end generated -->\n");
        assert!(blocks(&stray, "d.md").unwrap_err().to_string().contains("not opened"));
        let bare = DOC.replace("scale=full ", "");
        assert!(blocks(&bare, "d.md").unwrap_err().to_string().contains("lacks `scale=`"));
    }

    #[test]
    fn the_committed_docs_are_what_the_records_give() {
        // The check that `cargo xtask docs --check` makes, on the repository's own docs.
        let report = run(&crate::project_root(), true, &ObserverHandle::default()).unwrap();
        assert!(!report.is_empty(), "the docs have generated blocks");
    }
}
