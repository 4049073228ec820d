//! The tillage layer: everything about soil and tines that the DEM engine
//! (`dem`) must not know. It turns the paper's implement (`implement`) into
//! moving triangle-mesh tools, builds the layered soil bin of Table 2 as a
//! settled clump bed, and measures from the particles what the field measures
//! (draft per tine, surface profile, furrow width, looseness, disturbed region,
//! velocity fields).
//!
//! SI units inside; cm and kN only at the edges (scenario files, reports).

pub mod bed;
pub mod implement_tool;
pub mod kinematics;
pub mod material;
pub mod measure;
pub mod run;
pub mod scenario;
pub mod tine_mesh;
pub mod views;
