//! `harness bench cell|dam-break`: timed steps (the figures live in crate::bench).

use super::{Error, emit};
use crate::bench;
use crate::cli::{BenchArgs, BenchScene, SummaryFormat};
use crate::runner;
use crate::scene::Scene;

pub fn bench(args: BenchArgs) -> Result<(), Error> {
    let p = args.params.resolve().map_err(Error::bad)?;
    let threads = args.threads.unwrap_or_else(runner::cores).max(1);
    let scene = Scene::of_cells(args.cells).map_err(Error::bad)?;
    // the step runs on a worker of the pool, as in `harness run`: parallel regions then start
    // without waking a thread from outside the pool
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::bad(format!("cannot start {threads} threads: {e}")))?;
    let warmup = args.warmup.unwrap_or(match args.scene {
        BenchScene::Cell => 2000,
        BenchScene::DamBreak => 10,
    });
    let out = if args.scaling {
        // both pools are the measurement's own: build and warm up outside them
        pool.install(|| match args.scene {
            BenchScene::Cell => bench::cell_system(&p, scene, warmup),
            BenchScene::DamBreak => Ok(bench::dam_break_system(args.n as usize, warmup)),
        })
        .and_then(|mut sys| {
            let mut v = bench::thread_scaling(
                &mut sys,
                threads,
                args.steps,
                args.blocks as usize,
                args.profile,
            )?;
            v["scene"] = serde_json::json!(match args.scene {
                BenchScene::Cell => "cell",
                BenchScene::DamBreak => "dam-break",
            });
            v["warmup_steps"] = serde_json::json!(warmup);
            Ok(v)
        })
    } else {
        pool.install(|| match args.scene {
            BenchScene::Cell => {
                bench::bench_cell(&p, scene, warmup, args.steps, threads, args.profile)
            }
            BenchScene::DamBreak => Ok(bench::bench_dam_break(
                args.n as usize,
                warmup,
                args.steps,
                threads,
                args.profile,
            )),
        })
    };
    let v = out.map_err(Error::BadInput)?;
    match args.summary {
        SummaryFormat::Json => emit(&format!("{v}\n")),
        SummaryFormat::Text => emit(
            &v.as_object()
                .expect("object")
                .iter()
                .map(|(k, x)| format!("{k:>32}: {x}\n"))
                .collect::<String>(),
        ),
    }
    Ok(())
}
