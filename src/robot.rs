//! The self-balancing two-wheeled robot of Sec. 4 of \[SY17\]: parameters (Table 1), nonlinear
//! dynamics (eq. (50)), linearisation (eqs. (51)–(58)) and exact zero-order-hold discretisation
//! (eq. (59)–(61)).
//!
//! State `x = [θw, θb, θ̇w, θ̇b, φ, φ̇]` (rad, rad/s), input `u = [vr + vl, vr − vl]` (V).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Num, Result, Sig};
use crate::linalg::{expm, solve};

/// Names of the six robot states, in order.
pub const STATE_NAMES: [&str; 6] = ["θw", "θb", "θ̇w", "θ̇b", "φ", "φ̇"];
/// Units of the six robot states, in order.
pub const STATE_UNITS: [&str; 6] = ["rad", "rad", "rad/s", "rad/s", "rad", "rad/s"];
/// Indices of subsystem 1 (`x1 = [θw, θb, θ̇w, θ̇b]`) and subsystem 2 (`x2 = [φ, φ̇]`) in `x`.
pub const SUBSYSTEM_STATES: [&[usize]; 2] = [&[0, 1, 2, 3], &[4, 5]];

/// Physical parameters of the robot (Table 1 of \[SY17\]); every field is editable.
///
/// # Parameters
/// | field | default | meaning | unit |
/// |---|---|---|---|
/// | `gravity` | 9.81 | acceleration due to gravity `g` | m/s² |
/// | `bodyMass` | 0.5 | mass of the body `M_b` | kg |
/// | `wheelMass` | 0.07 | mass of one wheel `M_w` | kg |
/// | `wheelRadius` | 0.025 | wheel radius `r` | m |
/// | `wheelInertia` | 8.75e-5 | wheel moment of inertia `J_w` | kg·m² |
/// | `width` | 0.12 | vehicle width `w = 2d` | m |
/// | `bodyLength` | 0.1073 | wheel axle to body centre of gravity `l` | m |
/// | `bodyPitchInertia` | 6.7e-3 | body moment of inertia, pitch `J_b` | kg·m² |
/// | `bodyYawInertia` | 6e-4 | body moment of inertia, yaw `J_φ` | kg·m² |
/// | `motorInertia` | 1.3e-4 | DC motor moment of inertia `J_m` | kg·m² |
/// | `motorResistance` | 0.035 | DC motor resistance `R_m` | Ω |
/// | `backEmfConstant` | 0.02 | back-EMF constant `K_e` | V·s/rad |
/// | `torqueConstant` | 0.02 | torque constant `K_t` (= `K_e` in Table 1) | N·m/A |
/// | `gearRatio` | 30 | gear ratio `g_r` | – |
/// | `motorFriction` | 0.0022 | wheel–motor friction coefficient `d_m` | N·m·s/rad |
/// | `floorFriction` | 0 | wheel–floor friction coefficient `d_w` | N·m·s/rad |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct RobotParams {
    /// Acceleration due to gravity `g` \[m/s²\].
    pub gravity: f64,
    /// Body mass `M_b` \[kg\].
    pub body_mass: f64,
    /// Wheel mass `M_w` \[kg\].
    pub wheel_mass: f64,
    /// Wheel radius `r` \[m\].
    pub wheel_radius: f64,
    /// Wheel moment of inertia `J_w` \[kg·m²\].
    pub wheel_inertia: f64,
    /// Vehicle width `w = 2d` \[m\].
    pub width: f64,
    /// Distance from the wheel centre to the body's centre of gravity `l` \[m\].
    pub body_length: f64,
    /// Body pitch moment of inertia `J_b` \[kg·m²\].
    pub body_pitch_inertia: f64,
    /// Body yaw moment of inertia `J_φ` \[kg·m²\].
    pub body_yaw_inertia: f64,
    /// DC motor moment of inertia `J_m` \[kg·m²\].
    pub motor_inertia: f64,
    /// DC motor resistance `R_m` \[Ω\].
    pub motor_resistance: f64,
    /// Back-EMF constant `K_e` \[V·s/rad\].
    pub back_emf_constant: f64,
    /// Torque constant `K_t` \[N·m/A\].
    pub torque_constant: f64,
    /// Gear ratio `g_r` \[–\].
    pub gear_ratio: f64,
    /// Friction coefficient between wheel and motor `d_m`.
    pub motor_friction: f64,
    /// Friction coefficient between wheel and floor `d_w`.
    pub floor_friction: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        RobotParams {
            gravity: 9.81,
            body_mass: 0.5,
            wheel_mass: 0.07,
            wheel_radius: 0.025,
            wheel_inertia: 8.75e-5,
            width: 0.12,
            body_length: 0.1073,
            body_pitch_inertia: 6.7e-3,
            body_yaw_inertia: 6e-4,
            motor_inertia: 1.3e-4,
            motor_resistance: 0.035,
            back_emf_constant: 0.02,
            torque_constant: 0.02,
            gear_ratio: 30.0,
            motor_friction: 0.0022,
            floor_friction: 0.0,
        }
    }
}

