//! VTK XML files for ParaView (docs/outputs.md, "ParaView"): one PolyData file (`.vtp`) per
//! frame, the wall as triangles and the fluid as vertices over one set of points with their
//! point data, and a collection (`.pvd`) that lists the files with their simulated times.
//!
//! Arrays are written inline as base64 of a little-endian UInt64 byte count followed by the
//! values (`format="binary"`, `header_type="UInt64"`): exact float64 values, NaN included, at
//! about half the size of text. The bytes depend on the frame alone (no time stamp, no host),
//! so the same frame always gives the same file.

use std::fmt::Write as _;

/// The values of one point-data array: one value per point, or three per point for a vector.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    F64(Vec<f64>),
    I32(Vec<i32>),
    U8(Vec<u8>),
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::I32(v) => v.len(),
            Values::U8(v) => v.len(),
        }
    }

    fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::I32(_) => "Int32",
            Values::U8(_) => "UInt8",
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::U8(v) => v.clone(),
        }
    }
}

/// A named point-data array of `components` values per point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointArray {
    pub name: String,
    pub components: usize,
    pub values: Values,
}

/// One frame as PolyData: `points` (wall first, then fluid), the wall's `triangles` (indices
/// into `points`), the fluid's `verts` (one vertex cell per index), and the point data.
#[derive(Clone, Debug, Default)]
pub struct PolyData {
    pub points: Vec<[f64; 3]>,
    pub verts: Vec<u32>,
    pub triangles: Vec<[u32; 3]>,
    pub point_data: Vec<PointArray>,
}

impl PolyData {
    /// Checks that every index names a point and every array has one tuple per point.
    pub fn check(&self) -> Result<(), String> {
        let n = self.points.len();
        if let Some(i) = self
            .verts
            .iter()
            .chain(self.triangles.iter().flatten())
            .find(|&&i| i as usize >= n)
        {
            return Err(format!("index {i} is past the {n} points"));
        }
        for a in &self.point_data {
            if a.components == 0 || a.values.len() != a.components * n {
                return Err(format!(
                    "array `{}`: {} values for {n} points of {} components",
                    a.name,
                    a.values.len(),
                    a.components
                ));
            }
        }
        Ok(())
    }

    /// The `.vtp` file (VTK XML PolyData, version 1.0).
    pub fn to_vtp(&self) -> String {
        let n = self.points.len();
        let mut s = String::with_capacity(64 + n * 120);
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str(
            "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
        );
        s.push_str("  <PolyData>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">",
            self.verts.len(),
            self.triangles.len()
        );
        s.push_str("      <PointData>\n");
        for a in &self.point_data {
            data_array(&mut s, &a.name, a.components, &a.values);
        }
        s.push_str("      </PointData>\n");
        s.push_str("      <Points>\n");
        let xyz = Values::F64(self.points.iter().flatten().copied().collect());
        data_array(&mut s, "Points", 3, &xyz);
        s.push_str("      </Points>\n");
        let verts: Vec<i64> = self.verts.iter().map(|&i| i as i64).collect();
        let offsets: Vec<i64> = (1..=verts.len() as i64).collect();
        cells(&mut s, "Verts", &verts, &offsets);
        let tris: Vec<i64> = self.triangles.iter().flatten().map(|&i| i as i64).collect();
        let offsets: Vec<i64> = (1..=self.triangles.len() as i64).map(|k| 3 * k).collect();
        cells(&mut s, "Polys", &tris, &offsets);
        s.push_str("    </Piece>\n  </PolyData>\n</VTKFile>\n");
        s
    }
}

/// One `<DataArray>` of point data or points.
fn data_array(s: &mut String, name: &str, components: usize, values: &Values) {
    let _ = write!(
        s,
        "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{components}\" format=\"binary\">",
        values.type_name(),
        xml_escape(name)
    );
    s.push_str(&binary(&values.bytes()));
    s.push_str("</DataArray>\n");
}

/// A cell section (`Verts`, `Polys`): connectivity and the end offset of every cell.
fn cells(s: &mut String, section: &str, connectivity: &[i64], offsets: &[i64]) {
    let _ = writeln!(s, "      <{section}>");
    for (name, v) in [("connectivity", connectivity), ("offsets", offsets)] {
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        let _ = write!(
            s,
            "        <DataArray type=\"Int64\" Name=\"{name}\" format=\"binary\">"
        );
        s.push_str(&binary(&bytes));
        s.push_str("</DataArray>\n");
    }
    let _ = writeln!(s, "      </{section}>");
}

/// Inline binary data as VTK reads it: base64 of the byte count (UInt64) and the bytes, one
/// stream.
fn binary(data: &[u8]) -> String {
    let mut raw = Vec::with_capacity(8 + data.len());
    raw.extend_from_slice(&(data.len() as u64).to_le_bytes());
    raw.extend_from_slice(data);
    base64(&raw)
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(data: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The `.pvd` collection: one `DataSet` per (simulated time [s], file relative to the `.pvd`).
/// A time is written in the shortest form that reads back as the same float64.
pub fn pvd(datasets: &[(f64, String)]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    s.push_str("  <Collection>\n");
    for (t, file) in datasets {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
            xml_escape(file)
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_is_rfc_4648() {
        // the RFC's test vectors
        for (raw, enc) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(raw.as_bytes()), enc);
        }
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn times_read_back_exactly() {
        for t in [0.0, 1e-6, 2.000000000000001e-6, 1.0 / 3.0 * 1e-5, 123.5] {
            let text = pvd(&[(t, "f.vtp".into())]);
            let start = text.find("timestep=\"").unwrap() + 10;
            let end = start + text[start..].find('"').unwrap();
            assert_eq!(text[start..end].parse::<f64>().unwrap(), t);
        }
    }

    #[test]
    fn a_piece_counts_its_points_and_cells_and_checks_its_indices() {
        let mut pd = PolyData {
            points: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            verts: vec![3],
            triangles: vec![[0, 1, 2]],
            point_data: vec![PointArray {
                name: "kind".into(),
                components: 1,
                values: Values::U8(vec![0, 0, 0, 1]),
            }],
        };
        pd.check().unwrap();
        let vtp = pd.to_vtp();
        assert!(vtp.contains("NumberOfPoints=\"4\" NumberOfVerts=\"1\""));
        assert!(vtp.contains("NumberOfPolys=\"1\""));
        // the same frame, the same bytes
        assert_eq!(vtp, pd.clone().to_vtp());
        pd.triangles.push([1, 2, 4]);
        assert!(pd.check().unwrap_err().contains("index 4"));
        pd.triangles.pop();
        pd.point_data[0].values = Values::U8(vec![0, 0, 0]);
        assert!(pd.check().unwrap_err().contains("`kind`"));
    }
}
