//! Comparing two closed-loop CSV files (`time,theta1,theta2,tau1,tau2`), e.g. the Linux and
//! the Windows run of the same master.

/// One column's comparison.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ColumnDiff {
    pub(crate) name: String,
    /// max |a - b| over the rows (NaN if a NaN met a number).
    pub(crate) max_abs: f64,
    /// Rows whose two values have the same bits.
    pub(crate) identical: usize,
    /// Rows outside the tolerance.
    pub(crate) violations: usize,
    /// The first row outside the tolerance (data row index, a, b).
    pub(crate) first_violation: Option<(usize, f64, f64)>,
}

/// The comparison of two files with the same header and row count.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FileDiff {
    pub(crate) rows: usize,
    pub(crate) columns: Vec<ColumnDiff>,
}

impl FileDiff {
    /// True if every column is within the tolerance.
    pub(crate) fn passed(&self) -> bool {
        self.columns.iter().all(|c| c.violations == 0)
    }
}

fn parse(name: &str, text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| format!("{name}: empty file"))?
        .split(',')
        .map(str::to_owned)
        .collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let values = line
            .split(',')
            .map(|v| {
                v.parse::<f64>()
                    .map_err(|_| format!("{name}: line {}: `{v}` is not a number", i + 2))
            })
            .collect::<Result<Vec<f64>, String>>()?;
        if values.len() != header.len() {
            return Err(format!(
                "{name}: line {} has {} values, the header {}",
                i + 2,
                values.len(),
                header.len()
            ));
        }
        rows.push(values);
    }
    Ok((header, rows))
}

/// Whether `a` and `b` of column `name` agree within `tolerance`: angle columns (`theta…`,
/// rad) absolutely, |a - b| <= tolerance; every other column (torques, N·m) relatively,
/// |a - b| <= tolerance · max(1, |a|). Equal bits always agree (NaN included).
pub(crate) fn within(name: &str, a: f64, b: f64, tolerance: f64) -> bool {
    if a.to_bits() == b.to_bits() {
        return true;
    }
    let d = (a - b).abs();
    if name.starts_with("theta") {
        d <= tolerance
    } else {
        d <= tolerance * a.abs().max(1.0)
    }
}

/// Compares the CSV texts `a` and `b` (named `name_a`, `name_b` in errors): the headers
/// and the row counts must be equal and the `time` column (the first) identical to the bit;
/// every other column is summarised in a [`ColumnDiff`] with [`within`] as the tolerance.
pub(crate) fn compare_csv(
    (name_a, a): (&str, &str),
    (name_b, b): (&str, &str),
    tolerance: f64,
) -> Result<FileDiff, String> {
    let (ha, ra) = parse(name_a, a)?;
    let (hb, rb) = parse(name_b, b)?;
    if ha != hb {
        return Err(format!(
            "different headers: {name_a} has `{}`, {name_b} has `{}`",
            ha.join(","),
            hb.join(",")
        ));
    }
    if ha.first().map(String::as_str) != Some("time") {
        return Err(format!("{name_a}: the first column is not `time`"));
    }
    if ra.len() != rb.len() {
        return Err(format!(
            "different row counts: {name_a} has {}, {name_b} has {}",
            ra.len(),
            rb.len()
        ));
    }
    if let Some(i) = ra
        .iter()
        .zip(&rb)
        .position(|(x, y)| x[0].to_bits() != y[0].to_bits())
    {
        return Err(format!(
            "different time column: data row {i} has time {:e} in {name_a}, {:e} in {name_b}",
            ra[i][0], rb[i][0]
        ));
    }
    let columns = ha
        .iter()
        .enumerate()
        .skip(1)
        .map(|(j, name)| {
            let mut c = ColumnDiff {
                name: name.clone(),
                max_abs: 0.0,
                identical: 0,
                violations: 0,
                first_violation: None,
            };
            for (i, (x, y)) in ra.iter().zip(&rb).enumerate() {
                let (x, y) = (x[j], y[j]);
                if x.to_bits() == y.to_bits() {
                    c.identical += 1;
                    continue;
                }
                let d = (x - y).abs();
                c.max_abs = if d.is_nan() { d } else { c.max_abs.max(d) };
                if !within(name, x, y, tolerance) {
                    c.violations += 1;
                    c.first_violation.get_or_insert((i, x, y));
                }
            }
            c
        })
        .collect();
    Ok(FileDiff {
        rows: ra.len(),
        columns,
    })
}

