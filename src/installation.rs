//! The installation: the roping, the car side, the counterweight side, the compensation, the
//! travelling cable, the sheave and its pulleys, the traction machine and the rope and car damping,
//! built once from the validated problem (`Problem::installation`), with the quantities derived
//! from them written here once: the mass per
//! fall, the rope speed and travel from the car motion, the tension device's pull per branch, the
//! counterweight mass for a frame and balance, and the static rope force of the safety factor.
//!
//! The consumers take it or a projection of it: the rope safety of [`crate::rope::standards`]
//! ([`crate::rope::standards::RopeSafety`] holds it with the required-factor rule), the traction
//! check (`assess::traction_input` builds [`crate::traction::TractionInput`] from it) and the
//! simulator's per-rope system and coupled drive (`assess::plant::rope_system`, `model_for`).
//!
//! A scenario of the uncertain inputs (`[uncertainty]`) is a list of named perturbations of the
//! installation (`problem::tables::uncertainty`): the factor on every rope's axial stiffness
//! ([`Installation::axial_stiffness_factor`]), the rope loss time and the machine's eccentricity
//! phase; the simulator's inputs are built from the perturbed installation.
//!
//! With `r` the roping factor ([`Roping::factor`]) and `n` the number of hoist ropes there are `r n`
//! rope falls under the car; each carries `1 / (r n)` of the suspended mass and of the tension
//! device's pull on its branch, and the ropes run `r` times the car's speed and travel
//! (docs/model.md §1, §8.1). Only 1:1 is built from a problem file today.

use crate::consts::G;
use crate::rope::Rope;
use crate::traction::{Groove, Roping};
use serde::Serialize;

/// The traction sheave and deflector pulleys the ropes bend over (EN 81-50 5.12).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sheave {
    /// Traction sheave pitch diameter `D_t` \[m\].
    pub sheave_diameter: f64,
    /// Groove type and angle.
    pub groove: Groove,
    /// Number of deflector pulleys with simple bends `N_ps` [-].
    pub simple_bends: u32,
    /// Number of pulleys with reverse bends `N_pr` [-].
    pub reverse_bends: u32,
    /// Mean deflector pulley diameter `D_p` \[m\].
    pub pulley_diameter: f64,
}

/// How the counterweight's mass is set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "rule", rename_all = "lowercase")]
pub enum CounterweightRule {
    /// `cabin + frame + q * rated_load`, following the frame: balance ratio `q` [-].
    Balance {
        /// Balance ratio `q` [-].
        q: f64,
    },
    /// A fixed mass \[kg\].
    Fixed {
        /// Counterweight mass \[kg\].
        mass_kg: f64,
    },
}

/// The counterweight side.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CounterweightSide {
    /// How its mass is set.
    pub mass: CounterweightRule,
    /// `l_wtop`: hoist rope from the sheave to the counterweight hitch, counterweight at its top \[m\].
    pub top_span: f64,
}

/// One torque-ripple harmonic of the machine, `amplitude · T_rated · sin(order · θ + phase)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RippleHarmonic {
    /// Harmonic order per sheave revolution [-].
    pub order: f64,
    /// Amplitude as a fraction of the rated torque [-].
    pub amplitude: f64,
    /// Phase \[rad\] (the file gives degrees).
    pub phase: f64,
}

/// The traction machine of the coupled drive (docs/model.md §8): sheave and rotor inertia, speed
/// loop, sheave eccentricity and torque ripple.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Machine {
    /// Sheave + rotor inertia on the sheave shaft `J` \[kg m²\] (gearless).
    pub inertia: f64,
    /// Speed-loop bandwidth `f_b` \[Hz\].
    pub speed_loop: f64,
    /// Speed-loop damping ratio `zeta_b` [-].
    pub speed_loop_damping: f64,
    /// Sheave eccentricity / radial runout `e` \[m\].
    pub eccentricity: f64,
    /// Eccentricity phase `φ_e` \[rad\] (the file gives degrees).
    pub eccentricity_phase: f64,
    /// Rated torque `T_rated` \[N m\] (0 when no ripple is given).
    pub rated_torque: f64,
    /// Torque-ripple harmonics.
    pub ripple: Vec<RippleHarmonic>,
}

