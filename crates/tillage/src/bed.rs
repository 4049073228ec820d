//! The layered soil bed: built once per set of inputs, saved, reused.
//!
//! Build, from the floor up, one layer at a time (Cy, E, Az):
//! 1. insert the layer's clumps at random (`dem::insert`) in a box above the
//!    bed so far, enough solid for the layer's band at a dense packing;
//! 2. settle under gravity without cohesion (packing with cohesion leaves the
//!    bed too loose); top up and settle again while the layer's surface is
//!    below its band's top;
//! 3. trim: remove the bodies whose centre of mass lies above the band's top.
//!
//! Then switch JKR on (the Table 2 surface energies) and settle once more.
//! Each phase rebuilds the simulation from the bodies of the last one (same
//! positions and velocities; the tangential springs restart from zero, which
//! a bed at rest does not notice).
//!
//! The settled bed is a `dem::checkpoint` file named by a hash of every input
//! of the build ([`BedSpec::key`]), with a JSON side file that records the
//! inputs and what the build did. A later build with the same inputs loads the
//! file instead; any changed input gives another name, so a stale bed is never
//! reused.

use std::path::{Path, PathBuf};
use std::time::Instant;

use dem::clump::{ClumpSpec, NO_CLUMP};
use dem::insert::{insert, Amount, FractionBasis, InsertSpec, Method};
use dem::sim::Scene;
use dem::{box_walls, MaterialTable, SimConfig, Simulation, SphereSpec, Wall};
use geometry::ClumpTemplate;
use glam::DVec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};

use crate::material::{ClumpShape, Scaling, SoilBinMaterials};

/// Changes whenever the build procedure changes what it produces, so that
/// beds of an older procedure are not reused.
pub const BED_FORMAT_VERSION: u32 = 1;

/// Solid volume inserted per unit volume of a layer's band: above any packing
/// that the cohesionless clumps settle to, so the settled layer overfills its
/// band and the trim leaves a flat top.
const FILL_SOLID_FRACTION: f64 = 0.62;
/// Packing fraction of the insertion box (random placement of clumps reaches it
/// in a few tries per clump).
const INSERT_PACKING_FRACTION: f64 = 0.28;
/// Top-ups per layer before the build gives up on filling it.
const MAX_FILLS_PER_LAYER: usize = 4;
/// Settled: kinetic energy per body below this × m g r of a mean body.
const REST_ENERGY_FRACTION: f64 = 1e-4;
/// Longest settling phase, simulated s.
const MAX_SETTLE_TIME_S: f64 = 3.0;
/// Largest start overlap of a rebuilt phase, fraction of a radius: soft
/// (stiffness-scaled) particles deep in a bed overlap more than the engine's
/// 5 % default under the weight above them.
const START_OVERLAP_LIMIT_FRACTION: f64 = 0.3;

/// The bin's inside dimensions; the bed is built up to `depth_m`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BinSize {
    pub length_m: f64,
    pub width_m: f64,
    pub depth_m: f64,
}

/// Every input of a bed build.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedSpec {
    pub materials: SoilBinMaterials,
    pub scaling: Scaling,
    pub bin: BinSize,
    /// Seed of the insertions (layer k uses seed + k).
    pub seed: u64,
}

/// One layer's band in bed coordinates (z up from the floor), m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayerBand {
    /// Index of the layer (and its material).
    pub layer: usize,
    pub z_bottom_m: f64,
    pub z_top_m: f64,
}

/// What the build did to one layer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayerReport {
    pub name: String,
    pub z_bottom_m: f64,
    pub z_top_m: f64,
    /// Bodies (clumps or free spheres) and member spheres kept after the trim.
    pub bodies: usize,
    pub spheres: usize,
    /// Insertions (1 + top-ups).
    pub fills: usize,
    pub bodies_trimmed: usize,
    pub settle_steps: u64,
    /// Solid volume of the layer's bodies over its band's volume, after the
    /// cohesive settle (× particle density = bulk density).
    pub packing_fraction: f64,
}

