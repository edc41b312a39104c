//! Columnar tables with a declared schema (name, type, unit, meaning) written to Parquet with
//! the run's id and parameters in the file's key-value metadata. The schemas are constants so
//! the README documents exactly what the files hold and a test reads them back against it.

use arrow::array::{ArrayRef, BooleanArray, Float64Array, StringArray, UInt64Array};
use arrow::datatypes::{DataType, Field, Schema};
use arrow::record_batch::RecordBatch;
use parquet::arrow::ArrowWriter;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::path::Path;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    F64,
    U64,
    Bool,
    Str,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::F64 => "float64",
            Kind::U64 => "uint64",
            Kind::Bool => "bool",
            Kind::Str => "string",
        }
    }
    fn arrow(self) -> DataType {
        match self {
            Kind::F64 => DataType::Float64,
            Kind::U64 => DataType::UInt64,
            Kind::Bool => DataType::Boolean,
            Kind::Str => DataType::Utf8,
        }
    }
}

/// One documented column.
#[derive(Clone, Copy, Debug)]
pub struct ColumnDoc {
    pub name: &'static str,
    pub kind: Kind,
    pub unit: &'static str,
    pub doc: &'static str,
}

macro_rules! columns {
    ($($name:literal $kind:ident $unit:literal $doc:literal;)+) => {
        &[$(ColumnDoc { name: $name, kind: Kind::$kind, unit: $unit, doc: $doc }),+]
    };
}
pub(crate) use columns;

/// Column values; `None` is a null (never NaN: a non-finite number is written as null).
#[derive(Clone, Debug)]
pub enum Values {
    F64(Vec<Option<f64>>),
    U64(Vec<Option<u64>>),
    Bool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
}

/// One checked value of a row.
enum Cell {
    F64(Option<f64>),
    U64(Option<u64>),
    Bool(Option<bool>),
    Str(Option<String>),
}

impl Cell {
    fn of(c: &ColumnDoc, v: &serde_json::Value) -> Result<Cell, String> {
        let wrong = || format!("`{}`: {v} is not a {}", c.name, c.kind.name());
        let null = v.is_null();
        Ok(match c.kind {
            Kind::F64 if null => Cell::F64(None),
            Kind::F64 => Cell::F64(Some(v.as_f64().ok_or_else(wrong)?)),
            Kind::U64 if null => Cell::U64(None),
            Kind::U64 => Cell::U64(Some(v.as_u64().ok_or_else(wrong)?)),
            Kind::Bool if null => Cell::Bool(None),
            Kind::Bool => Cell::Bool(Some(v.as_bool().ok_or_else(wrong)?)),
            Kind::Str if null => Cell::Str(None),
            Kind::Str => Cell::Str(Some(v.as_str().ok_or_else(wrong)?.to_string())),
        })
    }
}

/// A table being filled row by row or column by column.
#[derive(Clone, Debug)]
pub struct Table {
    pub schema: Vec<ColumnDoc>,
    pub cols: Vec<Values>,
}

impl Table {
    pub fn new(schema: &[ColumnDoc]) -> Table {
        let cols = schema
            .iter()
            .map(|c| match c.kind {
                Kind::F64 => Values::F64(Vec::new()),
                Kind::U64 => Values::U64(Vec::new()),
                Kind::Bool => Values::Bool(Vec::new()),
                Kind::Str => Values::Str(Vec::new()),
            })
            .collect();
        Table {
            schema: schema.to_vec(),
            cols,
        }
    }

    pub fn rows(&self) -> usize {
        match self.cols.first() {
            Some(Values::F64(v)) => v.len(),
            Some(Values::U64(v)) => v.len(),
            Some(Values::Bool(v)) => v.len(),
            Some(Values::Str(v)) => v.len(),
            None => 0,
        }
    }

