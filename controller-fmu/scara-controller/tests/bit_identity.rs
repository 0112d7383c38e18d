//! Regression fingerprints of complete runs: every output bit and the model's own FMU-state
//! payload (`CoSimModel::write_state`) after a run, for every mode, structure, state
//! dimension, reference source and `master_delay`, hashed (FNV-1a) and compared with values
//! recorded before the per-step code was specialised to the active state dimension. A change
//! of any bit of any output at any point, or of the serialized state, changes the hash.
//!
//! The runs drive the controller open loop with deterministic non-trivial angles and external
//! references (signed zeros at the start, then sinusoids), change the step size (three
//! sizes, so the two-entry discretisation cache also evicts) and continue half-way from a
//! serialized FMU state in a fresh instance.

use fmi2_export::instance::Sim;
use fmi2_export::{CoSimModel, StateWriter, VariableAccess, at_start, fmu_state};
use scara_controller::model::ScaraController;
use scara_controller::variables::vr;

/// FNV-1a, 64 bit.
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 = (self.0 ^ u64::from(x)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn f64(&mut self, v: f64) {
        self.bytes(&v.to_bits().to_le_bytes());
    }
}

/// The model's own state payload (inputs and parameters are the export layer's).
fn own_state(c: &ScaraController) -> Vec<u8> {
    let mut w = StateWriter::default();
    c.write_state(&mut w);
    w.into_bytes()
}

/// Hashes of (outputs at every point, own state payload at the end) of a 600-step run.
fn run(ints: &[(u32, i32)], reals: &[(u32, f64)]) -> (u64, u64) {
    let mut c = at_start::<ScaraController>().unwrap();
    for &(r, v) in ints {
        c.set_integer(r, v).unwrap();
    }
    for &(r, v) in reals {
        c.set_real(r, v).unwrap();
    }
    // Signed zeros as the first inputs.
    for r in [vr::THETA1, vr::THETA2, vr::THETA1_REF, vr::THETA2_REF] {
        c.set_real(r, -0.0).unwrap();
    }
    c.enter_initialization(0.0).unwrap();
    c.exit_initialization(0.0).unwrap();
    let outputs = [
        vr::TAU1,
        vr::TAU2,
        vr::THETA1_REF_FILTERED,
        vr::THETA2_REF_FILTERED,
        vr::MODEL_THETA1,
        vr::MODEL_THETA2,
    ];
    let mut hash = Fnv::new();
    let mut t = 0.0_f64;
    for k in 0..600 {
        if k > 0 {
            let s = t;
            c.set_real(vr::THETA1, 0.3 * (5.0 * s).sin() + 0.01 * s)
                .unwrap();
            c.set_real(vr::THETA2, -0.2 * (3.0 * s + 0.5).sin())
                .unwrap();
            c.set_real(vr::THETA1_REF, 0.5 * (2.0 * s).cos()).unwrap();
            c.set_real(vr::THETA2_REF, if k < 300 { 0.0 } else { -0.25 })
                .unwrap();
        }
        for r in outputs {
            hash.f64(c.get_real(r).unwrap());
        }
        if k == 300 {
            // Through a serialized FMU state into a fresh instance and on from there.
            let mut sim = Sim::<ScaraController>::new().unwrap();
            sim.model = c.clone();
            c = fmu_state::deserialize::<ScaraController>(&fmu_state::serialize(&sim))
                .unwrap()
                .model;
        }
        let h = match k {
            400..=402 => 5e-4,
            _ if k % 50 == 7 => 2e-3,
            _ => 1e-3,
        };
        c.do_step(t, h).unwrap();
        t += h;
    }
    for r in outputs {
        hash.f64(c.get_real(r).unwrap());
    }
    let mut state = Fnv::new();
    state.bytes(&own_state(&c));
    (hash.0, state.0)
}

