//! The peers' `blade` case: the settled bed of `bench/data/bed.data` (24 795
//! spheres in a 1.197 × 0.609 m box, settled by LIGGGHTS from a 57×29×15
//! lattice of the `settle` spheres) and the box blade of
//! `bench/data/blade.stl` (0.03 × 0.2 × 0.4 m), its lower edge 0.15 m below
//! the bed top, the spheres in its start slot deleted as LIGGGHTS' `region
//! slot` + `delete_atoms` does, then +0.83 m/s in x for 2400 steps. Both files
//! are built into the binary, so the case needs no checkout.

use dem::data_file::DataFile;
use dem::tool::ToolSpec;
use dem::{Result, SimConfig, Simulation};

use crate::settle::{self, Variant};

/// The settled bed (LIGGGHTS 3.8, soft spheres, 4000 steps = 1.23 s, final
/// kinetic energy 9e-4 J), with zero velocities and no contact history.
pub const BED_DATA: &str = include_str!("../../../bench/data/bed.data");
/// Where [`BED_DATA`] lives in the repository (named in outputs and errors).
pub const BED_DATA_NAME: &str = "bench/data/bed.data (built in)";
/// The blade STL, as `case_files::blade_stl` writes it.
pub const BLADE_STL: &str = include_str!("../../../bench/data/blade.stl");
pub const BLADE_STL_NAME: &str = "bench/data/blade.stl (built in)";

/// Steps of the case (0.738 s at dt = 3.07373e-4 s).
pub const STEPS: u64 = 2400;
pub const SPEED_M_PER_S: f64 = 0.83;
/// Lower edge of the blade below the bed top.
pub const DEPTH_M: f64 = 0.15;
/// Rear face (−x side) of the blade at the start.
pub const REAR_X_M: f64 = 0.15;
/// Blade box, x (thickness) × y (width) × z (height).
pub const BLADE_SIZE_M: [f64; 3] = [0.03, 0.2, 0.4];
/// The slot cleared at the start reaches 10.5 mm (R + 0.5 mm) beyond every
/// blade face but the top.
pub const SLOT_MARGIN_M: f64 = 0.0105;
/// The reference window for the mean blade force (steady ploughing, after the
/// heap in front of the blade has built up).
pub const WINDOW_S: (f64, f64) = (0.3, 0.738);
/// The windows of the peers' blade force table (start-up and late ploughing).
pub const README_WINDOWS_S: [(f64, f64); 2] = [(0.1, 0.3), (0.5, 0.74)];

/// `format!("{x:.6}")` read back: the peers' scripts pass the bed top and the
/// blade origin to the decks with six decimals.
fn round6(x: f64) -> f64 {
    format!("{x:.6}").parse().expect("a formatted f64 parses")
}

/// The built-in bed.
pub fn bed() -> Result<DataFile> {
    dem::data_file::parse(BED_DATA, BED_DATA_NAME)
}

/// Blade origin (lower rear corner, −x −y −z) and the slot of spheres to delete.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub bed_top_m: f64,
    pub origin_m: [f64; 3],
    pub slot_lo_m: [f64; 3],
    pub slot_hi_m: [f64; 3],
}

