use cellsph::model::forces::Forces;
use cellsph::model::params::Params;
use std::time::Instant;
fn main() {
    let p = Params::default();
    let mut b = cellsph::scene::single_cell(&p).unwrap();
    let s = &mut b.system;
    for _ in 0..200 {
        s.step();
    }
    let n = 200;
    let t = Instant::now();
    for _ in 0..n {
        s.step();
    }
    println!("step {:.3} ms", t.elapsed().as_secs_f64() * 1e3 / n as f64);
    let t = Instant::now();
    for _ in 0..n {
        let r = cellsph::model::sph::density(&s.state.fluid, &s.nb, s.kernel);
        std::hint::black_box(r);
    }
    println!(
        "density {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / n as f64
    );
    let mut f = Forces::zeros(s.state.n_wall(), s.state.n_fluid());
    for term in &s.terms {
        let t = Instant::now();
        for _ in 0..n {
            term.add_forces(&s.ctx(), &mut f);
        }
        println!(
            "{} {:.3} ms",
            term.name(),
            t.elapsed().as_secs_f64() * 1e3 / n as f64
        );
    }
    let t = Instant::now();
    for _ in 0..n {
        s.nb.update(&s.state, 2.0);
    }
    println!(
        "nb check {:.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / n as f64
    );
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(cellsph::model::measure::surface_area(
            &s.state.wall.x,
            &s.topo.triangles,
        ));
    }
    println!("area {:.3} ms", t.elapsed().as_secs_f64() * 1e3 / n as f64);
    println!(
        "ff list {} fw {} rebuilds {}",
        s.nb.ff.total(),
        s.nb.fw.total(),
        s.nb.rebuilds
    );
}