/// How far each positive parameter of [`RobotParams`] may be from the paper's value (Table 1), as
/// a factor either way.
pub const PARAMETER_RANGE: f64 = 1e4;

impl RobotParams {
    /// Checks every parameter is finite and physically meaningful (positive and within
    /// [`PARAMETER_RANGE`] of the paper's robot, or non-negative for friction), naming the field
    /// otherwise.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("gravity", self.gravity),
            ("bodyMass", self.body_mass),
            ("wheelMass", self.wheel_mass),
            ("wheelRadius", self.wheel_radius),
            ("wheelInertia", self.wheel_inertia),
            ("width", self.width),
            ("bodyLength", self.body_length),
            ("bodyPitchInertia", self.body_pitch_inertia),
            ("bodyYawInertia", self.body_yaw_inertia),
            ("motorInertia", self.motor_inertia),
            ("motorResistance", self.motor_resistance),
            ("backEmfConstant", self.back_emf_constant),
            ("torqueConstant", self.torque_constant),
            ("gearRatio", self.gear_ratio),
        ];
        let paper = RobotParams::default();
        let paper_values = [
            paper.gravity,
            paper.body_mass,
            paper.wheel_mass,
            paper.wheel_radius,
            paper.wheel_inertia,
            paper.width,
            paper.body_length,
            paper.body_pitch_inertia,
            paper.body_yaw_inertia,
            paper.motor_inertia,
            paper.motor_resistance,
            paper.back_emf_constant,
            paper.torque_constant,
            paper.gear_ratio,
        ];
        for ((name, v), reference) in positive.into_iter().zip(paper_values) {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(name, format!("must be a positive number (got {})", Num(v))));
            }
            // A robot is a robot: each parameter within PARAMETER_RANGE of the paper's (Table 1).
            // Beyond that, products of the parameters overflow or cancel, and a failure would be
            // blamed on whichever derived quantity broke first rather than on the value typed.
            let (low, high) = (reference / PARAMETER_RANGE, reference * PARAMETER_RANGE);
            if !(low..=high).contains(&v) {
                return Err(Error::invalid(
                    name,
                    format!(
                        "must be between {} and {} ({}× the paper's robot either way; got {})",
                        Sig(low, 3),
                        Sig(high, 3),
                        Num(PARAMETER_RANGE),
                        Num(v)
                    ),
                ));
            }
        }
        for (name, v) in [("motorFriction", self.motor_friction), ("floorFriction", self.floor_friction)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(name, format!("must be a non-negative number (got {})", Num(v))));
            }
        }
        let c = self.constants(1.0);
        let det = c.j1_at(0.0).determinant();
        if !(det.is_finite() && det > 0.0) {
            return Err(Error::invalid(
                "bodyLength",
                format!("makes the inertia matrix J1 singular (det {}); check the masses and lengths", Sig(det, 3)),
            ));
        }
        Ok(())
    }

    /// Derived constants, with the inertias `J1`, `J2` divided by `inertia_divisor` (1 for the
    /// true robot, 1.1 for the paper's "10 % uncertain" nominal model of eq. (61)).
    pub fn constants(&self, inertia_divisor: f64) -> Constants {
        let p = self;
        let d = p.width / 2.0;
        let gr2 = p.gear_ratio * p.gear_ratio;
        let db = gr2 * p.torque_constant * p.back_emf_constant / p.motor_resistance + p.gear_ratio * p.motor_friction;
        let bv = p.gear_ratio * p.torque_constant / p.motor_resistance;
        let r = p.wheel_radius;
        Constants {
            j11: (2.0 * (p.wheel_inertia + gr2 * p.motor_inertia) + (2.0 * p.wheel_mass + p.body_mass) * r * r) / inertia_divisor,
            j12_const: -2.0 * gr2 * p.motor_inertia / inertia_divisor,
            j12_cos: p.body_mass * p.body_length * r / inertia_divisor,
            j22: (p.body_pitch_inertia + 2.0 * gr2 * p.motor_inertia + p.body_mass * p.body_length * p.body_length) / inertia_divisor,
            j2_const: (p.body_yaw_inertia + 2.0 * d * d / (r * r) * (p.wheel_inertia + gr2 * p.motor_inertia) + 2.0 * p.wheel_mass * d * d) / inertia_divisor,
            j2_sin2: p.body_mass * p.body_length * p.body_length / inertia_divisor,
            db,
            dw: p.floor_friction,
            bv,
            d,
            r,
            mb_l: p.body_mass * p.body_length,
            l: p.body_length,
            g: p.gravity,
            d2: 2.0 * d * d / (r * r) * (db + p.floor_friction),
        }
    }
}

