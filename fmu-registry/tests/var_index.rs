//! `VarIndex`, the constant-time lookup the FMI layer uses, against the reference search
//! `ModelInfo::variable` on both FMUs' tables, and its compile-time checks (run here as
//! run-time panics).

use std::panic::catch_unwind;

use fmu_registry::plant::PLANT;
use model_description::{BaseType, ModelInfo, VR_LIMIT, VarIndex, Variable};

const BASES: [BaseType; 4] = [
    BaseType::Real,
    BaseType::Integer,
    BaseType::Boolean,
    BaseType::String,
];

fn same(a: Option<&Variable>, b: Option<&Variable>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => std::ptr::eq(a, b),
        (None, None) => true,
        _ => false,
    }
}

fn check_agrees(info: &ModelInfo) {
    let index = VarIndex::new(info.variables);
    assert!(std::ptr::eq(index.variables(), info.variables));
    let probes = (0..VR_LIMIT as u32 + 64).chain([u32::MAX, u32::MAX - 1, 1 << 31]);
    let mut found = 0;
    for vr in probes {
        for base in BASES {
            let fast = index.get(vr, base);
            assert!(
                same(fast, info.variable(vr, base)),
                "{}: vr {vr}, {base:?}",
                info.model_identifier
            );
            found += usize::from(fast.is_some());
        }
    }
    // Every variable is reachable through the index.
    assert_eq!(found, info.variables.len(), "{}", info.model_identifier);
}

#[test]
fn index_agrees_with_the_search_on_every_fmu() {
    for fmu in fmu_registry::FMUS {
        check_agrees(fmu.info);
    }
}

#[test]
fn value_references_fit_the_index() {
    for info in fmu_registry::FMUS.iter().map(|f| f.info) {
        for v in info.variables {
            assert!((v.value_reference as usize) < VR_LIMIT, "{}", v.name);
        }
    }
}

fn with_vr(vr: u32) -> Variable {
    Variable {
        value_reference: vr,
        ..PLANT.variables[0]
    }
}

fn panic_message(table: Vec<Variable>) -> String {
    let table: &'static [Variable] = Vec::leak(table);
    let payload = catch_unwind(|| VarIndex::new(table)).expect_err("VarIndex::new must panic");
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

#[test]
fn invalid_tables_are_rejected() {
    let msg = panic_message(vec![with_vr(1), with_vr(1)]);
    assert!(msg.contains("share a value reference"), "{msg}");
    let msg = panic_message(vec![with_vr(VR_LIMIT as u32)]);
    assert!(msg.contains(">= VR_LIMIT"), "{msg}");
    let msg = panic_message((0..255).map(|_| with_vr(0)).collect());
    assert!(msg.contains("more than 254 variables"), "{msg}");
    // The same value reference in two base types is legal (FMI 2.0 §2.2.7).
    let boolean = Variable {
        ty: model_description::VarType::Boolean { start: Some(true) },
        ..with_vr(1)
    };
    let table: &'static [Variable] = Vec::leak(vec![with_vr(1), boolean]);
    let index = VarIndex::new(table);
    assert!(same(index.get(1, BaseType::Real), Some(&table[0])));
    assert!(same(index.get(1, BaseType::Boolean), Some(&table[1])));
    assert!(index.get(1, BaseType::Integer).is_none());
}