/// Bed top = max(z + R) to 6 decimals, origin y = LY/2 − 0.1 and origin z =
/// bed top − depth, each to 6 decimals; the slot is the blade ± the margin up
/// to the box top. The same f64 operations in the same order as the scripts
/// that write the LIGGGHTS/LAMMPS variables, so the bounds are bit-equal.
pub fn placement(bed: &DataFile) -> Placement {
    let top = bed
        .atoms
        .iter()
        .map(|a| a.position_m.z + 0.5 * a.diameter_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let bed_top_m = round6(top);
    let ly = bed.box_hi_m.y - bed.box_lo_m.y;
    let bx0 = REAR_X_M;
    let by0 = round6(bed.box_lo_m.y + ly / 2.0 - 0.1);
    let bz0 = round6(bed_top_m - DEPTH_M);
    let r = SLOT_MARGIN_M;
    let [tx, wy, _] = BLADE_SIZE_M;
    Placement {
        bed_top_m,
        origin_m: [bx0, by0, bz0],
        slot_lo_m: [bx0 - r, by0 - r, bz0 - r],
        slot_hi_m: [bx0 + tx + r, by0 + wy + r, bed.box_hi_m.z],
    }
}

/// LAMMPS `region block` membership: inclusive on every bound.
fn in_slot(x: [f64; 3], p: &Placement) -> bool {
    (0..3).all(|k| x[k] >= p.slot_lo_m[k] && x[k] <= p.slot_hi_m[k])
}

/// The bed without the spheres whose centre lies in the slot; returns the deleted count.
pub fn clear_slot(bed: &mut DataFile, p: &Placement) -> usize {
    let before = bed.atoms.len();
    bed.atoms.retain(|a| !in_slot(a.position_m.to_array(), p));
    before - bed.atoms.len()
}

/// The simulation with the blade as tool 0: the bed as in the settle case
/// (its skin, gravity, dt = 0.2 T_R, open-top box walls of material 1).
pub fn build(
    bed: &DataFile,
    variant: Variant,
    mut config: SimConfig,
    tool: ToolSpec,
) -> Result<Simulation> {
    settle::check_density(bed)?;
    let spheres = bed
        .atoms
        .iter()
        .map(|a| dem::SphereSpec::at(a.position_m, 0.5 * a.diameter_m, 0))
        .collect();
    config.skin_m = settle::SKIN_M;
    config.gravity_m_per_s2 = [0.0, 0.0, -settle::GRAVITY_M_PER_S2].into();
    let scene = dem::sim::Scene {
        spheres,
        walls: dem::box_walls(bed.box_lo_m, bed.box_hi_m, 1, true),
        tools: vec![tool],
        ..Default::default()
    };
    Simulation::from_scene(config, settle::materials(variant), scene)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem::data_file::Atom;

    fn atom(id: u64, x: f64, y: f64, z: f64) -> Atom {
        Atom {
            id,
            atom_type: 1,
            diameter_m: 0.02,
            density_kg_per_m3: 2050.0,
            position_m: [x, y, z].into(),
        }
    }

    #[test]
    fn placement_and_slot_follow_the_decks() {
        // top sphere at z = 0.2775 -> bed top 0.2875, blade bottom 0.1375
        let mut bed = DataFile {
            box_lo_m: [0.0; 3].into(),
            box_hi_m: [1.197, 0.609, 0.615].into(),
            atoms: vec![
                atom(1, 0.5, 0.1, 0.2775),
                // on the slot's inclusive x bound 0.15 - 0.0105 and inside in y, z: deleted
                atom(2, 0.15 - 0.0105, 0.3, 0.2),
                // just outside the slot's lower z bound 0.1375 - 0.0105: kept
                atom(3, 0.16, 0.3, 0.1269),
                // inside, among the top spheres: deleted
                atom(4, 0.16, 0.3, 0.2775),
                // outside in y (slot 0.194 .. 0.415): kept
                atom(5, 0.16, 0.4151, 0.2),
            ],
        };
        let p = placement(&bed);
        assert_eq!(p.bed_top_m, 0.2875);
        assert_eq!(p.origin_m, [0.15, 0.2045, 0.1375]);
        assert_eq!(p.slot_hi_m[2], 0.615);
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-15);
        assert!(
            close(p.slot_lo_m, [0.1395, 0.194, 0.127]),
            "{:?}",
            p.slot_lo_m
        );
        assert!(
            close(p.slot_hi_m, [0.1905, 0.415, 0.615]),
            "{:?}",
            p.slot_hi_m
        );
        assert_eq!(clear_slot(&mut bed, &p), 2);
        let kept: Vec<u64> = bed.atoms.iter().map(|a| a.id).collect();
        assert_eq!(kept, vec![1, 3, 5]);
    }

    #[test]
    fn built_in_bed_loses_the_185_spheres_liggghts_deletes() {
        // LIGGGHTS logs "Deleted 185 atoms, new total = 24610" on this bed
        let mut bed = bed().unwrap();
        assert_eq!(bed.atoms.len(), 24_795);
        let p = placement(&bed);
        // the bed's ZTOP as the settling run reported it
        assert_eq!(p.bed_top_m, 0.287547);
        assert_eq!(clear_slot(&mut bed, &p), 185);
        assert_eq!(bed.atoms.len(), 24_610);
    }

    #[test]
    fn built_in_blade_is_the_generated_one() {
        assert_eq!(BLADE_STL, crate::case_files::blade_stl());
    }
}