    /// Appends one row from a JSON object whose members are exactly the columns (a null member
    /// is a null; a non-finite number is written as null). A member that is not a column, or a
    /// column with no member, is refused: a misspelt key would otherwise be a silent null.
    pub fn push_json(&mut self, row: &serde_json::Value) -> Result<(), String> {
        let obj = row
            .as_object()
            .ok_or_else(|| format!("a row is an object, not {row}"))?;
        if let Some(k) = obj
            .keys()
            .find(|k| !self.schema.iter().any(|c| c.name == *k))
        {
            return Err(format!("`{k}` is not a column of this table"));
        }
        if let Some(c) = self.schema.iter().find(|c| !obj.contains_key(c.name)) {
            return Err(format!("the row has no `{}`", c.name));
        }
        // every value checked before any is pushed: a refused row leaves the table as it was
        let checked = self
            .schema
            .iter()
            .map(|c| Cell::of(c, &obj[c.name]))
            .collect::<Result<Vec<Cell>, String>>()?;
        for (cell, col) in checked.into_iter().zip(&mut self.cols) {
            match (col, cell) {
                (Values::F64(x), Cell::F64(v)) => x.push(v.filter(|f| f.is_finite())),
                (Values::U64(x), Cell::U64(v)) => x.push(v),
                (Values::Bool(x), Cell::Bool(v)) => x.push(v),
                (Values::Str(x), Cell::Str(v)) => x.push(v),
                _ => unreachable!("a cell is checked against its column's kind"),
            }
        }
        Ok(())
    }

    /// Appends one typed row (its serde form is the object [`Self::push_json`] takes).
    pub fn push_row<T: serde::Serialize>(&mut self, row: &T) -> Result<(), String> {
        self.push_json(&serde_json::to_value(row).map_err(|e| e.to_string())?)
    }

    pub fn col_mut(&mut self, name: &str) -> &mut Values {
        let i = self
            .schema
            .iter()
            .position(|c| c.name == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        &mut self.cols[i]
    }

    pub fn batch(&self, metadata: &[(String, String)]) -> RecordBatch {
        let fields: Vec<Field> = self
            .schema
            .iter()
            .map(|c| Field::new(c.name, c.kind.arrow(), true))
            .collect();
        let md: std::collections::HashMap<String, String> = metadata.iter().cloned().collect();
        let schema = Arc::new(Schema::new_with_metadata(fields, md));
        let arrays: Vec<ArrayRef> = self
            .cols
            .iter()
            .map(|v| -> ArrayRef {
                match v {
                    Values::F64(x) => Arc::new(Float64Array::from(
                        x.iter()
                            .map(|f| f.filter(|f| f.is_finite()))
                            .collect::<Vec<_>>(),
                    )),
                    Values::U64(x) => Arc::new(UInt64Array::from(x.clone())),
                    Values::Bool(x) => Arc::new(BooleanArray::from(x.clone())),
                    Values::Str(x) => Arc::new(StringArray::from(x.clone())),
                }
            })
            .collect();
        RecordBatch::try_new(schema, arrays).expect("columns match the schema")
    }

    /// Writes the table to `path` atomically (a temporary name, then a rename).
    pub fn write_parquet(&self, path: &Path, metadata: &[(String, String)]) -> std::io::Result<()> {
        let batch = self.batch(metadata);
        super::publish(path, |file| {
            let kv = metadata
                .iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                .collect();
            let props = WriterProperties::builder()
                .set_compression(parquet::basic::Compression::SNAPPY)
                .set_key_value_metadata(Some(kv))
                .build();
            let mut w = ArrowWriter::try_new(file, batch.schema(), Some(props))
                .map_err(std::io::Error::other)?;
            w.write(&batch).map_err(std::io::Error::other)?;
            w.close().map_err(std::io::Error::other)?;
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    const T: &[ColumnDoc] = columns! {
        "a" F64 "m" "a length";
        "n" U64 "-" "a count";
    };

    #[test]
    fn rows_must_name_exactly_the_columns() {
        let mut t = Table::new(T);
        t.push_json(&json!({"a": 1.5, "n": 2})).unwrap();
        t.push_json(&json!({"a": null, "n": null})).unwrap();
        assert_eq!(t.rows(), 2);
        let e = t.push_json(&json!({"a": 1.5, "nn": 2})).unwrap_err();
        assert!(e.contains("`nn` is not a column"), "{e}");
        let e = t.push_json(&json!({"a": 1.5})).unwrap_err();
        assert!(e.contains("no `n`"), "{e}");
        let e = t.push_json(&json!({"a": "x", "n": 2})).unwrap_err();
        assert!(e.contains("not a float64"), "{e}");
        // a refused row leaves the table as it was
        assert_eq!(t.rows(), 2);
        assert!(matches!(&t.cols[1], Values::U64(v) if v.len() == 2));
    }
}
