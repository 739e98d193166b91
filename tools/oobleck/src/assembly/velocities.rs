//! The unknowns of the force balance: the non-affine velocities `U - U_inf`,
//! `Omega - Omega_inf` of all particles at a shear rate ([`Velocities`]), and the
//! deterministic solutions of one configuration that a step combines
//! ([`DeterministicParts`]: under stress control the response per unit rate and to the
//! static forces, whose linear combination carries the imposed stress).

use oobleck_geometry::Vec3;

/// Non-affine velocities of all particles and the shear rate they belong to, units of
/// `a` and `1` per unit time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Velocities {
    /// `U_i - U_inf(x_i)`.
    pub du: Vec<Vec3>,
    /// `Omega_i - Omega_inf` (empty when rotation is not solved for).
    pub dw: Vec<Vec3>,
    /// The shear rate `gamma_dot` of the imposed flow.
    pub gamma_dot: f64,
}

impl Velocities {
    /// Largest non-affine speed.
    pub fn max_speed(&self) -> f64 {
        self.du.iter().map(|u| u.norm()).fold(0.0, f64::max)
    }

    /// The non-affine speeds `|dU_i|` of the particles, units of `a gamma_dot`.
    pub fn speeds(&self) -> Vec<f64> {
        self.du.iter().map(|u| u.norm()).collect()
    }

    /// Non-affine angular velocity of particle `i` (zero when rotation is not solved for).
    #[inline]
    pub fn dw(&self, i: usize) -> Vec3 {
        self.dw.get(i).copied().unwrap_or_else(Vec3::zeros)
    }

    /// `a x + b y` of two velocity sets of the same size (`a gamma_x + b gamma_y` for the rate).
    pub fn combine(a: f64, x: &Velocities, b: f64, y: &Velocities) -> Velocities {
        Velocities {
            du: x.du.iter().zip(&y.du).map(|(u, v)| u * a + v * b).collect(),
            dw: x.dw.iter().zip(&y.dw).map(|(u, v)| u * a + v * b).collect(),
            gamma_dot: a * x.gamma_dot + b * y.gamma_dot,
        }
    }
}

/// The deterministic solutions of one configuration ([`super::ForceBalance::solve_deterministic`]).
#[derive(Clone, Debug)]
pub struct DeterministicParts {
    /// Rate control: the velocities at the imposed rate; stress control: the response to the
    /// static forces (shear rate 0).
    pub fixed: Velocities,
    /// Stress control: the response per unit shear rate.
    pub per_rate: Option<Velocities>,
    /// Stress control: particle shear stress per unit rate, and of the static forces and
    /// their response, units of the stress.
    pub s_rate: f64,
    pub s_force: f64,
}