/// One parameter of [`RobotParams`] as the page labels it: its JSON key, the symbol of Table 1,
/// what it is and its unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterInfo {
    /// The field's JSON key (`bodyMass`, …).
    pub key: &'static str,
    /// The symbol of Table 1 (`M_b`, …).
    pub symbol: &'static str,
    /// What the parameter is.
    pub name: &'static str,
    /// Its unit (`–` for a pure number).
    pub unit: &'static str,
}

/// The sixteen parameters of [`RobotParams`], in the order of its fields (Table 1 of \[SY17\]).
pub const PARAMETERS: [ParameterInfo; 16] = {
    const fn p(key: &'static str, symbol: &'static str, name: &'static str, unit: &'static str) -> ParameterInfo {
        ParameterInfo { key, symbol, name, unit }
    }
    [
        p("gravity", "g", "acceleration due to gravity", "m/s²"),
        p("bodyMass", "M_b", "mass of the body", "kg"),
        p("wheelMass", "M_w", "mass of one wheel", "kg"),
        p("wheelRadius", "r", "wheel radius", "m"),
        p("wheelInertia", "J_w", "wheel moment of inertia", "kg·m²"),
        p("width", "w", "vehicle width (w = 2d)", "m"),
        p("bodyLength", "l", "wheel axle to the body's centre of gravity", "m"),
        p("bodyPitchInertia", "J_b", "body moment of inertia, pitch", "kg·m²"),
        p("bodyYawInertia", "J_φ", "body moment of inertia, yaw", "kg·m²"),
        p("motorInertia", "J_m", "DC motor moment of inertia", "kg·m²"),
        p("motorResistance", "R_m", "DC motor resistance", "Ω"),
        p("backEmfConstant", "K_e", "back-EMF constant", "V·s/rad"),
        p("torqueConstant", "K_t", "torque constant", "N·m/A"),
        p("gearRatio", "g_r", "gear ratio", "–"),
        p("motorFriction", "d_m", "wheel–motor friction coefficient", "N·m·s/rad"),
        p("floorFriction", "d_w", "wheel–floor friction coefficient", "N·m·s/rad"),
    ]
};

/// A named robot: Table 1 with some parameters changed, for "what if the robot were …".
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotPreset {
    /// Identifier (`paper`, `heavier`, `smaller-wheels`, `taller`).
    pub id: &'static str,
    /// Short label.
    pub label: &'static str,
    /// Which parameters differ from Table 1, and how.
    pub description: &'static str,
    /// The parameters.
    pub params: RobotParams,
}

/// Identifiers of [`presets`], in order.
pub const PRESET_IDS: [&str; 4] = ["paper", "heavier", "smaller-wheels", "taller"];