/// The table of a comparison: one line per column.
pub(crate) fn table(file: &str, diff: &FileDiff, tolerance: f64) -> String {
    let mut out = format!(
        "{file}: {} rows, time column identical\n  {:<8} {:>12} {:>15}  {}\n",
        diff.rows, "column", "max |a-b|", "bit-identical", "within tolerance"
    );
    for c in &diff.columns {
        let rule = if c.name.starts_with("theta") {
            format!("|a-b| <= {tolerance:e}")
        } else {
            format!("|a-b| <= {tolerance:e}*max(1,|a|)")
        };
        let verdict = match c.first_violation {
            None => format!("yes ({rule})"),
            Some((i, a, b)) => format!(
                "NO: {} rows ({rule}), first at data row {i}: {a:e} vs {b:e}",
                c.violations
            ),
        };
        out.push_str(&format!(
            "  {:<8} {:>12.3e} {:>15}  {verdict}\n",
            c.name,
            c.max_abs,
            format!("{}/{}", c.identical, diff.rows)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: &str = "time,theta1,theta2,tau1,tau2\n0e0,0e0,0e0,1e0,-2e0\n1e-3,1e-1,2e-1,3e0,4e2\n";

    #[test]
    fn identical_files() {
        let d = compare_csv(("a", A), ("b", A), 1e-12).unwrap();
        assert!(d.passed());
        assert_eq!(d.rows, 2);
        assert_eq!(d.columns.len(), 4);
        for c in &d.columns {
            assert_eq!((c.identical, c.violations, c.max_abs), (2, 0, 0.0), "{c:?}");
        }
        assert!(table("imc.csv", &d, 1e-12).contains("2/2"));
    }

    #[test]
    fn tolerances() {
        // theta1 off by 1e-13 (within 1e-12 absolute); tau2 = 400 off by 1e-10 (within
        // 1e-12 * 400 = 4e-10 relative, beyond it absolutely).
        let b = "time,theta1,theta2,tau1,tau2\n0e0,0e0,0e0,1e0,-2e0\n1e-3,1.000000000001e-1,2e-1,3e0,4.000000000001e2\n";
        let d = compare_csv(("a", A), ("b", b), 1e-12).unwrap();
        assert!(d.passed(), "{d:?}");
        assert_eq!(d.columns[0].identical, 1);
        assert!(d.columns[0].max_abs > 0.0 && d.columns[0].max_abs < 1e-12);
        assert!(within("tau2", 400.0, 400.0 + 1e-10, 1e-12));
        assert!(!within("tau2", 0.5, 0.5 + 2e-12, 1e-12));
        assert!(!within("theta2", 400.0, 400.0 + 1e-10, 1e-12));
        assert!(within("theta1", f64::NAN, f64::NAN, 0.0));
        assert!(!within("theta1", f64::NAN, 0.0, 1.0));

        let c = "time,theta1,theta2,tau1,tau2\n0e0,0e0,1e-11,1e0,-2e0\n1e-3,1e-1,2e-1,3e0,4e2\n";
        let d = compare_csv(("a", A), ("c", c), 1e-12).unwrap();
        assert!(!d.passed());
        assert_eq!(d.columns[1].violations, 1);
        assert_eq!(d.columns[1].first_violation, Some((0, 0.0, 1e-11)));
        assert!(table("x", &d, 1e-12).contains("NO: 1 rows"));
    }

    #[test]
    fn structural_differences_are_errors() {
        let header = "time,theta1,theta2,tau1\n0e0,0e0,0e0,1e0\n";
        let e = compare_csv(("a", A), ("b", header), 1e-12).unwrap_err();
        assert!(e.contains("different headers"), "{e}");
        let short = "time,theta1,theta2,tau1,tau2\n0e0,0e0,0e0,1e0,-2e0\n";
        let e = compare_csv(("a", A), ("b", short), 1e-12).unwrap_err();
        assert!(e.contains("different row counts"), "{e}");
        let time = "time,theta1,theta2,tau1,tau2\n0e0,0e0,0e0,1e0,-2e0\n1.0000000001e-3,1e-1,2e-1,3e0,4e2\n";
        let e = compare_csv(("a", A), ("b", time), 1.0).unwrap_err();
        assert!(e.contains("different time column"), "{e}");
        let bad = "time,theta1,theta2,tau1,tau2\n0e0,x,0e0,1e0,-2e0\n";
        let e = compare_csv(("a", A), ("b", bad), 1e-12).unwrap_err();
        assert!(e.contains("`x` is not a number"), "{e}");
        let ragged = "time,theta1,theta2,tau1,tau2\n0e0,0e0\n";
        assert!(compare_csv(("a", A), ("b", ragged), 1e-12).is_err());
        assert!(compare_csv(("a", ""), ("b", A), 1e-12).is_err());
    }
}