/// Speed-loop bandwidth of the machine an emergency stop runs on when the problem gives the sheave
/// inertia alone (a `[machine]` table with `inertia` only) \[Hz\]: the top of the plausible 2–10 Hz
/// range of a lift drive, so that the rim follows the commanded profile closely up to the command
/// (the trips of such a problem assume ideal speed control); after the command the loop is off and
/// only the inertia matters.
pub const INERTIA_ONLY_SPEED_LOOP_HZ: f64 = 10.0;

/// Damping ratio of that speed loop [-] (the default of `machine.speed_loop_damping`).
pub const INERTIA_ONLY_SPEED_LOOP_DAMPING: f64 = 0.7;

impl Machine {
    /// The sheave and rotor inertia `inertia` \[kg m²\] alone on a stiff speed loop
    /// ([`INERTIA_ONLY_SPEED_LOOP_HZ`], [`INERTIA_ONLY_SPEED_LOOP_DAMPING`]): no eccentricity, no
    /// ripple.
    pub fn inertia_only(inertia: f64) -> Machine {
        Machine {
            inertia,
            speed_loop: INERTIA_ONLY_SPEED_LOOP_HZ,
            speed_loop_damping: INERTIA_ONLY_SPEED_LOOP_DAMPING,
            eccentricity: 0.0,
            eccentricity_phase: 0.0,
            rated_torque: 0.0,
            ripple: Vec::new(),
        }
    }
}

/// Counterweight mass \[kg\] that balances the car and the share `q` [-] of the rated load:
/// `cabin_mass + frame_mass + q · rated_load` (all \[kg\]); the one formula of the
/// installation's counterweight and of the problem file's `[counterweight] balance`.
pub fn counterweight_for_balance(cabin_mass: f64, frame_mass: f64, q: f64, rated_load: f64) -> f64 {
    cabin_mass + frame_mass + q * rated_load
}

/// Everything the static rope forces and the simulator's plant depend on besides the rope, the
/// rope count and the frame mass.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Installation {
    /// Roping factor `r`.
    pub roping: Roping,
    /// Cabin mass without frame and load \[kg\].
    pub cabin_mass: f64,
    /// Rated load \[kg\].
    pub rated_load: f64,
    /// Travelling-cable mass per metre, carried by the car [kg/m].
    pub travelling_cable: f64,
    /// Travel `H` of the car \[m\].
    pub travel: f64,
    /// `l_top`: rope from the sheave to the car hitch, car at the top landing \[m\].
    pub top_span: f64,
    /// `l_pit`: compensation rope below the car, car at the bottom landing \[m\].
    pub pit_loop: f64,
    /// Compensation rope mass per metre over hoist-rope mass per metre [-].
    pub compensation_mass_ratio: f64,
    /// Total downward pull of the tension device `F` \[N\], half on each branch.
    pub compensation_tension: f64,
    /// The counterweight side, when there is one.
    pub counterweight: Option<CounterweightSide>,
    /// Sheave and pulleys.
    pub sheave: Sheave,
    /// Kelvin–Voigt loss time `eta` of the rope \[s\].
    pub rope_loss_time: f64,
    /// Car damper, total over all ropes [N·s/m].
    pub car_damper: f64,
    /// Factor on every rope's axial stiffness `EA` [-] (1 but in a scenario of
    /// `uncertainty.axial_stiffness_factor`).
    pub axial_stiffness_factor: f64,
    /// The traction machine of the coupled drive, when there is one (absent: rigid sheave).
    pub machine: Option<Machine>,
}

impl Installation {
    /// Rope falls under the car, `r n`, with `rope_count` `n` [-].
    pub fn falls(&self, rope_count: u32) -> f64 {
        self.roping.factor() * rope_count as f64
    }

    /// Suspended car-side mass per fall \[kg\]: `(cabin + frame + load_fraction · rated) / (r n)`,
    /// `frame_mass` \[kg\], `load_fraction` [-].
    pub fn mass_per_fall(&self, frame_mass: f64, rope_count: u32, load_fraction: f64) -> f64 {
        (self.cabin_mass + frame_mass + load_fraction * self.rated_load) / self.falls(rope_count)
    }

