//! Builds the paper's scenes (`fixtures/scenes/paper/*.json`) into the crate, so that
//! `hmem figures` finds them wherever it runs: writes `$OUT_DIR/paper_scenes.rs`, a table of
//! (file name, `include_str!` of the file), sorted by name.

use std::path::{Path, PathBuf};

fn main() -> std::io::Result<()> {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").map_err(std::io::Error::other)?;
    let dir = Path::new(&manifest).join("../../fixtures/scenes/paper");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    let mut code = String::from("&[\n");
    for file in &files {
        let name = file
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| std::io::Error::other("a scene file name that is not UTF-8"))?;
        let path = file.canonicalize()?;
        code.push_str(&format!(
            "    ({name:?}, include_str!({:?})),\n",
            path.display().to_string()
        ));
        println!("cargo:rerun-if-changed={}", file.display());
    }
    code.push_str("]\n");
    let out = std::env::var("OUT_DIR").map_err(std::io::Error::other)?;
    std::fs::write(Path::new(&out).join("paper_scenes.rs"), code)
}