/// What a build did, or what the reused bed's build did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedReport {
    pub key: String,
    pub layers: Vec<LayerReport>,
    pub bodies: usize,
    pub spheres: usize,
    pub dt_s: f64,
    pub rayleigh_time_s: f64,
    /// Steps of every settling phase, cohesive settle included.
    pub steps: u64,
    pub cohesive_settle_steps: u64,
    /// Whether the cohesive settle reached the rest criterion.
    pub settled: bool,
    /// Wall-clock time of the build, s.
    pub build_wall_s: f64,
    /// Threads the build ran on.
    pub threads: usize,
}

/// A settled bed, built or loaded.
#[derive(Debug)]
pub struct Bed {
    pub sim: Simulation,
    pub path: PathBuf,
    pub report: BedReport,
    /// True when the file was loaded instead of built.
    pub reused: bool,
}

/// The JSON side file next to a bed's checkpoint.
#[derive(Serialize, Deserialize)]
struct SideFile {
    format_version: u32,
    spec: BedSpec,
    report: BedReport,
}

/// 64-bit FNV-1a: stable across builds and platforms (std's hasher is not).
pub(crate) fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl BedSpec {
    /// 16 hex digits identifying every input of the build (and the build
    /// procedure's version).
    pub fn key(&self) -> String {
        let text = serde_json::to_string(&(BED_FORMAT_VERSION, self))
            .expect("a bed spec serializes to JSON");
        format!("{:016x}", fnv1a_64(text.as_bytes()))
    }

    /// The checkpoint's file name, `bed-<key>.ckpt`.
    pub fn file_name(&self) -> String {
        format!("bed-{}.ckpt", self.key())
    }

    /// Range checks.
    pub fn validate(&self) -> Result<(), String> {
        self.materials.validate()?;
        self.scaling.validate()?;
        let b = &self.bin;
        for (k, v) in [
            ("length_m", b.length_m),
            ("width_m", b.width_m),
            ("depth_m", b.depth_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("bin {k} {v} (must be positive)"));
            }
        }
        let d = 2.0 * self.largest_bounding_radius_m();
        if b.length_m < 3.0 * d || b.width_m < 3.0 * d || b.depth_m < d {
            return Err(format!(
                "bin {} x {} x {} m is too small for particles {d:.4} m across",
                b.length_m, b.width_m, b.depth_m
            ));
        }
        Ok(())
    }

    /// The bands of the layers the bin holds, floor first; the floor cuts the
    /// deepest ones, layers wholly below it are left out.
    pub fn layer_bands(&self) -> Vec<LayerBand> {
        let depth = self.bin.depth_m;
        let mut bands: Vec<LayerBand> = self
            .materials
            .layers
            .iter()
            .enumerate()
            .filter(|(_, l)| l.top_depth_m < depth)
            .map(|(k, l)| LayerBand {
                layer: k,
                z_bottom_m: (depth - l.bottom_depth_m).max(0.0),
                z_top_m: depth - l.top_depth_m,
            })
            .collect();
        // the deepest layer held reaches the floor
        if let Some(b) = bands.last_mut() {
            b.z_bottom_m = 0.0;
        }
        bands.reverse();
        bands
    }

    /// Largest bounding radius of any clump, m.
    pub fn largest_bounding_radius_m(&self) -> f64 {
        self.templates()
            .iter()
            .map(|(_, t)| t.bounding_radius_m)
            .fold(0.0, f64::max)
    }

    /// Every class of every layer: (layer, template), in layer then class order.
    fn templates(&self) -> Vec<(usize, ClumpTemplate)> {
        let mut out = Vec::new();
        for (k, l) in self.materials.layers.iter().enumerate() {
            for c in &l.classes {
                let t = c
                    .shape
                    .template(self.scaling.radius_m(c.radius_m))
                    .expect("validated classes make templates");
                out.push((k, t));
            }
        }
        out
    }

    /// The run settings of every phase: the engine's defaults with a skin of a
    /// quarter of the smallest radius and room for the overlaps of soft beds.
    pub fn config(&self) -> SimConfig {
        SimConfig {
            skin_m: 0.25 * self.materials.smallest_radius_m(&self.scaling),
            start_overlap_limit_fraction: START_OVERLAP_LIMIT_FRACTION,
            ..SimConfig::default()
        }
    }

    /// The bin's floor and four side walls (open top).
    pub fn walls(&self) -> Vec<Wall> {
        let b = &self.bin;
        box_walls(
            DVec3::ZERO,
            DVec3::new(b.length_m, b.width_m, b.depth_m),
            self.materials.indices().bin_wall,
            true,
        )
    }
}

