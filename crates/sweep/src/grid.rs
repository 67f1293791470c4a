//! A metric of a results table laid out over two of its axes, for a heat map.

use crate::error::{Error, Result};
use crate::table::Table;

/// The cells of a heat map: one per pair of values of the two axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The x axis's column (a name path).
    pub x: String,
    /// The y axis's column.
    pub y: String,
    /// The metric's column.
    pub metric: String,
    /// The x values, in order (numerically when they are numbers).
    pub xs: Vec<String>,
    /// The y values, in order.
    pub ys: Vec<String>,
    /// The metric at (xs\[i\], ys\[j\]) in entry `j * xs.len() + i`: None where
    /// the run has no such value (a solver failure).
    pub values: Vec<Option<f64>>,
    /// The status at each cell; None where the table has no point.
    pub statuses: Vec<Option<String>>,
}

/// The distinct cells of a column in order: numerically when all are numbers,
/// else as they first appear.
fn levels(table: &Table, column: usize) -> Vec<String> {
    let mut seen: Vec<String> = Vec::new();
    for row in &table.rows {
        if !seen.contains(&row[column]) {
            seen.push(row[column].clone());
        }
    }
    let numbers: Option<Vec<f64>> = seen.iter().map(|s| s.parse().ok()).collect();
    if let Some(numbers) = numbers {
        let mut pairs: Vec<(f64, String)> = numbers.into_iter().zip(seen).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        seen = pairs.into_iter().map(|(_, s)| s).collect();
    }
    seen
}

impl Grid {
    /// `metric` over `x` and `y` in `table`.
    ///
    /// # Errors
    /// [`Error::Plot`] for a column the table does not have (naming those it
    /// has), a metric cell that is not a number, or two points in one cell (the
    /// sweep has more axes than the two).
    pub fn of(table: &Table, x: &str, y: &str, metric: &str) -> Result<Grid> {
        let column = |name: &str| {
            table.column(name).ok_or_else(|| Error::Plot {
                message: format!(
                    "the results have no column `{name}`; they have {}",
                    table.columns.join(", ")
                ),
            })
        };
        let (cx, cy, cm) = (column(x)?, column(y)?, column(metric)?);
        let status = column("status")?;
        let (xs, ys) = (levels(table, cx), levels(table, cy));
        let mut values = vec![None; xs.len() * ys.len()];
        let mut statuses: Vec<Option<String>> = vec![None; xs.len() * ys.len()];
        for row in &table.rows {
            let i = xs.iter().position(|v| *v == row[cx]).expect("a level of x");
            let j = ys.iter().position(|v| *v == row[cy]).expect("a level of y");
            let at = j * xs.len() + i;
            if statuses[at].is_some() {
                return Err(Error::Plot {
                    message: format!(
                        "several points have {x} = {} and {y} = {}: the sweep has other axes; \
                         a heat map needs one point per cell",
                        row[cx], row[cy]
                    ),
                });
            }
            let cell = &row[cm];
            values[at] = if cell.is_empty() {
                None
            } else {
                Some(cell.parse().map_err(|_| Error::Plot {
                    message: format!("`{metric}` is not a number at point {}: `{cell}`", row[0]),
                })?)
            };
            statuses[at] = Some(row[status].clone());
        }
        Ok(Grid {
            x: x.to_string(),
            y: y.to_string(),
            metric: metric.to_string(),
            xs,
            ys,
            values,
            statuses,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::Grid;
    use crate::table::Table;

    fn table(rows: &[[&str; 4]]) -> Table {
        Table {
            columns: ["point", "a", "b", "status", "m"]
                .map(String::from)
                .to_vec(),
            rows: rows
                .iter()
                .enumerate()
                .map(|(p, r)| {
                    std::iter::once(p.to_string())
                        .chain(r.iter().map(|c| c.to_string()))
                        .collect()
                })
                .collect(),
        }
    }

    #[test]
    fn cells_are_placed_by_their_values_in_numeric_order() {
        let t = table(&[
            ["10", "1", "ok", "0.5"],
            ["2", "1", "ok", "1.5"],
            ["10", "0.5", "came apart", "7"],
            ["2", "0.5", "solver failure", ""],
        ]);
        let g = Grid::of(&t, "a", "b", "m").unwrap();
        assert_eq!(g.xs, ["2", "10"]);
        assert_eq!(g.ys, ["0.5", "1"]);
        assert_eq!(g.values, [None, Some(7.0), Some(1.5), Some(0.5)]);
        assert_eq!(g.statuses[1].as_deref(), Some("came apart"));
    }

    #[test]
    fn a_third_axis_or_an_unknown_column_is_refused() {
        let t = table(&[["1", "1", "ok", "0"], ["1", "1", "ok", "1"]]);
        let e = Grid::of(&t, "a", "b", "m").unwrap_err().to_string();
        assert!(e.contains("several points have a = 1 and b = 1"), "{e}");
        let e = Grid::of(&t, "a", "c", "m").unwrap_err().to_string();
        assert!(
            e.contains("no column `c`; they have point, a, b, status, m"),
            "{e}"
        );
    }
}
