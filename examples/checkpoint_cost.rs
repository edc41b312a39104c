//! What a checkpoint costs at the paper's resolution: `cargo run --release --example
//! checkpoint_cost -- [single | quad] [DIR]` builds the scene (2067 wall / 3082 fluid particles a
//! cell), steps it, then encodes, writes (temporary file, fsync, rename into DIR) and reads back
//! its checkpoint, and prints the size and the time of each. The recorder's rows are left out
//! (a run's series adds ~0.3 kB a sample and cell, a frame ~70 B a particle).
use cellsph::model::drying::{Boundary, CellState, DryingOutcome, StateOutcome};
use cellsph::model::inflation::{Outcome, Status, Summary};
use cellsph::model::params::Params;
use cellsph::record::checkpoint::{self, Progress, Recorded};
use cellsph::record::schemas::{FRAMES, SERIES};
use cellsph::record::table::Table;
use cellsph::scene::{self, Scene};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = match args.first().map(String::as_str) {
        Some("quad") => Scene::Quad,
        _ => Scene::Single,
    };
    let dir = std::path::PathBuf::from(args.get(1).map_or("/tmp", String::as_str));
    let mut built = scene::build(&Params::default(), kind, true).expect("the paper's scene");
    let sys = &mut built.system;
    for _ in 0..20 {
        sys.step();
    }
    let n = sys.state.cells.len();
    let out = DryingOutcome {
        inflation: Outcome {
            status: Status::Done,
            steady: true,
            time_to_steady_s: None,
            summary: Summary::default(),
            cells: vec![Summary::default(); n],
            shape: Default::default(),
            initial_fluid_mass_kg: 0.0,
            rho0_kg_m3: 0.0,
            steps: 0,
            simulated_s: 0.0,
            fixed_window: None,
        },
        // the fresh state, its cells measured (the values do not change the size)
        states: vec![StateOutcome {
            index: 0,
            x_target: 1.0,
            turgor_target_pa: 2e5,
            osmotic_pa: 2e5,
            cells: (0..n)
                .map(|cell| CellState {
                    cell,
                    x_over_x0: 1.0,
                    summary: Summary::default(),
                    shape: Default::default(),
                    morphometry: Default::default(),
                    wrinkling: Default::default(),
                    fluid_volume_ratio: 1.0,
                    min_neighbours: 0,
                    min_fluid_distance_m: 0.0,
                    cavitated: false,
                    transferred_mass_kg: 0.0,
                })
                .collect(),
            steady: true,
            time_to_steady_s: None,
            t_s: 0.0,
            wall_seconds: 0.0,
        }],
        status: Status::Done,
    };
    let fresh = vec![1.0; n];
    let at = Boundary {
        out: &out,
        fresh: &fresh,
        wall_seconds: 0.0,
        inside: None,
    };
    let (series, frames) = (Table::new(SERIES), Table::new(FRAMES));
    let rec = Recorded {
        series: &series,
        frames: &frames,
        pending: &[],
        frame_no: 0,
    };
    let t = Instant::now();
    let payload = checkpoint::encode(sys, &at, &rec);
    let encode = t.elapsed().as_secs_f64();
    let path = dir.join("checkpoint_cost.ckpt");
    let progress = Progress {
        measured: 1,
        states: 9,
        nth: 0,
        t_s: sys.state.t,
        step: sys.state.step,
    };
    let t = Instant::now();
    checkpoint::write(&path, "0123456789abcdef", &progress, &payload).expect("written");
    let write = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let (_, back) = checkpoint::read(&path, "0123456789abcdef")
        .expect("whole")
        .expect("there");
    let c = checkpoint::decode(&back, Table::new(SERIES), Table::new(FRAMES)).expect("decodes");
    let read = t.elapsed().as_secs_f64();
    let mut again = scene::build(&Params::default(), kind, true).expect("the scene");
    let t = Instant::now();
    c.system.apply(&mut again.system).expect("fits");
    let apply = t.elapsed().as_secs_f64();
    let bytes = std::fs::metadata(&path).expect("the file").len();
    let _ = checkpoint::remove(&path);
    println!(
        "{kind:?}: {} wall / {} fluid particles: {:.2} MB; encode {:.1} ms, write + fsync + rename \
         {:.1} ms, read + check + decode {:.1} ms, put into a built scene (lists rebuilt) {:.1} ms",
        sys.state.n_wall(),
        sys.state.n_fluid(),
        bytes as f64 / 1e6,
        encode * 1e3,
        write * 1e3,
        read * 1e3,
        apply * 1e3
    );
}