const GRAVITY_M_PER_S2: f64 = 9.81;

/// The rest criterion of layer `k`: `REST_ENERGY_FRACTION` × m g r of its
/// mean body (volume-weighted over its classes), J.
fn rest_energy_j(spec: &BedSpec, k: usize) -> f64 {
    let layer = &spec.materials.layers[k];
    let (mut volume, mut radius) = (0.0, 0.0);
    for c in &layer.classes {
        let r = spec.scaling.radius_m(c.radius_m);
        let v = c.shape.template(r).map_or(0.0, |t| t.volume_m3);
        volume += c.volume_fraction * v;
        radius += c.volume_fraction * r;
    }
    REST_ENERGY_FRACTION * layer.density_kg_per_m3 * volume * GRAVITY_M_PER_S2 * radius
}

/// Bodies of a bed being built, in a form that survives a rebuild.
#[derive(Clone, Debug, Default)]
struct Bodies {
    spheres: Vec<SphereSpec>,
    clumps: Vec<ClumpSpec>,
}

impl Bodies {
    fn of(sim: &Simulation) -> Bodies {
        let p = &sim.particles;
        let spheres = (0..p.len())
            .filter(|&k| p.clump[k] == NO_CLUMP)
            .map(|k| SphereSpec {
                position_m: p.position_m[k],
                velocity_m_per_s: p.velocity_m_per_s[k],
                angular_velocity_rad_per_s: p.angular_velocity_rad_per_s[k],
                radius_m: p.radius_m[k],
                material: p.material[k] as usize,
            })
            .collect();
        let c = &sim.clumps;
        // in set-up order: the engine renumbers its clumps as it sorts
        let clumps = c
            .setup_order()
            .into_iter()
            .map(|k| ClumpSpec {
                template: c.template[k] as usize,
                position_m: c.position_m[k],
                orientation: c.orientation[k],
                velocity_m_per_s: c.velocity_m_per_s[k],
                angular_velocity_rad_per_s: c.angular_velocity_rad_per_s[k],
                material: p.material[c.members_of(k)[0] as usize] as usize,
            })
            .collect();
        Bodies { spheres, clumps }
    }

    /// Drop the bodies whose centre lies above `z_m`; returns how many.
    fn trim_above(&mut self, z_m: f64) -> usize {
        let before = self.spheres.len() + self.clumps.len();
        self.spheres.retain(|s| s.position_m.z <= z_m);
        self.clumps.retain(|c| c.position_m.z <= z_m);
        before - self.spheres.len() - self.clumps.len()
    }
}

/// Member spheres (centre, radius, material) of every body of `sim`.
fn member_spheres(sim: &Simulation) -> impl Iterator<Item = (DVec3, f64, usize)> + '_ {
    let p = &sim.particles;
    (0..p.len()).map(|k| (p.position_m[k], p.radius_m[k], p.material[k] as usize))
}

/// Height of a layer's surface: the 10th percentile over a grid of columns
/// (cells two bounding diameters wide) of the highest sphere top of the
/// layer's material in each column; an empty column counts as `floor_m`.
fn surface_level_m(sim: &Simulation, spec: &BedSpec, material: usize, floor_m: f64) -> f64 {
    let cell = 4.0 * spec.largest_bounding_radius_m();
    let nx = ((spec.bin.length_m / cell).floor() as usize).max(1);
    let ny = ((spec.bin.width_m / cell).floor() as usize).max(1);
    let mut top = vec![floor_m; nx * ny];
    for (x, r, m) in member_spheres(sim) {
        if m != material {
            continue;
        }
        let i = ((x.x / spec.bin.length_m * nx as f64) as usize).min(nx - 1);
        let j = ((x.y / spec.bin.width_m * ny as f64) as usize).min(ny - 1);
        top[i * ny + j] = top[i * ny + j].max(x.z + r);
    }
    top.sort_by(f64::total_cmp);
    top[top.len() / 10]
}

/// Highest sphere top in the bed, m (0 when empty).
fn bed_top_m(sim: Option<&Simulation>) -> f64 {
    sim.map_or(0.0, |s| {
        member_spheres(s)
            .map(|(x, r, _)| x.z + r)
            .fold(0.0, f64::max)
    })
}