/// The robot presets: the paper's robot (Table 1) and three variants, each changing one physical
/// feature and the inertias that follow from it for a body or wheel of the same shape:
/// - `heavier`: twice the body mass, so twice the body's pitch and yaw inertias;
/// - `smaller-wheels`: wheel radius 0.8×, so the wheel inertia (∝ r² at equal mass) 0.64×;
/// - `taller`: the centre of gravity 1.5× higher (l = 0.16 m), so the pitch inertia about the
///   centre of gravity (∝ height²) 2.25×; the yaw inertia is unchanged.
pub fn presets() -> Vec<RobotPreset> {
    let paper = RobotParams::default();
    vec![
        RobotPreset { id: "paper", label: "the paper's robot", description: "Table 1 of the paper", params: paper.clone() },
        RobotPreset {
            id: "heavier",
            label: "a heavier body",
            description: "body mass 2× (1 kg), body pitch and yaw inertias 2×",
            params: RobotParams {
                body_mass: 2.0 * paper.body_mass,
                body_pitch_inertia: 2.0 * paper.body_pitch_inertia,
                body_yaw_inertia: 2.0 * paper.body_yaw_inertia,
                ..paper.clone()
            },
        },
        RobotPreset {
            id: "smaller-wheels",
            label: "smaller wheels",
            description: "wheel radius 0.8× (20 mm), wheel inertia 0.64×",
            params: RobotParams { wheel_radius: 0.8 * paper.wheel_radius, wheel_inertia: 0.64 * paper.wheel_inertia, ..paper.clone() },
        },
        RobotPreset {
            id: "taller",
            label: "a taller body",
            description: "centre of gravity 1.5× higher (l = 0.16 m), body pitch inertia 2.25×",
            params: RobotParams { body_length: 0.16, body_pitch_inertia: 2.25 * paper.body_pitch_inertia, ..paper.clone() },
        },
    ]
}

/// The robot preset with identifier `id`.
///
/// # Errors
/// [`Error::Invalid`] naming `robotPreset` for an unknown identifier.
pub fn preset(id: &str) -> Result<RobotPreset> {
    presets()
        .into_iter()
        .find(|p| p.id == id)
        .ok_or_else(|| Error::invalid("robotPreset", format!("must be one of {} (got \"{}\")", PRESET_IDS.join(", "), id.chars().take(40).collect::<String>())))
}

/// Constants of eq. (50) derived from [`RobotParams`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constants {
    j11: f64,
    j12_const: f64,
    j12_cos: f64,
    j22: f64,
    j2_const: f64,
    j2_sin2: f64,
    /// `d_b = g_r² K_t K_e / R_m + g_r d_m`.
    pub db: f64,
    dw: f64,
    /// `b_v = g_r K_t / R_m`.
    pub bv: f64,
    d: f64,
    r: f64,
    mb_l: f64,
    l: f64,
    g: f64,
    d2: f64,
}

impl Constants {
    /// `J1(θb)` of eq. (50).
    pub fn j1_at(&self, theta_b: f64) -> nalgebra::Matrix2<f64> {
        let off = self.j12_const + self.j12_cos * theta_b.cos();
        nalgebra::Matrix2::new(self.j11, off, off, self.j22)
    }

    /// `J2(θb)` of eq. (50).
    pub fn j2_at(&self, theta_b: f64) -> f64 {
        let s = theta_b.sin();
        self.j2_const + self.j2_sin2 * s * s
    }

