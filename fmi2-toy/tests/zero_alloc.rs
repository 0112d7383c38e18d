//! The co-simulation hot path of the toy allocates nothing: every Real input set, every Real
//! output read, `fmi2DoStep`, 2000 steps and new step sizes without touching the heap
//! (`fmi2_conformance::zero_alloc_tests!`, fmi2-conformance/src/scaffold.rs); and in the
//! exact method with the state held, too.

use fmi2_conformance::alloc_count::{NONE, counted};
use fmi2_export::ffi::fmi2OK;
use fmi2_toy::vr;

fmi2_conformance::zero_alloc_tests!(fmi2_toy, info = &fmi2_toy::TOY, model_exchange = true);

/// The exact method (`mode = 2`) steps without allocating, and the state follows
/// `x(t + h) = u/k + (x(t) - u/k) e^(-k h)` (k = 2 and u = 1: x → 0.5).
#[test]
fn exact_method_allocates_nothing() {
    let fmu = instantiate(c"zero_alloc_exact");
    assert_eq!(fmu.set_integer(&[vr::MODE], &[2]), fmi2OK);
    fmu.initialize(0.0);
    assert_eq!(fmu.set_real(&[vr::U], &[1.0]), fmi2OK);
    let (failure, counts) =
        counted(|| (0..1000).find(|&k| fmu.do_step(f64::from(k) * 1e-3, 1e-3) != fmi2OK));
    assert_eq!(failure, None);
    assert_eq!(counts, NONE);
    let mut x = [0.0];
    assert_eq!(fmu.get_real(&[vr::X], &mut x), fmi2OK);
    // One second at k = 2 from 0: 0.5 (1 - e^-2), up to the rounding of 1000 steps.
    let expected = 0.5 * (1.0 - (-2.0f64).exp());
    assert!((x[0] - expected).abs() < 1e-12, "{} vs {expected}", x[0]);
}
