//! Triangle-mesh tool checks through the engine: a sphere bouncing on a flat
//! mesh plate against the same bounce on an analytic plane (face, edge and
//! vertex impacts), a sphere rolling across shared edges and vertices of a
//! coplanar mesh (no double contact, force and tangential history identical to
//! the plane), a sphere accelerated by friction on a translating plate (slip
//! acceleration μg, stick time 2V/(7μg), rolling speed 2V/7; same forces as a
//! plane "belt" wall), EDEM's rolling torque through a mesh, loads per named
//! part and torque about the reference point, and the momentum balance of a bed
//! of spheres and clumps ploughed (or stirred) by a moving tool.
//!
//! The mesh-vs-plane comparisons run the two scenes step by step and compare
//! the force ON the surface each step (`wall_force_n[0]` for the plane,
//! `tools[0].load.force_n` for the mesh): max |F_mesh − F_plane| over the run
//! divided by the peak |F_plane|. A lost tangential history, a double contact
//! or a wrong normal shows up as a difference of order one.
//!
//! One file per kind of check: `plane` (the mesh against the plane: bounce,
//! shared edges and vertices), `moving_plate`, `rolling` (rolling torque),
//! `part_loads` and `ploughing` (the momentum balance on the ploughing bed,
//! which `verify::scenes` builds); `fixtures` holds what they share.

mod fixtures;
mod moving_plate;
mod part_loads;
mod plane;
mod ploughing;
mod rolling;

pub(super) use moving_plate::mesh_moving_plate;
pub(super) use part_loads::mesh_part_loads;
pub(super) use plane::{mesh_plane_bounce, mesh_shared_edges};
pub(super) use ploughing::momentum_tools;
pub(super) use rolling::mesh_rolling_friction;
