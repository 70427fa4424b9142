//! A VTK XML unstructured-grid (`.vtu`) writer with the arrays in one appended raw block, as
//! ParaView writes its own files: `<AppendedData encoding="raw">_` followed, for each array in
//! the order of the header, by its byte count (UInt64, the file's `header_type`) and its values,
//! little-endian. Nothing is base64-encoded or formatted as text, so a frame costs about one
//! copy of its bytes (vtkio 0.6, which reads such files, writes only inline base64, which took
//! 0.12–0.5 s for a 100k-particle frame). Tested by reading frames back with vtkio.

use std::fmt::Write as _;

/// The values of one array (little-endian on disk whatever the machine).
pub enum Values<'a> {
    F64(&'a [f64]),
    I64(&'a [i64]),
    I32(&'a [i32]),
    U8(&'a [u8]),
}

impl Values<'_> {
    fn vtk_type(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::I64(_) => "Int64",
            Values::I32(_) => "Int32",
            Values::U8(_) => "UInt8",
        }
    }

    fn byte_len(&self) -> usize {
        match self {
            Values::F64(v) => 8 * v.len(),
            Values::I64(v) => 8 * v.len(),
            Values::I32(v) => 4 * v.len(),
            Values::U8(v) => v.len(),
        }
    }

    fn append_to(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&(self.byte_len() as u64).to_le_bytes());
        match self {
            Values::F64(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::I64(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::I32(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::U8(v) => out.extend_from_slice(v),
        }
    }
}

/// A named point-data array with `components` values per point.
pub struct PointArray<'a> {
    pub name: &'a str,
    pub components: usize,
    pub values: Values<'a>,
}

/// The bytes of a `.vtu` file of `points` (x, y, z per point) as vertex cells, with the given
/// point data and `title` as an XML comment.
pub fn vtu_appended(points: &[f64], point_data: &[PointArray], title: &str) -> Vec<u8> {
    let n = points.len() / 3;
    let connectivity: Vec<i64> = (0..n as i64).collect();
    let offsets: Vec<i64> = (1..=n as i64).collect();
    let types = vec![1u8; n]; // VTK_VERTEX
    let mut offset = 0usize;
    let mut array = |xml: &mut String, name: &str, components: usize, values: &Values| {
        let _ = writeln!(
            xml,
            "        <DataArray type=\"{}\" Name=\"{name}\" NumberOfComponents=\"{components}\" \
             format=\"appended\" offset=\"{offset}\"/>",
            values.vtk_type()
        );
        offset += 8 + values.byte_len();
    };
    let mut xml = String::new();
    let _ = write!(
        xml,
        "<?xml version=\"1.0\"?>\n<!-- {} -->\n<VTKFile type=\"UnstructuredGrid\" \
         version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  \
         <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n      \
         <Points>\n",
        title.replace("--", "-")
    );
    array(&mut xml, "Points", 3, &Values::F64(points));
    xml += "      </Points>\n      <Cells>\n";
    let cells = [
        ("connectivity", Values::I64(&connectivity)),
        ("offsets", Values::I64(&offsets)),
        ("types", Values::U8(&types)),
    ];
    for (name, values) in &cells {
        array(&mut xml, name, 1, values);
    }
    xml += "      </Cells>\n      <PointData>\n";
    for a in point_data {
        array(&mut xml, a.name, a.components, &a.values);
    }
    xml += "      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n  \
            <AppendedData encoding=\"raw\">\n   _";
    let mut out = Vec::with_capacity(xml.len() + offset + 64);
    out.extend_from_slice(xml.as_bytes());
    Values::F64(points).append_to(&mut out);
    for (_, values) in &cells {
        values.append_to(&mut out);
    }
    for a in point_data {
        a.values.append_to(&mut out);
    }
    out.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtkio::model::{Attribute, DataSet, Piece};

    /// A frame read back by an independent reader (vtkio's XML parser, which follows VTK's
    /// appended-data layout) gives the written arrays bit for bit, with their names, types and
    /// component counts, and vertex cells.
    #[test]
    fn appended_raw_frames_read_back_bitwise() {
        let n = 7;
        let points: Vec<f64> = (0..3 * n).map(|k| (k as f64).sin() * 1e-3).collect();
        let vel: Vec<f64> = (0..3 * n).map(|k| -(k as f64) / 3.0).collect();
        let rho: Vec<f64> = (0..n).map(|k| 1000.0 + k as f64 * f64::EPSILON).collect();
        let ids: Vec<i64> = (0..n as i64).map(|k| k * 1_000_000_007).collect();
        let kind: Vec<i32> = (0..n as i32).map(|k| k % 2).collect();
        let bytes = vtu_appended(
            &points,
            &[
                PointArray {
                    name: "id",
                    components: 1,
                    values: Values::I64(&ids),
                },
                PointArray {
                    name: "kind",
                    components: 1,
                    values: Values::I32(&kind),
                },
                PointArray {
                    name: "velocity",
                    components: 3,
                    values: Values::F64(&vel),
                },
                PointArray {
                    name: "rho",
                    components: 1,
                    values: Values::F64(&rho),
                },
            ],
            "a -- test",
        );
        let vtk = vtkio::Vtk::parse_xml(&bytes[..]).expect("vtkio reads the frame");
        let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
            panic!("not an unstructured grid");
        };
        let Piece::Inline(piece) = pieces.into_iter().next().expect("one piece") else {
            panic!("not an inline piece");
        };
        assert_eq!(piece.points.clone().into_vec::<f64>().unwrap(), points);
        assert_eq!(piece.cells.types.len(), n);
        assert!(piece
            .cells
            .types
            .iter()
            .all(|t| *t == vtkio::model::CellType::Vertex));
        let arrays: Vec<(String, usize, vtkio::IOBuffer)> = piece
            .data
            .point
            .into_iter()
            .map(|a| match a {
                Attribute::DataArray(d) => (d.name, d.elem.num_comp() as usize, d.data),
                Attribute::Field { name, .. } => panic!("field {name}"),
            })
            .collect();
        let names: Vec<&str> = arrays.iter().map(|a| a.0.as_str()).collect();
        assert_eq!(names, ["id", "kind", "velocity", "rho"]);
        let comps: Vec<usize> = arrays.iter().map(|a| a.1).collect();
        assert_eq!(comps, [1, 1, 3, 1]);
        let mut it = arrays.into_iter().map(|a| a.2);
        assert_eq!(it.next().unwrap().into_vec::<i64>().unwrap(), ids);
        assert_eq!(it.next().unwrap().into_vec::<i32>().unwrap(), kind);
        assert_eq!(it.next().unwrap().into_vec::<f64>().unwrap(), vel);
        assert_eq!(it.next().unwrap().into_vec::<f64>().unwrap(), rho);
    }
}
