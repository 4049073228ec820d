//! Reader for particle data files in LAMMPS `atom_style granular` form
//! (`id type diameter density x y z`), the form of the benchmark cases' lattice
//! and bed files, so soilbin starts from exactly the positions LIGGGHTS and
//! LAMMPS read.

use std::path::Path;

use glam::DVec3;

use crate::error::{DemError, Result};

/// One atom line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Atom {
    pub id: u64,
    pub atom_type: u32,
    pub diameter_m: f64,
    pub density_kg_per_m3: f64,
    pub position_m: DVec3,
}

/// Box and atoms of a data file.
#[derive(Clone, Debug, PartialEq)]
pub struct DataFile {
    pub box_lo_m: DVec3,
    pub box_hi_m: DVec3,
    pub atoms: Vec<Atom>,
}

/// Where the parser is: the header (counts, box), the `Atoms` section, or another
/// section (`Velocities`, `Masses`, ...), whose lines are skipped.
#[derive(Clone, Copy, PartialEq)]
enum Section {
    Header,
    Atoms,
    Other,
}

/// Parse data-file text; `path` names the file in errors, which give the 1-based line.
/// Nothing is allocated from the declared atom count: atoms are pushed as their lines
/// are read, and a line past the declared count is refused.
pub fn parse(text: &str, path: &str) -> Result<DataFile> {
    let err = |line: usize, m: String| DemError::DataFile {
        path: path.to_string(),
        line,
        message: m,
    };
    let mut n_atoms: Option<usize> = None;
    let mut lo = DVec3::ZERO;
    let mut hi = DVec3::ZERO;
    let mut atoms = Vec::new();
    let mut section = Section::Header;
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if k == 0 || line.is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        // A section keyword (LAMMPS: `Atoms`, `Velocities`, `Pair Coeffs`) starts with a
        // letter and is short; a long line starting with a letter is a bad atom line.
        if f[0].starts_with(|c: char| c.is_ascii_alphabetic()) && f.len() <= 3 {
            section = match f[0] {
                "Atoms" if n_atoms.is_none() => {
                    return Err(err(
                        line_no,
                        "`Atoms` section before the `N atoms` header line".into(),
                    ))
                }
                "Atoms" => Section::Atoms,
                _ => Section::Other,
            };
            continue;
        }
        match section {
            Section::Other => continue,
            Section::Atoms => {
                let declared = n_atoms.unwrap_or(0);
                if atoms.len() == declared {
                    return Err(err(
                        line_no,
                        format!("more atom lines than the {declared} the header declares"),
                    ));
                }
                atoms.push(atom(&f, line_no, &err)?);
            }
            Section::Header => header_line(&f, line_no, &err, &mut n_atoms, &mut lo, &mut hi)?,
        }
    }
    let n = n_atoms.ok_or_else(|| err(1, "no 'N atoms' line".into()))?;
    if atoms.len() != n {
        return Err(err(
            text.lines().count(),
            format!("header says {n} atoms, found {}", atoms.len()),
        ));
    }
    Ok(DataFile {
        box_lo_m: lo,
        box_hi_m: hi,
        atoms,
    })
}

/// At most 60 characters of `s`, for quoting a bad line in a one-line error.
fn clip(s: &str) -> String {
    match s.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

fn header_line(
    f: &[&str],
    line_no: usize,
    err: &impl Fn(usize, String) -> DemError,
    n_atoms: &mut Option<usize>,
    lo: &mut DVec3,
    hi: &mut DVec3,
) -> Result<()> {
    if f.len() == 2 && f[1] == "atoms" {
        let n: usize = f[0].parse().map_err(|_| {
            err(
                line_no,
                format!("atom count '{}' is not a non-negative integer", clip(f[0])),
            )
        })?;
        *n_atoms = Some(n);
    } else if f.len() == 4 && f[3].ends_with("hi") {
        let bound = |s: &str| -> Result<f64> {
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(err(
                    line_no,
                    format!("box bound '{}' is not a finite number", clip(s)),
                )),
            }
        };
        let (a, b) = (bound(f[0])?, bound(f[1])?);
        if a >= b {
            return Err(err(
                line_no,
                format!("box bound {} = {a} must be below {} = {b}", f[2], f[3]),
            ));
        }
        match (f[2], f[3]) {
            ("xlo", "xhi") => (lo.x, hi.x) = (a, b),
            ("ylo", "yhi") => (lo.y, hi.y) = (a, b),
            ("zlo", "zhi") => (lo.z, hi.z) = (a, b),
            (l, h) => {
                return Err(err(
                    line_no,
                    format!("unknown bound '{} {}'", clip(l), clip(h)),
                ))
            }
        }
    }
    // other header lines (atom types, tilt factors, bond counts) do not concern a
    // granular sphere file and are skipped, as LAMMPS-written files may carry them
    Ok(())
}

