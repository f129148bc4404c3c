use super::driver::start;
use super::simulation::Simulation;
use super::*;
use crate::kernel::WendlandC4;
use crate::parallel::comm::Comm;

/// A Sod tube on 300 particles, DISPH, at t = 0.
fn sod() -> Simulation<1, WendlandC4, Disph> {
    let text = br#"simulation "sod" {
  dimensions 1
  scheme disph
  kernel wendland_c4 { eta 1.6 }
  viscosity { alpha 1.0 beta 2.0 balsara off }
  domain { min (-1.0) max (1.0) boundary periodic }
}
material gas { eos ideal_gas { gamma 1.4 } }
body left  { material gas  region box { min (-1.0) max (0.0) }  lattice cubic { spacing 0.005 }  density 1.0    pressure 1.0 }
body right { material gas  region box { min (0.0) max (1.0) }   lattice cubic { spacing 0.01 }   density 0.125  pressure 0.1 }
run { end_time 0.2 }
"#;
    let workflow = crate::workflow::load_bytes("sod.ej", text, &[]).expect("the test workflow loads");
    let c = &workflow.config;
    let eos: Vec<Eos> = c.materials.iter().map(|m| m.eos.clone()).collect();
    let SchemeConfig::Disph { alpha, p_min } = c.scheme else {
        unreachable!("the test workflow is DISPH")
    };
    let scheme = Disph::new(alpha, p_min, &eos);
    start::<1, WendlandC4, Disph>(c, &Comm::serial(), space::<1>(c), scheme, eos, settings::<1>(c))
        .expect("the initial state evaluates")
}

#[test]
fn a_step_that_fails_its_checks_is_taken_again_in_sub_steps_and_counted_once() {
    let mut sim = sod();
    let dt = 12.0 * sim.stable_dt().0;
    sim.advance(dt).expect("the step succeeds in sub-steps");
    assert_eq!((sim.step, sim.time, sim.clamps.retried_steps), (1, dt, 1));
}

#[test]
fn a_step_that_fails_every_try_reports_its_own_number_and_stops_inside_it() {
    let mut sim = sod();
    let dt = 1e4 * sim.stable_dt().0;
    sim.advance(dt).expect_err("no sub-step is small enough");
    // Two tries in sub-steps, one step retried.
    assert_eq!((sim.step, sim.clamps.retried_steps), (1, 1));
    assert!(sim.time < dt, "{} {dt}", sim.time);
}

/// A gas column and one particle leaving it at 100 times the sound speed.
fn bullet() -> Simulation<1, WendlandC4, Ssph> {
    let text = br#"simulation "bullet" {
  dimensions 1
  scheme ssph
  kernel wendland_c4 { eta 1.6 }
}
material gas { eos ideal_gas { gamma 1.4 } }
body gas    { material gas  region box { min (-1.0) max (0.0) }    lattice cubic { spacing 0.01 }  density 1.0  pressure 1.0 }
body bullet { material gas  region box { min (0.0) max (0.01) }  lattice cubic { spacing 0.01 }  density 1.0  pressure 1.0  velocity (100.0) }
run { end_time 0.2 }
"#;
    let workflow = crate::workflow::load_bytes("bullet.ej", text, &[]).expect("the test workflow loads");
    let c = &workflow.config;
    let eos: Vec<Eos> = c.materials.iter().map(|m| m.eos.clone()).collect();
    start::<1, WendlandC4, Ssph>(
        c,
        &Comm::serial(),
        space::<1>(c),
        Ssph::default(),
        eos,
        settings::<1>(c),
    )
    .expect("the initial state evaluates")
}

#[test]
fn a_particle_that_loses_every_neighbour_fails_its_step_without_retries() {
    let mut sim = bullet();
    assert_eq!(sim.state.body.iter().filter(|&&b| b == 1).count(), 1, "one bullet");
    // Far beyond any widening of its search, as a lone particle of a spray
    // can get between two evaluations.
    let bullet = sim.state.body.iter().position(|&b| b == 1).expect("the bullet");
    sim.state.pos[bullet][0] = 1e3;
    let dt = sim.stable_dt().0;
    let failure = sim.advance(dt).expect_err("the bullet has no neighbour");
    assert_eq!((failure.quantity, failure.reason), ("h", simulation::H_RUNAWAY));
    assert_eq!((sim.step, sim.clamps.retried_steps), (1, 0));
}