/// A configuration: `(name, integers, reals)` set by value reference.
type Case = (&'static str, Vec<(u32, i32)>, Vec<(u32, f64)>);

/// The configurations.
fn cases() -> Vec<Case> {
    use scara_controller::variables::{mode, reference, structure};
    let imc = |s: i32, n1: i32, n2: i32| {
        vec![
            (vr::MODE, mode::IMC),
            (vr::STRUCTURE, s),
            (vr::N1, n1),
            (vr::N2, n2),
        ]
    };
    let with = |mut v: Vec<(u32, i32)>, extra: &[(u32, i32)]| {
        v.extend_from_slice(extra);
        v
    };
    let ext = (vr::REFERENCE, reference::EXTERNAL);
    let delay = (vr::MASTER_DELAY, 1);
    let (c, l) = (structure::CLASSICAL, structure::LITERAL);
    let steps = vec![(vr::STEP_TIME, 0.05), (vr::STEP_THETA2, -0.1)];
    vec![
        ("default", vec![], vec![]),
        ("classical 3/3 (4 states)", imc(c, 3, 3), steps.clone()),
        ("classical 4/3 (5 states)", imc(c, 4, 3), steps.clone()),
        ("classical 4/4 (6 states)", imc(c, 4, 4), vec![]),
        ("classical 5/4 (7 states)", imc(c, 5, 4), vec![]),
        ("classical 6/4 (8 states)", imc(c, 6, 4), steps.clone()),
        ("classical 6/5 (9 states)", imc(c, 6, 5), vec![]),
        ("classical 6/6 (10 states)", imc(c, 6, 6), vec![]),
        ("literal 3/3 (10 states)", imc(l, 3, 3), steps.clone()),
        ("literal 4/3 (11 states)", imc(l, 4, 3), vec![]),
        ("literal 4/4 (12 states)", imc(l, 4, 4), vec![]),
        ("literal 5/4 (13 states)", imc(l, 5, 4), steps.clone()),
        ("literal 5/5 (14 states)", imc(l, 5, 5), vec![]),
        ("literal 6/5 (15 states)", imc(l, 6, 5), vec![]),
        ("literal 6/6 (16 states)", imc(l, 6, 6), steps.clone()),
        ("pid", vec![(vr::MODE, mode::PID)], steps.clone()),
        ("pid external", vec![(vr::MODE, mode::PID), ext], vec![]),
        (
            "pid external delayed",
            vec![(vr::MODE, mode::PID), ext, delay],
            vec![],
        ),
        ("classical external", with(imc(c, 3, 4), &[ext]), vec![]),
        (
            "classical external, Tr1 = 0",
            with(imc(c, 3, 4), &[ext]),
            vec![(vr::TR1, 0.0), (vr::TR2, 0.02)],
        ),
        (
            "classical external delayed, Tr = 0",
            with(imc(c, 5, 3), &[ext, delay]),
            vec![(vr::TR1, 0.0), (vr::TR2, 0.0)],
        ),
        (
            "classical delayed",
            with(imc(c, 3, 3), &[delay]),
            steps.clone(),
        ),
        (
            "literal external delayed",
            with(imc(l, 4, 6), &[ext, delay]),
            vec![],
        ),
        (
            "literal, Tr = 0",
            imc(l, 3, 5),
            vec![(vr::TR1, 0.0), (vr::TR2, 0.0)],
        ),
    ]
}

/// Recorded with the implementation before the specialisation (commit 01a6455).
const EXPECTED: &[(&str, u64, u64)] = &[
    ("default", 0xe8d2afcca9ad45ee, 0x0dbfe5bba40a3729),
    (
        "classical 3/3 (4 states)",
        0x2678ff999277eed5,
        0x73876d8a7076cdee,
    ),
    (
        "classical 4/3 (5 states)",
        0x5fbb266abb7a7216,
        0x6febb12e2931984c,
    ),
    (
        "classical 4/4 (6 states)",
        0xa2b4b5d264b61b9d,
        0xdaff8940dda7886f,
    ),
    (
        "classical 5/4 (7 states)",
        0xd226dec156b6d684,
        0xb4df24a85eba969a,
    ),
    (
        "classical 6/4 (8 states)",
        0x88bcc58f2d2bd7a5,
        0xcac15278fff4cd0c,
    ),
    (
        "classical 6/5 (9 states)",
        0x740380cf9ee769a5,
        0x01842491edaf2758,
    ),
    (
        "classical 6/6 (10 states)",
        0x65016ed34d3f20b7,
        0x237d1182c1a5bad7,
    ),
    (
        "literal 3/3 (10 states)",
        0x41200ef0e93c4bca,
        0xb1ef83b6b34a1458,
    ),
    (
        "literal 4/3 (11 states)",
        0x577eaae136fba2de,
        0xe9e75cddda523025,
    ),
    (
        "literal 4/4 (12 states)",
        0x875cbb200c9d035c,
        0x8c9e7490bb951fde,
    ),
    (
        "literal 5/4 (13 states)",
        0x883dddaceb5e7381,
        0xd11e25f4195e5b96,
    ),
    (
        "literal 5/5 (14 states)",
        0x09593de8655eb5fd,
        0x70c1807f69252034,
    ),
    (
        "literal 6/5 (15 states)",
        0xb334f59aa086a67c,
        0x30bc23df929b9990,
    ),
    (
        "literal 6/6 (16 states)",
        0xf9a0a99015b8f7b9,
        0x1be00c76bcfea46f,
    ),
    ("pid", 0x96214dcef7d2c27f, 0xdb75b357da6bdd42),
    ("pid external", 0x6b32110468bc6e2b, 0x760b61f943c44fea),
    (
        "pid external delayed",
        0x1ede79b6fbbf64d6,
        0xc52f1103ab318818,
    ),
    ("classical external", 0xd815d0aaf875c357, 0x812f6dc9e52b50da),
    (
        "classical external, Tr1 = 0",
        0x2b97da3b1f44024b,
        0xd5698c6428f363bb,
    ),
    (
        "classical external delayed, Tr = 0",
        0xcce6515982957f7d,
        0xee3d00ee92e16508,
    ),
    ("classical delayed", 0x33bba8dc773228c7, 0x514bdf158b93014a),
    (
        "literal external delayed",
        0xd53223011d001d40,
        0x261d71f9c2cf5c8a,
    ),
    ("literal, Tr = 0", 0xcc9e6a28c6ca8d0c, 0x77e77e8e4156c2ef),
];

#[test]
fn runs_are_bit_identical_to_the_recorded_ones() {
    let got: Vec<(&str, u64, u64)> = cases()
        .into_iter()
        .map(|(name, ints, reals)| {
            let (o, s) = run(&ints, &reals);
            (name, o, s)
        })
        .collect();
    if std::env::var_os("PRINT_FINGERPRINTS").is_some() {
        for (name, o, s) in &got {
            println!("    ({name:?}, {o:#018x}, {s:#018x}),");
        }
    }
    assert_eq!(got.len(), EXPECTED.len(), "one fingerprint per case");
    for (g, e) in got.iter().zip(EXPECTED) {
        assert_eq!(
            g, e,
            "{}: outputs or state differ from the recorded run",
            g.0
        );
    }
}