fn atom(f: &[&str], line_no: usize, err: &impl Fn(usize, String) -> DemError) -> Result<Atom> {
    if f.len() < 7 {
        return Err(err(
            line_no,
            format!(
                "atom line needs 7 fields (id type diameter density x y z), found {}",
                f.len()
            ),
        ));
    }
    let num = |i: usize, name: &str| -> Result<f64> {
        let v: f64 = f[i]
            .parse()
            .map_err(|_| err(line_no, format!("{name} '{}' is not a number", clip(f[i]))))?;
        if !v.is_finite() {
            return Err(err(line_no, format!("{name} is not finite")));
        }
        Ok(v)
    };
    let atom = Atom {
        id: f[0]
            .parse()
            .map_err(|_| err(line_no, format!("id '{}' is not an integer", clip(f[0]))))?,
        atom_type: f[1]
            .parse()
            .map_err(|_| err(line_no, format!("type '{}' is not an integer", clip(f[1]))))?,
        diameter_m: num(2, "diameter")?,
        density_kg_per_m3: num(3, "density")?,
        position_m: DVec3::new(num(4, "x")?, num(5, "y")?, num(6, "z")?),
    };
    if atom.diameter_m <= 0.0 {
        return Err(err(
            line_no,
            format!("diameter {} must be positive", atom.diameter_m),
        ));
    }
    if atom.density_kg_per_m3 <= 0.0 {
        return Err(err(
            line_no,
            format!("density {} must be positive", atom.density_kg_per_m3),
        ));
    }
    Ok(atom)
}

pub fn read(path: &Path) -> Result<DataFile> {
    let text = std::fs::read_to_string(path).map_err(|e| DemError::io(path, e))?;
    parse(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_gen_case_format_and_names_bad_lines() {
        let t = "lattice 1x1x2\n\n2 atoms\n1 atom types\n\n0.0 0.021 xlo xhi\n0.0 0.021 ylo yhi\n0.0 0.342 zlo zhi\n\nAtoms\n\n1 1 0.02 2050 0.0105 0.0105 0.0105\n2 1 0.02 2050 0.0105 0.0105 0.0315\n";
        let d = parse(t, "x.data").unwrap();
        assert_eq!(d.atoms.len(), 2);
        assert_eq!(d.box_hi_m.z, 0.342);
        let bad = t.replace("0.0315", "abc");
        let e = parse(&bad, "x.data").unwrap_err().to_string();
        assert!(e.starts_with("x.data:13:"), "{e}");
        // LAMMPS sections other than Atoms are skipped
        let with_velocities = format!("{t}\nVelocities\n\n1 0 0 0 0 0 0\n2 0 0 0 0 0 0\n");
        assert_eq!(parse(&with_velocities, "v.data").unwrap(), d);
        let e = parse(&t.replace("2 atoms", "1 atoms"), "x.data")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("x.data:13: more atom lines than the 1"),
            "{e}"
        );
        let e = parse(&t.replace("0.0 0.342 zlo", "0.5 0.342 zlo"), "x.data")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("x.data:8: box bound zlo = 0.5 must be below"),
            "{e}"
        );
        let e = parse(&t.replace("2 1 0.02 2050", "2 1 0.02 -2050"), "x.data")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("x.data:13: density -2050 must be positive"),
            "{e}"
        );
    }
}
