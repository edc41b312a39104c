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

    /// Appends one row from a JSON object: each declared column takes the member of its name
    /// (absent, null or of the wrong type: null).
    pub fn push_json(&mut self, row: &serde_json::Value) {
        for (c, col) in self.schema.iter().zip(&mut self.cols) {
            let v = row.get(c.name);
            match col {
                Values::F64(x) => x.push(v.and_then(|v| v.as_f64()).filter(|f| f.is_finite())),
                Values::U64(x) => x.push(v.and_then(|v| v.as_u64())),
                Values::Bool(x) => x.push(v.and_then(|v| v.as_bool())),
                Values::Str(x) => x.push(v.and_then(|v| v.as_str().map(str::to_string))),
            }
        }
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
