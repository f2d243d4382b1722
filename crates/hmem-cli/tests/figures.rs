//! `hmem figures` end to end: PNG and SVG written with a summary line per figure, from any
//! directory (the scenes are built in), exit status 2 for an unknown figure or a missing
//! scene.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn hmem(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hmem"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("hmem runs")
}

fn repository() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn figures_are_written_with_a_summary_line_each() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().to_str().unwrap();
    let o = hmem(
        &["figures", "--quick", "--only", "fig06,fig08", "--out", dir],
        &repository(),
    );
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    for id in ["fig06", "fig08"] {
        for ext in ["png", "svg"] {
            let f = out.path().join(format!("{id}.{ext}"));
            assert!(
                std::fs::metadata(&f).unwrap().len() > 1000,
                "{}",
                f.display()
            );
        }
    }
    assert!(err.contains("fig06: 1 panel(s), 1 curve(s)"), "{err}");
    assert!(
        err.contains("equilibrium lost: p* = 1.0 at t* = 12.7"),
        "{err}"
    );
    assert!(err.contains("2 figure(s) in"), "{err}");
    assert!(!out.path().join("fig05.png").exists());
}

#[test]
fn an_unknown_figure_or_a_missing_scene_is_exit_status_2() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("figs");
    let dir = dir.to_str().unwrap();
    let o = hmem(&["figures", "--only", "fig07", "--out", dir], &repository());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown figure `fig07`"),
        "{}",
        stderr(&o)
    );

    let scenes = tempfile::tempdir().unwrap();
    let o = hmem(
        &[
            "figures",
            "--only",
            "fig06",
            "--out",
            dir,
            "--scenes",
            scenes.path().to_str().unwrap(),
        ],
        &repository(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("fig06_base.json"), "{}", stderr(&o));
}

#[test]
fn figures_run_outside_the_repository_with_their_built_in_scenes() {
    let elsewhere = tempfile::tempdir().unwrap();
    let o = hmem(
        &["figures", "--quick", "--only", "fig06", "--out", "figs"],
        elsewhere.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(elsewhere.path().join("figs/fig06.png").is_file());
}
