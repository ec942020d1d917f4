//! An in-memory VTK PolyData piece (points, vertex and line cells, point and cell arrays)
//! and its serialisation as a VTK XML `.vtp` file, ASCII or inline base64 binary.

use super::base64::encode_into;
use std::fmt::Write;

/// How data arrays are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Encoding {
    /// Whitespace-separated text; `f64` in Rust's shortest round-trip form. Readable, larger.
    Ascii,
    /// VTK's inline `binary` format: base64 of a little-endian `UInt64` byte count, then
    /// base64 of the little-endian values. Exact and about half the size of ASCII.
    #[default]
    Base64,
}

/// The values of one data array.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// `Float64` values.
    F64(Vec<f64>),
    /// `Int64` values.
    I64(Vec<i64>),
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::I64(v) => v.len(),
        }
    }
    fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::I64(_) => "Int64",
        }
    }
}

/// A named data array with `components` values per tuple.
#[derive(Debug, Clone, PartialEq)]
pub struct DataArray {
    /// Array name as ParaView shows it.
    pub name: String,
    /// Components per tuple (1 scalar, 3 vector).
    pub components: usize,
    /// Values, tuple after tuple.
    pub values: Values,
}

impl DataArray {
    /// A scalar `Float64` array.
    pub fn scalars(name: &str, v: Vec<f64>) -> DataArray {
        DataArray { name: name.into(), components: 1, values: Values::F64(v) }
    }
    /// A scalar `Int64` array.
    pub fn integers(name: &str, v: Vec<i64>) -> DataArray {
        DataArray { name: name.into(), components: 1, values: Values::I64(v) }
    }
    /// A 3-component `Float64` array from 2D vectors (z = 0).
    pub fn vectors(name: &str, v: impl IntoIterator<Item = glam::DVec2>) -> DataArray {
        let values = v.into_iter().flat_map(|x| [x.x, x.y, 0.0]).collect();
        DataArray { name: name.into(), components: 3, values: Values::F64(values) }
    }
}

/// One PolyData piece. Points are 2D (written with z = 0); cells are vertices (one point
/// each) and lines (two points each).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PolyData {
    /// Point coordinates (m).
    pub points: Vec<glam::DVec2>,
    /// Vertex cells: one point index each.
    pub verts: Vec<u32>,
    /// Line cells: two point indices each.
    pub lines: Vec<[u32; 2]>,
    /// One tuple per point each.
    pub point_data: Vec<DataArray>,
    /// One tuple per cell each (vertices first, then lines, as VTK orders them).
    pub cell_data: Vec<DataArray>,
}

fn write_array(out: &mut String, name: Option<&str>, components: usize, values: &Values, enc: Encoding) {
    let _ = write!(out, "        <DataArray type=\"{}\"", values.type_name());
    if let Some(n) = name {
        let _ = write!(out, " Name=\"{}\"", xml_escape(n));
    }
    let format = match enc {
        Encoding::Ascii => "ascii",
        Encoding::Base64 => "binary",
    };
    let _ = write!(out, " NumberOfComponents=\"{components}\" format=\"{format}\">\n          ");
    match enc {
        Encoding::Ascii => match values {
            Values::F64(v) => v.iter().for_each(|x| {
                let _ = write!(out, "{x:?} ");
            }),
            Values::I64(v) => v.iter().for_each(|x| {
                let _ = write!(out, "{x} ");
            }),
        },
        Encoding::Base64 => {
            let bytes: Vec<u8> = match values {
                Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
                Values::I64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            };
            encode_into(&(bytes.len() as u64).to_le_bytes(), out);
            encode_into(&bytes, out);
        }
    }
    out.push_str("\n        </DataArray>\n");
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

impl PolyData {
    /// Checks that every array has one tuple per point or cell and that cells reference
    /// existing points; returns a description of the first problem.
    pub fn check(&self) -> Result<(), String> {
        let n = self.points.len();
        let cells = self.verts.len() + self.lines.len();
        for (what, arrays, count) in [("point", &self.point_data, n), ("cell", &self.cell_data, cells)] {
            for a in arrays {
                if a.components == 0 || a.values.len() != a.components * count {
                    return Err(format!(
                        "{what} array '{}' has {} values, expected {} x {count}",
                        a.name,
                        a.values.len(),
                        a.components
                    ));
                }
            }
        }
        let bad = self.verts.iter().chain(self.lines.iter().flatten()).find(|&&k| k as usize >= n);
        match bad {
            Some(k) => Err(format!("cell references point {k} of {n}")),
            None => Ok(()),
        }
    }

    /// The `.vtp` document.
    pub fn to_xml(&self, enc: Encoding) -> String {
        let mut out = String::with_capacity(64 * (self.points.len() + self.lines.len()) + 1024);
        out.push_str("<?xml version=\"1.0\"?>\n");
        out.push_str(
            "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
        );
        let _ = writeln!(
            out,
            "  <PolyData>\n    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" \
             NumberOfStrips=\"0\" NumberOfPolys=\"0\">",
            self.points.len(),
            self.verts.len(),
            self.lines.len()
        );
        for (tag, arrays) in [("PointData", &self.point_data), ("CellData", &self.cell_data)] {
            let _ = writeln!(out, "      <{tag}>");
            for a in arrays {
                write_array(&mut out, Some(&a.name), a.components, &a.values, enc);
            }
            let _ = writeln!(out, "      </{tag}>");
        }
        out.push_str("      <Points>\n");
        let xyz: Vec<f64> = self.points.iter().flat_map(|p| [p.x, p.y, 0.0]).collect();
        write_array(&mut out, Some("Points"), 3, &Values::F64(xyz), enc);
        out.push_str("      </Points>\n");
        let verts: Vec<i64> = self.verts.iter().map(|&k| k as i64).collect();
        let vert_offsets: Vec<i64> = (1..=verts.len() as i64).collect();
        let lines: Vec<i64> = self.lines.iter().flatten().map(|&k| k as i64).collect();
        let line_offsets: Vec<i64> = (1..=self.lines.len() as i64).map(|k| 2 * k).collect();
        for (tag, conn, offsets) in [("Verts", verts, vert_offsets), ("Lines", lines, line_offsets)] {
            let _ = writeln!(out, "      <{tag}>");
            write_array(&mut out, Some("connectivity"), 1, &Values::I64(conn), enc);
            write_array(&mut out, Some("offsets"), 1, &Values::I64(offsets), enc);
            let _ = writeln!(out, "      </{tag}>");
        }
        out.push_str("    </Piece>\n  </PolyData>\n</VTKFile>\n");
        out
    }
}
