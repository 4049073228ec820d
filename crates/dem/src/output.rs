//! Outputs: VTK unstructured-grid files (.vtu, one per frame, points with
//! position, velocity, angular velocity, radius, material, force, id, clump)
//! plus one .vtu per tool and frame (the moving mesh, triangles with their
//! part id), all listed in the .pvd series that ParaView opens (particles are
//! part 0, tool k is part k + 1); and a CSV of global diagnostics with the
//! force and torque on every wall, tool and tool part.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{DemError, Result};
use crate::sim::Simulation;

/// Write one frame as ASCII VTU (portable; no compression dependency).
fn write_vtu(sim: &Simulation, path: &Path) -> Result<()> {
    let p = &sim.particles;
    let n = p.len();
    let mut s = String::with_capacity(200 * n + 2000);
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str("<PointData Scalars=\"radius_m\" Vectors=\"velocity_m_per_s\">\n");
    let vec3 = |s: &mut String, name: &str, v: &[glam::DVec3]| {
        let _ = writeln!(s, "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">");
        for x in v {
            let _ = writeln!(s, "{:e} {:e} {:e}", x.x, x.y, x.z);
        }
        s.push_str("</DataArray>\n");
    };
    vec3(&mut s, "velocity_m_per_s", &p.velocity_m_per_s);
    vec3(
        &mut s,
        "angular_velocity_rad_per_s",
        &p.angular_velocity_rad_per_s,
    );
    vec3(&mut s, "force_n", &p.force_n);
    s.push_str("<DataArray type=\"Float64\" Name=\"radius_m\" format=\"ascii\">\n");
    for r in &p.radius_m {
        let _ = writeln!(s, "{r:e}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">\n");
    for m in &p.material {
        let _ = writeln!(s, "{m}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n");
    for id in &p.id {
        let _ = writeln!(s, "{id}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"clump\" format=\"ascii\">\n");
    // the clump's number in set-up order, stable across the renumberings
    let number = sim.clumps.setup_numbers();
    for &c in &p.clump {
        // −1 marks a free sphere
        let c = if c == crate::clump::NO_CLUMP {
            -1
        } else {
            number[c as usize] as i64
        };
        let _ = writeln!(s, "{c}");
    }
    s.push_str("</DataArray>\n</PointData>\n<Points>\n");
    vec3(&mut s, "position_m", &p.position_m);
    s.push_str(
        "</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n",
    );
    for k in 0..n {
        let _ = writeln!(s, "{k}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for k in 0..n {
        let _ = writeln!(s, "{}", k + 1);
    }
    s.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in 0..n {
        s.push_str("1\n");
    }
    s.push_str("</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    std::fs::write(path, s).map_err(|e| DemError::io(path, e))
}

/// A .vtu series with its .pvd index, rewritten after every frame so an
/// interrupted run still leaves a readable series.
#[derive(Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    stem: String,
    /// (time, part, file name).
    frames: Vec<(f64, usize, String)>,
}

impl VtkSeries {
    pub fn new(dir: &Path, stem: &str) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|e| DemError::io(dir, e))?;
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            frames: Vec::new(),
        })
    }

    pub fn write_frame(&mut self, sim: &Simulation) -> Result<PathBuf> {
        let name = format!("{}_{:07}.vtu", self.stem, sim.step);
        let path = self.dir.join(&name);
        write_vtu(sim, &path)?;
        self.frames.push((sim.time_s, 0, name));
        for (k, tool) in sim.tools.iter().enumerate() {
            let name = format!("{}_tool{}_{:07}.vtu", self.stem, k, sim.step);
            let tool_path = self.dir.join(&name);
            let mut w = std::io::BufWriter::new(
                std::fs::File::create(&tool_path).map_err(|e| DemError::io(&tool_path, e))?,
            );
            geometry::write_vtu_mesh(
                &mut w,
                tool.mesh(),
                tool.pose.position_m,
                tool.pose.orientation,
                &[],
            )
            .and_then(|_| w.flush())
            .map_err(|e| DemError::io(&tool_path, e))?;
            self.frames.push((sim.time_s, k + 1, name));
        }
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        for (t, part, f) in &self.frames {
            let _ = writeln!(
                pvd,
                "<DataSet timestep=\"{t:e}\" group=\"\" part=\"{part}\" file=\"{f}\"/>"
            );
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        let pvd_path = self.dir.join(format!("{}.pvd", self.stem));
        std::fs::write(&pvd_path, pvd).map_err(|e| DemError::io(&pvd_path, e))?;
        Ok(path)
    }

    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.stem))
    }
}

/// CSV of global diagnostics: step, time, kinetic energy, contacts, force on
/// each wall, force/torque/contacts on each tool (and each part of a multi-part tool).
#[derive(Debug)]
pub struct DiagnosticsCsv {
    file: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
}

impl DiagnosticsCsv {
    pub fn create(path: &Path, sim: &Simulation) -> Result<Self> {
        let f = std::fs::File::create(path).map_err(|e| DemError::io(path, e))?;
        let mut file = std::io::BufWriter::new(f);
        let mut header = String::from("step,time_s,kinetic_energy_j,pair_contacts,wall_contacts");
        for w in &sim.walls {
            let _ = write!(header, ",{0}_force_x_n,{0}_force_y_n,{0}_force_z_n", w.name);
        }
        for t in &sim.tools {
            let mut load = |name: &str| {
                let _ = write!(
                    header,
                    ",{0}_force_x_n,{0}_force_y_n,{0}_force_z_n,{0}_torque_x_nm,{0}_torque_y_nm,{0}_torque_z_nm,{0}_contacts",
                    name
                );
            };
            load(&t.name);
            if t.part_names().len() > 1 {
                for part in t.part_names() {
                    load(&format!("{}.{}", t.name, part));
                }
            }
        }
        writeln!(file, "{header}").map_err(|e| DemError::io(path, e))?;
        Ok(DiagnosticsCsv {
            file,
            path: path.to_path_buf(),
        })
    }

    pub fn record(&mut self, sim: &Simulation) -> Result<()> {
        let mut line = format!(
            "{},{:e},{:e},{},{}",
            sim.step,
            sim.time_s,
            sim.kinetic_energy_j(),
            sim.pair_contacts_touching(),
            sim.wall_contacts_touching()
        );
        for f in &sim.wall_force_n {
            let _ = write!(line, ",{:e},{:e},{:e}", f.x, f.y, f.z);
        }
        for t in &sim.tools {
            let mut load = |l: &crate::tool::ToolLoad| {
                let (f, m) = (l.force_n, l.torque_nm);
                let _ = write!(
                    line,
                    ",{:e},{:e},{:e},{:e},{:e},{:e},{}",
                    f.x, f.y, f.z, m.x, m.y, m.z, l.contacts
                );
            };
            load(&t.load);
            if t.part_names().len() > 1 {
                for l in &t.part_loads {
                    load(l);
                }
            }
        }
        writeln!(self.file, "{line}").map_err(|e| DemError::io(&self.path, e))?;
        self.file.flush().map_err(|e| DemError::io(&self.path, e))
    }
}
