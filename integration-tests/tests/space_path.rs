//! The archive unzipped below a directory whose name has a space, so the resource URI the
//! importer sends carries `%20` (docs/design/fmi2-export.md §3, §14). The importer unzips into
//! `$TMPDIR`: this file changes that process-global variable, so it has its own test binary
//! with this single test.

use scara_master::{Fmu, archive, logging::take_messages, master::run_open_loop};

#[test]
fn archive_unzipped_below_a_path_with_a_space_works() {
    archive::ensure_fmus().unwrap();
    let plain = Fmu::plant().unwrap();
    let spaced_tmp = tempfile::Builder::new()
        .prefix("scara fmu ")
        .tempdir()
        .unwrap();
    // SAFETY: the only test of this binary; no other thread reads the environment now.
    unsafe { std::env::set_var("TMPDIR", spaced_tmp.path()) };
    let spaced = Fmu::plant().unwrap();
    // SAFETY: as above.
    unsafe { std::env::remove_var("TMPDIR") };

    assert!(spaced.unzipped_dir().starts_with(spaced_tmp.path()));
    let uri = spaced.resource_uri();
    assert!(
        uri.starts_with("file:///") && uri.contains("scara%20fmu%20"),
        "{uri}"
    );

    // The FMU decodes the URI (it logs the resource directory when logging is on).
    let s = spaced.instantiate("spaced").unwrap();
    let log: String = take_messages("spaced")
        .iter()
        .map(|m| m.text.clone())
        .collect();
    let dir = spaced.unzipped_dir().join("resources");
    assert!(
        log.contains(&format!("resources: {})", dir.display())),
        "{log}"
    );
    drop(s);

    let tau = |t: f64| [0.01 * (10.0 * t).sin(), -0.005];
    let a = run_open_loop(&plain, &[], tau, 1e-3, 0.2).unwrap();
    let b = run_open_loop(&spaced, &[], tau, 1e-3, 0.2).unwrap();
    assert_eq!(a.len(), 201);
    let bits = |rows: &[scara_master::Row]| rows.iter().map(|r| r.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
}