    /// Time derivative of the state under the nonlinear dynamics of eq. (50).
    ///
    /// ```text
    /// J1(θb) [θ̈w; θ̈b] = H1 u − D1 [θ̇w; θ̇b] + M_b l sin θb [r θ̇b²; g + l cos θb φ̇²]
    /// J2(θb) φ̈ = H2 u − D2 φ̇ − 2 M_b l² sin θb cos θb θ̇b φ̇
    /// ```
    /// The yaw coupling uses `l²` (dimensionally consistent; the paper prints `l`).
    #[inline]
    pub fn derivative(&self, x: &[f64; 6], u: &[f64; 2]) -> [f64; 6] {
        let [_, theta_b, dtheta_w, dtheta_b, _, dphi] = *x;
        let (s, c) = theta_b.sin_cos();
        // eq. (50), first row block.
        let j12 = self.j12_const + self.j12_cos * c;
        let det = self.j11 * self.j22 - j12 * j12;
        let h1 = self.bv * u[0];
        let d1w = 2.0 * ((self.db + self.dw) * dtheta_w - self.db * dtheta_b);
        let d1b = 2.0 * (-self.db * dtheta_w + self.db * dtheta_b);
        let rhs_w = h1 - d1w + self.mb_l * s * self.r * dtheta_b * dtheta_b;
        let rhs_b = -h1 - d1b + self.mb_l * s * (self.g + self.l * c * dphi * dphi);
        let ddtheta_w = (self.j22 * rhs_w - j12 * rhs_b) / det;
        let ddtheta_b = (-j12 * rhs_w + self.j11 * rhs_b) / det;
        // eq. (50), yaw row.
        let j2 = self.j2_const + self.j2_sin2 * s * s;
        let h2 = self.d / self.r * self.bv * u[1];
        let ddphi = (h2 - self.d2 * dphi - 2.0 * self.mb_l * self.l * s * c * dtheta_b * dphi) / j2;
        [dtheta_w, dtheta_b, ddtheta_w, ddtheta_b, dphi, ddphi]
    }

    /// Continuous-time linearisation at the origin, eqs. (51)–(55): `(Ac1, Bc1)` (4 states)
    /// and `(Ac2, Bc2)` (2 states).
    ///
    /// ```text
    /// Ac1 = [0 I; −J1⁻¹K1  −J1⁻¹D1],  Bc1 = [0; J1⁻¹ H1(:,1)],  K1 = M_b l g [0 0; 0 −1]
    /// Ac2 = [0 1; 0 −D2/J2],          Bc2 = [0; (d/r) b_v / J2]
    /// ```
    pub fn linearised(&self) -> Result<[LinearModel; 2]> {
        let j1 = self.j1_at(0.0);
        let j1 = DMatrix::from_row_slice(2, 2, &[j1[(0, 0)], j1[(0, 1)], j1[(1, 0)], j1[(1, 1)]]);
        let k1 = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, -self.mb_l * self.g]);
        let d1 = DMatrix::from_row_slice(2, 2, &[2.0 * (self.db + self.dw), -2.0 * self.db, -2.0 * self.db, 2.0 * self.db]);
        let h1 = DMatrix::from_row_slice(2, 1, &[self.bv, -self.bv]);
        let jk = solve(&j1, &k1, "the inertia matrix J1")?;
        let jd = solve(&j1, &d1, "the inertia matrix J1")?;
        let jh = solve(&j1, &h1, "the inertia matrix J1")?;
        let mut a1 = DMatrix::zeros(4, 4);
        a1[(0, 2)] = 1.0;
        a1[(1, 3)] = 1.0;
        a1.view_mut((2, 0), (2, 2)).copy_from(&(-jk)); // eq. (55)
        a1.view_mut((2, 2), (2, 2)).copy_from(&(-jd));
        let mut b1 = DMatrix::zeros(4, 1);
        b1.view_mut((2, 0), (2, 1)).copy_from(&jh);
        let j2 = self.j2_at(0.0);
        let a2 = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -self.d2 / j2]);
        let b2 = DMatrix::from_row_slice(2, 1, &[0.0, self.d / self.r * self.bv / j2]);
        Ok([LinearModel { a: a1, b: b1 }, LinearModel { a: a2, b: b2 }])
    }
}

/// A linear state-space pair `(A, B)`, continuous (`ẋ = A x + B u`) or discrete
/// (`x(k+1) = A x(k) + B u(k)`).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// State matrix, n × n.
    pub a: DMatrix<f64>,
    /// Input matrix, n × m.
    pub b: DMatrix<f64>,
}