fn progress_bar(show: bool, len: u64, what: &str) -> ProgressBar {
    let bar = if show {
        ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix:>22} [{bar:30}] {pos}/{len} steps {msg} ({elapsed})")
            .expect("a valid progress template")
            .progress_chars("=> "),
    );
    bar.set_prefix(what.to_string());
    bar
}

/// How one settling phase ended.
struct Settled {
    steps: u64,
    at_rest: bool,
}

/// Run until the kinetic energy per body is below the rest criterion (after
/// at least `min_time_s`) or `MAX_SETTLE_TIME_S` has passed.
fn settle(
    sim: &mut Simulation,
    rest_energy_j: f64,
    min_time_s: f64,
    what: &str,
    show: bool,
) -> Result<Settled, String> {
    let bodies = dem::insert::body_count(sim).max(1) as f64;
    let min_steps = (min_time_s / sim.dt_s).ceil() as u64;
    let max_steps = ((MAX_SETTLE_TIME_S / sim.dt_s).ceil() as u64).max(min_steps);
    let chunk = 200u64;
    let bar = progress_bar(show, max_steps, what);
    let mut steps = 0;
    let mut at_rest = false;
    while steps < max_steps {
        let n = chunk.min(max_steps - steps);
        sim.run(n).map_err(|e| format!("{what}: {e}"))?;
        steps += n;
        bar.set_position(steps);
        let ke = sim.kinetic_energy_j() / bodies;
        let rate =
            (steps as f64 * sim.particles.len() as f64) / bar.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!(
            "t = {:.3} s  KE/body {:.1}x rest  {rate:.2e} particle-steps/s",
            steps as f64 * sim.dt_s,
            ke / rest_energy_j
        ));
        if steps >= min_steps && ke < rest_energy_j {
            at_rest = true;
            break;
        }
    }
    bar.finish_and_clear();
    if show {
        // one line per phase survives in logs, where the bar is not drawn
        eprintln!(
            "{what}: {} bodies, {steps} steps ({:.3} s simulated), {}, {:.1} s wall",
            bodies as usize,
            steps as f64 * sim.dt_s,
            if at_rest { "at rest" } else { "not at rest" },
            bar.elapsed().as_secs_f64()
        );
    }
    Ok(Settled { steps, at_rest })
}

fn simulation(
    spec: &BedSpec,
    table: &MaterialTable,
    templates: &[ClumpTemplate],
    bodies: &Bodies,
) -> Result<Simulation, String> {
    Simulation::from_scene(
        spec.config(),
        table.clone(),
        Scene {
            spheres: bodies.spheres.clone(),
            clump_templates: templates.to_vec(),
            clumps: bodies.clumps.clone(),
            walls: spec.walls(),
            tools: Vec::new(),
        },
    )
    .map_err(|e| e.to_string())
}

