//! The cxx bridge between demIsoFoam (C++, OpenFOAM) and rust-dem.
//!
//! This crate is the only place `cxx` appears. It converts types and holds no physics (the
//! coupling step is rust-dem's [`rust_dem::cfd_dem::CfdDem`]): the C++ side hands over typed
//! settings (parsed from `constant/demProperties` with OpenFOAM's own dictionary parser, model
//! choices as shared enums whose valid names it gets from [`choice_names`]) and whole
//! cell-ordered arrays; Rust fills the exchange fields in place.
//! Nothing of OpenFOAM crosses the bridge, and C++ sees Rust only through the opaque
//! [`Coupling`] handle. Every call that can fail returns `Result`, which cxx turns into a C++
//! `rust::Error` exception; demIsoFoam converts it into a `FatalError` (see
//! `foam-solver/demIsoFoam/demBridge.H`). The C++-side usage is described in `API.md`.
#![warn(missing_docs)]

mod coupling;
mod particle_setup;
mod settings;

pub use coupling::{new_coupling, version, BridgeError, Coupling};
pub use settings::{choice_names, default_overlap_limits, default_settings};

/// The declarations cxx turns into `target/cxxbridge/dem-bridge/src/lib.rs.h` (namespace `dem`).
// The C++ side passes the patch list as a rust::Vec, which the bridge declares as &Vec.
#[allow(clippy::ptr_arg)]
#[cxx::bridge(namespace = "dem")]
pub mod ffi {
    /// `coupling`: how particles and fluid interact.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum CouplingMode {
        /// `off`: no fluid forces (with particles: granular flow in the mesh's walls).
        Off,
        /// `oneWay`: the fluid acts on the particles only.
        OneWay,
        /// `twoWay`: and the particles act back on the fluid.
        TwoWay,
    }

    /// `voidFractionModel`: how a particle's volume is given to cells.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum VoidFractionModel {
        /// `centre`: all to the cell holding the centre.
        Centre,
        /// `divided`: 29 satellite points (paper section 2.4).
        Divided,
    }

    /// `smoothing.type`.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum SmoothingType {
        /// `none`.
        None,
        /// `diffusion`: one implicit step of eq. 14.
        Diffusion,
    }

    /// `interpolation`: the fluid velocity the drag sees.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Interpolation {
        /// `mappingWeights`: the particle's own mapping weights.
        MappingWeights,
        /// `cell`: its centre cell's value (lagged correction).
        Cell,
        /// `inverseDistance`: the centre cell and its face neighbours (lagged correction).
        InverseDistance,
        /// `cellPoint`: OpenFOAM's, from the point values (lagged correction).
        CellPoint,
    }

    /// `dragModel`.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum DragModel {
        /// Di Felice (1994).
        DiFelice,
        /// Ergun + Wen-Yu (Gidaspow 1994).
        Gidaspow,
        /// Beetstra, van der Hoef & Kuipers (2007).
        Beetstra,
        /// Schiller-Naumann (1935), no voidage correction.
        SchillerNaumann,
    }

    /// An entry of `forces`: the fluid forces on particles besides drag.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum FluidForce {
        /// `pressureGradient`: -V_p grad p.
        PressureGradient,
        /// `viscousStress`: V_p div(tau).
        ViscousStress,
    }

    /// `normalModel`.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum NormalModel {
        /// `hertz`.
        Hertz,
    }

    /// `tangentialModel`.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum TangentialModel {
        /// `mindlin`.
        Mindlin,
        /// `none`.
        None,
    }

    /// `rollingModel`.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum RollingModel {
        /// `none`.
        None,
        /// `constantTorque`.
        ConstantTorque,
        /// `epsd`.
        Epsd,
    }

    /// `particles.<fill>.type`.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum FillMethod {
        /// `lattice`: simple cubic, touching.
        Lattice,
        /// `random`: seeded random placement.
        Random,
        /// `file`: read from a particle file.
        File,
    }

    /// The lists of valid names [`choice_names`] returns; each list is in the order of the
    /// variants of the enum of the same name, so the C++ side turns the position of a name into
    /// the enum value.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Choice {
        /// [`CouplingMode`].
        CouplingMode,
        /// [`VoidFractionModel`].
        VoidFractionModel,
        /// [`SmoothingType`].
        SmoothingType,
        /// [`Interpolation`].
        Interpolation,
        /// [`DragModel`].
        DragModel,
        /// [`FluidForce`].
        FluidForce,
        /// [`NormalModel`].
        NormalModel,
        /// [`TangentialModel`].
        TangentialModel,
        /// [`RollingModel`].
        RollingModel,
        /// [`FillMethod`].
        FillMethod,
        /// `particles.<fill>.distribution.type`: `uniform`.
        DistributionType,
    }

    /// The coupling settings of `constant/demProperties`, parsed by the C++ side.
    #[derive(Debug, Clone, PartialEq)]
    pub struct CouplingSettings {
        /// `coupling`.
        pub coupling_mode: CouplingMode,
        /// `voidFractionModel`.
        pub void_fraction_model: VoidFractionModel,
        /// `voidFractionMin`: lower bound of the mapped void fraction, dimensionless, in (0, 1).
        pub void_fraction_min: f64,
        /// `smoothing.type`.
        pub smoothing_type: SmoothingType,
        /// `smoothing.length`: the smoothing length lambda of eq. 14, in m; > 0 for diffusion.
        pub smoothing_length: f64,
        /// `demTimeStepFraction`: chi of eq. 17, dt_DEM = chi * dt_Rayleigh, in (0, 0.5].
        pub dem_time_step_fraction: f64,
        /// `interpolation`.
        pub interpolation: Interpolation,
        /// `coarseGraining` k (>= 1): each sphere a parcel of k times the fills' diameters,
        /// standing for k^3 real particles.
        pub coarse_graining: f64,
        /// `dragAveragingRadius`, in particle diameters: 0, or the radius of the sphere the
        /// drag's void fraction is averaged over.
        pub drag_averaging_radius: f64,
    }

    /// One entry of `materials` in demProperties (SI units; see rust-dem `Material`).
    #[derive(Debug, Clone, PartialEq)]
    pub struct MaterialEntry {
        /// The material's name, as referred to by `material <name>;` in fills and walls.
        pub name: String,
        /// Density, kg/m^3 (> 0).
        pub density: f64,
        /// Young's modulus, Pa (> 0).
        pub youngs_modulus: f64,
        /// Poisson's ratio, in (-1, 0.5).
        pub poisson_ratio: f64,
        /// Normal coefficient of restitution, in (0, 1].
        pub restitution: f64,
        /// Sliding friction coefficient (>= 0).
        pub friction: f64,
        /// Rolling friction coefficient (>= 0; default 0).
        pub rolling_friction: f64,
    }

    /// One initial particle fill of the `particles` section of demProperties.
    #[derive(Debug, Clone, PartialEq)]
    pub struct FillEntry {
        /// The fill's name in demProperties (for messages).
        pub name: String,
        /// `type`.
        pub method: FillMethod,
        /// `box (min) (max)`: lower corner of the region, m (lattice, random).
        pub box_min: [f64; 3],
        /// Upper corner of the region, m.
        pub box_max: [f64; 3],
        /// `diameter`: particle diameter, m (0 when `distribution` is used).
        pub diameter: f64,
        /// `distribution { type uniform; min ...; max ...; }`: smallest diameter, m (0: none).
        pub min_diameter: f64,
        /// Largest diameter of the uniform distribution, m (0: none).
        pub max_diameter: f64,
        /// `count`: number of particles of a random fill; the most of a lattice fill (0: no limit).
        pub count: usize,
        /// `seed`: random seed (default 1).
        pub seed: u64,
        /// `file`: particle file (x y z [d] per line), relative to the case (method "file").
        pub file: String,
        /// `material`: material name (default: the first material).
        pub material: String,
        /// `velocity`: initial velocity, m/s (default zero).
        pub velocity: [f64; 3],
    }

    /// A particle wall: a mesh patch, its material and its prescribed velocity.
    #[derive(Debug, Clone, PartialEq)]
    pub struct WallEntry {
        /// The patch name (constant/polyMesh/boundary).
        pub patch: String,
        /// The wall material name.
        pub material: String,
        /// Prescribed velocity of the particle wall, m/s (zero for a fixed wall).
        pub velocity: [f64; 3],
    }

    /// The particle part of demProperties: materials, fills, walls and model choices.
    #[derive(Debug, Clone, PartialEq)]
    pub struct ParticleSetup {
        /// `materials { <name> { ... } ... }`, in file order; index 0 is the default.
        pub materials: Vec<MaterialEntry>,
        /// `particles { <fill> { ... } ... }`.
        pub fills: Vec<FillEntry>,
        /// Particle walls (the solver fills in every wall-type patch unless `particleWalls` lists them).
        pub walls: Vec<WallEntry>,
        /// Gravity, m/s^2 (constant/g).
        pub gravity: [f64; 3],
        /// `normalModel`.
        pub normal_model: NormalModel,
        /// `tangentialModel`.
        pub tangential_model: TangentialModel,
        /// `rollingModel`.
        pub rolling_model: RollingModel,
        /// `dragModel`.
        pub drag_model: DragModel,
        /// `forces`: the fluid forces on particles besides drag.
        pub forces: Vec<FluidForce>,
        /// `initialOverlapTolerance` and `overlapLimit`.
        pub overlap: OverlapLimits,
    }

    /// The overlap checks of demProperties, as fractions of the (smaller) diameter.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct OverlapLimits {
        /// `initialOverlapTolerance`: the largest overlap allowed among the initial particles.
        pub initial_tolerance: f64,
        /// `overlapLimit`: the overlap that stops the run as unstable.
        pub limit: f64,
    }

    /// One boundary patch of the mesh.
    #[derive(Debug, Clone, PartialEq)]
    pub struct PatchEntry {
        /// Patch name.
        pub name: String,
        /// First face index.
        pub start: usize,
        /// Number of faces.
        pub size: usize,
        /// OpenFOAM patch type ("wall", "patch", "empty", ...).
        pub type_name: String,
    }

    /// What one coupled step did (for the log line and postProcessing/dem/0/demStats.dat).
    #[derive(Debug, Clone, PartialEq)]
    pub struct StepReport {
        /// Number of particles.
        pub particles: usize,
        /// DEM sub-steps taken in this fluid step.
        pub sub_steps: usize,
        /// DEM time step, s.
        pub dem_time_step: f64,
        /// Kinetic energy (translation + rotation) of all particles, J.
        pub kinetic_energy: f64,
        /// Mass-weighted mean particle velocity, m/s.
        pub mean_velocity: [f64; 3],
        /// Largest overlap / diameter of the last sub-step.
        pub max_overlap_ratio: f64,
        /// Sum of the drag forces on the particles in this step, N.
        pub drag_on_particles: [f64; 3],
        /// Integral of the exchange term Ksl (U - Us) over the mesh, N.
        pub exchange_integral: [f64; 3],
        /// Mean force of the particle walls on all particles over this step, N, from the
        /// particles' momentum balance: (P_end - P_start) / dt - sum of fluid forces - M g.
        pub wall_force: [f64; 3],
        /// |drag_on_particles - exchange_integral| / max(|drag_on_particles|, |exchange_integral|)
        /// (0 when both vanish; -1 when not checked, i.e. not twoWay).
        pub momentum_mismatch: f64,
        /// Smallest mapped void fraction.
        pub void_fraction_min: f64,
        /// Largest mapped void fraction.
        pub void_fraction_max: f64,
        /// Solid volume moved to neighbouring cells by the bounding, m^3.
        pub moved_volume: f64,
        /// Wall seconds in the DEM sub-steps.
        pub dem_seconds: f64,
        /// Wall seconds in point location, mapping, bounding, interpolation, drag and the
        /// exchange fields, smoothing excluded.
        pub mapping_seconds: f64,
        /// Wall seconds in smoothing (eq. 14): the solid fraction, the fluid velocity the
        /// particles see, Ksl, Ksl Us and the explicit drag.
        pub smoothing_seconds: f64,
    }

    /// One setting in which a restart's demProperties differ from the state it restarts.
    #[derive(Debug, Clone, PartialEq)]
    pub struct RestartDifference {
        /// The demProperties entry, e.g. `dragModel` or `materials.glass.density`.
        pub entry: String,
        /// Its value in the restart file.
        pub in_restart: String,
        /// Its value in demProperties now.
        pub in_properties: String,
        /// True when the demProperties value takes effect, false when the restart state's stays.
        pub properties_used: bool,
    }

    /// How the particles were created by `set_particles`.
    #[derive(Debug, Clone, PartialEq)]
    pub struct ParticleStart {
        /// True when read from the restart file, false when filled from demProperties.
        pub restarted: bool,
        /// Where demProperties differ from the restart state (empty unless restarted).
        pub differences: Vec<RestartDifference>,
    }

    /// Smallest and largest value of a void fraction field.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct VoidFractionRange {
        /// Smallest value.
        pub min: f64,
        /// Largest value.
        pub max: f64,
    }

    extern "Rust" {
        /// The coupling state of one run: the settings, the mesh and, once created, the coupled
        /// particle side (rust-dem's `CfdDem`).
        type Coupling;

        /// Checks `settings` and creates the coupling for a mesh of `n_cells` cells.
        fn new_coupling(settings: &CouplingSettings, n_cells: usize) -> Result<Box<Coupling>>;

        /// The number of particles currently held.
        fn n_particles(self: &Coupling) -> usize;

        /// Fills the exchange fields, cell-ordered, in place: `voidfraction` (n_cells,
        /// dimensionless), `ksl` (n_cells, implicit drag coefficient, kg/(m^3 s)), `us` (3*n_cells,
        /// drag-weighted particle velocity, m/s) and `force_density` (3*n_cells, explicit force
        /// per unit volume, N/m^3). With no particles `voidfraction` is left as given (the static
        /// porous field of `0/voidfraction`, or 1) and the others are set to zero.
        fn fill_exchange_fields(
            self: &mut Coupling,
            voidfraction: &mut [f64],
            ksl: &mut [f64],
            us: &mut [f64],
            force_density: &mut [f64],
        ) -> Result<()>;

        /// Hands over the mesh (once): points (3 per point), faces as flat point labels with
        /// offsets (n_faces + 1), owner, neighbour, cell centres (3 per cell), cell volumes,
        /// face area vectors and face centres (3 per face), and the boundary patches.
        #[allow(clippy::too_many_arguments)]
        fn set_mesh(
            self: &mut Coupling,
            points: &[f64],
            face_points: &[i32],
            face_offsets: &[i32],
            owner: &[i32],
            neighbour: &[i32],
            cell_centres: &[f64],
            cell_volumes: &[f64],
            face_areas: &[f64],
            face_centres: &[f64],
            patches: &Vec<PatchEntry>,
        ) -> Result<()>;

        /// Creates the particles (after `set_mesh`): from `restart_file` if that file exists
        /// (then `setup`'s fills are not used; its materials and models are compared with the
        /// state's), else from the fills of `setup`. `case_dir` resolves relative particle file
        /// names.
        fn set_particles(
            self: &mut Coupling,
            setup: &ParticleSetup,
            case_dir: &str,
            restart_file: &str,
        ) -> Result<ParticleStart>;

        /// The void fraction of the particles where they are now (mapping, smoothing, bounding),
        /// written into `voidfraction` (n_cells) when the coupling is twoWay or off; call once
        /// after `set_particles` so the first step's d(eps)/dt holds only the particles' motion.
        /// Returns the range of the particles' void fraction (what the drag sees), whether or
        /// not it was written.
        fn initial_void_fraction(
            self: &mut Coupling,
            voidfraction: &mut [f64],
        ) -> Result<VoidFractionRange>;

        /// One fluid step of dt_fluid seconds (ARCHITECTURE.md section 6, steps 1-3): fluid forces
        /// on the particles from the cell values u (3n, m/s, interstitial), grad_p (3n, Pa/m),
        /// div_tau (3n, N/m^3), rho (n, kg/m^3), mu (n, Pa s); the DEM sub-steps; mapping,
        /// smoothing and bounding; then fills voidfraction, ksl, us and force_density as
        /// `fill_exchange_fields` does.
        #[allow(clippy::too_many_arguments)]
        fn step(
            self: &mut Coupling,
            dt_fluid: f64,
            u: &[f64],
            u_points: &[f64],
            grad_p: &[f64],
            div_tau: &[f64],
            rho: &[f64],
            mu: &[f64],
            voidfraction: &mut [f64],
            ksl: &mut [f64],
            us: &mut [f64],
            force_density: &mut [f64],
        ) -> Result<StepReport>;

        /// Writes the particles at `time` (s): the next `.vtp` of `<series_dir>/particles.vtp.series`
        /// (skipped when `series_dir` is empty), and the restart state (particles, contact
        /// history, lagged exchange) to `restart_file` (skipped when empty; directories are
        /// created).
        fn write_output(
            self: &mut Coupling,
            time: f64,
            series_dir: &str,
            restart_file: &str,
        ) -> Result<()>;

        /// The particle count and the Rayleigh time, one per line, for the start-up log.
        fn describe(self: &Coupling) -> String;

        /// Start-up advice on the settings for this mesh and these particles (after
        /// `set_particles`): settings that cost without effect here, cell sizes where the drag
        /// needs smoothing. Each names its demProperties entry; empty when there is none.
        fn setting_advice(self: &Coupling) -> Vec<String>;

        /// The valid names of `choice`, in the order of its enum's variants.
        fn choice_names(choice: Choice) -> Vec<String>;

        /// The defaults of the coupling settings.
        fn default_settings() -> CouplingSettings;

        /// The defaults of the overlap checks.
        fn default_overlap_limits() -> OverlapLimits;

        /// The bridge's crate name and version, e.g. "dem-bridge 0.1.0", for the start-up log.
        fn version() -> String;
    }
}
