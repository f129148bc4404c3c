//! The resolved configuration: what a workflow means once it is validated,
//! every default filled in and every quantity in SI. Plain serde structs, so
//! the same value is printed by `ejecta check --resolved`, stored in every
//! snapshot and checkpoint, and read back on restart.

pub mod estimate;
pub mod memory;
pub mod summary;

use crate::eos::Eos;
use crate::kernel::KernelKind;
use crate::workflow::expr::Expr;
use serde::{Deserialize, Serialize};

/// Version of this layout, stored next to it in files.
pub const SCHEMA_VERSION: u32 = 1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    pub name: String,
    pub dimensions: usize,
    /// Cartesian, or axisymmetric (r, z) in 2D.
    #[serde(default)]
    pub geometry: Geometry,
    pub scheme: Scheme,
    pub kernel: KernelConfig,
    pub viscosity: Viscosity,
    pub domain: Domain,
    /// Uniform external acceleration (m/s²), only when the scene asks for it.
    pub gravity: Option<Vec<f64>>,
    pub materials: Vec<Material>,
    pub bodies: Vec<Body>,
    pub deposits: Vec<Deposit>,
    pub run: Run,
    pub output: Output,
    pub checkpoint: Checkpoint,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Standard SPH: grad-h forces (Springel & Hernquist 2002).
    Ssph { density: SsphDensity },
    /// Density-independent SPH with Y = p^alpha ΔV (Saitoh & Makino 2013).
    Disph {
        alpha: f64,
        /// Pressure floor (Pa) that keeps Y positive; `None` picks it per
        /// material from the EOS.
        p_min: Option<f64>,
    },
}

/// Where standard SPH takes its density from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SsphDensity {
    /// Kernel summation of the masses.
    Summation,
    /// The continuity equation, from the initial density.
    Continuity,
}

impl Scheme {
    pub fn name(&self) -> &'static str {
        match self {
            Scheme::Ssph { .. } => "ssph",
            Scheme::Disph { .. } => "disph",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KernelConfig {
    pub kind: KernelKind,
    pub smoothing: Smoothing,
    pub h_min: Option<f64>,
    pub h_max: Option<f64>,
}

/// How the target smoothing length is set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Smoothing {
    /// h = eta (m/rho)^(1/D).
    Eta(f64),
    /// Expected neighbours inside the kernel support.
    Neighbours(f64),
}

impl KernelConfig {
    pub fn eta(&self, dim: usize) -> f64 {
        match self.smoothing {
            Smoothing::Eta(eta) => eta,
            Smoothing::Neighbours(n) => self.kind.eta_for_neighbours(n, dim),
        }
    }

    pub fn neighbours(&self, dim: usize) -> f64 {
        match self.smoothing {
            Smoothing::Eta(eta) => self.kind.neighbours_for_eta(eta, dim),
            Smoothing::Neighbours(n) => n,
        }
    }
}

/// Monaghan (1997) signal-velocity artificial viscosity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Viscosity {
    pub alpha: f64,
    pub beta: f64,
    pub balsara: bool,
}

/// What the coordinates mean.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Geometry {
    #[default]
    Cartesian,
    /// 2D (r, z): axis 0 is the cylindrical radius r ≥ 0, axis 1 the
    /// symmetry axis z; each particle is a ring and carries the ring's mass.
    Axisymmetric,
}

