//! Model parameters: the apple cell of seed Table 1 (docs/model.md 4.1) and every [CHOICE] /
//! critical switch of docs/model.md this model touches, each with its unit and documented default.
//!
//! One table (the `params!` invocation below) defines the struct field (unit in the name), the
//! key used on the command line (`--key`) and in manifests, the unit shown in `--help`, the
//! default and the doc line. Derived quantities (docs/model.md 4.2) live in [`crate::model::derived`]
//! and are always computed from these, never typed in.

use std::fmt;

/// A value that can be read from and written to the text of a flag or manifest entry.
pub trait ParamValue: Sized + Clone {
    fn parse_value(s: &str) -> Result<Self, String>;
    fn show(&self) -> String;
    /// The values an enumerated parameter accepts (empty for numbers).
    fn choices() -> &'static [&'static str] {
        &[]
    }
    /// Whether the value is a list (its text a comma-separated list).
    fn is_list() -> bool {
        false
    }
}

impl ParamValue for f64 {
    fn parse_value(s: &str) -> Result<Self, String> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("`{s}` is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("`{s}` is not a finite number"))
        }
    }
    fn show(&self) -> String {
        format!("{self:e}")
    }
}

impl ParamValue for usize {
    fn parse_value(s: &str) -> Result<Self, String> {
        s.trim()
            .parse()
            .map_err(|_| format!("`{s}` is not a non-negative integer"))
    }
    fn show(&self) -> String {
        self.to_string()
    }
}

impl ParamValue for u64 {
    fn parse_value(s: &str) -> Result<Self, String> {
        s.trim()
            .parse()
            .map_err(|_| format!("`{s}` is not a non-negative integer"))
    }
    fn show(&self) -> String {
        self.to_string()
    }
}

impl ParamValue for bool {
    fn parse_value(s: &str) -> Result<Self, String> {
        match s.trim() {
            "true" | "on" | "1" => Ok(true),
            "false" | "off" | "0" => Ok(false),
            _ => Err(format!("`{s}` is not a boolean (true/false)")),
        }
    }
    fn show(&self) -> String {
        self.to_string()
    }
    fn choices() -> &'static [&'static str] {
        &["true", "false"]
    }
}

/// A list of numbers, written "1, 0.9, 0.8" (manifests give it as one string).
impl ParamValue for Vec<f64> {
    fn parse_value(s: &str) -> Result<Self, String> {
        let v: Result<Vec<f64>, String> = s
            .split(',')
            .map(|x| {
                let x = x.trim();
                match x.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(format!("`{x}` in `{s}` is not a finite number")),
                }
            })
            .collect();
        let v = v?;
        if v.is_empty() {
            return Err("an empty list".into());
        }
        Ok(v)
    }
    fn is_list() -> bool {
        true
    }
    fn show(&self) -> String {
        self.iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Defines a string-valued enum parameter: `choice_enum!(Name { Variant = "text", ... })`.
macro_rules! choice_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum $name { $($(#[$vmeta])* $variant),+ }
        impl ParamValue for $name {
            fn parse_value(s: &str) -> Result<Self, String> {
                match s.trim() {
                    $($text => Ok($name::$variant),)+
                    other => Err(format!(
                        "`{other}` is not one of: {}",
                        [$($text),+].join(", ")
                    )),
                }
            }
            fn show(&self) -> String {
                match self { $($name::$variant => $text.to_string()),+ }
            }
            fn choices() -> &'static [&'static str] {
                &[$($text),+]
            }
        }
        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(&self.show())
            }
        }
    };
}

choice_enum!(
    /// SPH kernel (docs/model.md 2.1).
    KernelKind {
        /// Cubic B-spline, alpha = 1/(pi h^3), support 2h.
        CubicSpline = "cubic_spline",
        /// Wendland C2, alpha = 21/(16 pi h^3), support 2h.
        Wendland = "wendland",
    }
);

choice_enum!(
    /// How the EOS reference density is set (docs/model.md 2.3, critical for the MCE).
    Rho0Mode {
        /// rho_0 = the density implied by the initial fluid mass in the 75 um sphere (1000 kg/m^3).
        Nominal = "nominal",
        /// rho_0 = mass-weighted mean summation density after the flux-off relaxation (docs/model.md 0.5 item 2).
        Calibrated = "calibrated",
        /// rho_0,i = each particle's own density after the relaxation (hides the boundary deficit).
        PerParticle = "per_particle",
    }
);

choice_enum!(
    /// Where the smoothing length comes from (docs/model.md 0.8: a resolution study must say).
    HScaling {
        /// h = `smoothing-length` at every resolution (the paper's Fig. 5: then a resolution study is the h study in disguise).
        Fixed = "fixed",
        /// h = `h-factor` x the fluid placement spacing (V / N_f)^(1/3), V the sphere r_0 inside the wall: the neighbour count held as the resolution changes.
        Neighbours = "neighbours",
    }
);

choice_enum!(
    /// Kernel gradient of the SPH pressure force (docs/model.md 0.8).
    KernelGradient {
        /// grad_i W_ij as it is (the seed's model).
        Standard = "standard",
        /// Renormalised (Bonet & Lok 1999): L_i grad_i W_ij with L_i = (sum_j V_j grad_i W_ij (x_j - x_i)^T)^-1, so the gradient of a linear field is exact whatever the neighbour count; the pair uses (L_i + L_j)/2, which keeps it antisymmetric and momentum conserved.
        Renormalised = "renormalised",
    }
);

