//! The deformed membrane for ParaView: VTK XML unstructured grids (`.vtu`) of the surface
//! of revolution, every field column as point data, and `.pvd` collections that list the
//! files of a history (or of a curve) with their times.
//!
//! The meridian (r(R), z(R)) of the fields is revolved about the axis in [`SEGMENTS`]
//! steps: a ring of points per reference radius (one point at the pole, R = 0), quads
//! between rings and triangles at the pole. Each point carries the values of its radius of
//! every column of [`Fields::columns`] (so columns the solver adds appear without change
//! here), `wrinkled`, 1 where the point wrinkles across the hoop direction and 0 elsewhere,
//! and `slack`, 1 where it has no tension at all (docs/model.md §6, as the solver decides
//! them: [`Fields::wrinkled_at`], [`Fields::slack_at`]).
//! Arrays are Float64, stored as base64 binary with a UInt32 byte count (VTK's `binary`
//! format, which ParaView, VTK and meshio read). No maintained Rust crate writes this
//! format in a stable release (vtkio's XML support is a pre-release), so this module does;
//! its tests check the schema and the round trip of the numbers.

use std::fmt::Write as _;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;
use hmem_solver::Fields;

/// Points around the axis on each ring.
pub const SEGMENTS: usize = 64;

/// The name of the collection file of a history or a curve.
pub const MEMBRANE_PVD: &str = "membrane.pvd";

/// The names of the point arrays of the wrinkled and the slack state.
pub const WRINKLED_ARRAY: &str = "wrinkled";
pub const SLACK_ARRAY: &str = "slack";

/// VTK cell types.
const VTK_TRIANGLE: u8 = 5;
const VTK_QUAD: u8 = 9;

/// The surface of revolution of one equilibrium's fields.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// x, y, z of each point (x = r cos θ, y = r sin θ).
    pub points: Vec<[f64; 3]>,
    /// The point indices of each cell (3 or 4).
    pub cells: Vec<Vec<usize>>,
    /// Point data: name and one value per point.
    pub arrays: Vec<(String, Vec<f64>)>,
}

impl Mesh {
    /// Revolves the meridian of `fields` in `segments` steps (at least 3).
    pub fn revolve(fields: &Fields, segments: usize) -> Mesh {
        let segments = segments.max(3);
        let mut points = Vec::new();
        // For each radius, the index of its first point and its number of points.
        let mut rings: Vec<(usize, usize)> = Vec::new();
        // For each point, the index of its radius.
        let mut radius_of = Vec::new();
        for (i, (&r, &z)) in fields.r.iter().zip(&fields.z).enumerate() {
            let start = points.len();
            if r == 0.0 {
                points.push([0.0, 0.0, z]);
                radius_of.push(i);
                rings.push((start, 1));
                continue;
            }
            for j in 0..segments {
                let theta = std::f64::consts::TAU * j as f64 / segments as f64;
                points.push([r * theta.cos(), r * theta.sin(), z]);
                radius_of.push(i);
            }
            rings.push((start, segments));
        }
        let mut cells = Vec::new();
        for w in rings.windows(2) {
            let ((a, na), (b, nb)) = (w[0], w[1]);
            for j in 0..segments {
                let k = (j + 1) % segments;
                match (na, nb) {
                    (1, 1) => {}
                    (1, _) => cells.push(vec![a, b + j, b + k]),
                    (_, 1) => cells.push(vec![a + j, b, a + k]),
                    _ => cells.push(vec![a + j, b + j, b + k, a + k]),
                }
            }
        }
        let mut arrays: Vec<(String, Vec<f64>)> = fields
            .columns()
            .into_iter()
            .map(|(name, values)| (name, radius_of.iter().map(|&i| values[i]).collect()))
            .collect();
        let flag = |at: &[bool]| -> Vec<f64> {
            radius_of
                .iter()
                .map(|&i| f64::from(u8::from(at.get(i).copied().unwrap_or(false))))
                .collect()
        };
        arrays.push((WRINKLED_ARRAY.to_string(), flag(fields.wrinkled_at())));
        arrays.push((SLACK_ARRAY.to_string(), flag(fields.slack_at())));
        Mesh {
            points,
            cells,
            arrays,
        }
    }

