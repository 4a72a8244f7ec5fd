//! One full inversion step and the controller that carries its memory between steps.

use super::{
    NdiConfig, NdiFlags, NdiInputs, NdiMemory, NdiOutput, RateIntegral, attitude_loops_integrating,
    force_inversion,
};
use crate::Real;
use crate::model::{Controls, RigidAircraft};
use nalgebra::Vector3;

/// The output that holds the previous commands (invalid input or configuration).
fn hold<T: Real>(memory: &NdiMemory<T>, flags: NdiFlags) -> NdiOutput<T> {
    let finite_or_zero = |x: T| if x.is_finite_real() { x } else { T::zero() };
    let c = &memory.controls;
    NdiOutput {
        theta_c_rad: finite_or_zero(memory.theta_c_rad),
        phi_c_rad: finite_or_zero(memory.phi_c_rad),
        controls: Controls {
            thrust_n: finite_or_zero(c.thrust_n),
            delta_thrust_n: finite_or_zero(c.delta_thrust_n),
            elevator_rad: finite_or_zero(c.elevator_rad),
            aileron_rad: finite_or_zero(c.aileron_rad),
        },
        flags,
        ..NdiOutput::default()
    }
}

fn output_is_finite<T: Real>(o: &NdiOutput<T>) -> bool {
    let s = [
        o.theta_c_rad,
        o.phi_c_rad,
        o.euler_rate_demand.phi_dot_rad_s,
        o.euler_rate_demand.theta_dot_rad_s,
        o.euler_rate_demand.psi_dot_rad_s,
        o.newton_residual_n,
        o.moment_residual_n_m,
    ];
    s.iter().all(|x| x.is_finite_real())
        && o.controls.is_finite()
        && o.omega_c_ma_rad_s.iter().all(|x| x.is_finite_real())
        && o.omega_dot_d_ma_rad_s2.iter().all(|x| x.is_finite_real())
        && o.moment_required_ma_n_m.iter().all(|x| x.is_finite_real())
}

/// One full multistep inversion step (Fig. 4, steps 2-5; module docs). `memory` holds the
/// previous commands (Newton start and fallback, and the held ΔT, δe, δa of step 2).
pub fn ndi_step<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    inputs: &NdiInputs<T>,
    memory: &NdiMemory<T>,
) -> NdiOutput<T> {
    ndi_step_integrating(ac, cfg, inputs, memory, &RateIntegral::default())
}

/// [`ndi_step`] with the rate-loop integral (step 4): `integral` carries ∫(Ω_Mc − Ω_M) dt from
/// the previous step and the time since it; the output holds the advanced integral (the
/// previous one when holding).
pub fn ndi_step_integrating<T: Real, const NS: usize>(
    ac: &RigidAircraft<T, NS>,
    cfg: &NdiConfig<T>,
    inputs: &NdiInputs<T>,
    memory: &NdiMemory<T>,
    integral: &RateIntegral<T>,
) -> NdiOutput<T> {
    let held = |flags| {
        let mut h = hold(memory, flags);
        h.omega_error_integral_ma_rad = integral.integral_ma_rad;
        h
    };
    if !cfg.is_valid() || !inputs.is_finite() {
        return held(NdiFlags::INVALID_INPUT);
    }
    let fi = force_inversion(ac, cfg, inputs, memory);
    let mut out = attitude_loops_integrating(
        ac,
        cfg,
        inputs,
        (fi.theta_c_rad, fi.phi_c_rad, fi.thrust_n),
        &memory.controls,
        integral,
    );
    out.newton_iterations = fi.iterations;
    out.newton_residual_n = fi.residual_n;
    out.flags.insert(fi.flags);
    if !output_is_finite(&out)
        || !out
            .omega_error_integral_ma_rad
            .iter()
            .all(|x| x.is_finite_real())
    {
        let mut f = out.flags;
        f.insert(NdiFlags::INVALID_INPUT);
        return held(f);
    }
    out
}

/// The inversion with its configuration and memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NdiController<T: Real> {
    /// Gains and limits.
    pub config: NdiConfig<T>,
    /// Previous commands.
    pub memory: NdiMemory<T>,
    /// Rate-loop integral ∫(Ω_Mc − Ω_M) dt, MA (rad).
    pub omega_error_integral_ma_rad: Vector3<T>,
}

impl<T: Real> NdiController<T> {
    /// Zero configuration and memory, in `const` contexts (storage, replaced before use).
    pub const fn blank() -> Self {
        Self {
            config: NdiConfig::zero(),
            memory: NdiMemory::zero(),
            omega_error_integral_ma_rad: crate::real::zero_vector3(),
        }
    }

    /// New controller starting from `memory` (e.g. [`NdiMemory::from_trim`]).
    pub fn new(config: NdiConfig<T>, memory: NdiMemory<T>) -> Self {
        Self {
            config,
            memory,
            omega_error_integral_ma_rad: Vector3::zeros(),
        }
    }

    /// One step ([`ndi_step`], no integration); the memory is updated with the new commands.
    pub fn update<const NS: usize>(
        &mut self,
        ac: &RigidAircraft<T, NS>,
        inputs: &NdiInputs<T>,
    ) -> NdiOutput<T> {
        self.update_with_dt(ac, inputs, T::zero())
    }

    /// One step with the rate-loop integral advanced by `dt_s` since the previous step
    /// ([`ndi_step_integrating`]).
    pub fn update_with_dt<const NS: usize>(
        &mut self,
        ac: &RigidAircraft<T, NS>,
        inputs: &NdiInputs<T>,
        dt_s: T,
    ) -> NdiOutput<T> {
        let integral = RateIntegral {
            integral_ma_rad: self.omega_error_integral_ma_rad,
            dt_s,
        };
        let out = ndi_step_integrating(ac, &self.config, inputs, &self.memory, &integral);
        self.memory = out.memory();
        self.omega_error_integral_ma_rad = out.omega_error_integral_ma_rad;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::seed::seed_aircraft;

    #[test]
    fn invalid_config_holds_and_flags() {
        let ac = seed_aircraft::<f64, 24>(45.35, 0.0).unwrap();
        let cfg = NdiConfig {
            k_omega_rad_s: -1.0,
            ..NdiConfig::seed()
        };
        assert!(!cfg.is_valid() && NdiConfig::<f64>::seed().is_valid());
        let mem = NdiMemory {
            theta_c_rad: 0.05,
            ..NdiMemory::default()
        };
        let out = ndi_step(&ac, &cfg, &NdiInputs::default(), &mem);
        assert!(out.flags.contains(NdiFlags::INVALID_INPUT));
        assert_eq!(out.theta_c_rad, 0.05);
    }
}
