//! `harness`: parse, call, map errors to exit codes (2 = bad input, 1 = a run failed or went
//! unstable, 0 = done).

use cellsph::bench;
use cellsph::cli::{BenchScene, Cli, SummaryFormat, Verb};
use cellsph::model::params::Params;
use cellsph::runner::{self, simulate};
use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

fn bad_input(errs: &[String]) -> ExitCode {
    for e in errs {
        eprintln!("error: {e}");
    }
    ExitCode::from(2)
}

/// Writes to stdout; a closed pipe (`| head`) is not an error worth a panic.
fn emit(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.verb {
        Verb::Simulate(args) => {
            let p = match args.params.resolve() {
                Ok(p) => p,
                Err(e) => return bad_input(&[e]),
            };
            let threads = runner::init_threads(args.threads);
            let mut file = match &args.series {
                Some(path) => match std::fs::File::create(path) {
                    Ok(f) => Some(std::io::BufWriter::new(f)),
                    Err(e) => return bad_input(&[format!("{}: {e}", path.display())]),
                },
                None => None,
            };
            let progress = args.summary == SummaryFormat::Text;
            let series = file.as_mut().map(|f| f as &mut dyn Write);
            let res = match simulate::run(&p, threads, series, progress) {
                Ok(r) => r,
                Err(errs) => return bad_input(&errs),
            };
            if let Some(mut f) = file
                && let Err(e) = f.flush()
            {
                eprintln!("error: writing the series: {e}");
                return ExitCode::from(1);
            }
            match args.summary {
                SummaryFormat::Json => emit(&format!("{}\n", res.summary_json())),
                SummaryFormat::Text => emit(&res.summary_text()),
            }
            if res.status_name() == "done" {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        Verb::Params(args) => {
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
            ExitCode::SUCCESS
        }
        Verb::Bench(args) => {
            let p = match args.params.resolve() {
                Ok(p) => p,
                Err(e) => return bad_input(&[e]),
            };
            let threads = runner::init_threads(args.threads);
            let out = match args.scene {
                BenchScene::Cell => bench::bench_cell(&p, args.warmup, args.steps, threads),
            };
            match out {
                Ok(v) => {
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
                    ExitCode::SUCCESS
                }
                Err(errs) => bad_input(&errs),
            }
        }
    }
}
