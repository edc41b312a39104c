//! `harness params` and `harness schema`: the generated reference tables of docs/parameters.md
//! and docs/outputs.md.

use super::{Error, emit};
use crate::cli::ParamsArgs;
use crate::model::params::Params;
use crate::record::schemas;

pub fn params(args: ParamsArgs) -> Result<(), Error> {
    let text = if args.markdown {
        Params::markdown_table()
    } else {
        let d = Params::default();
        Params::info()
            .iter()
            .map(|info| {
                format!(
                    "{:<24} {:>14} {:<12} {}\n",
                    info.key,
                    d.get(info.key).unwrap_or_default(),
                    info.unit,
                    info.doc.trim()
                )
            })
            .collect()
    };
    emit(&text);
    Ok(())
}

pub fn schema() -> Result<(), Error> {
    emit(&schemas::reference_markdown());
    Ok(())
}