    /// The frame mass \[kg\] that makes the mass per fall `m` \[kg\] (inverse of
    /// [`Installation::mass_per_fall`]).
    pub fn frame_mass_for_mass_per_fall(&self, m: f64, rope_count: u32, load_fraction: f64) -> f64 {
        m * self.falls(rope_count) - self.cabin_mass - load_fraction * self.rated_load
    }

    /// The tension device's pull on one branch (car or counterweight), all its falls together:
    /// `F / (2 r)` \[N\] (the device hangs in the compensation loop, docs/model.md §8.1).
    pub fn branch_pull(&self) -> f64 {
        self.compensation_tension / (2.0 * self.roping.factor())
    }

    /// The tension device's pull on one fall of a branch, `F / (2 r n)` \[N\].
    pub fn branch_pull_per_fall(&self, rope_count: u32) -> f64 {
        self.compensation_tension / (2.0 * self.roping.factor() * rope_count as f64)
    }

    /// Rope speed at the sheave for a car speed `car_speed` \[m/s\]: `r v` \[m/s\].
    pub fn rope_speed(&self, car_speed: f64) -> f64 {
        self.roping.factor() * car_speed
    }

    /// Rotation frequency of the traction sheave for a car speed `car_speed` \[m/s\]:
    /// `f_rot = r v / (π D_t)` \[Hz\] (the rim moves at the rope speed).
    pub fn sheave_rotation_hz(&self, car_speed: f64) -> f64 {
        self.rope_speed(car_speed) / (std::f64::consts::PI * self.sheave.sheave_diameter)
    }

