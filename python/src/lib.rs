//! The Python extension module `wvbi._wvbi` (the `wvbi` package re-exports it; see
//! python/wvbi/). Each binding validates its Python arguments, releases the GIL for the work and
//! calls the `wvbi` library: nothing here computes physics. Errors become the exceptions of
//! `wvbi.errors` with wvbi's located messages; bad arrays are `TypeError`s naming the argument.

mod arrays;
mod config_dict;
mod errors;
mod log;
mod modes;
mod road;
mod run;
mod signal;
mod wind;

use pyo3::prelude::*;

/// The native part of the `wvbi` package.
#[pymodule]
fn _wvbi(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add("__version__", wvbi::PROGRAM_VERSION)?;
    module.add_function(wrap_pyfunction!(wind::wind_field, module)?)?;
    module.add_class::<wind::WindField>()?;
    module.add_function(wrap_pyfunction!(log::read_log, module)?)?;
    module.add_class::<log::Log>()?;
    module.add_class::<log::Channel>()?;
    module.add_function(wrap_pyfunction!(road::road_profile, module)?)?;
    module.add_class::<road::RoadProfile>()?;
    module.add_function(wrap_pyfunction!(modes::modes, module)?)?;
    module.add_class::<modes::Modes>()?;
    module.add_function(wrap_pyfunction!(run::run, module)?)?;
    module.add_class::<run::RunFolder>()?;
    module.add_class::<run::Table>()?;
    signal::register(module)?;
    Ok(())
}