choice_enum!(
    /// Wall spring constant from G and t (docs/model.md 2.6, critical).
    SpringModel {
        /// Option A: triangular network, k_s = 4 G t / sqrt(3).
        Triangular = "triangular",
        /// Option B: k_s = G t.
        Shear = "shear",
        /// Option C: k_s = E t with E = 2G(1 + 1/3).
        Young = "young",
    }
);

choice_enum!(
    /// Pairwise wall damping form (docs/model.md 2.7).
    DampingModel {
        /// F_k = -gamma sum_j (v_k - v_j).
        Full = "full",
        /// F_k = -gamma sum_j ((v_k - v_j) . e_kj) e_kj.
        AlongBond = "along_bond",
    }
);

choice_enum!(
    /// How the wall damping is integrated (docs/model.md 2.14, 0.5 item 3).
    DampingIntegration {
        /// As a force in the explicit kick: stable only for dt < m_w / (lambda_max gamma).
        Explicit = "explicit",
        /// Exactly, bond by bond, in a symmetric sweep between the kick and the drift (damping_split.rs): no damping limit on dt.
        PairwiseExact = "pairwise_exact",
    }
);

choice_enum!(
    /// The spatial pattern of the rest-length contraction multiplier xi (docs/model.md 0.7).
    WcField {
        /// Seeded Gaussian-smoothed white noise of length `wc-correlation`, mapped to a lognormal of mean 1 and spread `wc-spread` (0: uniform).
        Correlated = "correlated",
        /// `wc-patches` caps of geodesic radius `wc-correlation` contracting `wc-patch-factor` times more.
        Patchy = "patchy",
    }
);

choice_enum!(
    /// Wall-wall self-contact repulsion of a cell (docs/model.md 2.17, 0.7).
    WallWallMode {
        /// On whenever the contraction is heterogeneous (correlated with spread > 0, or patchy) and on.
        Auto = "auto",
        On = "on",
        Off = "off",
    }
);

choice_enum!(
    /// How a dryness state is imposed (docs/model.md 2.12).
    DryingProtocol {
        /// Protocol A: drain through the wall at the L_p law with a constant drive until M = M_fresh X/X0, then relax with the flux off.
        PrescribedMass = "prescribed_mass",
        /// Protocol B: pi = P_T(X) and the flux law runs; the achieved X/X0 is recorded.
        Osmotic = "osmotic",
    }
);

choice_enum!(
    /// The fresh fluid mass M_fresh that X/X0 = M / M_fresh refers to (docs/model.md 2.12).
    FreshMass {
        /// The fluid mass at the end of inflation (the turgid fresh state).
        Inflated = "inflated",
        /// The initial fluid mass of Table 1.
        Initial = "initial",
    }
);

choice_enum!(
    /// What the EOS does with fluid in tension (docs/model.md 0.6 item 4).
    FluidTension {
        /// P = K (rho/rho_0 - 1) as it is, negative below rho_0 (the fluid may pull on the wall).
        Allow = "allow",
        /// P = max(0, K (rho/rho_0 - 1)): no tension, the fluid detaches instead of cavitating into a film.
        Clamp = "clamp",
    }
);

choice_enum!(
    /// Reading of the wall contraction term (docs/model.md 2.9).
    WcModel {
        /// WC-1: rest lengths shrink by beta_wc (1 - X/X0) (capped at 0.8).
        RestLength = "rest_length",
        /// WC-3: inward pressure k_wc (1 - X/X0) on each wall particle's area.
        NormalPressure = "normal_pressure",
    }
);

choice_enum!(
    /// Smoothing-length evolution (docs/model.md 2.13, 0.6 item 7).
    HUpdate {
        /// h stays at h_0 (what the prototype's sensitivity studies used, docs/model.md 0.8).
        Off = "off",
        /// h_i = h_0 ((m_i/rho_i) / (m_i0/rho_i0))^(1/3) per particle.
        PerParticle = "per_particle",
        /// One h per cell from the mean particle volume.
        Uniform = "uniform",
    }
);

choice_enum!(
    /// When the smoothing-length update starts (docs/model.md 2.13, 0.6 item 11).
    HUpdateStart {
        /// At the fresh state: h = h_0 through the relaxation and the inflation (the validated
        /// inflation's fresh state, MCE -0.8 %), the reference volumes taken when the drying starts.
        Fresh = "fresh",
        /// At the calibration after the relaxation: h grows with the inflation's mass gain (+6 %),
        /// and the fresh MCE reads +8.1 % (docs/model.md 0.6 item 11).
        Relaxation = "relaxation",
    }
);

/// Metadata of one parameter, for `--help`, manifests and provenance.
#[derive(Clone, Copy, Debug)]
pub struct ParamInfo {
    /// Key on the command line (`--key`) and in manifests (with `-` as `_`).
    pub key: &'static str,
    pub unit: &'static str,
    pub doc: &'static str,
    /// Accepted values of an enumerated parameter (empty for numbers).
    pub choices: &'static [&'static str],
    /// Whether the value is a list of numbers ("1, 0.9, 0.8").
    pub list: bool,
}

