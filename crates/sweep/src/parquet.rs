//! `results.parquet`: the results table with typed columns, for pandas and
//! polars (`pd.read_parquet`, `pl.read_parquet`).
//!
//! The counts (the point, robots, states, steps) are Int64, the metrics
//! Float64 (doubles), the status and message text; an axis takes the
//! narrowest of these that holds all its values. An empty cell is a null.
//! Nothing is compressed: a sweep's table is small, and the codecs would add
//! most of the crate's build time. The file is written with the parquet crate's
//! own column writer, without its arrow layer, whose crates would build for the
//! same bytes on disk.

use std::path::Path;
use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::error::{Error, Result};
use crate::outcome::{COLUMNS, COUNT_COLUMNS, TEXT_COLUMNS};
use crate::table::Table;

fn cells<'a>(table: &'a Table, column: usize) -> impl Iterator<Item = Option<&'a str>> + 'a {
    table
        .rows
        .iter()
        .map(move |r| Some(r[column].as_str()).filter(|c| !c.is_empty()))
}

/// Whether every cell of a column reads as a `T`.
fn all_parse<T: std::str::FromStr>(table: &Table, column: usize) -> bool {
    cells(table, column).all(|c| c.is_none_or(|c| c.parse::<T>().is_ok()))
}

/// The type of a column: the status columns text, the counts whole numbers,
/// the metrics reals, and an axis whole numbers, reals or text, whichever holds
/// all of its values.
fn kind(table: &Table, column: usize) -> Physical {
    let name = table.columns[column].as_str();
    if TEXT_COLUMNS.contains(&name) {
        Physical::BYTE_ARRAY
    } else if COUNT_COLUMNS.contains(&name) {
        Physical::INT64
    } else if COLUMNS.contains(&name) {
        Physical::DOUBLE
    } else if all_parse::<i64>(table, column) {
        Physical::INT64
    } else if all_parse::<f64>(table, column) {
        Physical::DOUBLE
    } else {
        Physical::BYTE_ARRAY
    }
}

/// Writes `table` to `path` as Parquet: one row group, every column optional
/// (a null for an empty cell).
///
/// # Errors
/// [`Error::Parquet`] when encoding fails, [`Error::Write`] when the file cannot
/// be written.
pub fn write(table: &Table, path: &Path) -> Result<()> {
    let bad = |e: parquet::errors::ParquetError| Error::Parquet {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let kinds: Vec<Physical> = (0..table.columns.len()).map(|c| kind(table, c)).collect();
    let fields = table
        .columns
        .iter()
        .zip(&kinds)
        .map(|(name, &physical)| {
            let text = (physical == Physical::BYTE_ARRAY).then_some(LogicalType::String);
            Type::primitive_type_builder(name, physical)
                .with_repetition(Repetition::OPTIONAL)
                .with_logical_type(text)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(bad)?;
    let schema = Type::group_type_builder("results")
        .with_fields(fields)
        .build()
        .map_err(bad)?;
    let mut bytes = Vec::new();
    let properties = Arc::new(WriterProperties::builder().build());
    let mut writer =
        SerializedFileWriter::new(&mut bytes, Arc::new(schema), properties).map_err(bad)?;
    let mut group = writer.next_row_group().map_err(bad)?;
    for (c, &physical) in kinds.iter().enumerate() {
        let mut column = group
            .next_column()
            .map_err(bad)?
            .expect("a column writer per field");
        // 1 where the cell has a value, 0 for a null; the values alone, in order.
        let levels: Vec<i16> = cells(table, c).map(|v| i16::from(v.is_some())).collect();
        let present = cells(table, c).flatten();
        match physical {
            Physical::INT64 => {
                let values: Vec<i64> = present.filter_map(|v| v.parse().ok()).collect();
                column
                    .typed::<Int64Type>()
                    .write_batch(&values, Some(&levels), None)
            }
            Physical::DOUBLE => {
                let values: Vec<f64> = present.filter_map(|v| v.parse().ok()).collect();
                column
                    .typed::<DoubleType>()
                    .write_batch(&values, Some(&levels), None)
            }
            _ => {
                let values: Vec<ByteArray> = present.map(ByteArray::from).collect();
                column
                    .typed::<ByteArrayType>()
                    .write_batch(&values, Some(&levels), None)
            }
        }
        .map_err(bad)?;
        column.close().map_err(bad)?;
    }
    group.close().map_err(bad)?;
    writer.close().map_err(bad)?;
    crate::folder::replace(path, &bytes)
}
