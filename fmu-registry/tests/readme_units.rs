//! Each FMU's README variable table promises a unit and a display unit per variable (the
//! column "unit (display)": `rad (deg)`, `N.m`, …); the modelDescription.xml rows (the
//! variable table the XML is written from) must say the same: `unit` and `displayUnit`. And
//! the README lists every Real variable of the table with its unit, so a table the test does
//! not recognise (a renamed column, say) fails rather than checking nothing.

use std::path::Path;

use model_description::{VarType, Variable};

/// `(unit, display unit)` of a Real variable; `None` for other base types.
fn units(v: &Variable) -> Option<(Option<&str>, Option<&str>)> {
    match v.ty {
        VarType::Real {
            unit, display_unit, ..
        } => Some((unit, display_unit)),
        _ => None,
    }
}

/// `"rad (deg)"` → `(Some("rad"), Some("deg"))`; `""` → `(None, None)`.
fn promised(cell: &str) -> (Option<&str>, Option<&str>) {
    let cell = cell.trim();
    if cell.is_empty() || cell == "–" || cell == "-" {
        return (None, None);
    }
    match cell.split_once(" (") {
        Some((u, d)) => (Some(u.trim()), Some(d.trim_end_matches(')').trim())),
        None => (Some(cell), None),
    }
}

#[test]
fn readme_units_match_the_model_description() {
    for fmu in fmu_registry::FMUS {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join(fmu.folder)
            .join("README.md");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut column = None;
        let mut checked: Vec<&str> = Vec::new();
        for line in text.lines() {
            if !line.trim_start().starts_with('|') {
                // A table ends at the first line that is not a row.
                column = None;
                continue;
            }
            let cells: Vec<&str> = line.trim().trim_matches('|').split('|').collect();
            if cells.first().is_some_and(|c| c.trim() == "name") {
                column = cells.iter().position(|c| c.trim() == "unit (display)");
                continue;
            }
            let (Some(col), Some(names)) = (column, cells.first()) else {
                continue;
            };
            if !names.trim().starts_with('`') {
                continue;
            }
            let Some(cell) = cells.get(col) else {
                panic!("{}/README.md: row without a unit cell: {line}", fmu.folder);
            };
            let names: Vec<&str> = names
                .split(',')
                .map(|n| n.trim().trim_matches('`'))
                .collect();
            // One unit for all names, or one per name (`N.m/rad, N.m/(rad.s), N.m.s/rad`).
            let cell_units: Vec<&str> = cell.split(", ").collect();
            for (k, &name) in names.iter().enumerate() {
                let cell = if cell_units.len() == names.len() {
                    cell_units[k]
                } else {
                    cell
                };
                let (unit, display) = promised(cell);
                let v = fmu
                    .info
                    .variables
                    .iter()
                    .find(|v| v.name == name)
                    .unwrap_or_else(|| panic!("{}: README names unknown '{name}'", fmu.folder));
                if let Some(actual) = units(v) {
                    assert_eq!(
                        actual,
                        (unit, display),
                        "{}/README.md: '{name}' promises {unit:?} ({display:?})",
                        fmu.folder
                    );
                    checked.push(v.name);
                }
            }
        }
        // Every Real variable has its unit promised (the table is the independent list: what
        // the README's rows name is checked above, what they leave out here).
        let missing: Vec<&str> = fmu
            .info
            .variables
            .iter()
            .filter(|v| units(v).is_some() && !checked.contains(&v.name))
            .map(|v| v.name)
            .collect();
        assert!(
            missing.is_empty(),
            "{}/README.md: no row with a \"unit (display)\" cell for the Real variables {missing:?}",
            fmu.folder
        );
    }
}