macro_rules! params {
    ($($(#[doc = $doc:literal])+ $field:ident : $ty:ty = $default:expr, $key:literal, $unit:literal;)+) => {
        /// Every model parameter. Field names carry the unit; see [`Params::INFO`] for the keys.
        #[derive(Clone, Debug, PartialEq, serde::Serialize)]
        pub struct Params {
            $($(#[doc = $doc])+ pub $field: $ty,)+
        }

        impl Default for Params {
            fn default() -> Self {
                Params { $($field: $default,)+ }
            }
        }

        impl Params {
            /// Key, unit and doc of every parameter, in declaration order.
            pub fn info() -> Vec<ParamInfo> {
                vec![$(ParamInfo {
                    key: $key,
                    unit: $unit,
                    doc: concat!($($doc),+),
                    choices: <$ty as ParamValue>::choices(),
                    list: <$ty as ParamValue>::is_list(),
                },)+]
            }

            /// Set the parameter named `key` (`-` or `_` separated) from text.
            pub fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
                let norm = key.replace('_', "-");
                $(if norm == $key {
                    self.$field = <$ty as ParamValue>::parse_value(value)
                        .map_err(|e| format!("parameter `{}`: {e}", $key))?;
                    return Ok(());
                })+
                Err(format!("unknown parameter `{key}`"))
            }

            /// The value of the parameter named `key` as text.
            pub fn get(&self, key: &str) -> Option<String> {
                let norm = key.replace('_', "-");
                $(if norm == $key {
                    return Some(self.$field.show());
                })+
                None
            }

            /// Every (key, value) pair in declaration order, values as text.
            pub fn entries(&self) -> Vec<(&'static str, String)> {
                vec![$(($key, self.$field.show()),)+]
            }
        }
    };
}

params! {
    // ---- geometry and resolution --------------------------------------------------------
    /// Initial cell radius R0 [SEED Table 1].
    cell_radius_m: f64 = 75e-6, "cell-radius", "m";
    /// Number of wall (CG) particles N_w [SEED Table 1]. At most 5000000 per cell (2400 times
    /// the paper's; about 1.5 kB of memory per particle, so 7.5 GB): past the paper's
    /// resolution the wall spacing is already below its thickness, and the limit catches a typo
    /// before a mesh is allocated. A scene holds at most 50000000 particles in all its cells.
    n_wall: usize = 2067, "n-wall", "-";
    /// Number of fluid (SPH) particles N_f [SEED Table 1] (0: the wall alone). At most 5000000
    /// per cell (1600 times the paper's, 7.5 GB), and a scene's expected fluid neighbour pairs
    /// (N_f times the particles within 2 h + skin of one) at most 2000000000 (the lists index
    /// with 32 bits: 4.3e9 entries, kept at half of that for the growth of h and clumping): more
    /// fluid at a fixed `smoothing-length` raises the neighbour count with N_f.
    n_fluid: usize = 3082, "n-fluid", "-";
    /// Seed of the deterministic jitter in the fluid placement.
    seed: u64 = 1, "seed", "-";

    // ---- material: apple, seed Table 1 ----------------------------------------------------
    /// Cell wall shear modulus G [SEED Table 1].
    shear_modulus_pa: f64 = 18e6, "shear-modulus", "Pa";
    /// Initial cell wall thickness t [SEED Table 1].
    wall_thickness_m: f64 = 6e-6, "wall-thickness", "m";
    /// Initial cell fluid mass [SEED Table 1].
    fluid_mass_kg: f64 = 1.767e-9, "fluid-mass", "kg";
    /// Cell wall mass (the dry solid) [SEED Table 1].
    wall_mass_kg: f64 = 1.767e-10, "wall-mass", "kg";
    /// Wall damping coefficient gamma (the seed's "damping ratio") [SEED Table 1].
    damping_n_s_per_m: f64 = 5e-6, "damping", "N s/m";
    /// Cell fluid viscosity mu [SEED Table 1].
    viscosity_pa_s: f64 = 0.1, "viscosity", "Pa s";
    /// Initial SPH smoothing length h_0 [SEED Table 1].
    smoothing_length_m: f64 = 6.8e-6, "smoothing-length", "m";
    /// Turgor pressure of the fresh cell P_T [SEED Table 1].
    turgor_pa: f64 = 200e3, "turgor", "Pa";
    /// Osmotic pressure pi that drives inflation (the seed: -pi = -P_T) [SEED Table 1].
    osmotic_pa: f64 = 200e3, "osmotic-pressure", "Pa";
    /// Wall permeability L_p in dM/dt = rho_0 L_p A (pi - P) [SEED Table 1; units docs/model.md 2.11].
    permeability_m_per_pa_s: f64 = 2.5e-6, "permeability", "m/(Pa s)";
    /// Cell fluid compression modulus K of P = K (rho/rho_0 - 1) [SEED Table 1].
    compression_modulus_pa: f64 = 20e6, "compression-modulus", "Pa";
    /// Wall-fluid LJ attraction strength f_0^a (printed N/m; N m in this force law, docs/model.md 2.5) [SEED Table 1].
    lj_attraction_n_m: f64 = 1e-11, "lj-attraction", "N m";
    /// Wall-fluid LJ repulsion strength f_0^r (printed N/m; N m in this force law) [SEED Table 1].
    lj_repulsion_n_m: f64 = 5e-12, "lj-repulsion", "N m";
    /// Wall bending stiffness k_b of E = k_b (phi - phi_0)^2 / 2 per mesh edge [SEED Table 1].
    bending_n_m_per_rad: f64 = 1e-10, "bending-stiffness", "N m/rad";
    /// Wall contraction coefficient k_wc, used by the normal-pressure reading (docs/model.md 2.9) [SEED Table 1].
    contraction_coefficient_pa: f64 = 1e4, "contraction-coefficient", "Pa";

    // ---- choices of docs/model.md ------------------------------------------------------------
    /// SPH kernel: cubic_spline (default, docs/model.md 2.1) or wendland.
    kernel: KernelKind = KernelKind::CubicSpline, "kernel", "-";
    /// How h is set: fixed (`smoothing-length`) or neighbours (scaled with the fluid spacing, so the neighbour count stays) [CHOICE docs/model.md 0.8].
    smoothing_length_scaling: HScaling = HScaling::Fixed, "smoothing-length-scaling", "-";
    /// h over the fluid placement spacing under `smoothing-length-scaling = neighbours` (0.8954 gives 6.8 um, about 18 neighbours, at 2067 / 3082; docs/model.md 0.8).
    h_factor: f64 = 0.8954, "h-factor", "-";
    /// Kernel gradient of the pressure force: standard (the seed's) or renormalised, whose consistency does not hinge on the neighbour count (docs/model.md 0.8: the MCE minimum at 6.8 um is a cancellation) [CHOICE].
    kernel_gradient: KernelGradient = KernelGradient::Standard, "kernel-gradient", "-";
    /// EOS reference density: calibrated after the relaxation (default), nominal or per_particle (docs/model.md 2.3).
    rho0_mode: Rho0Mode = Rho0Mode::Calibrated, "rho0-mode", "-";
    /// Spring constant from G and t: triangular (A, default), shear (B) or young (C) (docs/model.md 2.6).
    spring_model: SpringModel = SpringModel::Triangular, "spring-model", "-";
    /// Damping form: full relative velocity (default) or along_bond (docs/model.md 2.7).
    damping_model: DampingModel = DampingModel::Full, "damping-model", "-";
    /// Damping integration: explicit (a force in the kick) or pairwise_exact (exact per bond, no damping limit on dt) (docs/model.md 2.14).
    damping_integration: DampingIntegration = DampingIntegration::PairwiseExact, "damping-integration", "-";
    /// Wall contraction reading: rest_length (WC-1, default) or normal_pressure (WC-3) (docs/model.md 2.9).
    wc_model: WcModel = WcModel::RestLength, "wc-model", "-";
    /// Contraction strain per unit of moisture lost, beta_wc in eps = beta (1 - X/X0) (docs/model.md 0.6 item 2).
    wc_beta: f64 = 0.4, "wc-beta", "-";
    /// Pattern of the contraction multiplier over the wall: correlated (default) or patchy (docs/model.md 0.7).
    wc_field: WcField = WcField::Correlated, "wc-field", "-";
    /// Relative standard deviation sigma_wc of the lognormal contraction multiplier (0: uniform contraction, the ablation) (docs/model.md 0.7).
    wc_spread: f64 = 0.5, "wc-spread", "-";
    /// Correlation length l_wc of the contraction field (Gaussian smoothing length), and the cap radius of the patchy field (docs/model.md 0.7).
    wc_correlation_m: f64 = 25e-6, "wc-correlation", "m";
    /// Seed of the contraction field (report it; run at least 3 for a curve, docs/model.md 0.7).
    wc_seed: u64 = 1, "wc-seed", "-";
    /// Number of caps of the patchy field. At most 10000 (every wall particle is tested against
    /// every cap; 10000 caps of the default radius cover the sphere hundreds of times).
    wc_patches: usize = 6, "wc-patches", "-";
    /// How many times more the caps of the patchy field contract (docs/model.md 0.7: 3).
    wc_patch_factor: f64 = 3.0, "wc-patch-factor", "-";
    /// Wall-wall self-contact repulsion: auto (on when the contraction is heterogeneous), on or off (docs/model.md 2.17, 0.7).
    wall_wall: WallWallMode = WallWallMode::Auto, "wall-wall", "-";
    /// Range of the wall-wall repulsion as a fraction of the current mean rest length (docs/model.md 0.7).
    wall_wall_range: f64 = 0.5, "wall-wall-range", "rest lengths";
    /// EOS in tension: allow (default) or clamp P >= 0 (docs/model.md 0.6 item 4).
    fluid_tension: FluidTension = FluidTension::Allow, "fluid-tension", "-";
    /// Monaghan's artificial stress eps against the tensile instability, on fluid particles in tension (0: off; Monaghan 2000 uses 0.2; docs/model.md 2.4.1).
    artificial_stress: f64 = 0.0, "artificial-stress", "-";
    /// Exponent n of the artificial stress's f_ij = W(r)/W(dp) (docs/model.md 2.4.1).
    artificial_stress_exponent: usize = 4, "artificial-stress-exponent", "-";

    // ---- aggregates (docs/model.md 2.10, 2.16) -------------------------------------------------
    /// Initial pectin-layer gap t_p between neighbouring cells [SEED Table 1].
    pectin_gap_m: f64 = 8e-6, "pectin-gap", "m";
    /// Pectin spring constant k_p [SEED Table 1].
    pectin_stiffness_n_per_m: f64 = 1.0, "pectin-stiffness", "N/m";
    /// Pectin pairs are chosen within t_p + this many mean wall edges (docs/model.md 2.10: d_pair = t_p + l_w).
    pectin_pair_range_edges: f64 = 1.0, "pectin-pair-range", "mean edges";
    /// Cell-cell LJ strength f_0^c [SEED Table 1; N m in this force law].
    lj_cell_cell_n_m: f64 = 1e-10, "lj-cell-cell", "N m";
    /// Cell-cell LJ range r_0c as a fraction of the pectin gap t_p (seed: 1/2). A vertex-vertex
    /// repulsion shorter than 1.4 x the largest mesh-hole circumradius lets a wall particle slip
    /// through the other cell's wall (the wall-fluid rule of docs/model.md 0.5 item 1); set-up warns.
    cell_cell_r0_gap: f64 = 0.5, "cell-cell-r0", "t_p";
    /// Switch off the pectin springs (ablation).
    term_pectin: bool = true, "term-pectin", "-";
    /// Switch off the cell-cell LJ repulsion (ablation).
    term_cell_cell: bool = true, "term-cell-cell", "-";

    /// First (repulsive) LJ exponent n1 (docs/model.md 2.5).
    lj_n1: usize = 12, "lj-n1", "-";
    /// Second (attractive) LJ exponent n2 (docs/model.md 2.5).
    lj_n2: usize = 6, "lj-n2", "-";
    /// Wall-fluid LJ r_0 as a multiple of the measured mean wall-bond length (docs/model.md 0.5 item 1).
    wall_fluid_r0_edges: f64 = 1.0, "wall-fluid-r0", "mean edges";
    /// Scale the wall-fluid LJ strengths by (2067 / N_w)^(3/2), i.e. with the cube of the wall's
    /// edge length, so a coarse wall's barrier holds turgor as the paper's 2067-particle wall does
    /// (the published f_0 let fluid through the larger holes of a 500-particle wall).
    lj_resolution_scaling: bool = false, "lj-resolution-scaling", "-";
    /// Wall-fluid attraction cut-off as a multiple of r_0 (docs/model.md 2.5).
    attraction_cutoff_r0: f64 = 2.0, "attraction-cutoff", "r_0";
    /// Smoothing-length update: off (default, docs/model.md 0.8), per_particle or uniform (docs/model.md 2.13).
    h_update: HUpdate = HUpdate::Off, "h-update", "-";
    /// When the h update starts: at the fresh state (default; under the inflation protocol, never) or at the calibration after the relaxation (docs/model.md 2.13).
    h_update_start: HUpdateStart = HUpdateStart::Fresh, "h-update-start", "-";
    /// Viscosity singularity guard eta^2 as a fraction of h_ij^2 (docs/model.md 2.4).
    viscosity_eta2: f64 = 0.01, "viscosity-eta2", "h^2";
    /// Switch off the SPH pressure term (ablation).
    term_pressure: bool = true, "term-pressure", "-";
    /// Switch off the SPH viscosity term (ablation).
    term_viscosity: bool = true, "term-viscosity", "-";
    /// Switch off the wall-fluid LJ repulsion (ablation).
    term_repulsion: bool = true, "term-repulsion", "-";
    /// Switch off the wall-fluid LJ attraction (ablation).
    term_attraction: bool = true, "term-attraction", "-";
    /// Switch off the wall damping (ablation).
    term_damping: bool = true, "term-damping", "-";
    /// Switch off the wall bending (ablation WB).
    term_bending: bool = true, "term-bending", "-";
    /// Switch off the wall contraction (ablation WC).
    term_contraction: bool = true, "term-contraction", "-";

    // ---- time integration and protocol -----------------------------------------------------
    /// Time step of the kick-drift-kick leapfrog (docs/model.md 2.14, 0.5 item 3). 4 ns is 0.33 of the
    /// acoustic and spring limits of the apple cell; it needs the exact damping (the explicit
    /// damping limit is 1.8 ns, where docs/model.md's 1 ns default came from).
    dt_s: f64 = 4e-9, "dt", "s";
    /// Flux-off relaxation before inflation, after which rho_0 is calibrated (docs/model.md 0.5 item 2).
    relax_time_s: f64 = 5e-6, "relax-time", "s";
    /// Longest inflation before the run stops without reaching steady state (docs/model.md 2.15).
    max_time_s: f64 = 100e-6, "max-time", "s";
    /// End of the fixed window (after the relaxation) over which the inflation's MCE is also read, whether or not the cell is steady by then: the seed's Table 2 reading (docs/model.md 0.8: steady-state MCE does not depend on L_p). The inflation runs at least this long.
    mce_window_at_s: f64 = 10e-6, "mce-window-at", "s";
    /// A cell whose mean pressure in that window is below this fraction of turgor is marked not inflated (its MCE is no measurement; docs/model.md 0.8).
    inflated_fraction: f64 = 0.05, "inflated-fraction", "P_T";
    /// Shortest inflation: steady state is not tested before this (after the relaxation).
    min_time_s: f64 = 10e-6, "min-time", "s";
    /// Sliding window of the steady-state test (docs/model.md 2.15).
    steady_window_s: f64 = 2e-6, "steady-window", "s";
    /// Largest relative drift per microsecond of volume and radius of gyration at steady state (docs/model.md 0.6 item 8).
    steady_drift_per_us: f64 = 1e-4, "steady-drift", "1/us";
    /// Largest |P - pi| / pi of the window-mean pressure at steady state (docs/model.md 2.15 item 3).
    steady_pressure_tol: f64 = 5e-3, "steady-pressure-tol", "-";
    /// Steps between samples of the time series (and of the steady-state test).
    sample_every: usize = 25, "sample-every", "steps";
    /// Fraction of fluid particles, outermost first, whose mean radius is the fluid boundary R_f (docs/model.md 0.5 item 5).
    boundary_fraction: f64 = 0.1, "boundary-fraction", "-";
    /// Silhouette raster resolution in pixels per projected radius (docs/model.md 3.1: pixel <= R/200).
    /// At most 4000 (20 times the default): a raster is (2 x this + 5)^2 pixels of 2 bytes, 128 MB at 4000.
    silhouette_pixels: usize = 200, "silhouette-pixels", "px/R";
    /// Neighbour-list skin as a multiple of h_0: lists are rebuilt once a particle moves half of it.
    neighbour_skin_h: f64 = 0.1, "neighbour-skin", "h_0";

    // ---- drying (docs/model.md 2.12, 0.6) ------------------------------------------------------
    /// Dryness states X/X0 after the fresh state, in order (the `drying` protocol). At most 1000
    /// states (the paper has 9; each is a drain and a relaxation of tens of microseconds).
    dryness_states: Vec<f64> = vec![0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1], "dryness-states", "-";
    /// How a dryness state is imposed: prescribed_mass (Protocol A, default) or osmotic (B) (docs/model.md 2.12).
    drying_protocol: DryingProtocol = DryingProtocol::PrescribedMass, "drying-protocol", "-";
    /// M_fresh of X/X0 = M / M_fresh: the inflated mass (default) or the initial one (docs/model.md 2.12).
    fresh_mass: FreshMass = FreshMass::Inflated, "fresh-mass", "-";
    /// Constant drive Psi_d of the Protocol A drain, dM/dt = -rho_0 L_p A Psi_d (docs/model.md 2.12: P_T0).
    drain_drive_pa: f64 = 200e3, "drain-drive", "Pa";
    /// Shortest relaxation of a dryness state after its drain: steady state is not tested before.
    state_min_time_s: f64 = 5e-6, "state-min-time", "s";
    /// Longest relaxation of a dryness state after its drain, before it is measured unsteady (the drain itself always finishes; `state-step-budget` bounds it).
    state_max_time_s: f64 = 60e-6, "state-max-time", "s";
    /// A cell counts as cavitated when its fluid volume sum(m/rho) is below this fraction of the volume its wall encloses.
    cavitation_volume_ratio: f64 = 0.8, "cavitation-volume-ratio", "-";
    /// A cell counts as cavitated when some fluid particle has fewer neighbours than this within 2h.
    cavitation_min_neighbours: usize = 4, "cavitation-min-neighbours", "-";

    // ---- stability monitors (docs/model.md 2.14; issue: end a run as unstable) ------------------
    /// Steps between monitor checks.
    monitor_every: usize = 25, "monitor-every", "steps";
    /// Unstable when kinetic energy exceeds this fraction of (1/2) M c_s^2.
    ke_blowup_fraction: f64 = 1e-2, "ke-blowup", "-";
    /// Unstable when a wall-fluid pair comes closer than this fraction of r_0.
    penetration_fraction: f64 = 0.5, "penetration-fraction", "r_0";
    /// Unstable when a cell's osmotic flux dM/dt changes sign this many steps in a row: the explicit flux update past its gain bound overshooting every step (docs/model.md 0.5 item 6), which rings at MPa without tripping any other monitor.
    flux_flips: u64 = 20, "flux-flips", "steps";
    /// Unstable when more fluid particles than this are outside their cell's wall (winding number below 1/2).
    escape_max: usize = 0, "escape-max", "particles";
    /// Unstable when more wall bonds than this pass through a wall triangle (the wall crossing itself, or another cell's wall, while it wrinkles).
    self_intersection_max: usize = 0, "self-intersection-max", "bonds";
    /// Steps between self-intersection checks (a segment-triangle search over the whole wall: 7.7 ms at the paper's resolution on a busy 2-core host, about 5 ordinary steps, so 1 % of a run at 500).
    self_intersection_every: usize = 500, "self-intersection-every", "steps";
    /// Budget of time steps per state (the inflation to fresh, then each dryness state); the run ends `budget_exceeded` past it. 0: none.
    state_step_budget: u64 = 0, "state-step-budget", "steps";
    /// Budget of wall-clock time per state; the run ends `budget_exceeded` past it. 0: none.
    state_wall_budget_s: f64 = 0.0, "state-wall-budget", "s";

    // ---- checkpoints (docs/outputs.md) ---------------------------------------------------
    /// Simulated time between checkpoints inside a dryness state (a drying run also writes one at every boundary between states), from which a killed run resumes to the same bits. 0: only at the boundaries. Not part of the run id: it does not change a result. 20 us is about 5000 steps, a minute or two of a cell at the paper's resolution, against a few ms for the checkpoint.
    checkpoint_every_s: f64 = 20e-6, "checkpoint-every", "s";
}

impl Params {
    /// The parameter table as Markdown: key, unit, default, meaning.
    pub fn markdown_table() -> String {
        let d = Params::default();
        let mut out = String::from("| key | unit | default | meaning |\n|---|---|---|---|\n");
        for info in Params::info() {
            let mut doc = info.doc.trim().replace('|', "\\|");
            if !info.choices.is_empty() && !doc.contains(info.choices[0]) {
                doc.push_str(&format!(" One of: {}.", info.choices.join(", ")));
            }
            out.push_str(&format!(
                "| `{}` | {} | `{}` | {} |\n",
                info.key,
                info.unit,
                d.get(info.key).unwrap_or_default(),
                doc
            ));
        }
        out
    }

    /// Cross-field rules: every problem, not just the first.
    pub fn validate(&self) -> Vec<String> {
        self.validate_keyed()
            .into_iter()
            .map(|e| e.message)
            .collect()
    }

    /// The problems of [`Params::validate`], each with the keys it is about, so a manifest can
    /// point at the line that set the value.
    pub fn validate_keyed(&self) -> Vec<Invalid> {
        let mut errs = Vec::new();
        let mut bad = |keys: &[&'static str], message: String| {
            errs.push(Invalid {
                keys: keys.to_vec(),
                message,
            })
        };
        for l in LIMITS {
            let n = (l.size)(self);
            if n > l.max {
                bad(
                    &[l.key],
                    format!(
                        "parameter `{}`: {n} {} is above the limit of {} ({})",
                        l.key, l.what, l.max, l.why
                    ),
                );
            }
        }
        let positive: [(&'static str, f64); 13] = [
            ("cell-radius", self.cell_radius_m),
            ("shear-modulus", self.shear_modulus_pa),
            ("wall-thickness", self.wall_thickness_m),
            ("fluid-mass", self.fluid_mass_kg),
            ("wall-mass", self.wall_mass_kg),
            ("smoothing-length", self.smoothing_length_m),
            ("compression-modulus", self.compression_modulus_pa),
            ("dt", self.dt_s),
            ("wall-fluid-r0", self.wall_fluid_r0_edges),
            ("steady-window", self.steady_window_s),
            ("max-time", self.max_time_s),
            ("neighbour-skin", self.neighbour_skin_h),
            ("h-factor", self.h_factor),
        ];
        for (key, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                bad(
                    &[key],
                    format!("parameter `{key}` must be finite and > 0 (got {v:e})"),
                );
            }
        }
        let nonneg: [(&'static str, f64); 10] = [
            ("damping", self.damping_n_s_per_m),
            ("artificial-stress", self.artificial_stress),
            ("viscosity", self.viscosity_pa_s),
            ("permeability", self.permeability_m_per_pa_s),
            ("lj-attraction", self.lj_attraction_n_m),
            ("lj-repulsion", self.lj_repulsion_n_m),
            ("bending-stiffness", self.bending_n_m_per_rad),
            ("relax-time", self.relax_time_s),
            ("checkpoint-every", self.checkpoint_every_s),
            ("min-time", self.min_time_s),
        ];
        for (key, v) in nonneg {
            if v < 0.0 {
                bad(
                    &[key],
                    format!("parameter `{key}` must be >= 0 (got {v:e})"),
                );
            }
        }
        if self.n_wall < 12 {
            bad(
                &["n-wall"],
                format!("parameter `n-wall` must be >= 12 (got {})", self.n_wall),
            );
        }
        if self.lj_n1 <= self.lj_n2 || self.lj_n2 == 0 {
            bad(
                &["lj-n1", "lj-n2"],
                format!(
                    "parameters `lj-n1` > `lj-n2` > 0 required (got {}, {})",
                    self.lj_n1, self.lj_n2
                ),
            );
        }
        if !self.artificial_stress.is_finite() {
            bad(
                &["artificial-stress"],
                "parameter `artificial-stress` must be finite".to_string(),
            );
        }
        if !(1..=16).contains(&self.artificial_stress_exponent) {
            bad(
                &["artificial-stress-exponent"],
                format!(
                    "parameter `artificial-stress-exponent` must be in 1..=16 (got {})",
                    self.artificial_stress_exponent
                ),
            );
        }
        if self.attraction_cutoff_r0 < 1.0 {
            bad(
                &["attraction-cutoff"],
                "parameter `attraction-cutoff` must be >= 1 (a multiple of r_0)".to_string(),
            );
        }
        if !(0.0..1.0).contains(&self.boundary_fraction) || self.boundary_fraction == 0.0 {
            bad(
                &["boundary-fraction"],
                "parameter `boundary-fraction` must be in (0, 1)".to_string(),
            );
        }
        let every = [
            ("sample-every", self.sample_every),
            ("monitor-every", self.monitor_every),
            ("self-intersection-every", self.self_intersection_every),
        ];
        for (key, n) in every {
            if n == 0 {
                bad(&[key], format!("parameter `{key}` must be >= 1"));
            }
        }
        if self.state_wall_budget_s.is_nan() || self.state_wall_budget_s < 0.0 {
            bad(
                &["state-wall-budget"],
                "parameter `state-wall-budget` must be >= 0 (0: no budget)".to_string(),
            );
        }
        for &x in &self.dryness_states {
            if !(x > 0.0 && x <= 1.0) {
                bad(
                    &["dryness-states"],
                    format!("parameter `dryness-states`: {x} is not an X/X0 in (0, 1]"),
                );
            }
        }
        if self.dryness_states.windows(2).any(|w| w[1] >= w[0]) {
            bad(
                &["dryness-states"],
                "parameter `dryness-states` must decrease (drying only loses water)".into(),
            );
        }
        if self.wc_spread < 0.0 {
            bad(&["wc-spread"], "parameter `wc-spread` must be >= 0".into());
        }
        if self.wc_correlation_m <= 0.0 {
            bad(
                &["wc-correlation"],
                "parameter `wc-correlation` must be > 0".into(),
            );
        }
        if self.pectin_gap_m <= 0.0 {
            bad(
                &["pectin-gap"],
                "parameter `pectin-gap` must be > 0 (cells start apart)".into(),
            );
        }
        if self.silhouette_pixels < 10 {
            bad(
                &["silhouette-pixels"],
                "parameter `silhouette-pixels` must be >= 10".to_string(),
            );
        }
        errs
    }
}

/// A parameter value [`Params::validate_keyed`] refuses: the keys of the rule, the one a reader
/// would change first, and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct Invalid {
    pub keys: Vec<&'static str>,
    pub message: String,
}

/// An upper limit of a parameter that sizes an allocation (a count, a raster, a list), checked
/// before anything is allocated. Each is far above any real use; it is there so a typo
/// (`n-wall = 2000000000`) is an error naming the key instead of an allocation that fails.
/// Each parameter's doc line says its limit and why.
#[derive(Clone, Copy, Debug)]
pub struct Limit {
    pub key: &'static str,
    pub max: usize,
    /// The size the limit bounds: the value, or a list's length.
    pub size: fn(&Params) -> usize,
    /// What the number counts, as the message says it.
    pub what: &'static str,
    pub why: &'static str,
}

/// Particles of one cell, wall or fluid: about 1.5 kB each (measured at 51 490 particles), so
/// 7.5 GB at the limit.
pub const MAX_PARTICLES_PER_CELL: usize = 5_000_000;

/// The limits of the parameters (the scene's totals are in `crate::scene::size_problems`).
pub const LIMITS: &[Limit] = &[
    Limit {
        key: "n-wall",
        max: MAX_PARTICLES_PER_CELL,
        size: |p| p.n_wall,
        what: "particles",
        why: "per cell; about 1.5 kB each",
    },
    Limit {
        key: "n-fluid",
        max: MAX_PARTICLES_PER_CELL,
        size: |p| p.n_fluid,
        what: "particles",
        why: "per cell; about 1.5 kB each",
    },
    Limit {
        key: "wc-patches",
        max: 10_000,
        size: |p| p.wc_patches,
        what: "caps",
        why: "every wall particle is tested against every cap",
    },
    Limit {
        key: "silhouette-pixels",
        max: 4_000,
        size: |p| p.silhouette_pixels,
        what: "pixels per radius",
        why: "a raster of (2 x 4000 + 5)^2 pixels is 128 MB",
    },
    Limit {
        key: "dryness-states",
        max: 1_000,
        size: |p| p.dryness_states.len(),
        what: "states",
        why: "the paper has 9",
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_round_trips_through_text() {
        let p = Params::default();
        for (key, value) in p.entries() {
            let mut q = Params::default();
            q.set(key, &value).unwrap();
            assert_eq!(q.get(key).unwrap(), value, "{key}");
        }
        assert_eq!(p.entries().len(), Params::info().len());
    }

    #[test]
    fn set_rejects_unknown_keys_and_bad_values() {
        let mut p = Params::default();
        assert!(p.set("no-such", "1").is_err());
        assert!(p.set("permeability", "fast").is_err());
        assert!(
            p.set("kernel", "gaussian")
                .unwrap_err()
                .contains("cubic_spline")
        );
        p.set("permeability", "2.5e-4").unwrap();
        assert_eq!(p.permeability_m_per_pa_s, 2.5e-4);
        p.set("n_wall", "500").unwrap();
        assert_eq!(p.n_wall, 500);
    }

    #[test]
    fn validate_reports_every_problem() {
        let p = Params {
            dt_s: -1.0,
            n_wall: 3,
            lj_n1: 4,
            lj_n2: 6,
            ..Params::default()
        };
        assert_eq!(p.validate().len(), 3);
        assert!(Params::default().validate().is_empty());
    }

    /// `n` decreasing dryness states in (0, 1).
    fn states(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| 1.0 - (i + 1) as f64 / (n + 1) as f64)
            .collect()
    }

    #[test]
    fn each_limit_holds_at_its_value_and_refuses_one_more_naming_its_key() {
        let keys: Vec<&str> = Params::info().iter().map(|i| i.key).collect();
        for l in LIMITS {
            assert!(keys.contains(&l.key), "{} is not a parameter", l.key);
            let doc = Params::info()
                .into_iter()
                .find(|i| i.key == l.key)
                .unwrap()
                .doc;
            assert!(
                doc.contains(&format!("At most {}", l.max)),
                "the doc of `{}` does not say its limit {}: {doc}",
                l.key,
                l.max
            );
            for (n, refused) in [(l.max, false), (l.max + 1, true)] {
                let mut p = Params::default();
                if l.key == "dryness-states" {
                    p.dryness_states = states(n);
                } else {
                    p.set(l.key, &n.to_string()).unwrap();
                }
                assert_eq!((l.size)(&p), n, "{}", l.key);
                let errs: Vec<Invalid> = p
                    .validate_keyed()
                    .into_iter()
                    .filter(|e| e.message.contains("above the limit"))
                    .collect();
                if refused {
                    assert_eq!(errs.len(), 1, "{}: {errs:?}", l.key);
                    assert_eq!(errs[0].keys, vec![l.key]);
                    assert!(errs[0].message.contains(&format!("`{}`: {n} ", l.key)));
                } else {
                    assert!(errs.is_empty(), "{} = {n}: {errs:?}", l.key);
                }
            }
        }
    }

    #[test]
    fn every_problem_names_keys_that_are_parameters() {
        let keys: Vec<&str> = Params::info().iter().map(|i| i.key).collect();
        let p = Params {
            cell_radius_m: -1.0,
            dt_s: f64::NAN,
            damping_n_s_per_m: -1.0,
            n_wall: 3,
            lj_n1: 4,
            lj_n2: 6,
            artificial_stress_exponent: 0,
            attraction_cutoff_r0: 0.5,
            boundary_fraction: 1.0,
            sample_every: 0,
            monitor_every: 0,
            self_intersection_every: 0,
            state_wall_budget_s: -1.0,
            dryness_states: vec![0.5, 0.7, 2.0],
            wc_spread: -1.0,
            wc_correlation_m: 0.0,
            pectin_gap_m: 0.0,
            silhouette_pixels: 5,
            wc_patches: 10_001,
            ..Params::default()
        };
        let errs = p.validate_keyed();
        assert_eq!(errs.len(), 19, "{errs:#?}");
        for e in &errs {
            assert!(!e.keys.is_empty(), "{e:?}");
            for k in &e.keys {
                assert!(keys.contains(k), "`{k}` of {e:?} is not a parameter");
                assert!(
                    e.message.contains(&format!("`{k}`")),
                    "{e:?} does not name `{k}`"
                );
            }
        }
        assert_eq!(p.validate().len(), errs.len());
    }
}
