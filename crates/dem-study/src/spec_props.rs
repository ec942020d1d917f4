//! Property tests of study files: every shipped study with one to three leaves replaced by
//! junk (wrong types, negatives, NaN-like extremes, huge counts), a key removed or an unknown
//! key added, or cut at any byte, is either accepted or refused with an error naming the file
//! and the field; `json_path` finds a path for any text and position. Never a panic. Cases:
//! proptest's default (256, or `PROPTEST_CASES`).

use proptest::prelude::*;
use serde_json::Value;
use std::path::PathBuf;

fn shipped() -> Vec<(PathBuf, String)> {
    let dir = crate::project_root().join("studies");
    let mut v: Vec<(PathBuf, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| {
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .collect();
    v.sort();
    v
}

/// Paths of every node (objects, arrays and leaves), as keys and indices.
fn nodes(v: &Value, at: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => m.iter().for_each(|(k, x)| {
            at.push(k.as_str().into());
            nodes(x, at, out);
            at.pop();
        }),
        Value::Array(a) => a.iter().enumerate().for_each(|(k, x)| {
            at.push(k.into());
            nodes(x, at, out);
            at.pop();
        }),
        _ => {}
    }
}

fn node<'a>(v: &'a mut Value, path: &[Value]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, k| match k {
        Value::String(s) => v.get_mut(s.as_str()),
        Value::Number(n) => v.get_mut(n.as_u64()? as usize),
        _ => None,
    })
}

fn junk() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Null),
        Just(Value::Bool(false)),
        Just(Value::from("")),
        Just(Value::from("paper")),
        Just(serde_json::json!([])),
        Just(serde_json::json!({})),
        Just(Value::from(-1)),
        Just(Value::from(0)),
        Just(Value::from(u64::MAX)),
        Just(Value::from(1e308)),
        Just(Value::from(-1e308)),
        Just(Value::from(1e-320)),
        (-5.0..5.0f64).prop_map(Value::from),
        (0u64..50).prop_map(Value::from),
    ]
}

#[derive(Debug, Clone)]
enum Edit {
    /// Replace node `k` (modulo the node count) by a value.
    Replace(prop::sample::Index, Value),
    /// Remove node `k` from its parent.
    Remove(prop::sample::Index),
    /// Add an unknown key to object node `k`.
    Unknown(prop::sample::Index),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<prop::sample::Index>(), junk()).prop_map(|(k, v)| Edit::Replace(k, v)),
        1 => any::<prop::sample::Index>().prop_map(Edit::Remove),
        1 => any::<prop::sample::Index>().prop_map(Edit::Unknown),
    ]
}

fn apply(v: &mut Value, e: &Edit) {
    let mut all = Vec::new();
    nodes(v, &mut Vec::new(), &mut all);
    match e {
        Edit::Replace(k, x) => {
            if let Some(n) = node(v, &k.get(&all)[..]) {
                *n = x.clone();
            }
        }
        Edit::Remove(k) => {
            let path: &Vec<Value> = k.get(&all);
            if let Some((last, parent)) = path.split_last() {
                match (node(v, parent), last) {
                    (Some(Value::Object(m)), Value::String(s)) => {
                        m.remove(s);
                    }
                    (Some(Value::Array(a)), Value::Number(n)) => {
                        a.remove(n.as_u64().unwrap() as usize);
                    }
                    _ => {}
                }
            }
        }
        Edit::Unknown(k) => {
            if let Some(Value::Object(m)) = node(v, &k.get(&all)[..]) {
                m.insert("surplus_field".into(), 1.into());
            }
        }
    }
}

fn scratch_file(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-spec-props-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{tag}.json"))
}

proptest! {
    #[test]
    fn mutated_study_files_are_accepted_or_name_file_and_field(
        which in any::<prop::sample::Index>(), edits in proptest::collection::vec(edit(), 1..4)
    ) {
        let files = shipped();
        let (orig, text) = which.get(&files);
        let mut v: Value = serde_json::from_str(text).unwrap();
        for e in &edits {
            apply(&mut v, e);
        }
        let file = scratch_file(orig.file_stem().unwrap().to_str().unwrap());
        std::fs::write(&file, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        if let Err(e) = crate::catalogue::load_file(&file) {
            let e = e.to_string();
            let name = file.display().to_string();
            prop_assert!(e.contains(&name), "the error names the file: {}", e);
            prop_assert!(e.contains("field") || e.contains("not valid JSON") || e.contains("invalid type"),
                "the error names the field: {}", e);
        }
    }

    #[test]
    fn truncated_study_files_are_refused_naming_the_file(
        which in any::<prop::sample::Index>(), cut in any::<prop::sample::Index>()
    ) {
        let files = shipped();
        let (orig, text) = which.get(&files);
        let n = cut.index(text.len());
        prop_assume!(text[..n].trim() != text.trim());
        let file = scratch_file(&format!("{}-cut", orig.file_stem().unwrap().to_str().unwrap()));
        std::fs::write(&file, &text.as_bytes()[..n]).unwrap();
        let e = crate::catalogue::load_file(&file).err().map(|e| e.to_string());
        prop_assert!(e.as_ref().is_some_and(|e| e.contains(&file.display().to_string())), "{:?}", e);
    }

    #[test]
    fn json_path_takes_any_text_and_position(text in "[ -~\\n]{0,80}", line in 0usize..6, col in 0usize..90) {
        let _ = crate::json_path::path_at(&text, line, col);
    }
}
