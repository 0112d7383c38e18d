//! A packaged FMU as the benchmarks use it: the importer's [`Library`] (`fmi2-loader`, which
//! does every FMI call) and the GUID its instances get. No `unsafe` here: the benchmarks call
//! the importer's safe [`Instance`], whose step path (`get_real`, `set_real`, `do_step`) is
//! the raw C call plus a compare and a branch on the status, as a C master's
//! `if (status != fmi2OK)`.

use std::path::Path;

use fmi2_loader::{Instance, InstantiateArgs, Library};

/// A loaded FMU shared library and the GUID passed to `fmi2Instantiate`. Cheap to clone.
#[derive(Debug, Clone)]
pub struct Fmu {
    lib: Library,
    guid: String,
}

impl Fmu {
    /// Loads `path` and resolves its functions (`fmi2-loader`); `guid` is passed to
    /// `fmi2Instantiate`.
    pub fn open(path: &Path, guid: &str) -> Result<Fmu, String> {
        Ok(Fmu {
            lib: Library::load(path).map_err(|e| e.to_string())?,
            guid: guid.to_owned(),
        })
    }

    /// `fmi2Instantiate` (Co-Simulation, not visible, logging off; resource location
    /// `file:///tmp/`, which these FMUs do not read), with the importer's C logger.
    pub fn instantiate(&self, name: &str) -> Result<Instance, String> {
        self.lib
            .instantiate(&self.args(name))
            .map_err(|e| e.to_string())
    }

    /// [`Fmu::instantiate`] as a Model Exchange instance (`fmi2ModelExchange`), for the
    /// importer's typed ME calls (`set_time`, `set_continuous_states`, `get_derivatives`, …).
    pub fn instantiate_me(&self, name: &str) -> Result<Instance, String> {
        self.lib
            .instantiate_me(&self.args(name))
            .map_err(|e| e.to_string())
    }

    /// The arguments of both instantiations.
    fn args<'a>(&'a self, name: &'a str) -> InstantiateArgs<'a> {
        InstantiateArgs {
            name,
            guid: &self.guid,
            resource_location: Some("file:///tmp/"),
            visible: false,
            logging_on: false,
        }
    }
}
