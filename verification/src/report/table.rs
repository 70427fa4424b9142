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

    pub fn to_markdown(&self) -> String {
        let mut out = format!("| {} |\n", self.header.join(" | "));
        out += &format!("|{}\n", "---|".repeat(self.header.len()));
        for r in &self.rows {
            out += &format!("| {} |\n", r.join(" | "));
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
}
