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
    let mut in_atoms = false;
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if k == 0 || line.is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if in_atoms {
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
                    .map_err(|_| err(line_no, format!("{name} '{}' is not a number", f[i])))?;
                if !v.is_finite() {
                    return Err(err(line_no, format!("{name} is not finite")));
                }
                Ok(v)
            };
            let atom = Atom {
                id: f[0]
                    .parse()
                    .map_err(|_| err(line_no, format!("id '{}' is not an integer", f[0])))?,
                atom_type: f[1]
                    .parse()
                    .map_err(|_| err(line_no, format!("type '{}' is not an integer", f[1])))?,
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
            atoms.push(atom);
            continue;
        }
        if f.len() == 2 && f[1] == "atoms" {
            n_atoms = Some(
                f[0].parse()
                    .map_err(|_| err(line_no, "bad atom count".into()))?,
            );
        } else if f.len() == 4 && f[3].ends_with("hi") {
            let a: f64 = f[0]
                .parse()
                .map_err(|_| err(line_no, "bad box bound".into()))?;
            let b: f64 = f[1]
                .parse()
                .map_err(|_| err(line_no, "bad box bound".into()))?;
            match f[2] {
                "xlo" => (lo.x, hi.x) = (a, b),
                "ylo" => (lo.y, hi.y) = (a, b),
                "zlo" => (lo.z, hi.z) = (a, b),
                other => return Err(err(line_no, format!("unknown bound '{other}'"))),
            }
        } else if f[0] == "Atoms" {
            in_atoms = true;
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
    }
}