/// Build the bed of `spec` (no cache); `show_progress` draws bars on stderr.
pub fn build(spec: &BedSpec, show_progress: bool) -> Result<(Simulation, BedReport), String> {
    spec.validate()?;
    let t0 = Instant::now();
    let dry = spec.materials.material_table(&spec.scaling, false);
    let wet = spec.materials.material_table(&spec.scaling, true);
    let all = spec.templates();
    let templates: Vec<ClumpTemplate> = all.iter().map(|(_, t)| t.clone()).collect();
    // template index of class c of layer k
    let first_template: Vec<usize> = (0..spec.materials.layers.len())
        .map(|k| all.iter().position(|(l, _)| *l == k).unwrap_or(0))
        .collect();
    let g = GRAVITY_M_PER_S2;
    let r_bound = spec.largest_bounding_radius_m();
    let b = spec.bin;
    let mut bodies = Bodies::default();
    let mut sim: Option<Simulation> = None;
    let mut layers = Vec::new();
    let mut total_steps = 0u64;
    for band in spec.layer_bands() {
        let layer = &spec.materials.layers[band.layer];
        let classes = spec.materials.size_classes(band.layer, &spec.scaling)?;
        let rest_j = rest_energy_j(spec, band.layer);
        let mut report = LayerReport {
            name: layer.name.clone(),
            z_bottom_m: band.z_bottom_m,
            z_top_m: band.z_top_m,
            bodies: 0,
            spheres: 0,
            fills: 0,
            bodies_trimmed: 0,
            settle_steps: 0,
            packing_fraction: 0.0,
        };
        let mut level = sim.as_ref().map_or(0.0, |s| {
            surface_level_m(s, spec, band.layer, band.z_bottom_m)
        });
        while level < band.z_top_m && report.fills < MAX_FILLS_PER_LAYER {
            let fill_height = band.z_top_m - level + r_bound;
            let box_height = fill_height * FILL_SOLID_FRACTION / INSERT_PACKING_FRACTION;
            let lo_z = bed_top_m(sim.as_ref()) + 0.25 * r_bound;
            let placed = insert(&InsertSpec {
                region_lo_m: DVec3::new(0.0, 0.0, lo_z),
                region_hi_m: DVec3::new(b.length_m, b.width_m, lo_z + box_height),
                classes: classes.clone(),
                basis: FractionBasis::Volume,
                amount: Amount::PackingFraction(INSERT_PACKING_FRACTION),
                method: Method::RANDOM,
                seed: spec
                    .seed
                    .wrapping_add(band.layer as u64)
                    .wrapping_add(1000 * report.fills as u64),
            })
            .map_err(|e| format!("layer {}: {e}", layer.name))?;
            for p in &placed.placements {
                let class = &layer.classes[p.class];
                let template = first_template[band.layer] + p.class;
                if class.shape == ClumpShape::Sphere {
                    bodies.spheres.push(SphereSpec::at(
                        p.position_m,
                        spec.scaling.radius_m(class.radius_m),
                        band.layer,
                    ));
                } else {
                    bodies.clumps.push(ClumpSpec::at(
                        template,
                        p.position_m,
                        p.orientation,
                        band.layer,
                    ));
                }
            }
            report.fills += 1;
            let mut s = simulation(spec, &dry, &templates, &bodies)?;
            let fall_s = (2.0 * (lo_z + box_height - level).max(0.0) / g).sqrt();
            let what = format!("{} fill {}", layer.name, report.fills);
            let done = settle(&mut s, rest_j, fall_s + 0.1, &what, show_progress)?;
            report.settle_steps += done.steps;
            total_steps += done.steps;
            level = surface_level_m(&s, spec, band.layer, band.z_bottom_m);
            bodies = Bodies::of(&s);
            sim = Some(s);
        }
        if level < band.z_top_m {
            return Err(format!(
                "layer {}: {} fills reached {:.4} m, below the band's top {:.4} m",
                layer.name, report.fills, level, band.z_top_m
            ));
        }
        report.bodies_trimmed = bodies.trim_above(band.z_top_m);
        layers.push(report);
        // the next layer's insertion box starts above the trimmed bed
        sim = Some(simulation(spec, &dry, &templates, &bodies)?);
    }
    // cohesion on, settle again
    let mut s = simulation(spec, &wet, &templates, &bodies)?;
    let rest_j = spec
        .layer_bands()
        .iter()
        .map(|band| rest_energy_j(spec, band.layer))
        .fold(f64::INFINITY, f64::min);
    let done = settle(&mut s, rest_j, 0.1, "cohesive settle", show_progress)?;
    total_steps += done.steps;
    let settled = Bodies::of(&s);
    for (report, band) in layers.iter_mut().zip(spec.layer_bands()) {
        report.spheres = member_spheres(&s).filter(|m| m.2 == band.layer).count();
        report.bodies = settled
            .spheres
            .iter()
            .filter(|x| x.material == band.layer)
            .count()
            + settled
                .clumps
                .iter()
                .filter(|c| c.material == band.layer)
                .count();
        let solid_m3: f64 = settled
            .spheres
            .iter()
            .filter(|x| x.material == band.layer)
            .map(|x| 4.0 / 3.0 * std::f64::consts::PI * x.radius_m.powi(3))
            .sum::<f64>()
            + settled
                .clumps
                .iter()
                .filter(|c| c.material == band.layer)
                .map(|c| templates[c.template].volume_m3)
                .sum::<f64>();
        report.packing_fraction =
            solid_m3 / (b.length_m * b.width_m * (band.z_top_m - band.z_bottom_m));
    }
    let report = BedReport {
        key: spec.key(),
        layers,
        bodies: dem::insert::body_count(&s),
        spheres: s.particles.len(),
        dt_s: s.dt_s,
        rayleigh_time_s: s.rayleigh_time_s,
        steps: total_steps,
        cohesive_settle_steps: done.steps,
        settled: done.at_rest,
        build_wall_s: t0.elapsed().as_secs_f64(),
        threads: dem::current_threads(),
    };
    Ok((s, report))
}