    /// [`Installation::sheave_rotation_hz`] as a formula in the car speed `v` and the sheave
    /// diameter `D`, for the report: `v / (pi D)` for 1:1, `2 v / (pi D)` for 2:1.
    pub fn sheave_rotation_formula(&self) -> &'static str {
        match self.roping {
            Roping::OneToOne => "v / (pi D)",
            Roping::TwoToOne => "2 v / (pi D)",
        }
    }

    /// Rope travel over the sheave for a car travel `car_travel` \[m\]: `r H` \[m\].
    pub fn rope_travel(&self, car_travel: f64) -> f64 {
        self.roping.factor() * car_travel
    }

    /// The axial stiffness `EA` \[N\] of `rope` in this installation: the catalogue's figure times
    /// [`Installation::axial_stiffness_factor`].
    pub fn axial_stiffness(&self, rope: &Rope) -> f64 {
        rope.axial_stiffness * self.axial_stiffness_factor
    }

    /// Compensation mass per metre per hoist rope `rho_c = mass_ratio · rho` [kg/m].
    pub fn compensation_density(&self, rope: &Rope) -> f64 {
        self.compensation_mass_ratio * rope.linear_density
    }

    /// This installation with the counterweight's mass set by the balance ratio `q` [-]
    /// (`cabin + frame + q · rated_load`, following the frame) whatever the file sets: the
    /// perturbation of a design that chooses its balance ratio. Without a counterweight, unchanged.
    pub fn with_balance(mut self, q: f64) -> Installation {
        if let Some(cw) = self.counterweight.as_mut() {
            cw.mass = CounterweightRule::Balance { q };
        }
        self
    }

    /// The installation an emergency stop runs on: this one, or, when it has no machine (the trips
    /// on a rigid sheave) and the sheave inertia `sheave_inertia` \[kg m²\] is given (positive),
    /// the inertia alone on a stiff speed loop ([`Machine::inertia_only`]).
    pub fn for_stops(mut self, sheave_inertia: f64) -> Installation {
        if self.machine.is_none() && sheave_inertia > 0.0 {
            self.machine = Some(Machine::inertia_only(sheave_inertia));
        }
        self
    }

    /// Counterweight mass \[kg\] for a frame mass \[kg\] and a balance ratio `q` [-]:
    /// `cabin + frame + q · rated_load` ([`counterweight_for_balance`]).
    pub fn counterweight_for_balance(&self, frame_mass: f64, q: f64) -> f64 {
        counterweight_for_balance(self.cabin_mass, frame_mass, q, self.rated_load)
    }

    /// The counterweight \[kg\] for a frame mass \[kg\] by the counterweight's rule (a design's
    /// balance ratio is in it: [`Installation::with_balance`]), with the counterweight mass added
    /// per kg of frame [-] (1 when it follows the frame through a balance ratio, 0 for a fixed
    /// mass); `None` without a counterweight.
    pub fn counterweight_mass(&self, frame_mass: f64) -> Option<(f64, f64)> {
        let cw = self.counterweight.as_ref()?;
        Some(match cw.mass {
            CounterweightRule::Balance { q } => {
                (self.counterweight_for_balance(frame_mass, q), 1.0)
            }
            CounterweightRule::Fixed { mass_kg } => (mass_kg, 0.0),
        })
    }

    /// Static forces of the whole rope set at the traction sheave \[N\], car at rest at the bottom
    /// landing with `load_fraction` [-] of the rated load (the longest car-side rope, the
    /// counterweight at its top): `(T_car, T_cwt)` with
    /// `T_car = g (cabin + frame + load_fraction · Q + rho (l_top + H) + rho_c l_pit)` and
    /// `T_cwt = g (M_cwt + rho l_wtop + rho_c (l_pit + H))`, `rho = n rho_1` and
    /// `rho_c = mass_ratio · rho` per metre of the rope set; the tension device's pull, half on
    /// each side, is left out of both (1:1 roping). `frame_mass` \[kg\]; `rope_count` `n` [-];
    /// `None` without a counterweight. The brake's static check (`stop::brake_torque_needed`)
    /// takes their difference.
    pub fn static_sheave_forces_at_bottom(
        &self,
        rope: &Rope,
        rope_count: u32,
        frame_mass: f64,
        load_fraction: f64,
    ) -> Option<(f64, f64)> {
        let cw = self.counterweight.as_ref()?;
        let (m_cwt, _) = self.counterweight_mass(frame_mass)?;
        let h = self.travel;
        let rho = rope_count as f64 * rope.linear_density;
        let rho_c = self.compensation_mass_ratio * rho;
        let l_car = self.top_span + h;
        let pit = self.pit_loop;
        let car = self.cabin_mass + frame_mass + load_fraction * self.rated_load;
        let t_car = (car + rho * l_car + rho_c * pit) * G;
        let t_cwt = (m_cwt + rho * cw.top_span + rho_c * (pit + h)) * G;
        Some((t_car, t_cwt))
    }

    /// Largest static force in one rope \[N\] (EN 81 safety factor): car at the bottom landing with
    /// its rated load, the rope over its longest span `l_top + H`, the compensation below the car
    /// at its shortest `l_pit`, the car branch carrying its share of the device's pull:
    /// `T_static = g (m + rho_c l_pit) + F / (2 r n) + rho g (l_top + H)` with `m` the mass per
    /// fall at rated load. `frame_mass` \[kg\]; `rope_count` `n` [-].
    pub fn static_rope_force(&self, rope: &Rope, rope_count: u32, frame_mass: f64) -> f64 {
        let rho = rope.linear_density;
        let rho_c = self.compensation_density(rope);
        let l_pit = self.pit_loop;
        let l_max = self.top_span + self.travel;
        let m = self.mass_per_fall(frame_mass, rope_count, 1.0);
        G * (m + rho_c * l_pit) + self.branch_pull_per_fall(rope_count) + rho * G * l_max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An installation of round figures: 1000 kg cabin, 800 kg rated load, 100 m travel, 5 m top
    /// span, 4 m pit loop, compensation 0.8 of the hoist rope, 4 kN tension device, balance 0.45.
    fn lift() -> Installation {
        Installation {
            roping: Roping::OneToOne,
            cabin_mass: 1000.0,
            rated_load: 800.0,
            travelling_cable: 1.2,
            travel: 100.0,
            top_span: 5.0,
            pit_loop: 4.0,
            compensation_mass_ratio: 0.8,
            compensation_tension: 4000.0,
            counterweight: Some(CounterweightSide {
                mass: CounterweightRule::Balance { q: 0.45 },
                top_span: 6.0,
            }),
            sheave: Sheave {
                sheave_diameter: 0.64,
                groove: Groove::U {
                    seat_angle_deg: None,
                },
                simple_bends: 0,
                reverse_bends: 0,
                pulley_diameter: 0.64,
            },
            rope_loss_time: 0.0,
            car_damper: 0.0,
            axial_stiffness_factor: 1.0,
            machine: None,
        }
    }

    fn rope() -> Rope {
        let mut r = crate::rope::builtin().into_values().next().unwrap();
        r.linear_density = 0.5;
        r
    }

    #[test]
    fn mass_per_fall_and_its_inverse() {
        // (1000 + 500 + 0.5 * 800) / 6 = 1900 / 6 kg per fall (1:1: six falls for six ropes);
        // 2:1 doubles the falls and halves it.
        let i = lift();
        let m = i.mass_per_fall(500.0, 6, 0.5);
        assert!((m - 1900.0 / 6.0).abs() < 1e-12);
        assert!((i.frame_mass_for_mass_per_fall(m, 6, 0.5) - 500.0).abs() < 1e-9);
        let two = Installation {
            roping: Roping::TwoToOne,
            ..i.clone()
        };
        assert!((two.mass_per_fall(500.0, 6, 0.5) - 1900.0 / 12.0).abs() < 1e-12);
        assert!((two.branch_pull_per_fall(6) - 4000.0 / 24.0).abs() < 1e-12);
        assert!((two.rope_speed(4.0) - 8.0).abs() < 1e-15);
        assert!((two.rope_travel(100.0) - 200.0).abs() < 1e-12);
    }

    #[test]
    fn counterweight_is_cabin_frame_and_balance_of_the_load() {
        // M_cwt = cabin + frame + q Q = 1000 + 700 + 0.45 * 800 = 2060 kg, following the frame.
        let i = lift();
        let (m, per_frame) = i.counterweight_mass(700.0).unwrap();
        assert!((m - 2060.0).abs() < 1e-9);
        assert_eq!(per_frame, 1.0);
        // A design balance of 0.5 overrides the file's: 1000 + 700 + 400 = 2100 kg.
        let balanced = i.clone().with_balance(0.5);
        assert!((balanced.counterweight_mass(700.0).unwrap().0 - 2100.0).abs() < 1e-9);
        // A fixed mass does not follow the frame.
        let fixed = Installation {
            counterweight: Some(CounterweightSide {
                mass: CounterweightRule::Fixed { mass_kg: 2000.0 },
                top_span: 6.0,
            }),
            ..i.clone()
        };
        assert_eq!(fixed.counterweight_mass(700.0), Some((2000.0, 0.0)));
        let none = Installation {
            counterweight: None,
            ..i
        };
        assert_eq!(none.counterweight_mass(700.0), None);
    }

    #[test]
    fn static_rope_force_at_the_bottom_landing_by_hand() {
        // Car at the bottom landing, rated load, 6 ropes of 0.5 kg/m, frame 500 kg:
        // car mass per rope (1000 + 500 + 800) / 6 = 383.33 kg, compensation under the car
        // 0.8 * 0.5 * 4 = 1.6 kg, half the device's pull per rope 4000 / 12 = 333.33 N, hanging
        // rope 0.5 * 105 = 52.5 kg: T = g (383.333 + 1.6 + 52.5) + 333.333 N.
        let i = lift();
        let t = i.static_rope_force(&rope(), 6, 500.0);
        let want = G * (2300.0 / 6.0 + 1.6 + 52.5) + 4000.0 / 12.0;
        assert!((t - want).abs() < 1e-9, "{t} against {want}");
        // One more kg of frame adds g / n to the force of one rope (the affine frame rule).
        let dt = i.static_rope_force(&rope(), 6, 501.0) - t;
        assert!((dt - G / 6.0).abs() < 1e-9);
    }
}
