//! Drawing: a small figure written as PNG and SVG (the PNG decodes to the right size), the
//! errors a user can cause, and a volume map drawn from a scene in a temporary directory.

use std::fs;
use std::path::{Path, PathBuf};

use hmem_figures::render::{PNG_SCALE, figure_size};
use hmem_figures::{FigureError, Resolution, Scenes, compute, figure, make, select};

fn scene_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes/paper")
}

fn png_size(file: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(fs::File::open(file).unwrap());
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("the PNG decodes");
    // Not blank: some pixels are not white.
    assert!(buf.iter().any(|&b| b < 200), "{} is blank", file.display());
    (info.width, info.height)
}

#[test]
fn a_small_figure_is_written_as_png_and_svg() {
    let out = tempfile::tempdir().unwrap();
    let fig = figure("fig06").unwrap();
    let made = make(
        &fig,
        &Scenes::Dir(scene_dir()),
        out.path(),
        &Resolution::quick(),
    )
    .unwrap();
    let png = out.path().join("fig06.png");
    let svg = out.path().join("fig06.svg");
    assert_eq!(made.files, vec![png.clone(), svg.clone()]);
    let (w, h) = figure_size(&made.values);
    let scale = |x: u32| (x as f64 * PNG_SCALE).round() as u32;
    assert_eq!(png_size(&png), (scale(w), scale(h)));
    let text = fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains(&format!("width=\"{w}\"")));
    // Axis labels in the paper's notation, and a curve.
    assert!(text.contains("z*") && text.contains("p*"), "axis labels");
    assert!(text.contains("<polyline"), "a curve");
}

#[test]
fn a_volume_map_with_missing_points_is_drawn() {
    // The Fig. 19 base scenes, with a pressure range reaching past the limit pressure.
    let dir = tempfile::tempdir().unwrap();
    for file in ["fig19_base.json", "fig19_base_plus.json"] {
        fs::copy(scene_dir().join(file), dir.path().join(file)).unwrap();
    }
    let mut fig = figure("fig19").unwrap();
    if let hmem_figures::catalog::Content::VolumeMap(m) = &mut fig.panels[0].content {
        m.pressures.end = 2.2;
        m.fields = hmem_figures::catalog::Range {
            start: -0.02,
            end: 0.02,
            points: 3,
        };
    }
    let values = compute(
        &fig,
        &Scenes::Dir(dir.path().to_path_buf()),
        &Resolution::quick(),
    )
    .unwrap();
    let hmem_figures::Plotted::Map(map) = &values.panels[0].content else {
        panic!("a map")
    };
    assert!(
        map.volume
            .iter()
            .all(|row| row[0].is_finite() && !row[6].is_finite())
    );
    let files = hmem_figures::render(&values, dir.path()).unwrap();
    assert!(files.iter().all(|f| fs::metadata(f).unwrap().len() > 1000));
}

#[test]
fn a_missing_or_invalid_scene_is_an_input_error() {
    let fig = figure("fig06").unwrap();
    let empty = tempfile::tempdir().unwrap();
    let e = compute(
        &fig,
        &Scenes::Dir(empty.path().to_path_buf()),
        &Resolution::quick(),
    )
    .unwrap_err();
    assert!(
        matches!(e, FigureError::Scene { .. }) && e.is_input_error(),
        "{e}"
    );
    assert!(e.to_string().contains("fig06_base.json"), "{e}");

    fs::write(
        empty.path().join("fig06_base.json"),
        r#"{"pressure": 0.3, "prestretch": 0.5}"#,
    )
    .unwrap();
    let e = compute(
        &fig,
        &Scenes::Dir(empty.path().to_path_buf()),
        &Resolution::quick(),
    )
    .unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("prestretch"),
        "{e}"
    );

    // A sweep over the applied field needs a magnet in tesla.
    for file in ["fig19_base.json", "fig19_base_plus.json"] {
        fs::write(empty.path().join(file), r#"{"pressure": 0.3}"#).unwrap();
    }
    let e = compute(
        &figure("fig19").unwrap(),
        &Scenes::Dir(empty.path().to_path_buf()),
        &Resolution::quick(),
    )
    .unwrap_err();
    assert!(
        matches!(e, FigureError::Unsuitable { .. }) && e.is_input_error(),
        "{e}"
    );
}

#[test]
fn figures_are_selected_by_id() {
    let all = select(None).unwrap();
    assert_eq!(all.len(), 16, "14 of the paper, models, wrinkling");
    let some = select(Some(&["fig19".into(), "fig08".into()])).unwrap();
    assert_eq!(
        some.iter().map(|f| f.id).collect::<Vec<_>>(),
        ["fig08", "fig19"]
    );
    let e = select(Some(&["fig07".into()])).unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("fig05, fig06"),
        "{e}"
    );
}

#[test]
fn every_scene_of_the_catalog_exists() {
    for fig in select(None).unwrap() {
        for file in fig.scene_files() {
            assert!(scene_dir().join(file).is_file(), "{}: {file}", fig.id);
        }
    }
}

/// The scenes built into hmem are the files of `fixtures/scenes/paper/`, every one and as
/// they are, so that `hmem figures` run from anywhere computes what the repository holds.
#[test]
fn the_built_in_scenes_are_the_fixtures() {
    let mut files: Vec<String> = fs::read_dir(scene_dir())
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "json").then(|| p.file_name()?.to_str().map(String::from))?
        })
        .collect();
    files.sort();
    let built_in: Vec<&str> = Scenes::built_in().collect();
    assert_eq!(built_in, files);
    for file in &files {
        let from_disk = hmem_io::load_scene(scene_dir().join(file)).unwrap();
        assert_eq!(Scenes::BuiltIn.load(file).unwrap(), from_disk, "{file}");
    }
    let missing = Scenes::BuiltIn.load("fig99.json").unwrap_err();
    assert!(missing.to_string().contains("fig99.json"), "{missing}");
}