/// The bodies, clump templates and walls of a settled bed as a scene, for a
/// later run to add its tools to; run it with [`BedSpec::config`] and the
/// bed's material table (`sim.materials()`), with `dt_s` set to the bed's.
pub fn scene_of(sim: &Simulation) -> Scene {
    let bodies = Bodies::of(sim);
    Scene {
        spheres: bodies.spheres,
        clump_templates: sim.clumps.templates.clone(),
        clumps: bodies.clumps,
        walls: sim.walls.clone(),
        tools: Vec::new(),
    }
}

/// Path of the side file of a bed checkpoint.
fn side_path(ckpt: &Path) -> PathBuf {
    ckpt.with_extension("json")
}

/// Save a built bed: the checkpoint at `path` and the JSON side file beside it.
pub fn save(
    spec: &BedSpec,
    sim: &Simulation,
    report: &BedReport,
    path: &Path,
) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    dem::checkpoint::save(sim, path).map_err(|e| e.to_string())?;
    let side = SideFile {
        format_version: BED_FORMAT_VERSION,
        spec: spec.clone(),
        report: report.clone(),
    };
    let text = serde_json::to_string_pretty(&side).expect("the side file serializes");
    let side = side_path(path);
    std::fs::write(&side, text + "\n").map_err(|e| format!("{}: {e}", side.display()))
}

/// Load a saved bed and check that its side file records `spec`.
pub fn load(spec: &BedSpec, path: &Path) -> Result<(Simulation, BedReport), String> {
    let side = side_path(path);
    let text = std::fs::read_to_string(&side).map_err(|e| format!("{}: {e}", side.display()))?;
    let recorded: SideFile =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", side.display()))?;
    // keys, not the specs: a float may not survive the JSON round trip bit for bit
    if recorded.format_version != BED_FORMAT_VERSION || recorded.report.key != spec.key() {
        return Err(format!(
            "{} was built from other inputs than these",
            path.display()
        ));
    }
    let sim = dem::checkpoint::load(path).map_err(|e| e.to_string())?;
    Ok((sim, recorded.report))
}

