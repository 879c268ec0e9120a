//! Writes a [`Table`] as CSV (RFC 4180: a header, quoted cells where
//! needed, an empty cell for null) or as Parquet (the maintained `parquet`
//! crate over Arrow arrays: Int64, Float64, Boolean and UTF-8 columns, all
//! nullable). Both go through `durable::write_atomic`, so a failed export
//! leaves no half-written file.

use super::table::{Column, Table};
use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, RecordBatchOptions, StringArray};
use arrow_schema::{DataType, Field, Schema};
use recorder::error::{Error, Result};
use std::path::Path;
use std::sync::Arc;

/// The table as CSV text.
pub fn csv(t: &Table) -> String {
    let mut out = String::new();
    let quote = |s: &str, out: &mut String| {
        if s.contains([',', '"', '\n', '\r']) {
            out.push('"');
            out.push_str(&s.replace('"', "\"\""));
            out.push('"');
        } else {
            out.push_str(s);
        }
    };
    let cols: Vec<(&str, &Column)> = t.columns().collect();
    for (i, (name, _)) in cols.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        quote(name, &mut out);
    }
    out.push('\n');
    for r in 0..t.rows() {
        for (i, (_, c)) in cols.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            if let Some(s) = c.text(r) {
                quote(&s, &mut out);
            }
        }
        out.push('\n');
    }
    out
}

/// The table as one Arrow record batch.
pub fn batch(t: &Table) -> std::result::Result<RecordBatch, arrow_schema::ArrowError> {
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for (name, c) in t.columns() {
        let (ty, array): (DataType, ArrayRef) = match c {
            Column::Int(v) => (DataType::Int64, Arc::new(Int64Array::from(v.clone()))),
            Column::Float(v) => (DataType::Float64, Arc::new(Float64Array::from(v.clone()))),
            Column::Bool(v) => (DataType::Boolean, Arc::new(BooleanArray::from(v.clone()))),
            Column::Text(v) => (DataType::Utf8, Arc::new(StringArray::from(v.clone()))),
            Column::Empty(n) => (DataType::Utf8, Arc::new(StringArray::from(vec![None::<String>; *n]))),
        };
        fields.push(Field::new(name, ty, true));
        arrays.push(array);
    }
    let options = RecordBatchOptions::new().with_row_count(Some(t.rows()));
    RecordBatch::try_new_with_options(Arc::new(Schema::new(fields)), arrays, &options)
}

/// The table as Parquet bytes.
pub fn parquet(t: &Table) -> std::result::Result<Vec<u8>, parquet::errors::ParquetError> {
    let batch = batch(t)?;
    let mut bytes = Vec::new();
    let mut w = parquet::arrow::ArrowWriter::try_new(&mut bytes, batch.schema(), None)?;
    w.write(&batch)?;
    w.close()?;
    Ok(bytes)
}

/// The file formats of `recorder export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// The three tables as Parquet.
    Parquet,
    /// The three tables as CSV.
    Csv,
    /// A copy of each recording with JSON messages and JSON Schemas, for
    /// Foxglove and other MCAP viewers (`<stem>.json.mcap`).
    McapJson,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Parquet => "parquet",
            Format::Csv => "csv",
            Format::McapJson => "json.mcap",
        }
    }
}

/// Writes `t` to `path` in `format`.
pub fn write(t: &Table, format: Format, path: &Path) -> Result<()> {
    let bytes = match format {
        Format::Csv => csv(t).into_bytes(),
        Format::Parquet => parquet(t).map_err(|e| Error::Input(format!("{}: {e}", path.display())))?,
        Format::McapJson => return Err(Error::Input("a table is not written as MCAP".to_string())),
    };
    protocol::durable::write_atomic(path, &bytes).map_err(Error::io("write", path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::table::Value;

    fn table() -> Table {
        let mut t = Table::new();
        t.push([("n", Value::Int(1)), ("s", Value::Text("a, \"b\"".into()))]);
        t.push([("f", Value::Float(0.5)), ("b", Value::Bool(true))]);
        t
    }

    #[test]
    fn csv_quotes_what_needs_quoting_and_leaves_nulls_empty() {
        assert_eq!(csv(&table()), "n,s,f,b\n1,\"a, \"\"b\"\"\",,\n,,0.5,true\n");
    }

    #[test]
    fn parquet_holds_every_column_typed_and_nullable() {
        let b = batch(&table()).expect("batch");
        assert_eq!(b.num_rows(), 2);
        let types: Vec<DataType> = b.schema().fields().iter().map(|f| f.data_type().clone()).collect();
        assert_eq!(types, [DataType::Int64, DataType::Utf8, DataType::Float64, DataType::Boolean]);
        let bytes = parquet(&table()).expect("parquet");
        assert!(bytes.starts_with(b"PAR1") && bytes.ends_with(b"PAR1"));
        let empty = batch(&Table::new()).expect("an empty table");
        assert_eq!((empty.num_rows(), empty.num_columns()), (0, 0));
    }
}