    /// The mesh as a VTK XML UnstructuredGrid file.
    pub fn to_vtu(&self) -> String {
        let mut out = String::new();
        out.push_str("<?xml version=\"1.0\"?>\n");
        out.push_str(
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt32\">\n",
        );
        out.push_str("  <UnstructuredGrid>\n");
        let _ = writeln!(
            out,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points.len(),
            self.cells.len()
        );
        out.push_str("      <PointData>\n");
        for (name, values) in &self.arrays {
            data_array(&mut out, name, 1, "Float64", &f64_bytes(values));
        }
        out.push_str("      </PointData>\n");
        out.push_str("      <Points>\n");
        let flat: Vec<f64> = self.points.iter().flatten().copied().collect();
        data_array(&mut out, "Points", 3, "Float64", &f64_bytes(&flat));
        out.push_str("      </Points>\n");
        out.push_str("      <Cells>\n");
        let connectivity: Vec<i64> = self.cells.iter().flatten().map(|&i| i as i64).collect();
        let mut offsets = Vec::with_capacity(self.cells.len());
        let mut end = 0i64;
        for c in &self.cells {
            end += c.len() as i64;
            offsets.push(end);
        }
        let types: Vec<u8> = self
            .cells
            .iter()
            .map(|c| if c.len() == 3 { VTK_TRIANGLE } else { VTK_QUAD })
            .collect();
        data_array(
            &mut out,
            "connectivity",
            1,
            "Int64",
            &i64_bytes(&connectivity),
        );
        data_array(&mut out, "offsets", 1, "Int64", &i64_bytes(&offsets));
        data_array(&mut out, "types", 1, "UInt8", &types);
        out.push_str("      </Cells>\n");
        out.push_str("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        out
    }
}

fn f64_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn i64_bytes(values: &[i64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// One `binary` DataArray: base64 of the UInt32 byte count followed by the data.
fn data_array(out: &mut String, name: &str, components: usize, kind: &str, bytes: &[u8]) {
    let mut block = (bytes.len() as u32).to_le_bytes().to_vec();
    block.extend_from_slice(bytes);
    let _ = writeln!(
        out,
        "        <DataArray type=\"{kind}\" Name=\"{}\" NumberOfComponents=\"{components}\" \
         format=\"binary\">{}</DataArray>",
        xml_attribute(name),
        STANDARD.encode(block)
    );
}

fn xml_attribute(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A ParaView collection: each file with its time (for a curve, its pole stretch).
pub fn pvd(entries: &[(f64, String)]) -> String {
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\"?>\n");
    out.push_str("<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n");
    out.push_str("  <Collection>\n");
    for (time, file) in entries {
        let _ = writeln!(
            out,
            "    <DataSet timestep=\"{time:?}\" part=\"0\" file=\"{}\"/>",
            xml_attribute(file)
        );
    }
    out.push_str("  </Collection>\n</VTKFile>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields() -> Fields {
        // A spherical cap of three radii: pole, middle, rim (σ2 < 0 at the rim).
        let mut f = Fields::default();
        f.radius = vec![0.0, 0.5, 1.0];
        f.r = vec![0.0, 0.55, 1.0];
        f.z = vec![0.4, 0.3, 0.0];
        f.phi = vec![0.0, 0.3, 0.6];
        f.lambda1 = vec![1.2, 1.15, 1.1];
        f.lambda2 = vec![1.2, 1.1, 1.0];
        f.lambda3 = vec![0.69, 0.79, 0.9];
        f.s1 = vec![0.5, 0.4, 0.3];
        f.s2 = vec![0.5, 0.3, -0.1];
        f.sigma1 = vec![0.6, 0.46, 0.33];
        f.sigma2 = vec![0.6, 0.33, -0.1];
        f
    }

    /// The decoded bytes of the DataArray `name`.
    fn array(xml: &str, name: &str) -> Vec<u8> {
        let start = xml.find(&format!("Name=\"{name}\"")).unwrap();
        let open = start + xml[start..].find('>').unwrap() + 1;
        let close = open + xml[open..].find("</DataArray>").unwrap();
        let block = STANDARD.decode(&xml[open..close]).unwrap();
        let n = u32::from_le_bytes(block[..4].try_into().unwrap()) as usize;
        assert_eq!(n, block.len() - 4, "{name}: the byte count is the data's");
        block[4..].to_vec()
    }

    fn f64s(bytes: &[u8]) -> Vec<f64> {
        bytes
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    #[test]
    fn the_pole_is_one_point_and_the_rings_are_revolved() {
        let m = Mesh::revolve(&fields(), 8);
        assert_eq!(m.points.len(), 1 + 8 + 8);
        assert_eq!(m.cells.len(), 8 + 8);
        assert!(m.cells[..8].iter().all(|c| c.len() == 3));
        assert!(m.cells[8..].iter().all(|c| c.len() == 4));
        // Every rim point is at radius k = r(1) in the ring plane.
        for p in &m.points[9..] {
            assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-15 && p[2] == 0.0);
        }
        assert_eq!(m.points[0], [0.0, 0.0, 0.4]);
        let names: Vec<&str> = m.arrays.iter().map(|(n, _)| n.as_str()).collect();
        let mut expected: Vec<String> = fields().columns().into_iter().map(|c| c.0).collect();
        expected.push(WRINKLED_ARRAY.into());
        expected.push(SLACK_ARRAY.into());
        assert_eq!(names, expected);
        let sigma2 = &m.arrays[10].1;
        assert_eq!(
            sigma2[..9],
            [0.6, 0.33, 0.33, 0.33, 0.33, 0.33, 0.33, 0.33, 0.33]
        );
    }

    #[test]
    fn the_wrinkled_points_are_the_solvers() {
        let scene = crate::parse_scene(
            r#"{"pressure": 0.2, "magnet": {"model": "qu2024", "coupling": 0.5},
                "output_points": 41, "tolerance": 1e-6}"#,
        )
        .unwrap();
        let report = hmem_solver::solve(&scene.to_problem().unwrap()).unwrap();
        let f = &report.equilibrium.fields;
        let m = Mesh::revolve(f, 8);
        let array = |name: &str| &m.arrays.iter().find(|(n, _)| n == name).unwrap().1;
        let (wrinkled, radius) = (array(WRINKLED_ARRAY), array("R"));
        let mut some = 0;
        for (w, r) in wrinkled.iter().zip(radius) {
            let i = f.radius.iter().position(|x| x == r).unwrap();
            assert_eq!(*w, f64::from(u8::from(f.wrinkled_at()[i])));
            some += usize::from(*w == 1.0);
        }
        assert!(some > 0, "the scene wrinkles near the rim");
        assert!(array(SLACK_ARRAY).iter().all(|&s| s == 0.0));
    }

    #[test]
    fn the_vtu_file_holds_the_numbers_exactly() {
        let m = Mesh::revolve(&fields(), 8);
        let xml = m.to_vtu();
        assert!(xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\""));
        assert!(xml.contains("<Piece NumberOfPoints=\"17\" NumberOfCells=\"16\">"));
        assert_eq!(xml.matches("<DataArray").count(), m.arrays.len() + 4);
        assert_eq!(xml.matches("</DataArray>").count(), m.arrays.len() + 4);
        let flat: Vec<f64> = m.points.iter().flatten().copied().collect();
        assert_eq!(f64s(&array(&xml, "Points")), flat);
        assert_eq!(f64s(&array(&xml, "sigma1")), m.arrays[9].1);
        let offsets: Vec<i64> = array(&xml, "offsets")
            .chunks(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(offsets.last(), Some(&(8 * 3 + 8 * 4)));
        assert_eq!(array(&xml, "types")[..9], [5, 5, 5, 5, 5, 5, 5, 5, 9]);
    }

    #[test]
    fn the_collection_lists_files_with_times() {
        let text = pvd(&[(0.0, "a.vtu".into()), (2.5, "b \"c\".vtu".into())]);
        assert!(text.contains("<DataSet timestep=\"0.0\" part=\"0\" file=\"a.vtu\"/>"));
        assert!(text.contains("timestep=\"2.5\" part=\"0\" file=\"b &quot;c&quot;.vtu\""));
    }
}