impl Geometry {
    pub const NAMES: [&'static str; 2] = ["cartesian", "axisymmetric"];

    pub fn name(self) -> &'static str {
        match self {
            Geometry::Cartesian => "cartesian",
            Geometry::Axisymmetric => "axisymmetric",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Boundary {
    /// Vacuum: particles may leave.
    Open,
    Periodic,
    /// The domain's lower face along the axis is a symmetry plane: the
    /// particles see their mirror images across it and stay on its upper
    /// side; the upper face is open. The axis r = 0 of an axisymmetric run.
    Mirror,
}

impl Boundary {
    pub const NAMES: [&'static str; 3] = ["open", "periodic", "mirror"];

    pub fn name(self) -> &'static str {
        match self {
            Boundary::Open => "open",
            Boundary::Periodic => "periodic",
            Boundary::Mirror => "mirror",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// Lower and upper corners; both required along periodic axes, `min`
    /// along mirror axes (except the axis of an axisymmetric run, r = 0).
    pub min: Option<Vec<f64>>,
    pub max: Option<Vec<f64>>,
    /// One per axis.
    pub boundary: Vec<Boundary>,
    /// Layers inside faces of the domain that absorb outgoing waves.
    #[serde(default)]
    pub absorbing: Option<Absorbing>,
}

/// Sponge layers of one width inside chosen faces: waves that enter them
/// are damped out instead of reflected (`physics::absorber`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Absorbing {
    /// Depth of each layer, from its face inwards (m).
    pub width: f64,
    pub faces: Vec<Face>,
}

/// A face of the domain: the plane `x[axis] = at`, bounding the domain
/// from above (`upper`) or below.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Face {
    pub axis: usize,
    pub upper: bool,
    pub at: f64,
}

impl Domain {
    /// The mirror plane along `axis`, if that boundary is a mirror: the
    /// lower face, or r = 0 where no lower corner is given (validation
    /// allows that only for the axis of an axisymmetric run).
    pub fn mirror_plane(&self, axis: usize) -> Option<f64> {
        (self.boundary[axis] == Boundary::Mirror).then(|| self.min.as_ref().map_or(0.0, |m| m[axis]))
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    pub name: String,
    pub eos: Eos,
    /// Where the parameters come from (presets record their literature source).
    pub source: Option<String>,
    /// Material strength; a fluid (none) carries no deviatoric stress.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strength: Option<Strength>,
}

/// Elastic–plastic strength: Hooke's law for the deviatoric stress with a
/// yield surface it is returned to (Wilkins 1964; Libersky & Petschek 1991).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Strength {
    /// Shear modulus G (Pa).
    pub shear_modulus: f64,
    pub yield_model: Yield,
}

/// The yield surface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Yield {
    /// Von Mises with a constant yield stress Y (Pa): √(3 J₂) ≤ Y.
    VonMises { stress: f64 },
    /// Von Mises with the flow stress of Johnson & Cook (1983).
    JohnsonCook(JohnsonCook),
}

/// Y = (A + B ε_p^n) (1 + C ln max(ε̇/ε̇0, 1)) (1 − T*^m), with ε_p the
/// equivalent plastic strain, ε̇ the equivalent strain rate and
/// T* = (T − T_room)/(T_melt − T_room) clamped to [0, 1], the temperature
/// T = T_room + u/c_p from the specific internal energy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JohnsonCook {
    /// A and B (Pa); n, C and m.
    pub a: f64,
    pub b: f64,
    pub n: f64,
    pub c: f64,
    pub m: f64,
    /// ε̇0 (1/s).
    pub reference_strain_rate: f64,
    /// T_room and T_melt (K).
    pub room_temperature: f64,
    pub melt_temperature: f64,
    /// c_p (J/(kg K)).
    pub heat_capacity: f64,
}

impl JohnsonCook {
    /// The flow stress at plastic strain `plastic`, equivalent strain rate
    /// `rate` (1/s) and specific internal energy `u` (J/kg); 0 when molten.
    #[inline]
    pub fn flow_stress(&self, plastic: f64, rate: f64, u: f64) -> f64 {
        let homologous = (u / self.heat_capacity / (self.melt_temperature - self.room_temperature)).max(0.0);
        if homologous >= 1.0 {
            return 0.0;
        }
        let hardening = self.a + self.b * plastic.powf(self.n);
        let rate = 1.0 + self.c * (rate / self.reference_strain_rate).max(1.0).ln();
        hardening * rate * (1.0 - homologous.powf(self.m))
    }
}

impl Yield {
    /// Its name in workflows and snapshots.
    pub fn name(&self) -> &'static str {
        match self {
            Yield::VonMises { .. } => "von_mises",
            Yield::JohnsonCook(_) => "johnson_cook",
        }
    }

    /// The yield stress of the material at rest, unstrained and at room
    /// temperature (Pa).
    pub fn stress(&self) -> f64 {
        match self {
            Yield::VonMises { stress } => *stress,
            Yield::JohnsonCook(jc) => jc.a,
        }
    }

    /// The model's parameters beyond `stress`, by their snapshot attribute
    /// names, with their units.
    pub fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        match self {
            Yield::VonMises { .. } => Vec::new(),
            Yield::JohnsonCook(jc) => vec![
                ("JohnsonCookB", jc.b, "Pa"),
                ("JohnsonCookN", jc.n, ""),
                ("JohnsonCookC", jc.c, ""),
                ("JohnsonCookM", jc.m, ""),
                ("ReferenceStrainRate", jc.reference_strain_rate, "1/s"),
                ("RoomTemperature", jc.room_temperature, "K"),
                ("MeltTemperature", jc.melt_temperature, "K"),
                ("HeatCapacity", jc.heat_capacity, "J/(kg K)"),
            ],
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    pub name: String,
    /// Index into `Config::materials`.
    pub material: usize,
    pub region: Region,
    pub lattice: Lattice,
    pub density: Profile,
    pub thermal: Thermal,
    pub velocity: Vec<Profile>,
}

/// A body quantity: uniform, or an expression of position (SI units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    Uniform(f64),
    Expr(Expr),
}

impl Profile {
    #[inline]
    pub fn at(&self, x: &[f64]) -> f64 {
        match self {
            Profile::Uniform(v) => *v,
            Profile::Expr(e) => e.eval(x),
        }
    }
}

