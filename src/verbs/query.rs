//! `harness query PATH --sql "..."`: SQL over an experiment's outputs.

use super::{Error, emit, load};
use crate::cli::{QueryArgs, QueryFormat};
use polars::prelude::{CsvWriter, ParquetWriter, SerWriter};

pub fn query(args: QueryArgs) -> Result<(), Error> {
    let dir = if args.path.is_file() {
        args.out.out.join(load(&args.path)?.name)
    } else {
        args.path.clone()
    };
    let outputs = crate::analysis::Outputs::open(&dir).map_err(Error::bad)?;
    let mut df = outputs
        .query(&args.sql)
        .map_err(|e| Error::bad(format!("query: {e}")))?;
    let failed = |e: String| Error::Failed(e);
    match (args.format, &args.output) {
        (QueryFormat::Parquet, None) => Err(Error::bad("--format parquet needs --output FILE")),
        (QueryFormat::Parquet, Some(path)) => {
            let f = std::fs::File::create(path).map_err(|e| failed(e.to_string()))?;
            ParquetWriter::new(f)
                .finish(&mut df)
                .map(|_| ())
                .map_err(|e| failed(e.to_string()))
        }
        (QueryFormat::Csv, path) => {
            let mut buf = Vec::new();
            CsvWriter::new(&mut buf)
                .include_header(true)
                .finish(&mut df)
                .map_err(|e| failed(e.to_string()))?;
            match path {
                Some(p) => std::fs::write(p, &buf).map_err(|e| failed(e.to_string())),
                None => {
                    emit(&String::from_utf8_lossy(&buf));
                    Ok(())
                }
            }
        }
        (QueryFormat::Table, path) => {
            let text = format!("{df}\n");
            match path {
                Some(p) => std::fs::write(p, text).map_err(|e| failed(e.to_string())),
                None => {
                    emit(&text);
                    Ok(())
                }
            }
        }
    }
}
