//! `harness`: parse, call, map errors to exit codes (2 = bad input, 1 = a run failed or went
//! unstable, 0 = done).

use cellsph::bench;
use cellsph::cli::{BenchScene, Cli, SummaryFormat, Verb};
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
            if let Some(mut f) = file {
                if let Err(e) = f.flush() {
                    eprintln!("error: writing the series: {e}");
                    return ExitCode::from(1);
                }
            }
            match args.summary {
                SummaryFormat::Json => println!("{}", res.summary_json()),
                SummaryFormat::Text => print!("{}", res.summary_text()),
            }
            if res.status_name() == "done" {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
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
                        SummaryFormat::Json => println!("{v}"),
                        SummaryFormat::Text => {
                            for (k, x) in v.as_object().expect("object") {
                                println!("{k:>32}: {x}");
                            }
                        }
                    }
                    ExitCode::SUCCESS
                }
                Err(errs) => bad_input(&errs),
            }
        }
    }
}
