//! All `unsafe` code of the crate: loading an FMU's shared library and resolving its 34
//! functions (and its 10 Model Exchange functions, if it has them). Nothing here calls a
//! function of the FMU.
//!
//! Safety argument:
//! - **Loading** (`libloading::Library::new`: `dlopen`, `LoadLibraryExW`) runs the library's
//!   initialisers, and unloading (on drop) its terminators. An FMI 2.0 binary is meant to be
//!   loaded into an importer exactly this way (FMI 2.0.4 §2.1.1, §2.3), and what it runs
//!   cannot be checked from outside: like every importer (FMPy's `FMU2Slave`, the `fmi`
//!   crate's `Fmi2Import`), [`Library::load`] trusts the file it is given to be an FMI 2.0
//!   binary whose initialisers and terminators are sound to run (the FMUs of this workspace
//!   run none of their own, only Rust std's). That trust is the crate's one assumption about
//!   its input that no check backs; it is stated on [`Library::load`], which is a safe
//!   function so that the importer's users need no `unsafe`.
//! - **Signatures.** Each symbol is read as the function pointer type of its row in the one
//!   table (`fmi2_functions!` at the crate root): the FMI 2.0 signature of
//!   `fmi2FunctionTypes.h`, written with the `#[repr(C)]` types of `fmi2_export::ffi`. That is
//!   the type the symbol has, because the caller of `load` promises an FMI 2.0 binary, which
//!   exports these names with these signatures (FMI 2.0.4 §2.1.2); for the FMUs of this
//!   workspace the compiler checks every signature against the official headers
//!   (`fmi2-export/tests/abi.rs`, bindgen types of `fmi-sys`), and the in-process table
//!   (`fmi2_conformance::api!`) fails to compile on any mismatch.
//! - **Lifetime.** A pointer copied out of a `libloading::Symbol` no longer borrows the
//!   library, so the `libloading::Library` is kept in the same `Arc` as the table and not
//!   unloaded before the last clone of the [`Library`] is dropped (its field is declared
//!   last); every [`crate::Instance`] holds a clone. The crate calls the table only through
//!   a `Library` (`call.rs`); a copy of the table taken with `Library::api` can only be
//!   called in `unsafe` code, whose author then owns that promise.

use std::ffi::c_char;
use std::path::Path;

use fmi2_export::ffi::{
    fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Integer,
    fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type, fmi2ValueReference,
};

use std::sync::Arc;

use crate::{Fmi2Api, Fmi2MeApi, Library, LoadError, Loaded, Origin, fmi2EventInfo};

macro_rules! define_resolve {
    ($($field:ident = $symbol:literal : $ty:ty;)*) => {
        /// Resolves every function of [`crate::FMI2_FUNCTIONS`] in `lib`; else the names of
        /// those missing, in that order.
        fn resolve(lib: &libloading::Library) -> Result<Fmi2Api, Vec<&'static str>> {
            let mut missing = Vec::new();
            $(
                // SAFETY: the symbol is this FMI 2.0 function and `$ty` its signature (see
                // the module's safety argument); the copied pointer is kept with `lib`.
                let $field = match unsafe { lib.get::<$ty>($symbol) } {
                    Ok(symbol) => Some(*symbol),
                    Err(_) => {
                        missing.push($symbol);
                        None
                    }
                };
            )*
            match ($($field,)*) {
                ($(Some($field),)*) => Ok(Fmi2Api { $($field,)* }),
                _ => Err(missing),
            }
        }
    };
}

fmi2_functions!(define_resolve);

