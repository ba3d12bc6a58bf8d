use sesp_core::geometry::union::*;
fn main() {
    for k in [8usize, 64, 512] {
        let v: Vec<[f64; 2]> = (0..k)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / k as f64;
                [t.cos(), t.sin()]
            })
            .collect();
        let r = 0.025;
        let pcs = union_boundary(&v, true, r);
        let m = moments(&pcs);
        // exact: outer polygon offset (rounded) minus inner offset polygon
        let side = 2.0 * (std::f64::consts::PI / k as f64).sin();
        let apo = (std::f64::consts::PI / k as f64).cos();
        let per = k as f64 * side;
        let poly = 0.5 * per * apo;
        let outer = poly + per * r + std::f64::consts::PI * r * r;
        let ai = apo - r;
        let inner = k as f64 * ai * ai * (std::f64::consts::PI / k as f64).tan();
        let nl = pcs
            .iter()
            .filter(|p| matches!(p, Piece::Line { .. }))
            .count();
        let mut arcs = 0.0;
        for p in &pcs {
            if let Piece::Arc { t0, t1, .. } = p {
                arcs += t1 - t0;
            }
        }
        println!(
            "k={k} area={} exact={} pieces={} lines={} arcsum={}",
            m.area,
            outer - inner,
            pcs.len(),
            nl,
            arcs
        );
    }
}
