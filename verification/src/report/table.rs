//! Markdown tables.

/// A markdown table built row by row.
#[derive(Clone, Debug)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Self {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        let row: Vec<String> = cells.into_iter().map(Into::into).collect();
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    /// The table in Markdown; a `|` inside a cell (|v − U|) is escaped, so that it does not
    /// split the cell.
    pub fn to_markdown(&self) -> String {
        let line = |cells: &[String]| {
            let cells: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
            format!("| {} |\n", cells.join(" | "))
        };
        let mut out = line(&self.header);
        out += &format!("|{}\n", "---|".repeat(self.header.len()));
        for r in &self.rows {
            out += &line(r);
        }
        out
    }
}

/// A table column: its header and the function that fills its cell for a row, kept together so
/// that a header and its value cannot drift apart.
pub struct Column<R> {
    pub header: &'static str,
    pub value: fn(&R) -> String,
}

/// Shorthand for a [`Column`].
pub const fn col<R>(header: &'static str, value: fn(&R) -> String) -> Column<R> {
    Column { header, value }
}

/// The table of `rows` with `columns`.
pub fn table_of<'a, R: 'a>(columns: &[Column<R>], rows: impl IntoIterator<Item = &'a R>) -> Table {
    let mut t = Table::new(columns.iter().map(|c| c.header));
    for r in rows {
        t.row(columns.iter().map(|c| (c.value)(r)));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_fill_their_own_cells() {
        let cols = [
            col("n", |r: &(u32, &str)| r.0.to_string()),
            col("name", |r: &(u32, &str)| r.1.to_string()),
        ];
        let t = table_of(&cols, &[(1, "a"), (2, "b")]);
        assert_eq!(
            t.to_markdown(),
            "| n | name |\n|---|---|\n| 1 | a |\n| 2 | b |\n"
        );
    }

    /// A `|` in a cell stays in its cell: every line has as many unescaped separators as the
    /// header has columns, plus one.
    #[test]
    fn a_pipe_in_a_cell_does_not_split_it() {
        let mut t = Table::new(["gate", "value"]);
        t.row(["R |φ_R − φ_L| / R", "0.24"]);
        let md = t.to_markdown();
        for line in md.lines() {
            let separators = line.replace("\\|", "").matches('|').count();
            assert_eq!(separators, 3, "{line}");
        }
        assert!(md.contains("R \\|φ_R − φ_L\\| / R"), "{md}");
    }
}
