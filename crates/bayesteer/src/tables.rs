//! The tables the pipelines write, one row per record and each cell filled
//! by its column: markdown for the READMEs (a header row, its rule, the
//! rows) and CSV (a header line, the lines).

/// One column of a table of `T`: its header and how a record fills it.
pub type Column<T> = (&'static str, fn(&T) -> String);

/// Appends the table of `rows` under `columns` to `out`, one line each:
/// `| a | b |`, `|---|---|`, then `| cell | cell |` per row.
pub fn markdown<'a, T: 'a>(
    out: &mut String,
    columns: &[Column<T>],
    rows: impl IntoIterator<Item = &'a T>,
) {
    line(out, columns.iter().map(|c| c.0.to_string()));
    out.push_str(&"|---".repeat(columns.len()));
    out.push_str("|\n");
    for r in rows {
        line(out, columns.iter().map(|c| c.1(r)));
    }
}

/// Appends the CSV of `rows` under `columns` to `out`: the headers, then a
/// line per row; the cells are written as the columns make them (a column
/// quotes what needs quoting).
pub fn csv<'a, T: 'a>(
    out: &mut String,
    columns: &[Column<T>],
    rows: impl IntoIterator<Item = &'a T>,
) {
    let headers: Vec<&str> = columns.iter().map(|c| c.0).collect();
    out.push_str(&headers.join(","));
    out.push('\n');
    for r in rows {
        let cells: Vec<String> = columns.iter().map(|c| c.1(r)).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
}

fn line(out: &mut String, cells: impl Iterator<Item = String>) {
    for c in cells {
        out.push_str("| ");
        out.push_str(&c);
        out.push(' ');
    }
    out.push_str("|\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_is_a_header_a_rule_and_a_row_per_record() {
        let columns: [Column<(u32, f64)>; 2] = [
            ("n", |r| r.0.to_string()),
            ("x m", |r| format!("{:.1}", r.1)),
        ];
        let mut s = String::new();
        markdown(&mut s, &columns, &[(1, 2.25), (3, 4.0)]);
        assert_eq!(s, "| n | x m |\n|---|---|\n| 1 | 2.2 |\n| 3 | 4.0 |\n");
        let mut s = String::new();
        csv(&mut s, &columns, &[(1, 2.25)]);
        assert_eq!(s, "n,x m\n1,2.2\n");
    }
}
