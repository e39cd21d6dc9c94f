//! MATLAB MAT-files (Level 5, compressed or not) read through the
//! `matfile` crate: numeric vectors picked by variable name, as the
//! Bouc–Wen benchmark's users keep their records (`u`, `y`).
//!
//! A variable must be a real numeric vector (1 × N or N × 1, any numeric
//! class; converted to f64). Files holding only MATLAB objects, cells or
//! structs have no numeric variables that `matfile` reads: the error says
//! so and lists what it found.

use crate::error::{Error, Result};
use crate::oscillator::Record;
use matfile::{MatFile, NumericData};

/// An oscillator record from a MAT-file: the variables `vars` =
/// `FORCE[,DISPLACEMENT][,TIME]` (default `u`, and `y` with
/// `with_displacement`, the benchmark's names); without a time variable
/// `rate_hz` is needed.
pub fn parse_oscillator_mat(bytes: &[u8], origin: &str, vars: Option<&[String]>, rate_hz: Option<f64>, with_displacement: bool) -> Result<Record> {
    let defaults: Vec<String> = if with_displacement { vec!["u".into(), "y".into()] } else { vec!["u".into()] };
    let vars = vars.unwrap_or(&defaults);
    let need = if with_displacement { 2 } else { 1 };
    if vars.len() != need && vars.len() != need + 1 {
        let list = if with_displacement { "FORCE,DISPLACEMENT[,TIME]" } else { "FORCE[,TIME]" };
        return Err(Error::Input(format!("--vars {}: expected {list} ({} or {} names), got {}", vars.join(","), need, need + 1, vars.len())));
    }
    let mut v = read_vectors(bytes, origin, vars)?.into_iter();
    let force = v.next().unwrap_or_default();
    let displacement = if with_displacement { v.next().unwrap_or_default() } else { Vec::new() };
    let time = v.next();
    if time.is_some() && rate_hz.is_some() {
        return Err(Error::Input(format!("{origin}: both a time variable and --rate: give one")));
    }
    super::oscillator_csv::assemble(origin, time, force, displacement, rate_hz)
}

/// Whether a path names a MAT-file (by its extension, case-insensitive).
pub fn is_mat(path: &std::path::Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mat"))
}

/// The real numeric vectors `vars` of the MAT-file `bytes`, in order.
/// `origin` (the file name) starts every error.
pub fn read_vectors(bytes: &[u8], origin: &str, vars: &[String]) -> Result<Vec<Vec<f64>>> {
    let file = MatFile::parse(bytes).map_err(|e| {
        Error::Input(format!("{origin}: not a MAT-file hysfit can read ({e}; Level 5 files with numeric arrays are read)"))
    })?;
    let names = || {
        let n: Vec<String> = file.arrays().iter().map(|a| format!("{} ({})", a.name(), dims(a.size()))).collect();
        if n.is_empty() { "no numeric variables (objects, cells and structs are not read)".to_string() } else { n.join(", ") }
    };
    vars.iter()
        .map(|v| {
            let a = file
                .find_by_name(v.trim())
                .ok_or_else(|| Error::Input(format!("{origin}: no numeric variable `{v}`; the file has {}", names())))?;
            let size = a.size();
            if size.iter().filter(|&&d| d > 1).count() > 1 {
                return Err(Error::Input(format!("{origin}: variable `{v}` is {}: a vector (1 × N or N × 1) is needed", dims(size))));
            }
            let values = real_values(a.data()).ok_or_else(|| Error::Input(format!("{origin}: variable `{v}` is complex: a real vector is needed")))?;
            if let Some(i) = values.iter().position(|x| !x.is_finite()) {
                return Err(Error::Input(format!("{origin}: variable `{v}`, element {}: {} is not a finite number", i + 1, values[i])));
            }
            Ok(values)
        })
        .collect()
}

fn dims(size: &[usize]) -> String {
    size.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(" × ")
}

/// The real part as f64, None for complex data.
fn real_values(d: &NumericData) -> Option<Vec<f64>> {
    macro_rules! conv {
        ($real:expr, $imag:expr) => {
            if $imag.is_some() { None } else { Some($real.iter().map(|&x| x as f64).collect()) }
        };
    }
    match d {
        NumericData::Int8 { real, imag } => conv!(real, imag),
        NumericData::UInt8 { real, imag } => conv!(real, imag),
        NumericData::Int16 { real, imag } => conv!(real, imag),
        NumericData::UInt16 { real, imag } => conv!(real, imag),
        NumericData::Int32 { real, imag } => conv!(real, imag),
        NumericData::UInt32 { real, imag } => conv!(real, imag),
        NumericData::Int64 { real, imag } => conv!(real, imag),
        NumericData::UInt64 { real, imag } => conv!(real, imag),
        NumericData::Single { real, imag } => conv!(real, imag),
        NumericData::Double { real, imag } => conv!(real, imag),
    }
}
