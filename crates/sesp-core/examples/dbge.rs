use sesp_core::dynamics::*;
use sesp_core::geometry::{PeriodicBox, Pose, Shape};
use sesp_core::sampling::streams::Unwatched;
use sesp_core::sampling::{rsa, RsaSpec};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let nexp: f64 = a[1].parse().unwrap();
    let psi: f64 = a[2].parse::<f64>().unwrap().to_radians();
    let th: f64 = a[3].parse().unwrap();
    let n: u64 = a[4].parse().unwrap();
    let phi1: f64 = a[5].parse().unwrap();
    let phi2: f64 = a[6].parse().unwrap();
    let given = [Shape::sesp(nexp, psi, th, None, 1.0, None).unwrap()];
    let side = (n as f64 * given[0].area() / 0.1).sqrt();
    let bx = PeriodicBox::new(side, side).unwrap();
    let r = rsa(
        &given,
        &bx,
        &RsaSpec {
            target_fraction: None,
            max_failures: 1_000_000,
            max_attempts: None,
            seed: 0,
            counts: Some(vec![n]),
        },
        &mut Unwatched,
    )
    .unwrap();
    let mut spec = PackSpec {
        relax: RelaxSpec {
            stiffness: 1.0,
            tolerance: 1e-3,
            max_steps: 200000,
            max_move: 0.05 * th,
            rest_depth: 1e-9 * th,
            rest_pressure: 0.0,
            dt_factor: 1.0,
            stall_window: 2000,
            relaxer: Relaxer::Fire,
        },
        phi_step: 0.04,
        precision: 4e-3,
        onset_pressure: 1e-7,
        rcp_overlap: 0.05,
        phi_max: phi1,
        search_tolerance: 1e-2,
        rigidity: false,
    };
    let p = pack(&given, &r.species, r.poses, bx, &spec, &mut Unwatched).unwrap();
    let last = p.last;
    println!("last phi {} rows {}", last.phi, p.rows.len());
    let shapes = [given[0].with_tolerance(1e-2).unwrap()];
    let area: f64 = given[0].area() * n as f64;
    let scale = (last.phi / phi2).sqrt();
    let mut sys = System {
        shapes: &shapes,
        species: &r.species,
        poses: last
            .poses
            .iter()
            .map(|q| Pose::new(q.x * scale, q.y * scale, q.angle))
            .collect(),
        pbox: PeriodicBox::new(last.pbox.lx * scale, last.pbox.ly * scale).unwrap(),
    };
    println!("phi now {}", area / (sys.pbox.lx * sys.pbox.ly));
    let f0 = sesp_core::dynamics::hertz(&sys.network().unwrap(), &sys.poses, 1.0);
    println!(
        "after affine: maxdepth/t {:.4} E {:.3e}",
        f0.max_depth / th,
        f0.energy
    );
    spec.relax.rest_pressure = 1e-9;
    spec.rcp_overlap = 0.5;
    for round in 0..6 {
        spec.relax.max_steps = 5000;
        let o = relax(&mut sys, &spec.relax).unwrap();
        let f = &o.forces;
        let deep = o.network.iter().fold((0.0f64, 0u32, 0u32), |acc, c| {
            if c.depth > acc.0 {
                (c.depth, c.i, c.j)
            } else {
                acc
            }
        });
        println!("round {round}: conv {} stalled {} steps {} contacts {} E {:.4e} maxdepth/t {:.4} (pair {} {}) P {:.3e}", o.converged, o.stalled, o.steps, o.contacts, f.energy, f.max_depth/th, deep.1, deep.2, f.virial/(2.0*sys.pbox.lx*sys.pbox.ly));
        if o.converged && !o.stalled {
            break;
        }
    }
}