macro_rules! define_resolve_me {
    ($($field:ident = $symbol:literal : $ty:ty;)*) => {
        /// Resolves the functions of [`crate::FMI2_ME_FUNCTIONS`] in `lib`: `Ok(Some)` if all
        /// are exported, `Ok(None)` if none is (a Co-Simulation-only binary), else the names
        /// of those missing, in that order.
        fn resolve_me(lib: &libloading::Library) -> Result<Option<Fmi2MeApi>, Vec<&'static str>> {
            let mut missing = Vec::new();
            $(
                // SAFETY: the symbol is this FMI 2.0 function and `$ty` its signature (see
                // the module's safety argument); the copied pointer is kept with `lib`.
                let $field = match unsafe { lib.get::<$ty>($symbol) } {
                    Ok(symbol) => Some(*symbol),
                    Err(_) => {
                        missing.push($symbol);
                        None
                    }
                };
            )*
            match ($($field,)*) {
                ($(Some($field),)*) => Ok(Some(Fmi2MeApi { $($field,)* })),
                _ if missing.len() == crate::FMI2_ME_FUNCTIONS.len() => Ok(None),
                _ => Err(missing),
            }
        }
    };
}

fmi2_me_functions!(define_resolve_me);

impl Library {
    /// Loads the shared library at `path` and resolves every function of
    /// [`crate::FMI2_FUNCTIONS`], and those of [`crate::FMI2_ME_FUNCTIONS`] if it exports
    /// them (all ten, or none: a Co-Simulation-only binary); the error names the file and
    /// what is missing.
    ///
    /// # Trust
    ///
    /// `path` is taken to be an FMI 2.0 binary (`binaries/<platform>/<modelIdentifier>.<so|dll>`
    /// of an FMU), as by every importer: loading and unloading it runs its initialisers and
    /// terminators, and its `fmi2*` functions are called with the FMI 2.0 signatures
    /// (`fmi2FunctionTypes.h`). Any other shared library that exports these names may do
    /// anything when loaded or called. See the module's safety argument.
    pub fn load(path: impl AsRef<Path>) -> Result<Library, LoadError> {
        let path = path.as_ref();
        // SAFETY: an FMI 2.0 binary, which is sound to load and unload (the trust above and the
        // module's safety argument).
        let lib = unsafe { libloading::Library::new(path) }.map_err(|source| LoadError::Open {
            path: path.to_path_buf(),
            source,
        })?;
        let api = resolve(&lib).map_err(|missing| LoadError::Missing {
            path: path.to_path_buf(),
            missing,
        })?;
        let me = resolve_me(&lib).map_err(|missing| LoadError::IncompleteModelExchange {
            path: path.to_path_buf(),
            missing,
        })?;
        Ok(Library(Arc::new(Loaded {
            api,
            me,
            origin: Origin::File(path.to_path_buf()),
            _lib: Some(lib),
        })))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_file_is_an_open_error_naming_it() {
        let path = Path::new("/nonexistent/NoSuchFmu.so");
        // There is no such file, so nothing is loaded.
        let err = Library::load(path).unwrap_err();
        assert!(matches!(err, LoadError::Open { .. }), "{err:?}");
        assert!(
            err.to_string()
                .starts_with("cannot load /nonexistent/NoSuchFmu.so: "),
            "{err}"
        );
    }

    /// A library that exports no Model Exchange function (as a Co-Simulation-only FMU): the
    /// ME table is absent, not an error.
    #[cfg(target_os = "linux")]
    #[test]
    fn no_me_function_is_no_me_table() {
        // SAFETY: glibc is already loaded into this process (loading it again runs nothing);
        // only fmi2* names are looked up, and it exports none.
        let lib = unsafe { libloading::Library::new("libc.so.6") }.unwrap();
        assert!(matches!(resolve_me(&lib), Ok(None)));
    }

    /// A library without the functions: every one is named, in the order of the list.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_library_without_the_functions_names_them_all() {
        // glibc is already loaded into this process (loading it again runs nothing); no symbol
        // of it is resolved, as it exports no fmi2* name.
        let err = Library::load("libc.so.6").unwrap_err();
        let LoadError::Missing { path, missing } = &err else {
            panic!("{err:?}");
        };
        assert_eq!(path, Path::new("libc.so.6"));
        assert_eq!(missing[..], crate::FMI2_FUNCTIONS[..]);
        assert!(
            err.to_string().starts_with(
                "libc.so.6 does not export 34 of the 34 FMI 2.0 functions: \
                 fmi2GetTypesPlatform, fmi2GetVersion, "
            ),
            "{err}"
        );
    }
}
