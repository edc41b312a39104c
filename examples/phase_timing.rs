//! Per-phase timing of one step: `cargo run --release --example phase_timing -- [cell | dam-break N]`
//! (RAYON_NUM_THREADS sets the threads). Prints ms per call of every phase of `System::step`.
use cellsph::model::forces::Forces;
use cellsph::model::params::Params;
use cellsph::model::system::System;
use std::time::Instant;

/// The fastest of 7 blocks of `n` calls (this machine is noisy; the minimum is repeatable).
fn time(label: &str, n: usize, mut f: impl FnMut()) {
    let best = (0..7)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() / n as f64
        })
        .fold(f64::MAX, f64::min);
    println!("{label:>24} {:8.3} ms", best * 1e3);
}

fn main() {
    // run inside the pool, as `harness run` does: parallel regions then start on a worker
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    pool.install(body);
}

fn body() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut s, warm, cfg): (System, usize, _) = match args.first().map(String::as_str) {
        Some("dam-break") => {
            let n = args.get(1).map_or(27, |a| a.parse().expect("N"));
            (
                cellsph::scene::dam_break::DamBreak::new(n).build(),
                10,
                None,
            )
        }
        _ => {
            let p = Params::default();
            let b = cellsph::scene::single_cell(&p).unwrap();
            let cfg = cellsph::scene::inflation_config(&p, &b);
            (b.system, 200, Some(cfg))
        }
    };
    for _ in 0..warm {
        s.step();
    }
    let n = 30;
    time("step", n, || s.step());
    time("density", n, || {
        let r = cellsph::model::sph::density(&s.state.fluid, &s.nb, s.kernel);
        std::hint::black_box(r);
    });
    let mut f = Forces::zeros(s.state.n_wall(), s.state.n_fluid());
    for term in &s.terms {
        time(term.name(), n, || term.add_forces(&s.ctx(), &mut f));
    }
    time("dihedral gradients, serial", n, || {
        let x = &s.state.wall.x;
        let mut acc = glam::DVec3::ZERO;
        for d in &s.topo.dihedrals {
            let p = d.map(|i| x[i as usize]);
            let (phi, g) =
                cellsph::model::forces::wall_bending::dihedral_gradient(p[0], p[1], p[2], p[3]);
            acc += phi * g[0] + g[1] + g[2] + g[3];
        }
        std::hint::black_box(acc);
    });
    // the atan2 call inside the geometry loop (one loop) against geometry, then atan2 (two):
    // wall_bending.rs uses the second, 3x faster here
    time("dihedral angles, one loop", n, || {
        let x = &s.state.wall.x;
        let mut acc = 0.0;
        for d in &s.topo.dihedrals {
            let p = d.map(|i| x[i as usize]);
            acc += cellsph::model::forces::wall_bending::dihedral_angle(p[0], p[1], p[2], p[3]);
        }
        std::hint::black_box(acc);
    });
    let mut yx = vec![[0.0; 2]; s.topo.dihedrals.len()];
    time("dihedral angles, two loops", n, || {
        let x = &s.state.wall.x;
        for (o, d) in yx.iter_mut().zip(&s.topo.dihedrals) {
            let p = d.map(|i| x[i as usize]);
            *o = cellsph::model::forces::wall_bending::dihedral_parts(p[0], p[1], p[2], p[3]).0;
        }
        let acc: f64 = yx.iter().map(|[y, x]| y.atan2(*x)).sum();
        std::hint::black_box(acc);
    });
    time("neighbour check", n, || {
        s.nb.update(&s.state, 2.0);
    });
    let mut nb = s.nb.clone();
    time("neighbour rebuild", 3, || {
        nb.force_rebuild(&s.state, 2.0);
    });
    time("evaluate", n, || s.evaluate());
    time("wall area", n, || {
        std::hint::black_box(cellsph::model::measure::surface_area(
            &s.state.wall.x,
            &s.topo.triangles,
        ));
    });
    if let Some(cfg) = &cfg {
        use cellsph::model::inflation::{Phase, sample};
        time("sample (every 100 steps)", 5, || {
            std::hint::black_box(sample(&s, 0, Phase::Inflate, cfg));
        });
        time("monitors (every 100)", 5, || {
            std::hint::black_box(cellsph::model::monitors::check(
                &s.state,
                &s.topo,
                &s.nb,
                &cfg.thresholds,
            ));
        });
    }
    println!(
        "ff list {} fw {} rebuilds {}",
        s.nb.ff.total(),
        s.nb.fw.total(),
        s.nb.rebuilds
    );
}