impl std::fmt::Display for Profile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Profile::Uniform(v) => write!(f, "{}", summary::num(*v)),
            Profile::Expr(e) => write!(f, "\"{}\"", e.text()),
        }
    }
}

/// Energy deposited at t = 0, spread over the particles within `radius` of
/// `center` with cubic-spline weights (a Sedov blast).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Deposit {
    pub name: String,
    pub center: Vec<f64>,
    /// Joules in 3D; per unit length in 2D, per unit area in 1D.
    pub energy: f64,
    pub radius: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Thermal {
    Pressure(Profile),
    InternalEnergy(Profile),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Region {
    Box {
        min: Vec<f64>,
        max: Vec<f64>,
    },
    Sphere {
        center: Vec<f64>,
        radius: f64,
    },
    /// A cylinder (a rectangle in 2D) around `axis` through `center`.
    Cylinder {
        center: Vec<f64>,
        axis: Vec<f64>,
        radius: f64,
        length: f64,
    },
    /// Points x with (x − point)·normal ≤ 0, clipped to the domain.
    Halfspace {
        point: Vec<f64>,
        normal: Vec<f64>,
    },
}

impl Region {
    pub fn kind_name(&self) -> &'static str {
        match self {
            Region::Box { .. } => "box",
            Region::Sphere { .. } => "sphere",
            Region::Cylinder { .. } => "cylinder",
            Region::Halfspace { .. } => "halfspace",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lattice {
    pub kind: LatticeKind,
    /// Per-axis spacing (m).
    pub spacing: Vec<f64>,
}

impl Lattice {
    /// Volume per site (m^D).
    pub fn site_volume(&self, dim: usize) -> f64 {
        self.spacing.iter().product::<f64>() * self.kind.site_volume_factor(dim)
    }

    /// The smoothing length set-up gives this lattice's particles.
    pub fn initial_h(&self, kernel: &KernelConfig, dim: usize) -> f64 {
        kernel.eta(dim) * self.site_volume(dim).powf(1.0 / dim as f64)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LatticeKind {
    Cubic,
    /// Hexagonal close packing (triangular in 2D).
    Hcp,
}

impl LatticeKind {
    /// Volume per lattice site in units of spacing^D.
    pub fn site_volume_factor(self, dim: usize) -> f64 {
        match (self, dim) {
            (LatticeKind::Cubic, _) | (LatticeKind::Hcp, 1) => 1.0,
            (LatticeKind::Hcp, 2) => 3f64.sqrt() / 2.0,
            (LatticeKind::Hcp, _) => 1.0 / 2f64.sqrt(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Run {
    pub end_time: f64,
    pub cfl: f64,
    pub max_steps: Option<u64>,
    /// Smallest acceptable time step (s) before the run is stopped.
    pub dt_min: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Output {
    pub cadence: OutputCadence,
    /// Snapshot datasets to write; empty means all.
    pub fields: Vec<String>,
    pub dir: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutputCadence {
    /// Simulated time between snapshots (s).
    Time(f64),
    Steps(u64),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub cadence: CheckpointCadence,
    pub keep: u32,
    pub dir: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckpointCadence {
    /// Wall-clock seconds between checkpoints.
    WallClock(f64),
    Steps(u64),
}

/// Snapshot datasets a workflow may list in `output { fields [...] }`.
pub const SNAPSHOT_FIELDS: &[&str] = &[
    "Coordinates",
    "Velocities",
    "Masses",
    "Density",
    "InternalEnergy",
    "SmoothingLength",
    "Pressure",
    "SoundSpeed",
    "ParticleIDs",
    "MaterialID",
    "BodyID",
];

impl Config {
    /// Kernel supports (`h_max` times the kernel's `gamma`) must stay below
    /// half a periodic box, for the minimum image.
    pub fn check_support_fits(&self, h_max: f64, gamma: f64) -> Result<(), String> {
        let (Some(lo), Some(hi)) = (&self.domain.min, &self.domain.max) else {
            return Ok(());
        };
        let support = h_max * gamma;
        for (a, b) in self.domain.boundary.iter().enumerate() {
            if *b == Boundary::Periodic && 2.0 * support >= hi[a] - lo[a] {
                return Err(format!("the kernel support ({support:e} m) exceeds half the periodic box along axis {a} ({:e} m); use more particles or a smaller eta", hi[a] - lo[a]));
            }
        }
        Ok(())
    }

    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default()).expect("the configuration serialises")
    }

    pub fn from_ron(text: &str) -> Result<Config, ron::error::SpannedError> {
        ron::from_str(text)
    }

    /// Where snapshots go unless `--output` says otherwise.
    pub fn output_dir(&self) -> String {
        self.output.dir.clone().unwrap_or_else(|| format!("runs/{}", self.name))
    }

    pub fn checkpoint_dir(&self) -> String {
        self.checkpoint
            .dir
            .clone()
            .unwrap_or_else(|| format!("checkpoints/{}", self.name))
    }
}
