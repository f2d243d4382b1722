//! Tidy checks over the repository's files, in the manner of rust-analyzer's
//! `xtask/src/tidy.rs`: ordinary tests, run by `cargo test --workspace`, each of which lists
//! every violation as `file:line: what` before failing.
//!
//! - every Rust file under `crates/` and `xtask/` (library and binary modules, test, bench
//!   and example crates) starts with a `//!` doc comment;
//! - no issue numbers in code, comments, docs or CI (`.rs`, `.md`, `.py`, `.sh`, `.toml`,
//!   `.ci/run`): no tracker reference by number and no "the current one" by demonstrative
//!   (the exact patterns are in `cites_an_issue`); say what is meant instead;
//! - no path outside the repository in any text file: the repository stands on its own.
//!
//! The files are those git knows (tracked, and untracked but not ignored, so that a new file
//! is checked before it is committed); without git, the tree without `target/` and `.git/`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root (the parent of `xtask/`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask/ has a parent")
        .to_path_buf()
}

/// The repository's files, relative to the root, sorted.
fn files() -> Vec<PathBuf> {
    let root = root();
    let git = Command::new("git")
        .args([
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
        ])
        .current_dir(&root)
        .output();
    let mut files: Vec<PathBuf> = match git {
        Ok(out) if out.status.success() => String::from_utf8_lossy(&out.stdout)
            .split('\0')
            .filter(|s| !s.is_empty())
            .map(PathBuf::from)
            .collect(),
        _ => {
            let mut files = Vec::new();
            walk(&root, Path::new(""), &mut files);
            files
        }
    };
    // A file deleted in the work tree but still in the index is not checked.
    files.retain(|f| root.join(f).is_file());
    files.sort();
    files.dedup();
    files
}

fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let rel = dir.join(&name);
        if dir.as_os_str().is_empty() && (name == "target" || name == ".git") {
            continue;
        }
        match entry.file_type() {
            Ok(t) if t.is_dir() => walk(root, &rel, out),
            Ok(t) if t.is_file() => out.push(rel),
            _ => {}
        }
    }
}

/// The text of a file, or `None` if it is not UTF-8 text (images, fonts, ...).
fn text(file: &Path) -> Option<String> {
    let bytes = std::fs::read(root().join(file)).ok()?;
    if bytes.contains(&0) {
        return None;
    }
    String::from_utf8(bytes).ok()
}

fn has_extension(file: &Path, extensions: &[&str]) -> bool {
    file.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| extensions.contains(&e))
}

/// Fails listing the violations, one `file:line: what` per line.
fn report(check: &str, violations: &[String]) {
    if !violations.is_empty() {
        panic!(
            "tidy: {check}: {} violation(s)\n{}\n",
            violations.len(),
            violations.join("\n")
        );
    }
}

#[test]
fn rust_files_start_with_a_doc_comment() {
    let mut bad = Vec::new();
    for file in files() {
        let in_crates = file.starts_with("crates") || file.starts_with("xtask");
        if !in_crates || !has_extension(&file, &["rs"]) {
            continue;
        }
        let Some(text) = text(&file) else { continue };
        if !text.starts_with("//!") {
            bad.push(format!(
                "{}:1: does not start with a `//!` doc comment saying what the module is",
                file.display()
            ));
        }
    }
    report("module docs", &bad);
}

/// A byte of a word (`\w`): ASCII alphanumerics, `_`, and any byte of a non-ASCII character
/// (letters, mostly).
fn is_word(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b >= 0x80
}

/// Whether `line` cites a tracker entry: the word (singular or plural, any case, at a word
/// start), one space, an optional `#` and a digit; or the demonstrative "this" before the
/// word, as whole words.
fn cites_an_issue(line: &str) -> bool {
    let lower = line.to_ascii_lowercase();
    let s = lower.as_bytes();
    let boundary_before = |i: usize| i == 0 || !is_word(s[i - 1]);
    let mut from = 0;
    while let Some(at) = lower[from..].find("issue") {
        let i = from + at;
        from = i + 1;
        if !boundary_before(i) {
            continue;
        }
        // "issue", an optional "s", one space, an optional '#', then a digit.
        let mut j = i + "issue".len();
        if s.get(j) == Some(&b's') {
            j += 1;
        }
        if s.get(j) != Some(&b' ') {
            continue;
        }
        j += 1;
        if s.get(j) == Some(&b'#') {
            j += 1;
        }
        if s.get(j).is_some_and(|b| b.is_ascii_digit()) {
            return true;
        }
    }
    let phrase = ["this", "issue"].join(" ");
    let mut from = 0;
    while let Some(at) = lower[from..].find(&phrase) {
        let i = from + at;
        from = i + 1;
        let end = i + phrase.len();
        if boundary_before(i) && s.get(end).is_none_or(|&b| !is_word(b)) {
            return true;
        }
    }
    false
}

#[test]
fn no_issue_numbers() {
    let mut bad = Vec::new();
    for file in files() {
        let checked =
            has_extension(&file, &["rs", "md", "py", "sh", "toml"]) || file == Path::new(".ci/run");
        if !checked {
            continue;
        }
        let Some(text) = text(&file) else { continue };
        for (n, line) in text.lines().enumerate() {
            if cites_an_issue(line) {
                bad.push(format!(
                    "{}:{}: cites an issue (say what is meant instead): {}",
                    file.display(),
                    n + 1,
                    line.trim()
                ));
            }
        }
    }
    report("issue numbers", &bad);
}

/// Paths that lead outside the repository. Spelt in pieces so that this file does not match.
fn outside_paths() -> [String; 4] {
    [
        ["..", "shared"].join("/"),
        ["shared", "notes"].join("/"),
        ["shared", "paper"].join("/"),
        ["", "work", ""].join("/"),
    ]
}

#[test]
fn no_paths_outside_the_repository() {
    let needles = outside_paths();
    let mut bad = Vec::new();
    for file in files() {
        let Some(text) = text(&file) else { continue };
        for (n, line) in text.lines().enumerate() {
            for needle in &needles {
                if line.contains(needle.as_str()) {
                    bad.push(format!(
                        "{}:{}: `{needle}` is outside the repository: {}",
                        file.display(),
                        n + 1,
                        line.trim()
                    ));
                }
            }
        }
    }
    report("paths outside the repository", &bad);
}

#[test]
fn the_issue_matcher() {
    let issue = "issue";
    for yes in [
        format!("see {issue} 12"),
        format!("See {issue}s #3 and 4"),
        format!("({}S 7)", issue.to_uppercase()),
        format!("{issue} #40: fixed"),
        format!("as in this {issue}."),
        format!("This {issue}"),
    ] {
        assert!(cites_an_issue(&yes), "{yes}");
    }
    for no in [
        format!("re{issue} 12"),
        format!("the {issue} is 12"),
        format!("{issue}#12"),
        format!("{issue}  12"),
        format!("this {issue}s"),
        format!("in this {issue}_x"),
        format!("t{issue} 3"),
    ] {
        assert!(!cites_an_issue(&no), "{no}");
    }
}
