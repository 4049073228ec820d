//! The input files of the peer cases, byte for byte as the generator the
//! peers' decks were first run with wrote them: the jittered lattice data file
//! (LAMMPS `atom_style granular`: `id type diameter density x y z`), the blade
//! STL, and the derived contact parameters as `KEY=VALUE` lines for the decks
//! (`eval`-able in a shell). Lattice jitter comes from Python's
//! `random.Random(seed)` ([`PythonRandom`]), numbers are printed as Python's
//! `{:.6f}`, `{:.7f}` and `{:.6g}` print them.

use std::f64::consts::PI;
use std::fmt::Write;

use crate::blade::BLADE_SIZE_M;
use crate::python_format::{general, repr};
use crate::python_random::PythonRandom;
use crate::settle::{
    Variant, DENSITY_KG_PER_M3, FRICTION, JITTER_M, LATTICE_SPACING_M, POISSON, RADIUS_M,
    RESTITUTION, ROLLING_FRICTION, SURFACE_ENERGY_J_PER_M2, TOP_MARGIN_M,
};

/// Seed of every lattice of the cases.
pub const DEFAULT_SEED: i64 = 12345;

/// A lattice data file and its box.
#[derive(Clone, Debug, PartialEq)]
pub struct LatticeFile {
    pub text: String,
    pub lx_m: f64,
    pub ly_m: f64,
    pub lz_m: f64,
    pub atoms: usize,
}

impl LatticeFile {
    /// `LX=… LY=… LZ=… N=…`, one a line: what the decks' scripts read for the box.
    pub fn summary(&self) -> String {
        format!(
            "LX={:.6}\nLY={:.6}\nLZ={:.6}\nN={}\n",
            self.lx_m, self.ly_m, self.lz_m, self.atoms
        )
    }
}

/// The `counts` lattice, `LATTICE_SPACING_M` apart, each coordinate jittered by
/// U(±`JITTER_M`) drawn x, y, z per site with the sites x fastest.
pub fn lattice(counts: [usize; 3], seed: i64) -> LatticeFile {
    let [nx, ny, nz] = counts;
    let a = LATTICE_SPACING_M;
    let (lx, ly) = (nx as f64 * a, ny as f64 * a);
    let lz = nz as f64 * a + TOP_MARGIN_M;
    let n = nx * ny * nz;
    let mut rng = PythonRandom::new(seed);
    // about 48 bytes an atom line
    let mut f = String::with_capacity(200 + 48 * n);
    let _ = write!(
        f,
        "lattice {nx}x{ny}x{nz} a={} jitter={} seed={seed}\n\n",
        repr(a),
        repr(JITTER_M)
    );
    let _ = write!(f, "{n} atoms\n1 atom types\n\n");
    let _ = write!(
        f,
        "0.0 {lx:.6} xlo xhi\n0.0 {ly:.6} ylo yhi\n0.0 {lz:.6} zlo zhi\n\n"
    );
    f.push_str("Atoms\n\n");
    let diameter = general(2.0 * RADIUS_M, 6);
    let density = general(DENSITY_KG_PER_M3, 6);
    let mut id = 0;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                id += 1;
                let x = (i as f64 + 0.5) * a + rng.uniform(-JITTER_M, JITTER_M);
                let y = (j as f64 + 0.5) * a + rng.uniform(-JITTER_M, JITTER_M);
                let z = (k as f64 + 0.5) * a + rng.uniform(-JITTER_M, JITTER_M);
                let _ = writeln!(f, "{id} 1 {diameter} {density} {x:.7} {y:.7} {z:.7}");
            }
        }
    }
    LatticeFile {
        text: f,
        lx_m: lx,
        ly_m: ly,
        lz_m: lz,
        atoms: n,
    }
}

/// The blade: a closed box from the origin to [`BLADE_SIZE_M`], two outward
/// triangles per face, ASCII STL.
pub fn blade_stl() -> String {
    let [tx, wy, hz] = BLADE_SIZE_M;
    // vertex index = 4 iz + 2 iy + ix
    let mut v = Vec::with_capacity(8);
    for z in [0.0, hz] {
        for y in [0.0, wy] {
            for x in [0.0, tx] {
                v.push([x, y, z]);
            }
        }
    }
    // each face: a quad counter-clockwise seen from outside, and its normal
    let faces: [([usize; 4], [i32; 3]); 6] = [
        ([0, 2, 3, 1], [0, 0, -1]),
        ([4, 5, 7, 6], [0, 0, 1]),
        ([0, 1, 5, 4], [0, -1, 0]),
        ([2, 6, 7, 3], [0, 1, 0]),
        ([0, 4, 6, 2], [-1, 0, 0]),
        ([1, 3, 7, 5], [1, 0, 0]),
    ];
    let mut f = String::from("solid blade\n");
    for (q, n) in faces {
        for tri in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            let _ = write!(
                f,
                "  facet normal {} {} {}\n    outer loop\n",
                n[0], n[1], n[2]
            );
            for t in tri {
                let [x, y, z] = v[t];
                let _ = writeln!(f, "      vertex {x:.6} {y:.6} {z:.6}");
            }
            f.push_str("    endloop\n  endfacet\n");
        }
    }
    f.push_str("endsolid blade\n");
    f
}