/// The bed of `spec`: loaded from `cache_dir/bed-<key>.ckpt` when that file
/// exists and records the same inputs, else built and saved there. `out`
/// overrides the file's path.
pub fn build_or_load(
    spec: &BedSpec,
    cache_dir: &Path,
    out: Option<&Path>,
    show_progress: bool,
) -> Result<Bed, String> {
    let path = out.map_or_else(|| cache_dir.join(spec.file_name()), Path::to_path_buf);
    if path.exists() && side_path(&path).exists() {
        if let Ok((sim, report)) = load(spec, &path) {
            return Ok(Bed {
                sim,
                path,
                report,
                reused: true,
            });
        }
    }
    let (sim, report) = build(spec, show_progress)?;
    save(spec, &sim, &report, &path)?;
    Ok(Bed {
        sim,
        path,
        report,
        reused: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    /// A small bin with a coarse scale factor: 0.3 × 0.3 m, 0.3 m of soil
    /// (Az 50 mm, E 150 mm, Cy cut to 100 mm), radii × 1.5, G × 0.01.
    fn small() -> BedSpec {
        let mut spec = Scenario::builtin_default().bed_spec();
        spec.bin = BinSize {
            length_m: 0.3,
            width_m: 0.3,
            depth_m: 0.3,
        };
        spec.scaling = Scaling {
            particle_scale: 1.5,
            stiffness_scale: 0.01,
        };
        spec
    }

    #[test]
    fn the_key_follows_every_input() {
        let a = small();
        assert_eq!(a.key(), small().key());
        assert_eq!(a.key().len(), 16);
        assert_eq!(a.file_name(), format!("bed-{}.ckpt", a.key()));
        let mut changed = Vec::new();
        let mut b = small();
        b.seed += 1;
        changed.push(b);
        let mut b = small();
        b.bin.length_m += 1e-3;
        changed.push(b);
        let mut b = small();
        b.scaling.particle_scale = 2.0;
        changed.push(b);
        let mut b = small();
        b.scaling.stiffness_scale = 0.1;
        changed.push(b);
        let mut b = small();
        b.materials.layers[1].soil_soil.surface_energy_j_per_m2 = 3.8;
        changed.push(b);
        let mut b = small();
        b.materials.layers[0].classes[0].shape = ClumpShape::Triangle;
        changed.push(b);
        let mut keys: Vec<String> = changed.iter().map(BedSpec::key).collect();
        keys.push(a.key());
        let n = keys.len();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), n, "two inputs share a key");
    }

    #[test]
    fn bands_follow_the_layers_and_the_floor_cuts_the_deepest() {
        let bands = small().layer_bands();
        let got: Vec<(usize, f64, f64)> = bands
            .iter()
            .map(|b| (b.layer, b.z_bottom_m, b.z_top_m))
            .collect();
        let want = [(2, 0.0, 0.1), (1, 0.1, 0.25), (0, 0.25, 0.3)];
        for (g, w) in got.iter().zip(want) {
            assert_eq!(g.0, w.0);
            assert!(
                (g.1 - w.1).abs() < 1e-12 && (g.2 - w.2).abs() < 1e-12,
                "{g:?}"
            );
        }
        let mut spec = small();
        spec.bin.depth_m = 0.15;
        assert_eq!(spec.layer_bands().len(), 2);
    }

    #[test]
    fn a_small_bed_holds_its_layers_and_is_reused() {
        let spec = small();
        let dir = std::env::temp_dir().join(format!("soilbin-bed-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let first = build_or_load(&spec, &dir, None, false).unwrap();
        assert!(!first.reused);
        assert!(first.path.ends_with(spec.file_name()));
        assert!(first.path.exists());
        let sim = &first.sim;
        // every layer at its band within one particle diameter, with its radii
        let d = 2.0 * spec.largest_bounding_radius_m();
        let bodies = Bodies::of(sim);
        for band in spec.layer_bands() {
            let z: Vec<f64> = bodies
                .clumps
                .iter()
                .filter(|c| c.material == band.layer)
                .map(|c| c.position_m.z)
                .collect();
            assert!(z.len() > 10, "layer {} has {} bodies", band.layer, z.len());
            let (lo, hi) = z
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
            assert!(lo > band.z_bottom_m - d, "layer {}: {lo} below", band.layer);
            assert!(hi < band.z_top_m + d, "layer {}: {hi} above", band.layer);
            // and it fills the band: its surface is near the band's top
            let level = surface_level_m(sim, &spec, band.layer, band.z_bottom_m);
            assert!(
                level > band.z_top_m - d,
                "layer {}: surface {level}",
                band.layer
            );
            let radii: Vec<f64> = spec.materials.layers[band.layer]
                .classes
                .iter()
                .map(|c| spec.scaling.radius_m(c.radius_m))
                .collect();
            for (_, r, m) in member_spheres(sim) {
                if m == band.layer {
                    assert!(radii.iter().any(|x| (x - r).abs() < 1e-12), "radius {r}");
                }
            }
        }
        // cohesion is on in the saved bed
        assert!(sim.materials().pair(0, 0).surface_energy_j_per_m2 > 0.0);
        assert_eq!(first.report.spheres, sim.particles.len());
        // same inputs: the file is loaded, bit for bit the same state
        let second = build_or_load(&spec, &dir, None, false).unwrap();
        assert!(second.reused);
        assert_eq!(second.sim.state_bytes(), first.sim.state_bytes());
        assert_eq!(second.report.layers, first.report.layers);
        assert_eq!(second.report.steps, first.report.steps);
        assert!((second.report.dt_s / first.report.dt_s - 1.0).abs() < 1e-14);
        // a changed input does not find it
        let mut other = spec.clone();
        other.seed += 1;
        assert!(!dir.join(other.file_name()).exists());
        assert!(load(&other, &first.path).is_err());
        // the scene of the bed rebuilds into a simulation with the same bodies
        let scene = scene_of(sim);
        let mut config = spec.config();
        config.dt_s = Some(sim.dt_s);
        let again = Simulation::from_scene(config, sim.materials().clone(), scene).unwrap();
        assert_eq!(again.particles.len(), sim.particles.len());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
