//! Prints, as JSON, the digest of every committed record in a folder with the fields that a
//! record upgrade may change left out (`dem_study::records::run_digests`). Taken before an
//! upgrade and committed, it lets a test prove that the upgraded records equal the old ones
//! in every old field.
//!
//! `cargo run --release -p dem-study --example record_digests -- studies/results/<folder>`

fn main() -> std::process::ExitCode {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: record_digests <records folder>");
        return std::process::ExitCode::FAILURE;
    };
    match dem_study::records::run_digests(std::path::Path::new(&dir)) {
        Ok(d) => {
            println!("{}", serde_json::to_string_pretty(&d).expect("a map of strings serialises"));
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::ExitCode::FAILURE
        }
    }
}