/// Tsuji's damping coefficient α(e) (LAMMPS `damping tsuji`).
fn tsuji_alpha(e: f64) -> f64 {
    1.2728 - 4.2783 * e + 11.087 * e.powf(2.0) - 22.348 * e.powf(3.0) + 27.467 * e.powf(4.0)
        - 18.022 * e.powf(5.0)
        + 4.8218 * e.powf(6.0)
}

/// The derived parameters of `variant` for the decks, `KEY=VALUE` a line
/// (`{:.6g}`): moduli, effective values, mass, Rayleigh time and dt, the LAMMPS
/// Tsuji restitution e' that gives LIGGGHTS' (EDEM's) normal damping, the
/// tangential damping ratio, the JKR and SJKR cohesion and the LAMMPS SDS
/// rolling spring and dashpot. Operations in the generator's order, so the
/// printed values round the same doubles.
pub fn params(variant: Variant) -> String {
    let g = variant.shear_modulus_pa();
    let (r, rho, nu) = (RADIUS_M, DENSITY_KG_PER_M3, POISSON);
    let e = 2.0 * g * (1.0 + nu);
    // effective modulus and shear modulus of two identical spheres
    let e_star = e / (2.0 * (1.0 - nu.powf(2.0)));
    let g_star = g / (2.0 * (2.0 - nu));
    let r_star = r / 2.0;
    let mass = rho * 4.0 / 3.0 * PI * r.powf(3.0);
    let t_rayleigh = PI * r * (rho / g).sqrt() / (0.1631 * nu + 0.8766);
    let dt = 0.2 * t_rayleigh;
    // LIGGGHTS (EDEM) damping γ_n = 2 sqrt(5/6) |β| sqrt(2 E* a m*) equals
    // Tsuji's η_n = α(e') sqrt(m* 4/3 E* a) when α(e') = sqrt(5) |β(e)|;
    // α falls with e, so bisect
    let ln_e = RESTITUTION.ln();
    let beta = ln_e.abs() / (ln_e * ln_e + PI.powf(2.0)).sqrt();
    let alpha_target = 5.0f64.sqrt() * beta;
    let (mut lo, mut hi) = (0.01, 0.99);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tsuji_alpha(mid) > alpha_target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let e_tsuji = 0.5 * (lo + hi);
    // γ_t / γ_n = sqrt(S_t / S_n) = sqrt(8 G* / (2 E*))
    let xgt = (4.0 * g_star / e_star).sqrt();
    let gamma = SURFACE_ENERGY_J_PER_M2;
    // JKR zero-load contact radius and overlap, pull-off force
    let a0 = (9.0 * PI * gamma * r_star.powf(2.0) / e_star).powf(1.0 / 3.0);
    let d0 = a0 * a0 / r_star - 2.0 * (PI * gamma * a0 / e_star).sqrt();
    let f_pull = 3.0 * PI * gamma * r_star;
    // SJKR energy density with JKR's zero-load overlap:
    // 4/3 E* sqrt(R*) d0^1.5 = k 2 pi R* d0
    let k_sjkr = 2.0 * e_star / (3.0 * PI) * (d0 / r_star).sqrt();
    // SDS rolling: omega dt ~ 0.08 and a damping ratio ~ 2.7 for either G
    let k_roll = 500.0 * (g / 1.0e6);
    let g_roll = 10.0 * (g / 1.0e6).sqrt();
    let rows = [
        ("G", g),
        ("E", e),
        ("NU", nu),
        ("RHO", rho),
        ("RAD", r),
        ("EREST", RESTITUTION),
        ("MUS", FRICTION),
        ("MUR", ROLLING_FRICTION),
        ("ESTAR", e_star),
        ("GSTAR", g_star),
        ("MASS", mass),
        ("TRAYLEIGH", t_rayleigh),
        ("DT", dt),
        ("ETSUJI", e_tsuji),
        ("XGT", xgt),
        ("GAMMAJKR", gamma),
        ("A0JKR", a0),
        ("D0JKR", d0),
        ("FPULL", f_pull),
        ("KSJKR", k_sjkr),
        ("KROLL", k_roll),
        ("GROLL", g_roll),
    ];
    let mut out = String::new();
    for (key, v) in rows {
        let _ = writeln!(out, "{key}={}", general(v, 6));
    }
    let _ = writeln!(out, "COH={}", u8::from(variant.cohesive()));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// zlib's CRC-32 (`zlib.crc32`), to compare a whole file with a short golden value.
    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xedb8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    // Golden values below come from the original Python generator, run once:
    // `lattice 4 3 2 OUT` (seed 12345) and `lattice 4 3 2 OUT 7`, its stdout,
    // `params soft|stiff`, and `len`/`zlib.crc32` of each output file.

    #[test]
    fn small_lattice_is_the_reference_file() {
        let f = lattice([4, 3, 2], DEFAULT_SEED);
        let lines: Vec<&str> = f.text.lines().collect();
        assert_eq!(
            lines[..13],
            [
                "lattice 4x3x2 a=0.021 jitter=0.0002 seed=12345",
                "",
                "24 atoms",
                "1 atom types",
                "",
                "0.0 0.084000 xlo xhi",
                "0.0 0.063000 ylo yhi",
                "0.0 0.342000 zlo zhi",
                "",
                "Atoms",
                "",
                "1 1 0.02 2050 0.0104666 0.0103041 0.0106301",
                "2 1 0.02 2050 0.0314195 0.0104474 0.0103775",
            ]
        );
        assert_eq!(lines[18], "8 1 0.02 2050 0.0733760 0.0314366 0.0103094");
        assert_eq!(
            lines.last(),
            Some(&"24 1 0.02 2050 0.0735715 0.0526045 0.0314923")
        );
        assert_eq!((f.text.len(), crc32(f.text.as_bytes())), (1213, 1901674870));
        assert_eq!(f.summary(), "LX=0.084000\nLY=0.063000\nLZ=0.342000\nN=24\n");
    }

    #[test]
    fn another_seed_is_the_reference_file() {
        let f = lattice([4, 3, 2], 7);
        assert!(f
            .text
            .starts_with("lattice 4x3x2 a=0.021 jitter=0.0002 seed=7\n"));
        assert!(f
            .text
            .ends_with("\n24 1 0.02 2050 0.0735657 0.0523243 0.0315806\n"));
        assert_eq!((f.text.len(), crc32(f.text.as_bytes())), (1209, 696404000));
    }

    #[test]
    fn blade_stl_is_the_reference_file() {
        let s = blade_stl();
        assert!(s.starts_with("solid blade\n  facet normal 0 0 -1\n    outer loop\n      vertex 0.000000 0.000000 0.000000\n"));
        assert_eq!((s.len(), crc32(s.as_bytes())), (2181, 1767528017));
    }

    #[test]
    fn params_are_the_reference_lines() {
        let soft = "G=1e+06\nE=2.6e+06\nNU=0.3\nRHO=2050\nRAD=0.01\nEREST=0.4\nMUS=0.4\nMUR=0.2\n\
            ESTAR=1.42857e+06\nGSTAR=294118\nMASS=0.00858702\nTRAYLEIGH=0.00153687\nDT=0.000307373\n\
            ETSUJI=0.257751\nXGT=0.907485\nGAMMAJKR=1.2\nA0JKR=0.000840499\nD0JKR=4.70959e-05\n\
            FPULL=0.0565487\nKSJKR=29421.7\nKROLL=500\nGROLL=10\nCOH=0\n";
        assert_eq!(params(Variant::Soft), soft);
        assert_eq!(params(Variant::Coh), soft.replace("COH=0", "COH=1"));
        let stiff = "G=1e+08\nE=2.6e+08\nNU=0.3\nRHO=2050\nRAD=0.01\nEREST=0.4\nMUS=0.4\nMUR=0.2\n\
            ESTAR=1.42857e+08\nGSTAR=2.94118e+07\nMASS=0.00858702\nTRAYLEIGH=0.000153687\n\
            DT=3.07373e-05\nETSUJI=0.257751\nXGT=0.907485\nGAMMAJKR=1.2\nA0JKR=0.00018108\n\
            D0JKR=2.186e-06\nFPULL=0.0565487\nKSJKR=633871\nKROLL=50000\nGROLL=100\nCOH=0\n";
        assert_eq!(params(Variant::Stiff), stiff);
    }
}
