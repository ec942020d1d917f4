//! The JSON path (`scales.quick.counts[2]`) at a line and column of a JSON text, so that a
//! study file's type errors (which `serde_json` reports by position) can name the field.

/// One level of nesting while scanning.
enum Frame {
    /// In an object; the key of the current member, once read.
    Object(Option<String>),
    /// In an array; the index of the current element.
    Array(usize),
}

/// The path of the innermost member or element that contains position (`line`, `column`),
/// both 1-based as `serde_json` reports them; `""` at the top level.
pub fn path_at(text: &str, line: usize, column: usize) -> String {
    let mut stack: Vec<Frame> = Vec::new();
    let (mut l, mut c) = (1usize, 0usize);
    let mut chars = text.chars().peekable();
    let mut expect_key = false;
    while let Some(ch) = chars.next() {
        if ch == '\n' {
            l += 1;
            c = 0;
        } else {
            c += 1;
        }
        if l > line || (l == line && c >= column) {
            break;
        }
        match ch {
            '{' => {
                stack.push(Frame::Object(None));
                expect_key = true;
            }
            '[' => {
                stack.push(Frame::Array(0));
                expect_key = false;
            }
            '}' | ']' => {
                stack.pop();
                expect_key = false;
            }
            ',' => match stack.last_mut() {
                Some(Frame::Array(i)) => *i += 1,
                Some(Frame::Object(k)) => {
                    *k = None;
                    expect_key = true;
                }
                None => {}
            },
            '"' => {
                let mut s = String::new();
                while let Some(d) = chars.next() {
                    c += 1;
                    match d {
                        '\\' => {
                            if let Some(e) = chars.next() {
                                c += 1;
                                s.push(e);
                            }
                        }
                        '"' => break,
                        '\n' => {
                            l += 1;
                            c = 0;
                            s.push(d);
                        }
                        _ => s.push(d),
                    }
                }
                if expect_key {
                    if let Some(Frame::Object(k)) = stack.last_mut() {
                        *k = Some(s);
                    }
                    expect_key = false;
                }
            }
            _ => {}
        }
    }
    let mut out = String::new();
    for f in &stack {
        match f {
            Frame::Object(Some(k)) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Frame::Object(None) => {}
            Frame::Array(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::path_at;

    #[test]
    fn finds_nested_members_and_elements() {
        let text =
            "{\n  \"a\": 1,\n  \"scales\": {\"quick\": {\"counts\": [10, -20, 30]}},\n  \"b\": \"x,]\"\n}";
        // Line 3, the column just after "-20".
        let col = text.lines().nth(2).unwrap().find("-20").unwrap() + 4;
        assert_eq!(path_at(text, 3, col), "scales.quick.counts[1]");
        assert_eq!(path_at(text, 2, 9), "a");
        let col_b = text.lines().nth(3).unwrap().find("x,]").unwrap() + 4;
        assert_eq!(path_at(text, 4, col_b), "b");
        assert_eq!(path_at(text, 1, 1), "");
    }
}
