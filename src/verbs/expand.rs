//! `harness expand MANIFEST`: validate, expand, print the runs, write the plan.

use super::{Error, emit, load};
use crate::cli::ExpandArgs;
use crate::manifest::Protocol;
use crate::runner::plan;

pub fn expand(args: ExpandArgs) -> Result<(), Error> {
    let exp = load(&args.manifest)?;
    let mut text = format!(
        "{:<16}  {:<6}  {:<40}  {}\n",
        "run_id", "scene", "label", "terms"
    );
    let mut warned = 0;
    for r in &exp.runs {
        let dries = r.protocol == Protocol::Drying;
        let terms = crate::scene::term_names(&r.params, r.scene.n_cells(), dries).join(",");
        text.push_str(&format!(
            "{:<16}  {:<6}  {:<40}  {terms}\n",
            r.id,
            r.scene.name(),
            r.label
        ));
        // a warning, not a refusal: a stability study runs such steps on purpose
        for w in crate::scene::limits_from_mesh(&r.params).warnings() {
            eprintln!("warning: {} {}: {w}", r.id, r.label);
            warned += 1;
        }
    }
    emit(&text);
    if warned > 0 {
        eprintln!(
            "{warned} time-step warning(s): the runs will go ahead; a step above half a limit may end them unstable"
        );
    }
    let path = plan::write_plan(&exp, &args.out.out)
        .map_err(|e| Error::Failed(format!("writing the plan: {e}")))?;
    eprintln!(
        "{} runs; plan written to {}",
        exp.runs.len(),
        path.display()
    );
    Ok(())
}