/// Exact zero-order-hold discretisation of a continuous pair for sampling period `h` (s):
/// `A = e^{Ac h}`, `B = ∫₀ʰ e^{Ac s} ds Bc`, from the exponential of the augmented matrix
/// `[Ac Bc; 0 0] h` (gives eq. (60) from eq. (55)).
pub fn zero_order_hold(model: &LinearModel, h: f64) -> Result<LinearModel> {
    let n = model.a.nrows();
    let m = model.b.ncols();
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(&model.a * h));
    aug.view_mut((0, n), (n, m)).copy_from(&(&model.b * h));
    let e = expm(&aug)?;
    Ok(LinearModel { a: e.view((0, 0), (n, n)).into_owned(), b: e.view((0, n), (n, m)).into_owned() })
}

/// The discrete-time linear models of both subsystems at sampling period `h`, with the
/// inertias divided by `inertia_divisor` (eq. (60) for 1, eq. (61) for 1.1).
pub fn discrete_models(params: &RobotParams, inertia_divisor: f64, h: f64) -> Result<[LinearModel; 2]> {
    let [c1, c2] = params.constants(inertia_divisor).linearised()?;
    Ok([zero_order_hold(&c1, h)?, zero_order_hold(&c2, h)?])
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn derived_constants_match_spec() {
        let c = RobotParams::default().constants(1.0);
        assert!((c.db - 10.3517).abs() < 5e-5);
        assert!((c.bv - 17.1429).abs() < 5e-5);
    }

    #[test]
    fn nonlinear_derivative_agrees_with_linearisation_near_origin() {
        let c = RobotParams::default().constants(1.0);
        let [l1, l2] = c.linearised().unwrap();
        let eps = 1e-7;
        // Jacobian of derivative() by central differences against (Ac, Bc).
        for j in 0..6 {
            let mut xp = [0.0; 6];
            let mut xm = [0.0; 6];
            xp[j] = eps;
            xm[j] = -eps;
            let fp = c.derivative(&xp, &[0.0, 0.0]);
            let fm = c.derivative(&xm, &[0.0, 0.0]);
            for i in 0..6 {
                let fd = (fp[i] - fm[i]) / (2.0 * eps);
                let want = match (i, j) {
                    (0..=3, 0..=3) => l1.a[(i, j)],
                    (4..=5, 4..=5) => l2.a[(i - 4, j - 4)],
                    _ => 0.0,
                };
                assert!((fd - want).abs() < 1e-5 * (1.0 + want.abs()), "({i},{j}) {fd} vs {want}");
            }
        }
        let f = c.derivative(&[0.0; 6], &[1.0, 0.0]);
        for (i, fi) in f.iter().take(4).enumerate() {
            assert!((fi - l1.b[(i, 0)]).abs() < 1e-12);
        }
        let f = c.derivative(&[0.0; 6], &[0.0, 1.0]);
        assert!((f[5] - l2.b[(1, 0)]).abs() < 1e-12);
    }

    #[test]
    fn zero_order_hold_of_an_integrator_is_exact() {
        // ẋ = u: A = 1, B = h. Double integrator: A = [1 h; 0 1], B = [h²/2; h].
        let h = 0.1;
        let di = LinearModel { a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]), b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]) };
        let d = zero_order_hold(&di, h).unwrap();
        assert!((d.a.clone() - DMatrix::from_row_slice(2, 2, &[1.0, h, 0.0, 1.0])).norm() < 1e-15);
        assert!((d.b.clone() - DMatrix::from_row_slice(2, 1, &[h * h / 2.0, h])).norm() < 1e-15);
        // First-order lag ẋ = −a x + u: A = e^{−ah}, B = (1 − e^{−ah})/a.
        let a = 7.0;
        let lag = LinearModel { a: DMatrix::from_element(1, 1, -a), b: DMatrix::from_element(1, 1, 1.0) };
        let d = zero_order_hold(&lag, h).unwrap();
        assert!((d.a[(0, 0)] - (-a * h).exp()).abs() < 1e-15);
        assert!((d.b[(0, 0)] - (1.0 - (-a * h).exp()) / a).abs() < 1e-15);
    }

    #[test]
    fn validation_names_the_bad_parameter() {
        let p = RobotParams { wheel_radius: -1.0, ..RobotParams::default() };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("wheelRadius") && e.contains("-1"), "{e}");
        let p = RobotParams { floor_friction: f64::NAN, ..RobotParams::default() };
        assert!(p.validate().unwrap_err().to_string().contains("floorFriction"));
    }
}
